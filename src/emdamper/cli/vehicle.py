"""Vehicle commands: ``ride`` and ``transmissibility``."""

from __future__ import annotations

import argparse
import sys
from typing import Any

import numpy as np

from emdamper.cli.common import (
    DEVICE_HELP,
    Default,
    Parser,
    add_device,
    add_frequencies,
    check_format_output,
    check_new_file,
    emit,
    examples,
    frequencies,
    note,
    number,
    numbers,
    refuse_given,
)
from emdamper.comparison import format_number, json_number, json_text
from emdamper.control.controller import closed_loop
from emdamper.control.plant import Driven, Element
from emdamper.errors import InputError
from emdamper.frequency import FrequencyResponse, frequency_grid
from emdamper.io import load_device, write_bytes
from emdamper.io.controllers import load_controller
from emdamper.io.machines import read_machine
from emdamper.io.responses import response_to_csv, response_to_json
from emdamper.io.vehicles import load_vehicle
from emdamper.network import CLOSURES
from emdamper.parameters import Parameters
from emdamper.plotting import bode, figure_bytes
from emdamper.vehicle.full_car import FULL_CARS, FullCar
from emdamper.vehicle.full_ride import (
    CORNER_METRICS,
    build_full_ride,
    corner_metrics,
)
from emdamper.vehicle.half_car import HALF_CARS, HalfCar, build_half_ride
from emdamper.vehicle.loop import LAWS, Law, RideModel
from emdamper.vehicle.metrics import METRIC_UNITS, ride_metrics
from emdamper.vehicle.modal import modal_skyhook
from emdamper.vehicle.quarter_car import QUARTER_CARS, QuarterCar, build_ride
from emdamper.vehicle.road import CLASSES, COHERENCES
from emdamper.vehicle.transmissibility import QUANTITIES, transmissibility

__all__ = ["add_vehicle", "arguments", "road_class"]

#: The metrics of the table, in order (units from the library's METRIC_UNITS).
_TABLE_METRICS = tuple(k for k in METRIC_UNITS if k != "mean_power_harvestable")


def _model(spec: str, args: argparse.Namespace, compared: bool = False) -> RideModel:
    """The ride model of one device spec; ``compared``: one of several in a comparison."""
    if args.law != "viscous":
        reason = f"--law {args.law} has no closure (the viscous law has)"
        refuse_given(args, {"closure": "--closure"}, reason)
    if args.law != "hybrid":
        reason = f"the blend is for --law hybrid (this is --law {args.law})"
        refuse_given(args, {"alpha": "--alpha"}, reason)
    vehicle = load_vehicle(args.vehicle)
    if getattr(args, "controller", None):
        if spec.lower() != "none":
            return _controlled(spec, args, vehicle)
        if not compared:
            raise InputError(
                "--controller needs a force element to command: give 'ideal' or a device"
            )
    if getattr(args, "modal_skyhook", None) is not None:
        reason = "--modal-skyhook sets every corner's law"
        refuse_given(args, {"law": "--law", "c_a": "--c-a", "closure": "--closure"}, reason)
    law = Law(args.law, args.c_a, args.closure, args.alpha)
    if spec.lower() == "none":
        # The passive car has no element to apply a law to: in a comparison
        # it is the baseline of the others, alone the law would be ignored.
        if args.c_a != 0 and not compared:
            raise InputError(
                f"--c-a {args.c_a} N s/m: the passive car 'none' has no force element "
                "for the law; give 'ideal' or a device"
            )
        law = Law()
    machine = read_machine(args.machine) if args.machine else None
    mode = "shunt" if args.r_ext is not None else ("current" if machine else "ideal")
    label = spec.lower() if spec.lower() in ("none", "ideal") else ""
    element: Parameters | str | None
    if spec.lower() == "none":
        element = None
    elif spec.lower() == "ideal":
        element = "ideal"
    else:
        device = load_device(spec)
        element, label = device.parameters, device.name
    modal = getattr(args, "modal_skyhook", None)
    if isinstance(vehicle, FullCar):
        # The same device and law at every corner, or the modal skyhook.
        laws: Law | list[Law] = law
        if modal is not None and (element is not None or not compared):
            heave, pitch, roll = modal
            laws = modal_skyhook(vehicle, element, heave, pitch, roll, machine, mode)
        seat = getattr(args, "seat", None)
        return build_full_ride(vehicle, element, laws, machine, mode, args.r_ext, label, seat)
    for option, value in (("--modal-skyhook", modal), ("--seat", getattr(args, "seat", None))):
        if value is not None:
            raise InputError(
                f"{option} is for a full car (its body's heave, pitch and roll); "
                f"--vehicle {args.vehicle} is not one"
            )
    if isinstance(vehicle, HalfCar):
        # The same device at both axles; the rear meets the road later.
        return build_half_ride(
            vehicle, element, element, law, None, machine, mode, args.r_ext, label
        )
    return build_ride(vehicle, element, law, machine, mode, args.r_ext, label=label)


