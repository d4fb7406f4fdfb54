"""The handling command: ``manoeuvre``, a full car driven through a turn or a stop.

Profiles are ``NAME:LEVEL[,option=value...]`` with the level in m/s^2, or
in g with a ``g`` after the number (``steady:0.5g``):

* lateral: ``steady`` (options ``ramp``, ``start`` [s]), ``step``
  (``rise``, ``start``), ``sine-with-dwell`` (``frequency`` [Hz],
  ``dwell``, ``start``), or ``none``;
* longitudinal: ``braking`` (``build``, ``start``, ``hold`` [s]),
  ``acceleration`` (the same, forward), or ``none``.

Roads: ``flat``, an ISO 8608 class letter (a random pair of tracks with
``--coherence`` and ``--seed``), or an event under one side's wheels or
both, ``pothole:DEPTH,LENGTH[,side=left|right|both]`` and
``bump:HEIGHT,LENGTH[,side=...]`` [m], met at 0.5 s.
"""

from __future__ import annotations

import argparse
import csv
import io
import math
import sys
from typing import Any

import numpy as np

from emdamper.cli.common import DEVICE_HELP, Parser, examples, note, number
from emdamper.cli.vehicle import road_class
from emdamper.comparison import json_text
from emdamper.errors import InputError
from emdamper.io import load_device
from emdamper.io.files import check_output_directory, write_files
from emdamper.io.machines import read_machine
from emdamper.io.vehicles import load_vehicle
from emdamper.plotting import figure_files, time_histories
from emdamper.simulation.engine import Limits
from emdamper.simulation.signals import Record
from emdamper.vehicle import handling, road
from emdamper.vehicle.full_car import CORNERS, SUFFIXES, FullCar
from emdamper.vehicle.full_ride import SHORT, build_full_ride
from emdamper.vehicle.loop import LAWS, Law
from emdamper.vehicle.simulation import RideRun, simulate_ride

__all__ = ["arguments"]

#: The standard gravity [m/s^2], for levels given in g.
_G = 9.80665
#: Each profile's options [s, Hz].
_LATERAL = {
    "steady": ("ramp", "start"),
    "step": ("rise", "start"),
    "sine-with-dwell": ("frequency", "dwell", "start"),
    "none": (),
}
_LONGITUDINAL = {
    "braking": ("build", "start", "hold"),
    "acceleration": ("build", "start", "hold"),
    "none": (),
}


def _level(text: str, option: str) -> float:
    """A level in m/s^2, or in g with a trailing ``g``."""
    scale = _G if text.endswith("g") else 1.0
    try:
        return float(text.removesuffix("g")) * scale
    except ValueError:
        raise InputError(
            f"{option}: level {text!r} is not a number [m/s^2] or a number of g (0.5g)"
        ) from None


def _profile(
    text: str, option: str, names: dict[str, tuple[str, ...]]
) -> tuple[str, float, dict[str, float]]:
    """``NAME:LEVEL[,key=value...]`` -> name, level [m/s^2], options [s, Hz]."""
    name, _, rest = text.partition(":")
    if name not in names:
        raise InputError(f"{option} {text!r}: the profile must be one of {', '.join(names)}")
    if name == "none":
        return name, 0.0, {}
    parts = rest.split(",")
    if not parts[0]:
        raise InputError(f"{option} {text!r}: give the level, {name}:LEVEL (m/s^2, or 0.5g)")
    options = {}
    for part in parts[1:]:
        key, equals, value = part.partition("=")
        key = key.strip()
        if not equals or key not in names[name]:
            allowed = ", ".join(f"{k}=..." for k in names[name]) or "none"
            raise InputError(f"{option} {text!r}: {part!r} is not an option of {name} ({allowed})")
        try:
            options[key] = float(value)
        except ValueError:
            raise InputError(f"{option} {text!r}: {key} = {value!r} is not a number") from None
    return name, _level(parts[0], option), options


