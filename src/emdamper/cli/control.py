"""The ``control`` command: design a controller through the absorber, check it on the device."""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

from emdamper.cli.common import (
    DEVICE_HELP,
    Parser,
    check_new_file,
    examples,
    note,
    number,
)
from emdamper.cli.vehicle import add_vehicle, road_class
from emdamper.comparison import format_number, json_number, json_text
from emdamper.control.controller import Controller, closed_loop
from emdamper.control.hinf import hinf
from emdamper.control.lqg import DEFAULT_NOISE, SENSOR_UNITS, h2, lqg, road_intensity
from emdamper.control.lqr import DEFAULT_WEIGHTS, WEIGHTS, lqr
from emdamper.control.margins import stability_margins
from emdamper.control.plant import Driven, Element, GeneralizedPlant, generalized_plant
from emdamper.control.sampled import sampled_loop
from emdamper.device import Device
from emdamper.errors import InputError
from emdamper.io import load_device
from emdamper.io.controllers import save_controller
from emdamper.io.machines import read_machine
from emdamper.io.vehicles import load_vehicle
from emdamper.parameters import Parameters
from emdamper.vehicle.full_car import FullCar
from emdamper.vehicle.half_car import HalfCar
from emdamper.vehicle.metrics import METRIC_UNITS, ride_metrics
from emdamper.vehicle.quarter_car import QuarterCar

__all__ = ["arguments", "parse_noise", "parse_sensors", "parse_weights"]

#: Sensors a quarter car's or half car's front or rear corner may name.
_SENSORS = (
    *SENSOR_UNITS,
    *(f"{name}_rear" for name in SENSOR_UNITS if name != "body_acceleration"),
)


def parse_sensors(text: str) -> tuple[str, ...]:
    """Read ``name,name,...`` sensors.

    Parameters
    ----------
    text : str
        For example ``body_acceleration,suspension_deflection``.

    Returns
    -------
    tuple of str
        The sensors, in order.

    Raises
    ------
    argparse.ArgumentTypeError
        For an unknown sensor or one named twice.

    """
    names = tuple(item.strip() for item in text.split(","))
    for name in names:
        if name not in _SENSORS:
            raise argparse.ArgumentTypeError(f"{name!r} is not a sensor: use {', '.join(_SENSORS)}")
    if len(set(names)) != len(names):
        raise argparse.ArgumentTypeError("a sensor is named twice")
    return names


def _named_numbers(text: str, names: tuple[str, ...], form: str, what: str) -> dict[str, float]:
    """``name=number,...`` with each name one of ``names``, once."""
    values: dict[str, float] = {}
    for item in text.split(","):
        name, sep, value = item.strip().partition("=")
        if not sep or name not in names:
            key = form.split("=")[0]
            raise argparse.ArgumentTypeError(
                f"{item.strip()!r} is not {form} with {key} one of {', '.join(names)}"
            )
        if name in values:
            raise argparse.ArgumentTypeError(f"{name} is given twice")
        try:
            values[name] = float(value)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{name}={value!r}: the {what} is not a number"
            ) from None
    return values


def parse_noise(text: str) -> dict[str, float]:
    """Read ``sensor=density,...`` noise levels [unit/sqrt(Hz)].

    Parameters
    ----------
    text : str
        For example ``body_acceleration=1e-3,suspension_deflection=1e-5``.

    Returns
    -------
    dict of str to float
        One-sided noise densities by sensor.

    Raises
    ------
    argparse.ArgumentTypeError
        For an item that is not ``sensor=number`` or a sensor twice.

    """
    return _named_numbers(text, _SENSORS, "SENSOR=DENSITY", "density")


def parse_weights(text: str) -> dict[str, float]:
    """Read ``name=value,...`` weights.

    Parameters
    ----------
    text : str
        For example ``body_acceleration=1,actuator_force=1e-6``.

    Returns
    -------
    dict of str to float
        The weights (SI units), by name.

    Raises
    ------
    argparse.ArgumentTypeError
        For an item that is not ``name=number`` or a name twice.

    """
    return _named_numbers(text, tuple(WEIGHTS), "NAME=VALUE", "weight")


def _summary(
    controller: Controller,
    plant: GeneralizedPlant,
    vehicle: QuarterCar | HalfCar | FullCar,
    device: Device,
    args: argparse.Namespace,
    element: Element,
) -> dict[str, Any]:
    # (the design plant and the device the command built, not read again)
    loop = closed_loop(controller, vehicle, element, label=device.name)
    metrics = ride_metrics(loop, args.road_class, args.speed).as_dict()
    margins = stability_margins(controller, vehicle, element).as_dict()
    sampled = None
    if args.sample_rate is not None:
        loop_at = sampled_loop(
            controller, vehicle, element, args.sample_rate, method=args.discretization
        )
        sampled = {
            "sample_rate_hz": loop_at.sample_rate_hz,
            "method": loop_at.method,
            "spectral_radius": loop_at.spectral_radius,
            "stable": loop_at.stable,
        }
    return {
        "method": controller.method,
        "design_model": controller.design_model,
        "states": list(controller.states),
        # (as plant.to_control(sensors) names them: a noise per sensor read)
        "inputs": [
            *plant.disturbances,
            *(f"noise_{name}" for name in controller.sensors if name in plant.sensors),
            *plant.commands,
        ],
        "outputs": list(plant.outputs),
        "stable": controller.stable,
        "closed_loop_poles": [[p.real, p.imag] for p in controller.closed_loop_poles.tolist()],
        # (an H-infinity design has no state-feedback gain of its own)
        "gain": None if controller.method == "hinf" else controller.gain.tolist(),
        "sensors": list(controller.sensors),
        "controller_states": list(controller.controller_states),
        "noise": controller.noise,
        "gamma": controller.gamma,
        "margins": margins,
        "weights": controller.weights,
        "cost": controller.cost,
        "device": device.name,
        "metrics": metrics,
        "sampled": sampled,
    }


