import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose

import emdamper.plotting as plotting
from emdamper import EHA, ROT, frequency_grid, response


def curves(quantity="F/v"):
    f = frequency_grid(0.1, 1000.0, 200)
    return [response(d.parameters, quantity, f) for d in (EHA, ROT)]


def test_bode_returns_handles_with_units_and_data():
    plot = plotting.bode(curves(), ["EHA", "ROT"])
    assert len(plot.lines) == 2
    magnitude, phase = plot.lines[1]
    assert_allclose(magnitude.get_ydata(), curves()[1].magnitude)
    assert_allclose(phase.get_ydata(), curves()[1].phase_deg)
    assert plot.magnitude_axes.get_ylabel() == "$|F/v|$  [N s/m]"
    assert "[deg]" in plot.phase_axes.get_ylabel()
    assert "[Hz]" in plot.phase_axes.get_xlabel()
    assert plot.magnitude_axes.get_xscale() == "log"
    assert plot.magnitude_axes.get_yscale() == "log"
    assert [t.get_text() for t in plot.magnitude_axes.get_legend().get_texts()] == ["EHA", "ROT"]


def test_bode_draws_into_given_axes():
    from matplotlib.figure import Figure

    figure = Figure()
    axes = figure.subplots(2, 1)
    plot = plotting.bode(curves("H_a"), ["a", "b"], title="mine", axes=tuple(axes))
    assert plot.figure is figure
    assert plot.magnitude_axes.get_title() == "mine"


def test_rendering_and_argument_checks():
    plot = plotting.bode(curves(), ["EHA", "ROT"])
    assert plotting.figure_bytes(plot.figure, "png")[:4] == b"\x89PNG"
    assert b"<svg" in plotting.figure_bytes(plot.figure, "svg")[:400]
    with pytest.raises(ValueError, match="one label per response"):
        plotting.bode(curves(), ["only one"])


