"""What a finished study found: its feasible designs, their Pareto front, a map, the best designs.

:func:`front` takes a study's results (the Zarr store's Dataset) and its
constraints and objectives: the designs that meet every constraint (and
have every metric), the non-dominated ones among them (each objective
minimised, a maximised one negated), as a table one row per design with
the variables' values and the metrics. :func:`report_files` renders the
table (CSV, JSON), the front's plot, a map of the first objective over the
first two grid variables with the constraints' boundaries drawn, and the
front's best designs (by the first objective) as device and vehicle files
that every other command reads.
"""

from __future__ import annotations

import csv
import dataclasses
import io
from typing import Any

import numpy as np
from numpy.typing import NDArray

from emdamper.comparison import json_text
from emdamper.device import Device
from emdamper.errors import InputError
from emdamper.io.devices import device_to_toml
from emdamper.parameters import Parameters
from emdamper.plotting import figure_files
from emdamper.study.pareto import pareto_front
from emdamper.study.spec import Study

__all__ = ["Front", "front", "report_files"]

Array = NDArray[np.float64]


@dataclasses.dataclass(frozen=True)
class Front:
    """The feasible designs' Pareto front.

    Attributes
    ----------
    objectives : tuple of str
        The objectives, in order (``-name`` for one maximised).
    rows : list of dict
        One per design of the front, ascending in the first objective:
        each variable's value and each kept metric [SI].
    feasible : int
        How many designs met every constraint.
    total : int
        How many designs the study has.

    """

    objectives: tuple[str, ...]
    rows: list[dict[str, float]]
    feasible: int
    total: int


def front(study: Study, results: Any, objectives: tuple[str, ...] | None = None) -> Front:
    """The Pareto front of a study's feasible designs.

    Parameters
    ----------
    study : Study
        The study the results are of.
    results : xarray.Dataset
        Its results (:func:`~emdamper.study.run.run_study`, or the store
        opened with ``xarray.open_zarr``).
    objectives : tuple of str, optional
        Metrics to minimise (``-name`` to maximise); the study's by default.

    Returns
    -------
    Front
        The front, ascending in its first objective.

    Raises
    ------
    InputError
        For an unfinished study, no objectives, or one that is not a kept
        metric.

    """
    if not bool(np.all(results["done"].values)):
        raise InputError("the study is not finished: resume it (emdamper study ... --resume)")
    chosen = objectives or (*study.minimize, *(f"-{m}" for m in study.maximize))
    if not chosen:
        raise InputError("no objectives: give the study's [objectives] or --pareto OBJ1,OBJ2")
    for name in chosen:
        if name.removeprefix("-") not in study.metrics:
            raise InputError(
                f"objective {name!r} is not allowed: the study keeps {', '.join(study.metrics)}"
            )
    names = [*study.metrics]
    table = {name: np.ravel(results[name].values) for name in names}
    designs = {k: np.ravel(v) for k, v in study.space.designs().items()}
    ok = np.all([np.isfinite(v) for v in table.values()], axis=0)
    for name, (low, high) in study.constraints.items():
        ok &= (table[name] >= low) & (table[name] <= high)
    values = np.column_stack(
        [table[n.removeprefix("-")] * (-1.0 if n.startswith("-") else 1.0) for n in chosen]
    )
    values[~ok] = np.nan
    indices = pareto_front(values)
    indices = indices[np.argsort(values[indices, 0], kind="stable")]
    rows = [
        {
            **{k: float(v[i]) for k, v in designs.items()},
            **{k: float(v[i]) for k, v in table.items()},
        }
        for i in indices
    ]
    return Front(tuple(chosen), rows, int(ok.sum()), int(ok.size))


def _vehicle_toml(study: Study, row: dict[str, float]) -> str:
    changed: dict[str, Any] = {
        k.removeprefix("vehicle."): v for k, v in row.items() if k.startswith("vehicle.")
    }
    car = dataclasses.replace(study.vehicle, **changed)
    lines = [f'name = "{study.name} best"']
    lines += [
        f"{k} = {float(getattr(car, k))!r}" for k in ("m_s", "m_u", "k_s", "k_t", "c_s", "c_tyre")
    ]
    return "\n".join(lines) + "\n"


def _device(study: Study, row: dict[str, float], rank: int) -> Device:
    fields = {k.removeprefix("device."): v for k, v in row.items() if k.startswith("device.")}
    parameters = Parameters(**{**study.device.parameters.as_dict(), **fields})
    return Device(name=f"{study.name} best {rank}", parameters=parameters)


