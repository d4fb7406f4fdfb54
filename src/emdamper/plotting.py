"""Bode plots of frequency responses; the only module that imports matplotlib.

Figures are built with :class:`matplotlib.figure.Figure` directly, not
through pyplot, so nothing here touches global state, opens a window or calls
``show()``. Pass ``axes`` to draw into a figure of your own.
"""

from __future__ import annotations

import io
import re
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

__all__ = [
    "BodePlot",
    "bode",
    "dyno_loops",
    "figure_bytes",
    "figure_files",
    "fit_plot",
    "magnitude_panels",
    "time_histories",
]

#: The quantities' symbols and definitions, in matplotlib's mathtext.
_SYMBOLS = {"H_a": "H_a", "H_v": "H_v", "F/v": "F/v", "c_t": "c_t"}
_TITLES = {
    "H_a": "$H_a = F/F_a$",
    "H_v": "$H_v$",
    "F/v": "$F/v = -H_v$",
    "c_t": "$c_t = -F/v$",
}
#: Line styles cycled with the colours, so that curves stay apart in print
#: and for readers who do not tell the colours apart.
_STYLES = ("-", "--", "-.", ":")


def _unit(unit: str) -> str:
    """A unit with its powers in mathtext: ``m/s^2`` -> ``m/s$^{2}$``."""
    return re.sub(r"\^(-?\d+)", r"$^{\1}$", unit)


def _magnitude_label(quantity: str, unit: str) -> str:
    symbol = _SYMBOLS.get(quantity)
    name = f"$|{symbol}|$" if symbol else f"|{quantity}|"
    return f"{name}  [{_unit(unit)}]"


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
    responses: FrequencyResponse | Sequence[FrequencyResponse],
    labels: str | Sequence[str] | None = None,
    title: str | None = None,
    axes: tuple[Axes, Axes] | None = None,
) -> BodePlot:
    """Plot magnitude (log-log) and phase [deg] against frequency [Hz].

    Parameters
    ----------
    responses : FrequencyResponse or sequence of FrequencyResponse
        One curve, or curves of one quantity (one device or gain each).
    labels : str or sequence of str, optional
        Legend entry per curve; without labels there is no legend.
    title : str, optional
        Figure title; by default the quantity's definition.
    axes : (Axes, Axes), optional
        Magnitude and phase axes to draw into; a new figure otherwise.

    Returns
    -------
    BodePlot

    Raises
    ------
    ValueError
        For no response, or a number of labels other than of responses.

    """
    if isinstance(responses, FrequencyResponse):
        responses = [responses]
    if isinstance(labels, str):
        labels = [labels]
    if len(responses) == 0:
        raise ValueError("give at least one response")
    if labels is not None and len(labels) != len(responses):
        raise ValueError(
            f"give one label per response: {len(labels)} labels for {len(responses)} responses"
        )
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
    names = labels if labels is not None else [None] * len(responses)
    for k, (r, label) in enumerate(zip(responses, names, strict=True)):
        style = _STYLES[k % len(_STYLES)]
        (m,) = magnitude_axes.loglog(r.frequency_hz, r.magnitude, style, label=label)
        (p,) = phase_axes.semilogx(r.frequency_hz, r.phase_deg, style, color=m.get_color())
        lines.append((m, p))
    symbol = _TITLES.get(quantity, quantity)
    magnitude_axes.set_ylabel(_magnitude_label(quantity, unit))
    phase_axes.set_ylabel("phase  [deg]")
    phase_axes.set_xlabel("frequency  [Hz]")
    for ax in (magnitude_axes, phase_axes):
        ax.grid(True, which="both", linewidth=0.4, alpha=0.6)
        ax.set_xlim(responses[0].frequency_hz[0], responses[0].frequency_hz[-1])
    phase_axes.yaxis.set_major_locator(_phase_locator())
    for axis in (magnitude_axes.xaxis, magnitude_axes.yaxis, phase_axes.xaxis):
        _plain_log_labels(axis)
    if labels is not None:
        magnitude_axes.legend(loc="best", fontsize="small")
    magnitude_axes.set_title(title if title is not None else symbol)
    return BodePlot(figure, magnitude_axes, phase_axes, lines)