def test_plotting_never_touches_pyplot():
    code = (
        "import sys; from emdamper import EHA, response; from emdamper.plotting import bode\n"
        "bode([response(EHA.parameters, 'H_a', [1.0, 2.0])], ['x'])\n"
        "print('matplotlib.pyplot' in sys.modules)"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == "False"


def test_time_histories_of_a_ride_run():
    from emdamper import EHA as device
    from emdamper.vehicle import Law, build_ride, bump, quarter_car, simulate_ride

    run = simulate_ride(
        build_ride(quarter_car("matlab"), device.parameters, Law("viscous", 800.0)),
        bump(0.05, 0.5, 10.0, 2.0, 1e-3),
    )
    names = ["body_acceleration", "suspension_deflection", "dynamic_tyre_load"]
    figure = plotting.time_histories(
        run.time, {n: run.signals[n] for n in names}, {"body_acceleration": "m/s^2"}, "bump"
    )
    assert len(figure.axes) == 3
    assert "[m/s$^{2}$]" in figure.axes[0].get_ylabel()
    assert plotting.figure_bytes(figure, "png")[:4] == b"\x89PNG"


def test_unknown_quantities_get_an_unwrapped_phase():
    from emdamper.frequency import FrequencyResponse

    f = np.linspace(1.0, 10.0, 200)
    record = FrequencyResponse(f, np.exp(-1j * 2 * np.pi * f * 0.3), "delay", "-")
    assert_allclose(record.phase_deg, -360 * f * 0.3 + 360 * np.round(f[0] * 0.3), atol=1e-9)


def test_dyno_loops_show_the_damper_force_rising_with_the_speed():
    # The dynamometer convention: -F (F is the force on the suspension),
    # positive in rebound; a damper's force-velocity loop then rises.
    from emdamper.simulation import dyno

    result = dyno(EHA.parameters, 0.005, [1.0, 4.0])
    figure = plotting.dyno_loops(result)
    left, right = figure.axes
    assert "-F" in left.get_ylabel()
    assert "rebound > 0" in left.get_ylabel()
    for k, loop in enumerate(result.loops):
        assert_allclose(left.lines[k].get_ydata(), -loop["force"])
        assert_allclose(right.lines[k].get_ydata(), -loop["force"])
        assert_allclose(right.lines[k].get_xdata(), loop["velocity"])
        slope = np.polyfit(loop["velocity"], -loop["force"], 1)[0]
        assert slope > 0.5 * float(EHA.parameters.c_eq)


def test_bode_takes_one_response_without_labels():
    one = curves("c_t")[0]
    plot = plotting.bode(one)
    assert len(plot.lines) == 1
    assert plot.magnitude_axes.get_legend() is None
    assert plot.magnitude_axes.get_ylabel() == "$|c_t|$  [N s/m]"
    assert plot.magnitude_axes.get_title() == "$c_t = -F/v$"
    assert plotting.bode(one, "ROT").magnitude_axes.get_legend().get_texts()[0].get_text() == "ROT"
    with pytest.raises(ValueError, match="2 labels for 1 responses"):
        plotting.bode(one, ["a", "b"])
    with pytest.raises(ValueError, match="at least one response"):
        plotting.bode([])


def test_seven_curves_stay_apart_by_colour_and_line_style():
    f = frequency_grid(0.1, 100.0, 50)
    gains = [0.0, 500.0, 1000.0, 2000.0, 4000.0, 8000.0, 16000.0]
    curves_ = [response(ROT.parameters, "c_t", f, c) for c in gains]
    plot = plotting.bode(curves_, [f"{c:g}" for c in gains])
    pairs = [(m.get_color(), m.get_linestyle()) for m, _ in plot.lines]
    assert len(set(pairs)) == 7
    assert len({style for _, style in pairs}) == 4
    # The phase curve keeps its magnitude curve's look.
    assert all(p.get_linestyle() == m.get_linestyle() for m, p in plot.lines)


def test_the_fit_plot_draws_one_standard_deviation_where_it_is_known():
    from emdamper.identification import fit_frequency
    from emdamper.identification.frequency_fit import FrequencyData

    f = np.geomspace(1.0, 200.0, 15)
    truth = response(ROT.parameters, "H_v", f).response
    sigma = 0.05 * np.abs(truth)
    data = FrequencyData(f, truth, "H_v", sigma=sigma)
    figure = plotting.fit_plot([data], fit_frequency([data]))
    magnitude_axes, phase_axes = figure.axes
    (bars,) = magnitude_axes.containers
    segments = bars.lines[2][0].get_segments()
    assert_allclose([seg[1, 1] - seg[0, 1] for seg in segments], 2 * sigma / np.sqrt(2))
    (phase_bars,) = phase_axes.containers
    half = [0.5 * (seg[1, 1] - seg[0, 1]) for seg in phase_bars.lines[2][0].get_segments()]
    assert_allclose(half, np.degrees(sigma / np.sqrt(2) / np.abs(truth)))
    labels = [t.get_text() for t in magnitude_axes.get_legend().get_texts()]
    assert labels == ["$H_v$, fitted", "measured, ±1 standard deviation"]
    bare = plotting.fit_plot([FrequencyData(f, truth, "H_v")], fit_frequency([data]))
    texts = [t.get_text() for t in bare.axes[0].get_legend().get_texts()]
    assert texts[-1] == "measured (no uncertainty given)"


def test_log_axes_are_labelled_in_plain_numbers_however_narrow():
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    wide = plotting.bode(response(EHA.parameters, "H_a", frequency_grid(0.1, 1000.0, 200)))
    narrow = plotting.bode(response(EHA.parameters, "H_v", frequency_grid(2.0, 8.0, 50)))
    for plot in (wide, narrow):
        FigureCanvasAgg(plot.figure).draw()
    labels = [t.get_text() for t in wide.phase_axes.xaxis.get_majorticklabels()]
    assert {"0.1", "1", "10", "100", "1000"} <= set(labels)
    assert not any("$" in text or "^" in text for text in labels)  # no mathtext powers
    # Under one decade no power of ten falls inside: the minor ticks carry numbers.
    shown = [
        t.get_text()
        for t in narrow.phase_axes.xaxis.get_majorticklabels()
        + narrow.phase_axes.xaxis.get_minorticklabels()
        if t.get_text() and 2.0 <= float(t.get_position()[0]) <= 8.0
    ]
    assert len(shown) >= 2
    assert all(float(text) == pytest.approx(float(text)) for text in shown)


def test_several_formats_from_one_layout_are_those_rendered_alone():
    figure = plotting.bode(response(ROT.parameters, "H_v", frequency_grid(0.1, 1000.0, 100))).figure
    engine = figure.get_layout_engine()
    both = plotting.figure_files(figure, ("png", "svg"))
    assert figure.get_layout_engine() is engine  # restored
    assert both["png"] == plotting.figure_bytes(figure, "png")
    assert both["png"].startswith(b"\x89PNG")
    assert both["svg"].lstrip().startswith(b"<?xml") and b"</svg>" in both["svg"]
    # The SVG laid out by the PNG's pass places the axes where its own would.
    alone = plotting.figure_bytes(figure, "svg")
    import re

    def frames(svg):
        return re.findall(rb'<g id="patch_\d+">\s*<path d="M ([\d.]+) ([\d.]+)', svg)[:3]

    assert len(frames(alone)) == 3
    for (x1, y1), (x2, y2) in zip(frames(both["svg"]), frames(alone), strict=True):
        assert abs(float(x1) - float(x2)) < 1.0 and abs(float(y1) - float(y2)) < 1.0