def report_files(study: Study, results: Any, found: Front, best: int = 3) -> dict[str, bytes]:
    """The files of a study's report (module docstring).

    Parameters
    ----------
    study : Study
        The study.
    results : xarray.Dataset
        Its results.
    found : Front
        Its front (:func:`front`).
    best : int
        How many of the front's designs get device and vehicle files.

    Returns
    -------
    dict of str to bytes
        File name -> content: ``front.csv``, ``front.json``, ``front.png``,
        ``front.svg``, ``map.png`` and ``map.svg`` (a grid of two variables
        or more), ``best_N_device.toml``, ``best_N_vehicle.toml``.

    """
    files: dict[str, bytes] = {}
    buffer = io.StringIO()
    if found.rows:
        writer = csv.DictWriter(buffer, fieldnames=list(found.rows[0]), lineterminator="\n")
        writer.writeheader()
        writer.writerows({k: repr(v) for k, v in row.items()} for row in found.rows)
    files["front.csv"] = buffer.getvalue().encode()
    summary = {
        "objectives": list(found.objectives),
        "feasible": found.feasible,
        "designs": found.total,
        "front": found.rows,
    }
    files["front.json"] = json_text(summary).encode()
    files.update(
        {
            f"front.{k}": v
            for k, v in figure_files(_front_figure(study, results, found), ("png", "svg")).items()
        }
    )
    if study.space.kind == "grid" and len(study.space.variables) >= 2:
        figure = _map_figure(study, results, found)
        files.update({f"map.{k}": v for k, v in figure_files(figure, ("png", "svg")).items()})
    for rank, row in enumerate(found.rows[:best], start=1):
        files[f"best_{rank}_device.toml"] = device_to_toml(_device(study, row, rank)).encode()
        files[f"best_{rank}_vehicle.toml"] = _vehicle_toml(study, row).encode()
    return files


def _front_figure(study: Study, results: Any, found: Front) -> Any:
    from matplotlib.figure import Figure

    first, second = (found.objectives + found.objectives)[:2]
    figure = Figure(figsize=(6.0, 4.2), layout="constrained")
    ax = figure.subplots()
    x = np.ravel(results[first.removeprefix("-")].values)
    y = np.ravel(results[second.removeprefix("-")].values)
    ax.plot(x, y, ".", color="0.75", label="every design")
    ax.plot(
        [r[first.removeprefix("-")] for r in found.rows],
        [r[second.removeprefix("-")] for r in found.rows],
        "o-",
        label="Pareto front (feasible)",
    )
    ax.set(
        xlabel=first.removeprefix("-").replace("_", " "),
        ylabel=second.removeprefix("-").replace("_", " "),
        title=f"{study.name}: {found.feasible} of {found.total} designs feasible",
    )
    ax.legend(fontsize="small")
    return figure


def _map_figure(study: Study, results: Any, found: Front) -> Any:
    from matplotlib.figure import Figure

    a, b = study.space.variables[:2]
    ya, xb = np.asarray(a.values), np.asarray(b.values)
    metric = found.objectives[0].removeprefix("-")
    data = results[metric]
    # The other variables at the best design's values.
    best = found.rows[0] if found.rows else {}
    for v in study.space.variables[2:]:
        data = data.sel({v.name: best.get(v.name, float(v.values[0]))}, method="nearest")  # type: ignore[index]
    figure = Figure(figsize=(6.4, 4.6), layout="constrained")
    ax = figure.subplots()
    mesh = ax.pcolormesh(xb, ya, np.asarray(data.values), shading="nearest")
    figure.colorbar(mesh, ax=ax, label=metric.replace("_", " "))
    ax.set_facecolor("0.85")  # designs without metrics (unstable)
    for name, (low, high) in study.constraints.items():
        if name == "stable":
            continue
        field = results[name]
        for v in study.space.variables[2:]:
            field = field.sel({v.name: best.get(v.name, float(v.values[0]))}, method="nearest")  # type: ignore[index]
        for level in (low, high):
            if np.isfinite(level):
                ax.contour(
                    b.values, a.values, np.asarray(field.values), levels=[level], colors="white"
                )
    if best:
        ax.plot(best[b.name], best[a.name], "r*", markersize=12, label="best on the front")
        ax.legend(fontsize="small")
    ax.set(
        xlabel=f"{b.name} [{b.unit}]",
        ylabel=f"{a.name} [{a.unit}]",
        title=f"{metric.replace('_', ' ')} (white: the constraints' limits)",
    )
    if np.all(xb > 0) and xb.max() / xb.min() > 50:
        ax.set_xscale("log")
    return figure
