"""Bode plots of frequency responses; the only module that imports matplotlib.

Figures are built with :class:`matplotlib.figure.Figure` directly, not
through pyplot, so nothing here touches global state, opens a window or calls
``show()``. Pass ``axes`` to draw into a figure of your own.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import ArrayLike

from emdamper.frequency import FrequencyResponse, response

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    from emdamper.frequency import PlotQuantity
    from emdamper.identification.fitting import FitResult
    from emdamper.identification.frequency_fit import FrequencyData
    from emdamper.network import Closure
    from emdamper.simulation.dyno import DynoResult

__all__ = ["BodePlot", "bode", "dyno_loops", "figure_bytes", "fit_plot", "time_histories"]

_TITLES = {
    "H_a": "H_a = F / F_a",
    "H_v": "H_v",
    "F/v": "F / v = -H_v",
    "c_t": "c_t = -F / v",
}


@dataclass(frozen=True)
class BodePlot:
    """Handles of a Bode plot.

    Attributes
    ----------
    figure : matplotlib.figure.Figure
        The figure.
    magnitude_axes, phase_axes : matplotlib.axes.Axes
        Magnitude (log-log) and phase [deg] against frequency [Hz].
    lines : list of (matplotlib.lines.Line2D, matplotlib.lines.Line2D)
        One ``(magnitude_line, phase_line)`` pair per response.

    """

    figure: Figure
    magnitude_axes: Axes
    phase_axes: Axes
    lines: list[tuple[Line2D, Line2D]]


def bode(
    responses: Sequence[FrequencyResponse],
    labels: Sequence[str],
    title: str | None = None,
    axes: tuple[Axes, Axes] | None = None,
) -> BodePlot:
    """Plot magnitude (log-log) and phase [deg] against frequency [Hz].

    Parameters
    ----------
    responses : sequence of FrequencyResponse
        Curves of one quantity (one device each).
    labels : sequence of str
        Legend entry per curve.
    title : str, optional
        Figure title; by default the quantity's definition.
    axes : (Axes, Axes), optional
        Magnitude and phase axes to draw into; a new figure otherwise.

    Returns
    -------
    BodePlot

    """
    if len(responses) == 0 or len(responses) != len(labels):
        raise ValueError("give one label per response, and at least one response")
    quantity, unit = responses[0].quantity, responses[0].unit
    if axes is None:
        from matplotlib.figure import Figure

        figure = Figure(figsize=(7.0, 6.0), layout="constrained")
        magnitude_axes, phase_axes = figure.subplots(2, 1, sharex=True)
    else:
        magnitude_axes, phase_axes = axes
        root = magnitude_axes.get_figure(root=True)
        if root is None:
            raise ValueError("the axes given must belong to a figure")
        figure = root
    lines = []
    for r, label in zip(responses, labels, strict=True):
        (m,) = magnitude_axes.loglog(r.frequency_hz, r.magnitude, label=label)
        (p,) = phase_axes.semilogx(r.frequency_hz, r.phase_deg, label=label, color=m.get_color())
        lines.append((m, p))
    symbol = _TITLES.get(quantity, quantity)
    magnitude_axes.set_ylabel(f"|{quantity}|  [{unit}]")
    phase_axes.set_ylabel("phase  [deg]")
    phase_axes.set_xlabel("frequency  [Hz]")
    for ax in (magnitude_axes, phase_axes):
        ax.grid(True, which="both", linewidth=0.4, alpha=0.6)
        ax.set_xlim(responses[0].frequency_hz[0], responses[0].frequency_hz[-1])
    phase_axes.yaxis.set_major_locator(_phase_locator())
    magnitude_axes.legend(loc="best", fontsize="small")
    magnitude_axes.set_title(title if title is not None else symbol)
    return BodePlot(figure, magnitude_axes, phase_axes, lines)


def fit_plot(data: Sequence[FrequencyData], result: FitResult, title: str | None = None) -> Figure:
    """The measured samples (markers) over the fitted model (lines), one Bode plot.

    Each data set gets its fitted curve on a dense grid across its band. The
    measured phase is shifted by whole turns to the branch of the model's,
    so a wrapped measurement does not jump by 360 deg.

    Parameters
    ----------
    data : sequence of FrequencyData
        The sets fitted (one quantity each; mixed quantities share the axes).
    result : FitResult
        The fit.
    title : str, optional
        Figure title; by default the structure and the residual.

    Returns
    -------
    matplotlib.figure.Figure
        Magnitude [the data's unit] and phase [deg] against frequency [Hz].

    """
    curves, labels = [], []

    def model(item: FrequencyData, frequency_hz: Any) -> FrequencyResponse:
        # FrequencyData validated its quantity and closure on construction
        quantity = cast("PlotQuantity", item.quantity)
        closure = cast("Closure", item.closure)
        return response(result.parameters, quantity, frequency_hz, item.c_a, closure)

    for item in data:
        curves.append(
            model(item, np.geomspace(item.frequency_hz.min(), item.frequency_hz.max(), 400))
        )
        gain = f", c_a = {item.c_a:g} N s/m" if item.quantity == "c_t" else ""
        labels.append(f"{item.quantity}{gain}, fitted")
    default = f"fit ({result.model}), residual RMS {result.residual_rms:.3g}"
    plot = bode(curves, labels, title if title is not None else default)
    for item, (magnitude_line, _) in zip(data, plot.lines, strict=True):
        phase = np.degrees(np.angle(item.response))
        phase += 360.0 * np.round((model(item, item.frequency_hz).phase_deg - phase) / 360.0)
        colour = magnitude_line.get_color()
        plot.magnitude_axes.loglog(
            item.frequency_hz, np.abs(item.response), "o", ms=3, color=colour, label="measured"
        )
        plot.phase_axes.semilogx(item.frequency_hz, phase, "o", ms=3, color=colour)
    plot.magnitude_axes.legend(loc="best", fontsize="small")
    return plot.figure


def _phase_locator() -> Any:
    from matplotlib.ticker import MultipleLocator

    return MultipleLocator(45.0)


def figure_bytes(figure: Figure, fmt: str, dpi: int = 150) -> bytes:
    """Render a figure to image bytes, the same bytes for the same figure.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        The figure.
    fmt : {"png", "svg", "pdf"}
        The image format.
    dpi : int
        Resolution of a PNG [dots per inch].

    Returns
    -------
    bytes
        The file's content, without the date and software metadata that would
        change from run to run.

    """
    import matplotlib

    buffer = io.BytesIO()
    metadata = {"png": {"Software": None}, "pdf": {"CreationDate": None}}.get(fmt, {"Date": None})
    # A fixed salt makes the SVG's clip-path and glyph ids the same from run
    # to run (they are random otherwise), so that a figure can be versioned.
    with matplotlib.rc_context({"svg.hashsalt": "emdamper"}):
        figure.savefig(buffer, format=fmt, dpi=dpi, metadata=metadata)
    return buffer.getvalue()


def dyno_loops(result: DynoResult, title: str | None = None) -> Figure:
    """Force-displacement and force-velocity loops of a dyno test.

    Parameters
    ----------
    result : DynoResult
        One steady cycle per frequency.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels: the damper force ``-F`` [N] (positive in rebound, the
        dynamometer convention) against displacement [mm], and against
        velocity [m/s]; one loop per frequency.

    """
    from matplotlib.figure import Figure

    figure = Figure(figsize=(10.0, 4.5), layout="constrained")
    left, right = figure.subplots(1, 2, sharey=True)
    # Drawn as every damper dynamometer draws it: the damper's force -F
    # (F is the force on the suspension), positive in rebound (v > 0), so
    # that a damper's loops rise with the speed.
    for f, loop in zip(result.frequency_hz, result.loops, strict=True):
        damper = -np.asarray(loop["force"])
        (line,) = left.plot(1e3 * loop["displacement"], damper, label=f"{f:g} Hz")
        right.plot(loop["velocity"], damper, color=line.get_color())
    left.set_xlabel("displacement  [mm]")
    right.set_xlabel("velocity  [m/s]  (rebound > 0)")
    left.set_ylabel("damper force -F  [N]  (rebound > 0)")
    for ax in (left, right):
        ax.grid(True, linewidth=0.4, alpha=0.6)
        ax.axhline(0.0, color="0.5", linewidth=0.6)
    left.legend(loc="best", fontsize="small")
    figure.suptitle(
        title
        if title is not None
        else f"Dynamometer loops, amplitude {1e3 * result.amplitude:g} mm"
    )
    return figure


def time_histories(
    time: ArrayLike,
    signals: Mapping[str, ArrayLike],
    units: Mapping[str, str],
    title: str | None = None,
) -> Figure:
    """One panel per signal against time (a ride run, a simulation).

    Parameters
    ----------
    time : array_like
        Sample times [s].
    signals : dict of str to array_like
        Name -> samples, plotted in order [each in its unit].
    units : dict of str to str
        Name -> unit, for the axis labels.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        The panels, sharing the time axis.

    """
    from matplotlib.figure import Figure

    figure = Figure(figsize=(8.0, 1.8 * len(signals) + 0.8), layout="constrained")
    axes = figure.subplots(len(signals), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (name, values) in zip(axes, signals.items(), strict=True):
        ax.plot(time, values, linewidth=0.8)
        ax.set_ylabel(f"{name.replace('_', ' ')}\n[{units.get(name, '-')}]", fontsize="small")
        ax.grid(True, linewidth=0.4, alpha=0.6)
    axes[-1].set_xlabel("time  [s]")
    if title:
        figure.suptitle(title)
    return figure
