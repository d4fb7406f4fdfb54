"""The main job: the reproduction of the paper's frequency-domain analysis.

The paper is *A Generalized Model to Describe Electromagnetic Shock
Absorbers*. ``emdamper report`` renders, in memory, then writes all at once
(:func:`emdamper.io.files.write_files`):

* ``fig6_H_a.{png,svg}`` — the paper's Figure 6, ``H_a`` of every device;
* ``fig7_F_over_v.{png,svg}`` — Figure 7, ``F/v = -H_v`` of every device;
* ``fig8_c_t_<name>.{png,svg}``, ``fig9_...`` — Figures 8 and 9, ``c_t`` of
  each device for each ``c_a`` (0 to 3 kN s/m in steps of 0.5 kN s/m by
  default); a device beyond the paper's two gets ``fig10_...`` and on;
* ``features.md``, ``features.csv``, ``features.json`` — the comparison table;
* ``parameters_<name>.toml`` — the parameters used, as device files;
* ``control_designs.{png,svg,md}`` — the paper's
  third use of the model: an LQR designed for an ideal actuator, for a
  lagged one and through the device itself, each run on the device in a
  passenger quarter car (:func:`emdamper.control.evaluation.compare_designs`);
* ``index.html`` — a self-contained page with all of the above: the paper's
  Table 2 with the published value beside each computed one and a note
  where they differ, and what each figure shows, in numbers computed here.
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from emdamper.comparison import Comparison, compare, format_number
from emdamper.control.evaluation import COLUMNS, DesignComparison, compare_designs
from emdamper.device import Device
from emdamper.features import FEATURE_UNITS, Features, features
from emdamper.frequency import FrequencyResponse, PlotQuantity, frequency_grid, response
from emdamper.io import device_to_toml
from emdamper.network import Closure, check_gain, evaluate
from emdamper.plotting import bode, figure_files, magnitude_panels
from emdamper.presets import EHA, PAPER, ROT, TABLE_2
from emdamper.vehicle.quarter_car import quarter_car
from emdamper.vehicle.transmissibility import transmissibility

__all__ = ["DEFAULT_GAINS", "Report", "build_report"]

#: c_a values of the paper's impedance figures [N s/m].
DEFAULT_GAINS: tuple[float, ...] = tuple(np.arange(0.0, 3000.0 + 1.0, 500.0))


@dataclass(frozen=True)
class Report:
    """A rendered report.

    Attributes
    ----------
    files : dict of str to bytes
        File name -> content, ready for :func:`emdamper.io.files.write_files`.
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
    """``(file stem, title, figure)`` of Figures 6 and 7, then one ``c_t`` figure per device."""
    # Each title twice: plain for the page, in mathtext for the figure.
    figures: list[tuple[str, str, object]] = []
    names = [d.name for d in devices]
    for stem, quantity, title, drawn in (
        (
            "fig6_H_a",
            "H_a",
            "Figure 6: force transfer H_a = F / F_a",
            "Figure 6: force transfer $H_a = F/F_a$",
        ),
        (
            "fig7_F_over_v",
            "F/v",
            "Figure 7: force per free-end speed F / v = -H_v",
            "Figure 7: force per free-end speed $F/v = -H_v$",
        ),
    ):
        q: PlotQuantity = quantity  # type: ignore[assignment]
        curves = [response(d.parameters, q, frequency_hz) for d in devices]
        figures.append((stem, title, bode(curves, names, drawn).figure))
    for number, device in enumerate(devices, start=8):
        curves = [response(device.parameters, "c_t", frequency_hz, c_a, closure) for c_a in gains]
        labels = [f"$c_a$ = {c_a / 1000:g} kN s/m" for c_a in gains]
        law = f"under the {closure} damping law"
        title = f"Figure {number}: {device.name}, c_t = -F / v {law}"
        drawn = f"Figure {number}: {device.name}, $c_t = -F/v$ {law}"
        figures.append(
            (f"fig{number}_c_t_{device.name}", title, bode(curves, labels, drawn).figure)
        )
    return figures