def _manoeuvre(args: argparse.Namespace) -> handling.Manoeuvre:
    """The lateral and longitudinal histories the options ask for."""
    t, dt = args.duration, args.dt
    name, level, options = _profile(args.lateral, "--lateral", _LATERAL)
    if name == "sine-with-dwell":
        # Its own length is start + 1/f + dwell; the rest of --duration settles.
        length = options.get("start", 1.0) + 1.0 / options.get("frequency", 0.7)
        settle = t - length - options.get("dwell", 0.5)
        if settle < 0:
            raise InputError(f"--duration {t:g} s is shorter than the sine with dwell")
        lateral = handling.sine_with_dwell(level, dt, settle=settle, **options)
    elif name == "steady":
        lateral = handling.steady_cornering(level, t, dt, **options)
    elif name == "step":
        lateral = handling.step_steer(level, t, dt, **options)
    else:
        lateral = handling.steady_cornering(0.0, t, dt)
    name, level, options = _profile(args.longitudinal, "--longitudinal", _LONGITUDINAL)
    sign = -1.0 if name == "acceleration" else 1.0
    level = 0.0 if name == "none" else level
    longitudinal = handling.braking(sign * level, float(lateral.time[-1]), dt, **options)
    return handling.combined(lateral, longitudinal)


def _roads(args: argparse.Namespace, time: np.ndarray) -> tuple[Record, Record]:
    """The left and right tracks' records on the manoeuvre's samples."""
    flat = Record(time=time, velocity=np.zeros_like(time))
    spec = args.road
    duration = float(time[-1])
    if spec == "flat":
        return flat, flat
    if len(spec) == 1:
        letter = road_class(spec)
        return road.random_tracks(
            letter, args.speed, duration, args.dt, args.track_width, args.coherence, args.seed
        )
    kind, _, rest = spec.partition(":")
    if kind not in ("pothole", "bump"):
        raise InputError(
            f"--road {spec!r}: give flat, a class letter (A..H), pothole:DEPTH,LENGTH or "
            "bump:HEIGHT,LENGTH"
        )
    values = rest.split(",")
    side = "left"
    if values and values[-1].startswith("side="):
        side = values.pop().removeprefix("side=")
    if side not in ("left", "right", "both") or len(values) != 2:
        raise InputError(f"--road {spec!r}: {kind}:SIZE,LENGTH[,side=left|right|both] (sizes in m)")
    size, length = (number(v) for v in values)
    event = getattr(road, kind)(size, length, args.speed, duration, args.dt)
    left = event if side in ("left", "both") else flat
    right = event if side in ("right", "both") else flat
    return left, right


#: What the summary and the CSV give, with units.
_SIGNALS = {
    "roll_angle": "rad",
    "pitch_angle": "rad",
    "roll_rate": "rad/s",
    "pitch_rate": "rad/s",
    "roll_acceleration": "rad/s^2",
    "pitch_acceleration": "rad/s^2",
    "body_acceleration": "m/s^2",
    "lateral_load_transfer_front": "N",
    "lateral_load_transfer_rear": "N",
    "longitudinal_load_transfer": "N",
    **{
        f"{q}{s}": u
        for s in SUFFIXES
        for q, u in (
            ("suspension_deflection", "m"),
            ("dynamic_tyre_load", "N"),
            ("absorber_force", "N"),
            ("actuator_force", "N"),
        )
    },
}


def _summary(run: RideRun, manoeuvre: handling.Manoeuvre) -> dict[str, Any]:
    """Peaks of every signal, each corner's mean powers, the run's own description."""
    peaks = {
        name: {"peak": float(np.max(np.abs(run.signals[name]))), "unit": unit}
        for name, unit in _SIGNALS.items()
    }
    powers = {
        SHORT[place]: {"mean_power_dissipated": float(np.mean(run.power["dissipated_" + place]))}
        for place in CORNERS
    }
    return {
        "manoeuvre": manoeuvre.name,
        "duration": float(run.time[-1]),
        "peaks": peaks,
        "corners": powers,
        "mean_power": {k: float(np.mean(v)) for k, v in run.power.items()},
    }


