"""The design-study command: ``study``, a study file run into a Zarr store."""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from emdamper.cli.common import Parser, Progress, examples, note
from emdamper.comparison import json_text
from emdamper.errors import InputError
from emdamper.io.files import check_output_directory, write_files
from emdamper.study.report import front, report_files
from emdamper.study.run import run_study
from emdamper.study.spec import read_study, study_from_toml

__all__ = ["arguments"]

# Bytes each design takes in the store per metric (float64), before compression.
_BYTES = 8


def _study(args: argparse.Namespace) -> None:
    study = read_study(args.study)
    output = Path(args.output)
    if output.exists() and not args.resume:
        raise InputError(
            f"--output {str(output)!r} exists: resume it (--resume) or choose another; nothing "
            "was written"
        )
    if not output.parent.is_dir():
        raise InputError(f"--output {str(output)!r}: its directory does not exist")
    # Before any work: the results must fit on the disk.
    need = study.space.size * len(study.metrics) * _BYTES
    free = shutil.disk_usage(output.parent).free
    if need > free:
        raise InputError(
            f"the study's {study.space.size:.3g} designs need about {need / 1e9:.3g} GB and "
            f"{str(output.parent)!r} has {free / 1e9:.3g} GB free: shrink the design space"
        )
    progress = Progress("study", args.quiet)
    progress.message(f"{study.space.size} designs, {len(study.metrics)} metrics each")
    results = run_study(
        study,
        output,
        chunk=args.chunk,
        resume=args.resume,
        progress=lambda done, total: progress.fraction(done / total),
        scheduler=args.scheduler,
    )
    progress.close()
    note(args, f"results of {study.space.size} designs written to {output}")
    summary = {
        "designs": study.space.size,
        "dimensions": dict(results.sizes),
        "metrics": list(study.metrics),
        "store": str(output),
    }
    if args.format == "json":
        sys.stdout.write(json_text(summary))
        return
    axes = ", ".join(f"{k} ({v})" for k, v in results.sizes.items())
    sys.stdout.write(
        f"{summary['designs']} designs over {axes}\nmetrics: {', '.join(study.metrics)}\n"
        f"store: {output}\n"
    )


def _report(args: argparse.Namespace) -> None:
    import xarray as xr

    store = Path(args.results)
    check_output_directory(args.output, args.force)
    if not store.is_dir():
        raise InputError(f"{str(store)!r} is no study's results (a Zarr store directory)")
    results = xr.open_zarr(store, consolidated=False)
    if "study" not in results.attrs:
        raise InputError(f"{str(store)!r} holds no study file in its attributes")
    base = results.attrs.get("base") or None
    source = f"{results.attrs.get('name', store.stem)}.toml"  # its name, as when it ran
    study = study_from_toml(results.attrs["study"], source, Path(base) if base else None)
    objectives = tuple(args.pareto.split(",")) if args.pareto else None
    found = front(study, results, objectives)
    files = report_files(study, results, found)
    write_files(args.output, files, args.force)
    note(args, f"front, map and best designs written to {args.output}/ ({', '.join(files)})")
    sys.stdout.write(
        f"{found.feasible} of {found.total} designs feasible, {len(found.rows)} on the front "
        f"over {', '.join(found.objectives)}\n"
    )


def _report_arguments(p: Parser) -> None:
    p.add_argument("results", metavar="RESULTS.zarr", help="a finished study's store")
    p.add_argument(
        "--pareto",
        metavar="OBJ1,OBJ2",
        help="the objectives (metrics, -NAME to maximise); the study's own by default",
    )
    p.add_argument("--output", required=True, metavar="DIR", help="the report's directory")
    p.add_argument("--force", action="store_true", help="write into a DIR that is not empty")
    p.set_defaults(handler=_report)
    p.epilog = examples(
        "emdamper study-report damping.zarr --output damping-report",
        "emdamper study-report damping.zarr --pareto weighted_body_acceleration_rms,"
        "-mean_power_harvestable --output harvest",
    )


def arguments(command: str, parser: Parser) -> None:
    """Add the arguments and the handler of ``study`` or ``study-report``.

    Parameters
    ----------
    command : str
        ``study`` or ``study-report``.
    parser : Parser
        The command's parser.

    """
    if command == "study-report":
        _report_arguments(parser)
        return
    p = parser
    p.add_argument(
        "study",
        metavar="STUDY.toml",
        help="the study file (device, vehicle, law, road, variables, ...)",
    )
    p.add_argument(
        "--output", required=True, metavar="RESULTS.zarr", help="the Zarr store to write"
    )
    p.add_argument("--resume", action="store_true", help="continue a stopped study in --output")
    p.add_argument(
        "--scheduler",
        metavar="local:N|tcp://HOST:PORT",
        help="run the chunks on a Dask cluster: a LocalCluster of N workers started here, or "
        "an existing one (in process by default)",
    )
    p.add_argument(
        "--chunk",
        type=int,
        default=4096,
        metavar="N",
        help="about N designs per chunk, each saved as it finishes (default 4096)",
    )
    p.add_argument(
        "--format",
        choices=("table", "json"),
        default="table",
        help="summary as a table (default) or JSON",
    )
    p.set_defaults(handler=_study)
    p.epilog = examples(
        "emdamper study damping.toml --output damping.zarr",
        "emdamper study damping.toml --output damping.zarr --resume",
        "emdamper study damping.toml --output damping.zarr --scheduler local:2",
    )
