"""Time-domain commands: ``simulate`` and ``dyno``."""

from __future__ import annotations

import argparse
import csv
import io
import math
import sys
from typing import Any

from emdamper.cli.common import (
    Parser,
    Progress,
    add_device,
    add_law,
    check_new_file,
    examples,
    note,
    number,
    numbers,
    seed,
)
from emdamper.comparison import json_text
from emdamper.errors import InputError
from emdamper.io import check_output_directory, load_device, write_files, write_text
from emdamper.io.machines import read_machine
from emdamper.io.records import read_record, simulation_to_csv
from emdamper.machine import Machine
from emdamper.plotting import dyno_loops, figure_files
from emdamper.simulation.absorber import SUMMARY_UNITS, simulate
from emdamper.simulation.discretization import HOLDS
from emdamper.simulation.dyno import DynoResult, dyno
from emdamper.simulation.engine import Limits
from emdamper.simulation.signals import Record, band_limited_noise, sine, step, sweep

__all__ = ["arguments"]


def _add_machine(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--machine", metavar="FILE", help="machine TOML file (current loop, or shunt with --r-ext)"
    )
    parser.add_argument(
        "--mode",
        choices=("ideal", "current", "shunt"),
        help="machine representation (default: ideal; current with --machine; shunt with --r-ext)",
    )
    parser.add_argument(
        "--r-ext",
        type=number,
        metavar="OHM",
        help="shunt resistance [ohm] across the machine's terminals",
    )
    parser.add_argument(
        "--force-limit", type=number, default=math.inf, metavar="N", help="actuator force limit [N]"
    )
    parser.add_argument(
        "--power-limit", type=number, default=math.inf, metavar="W", help="drive power limit [W]"
    )
    parser.add_argument(
        "--coulomb",
        type=number,
        default=0.0,
        metavar="N",
        help="Coulomb friction [N] on the equivalent mass",
    )
    parser.add_argument(
        "--coulomb-speed",
        type=number,
        default=1e-3,
        metavar="V",
        help="friction regularisation speed [m/s] (default 1e-3)",
    )


def _machine_options(args: argparse.Namespace) -> dict[str, Any]:
    machine: Machine | None = read_machine(args.machine) if args.machine else None
    mode = args.mode or ("shunt" if args.r_ext is not None else "current" if machine else "ideal")
    if mode != "ideal" and machine is None:
        raise InputError(f"--mode {mode} needs --machine FILE")
    if mode == "shunt" and args.r_ext is None:
        raise InputError("--mode shunt needs --r-ext OHM")
    limits = Limits(
        force=args.force_limit,
        power=args.power_limit,
        coulomb=args.coulomb,
        coulomb_speed=args.coulomb_speed,
    )
    return {"machine": machine, "mode": mode, "R_ext": args.r_ext, "limits": limits}


def _record(args: argparse.Namespace) -> Record:
    if args.input:
        return read_record(args.input)
    if args.duration is None or args.dt is None:
        raise InputError("a synthetic input needs --duration T and --dt DT [s]")
    if args.sine:
        return sine(args.sine[0], args.sine[1], args.duration, args.dt)
    if args.sweep:
        return sweep(args.sweep[0], args.sweep[1], args.sweep[2], args.duration, args.dt)
    if args.noise:
        rms, f_low, f_high = args.noise
        return band_limited_noise(rms, f_low, f_high, args.duration, args.dt, seed=args.seed)
    return step(args.step, 0.0, args.duration, args.dt)


def _summary_text(summary: dict[str, Any], fmt: str) -> str:
    if fmt == "json":
        return json_text({k: float(v) for k, v in summary.items()})
    return "".join(
        f"{k:<20} {float(v):>14.6g}  {SUMMARY_UNITS.get(k, '')}\n" for k, v in summary.items()
    )


def _simulate(args: argparse.Namespace) -> None:
    device = load_device(args.device)
    output = check_new_file(args.output, args.force, (".csv",)) if args.output else None
    options = _machine_options(args)
    record = _record(args)
    progress = Progress("simulate", args.quiet)
    run = simulate(
        device.parameters,
        record.time,
        velocity=record.velocity,
        displacement=record.displacement if record.velocity is None else None,
        actuator_force=record.actuator_force,
        c_a=args.c_a,
        closure=args.closure,
        hold=args.hold,
        progress=progress.fraction,
        **options,
    )
    progress.close()
    if output is not None:
        write_text(output, simulation_to_csv(run), args.force)
        note(args, f"time histories ({run.time.size} samples) written to {output}")
    sys.stdout.write(_summary_text(run.summary(), args.format))


def _dyno_files(result: DynoResult, name: str) -> dict[str, bytes]:
    rows = result.table()
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows({k: repr(v) for k, v in row.items()} for row in rows)
    figure = dyno_loops(
        result, f"{name}: dynamometer loops, amplitude {1e3 * result.amplitude:g} mm"
    )
    return {
        "dyno.csv": buffer.getvalue().encode(),
        "dyno.json": json_text(rows).encode(),
        **{f"dyno_loops.{fmt}": data for fmt, data in figure_files(figure, ("png", "svg")).items()},
    }