def _files(
    run: RideRun, manoeuvre: handling.Manoeuvre, summary: dict[str, Any], label: str
) -> dict[str, bytes]:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    names = ["lateral_acceleration", "longitudinal_acceleration", *_SIGNALS]
    writer.writerow(["time", *names])
    columns = [
        run.time,
        manoeuvre.lateral,
        manoeuvre.longitudinal,
        *(run.signals[n] for n in _SIGNALS),
    ]
    writer.writerows(zip(*(map(repr, c.tolist()) for c in columns), strict=True))
    panels = {
        "accelerations": {
            "lateral a_y": manoeuvre.lateral,
            "longitudinal a_x": manoeuvre.longitudinal,
        },
        "angles": {
            "roll": np.degrees(run.signals["roll_angle"]),
            "pitch": np.degrees(run.signals["pitch_angle"]),
        },
        "load_transfer": {
            "lateral, front": run.signals["lateral_load_transfer_front"],
            "lateral, rear": run.signals["lateral_load_transfer_rear"],
            "longitudinal": run.signals["longitudinal_load_transfer"],
        },
        "actuator_force": {
            SHORT[p]: run.signals["actuator_force" + s]
            for p, s in zip(CORNERS, SUFFIXES, strict=True)
        },
    }
    units = {"accelerations": "m/s^2", "angles": "deg", "load_transfer": "N", "actuator_force": "N"}
    figure = time_histories(run.time, panels, units, f"{label}: {manoeuvre.name}")
    return {
        "manoeuvre.csv": buffer.getvalue().encode(),
        "manoeuvre.json": json_text(summary).encode(),
        **{f"manoeuvre.{fmt}": data for fmt, data in figure_files(figure, ("png", "svg")).items()},
    }


def _run(args: argparse.Namespace) -> None:
    check_output_directory(args.output, args.force)
    vehicle = load_vehicle(args.vehicle)
    if not isinstance(vehicle, FullCar):
        raise InputError(
            f"--vehicle {args.vehicle}: a manoeuvre rolls and pitches the body, which takes a "
            "full car (a preset such as passenger-full, or a file with I_x)"
        )
    if vehicle.h_cg == 0.0 and (args.lateral != "none" or args.longitudinal != "none"):
        raise InputError(
            f"--vehicle {args.vehicle} has no h_cg: the accelerations would move nothing"
        )
    args.track_width = vehicle.track_f
    manoeuvre = _manoeuvre(args)
    left, right = _roads(args, manoeuvre.time)
    device = load_device(args.device) if args.device.lower() not in ("none", "ideal") else None
    element = device.parameters if device else (None if args.device.lower() == "none" else "ideal")
    if element is None and args.c_a != 0:
        raise InputError(
            f"--c-a {args.c_a:g} N s/m: the passive car 'none' has no element for the law"
        )
    machine = read_machine(args.machine) if args.machine else None
    law = Law(args.law, args.c_a) if element is not None else None
    model = build_full_ride(vehicle, element, law, machine, "current" if machine else "ideal")
    limits = Limits(force=args.force_limit, power=args.power_limit)
    run = simulate_ride(
        model,
        left,
        speed=args.speed,
        right=right,
        manoeuvre=manoeuvre,
        limits=limits if limits.active else None,
    )
    summary = _summary(run, manoeuvre)
    label = device.name if device else args.device.lower()
    files = _files(run, manoeuvre, summary, label)
    write_files(args.output, files, args.force)
    note(args, f"time histories, summary and plots written to {args.output}/ ({', '.join(files)})")
    if args.format == "json":
        sys.stdout.write(json_text(summary))
        return
    lines = [f"{'signal':<34} {'peak':>12}  unit"]
    lines += [f"{n:<34} {p['peak']:>12.5g}  {p['unit']}" for n, p in summary["peaks"].items()]
    sys.stdout.write("\n".join(lines) + "\n")