def _controlled(
    spec: str, args: argparse.Namespace, vehicle: QuarterCar | HalfCar | FullCar
) -> RideModel:
    """The car with a saved controller commanding the element ``spec``."""
    reason = "--controller sets the law (its gain feeds back the states)"
    refuse_given(
        args,
        {"law": "--law", "c_a": "--c-a", "closure": "--closure", "alpha": "--alpha"},
        reason,
    )
    if args.r_ext is not None:
        raise InputError(
            "--r-ext does not apply: a controller commands the machine (a shunted one "
            "takes no command); give --machine for its current loop"
        )
    controller = load_controller(args.controller)
    if spec.lower() == "ideal":
        return closed_loop(controller, vehicle, "ideal", label="ideal")
    device = load_device(spec)
    element: Element = device.parameters
    if args.machine:
        element = Driven(device.parameters, read_machine(args.machine))
    return closed_loop(controller, vehicle, element, label=device.name)


def _metrics(model: RideModel, args: argparse.Namespace) -> dict[str, Any]:
    if args.coherence != "identical" and not model.tracks:
        raise InputError(
            f"--coherence {args.coherence} is for a full car (two tracks); "
            f"--vehicle {args.vehicle} has one road under every wheel"
        )
    metrics = ride_metrics(model, args.road_class, args.speed, coherence=args.coherence)
    result = metrics.as_dict()
    if model.tracks:
        result["corners"] = corner_metrics(metrics)
    return result


def _ride(args: argparse.Namespace) -> None:
    specs = args.compare.split(",") if args.compare else [args.device]
    results = {}
    for spec in specs:
        model = _model(spec.strip(), args, compared=len(specs) > 1)
        results[model.label] = _metrics(model, args)
    for name, metrics in results.items():
        if not metrics["stable"]:
            modes = ", ".join(
                f"{m['frequency_hz']:.3g} Hz (growth {m['growth_rate']:.3g} 1/s)"
                for m in metrics["unstable_modes"]
            )
            sys.stderr.write(f"emdamper: {name}: the closed loop is unstable: {modes}\n")
    if args.plot:
        _comparison_plot(specs, args)
    if args.format == "json":
        clean = {
            n: {k: (json_number(v) if isinstance(v, float) else v) for k, v in m.items()}
            for n, m in results.items()
        }
        sys.stdout.write(json_text(clean if args.compare else clean[next(iter(clean))]))
        return
    sys.stdout.write(_ride_table(results))


def _ride_table(results: dict[str, dict[str, Any]]) -> str:
    """The metrics of each device in aligned columns, then the comfort of each."""
    names = list(results)
    width = max(12, *(len(n) for n in names))

    def row(label: str, unit: str, cells: list[str]) -> str:
        return f"{label:<34} {unit:<6} " + " ".join(f"{c:>{width}}" for c in cells)

    lines = [row("metric", "unit", names)]
    for key in _TABLE_METRICS:
        lines.append(row(key, METRIC_UNITS[key], [format_number(results[n][key]) for n in names]))
    # A negative load is power drawn from the supply, not harvested.
    lines.append(
        row(
            "draws power (mean_power_load < 0)",
            "",
            [format_number(bool(results[n]["mean_power_load"] < 0)) for n in names],
        )
    )
    lines.append(row("stable", "", [format_number(results[n]["stable"]) for n in names]))
    # The comfort bands of ISO 2631-1 overlap ("uncomfortable / very
    # uncomfortable"): too long for a column, so one line per device.
    lines.append("comfort (ISO 2631-1), from weighted_body_acceleration_rms:")
    lines += [f"  {n:<{width}}  {results[n]['comfort'] or '-'}" for n in names]
    for n in names:
        corners = results[n].get("corners")
        if corners:
            # A full car's table rows are its front left corner's: each
            # corner's own follow.
            lines.append(f"per corner, {n} (the rows above give the front left's):")
            lines.append(row("metric", "unit", list(corners)))
            for key in CORNER_METRICS:
                unit = METRIC_UNITS.get(key, "-")
                lines.append(row(key, unit, [format_number(c[key]) for c in corners.values()]))
    return "\n".join(lines) + "\n"


