"""Identification commands: ``fit``, ``fit-machine`` and ``synth``."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from emdamper.cli.common import (
    DEVICE_HELP,
    Default,
    Parser,
    add_device,
    check_new_file,
    examples,
    note,
    number,
    refuse_given,
    seed,
)
from emdamper.comparison import json_number, json_text
from emdamper.device import Device
from emdamper.errors import InputError
from emdamper.frequency import frequency_grid
from emdamper.identification.electrical_fit import ElectricalFit, fit_electrical
from emdamper.identification.fitting import FitResult
from emdamper.identification.frequency_fit import fit_frequency
from emdamper.identification.spectra import records_data
from emdamper.identification.synthesis import (
    synthesize_dyno,
    synthesize_frequency,
    synthesize_record,
)
from emdamper.identification.time_fit import fit_time
from emdamper.io import (
    check_output_directory,
    device_to_toml,
    load_device,
    write_bytes,
    write_files,
    write_text,
)
from emdamper.io.machines import read_machine
from emdamper.io.measurements import frequency_data_to_csv, read_frequency_data
from emdamper.io.records import read_record, record_to_csv
from emdamper.network import CLOSURES
from emdamper.parameters import FIELDS
from emdamper.plotting import figure_bytes, fit_plot
from emdamper.simulation.signals import band_limited_noise

__all__ = ["arguments"]


def _fix(text: str) -> tuple[str, float]:
    name, _, value = text.partition("=")
    if not _ or name.strip() not in FIELDS:
        raise argparse.ArgumentTypeError(
            f"{text!r} must be NAME=VALUE with NAME one of {', '.join(FIELDS)}"
        )
    try:
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: {value!r} is not a number") from None


def _uncertainty_json(
    errors: dict[str, float], intervals: dict[str, tuple[float, float]]
) -> dict[str, Any]:
    # Infinite bounds (an undetermined parameter) become JSON-safe strings.
    return {
        "standard_errors": {k: json_number(v) for k, v in errors.items()},
        "confidence_95": {k: [json_number(a), json_number(b)] for k, (a, b) in intervals.items()},
    }


def _json(result: FitResult) -> dict[str, Any]:
    # c_1 of a rigid fit is written as the string "inf" (JSON has no infinity).
    return {
        "model": result.model,
        "parameters": {k: json_number(float(v)) for k, v in result.parameters.as_dict().items()},
        **_uncertainty_json(result.standard_errors, result.confidence_95),
        "identifiable": result.identifiable,
        "reasons": result.reasons,
        # Of the fitted log-parameters, rows and columns in the order of "fitted".
        "fitted": list(result.fitted),
        "correlation": [[json_number(float(x)) for x in row] for row in result.correlation],
        "residual_rms": result.residual_rms,
        "aic": result.aic,
        "points": result.points,
        "uncertainty_basis": result.uncertainty_basis,
    }


def _table(result: FitResult) -> str:
    lines = [
        f"model: {result.model} (AIC {', '.join(f'{k} {v:.6g}' for k, v in result.aic.items())})"
    ]
    lines.append(f"{'parameter':<10} {'value':>13} {'std. error':>12} {'95 % interval':>29}  unit")
    for name, (unit, *_) in FIELDS.items():
        value = float(getattr(result.parameters, name))
        low, high = result.confidence_95[name]
        mark = "" if result.identifiable[name] else f"  NOT IDENTIFIABLE: {result.reasons[name]}"
        error = result.standard_errors[name]
        lines.append(
            f"{name:<10} {value:>13.6g} {error:>12.3g} {low:>14.6g} {high:>14.6g}  {unit}{mark}"
        )
    lines.append(f"residual RMS {result.residual_rms:.3g} over {result.points} points")
    lines.append(f"the intervals assume {result.uncertainty_basis}")
    return "\n".join(lines) + "\n"


def _fit(args: argparse.Namespace) -> None:
    if args.quantity != "c_t":
        refuse_given(
            args,
            {"c_a": "--c-a", "closure": "--closure"},
            f"--quantity {args.quantity} data do not depend on the damping law (c_t data do)",
        )
    output = check_new_file(args.output, args.force, (".toml",)) if args.output else None
    plot = (
        check_new_file(args.plot, args.force, (".png", ".svg", ".pdf"), "--plot")
        if args.plot
        else None
    )
    if args.quantity == "time":
        # Records: phasors of sinusoidal tests, or the simulated force fitted
        # to the measured one (emdamper.identification.time_fit); the plot shows the H_v
        # the records give.
        records = [read_record(path) for path in args.data]
        result = fit_time(records, args.model, dict(args.fix or []), route=args.route)
        data = records_data(records)
    else:
        data = [
            read_frequency_data(path, args.quantity, args.c_a, args.closure) for path in args.data
        ]
        result = fit_frequency(data, args.model, dict(args.fix or []))
    if output is not None:
        flagged = [n for n, ok in result.identifiable.items() if not ok]
        caveat = f" Not identifiable from the data: {', '.join(flagged)}." if flagged else ""
        device = Device(
            name=output.stem,
            parameters=result.parameters,
            description=f"Fitted ({result.model}) to {', '.join(args.data)}.{caveat}",
        )
        write_text(output, device_to_toml(device), args.force)
        note(args, f"fitted device written to {output}")
    if plot is not None:
        figure = fit_plot(data, result)
        write_bytes(plot, figure_bytes(figure, plot.suffix.lower().lstrip(".")), args.force)
        note(args, f"plot of the data over the fit written to {plot}")
    sys.stdout.write(json_text(_json(result)) if args.format == "json" else _table(result))


def _machine_json(result: ElectricalFit) -> dict[str, Any]:
    return {
        "mode": result.mode,
        "values": {k: json_number(v) for k, v in result.values.items()},
        "units": result.units(),
        **_uncertainty_json(result.standard_errors, result.confidence_95),
        "identifiable": result.identifiable,
        "reasons": result.reasons,
        "residual_rms": result.residual_rms,
    }


def _fit_machine(args: argparse.Namespace) -> None:
    device = load_device(args.device)
    tau_m = args.tau_m
    if args.machine is not None:
        # The machine file gives the transmission; its constants are what we measure.
        if tau_m is not None:
            raise InputError("give --tau-m or --machine, not both")
        tau_m = read_machine(args.machine).tau_m
    records = [read_record(path) for path in args.data]
    result = fit_electrical(
        records, device.parameters, args.mode, args.r_ext, tau_m, args.assume_equal
    )
    if args.format == "json":
        sys.stdout.write(json_text(_machine_json(result)))
        return
    units = result.units()
    lines = [f"machine: {result.mode}"]
    lines.append(f"{'constant':<12} {'value':>13} {'std. error':>12} {'95 % interval':>29}  unit")
    for name, value in result.values.items():
        low, high = result.confidence_95[name]
        reason = result.reasons.get(name, "")
        mark = (
            f"  NOT IDENTIFIABLE: {reason}"
            if not result.identifiable[name]
            else (f"  ({reason})" if reason else "")
        )
        error = result.standard_errors[name]
        lines.append(
            f"{name:<12} {value:>13.6g} {error:>12.3g} {low:>14.6g} {high:>14.6g}  "
            f"{units[name]}{mark}"
        )
    rms = ", ".join(f"{k} {v:.3g}" for k, v in result.residual_rms.items())
    lines.append(f"relative residual RMS: {rms}")
    sys.stdout.write("\n".join(lines) + "\n")


_SYNTH_GRID: dict[str, tuple[float, float, int]] = {
    "frequency": (0.1, 1000.0, 200),
    "dyno": (0.5, 40.0, 12),
    "random": (0.5, 200.0, 0),
}


def _refuse_what_the_kind_does_not_use(args: argparse.Namespace) -> None:
    kind = f"--kind {args.kind}"
    if args.kind != "frequency":
        refuse_given(
            args,
            {"quantity": "--quantity", "c_a": "--c-a", "closure": "--closure"},
            f"{kind} writes records of motion and force, not a response (--kind frequency)",
        )
    elif args.quantity != "c_t":
        refuse_given(
            args,
            {"c_a": "--c-a", "closure": "--closure"},
            f"--quantity {args.quantity} does not depend on the damping law (only c_t does)",
        )
    if args.kind != "dyno":
        refuse_given(
            args, {"amplitude": "--amplitude"}, f"the stroke is for --kind dyno (this is {kind})"
        )
    if args.kind != "random":
        refuse_given(
            args,
            {"rms": "--rms", "duration": "--duration"},
            f"the speed RMS and the record length are for --kind random (this is {kind})",
        )
    elif args.points is not None:
        raise InputError("--points does not apply: --kind random writes one record, no grid")


def _synth(args: argparse.Namespace) -> None:
    _refuse_what_the_kind_does_not_use(args)
    lo, hi, n = _SYNTH_GRID[args.kind]
    f_min = lo if args.f_min is None else args.f_min
    f_max = hi if args.f_max is None else args.f_max
    if args.kind == "dyno":
        # One record per frequency, in a new directory written all or nothing.
        check_output_directory(args.output, args.force)
        f = frequency_grid(f_min, f_max, n if args.points is None else args.points)
        device = load_device(args.device)
        records = synthesize_dyno(device.parameters, args.amplitude, f, args.noise, args.seed)
        width = len(str(len(records)))
        files = {
            f"dyno_{i + 1:0{width}d}.csv": record_to_csv(r).encode() for i, r in enumerate(records)
        }
        write_files(args.output, files, args.force)
        note(args, f"{len(files)} dyno records of {device.name} written to {args.output}/")
        return
    output = check_new_file(args.output, args.force, (".csv",))
    device = load_device(args.device)
    if args.kind == "random":
        # One broadband record: band-limited speed noise over the band,
        # sampled at ten times its top frequency.
        motion = band_limited_noise(
            args.rms, f_min, f_max, args.duration, 1.0 / (10.0 * f_max), args.seed
        )
        record = synthesize_record(device.parameters, motion, args.noise, args.seed + 1)
        write_text(output, record_to_csv(record), args.force)
        what = f"a random-speed record of {device.name} ({record.time.size} samples)"
        note(args, f"{what} written to {output}")
        return
    f = frequency_grid(f_min, f_max, n if args.points is None else args.points)
    data = synthesize_frequency(
        device.parameters, args.quantity, f, args.noise, args.seed, args.c_a, args.closure
    )
    write_text(output, frequency_data_to_csv(data), args.force)
    note(args, f"{args.quantity} of {device.name} at {f.size} frequencies written to {output}")


def _fit_arguments(p: Parser) -> None:
    p.add_argument(
        "data",
        nargs="+",
        metavar="DATA.csv",
        help="frequency-response measurements, or time records with --quantity time",
    )
    p.add_argument(
        "--quantity",
        choices=("H_v", "c_t", "H_a", "time"),
        required=True,
        help="what the files hold: a response (H_v, c_t, H_a) or time records (time)",
    )
    p.add_argument(
        "--c-a", type=number, default=Default(0.0), metavar="X", help="c_a of c_t data [N s/m]"
    )
    p.add_argument(
        "--closure",
        choices=CLOSURES,
        default=Default("free-end"),
        help="closure of c_t data (default free-end)",
    )
    p.add_argument(
        "--model",
        choices=("auto", "leaky", "rigid"),
        default="auto",
        help="leaky (finite c_1), rigid (c_1 = inf) or auto: the one of lower AIC (default)",
    )
    p.add_argument(
        "--fix", type=_fix, nargs="+", metavar="NAME=VALUE", help="hold parameters at SI values"
    )
    p.add_argument("--output", metavar="FITTED.toml", help="write the fitted device file")
    p.add_argument("--plot", metavar="FILE", help="data over the fit, a Bode plot (.png/.svg/.pdf)")
    p.add_argument("--force", action="store_true", help="overwrite FITTED.toml and FILE")
    p.add_argument(
        "--format", choices=("table", "json"), default="table", help="table (default) or JSON"
    )
    p.add_argument(
        "--route",
        choices=("auto", "direct", "frequency"),
        default="auto",
        help="time records: phasors of sine tests, or the simulated force (auto: by the records)",
    )
    p.set_defaults(handler=_fit)
    p.epilog = examples(
        "emdamper synth rot --noise 0.02 --output rot-hv.csv",
        "emdamper fit rot-hv.csv --quantity H_v --output fitted.toml --plot fit.png",
    )


def _fit_machine_arguments(p: Parser) -> None:
    p.add_argument("device", metavar="DEVICE", help=f"the fitted device: {DEVICE_HELP}")
    p.add_argument(
        "data",
        nargs="+",
        metavar="RECORD.csv",
        help="time records with current [A] (and voltage [V] in current mode)",
    )
    p.add_argument(
        "--mode",
        choices=("current", "shunt"),
        default="current",
        help="current: driven with measured voltage; shunt: across --r-ext (default current)",
    )
    p.add_argument("--r-ext", type=number, metavar="OHM", help="shunt resistance [ohm]")
    p.add_argument("--tau-m", type=number, metavar="M_PER_RAD", help="transmission [m/rad]")
    p.add_argument("--machine", metavar="FILE", help="machine TOML file: its tau_m is used")
    p.add_argument(
        "--assume-equal", action="store_true", help="shunt: take k_e = k_t (SI) for K_e, R, L"
    )
    p.add_argument(
        "--format", choices=("table", "json"), default="table", help="table (default) or JSON"
    )
    p.set_defaults(handler=_fit_machine)
    p.epilog = examples(
        "emdamper fit-machine fitted.toml run1.csv run2.csv --tau-m 0.0127",
        "emdamper fit-machine rot shunt1.csv --mode shunt --r-ext 2.5 --machine motor.toml",
    )


def _synth_arguments(p: Parser) -> None:
    add_device(p)
    p.add_argument(
        "--kind",
        choices=("frequency", "dyno", "random"),
        default="frequency",
        help="a response CSV (default), dyno records (a directory) or one random-speed record",
    )
    p.add_argument(
        "--quantity",
        choices=("H_v", "c_t", "H_a"),
        default=Default("H_v"),
        help="the response of --kind frequency (default H_v)",
    )
    p.add_argument(
        "--c-a", type=number, default=Default(0.0), metavar="X", help="c_a of c_t [N s/m]"
    )
    p.add_argument(
        "--closure",
        choices=CLOSURES,
        default=Default("free-end"),
        help="closure of c_t (default free-end)",
    )
    p.add_argument(
        "--noise", type=number, default=0.0, metavar="R", help="relative RMS noise (default 0)"
    )
    p.add_argument("--seed", type=seed, default=0, help="seed of the noise, >= 0 (default 0)")
    p.add_argument("--f-min", type=number, metavar="F", help="[Hz] (0.1; dyno, random 0.5)")
    p.add_argument("--f-max", type=number, metavar="F", help="[Hz] (1000; dyno 40; random 200)")
    p.add_argument("--points", type=int, metavar="N", help="frequencies (200; dyno 12)")
    p.add_argument(
        "--amplitude",
        type=number,
        default=Default(0.005),
        metavar="X",
        help="dyno: stroke/2 [m] (default 0.005)",
    )
    p.add_argument(
        "--rms",
        type=number,
        default=Default(0.1),
        metavar="V",
        help="random: speed RMS [m/s] (default 0.1)",
    )
    p.add_argument(
        "--duration",
        type=number,
        default=Default(20.0),
        metavar="T",
        help="random: length [s] (step 1/(10 f_max))",
    )
    p.add_argument(
        "--output", required=True, metavar="DATA.csv|DIR", help="a CSV; for dyno a directory"
    )
    p.add_argument("--force", action="store_true", help="overwrite the CSV, or write into DIR")
    p.set_defaults(handler=_synth)
    p.epilog = examples(
        "emdamper synth eha --noise 0.01 --seed 3 --output eha-hv.csv",
        "emdamper synth rot --kind dyno --amplitude 0.005 --output rot-dyno",
        "emdamper synth rot --kind random --rms 0.1 --duration 5 --output rot-random.csv",
    )


_ARGUMENTS = {
    "fit": _fit_arguments,
    "fit-machine": _fit_machine_arguments,
    "synth": _synth_arguments,
}


def arguments(command: str, parser: Parser) -> None:
    """Add the arguments and the handler of ``fit``, ``fit-machine`` or ``synth``.

    Parameters
    ----------
    command : str
        ``fit``, ``fit-machine`` or ``synth``.
    parser : Parser
        The command's parser.

    """
    _ARGUMENTS[command](parser)
