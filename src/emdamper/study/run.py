"""Running a study in process: chunk by chunk, each saved to a Zarr store as it comes.

The results are an xarray ``Dataset``: one data variable per kept metric
(named as in ``ride --format json``), one dimension and coordinate per
grid variable (named as in the study file), or one dimension ``design``
with each sampled variable as a coordinate along it. Its attributes hold
the study file, the emdamper version and the time the study began.

The designs go in chunks along the first dimension (a whole number of its
rows, about ``chunk`` designs), each on the quarter car's compiled batch
route, grouped by the law's gain and the speed (one value each per batch).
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
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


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
    for start in range(0, shape[0], rows):
        stop = min(start + rows, shape[0])
        if done[start:stop].all():
            continue
        part = {k: v[start:stop] for k, v in designs.items()}
        values = evaluate(study, part)
        region = {dims[0]: slice(start, stop)}
        metrics = xr.Dataset({k: (dims, v) for k, v in values.items()})
        metrics.to_zarr(path, region=region, consolidated=False)
        # The flag last: a chunk killed before it is computed again.
        flags = xr.Dataset({"done": ((dims[0],), np.ones(stop - start, dtype=bool))})
        flags.to_zarr(path, region=region, consolidated=False)
        done[start:stop] = True
        if progress is not None:
            progress(int(done.sum()) * per_row, total)
    return xr.open_zarr(path, consolidated=False)