def _comparison_plot(specs: list[str], args: argparse.Namespace) -> None:
    """Bode plots of the body-acceleration transmissibility of every compared device."""
    output = check_new_file(args.plot, args.force, (".png", ".svg", ".pdf"))
    f = frequency_grid(0.1, 100.0, 600)
    curves, labels = [], []
    for spec in specs:
        model = _model(spec.strip(), args, compared=True)
        values = transmissibility(model, "body_acceleration", f, args.speed)
        curves.append(FrequencyResponse(f, values, "body_acceleration", "m/s^2 per m"))
        labels.append(model.label)
    title = f"Body acceleration per road displacement, {args.vehicle}"
    write_bytes(
        output, figure_bytes(bode(curves, labels, title).figure, output.suffix[1:]), args.force
    )
    note(args, f"Bode plot of the body acceleration per road displacement written to {output}")


def _transmissibility(args: argparse.Namespace) -> None:
    check_format_output(args)
    model = _model(args.device, args)
    if any(model.lags) and args.speed is None:
        raise InputError(
            f"--vehicle {args.vehicle}: its rear wheels meet the road later, so its "
            "transmissibility depends on the speed: give --speed V [m/s]"
        )
    f = frequencies(args)
    values = transmissibility(model, args.quantity, f, args.speed)
    # Phase on the branch of the lowest frequency's principal value, unwrapped.
    phase = np.degrees(np.unwrap(np.angle(values)))
    if args.format == "json":
        header = {
            "device": model.label,
            "quantity": args.quantity,
            "unit": f"{QUANTITIES[args.quantity]} per m",
        }
        emit(response_to_json(f, values, phase, header), args, f"{args.quantity} transmissibility")
        return
    emit(response_to_csv(f, values, phase), args, f"{args.quantity} transmissibility")


def add_vehicle(parser: argparse.ArgumentParser) -> None:
    """Add the required ``--vehicle PRESET|FILE`` of the vehicle commands.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.

    """
    parser.add_argument(
        "--vehicle",
        required=True,
        metavar="PRESET|FILE",
        help=(
            f"quarter-car preset ({', '.join(QUARTER_CARS)}), half-car preset "
            f"({', '.join(HALF_CARS)}), full-car preset ({', '.join(FULL_CARS)}) or TOML file"
        ),
    )


def road_class(text: str) -> str:
    """Read an ISO 8608 road class (``A`` to ``H``, either case).

    Parameters
    ----------
    text : str
        The option's value.

    Returns
    -------
    str
        The class, upper case.

    Raises
    ------
    argparse.ArgumentTypeError
        For anything else.

    """
    if text.upper() not in CLASSES or len(text) != 1:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not an ISO 8608 class ({', '.join(CLASSES)})"
        )
    return text.upper()


def _add_common(p: argparse.ArgumentParser) -> None:
    add_vehicle(p)
    p.add_argument(
        "--law",
        choices=LAWS,
        default=Default("viscous"),
        help="control law of the absorber's machine (default viscous)",
    )
    p.add_argument(
        "--c-a", type=number, default=Default(0.0), metavar="X", help="law gain c_a [N s/m]"
    )
    p.add_argument(
        "--closure",
        choices=CLOSURES,
        default=Default("free-end"),
        help="speed the viscous law feeds back (default free-end)",
    )
    p.add_argument(
        "--alpha",
        type=number,
        default=Default(0.5),
        metavar="A",
        help="hybrid blend: 1 skyhook, 0 groundhook (default 0.5)",
    )
    p.add_argument(
        "--machine", metavar="FILE", help="machine TOML file: current loop (or shunt with --r-ext)"
    )
    p.add_argument("--r-ext", type=number, metavar="OHM", help="shunt resistance [ohm]")


