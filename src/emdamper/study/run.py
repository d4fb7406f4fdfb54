"""Running a study in process: chunk by chunk, each saved to a Zarr store as it comes.

The results are an xarray ``Dataset``: one data variable per kept metric
(named as in ``ride --format json``), one dimension and coordinate per
grid variable (named as in the study file), or one dimension ``design``
with each sampled variable as a coordinate along it. Its attributes hold
the study file, the emdamper version and the time the study began.

The designs go in chunks along the first dimension (a whole number of its
rows, about ``chunk`` designs), each on the quarter car's compiled batch
route, grouped by the law's gain and the speed (one value each per batch).
In process by default; with a ``scheduler`` (``local:N`` starts a
``dask.distributed`` LocalCluster of N single-threaded worker processes,
``tcp://HOST:PORT`` joins an existing cluster) each chunk is a task, and
this process writes each result as it arrives: the same numbers, bit for
bit, on every engine.
A chunk's metrics are written first and its ``done`` flag last: a study
stopped at any point (Ctrl-C, a killed process) resumes from the chunks
not flagged, and a chunk is never taken as finished half-written.
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from emdamper._version import __version__
from emdamper.errors import InputError
from emdamper.parameters import Parameters
from emdamper.study.spec import Study
from emdamper.vehicle.loop import Law
from emdamper.vehicle.metrics import ride_metrics
from emdamper.vehicle.quarter_car import build_ride

__all__ = ["evaluate", "run_study"]

Array = NDArray[np.float64]


def _dims(study: Study) -> tuple[str, ...]:
    space = study.space
    return ("design",) if space.kind == "sample" else tuple(v.name for v in space.variables)


def evaluate(study: Study, designs: dict[str, Array]) -> dict[str, Array]:
    """Every kept metric of the given designs, on the compiled batch route.

    Parameters
    ----------
    study : Study
        The study.
    designs : dict of str to numpy.ndarray
        Place -> values [its unit], all of one shape.

    Returns
    -------
    dict of str to numpy.ndarray
        Metric -> values of that shape [its unit] (``stable`` as 0 or 1).

    """
    shape = np.shape(next(iter(designs.values())))
    flat = {k: np.ravel(v) for k, v in designs.items()}
    count = math.prod(shape)
    # The law and the road take one value per batch: group the designs by them.
    keys = np.column_stack(
        [
            flat.get("law.c_a", np.full(count, study.law.gain)),
            flat.get("law.alpha", np.full(count, study.law.alpha)),
            flat.get("road.speed", np.full(count, study.speed)),
        ]
    )
    groups, which = np.unique(keys, axis=0, return_inverse=True)
    results = {name: np.full(count, np.nan) for name in study.metrics}
    base = study.device.parameters
    for g, (c_a, alpha, speed) in enumerate(groups):
        members = np.flatnonzero(which.ravel() == g)
        changed: dict[str, Any] = {
            k.removeprefix("vehicle."): flat[k][members] for k in flat if k.startswith("vehicle.")
        }
        vehicle = dataclasses.replace(study.vehicle, **changed)
        fields = {
            k.removeprefix("device."): flat[k][members] for k in flat if k.startswith("device.")
        }
        device = Parameters(**{**base.as_dict(), **fields}) if fields else base
        law = Law(study.law.kind, float(c_a), study.law.closure, float(alpha))
        model = build_ride(vehicle, device, law)
        metrics = ride_metrics(model, study.road_class, float(speed))
        for name in study.metrics:
            value = np.broadcast_to(
                np.asarray(getattr(metrics, name), dtype=float), (len(members),)
            )
            results[name][members] = value
    return {name: values.reshape(shape) for name, values in results.items()}


def _skeleton(study: Study, rows: int) -> Any:
    """The store's dataset before any result: NaN metrics, no chunk done (lazy)."""
    import dask.array as da  # (a study's store is written through dask's lazy arrays)
    import xarray as xr

    space, dims = study.space, _dims(study)
    shape = space.shape
    chunks = (rows, *shape[1:])
    full: Any = da.full
    data = {name: (dims, full(shape, np.nan, chunks=chunks, dtype=float)) for name in study.metrics}
    data["done"] = ((dims[0],), da.zeros(shape[0], chunks=rows, dtype=bool))
    if space.kind == "sample":
        coords = {v.name: ("design", space.samples[:, i]) for i, v in enumerate(space.variables)}  # type: ignore[index]
        coords["design"] = ("design", np.arange(shape[0]))
    else:
        coords = {v.name: (v.name, v.values) for v in space.variables}
    attrs = {
        "study": study.text,
        "name": study.name,
        "emdamper_version": __version__,
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "designs_per_chunk": rows * math.prod(shape[1:]),
        "base": str(Path(study.base).resolve()) if study.base else "",
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _workers(scheduler: str) -> int:
    """A local cluster's worker count, 0 for a cluster's address; refused otherwise."""
    if scheduler.startswith("local:"):
        workers = scheduler.removeprefix("local:")
        if not workers.isdigit() or int(workers) < 1:
            raise InputError(
                f"scheduler = {scheduler!r} is not allowed: local:N takes N >= 1 workers"
            )
        return int(workers)
    if not scheduler.startswith("tcp://"):
        raise InputError(
            f"scheduler = {scheduler!r} is not allowed: give local:N or tcp://HOST:PORT"
        )
    return 0


def _distributed(
    study: Study,
    scheduler: str,
    todo: list[tuple[int, int]],
    part: Callable[[int, int], dict[str, Array]],
    write: Callable[[int, int, dict[str, Array]], None],
) -> None:
    """Each chunk a task on a Dask cluster; each result written as it arrives."""
    try:
        import distributed
    except ImportError:
        raise InputError(
            'a scheduler needs dask.distributed: pip install "emdamper[study]"'
        ) from None
    dask: Any = distributed  # (untyped)
    cluster = None
    workers = _workers(scheduler)
    if workers:
        cluster = dask.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
        address: Any = cluster
    else:
        address = scheduler
    try:
        with dask.Client(address) as client:
            remote = client.scatter(study, broadcast=True)
            futures = {
                client.submit(evaluate, remote, part(start, stop), pure=False): (start, stop)
                for start, stop in todo
            }
            for future in dask.as_completed(futures):
                write(*futures[future], future.result())
    finally:
        if cluster is not None:
            cluster.close()


def _require() -> Any:
    """xarray, with zarr and dask behind it, or a clear message of what to install."""
    try:
        import dask.array  # noqa: F401
        import xarray
        import zarr  # noqa: F401
    except ImportError as error:
        raise InputError(
            f"design studies need xarray, zarr and dask ({error.name} is missing): "
            'pip install "emdamper[study]"'
        ) from None
    return xarray


def run_study(
    study: Study,
    store: str | os.PathLike[str],
    chunk: int = 4096,
    resume: bool = False,
    progress: Callable[[int, int], None] | None = None,
    scheduler: str | None = None,
) -> Any:
    """Run a study into a Zarr store, chunk by chunk, or resume one.

    Parameters
    ----------
    study : Study
        The study (:func:`~emdamper.study.spec.read_study`).
    store : str or path
        The Zarr store (a directory) to write.
    chunk : int
        About how many designs go in one chunk, >= 1.
    resume : bool
        Continue the store of the same study, computing only the chunks it
        has not finished.
    progress : callable, optional
        ``progress(done, total)`` designs, after each chunk.
    scheduler : str, optional
        ``local:N`` or ``tcp://HOST:PORT`` (module docstring); in process
        by default.

    Returns
    -------
    xarray.Dataset
        The results, opened from the store.

    Raises
    ------
    InputError
        For a store that exists (without ``resume``), a store to resume
        that is missing or holds another study, or a bad ``chunk``.

    """
    xr = _require()
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise InputError(f"chunk = {chunk!r} is not allowed: give a number of designs >= 1")
    if scheduler is not None:
        _workers(scheduler)  # refused before anything is written
    path = Path(store)
    shape = study.space.shape
    rows = max(1, min(shape[0], chunk // max(1, math.prod(shape[1:]))))
    if resume:
        if not path.exists():
            raise InputError(f"--resume: {str(path)!r} does not exist; run the study without it")
        existing = xr.open_zarr(path, consolidated=False)
        if existing.attrs.get("study") != study.text:
            raise InputError(f"--resume: {str(path)!r} holds another study (its file differs)")
        rows = int(existing.attrs["designs_per_chunk"]) // max(1, math.prod(shape[1:]))
        done = np.asarray(existing["done"].values)
    else:
        if path.exists():
            raise InputError(
                f"{str(path)!r} exists: resume it (--resume) or remove it; nothing was written"
            )
        _skeleton(study, rows).to_zarr(path, mode="w-", compute=False, consolidated=False)
        done = np.zeros(shape[0], dtype=bool)
    dims = _dims(study)
    total = study.space.size
    per_row = total // shape[0]
    designs = study.space.designs()
    todo = [
        (start, min(start + rows, shape[0]))
        for start in range(0, shape[0], rows)
        if not done[start : min(start + rows, shape[0])].all()
    ]

    def write(start: int, stop: int, values: dict[str, Array]) -> None:
        region = {dims[0]: slice(start, stop)}
        metrics = xr.Dataset({k: (dims, v) for k, v in values.items()})
        metrics.to_zarr(path, region=region, consolidated=False)
        # The flag last: a chunk killed before it is computed again.
        flags = xr.Dataset({"done": ((dims[0],), np.ones(stop - start, dtype=bool))})
        flags.to_zarr(path, region=region, consolidated=False)
        done[start:stop] = True
        if progress is not None:
            progress(int(done.sum()) * per_row, total)

    def part(start: int, stop: int) -> dict[str, Array]:
        return {k: v[start:stop] for k, v in designs.items()}

    if scheduler is None:
        for start, stop in todo:
            write(start, stop, evaluate(study, part(start, stop)))
    else:
        _distributed(study, scheduler, todo, part, write)
    return xr.open_zarr(path, consolidated=False)