def _table(summary: dict[str, Any], args: argparse.Namespace) -> str:
    metrics = summary["metrics"]
    lines = [
        f"{summary['method'].upper()} controller designed on the {summary['design_model']} "
        f"model, run on {summary['device']} in {args.vehicle}",
        *(
            [f"  reads {', '.join(summary['sensors'])}; {len(summary['controller_states'])} states"]
            if summary["sensors"]
            else []
        ),
        f"  stable on the design model: {format_number(summary['stable'])}",
        f"  slowest closed-loop pole: {max(p[0] for p in summary['closed_loop_poles']):.4g} 1/s",
        f"  stable on the device: {format_number(metrics['stable'])}",
        *(
            f"  margins at {name} on the device: gain {format_number(m['gain_margin_db'])} dB, "
            f"phase {format_number(m['phase_margin_deg'])} deg"
            for name, m in summary["margins"].items()
        ),
        f"ride on an ISO 8608 class {args.road_class} road at {args.speed:g} m/s:",
    ]
    if summary["gamma"] is not None:
        lines.insert(3, f"  gamma (the design loop's peak gain): {summary['gamma']:.6g}")
    if summary["sampled"] is not None:
        at = summary["sampled"]
        lines.insert(
            -1,
            f"  sampled at {at['sample_rate_hz']:g} Hz "
            f"({'zero-order hold' if at['method'] == 'zoh' else 'Tustin'}) on the device: "
            f"{'stable' if at['stable'] else 'UNSTABLE'} "
            f"(spectral radius {at['spectral_radius']:.6g})",
        )
    for key in (
        "body_acceleration_rms",
        "weighted_body_acceleration_rms",
        "suspension_deflection_rms",
        "tyre_deflection_rms",
        "dynamic_load_ratio",
        "actuator_force_rms",
        "mean_power_load",
        *(("mean_power_copper",) if args.machine else ()),
    ):
        lines.append(f"  {key:<32} {format_number(metrics[key]):>12}  {METRIC_UNITS[key]}")
    return "\n".join(lines) + "\n"


def _control(args: argparse.Namespace) -> None:
    if args.output:
        check_new_file(args.output, args.force, (".toml",))
    if args.sample_rate is not None and not (
        math.isfinite(args.sample_rate) and args.sample_rate > 0
    ):
        raise InputError(f"--sample-rate {args.sample_rate!r} Hz is not allowed: it must be > 0")
    if not (math.isfinite(args.speed) and args.speed > 0):
        raise InputError(f"--speed {args.speed!r} m/s is not allowed: it must be > 0")
    vehicle = load_vehicle(args.vehicle)
    device = load_device(args.device)
    # With a machine the command goes through its current loop, and the
    # windings' losses join the powers.
    element: Parameters | Driven = (
        Driven(device.parameters, read_machine(args.machine)) if args.machine else device.parameters
    )
    weights = args.weights if args.weights is not None else DEFAULT_WEIGHTS
    # Weighting the Wk-weighted acceleration puts the filter into the plant.
    comfort = weights.get("weighted_body_acceleration", 0.0) > 0.0
    plant = generalized_plant(vehicle, element, args.design_model, comfort=comfort)
    if args.method == "lqr":
        for option in ("sensors", "sensor_noise"):
            if getattr(args, option) is not None:
                raise InputError(
                    f"--{option.replace('_', '-')} is not allowed with --method lqr: a state "
                    "feedback reads every state (use --method lqg, h2 or hinf)"
                )
        controller = lqr(plant, weights)
    else:
        sensors = args.sensors or ("body_acceleration", "suspension_deflection")
        design = {"lqg": lqg, "h2": h2, "hinf": hinf}[args.method]
        controller = design(
            plant,
            weights,
            sensors,
            args.sensor_noise,
            road_intensity(args.road_class, args.speed),
        )
    summary = _summary(controller, plant, vehicle, device, args, element)
    if not summary["metrics"]["stable"]:
        modes = ", ".join(
            f"{m['frequency_hz']:.3g} Hz (growth {m['growth_rate']:.3g} 1/s)"
            for m in summary["metrics"]["unstable_modes"]
        )
        sys.stderr.write(f"emdamper: the controller destabilises {device.name}: {modes}\n")
    if args.output:
        save_controller(args.output, controller, args.force)
        note(args, f"controller written to {args.output}")
    if args.format == "json":
        clean = {
            **summary,
            "metrics": {
                k: (json_number(v) if isinstance(v, float) else v)
                for k, v in summary["metrics"].items()
            },
            "margins": {
                name: {k: json_number(v) for k, v in m.items()}
                for name, m in summary["margins"].items()
            },
        }
        sys.stdout.write(json_text(clean))
        return
    sys.stdout.write(_table(summary, args))