def _dyno(args: argparse.Namespace) -> None:
    device = load_device(args.device)
    if args.output:
        check_output_directory(args.output, args.force)
    options = _machine_options(args)
    result = dyno(
        device.parameters, args.amplitude, args.frequencies, args.c_a, args.closure, **options
    )
    if args.output:
        files = _dyno_files(result, device.name)
        write_files(args.output, files, args.force)
        note(args, f"loops and table written to {args.output}/ ({', '.join(files)})")
    rows = result.table()
    if args.format == "json":
        sys.stdout.write(json_text(rows))
        return
    header = (
        f"{'frequency_hz':>14} {'peak_velocity':>14} {'peak_force':>14} {'energy_per_cycle':>17}\n"
    )
    units = f"{'[Hz]':>14} {'[m/s]':>14} {'[N]':>14} {'[J]':>17}\n"
    body = "".join(
        f"{r['frequency_hz']:>14.6g} {r['peak_velocity']:>14.6g} "
        f"{r['peak_force']:>14.6g} {r['energy_per_cycle']:>17.6g}\n"
        for r in rows
    )
    sys.stdout.write(header + units + body)


def _simulate_arguments(p: Parser) -> None:
    add_device(p)
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument(
        "--input",
        metavar="FILE.csv",
        help="record: time [s], velocity [m/s] or displacement [m], optional actuator_force [N]",
    )
    source.add_argument(
        "--sine",
        type=numbers(2, "AMPLITUDE [m],FREQ [Hz]"),
        metavar="AMPLITUDE,FREQ",
        help="displacement amplitude [m] and frequency [Hz], from rest",
    )
    source.add_argument(
        "--sweep",
        type=numbers(3, "AMPLITUDE [m],F0 [Hz],F1 [Hz]"),
        metavar="AMPLITUDE,F0,F1",
        help="logarithmic displacement sweep",
    )
    source.add_argument(
        "--noise",
        type=numbers(3, "RMS [m/s],F_LOW [Hz],F_HIGH [Hz]"),
        metavar="RMS,F_LOW,F_HIGH",
        help="band-limited random speed",
    )
    source.add_argument("--step", type=number, metavar="SPEED", help="a speed step [m/s] at t = 0")
    p.add_argument("--duration", type=number, metavar="T", help="length of a synthetic record [s]")
    p.add_argument("--dt", type=number, metavar="DT", help="step of a synthetic record [s]")
    p.add_argument("--seed", type=seed, default=0, help="seed of --noise, >= 0 (default 0)")
    p.add_argument(
        "--hold", choices=HOLDS, default="foh", help="input hold between samples (default foh)"
    )
    add_law(p)
    _add_machine(p)
    p.add_argument(
        "--output", metavar="FILE.csv", help="write the time histories (columns with units)"
    )
    p.add_argument("--force", action="store_true", help="overwrite FILE.csv")
    p.add_argument(
        "--format",
        choices=("table", "json"),
        default="table",
        help="summary format (default table)",
    )
    p.set_defaults(handler=_simulate)
    p.epilog = examples(
        "emdamper simulate rot --sine 0.01,2 --duration 3 --dt 1e-4",
        "emdamper simulate eha --noise 0.2,0.5,50 --duration 10 --dt 1e-3 --output eha.csv",
    )


def _dyno_arguments(p: Parser) -> None:
    add_device(p)
    p.add_argument(
        "--amplitude",
        type=number,
        required=True,
        metavar="X",
        help="displacement amplitude [m] (half the stroke)",
    )
    p.add_argument(
        "--frequencies",
        type=number,
        nargs="+",
        required=True,
        metavar="F",
        help="test frequencies [Hz]",
    )
    add_law(p)
    _add_machine(p)
    p.add_argument(
        "--output", metavar="DIR", help="write loops (PNG, SVG) and the table (CSV, JSON) here"
    )
    p.add_argument("--force", action="store_true", help="write into a non-empty DIR")
    p.add_argument(
        "--format", choices=("table", "json"), default="table", help="table (default) or JSON"
    )
    p.set_defaults(handler=_dyno)
    p.epilog = examples(
        "emdamper dyno eha --amplitude 0.005 --frequencies 1 2 5 10",
        "emdamper dyno rot --amplitude 0.01 --frequencies 0.5 1 2 --output rot-dyno",
    )


_ARGUMENTS = {"simulate": _simulate_arguments, "dyno": _dyno_arguments}


def arguments(command: str, parser: Parser) -> None:
    """Add the arguments and the handler of ``simulate`` or ``dyno``.

    Parameters
    ----------
    command : str
        ``simulate`` or ``dyno``.
    parser : Parser
        The command's parser.

    """
    _ARGUMENTS[command](parser)