def _ride_arguments(p: Parser) -> None:
    p.add_argument(
        "device",
        metavar="DEVICE",
        help=f"{DEVICE_HELP}, 'none' (passive car only) or 'ideal' (ideal actuator)",
    )
    _add_common(p)
    p.add_argument(
        "--road-class",
        type=road_class,
        required=True,
        metavar="A..H",
        help=f"ISO 8608 road class ({', '.join(CLASSES)}; A is the smoothest)",
    )
    p.add_argument("--speed", type=number, required=True, metavar="V", help="vehicle speed [m/s]")
    p.add_argument(
        "--coherence",
        choices=COHERENCES,
        default="identical",
        help="a full car's left and right tracks: identical (default), independent, or "
        "isotropic (Dodds and Robson's coherence, falling with wavenumber times track)",
    )
    p.add_argument(
        "--modal-skyhook",
        type=numbers(3, "C_HEAVE,C_PITCH,C_ROLL"),
        metavar="CH,CP,CR",
        help="a full car's modal skyhook: heave [N s/m], pitch and roll [N m s/rad] gains, "
        "shared by the four corners",
    )
    p.add_argument(
        "--seat",
        type=numbers(3, "X,Y,Z"),
        metavar="X,Y,Z",
        help="a full car's seat [m]: forward and left of the centre of gravity, height above "
        "the ground; its ISO 2631-1 weighted vertical (Wk) and lateral (Wd) accelerations "
        "join other_rms",
    )
    p.add_argument(
        "--compare",
        metavar="D1,D2,...",
        help="compare several devices (none, ideal, presets, files)",
    )
    p.add_argument(
        "--plot", metavar="FILE", help="also write Bode plots of the devices' transmissibilities"
    )
    p.add_argument("--force", action="store_true", help="overwrite the --plot FILE")
    p.add_argument(
        "--controller",
        metavar="CTRL.toml",
        help="a controller file (emdamper control --output) commanding the element(s)",
    )
    p.add_argument(
        "--format", choices=("table", "json"), default="table", help="table (default) or JSON"
    )
    p.set_defaults(handler=_ride)
    p.epilog = examples(
        "emdamper ride rot --vehicle passenger --road-class C --speed 20 --c-a 1000",
        "emdamper ride rot --vehicle passenger-half --road-class B --speed 25 --law skyhook "
        "--c-a 2000",
        "emdamper ride none --vehicle matlab --road-class C --speed 20 "
        "--compare none,ideal,eha,rot --c-a 1000",
        "emdamper ride eha --vehicle passenger-full --road-class C --speed 20 --law skyhook "
        "--c-a 1500 --coherence isotropic --format json",
    )


def _transmissibility_arguments(p: Parser) -> None:
    add_device(p)
    _add_common(p)
    p.add_argument(
        "--quantity",
        choices=tuple(QUANTITIES),
        required=True,
        help="the response per metre of road: " + ", ".join(QUANTITIES),
    )
    p.add_argument(
        "--speed",
        type=number,
        metavar="V",
        help="vehicle speed [m/s]: a half car's front-to-rear delay (required for a half car)",
    )
    add_frequencies(p)
    p.add_argument("--format", choices=("csv", "json"), default="csv", help="CSV (default) or JSON")
    p.add_argument("--output", metavar="FILE", help="write to FILE instead of standard output")
    p.add_argument("--force", action="store_true", help="overwrite FILE")
    p.set_defaults(handler=_transmissibility)
    p.epilog = examples(
        "emdamper transmissibility rot --vehicle matlab --quantity body_acceleration --c-a 1000",
        "emdamper transmissibility eha --vehicle passenger-half --quantity suspension_deflection "
        "--speed 20 --output deflection.csv",
    )


_ARGUMENTS = {"ride": _ride_arguments, "transmissibility": _transmissibility_arguments}


def arguments(command: str, parser: Parser) -> None:
    """Add the arguments and the handler of ``ride`` or ``transmissibility``.

    Parameters
    ----------
    command : str
        ``ride`` or ``transmissibility``.
    parser : Parser
        The command's parser.

    """
    _ARGUMENTS[command](parser)