def _captions(devices: Sequence[Device], gains: Sequence[float], closure: Closure) -> list[str]:
    """What each figure shows, in numbers computed from the devices."""
    by_name = {d.name: d.parameters for d in devices}
    at_rest = {d.name: features(d.parameters) for d in devices}
    strongest = max(gains)
    driven = {d.name: features(d.parameters, strongest, closure) for d in devices}

    def each(text: Callable[[str, Features], str]) -> str:
        return "; ".join(text(name, f) for name, f in at_rest.items())

    def resonance(name: str, f: Features) -> str:
        if not f.has_force_resonance:
            return f"{name} has no force resonance"
        return (
            f"{name} resonates at {f.resonance_frequency_hz:.3g} Hz, where the machine's "
            f"force is amplified {f.resonant_force_gain:.3g} times"
        )

    def low_and_high(name: str, f: Features) -> str:
        p = by_name[name]
        corner = float(np.asarray(p.c_eq)) / (2 * math.pi * float(np.asarray(p.m_eq)))
        # The mass shows as an inerter only where jw m_eq outweighs c_eq well
        # before the compliance takes over at the resonance.
        inerter = (
            f"an inerter band from c_eq / (2 pi m_eq) = {corner:.3g} Hz to the resonance"
            if corner < f.resonance_frequency_hz / 2
            else f"hardly an inerter: c_eq / (2 pi m_eq) = {corner:.3g} Hz lies so close to "
            "the resonance that the damping hides the mass"
        )
        return (
            f"{name} is a damper of {f.static_impedance_gain:.4g} N s/m at low frequency "
            f"with the machine idle (its open-circuit damping: c_eq in series with the leak "
            f"c_1). Towards its resonance at {f.resonance_frequency_hz:.3g} Hz the phase "
            f"rises from -180 deg towards -90 deg, the phase of an inerter "
            f"(F = -m_eq dv/dt), and peaks at {f.peak_phase_deg:.0f} deg at "
            f"{f.peak_phase_frequency_hz:.3g} Hz: {inerter}. Above the resonance the "
            f"compliance carries the force (phase towards -270 deg) and at high frequency "
            f"only c_m is left (|F/v| tends to {f.high_frequency_impedance:.3g} N s/m)"
        )

    def band(name: str, f: Features) -> str:
        at = f"c_a = {strongest / 1000:g} kN s/m"
        if not f.has_active_band:
            return f"{name} has no active band up to {at}."
        return (
            f"At {at}, Re c_t < 0 from {f.active_band_start_hz:.3g} to "
            f"{f.active_band_end_hz:.3g} Hz (down to {f.active_band_min_real_part:.3g} N s/m): "
            "in that active band the absorber, driven by a pure damping law, pushes energy "
            "into the suspension instead of taking it out."
        )

    speed = "v" if closure == "free-end" else "v_eq"

    def impedance(name: str, f: Features) -> str:
        p = by_name[name]
        low = complex(evaluate(p, "c_t", 0.0, strongest, closure)).real
        return (
            f"{name} under the {closure} law F_a = -c_a {speed}: c_t rises "
            f"with c_a at low frequency (from {at_rest[name].static_impedance_gain:.4g} N s/m "
            f"at c_a = 0 to {low:.4g} N s/m at {strongest / 1000:g} kN s/m, at 0 Hz). "
            + band(name, f)
        )

    return [
        "The machine's force reaches the suspension through the mass, the leak and the "
        "compliance: " + each(resonance) + ". A leak lowers the static gain below 1 "
        "(1 / (1 + c_eq / c_1)).",
        "At c_a = 0. " + ". ".join(low_and_high(n, f) for n, f in at_rest.items()) + ".",
        *[impedance(name, f) for name, f in driven.items()],
    ]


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
        Devices to compare (the two prototypes by default); each gets its
        ``c_t`` figure.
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
    captions = _captions(devices, gains, closure)
    for number, ((stem, title, figure), caption) in enumerate(
        zip(figures, captions, strict=True), start=1
    ):
        if progress is not None:
            progress(f"rendering figure {number}/{len(figures)}: {stem}")
        rendered = figure_files(figure, ("png", "svg"))  # type: ignore[arg-type]
        png = files[f"{stem}.png"] = rendered["png"]
        files[f"{stem}.svg"] = rendered["svg"]
        encoded = base64.b64encode(png).decode("ascii")
        sections.append(
            f'<figure><img alt="{html.escape(title)}" src="data:image/png;base64,{encoded}">'
            f'<figcaption><b>{html.escape(title)}</b> (<a href="{stem}.svg">SVG</a>). '
            f"{html.escape(caption)}</figcaption></figure>"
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
    if progress is not None:
        progress("designing controllers through each device")
    control_sections, tables, panels = [], [], []
    for device in devices:
        block, table, panel = _control(device)
        control_sections.append(block)
        tables.append(f"## {device.name}\n\n{table}")
        panels.append(panel)
    files["control_designs.md"] = "\n".join(tables).encode()
    title = "Control through each device: body acceleration per road displacement"
    figure = magnitude_panels(panels, title, "body acceleration / road  [1/s^2]")
    rendered = figure_files(figure, ("png", "svg"))
    files["control_designs.png"], files["control_designs.svg"] = rendered["png"], rendered["svg"]
    encoded = base64.b64encode(rendered["png"]).decode("ascii")
    control_sections.append(
        f'<figure><img alt="{html.escape(title)}" src="data:image/png;base64,{encoded}">'
        f'<figcaption><b>{html.escape(title)}</b> (<a href="control_designs.svg">SVG</a>). '
        "Each design's loop on the device, and the uncommanded device.</figcaption></figure>"
    )
    page = _page(
        comparison, _table_2(devices), sections, parameter_blocks, closure, control_sections
    )
    files["index.html"] = page.encode()
    return Report(files, comparison)


#: The paper's Table 2, row by row: the feature, and its label there.
_TABLE_2_ROWS = (
    ("resonance_frequency_hz", "resonance frequency"),
    ("static_force_gain", "static force gain"),
    ("resonant_force_gain", "resonant force gain"),
    ("static_impedance_gain", "static impedance gain"),
    ("resonant_impedance_gain", "resonant impedance gain"),
    ("peak_phase_deg", "phase lag at resonance (peak phase of F/v)"),
)


def _half_unit(published: float) -> float:
    """Half a unit in the last digit the paper gives (``2.6`` -> 0.05, ``30`` -> 5)."""
    text = repr(abs(published))
    if text.endswith(".0"):
        digits = text[:-2]
        return 0.5 * 10.0 ** (len(digits) - len(digits.rstrip("0")))
    return 0.5 * 10.0 ** -len(text.split(".")[1])


def _note(device: Device, key: str, published: float, computed: float) -> str:
    """Why a published value differs from the computed one, when it does beyond its digits."""
    if abs(published - computed) <= _half_unit(published) * (1 + 1e-9):
        return ""
    if key in ("static_force_gain", "static_impedance_gain"):
        s = 2j * math.pi * 0.1
        if key == "static_force_gain":
            low = abs(complex(evaluate(device.parameters, "H_a", s)))
        else:
            low = abs(complex(evaluate(device.parameters, "H_v", s)))
        if abs(published - low) < abs(published - computed):
            return (
                f"the published value is the curve's at 0.1 Hz ({low:.4g}), the left edge "
                "of the paper's figures, not the value at 0 Hz"
            )
    return (
        f"differs by {computed - published:+.3g} {FEATURE_UNITS[key]} "
        f"({(computed - published) / abs(published):+.1%}), more than the published digits "
        "allow: read off the paper's figure"
    )


def _table_2(devices: Sequence[Device]) -> str:
    """The paper's Table 2 beside the computed values, for the devices it lists."""
    listed = [d for d in devices if d.name in TABLE_2]
    if not listed:
        return "<p>None of these devices is in the paper's Table 2.</p>"
    head = "".join(
        f"<th>{html.escape(d.name)} {what}</th>" for d in listed for what in ("paper", "computed")
    )
    rows = []
    for key, label in _TABLE_2_ROWS:
        cells, notes = [], []
        for device in listed:
            published = TABLE_2[device.name][key]
            computed = float(features(device.parameters).as_dict()[key])
            cells += [format_number(published), format_number(computed)]
            note = _note(device, key, published, computed)
            if note:
                notes.append(f"{device.name}: {note}")
        rows.append(
            f"<tr><td>{html.escape(label)}</td><td>{html.escape(FEATURE_UNITS[key])}</td>"
            + "".join(f"<td>{html.escape(c)}</td>" for c in cells)
            + f"<td class=note>{html.escape('; '.join(notes))}</td></tr>"
        )
    return (
        f"<table><tr><th>feature</th><th>unit</th>{head}<th>note</th></tr>{''.join(rows)}</table>"
        "<p>All at c_a = 0 (the machine idle), as in the paper.</p>"
    )


def _control(device: Device) -> tuple[str, str, tuple[str, list[FrequencyResponse], list[str]]]:
    """The control section of one device: its HTML, its Markdown table, its figure panel."""
    # (the dense route: a few designs need not wait for numba to load)
    result = compare_designs(quarter_car("passenger"), device, road="C", speed=20.0, method="dense")
    f = frequency_grid(0.1, 100.0, 500)
    curves = [
        FrequencyResponse(
            f, transmissibility(loop, "body_acceleration", f), "body_acceleration", "1/s^2"
        )
        for loop in result.loops.values()
    ]
    rows = result.rows
    ideal, aware, passive = rows["ideal"], rows["absorber"], rows["uncommanded"]
    key = "weighted_body_acceleration_rms"
    power = float(ideal["mean_power_machine"])
    way = "drawn from the supply" if power < 0 else "taken from the motion"
    text = (
        f"<p>On {html.escape(device.name)}, the design for an ideal actuator promised a "
        f"weighted body acceleration of {float(ideal['promised_' + key]):.3g} m/s^2; "
        f"through the device it gives {float(ideal[key]):.3g} m/s^2 "
        f"(the uncommanded device: {float(passive[key]):.3g} m/s^2), with "
        f"{float(ideal['phase_margin_deg']):.3g} deg of phase margin at the actuator input "
        f"and {abs(power):.3g} W of mean machine power {way}. The design through the "
        f"device itself gives {float(aware[key]):.3g} m/s^2 with "
        f"{float(aware['phase_margin_deg']):.3g} deg of phase margin: what its model "
        "promised, since its model is the device.</p>"
    )
    if result.unstable_modes:
        text += (
            "<p>Unstable on the device: "
            + html.escape(
                "; ".join(
                    f"{name}: " + ", ".join(f"{m['frequency_hz']:.3g} Hz" for m in modes)
                    for name, modes in result.unstable_modes.items()
                )
            )
            + ".</p>"
        )
    block = f"<h3>{html.escape(device.name)}</h3>{text}{_html_table(result)}"
    sensed, sensed_html = _output_feedback(device)
    markdown = result.to_markdown() + "\n### LQG from two sensors\n\n" + sensed.to_markdown()
    return block + sensed_html, markdown, (device.name, curves, list(result.loops))


def _html_table(result: DesignComparison) -> str:
    """A comparison as an HTML table, one column per design."""
    names = list(result.rows)
    header = "".join(f"<th>{html.escape(h)}</th>" for h in ["quantity", "unit", *names])
    body = "".join(
        "<tr>"
        + "".join(
            f"<td>{html.escape(c)}</td>"
            for c in [key, unit, *_cells([result.rows[n][key] for n in names])]
        )
        + "</tr>"
        for key, unit in COLUMNS.items()
    )
    return f"<table><tr>{header}</tr>{body}</table>"


def _output_feedback(device: Device) -> tuple[DesignComparison, str]:
    """The LQG from the accelerometer and the ride-height sensor, on each model."""
    result = compare_designs(
        quarter_car("passenger"),
        device,
        ("ideal", "absorber"),
        road="C",
        speed=20.0,
        method="dense",
        synthesis="lqg",
    )
    key = "weighted_body_acceleration_rms"
    parts = []
    for name, row in result.rows.items():
        if name == "uncommanded":
            continue
        if row["stable_on_device"]:
            parts.append(f"designed on the {name} model it gives {float(row[key]):.3g} m/s^2")
        else:
            modes = ", ".join(
                f"{m['frequency_hz']:.3g} Hz" for m in result.unstable_modes.get(name, [])
            )
            parts.append(
                f"designed on the {name} model it destabilises the car through the device "
                f"(unstable at {modes})"
            )
    text = (
        "<p>Read from the body's accelerometer and the ride-height sensor instead of "
        "the whole state (an LQG: a Kalman filter with the same weights, the sensors' "
        "noise 1 mm/s^2 and 10 um per sqrt(Hz)), " + html.escape("; ".join(parts)) + ".</p>"
    )
    return result, text


def _page(
    comparison: Comparison,
    table_2: str,
    figures: list[str],
    parameters: list[str],
    closure: Closure,
    control: list[str],
) -> str:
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
        "body{font-family:sans-serif;max-width:60em;margin:auto;padding:1em;line-height:1.4}"
        "img{max-width:100%}table{border-collapse:collapse;margin:.5em 0}"
        "td,th{border:1px solid #ccc;padding:.2em .6em;text-align:right}"
        "td:first-child,td:nth-child(2){text-align:left}td.note{text-align:left;font-size:90%}"
        "figure{margin:1.5em 0}figcaption{font-size:95%}pre{white-space:pre-wrap}"
    )
    return (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        f"<title>emdamper report</title><style>{style}</style></head><body>"
        "<h1>Electromagnetic shock absorbers: the frequency-domain analysis reproduced</h1>"
        f"<p>This report reproduces the analysis of the paper <i>{html.escape(PAPER)}</i>: "
        "its Table 2 and its Figures 6 to 9, computed from the generalized five-parameter "
        "model of each device (its parameters are at the end). Sign convention: F is the "
        "force the absorber exerts on the suspension, v the free end's relative speed; "
        "F(s) = H_a F_a - H_v v.</p>"
        f"<h2>Table 2: the dynamic features, published and computed</h2>{table_2}"
        f"<h2>Figures</h2>{''.join(figures)}"
        "<h2>Every dynamic feature</h2>"
        f"<p>At c_a = 0; the natural frequency, damping ratio and active band are for the "
        f"{html.escape(closure)} closure (features.csv, .json and .md hold them all).</p>"
        f"<table><tr>{header}</tr>{rows}</table>"
        "<h2>Controller synthesis through the absorber</h2>"
        "<p>The paper's third use of the generalized model: with the relative speed as "
        "its input, a model-based controller sees the actuator as it is. One LQR (weights "
        "body_acceleration 1, suspension_deflection 1e4, tyre_deflection 1e5, "
        "actuator_force 1e-6, SI) is designed on each of three models of what lies between "
        "the command and the car (an ideal force, a force behind a 10 Hz lag, the device "
        "itself) and run on the device, in a passenger quarter car on an ISO 8608 class C "
        "road at 20 m/s (control_designs.md holds the tables).</p>"
        f"{''.join(control)}"
        f"<h2>Parameters</h2>{''.join(parameters)}</body></html>\n"
    )


def _cells(values: list[object]) -> list[str]:
    return [format_number(v) for v in values]