def _machine_arguments(p: Parser) -> None:
    """Each corner's law and machine options."""
    p.add_argument(
        "--law", choices=LAWS, default="skyhook", help="each corner's law (default skyhook)"
    )
    p.add_argument(
        "--c-a",
        type=number,
        default=1500.0,
        metavar="X",
        help="law gain c_a [N s/m] (default 1500)",
    )
    p.add_argument(
        "--machine",
        metavar="FILE",
        help="machine TOML file: each absorber through its current loop",
    )
    p.add_argument(
        "--force-limit",
        type=number,
        default=math.inf,
        metavar="N",
        help="each machine's force limit [N]",
    )
    p.add_argument(
        "--power-limit",
        type=number,
        default=math.inf,
        metavar="W",
        help="each machine's power limit [W]",
    )


def arguments(command: str, parser: Parser) -> None:
    """Add the arguments and the handler of ``manoeuvre``.

    Parameters
    ----------
    command : str
        ``manoeuvre``.
    parser : Parser
        The command's parser.

    """
    p = parser
    p.add_argument(
        "device",
        metavar="DEVICE",
        help=f"{DEVICE_HELP}, 'none' (passive car only) or 'ideal' (ideal actuator)",
    )
    p.add_argument(
        "--vehicle",
        required=True,
        metavar="PRESET|FILE",
        help="a full car: preset (passenger-full) or TOML file with I_x",
    )
    p.add_argument(
        "--lateral",
        default="none",
        metavar="PROFILE",
        help="lateral acceleration: steady:A, step:A, sine-with-dwell:A (A in m/s^2, or "
        "0.5g) or none (default)",
    )
    p.add_argument(
        "--longitudinal",
        default="none",
        metavar="PROFILE",
        help="longitudinal: braking:D, acceleration:A or none (default)",
    )
    p.add_argument(
        "--road",
        default="flat",
        metavar="ROAD",
        help="flat (default), a class letter A..H, pothole:DEPTH,LENGTH[,side=left|right|both] "
        "or bump:HEIGHT,LENGTH[,side=...] [m]",
    )
    p.add_argument(
        "--coherence",
        choices=road.COHERENCES,
        default="isotropic",
        help="a random road's two tracks (default isotropic)",
    )
    p.add_argument("--seed", type=int, default=0, help="a random road's seed (default 0)")
    p.add_argument(
        "--speed", type=number, default=20.0, metavar="V", help="vehicle speed [m/s] (default 20)"
    )
    p.add_argument(
        "--duration",
        type=number,
        default=6.0,
        metavar="S",
        help="length of the run [s] (default 6)",
    )
    p.add_argument(
        "--dt", type=number, default=1e-3, metavar="S", help="time step [s] (default 1e-3)"
    )
    _machine_arguments(p)
    p.add_argument(
        "--output",
        required=True,
        metavar="DIR",
        help="directory for the CSV, the JSON summary and the plots",
    )
    p.add_argument("--force", action="store_true", help="write into a DIR that is not empty")
    p.add_argument(
        "--format",
        choices=("table", "json"),
        default="table",
        help="summary as a table (default) or JSON",
    )
    p.set_defaults(handler=_run)
    p.epilog = examples(
        "emdamper manoeuvre eha --vehicle passenger-full --lateral steady:0.5g --output turn",
        "emdamper manoeuvre rot --vehicle passenger-full --lateral sine-with-dwell:0.7g "
        "--longitudinal braking:4,start=1.5 --duration 5 --output dwell",
        "emdamper manoeuvre eha --vehicle passenger-full --road pothole:0.04,0.6,side=left "
        "--duration 2 --output pothole",
    )
