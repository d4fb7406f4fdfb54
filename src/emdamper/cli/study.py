"""The design-study command: ``study``, a study file run into a Zarr store."""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from emdamper.cli.common import Parser, Progress, examples, note
from emdamper.comparison import json_text
from emdamper.errors import InputError
from emdamper.study.run import run_study
from emdamper.study.spec import read_study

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


def arguments(command: str, parser: Parser) -> None:
    """Add the arguments and the handler of ``study``.

    Parameters
    ----------
    command : str
        ``study``.
    parser : Parser
        The command's parser.

    """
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