def _add_output_feedback(p: Parser) -> None:
    """The sensors and their noise, for lqg, h2 and hinf."""
    p.add_argument(
        "--sensors",
        type=parse_sensors,
        metavar="NAME,...",
        help=(
            "what lqg, h2 and hinf read: " + ", ".join(SENSOR_UNITS) + " (a half car's rear ones "
            "end in _rear; default body_acceleration,suspension_deflection)"
        ),
    )
    p.add_argument(
        "--sensor-noise",
        type=parse_noise,
        metavar="NAME=X,...",
        help=(
            "each sensor's noise, a one-sided spectral density in its unit per sqrt(Hz) "
            "(defaults: "
            + ",".join(f"{k}={v:g}" for k, v in DEFAULT_NOISE.items())
            + "); the road's intensity comes from --road-class and --speed"
        ),
    )


def _add_sampling(p: Parser) -> None:
    """The sample rate of an embedded controller, and how it is discretised."""
    p.add_argument(
        "--sample-rate",
        type=number,
        metavar="HZ",
        help=(
            "also check the loop on the device run at this sample rate [Hz] (the car held "
            "between samples, see --discretization)"
        ),
    )
    p.add_argument(
        "--discretization",
        choices=("zoh", "tustin"),
        default="zoh",
        help="how --sample-rate discretises an output feedback's states (default zoh)",
    )


def arguments(command: str, p: Parser) -> None:
    """Add the arguments and the handler of ``control``.

    Parameters
    ----------
    command : str
        ``control``.
    p : Parser
        The command's parser.

    """
    p.add_argument("device", metavar="DEVICE", help=f"{DEVICE_HELP}: the absorber at each corner")
    add_vehicle(p)
    p.add_argument(
        "--method",
        choices=("lqr", "lqg", "h2", "hinf"),
        default="lqr",
        help=(
            "synthesis: lqr (full-state feedback, default), lqg (a Kalman filter of the "
            "--sensors and the LQR gain), h2 (the H2 optimum from the same sensors) or "
            'hinf (the H-infinity optimum; needs slycot: pip install "emdamper[hinf]")'
        ),
    )
    _add_output_feedback(p)
    p.add_argument(
        "--design-model",
        default="absorber",
        metavar="MODEL",
        help=(
            "what the design sees between command and car: absorber (the device, "
            "default), ideal (a force source) or first-order:HZ (a force behind a lag)"
        ),
    )
    p.add_argument(
        "--weights",
        type=parse_weights,
        metavar="NAME=X,...",
        help=(
            "the cost's weights in SI units, each on the square of its quantity "
            "(weighted_body_acceleration: the ISO 2631-1 Wk-weighted one, its filter run "
            "by the controller): "
            f"{', '.join(WEIGHTS)} (default "
            + ",".join(f"{k}={v:g}" for k, v in DEFAULT_WEIGHTS.items())
            + "; missing ones are 0)"
        ),
    )
    p.add_argument(
        "--road-class",
        type=road_class,
        default="C",
        metavar="A..H",
        help=(
            "ISO 8608 road class of the ride metrics on the device, and of the road an "
            "output feedback is designed for (default C)"
        ),
    )
    p.add_argument(
        "--speed", type=number, default=20.0, metavar="V", help="speed [m/s] (default 20)"
    )
    _add_sampling(p)
    p.add_argument(
        "--machine",
        metavar="FILE",
        help=(
            "machine TOML file: the absorber is commanded through its current loop (the "
            "command is the force asked of it, k_f i*), and the copper losses join the powers"
        ),
    )
    p.add_argument("--output", metavar="CTRL.toml", help="write the controller to this file")
    p.add_argument("--force", action="store_true", help="overwrite the --output file")
    p.add_argument(
        "--format", choices=("table", "json"), default="table", help="table (default) or JSON"
    )
    p.set_defaults(handler=_control)
    p.epilog = examples(
        "emdamper control eha --vehicle passenger --output eha-lqr.toml",
        "emdamper ride eha --vehicle passenger --road-class C --speed 20 --controller eha-lqr.toml",
        "emdamper control rot --vehicle passenger --design-model ideal --format json",
        "emdamper control eha --vehicle passenger --sample-rate 200",
        "emdamper control eha --vehicle passenger --method lqg "
        "--sensors body_acceleration,suspension_deflection,machine_speed "
        "--sensor-noise body_acceleration=1e-3 --output eha-lqg.toml",
        "emdamper control eha --vehicle passenger --weights "
        "body_acceleration=1,suspension_deflection=1e4,tyre_deflection=1e5,actuator_force=1e-6",
    )
