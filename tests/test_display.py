"""Records show themselves concisely: a few lines of text, an HTML table in notebooks."""

import math

import numpy as np
import pytest

from emdamper import EHA, ROT, Parameters, evaluate, features, frequency_grid, response
from emdamper.display import Table, format_number, summary


def test_format_number_and_summary():
    assert format_number(2e5) == "200000"
    assert format_number(math.nan) == "none"
    assert (format_number(math.inf), format_number(-math.inf)) == ("inf", "-inf")
    assert (format_number(True), format_number(np.bool_(False))) == ("yes", "no")
    assert summary(np.float64(5.6)) == "5.6"
    assert summary(np.array(3.0)) == "3"
    assert summary(np.linspace(1.0, 40.0, 100)) == "100 values, 1 to 40"
    assert summary(np.array([2.0, np.nan, 7.0])) == "3 values, 2 to 7"
    assert summary(np.full(4, 50.0)) == "4 values, all 50"
    assert summary(np.full(3, np.nan)) == "3 values, all none"
    assert summary(np.zeros((3, 5))) == "3x5, all 0"
    assert summary(np.array([], dtype=float)) == "0 values"
    assert summary(np.array([True, False, True])) == "3 values, 2 yes"
    assert summary("uncomfortable") == "uncomfortable"


def test_a_table_aligns_its_text_and_escapes_its_html():
    table = Table("T <1>", [("a", 1.5, "m"), ("longer", np.arange(3.0), "N s/m"), ("c", "x&y", "")])
    assert table.text().splitlines() == [
        "T <1>",
        "  a" + " " * 20 + "1.5  m",
        "  longer  3 values, 0 to 2  N s/m",
        "  c" + " " * 20 + "x&y",
    ]
    page = table.html()
    assert page.startswith("<table>") and page.endswith("</table>")
    assert "T &lt;1&gt;" in page and "x&amp;y" in page and "<td>N s/m</td>" in page
    assert page.count("<tr>") == 4  # the header and three rows


def _assert_concise(record, must_show):
    text = repr(record)
    assert len(text.splitlines()) <= 30
    assert len(text) <= 3000
    for piece in must_show:
        assert piece in text, piece
    html = record._repr_html_()
    assert html.startswith("<table>")
    assert must_show[0] in html


def test_features_and_responses_show_their_values_with_units():
    f = features(ROT.parameters, 2000.0)
    _assert_concise(f, ["Features (c_a = 2000 N s/m, free-end closure)", "29.4684  Hz"])
    r = response(ROT.parameters, "c_t", frequency_grid(0.1, 1000.0, 10**5), 2000.0)
    _assert_concise(r, ["FrequencyResponse of c_t", "100000 values, 0.1 to 1000  Hz"])


def test_a_response_table_names_its_law_and_each_row_with_its_unit():
    # The exact caption and rows: the law only for c_t, each row's unit, and
    # the magnitude's range against |c_t| evaluated directly.
    frequencies = [1.0, 10.0]
    r = response(ROT.parameters, "c_t", frequencies, 2000.0, closure="machine")
    lines = repr(r).splitlines()
    assert lines[0] == "FrequencyResponse of c_t, c_a = 2000 N s/m, machine closure"
    assert [line.split()[0] for line in lines[1:]] == ["frequency_hz", "magnitude", "phase_deg"]
    assert lines[1].endswith("  Hz") and lines[3].endswith("  deg")
    assert lines[2].endswith("  N s/m")
    direct = np.abs(
        evaluate(ROT.parameters, "c_t", 2j * np.pi * np.array(frequencies), 2000.0, "machine")
    )
    assert f"{direct.min():g} to {direct.max():g}" in lines[2]
    assert "2 values, 1 to 10" in lines[1]
    plain = repr(response(ROT.parameters, "H_a", frequencies)).splitlines()
    assert plain[0] == "FrequencyResponse of H_a"
    assert plain[2].endswith("  N/N")
    assert "machine closure" in r._repr_html_()


def test_a_batch_of_features_shows_ranges():
    m = np.linspace(1.0, 40.0, 1000)
    family = Parameters(m_eq=m, c_eq=300.0, c_1=np.inf, c_m=50.0, k_m=2e5)
    _assert_concise(features(family), ["Features", "1000 values"])
    page = family._repr_html_()
    assert "Parameters (1000 devices)" in page and "1000 values, 1 to 40" in page
    # A single device keeps the repr that rebuilds it.
    assert eval(repr(ROT.parameters), {"Parameters": Parameters, "inf": math.inf}) == ROT.parameters


def test_simulations_and_dyno_tests_show_summaries_not_samples():
    from emdamper.simulation import dyno, simulate

    t = np.arange(0.0, 5.0, 1e-5)
    run = simulate(ROT.parameters, t, displacement=0.01 * np.sin(2 * np.pi * 2 * t))
    _assert_concise(run, ["Simulation (foh hold)", "500000", "balance_residual"])
    result = dyno(EHA.parameters, 0.005, np.geomspace(0.5, 20.0, 12))
    _assert_concise(result, ["DynoResult (12 frequencies)", "at 0.5 Hz", "J per cycle"])
    peak = result.peak_force[0]
    assert f"{peak:.4g} N" in repr(result)


def test_ride_metrics_and_fits_show_values_units_and_uncertainty():
    from emdamper.identification import fit_frequency, synthesize_frequency
    from emdamper.vehicle import Law, build_ride, quarter_car, ride_metrics

    model = build_ride(quarter_car("matlab"), ROT.parameters, Law("viscous", 1e3))
    metrics = ride_metrics(model, "C", 20.0)
    _assert_concise(metrics, ["RideMetrics (lyapunov route)", "m/s^2", "comfort (ISO 2631-1)"])
    data = synthesize_frequency(ROT.parameters, "H_v", frequency_grid(0.1, 1000.0, 80), 0.01, 3)
    fit = fit_frequency([data])
    _assert_concise(fit, ["FitResult (rigid", "±", "k_m"])
    se = fit.standard_errors["m_eq"]
    assert f"± {se:.3g}" in repr(fit)


@pytest.mark.parametrize(
    "name",
    ["Features", "FrequencyResponse", "Simulation", "DynoResult", "RideMetrics", "FitResult"],
)
def test_the_generated_dataclass_repr_is_not_used(name):
    # A dataclass repr would print every array whole: each record opts out.
    import dataclasses
    import importlib

    modules = [
        "emdamper.features",
        "emdamper.frequency",
        "emdamper.simulation.absorber",
        "emdamper.simulation.dyno",
        "emdamper.vehicle.metrics",
        "emdamper.identification.fitting",
    ]
    loaded = [importlib.import_module(m) for m in modules]
    cls = next(getattr(m, name) for m in loaded if hasattr(m, name))
    assert dataclasses.is_dataclass(cls)
    assert cls.__repr__.__module__ == "emdamper.display"