def magnitude_panels(
    panels: Sequence[tuple[str, Sequence[FrequencyResponse], Sequence[str]]],
    title: str,
    ylabel: str,
) -> Figure:
    """Magnitudes only (log-log), one panel per case side by side, sharing the axes.

    Parameters
    ----------
    panels : sequence of (str, sequence of FrequencyResponse, sequence of str)
        Per panel its title, its curves and their legend entries.
    title : str
        The figure's title.
    ylabel : str
        The magnitude axis's label, with its unit.

    Returns
    -------
    matplotlib.figure.Figure
        One row of panels.

    """
    from matplotlib.figure import Figure

    figure = Figure(figsize=(4.0 * len(panels) + 1.0, 4.2), layout="constrained")
    axes = figure.subplots(1, len(panels), sharex=True, sharey=True, squeeze=False)[0]
    for ax, (name, curves, labels) in zip(axes, panels, strict=True):
        for k, (r, label) in enumerate(zip(curves, labels, strict=True)):
            ax.loglog(r.frequency_hz, r.magnitude, _STYLES[k % len(_STYLES)], label=label)
        ax.set_title(name)
        ax.set_xlabel("frequency  [Hz]")
        ax.grid(True, which="both", linewidth=0.4, alpha=0.6)
        ax.set_xlim(curves[0].frequency_hz[0], curves[0].frequency_hz[-1])
        _plain_log_labels(ax.xaxis)
        ax.legend(loc="best", fontsize="small")
    axes[0].set_ylabel(ylabel)
    figure.suptitle(title)
    return figure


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
        gain = f", $c_a$ = {item.c_a:g} N s/m" if item.quantity == "c_t" else ""
        labels.append(f"${_SYMBOLS.get(item.quantity, item.quantity)}${gain}, fitted")
    default = f"fit ({result.model}), residual RMS {result.residual_rms:.3g}"
    plot = bode(curves, labels, title if title is not None else default)
    for item, (magnitude_line, _) in zip(data, plot.lines, strict=True):
        phase = np.degrees(np.angle(item.response))
        phase += 360.0 * np.round((model(item, item.frequency_hz).phase_deg - phase) / 360.0)
        colour = magnitude_line.get_color()
        magnitude = np.abs(item.response)
        if item.sigma is None:
            magnitude_error = phase_error = None
            label = "measured (no uncertainty given)"
        else:
            # sigma is the spread of the complex error; half its variance lies
            # along the response (magnitude), half across it (phase).
            along = np.asarray(item.sigma) / np.sqrt(2.0)
            magnitude_error = along
            phase_error = np.degrees(along / magnitude)
            label = "measured, ±1 standard deviation"
        plot.magnitude_axes.errorbar(
            item.frequency_hz,
            magnitude,
            yerr=magnitude_error,
            fmt="o",
            ms=3,
            color=colour,
            elinewidth=0.8,
            label=label,
        )
        plot.phase_axes.errorbar(
            item.frequency_hz, phase, yerr=phase_error, fmt="o", ms=3, color=colour, elinewidth=0.8
        )
    plot.magnitude_axes.legend(loc="best", fontsize="small")
    return plot.figure


def _phase_locator() -> Any:
    from matplotlib.ticker import MultipleLocator

    return MultipleLocator(45.0)


def _plain_log_labels(axis: Any) -> None:
    """Label a log axis in plain numbers (0.1, 1, 10, 2e+04), not mathtext powers.

    matplotlib's default typesets every tick label as mathtext, whose parser
    took about a third of the report's rendering time; the labels keep its
    choice of which ticks to label.
    """
    from matplotlib.ticker import LogFormatter

    class Plain(LogFormatter):
        def __call__(self, x: float, pos: int | None = None) -> str:
            return f"{x:g}" if super().__call__(x, pos) else ""

    axis.set_major_formatter(Plain())
    axis.set_minor_formatter(Plain(labelOnlyBase=False, minor_thresholds=(1.0, 0.4)))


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
    return figure_files(figure, (fmt,), dpi)[fmt]


def figure_files(figure: Figure, formats: Sequence[str], dpi: int = 150) -> dict[str, bytes]:
    """Render a figure to several formats, laid out once.

    The constrained layout (most of a figure's rendering time) runs for the
    first format; the others reuse its positions. Each file is the same
    bytes for the same figure, as with :func:`figure_bytes`.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        The figure (its layout engine is restored afterwards).
    formats : sequence of {"png", "svg", "pdf"}
        The image formats, in the order rendered.
    dpi : int
        Resolution of a PNG [dots per inch].

    Returns
    -------
    dict of str to bytes
        Each format's file content, without the date and software metadata
        that would change from run to run.

    """
    import matplotlib

    files: dict[str, bytes] = {}
    engine = figure.get_layout_engine()
    try:
        for number, fmt in enumerate(formats):
            buffer = io.BytesIO()
            metadata = {"png": {"Software": None}, "pdf": {"CreationDate": None}}.get(
                fmt, {"Date": None}
            )
            # A fixed salt makes the SVG's clip-path and glyph ids the same from
            # run to run (they are random otherwise), so that a figure can be
            # versioned.
            with matplotlib.rc_context({"svg.hashsalt": "emdamper"}):
                figure.savefig(buffer, format=fmt, dpi=dpi, metadata=metadata)
            files[fmt] = buffer.getvalue()
            if number == 0 and engine is not None:
                figure.set_layout_engine("none")  # the positions stay as laid out
    finally:
        figure.set_layout_engine(engine)
    return files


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
    signals: Mapping[str, ArrayLike | Mapping[str, ArrayLike]],
    units: Mapping[str, str],
    title: str | None = None,
) -> Figure:
    """One panel per signal against time (a ride run, a simulation).

    Parameters
    ----------
    time : array_like
        Sample times [s].
    signals : dict of str to array_like or dict
        Name -> samples, plotted in order [each in its unit]; or name ->
        curves (label -> samples) that share a panel, with a legend.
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
        if isinstance(values, Mapping):
            for (label, curve), style in zip(values.items(), _STYLES * len(values), strict=False):
                ax.plot(time, curve, style, linewidth=0.8, label=label)
            ax.legend(fontsize="x-small", loc="best")
        else:
            ax.plot(time, values, linewidth=0.8)
        ax.set_ylabel(
            f"{name.replace('_', ' ')}\n[{_unit(units.get(name, '-'))}]", fontsize="small"
        )
        ax.grid(True, linewidth=0.4, alpha=0.6)
    axes[-1].set_xlabel("time  [s]")
    if title:
        figure.suptitle(title)
    return figure
