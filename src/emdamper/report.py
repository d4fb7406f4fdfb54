"""The main job: the paper's frequency-domain analysis of the two prototypes.

``emdamper report`` renders, in memory, then writes all at once
(:func:`emdamper.io.write_files`):

* ``fig1_H_a.{png,svg}`` — ``H_a`` of every device;
* ``fig2_F_over_v.{png,svg}`` — ``F/v = -H_v`` of every device;
* ``fig3_c_t_<name>.{png,svg}``, ``fig4_...`` — ``c_t`` of the first two devices
  for each ``c_a`` (0 to 3 kN s/m in steps of 0.5 kN s/m by default);
* ``features.md``, ``features.csv``, ``features.json`` — the comparison table;
* ``parameters_<name>.toml`` — the parameters used, as device files;
* ``index.html`` — a self-contained page with all of the above.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from emdamper.comparison import Comparison, compare, format_number
from emdamper.device import Device
from emdamper.frequency import PlotQuantity, frequency_grid, response
from emdamper.io import device_to_toml
from emdamper.network import Closure, check_gain
from emdamper.plotting import bode, figure_bytes
from emdamper.presets import EHA, ROT

__all__ = ["DEFAULT_GAINS", "Report", "build_report"]

#: c_a values of the paper's impedance figures [N s/m].
DEFAULT_GAINS: tuple[float, ...] = tuple(np.arange(0.0, 3000.0 + 1.0, 500.0))


@dataclass(frozen=True)
class Report:
    """A rendered report.

    Attributes
    ----------
    files : dict of str to bytes
        File name -> content, ready for :func:`emdamper.io.write_files`.
    comparison : Comparison
        The feature table the report shows.

    """

    files: dict[str, bytes]
    comparison: Comparison


def _figures(
    devices: Sequence[Device],
    gains: Sequence[float],
    closure: Closure,
    frequency_hz: np.ndarray,
) -> list[tuple[str, str, object]]:
    figures: list[tuple[str, str, object]] = []
    names = [d.name for d in devices]
    for stem, quantity, title in (
        ("fig1_H_a", "H_a", "Force transfer H_a = F / F_a"),
        ("fig2_F_over_v", "F/v", "Force per free-end speed F / v = -H_v"),
    ):
        q: PlotQuantity = quantity  # type: ignore[assignment]
        curves = [response(d.parameters, q, frequency_hz) for d in devices]
        figures.append((stem, title, bode(curves, names, title).figure))
    for number, device in zip((3, 4), devices[:2], strict=False):
        curves = [response(device.parameters, "c_t", frequency_hz, c_a, closure) for c_a in gains]
        labels = [f"c_a = {c_a / 1000:g} kN s/m" for c_a in gains]
        title = f"{device.name}: c_t = -F / v, {closure} damping law"
        figures.append(
            (f"fig{number}_c_t_{device.name}", title, bode(curves, labels, title).figure)
        )
    return figures


def build_report(
    devices: Sequence[Device] = (EHA, ROT),
    gains: Sequence[float] = DEFAULT_GAINS,
    closure: Closure = "free-end",
    frequency_hz: np.ndarray | None = None,
    progress: Callable[[str], None] | None = None,
) -> Report:
    """Render the report in memory.

    Parameters
    ----------
    devices : sequence of Device
        Devices to compare (the two prototypes by default); the ``c_t``
        figures are drawn for the first two.
    gains : sequence of float
        ``c_a`` values of the ``c_t`` figures [N s/m].
    closure : {"free-end", "machine"}
        Damping-law closure of the ``c_t`` figures.
    frequency_hz : numpy.ndarray, optional
        Frequencies of the curves [Hz]; 0.1 Hz to 1 kHz, 800 points by
        default.
    progress : callable, optional
        Called with a short message as each figure is rendered (rendering
        takes a few seconds).

    Returns
    -------
    Report
        File name -> content (figures, tables, parameters, ``index.html``),
        and the comparison the tables show; nothing is written.

    """
    for c_a in gains:
        check_gain(c_a)
    f = frequency_grid(0.1, 1000.0, 800) if frequency_hz is None else frequency_hz
    comparison = compare(devices, 0.0, closure)
    files: dict[str, bytes] = {}
    sections = []
    figures = _figures(devices, gains, closure, f)
    for number, (stem, title, figure) in enumerate(figures, start=1):
        if progress is not None:
            progress(f"rendering figure {number}/{len(figures)}: {stem}")
        png = figure_bytes(figure, "png")  # type: ignore[arg-type]
        files[f"{stem}.png"] = png
        files[f"{stem}.svg"] = figure_bytes(figure, "svg")  # type: ignore[arg-type]
        encoded = base64.b64encode(png).decode("ascii")
        sections.append(
            f'<figure><img alt="{html.escape(title)}" src="data:image/png;base64,{encoded}">'
            f'<figcaption>{html.escape(title)} (<a href="{stem}.svg">SVG</a>)</figcaption></figure>'
        )
    files["features.md"] = comparison.to_markdown().encode()
    files["features.csv"] = comparison.to_csv().encode()
    files["features.json"] = comparison.to_json().encode()
    parameter_blocks = []
    for device in devices:
        toml_text = device_to_toml(device)
        files[f"parameters_{device.name}.toml"] = toml_text.encode()
        parameter_blocks.append(
            f"<h3>{html.escape(device.name)}</h3><pre>{html.escape(toml_text)}</pre>"
        )
    files["index.html"] = _page(comparison, sections, parameter_blocks).encode()
    return Report(files, comparison)


def _page(comparison: Comparison, figures: list[str], parameters: list[str]) -> str:
    header = "".join(
        f"<th>{html.escape(h)}</th>" for h in ["feature", "unit", *comparison.features]
    )
    rows = "".join(
        "<tr>"
        + "".join(f"<td>{html.escape(c)}</td>" for c in [label, unit, *_cells(values)])
        + "</tr>"
        for label, unit, values in comparison.rows()
    )
    style = (
        "body{font-family:sans-serif;max-width:60em;margin:auto;padding:1em}"
        "img{max-width:100%}table{border-collapse:collapse}"
        "td,th{border:1px solid #ccc;padding:.2em .6em;text-align:right}"
        "td:first-child,td:nth-child(2){text-align:left}"
    )
    return (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        f"<title>emdamper report</title><style>{style}</style></head><body>"
        "<h1>Electromagnetic shock absorbers: frequency-domain analysis</h1>"
        "<p>Sign convention: F is the force the absorber exerts on the suspension, v the "
        "free end's relative speed; F(s) = H_a F_a - H_v v.</p>"
        f"<h2>Dynamic features</h2><table><tr>{header}</tr>{rows}</table>"
        f"<h2>Figures</h2>{''.join(figures)}"
        f"<h2>Parameters</h2>{''.join(parameters)}</body></html>\n"
    )


def _cells(values: list[object]) -> list[str]:
    return [format_number(v) for v in values]
