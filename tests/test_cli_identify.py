import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import EHA, ROT, InputError
from emdamper.cli import main
from emdamper.identification import synthesize_frequency
from emdamper.io import read_device
from emdamper.io.measurements import frequency_data_from_csv, frequency_data_to_csv

JSON_KEYS = {
    "model",
    "parameters",
    "standard_errors",
    "confidence_95",
    "identifiable",
    "residual_rms",
}


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_synth_then_fit_round_trip(capsys, tmp_path):
    data, fitted = tmp_path / "rot.csv", tmp_path / "fitted.toml"
    code, _, _ = run(capsys, "synth", "rot", "--noise", "0", "--output", str(data))
    assert code == 0
    code, out, _ = run(
        capsys, "fit", str(data), "--quantity", "H_v", "--format", "json", "--output", str(fitted)
    )
    assert code == 0
    result = json.loads(out)
    assert JSON_KEYS <= set(result)
    assert result["model"] == "rigid"
    assert result["parameters"]["c_1"] == "inf"  # JSON has no infinity: c_1 of a rigid fit is "inf"
    assert_allclose(result["parameters"]["k_m"], ROT.parameters.k_m, rtol=1e-6)
    # The fitted file is accepted by every other command.
    device = read_device(fitted)
    assert_allclose(device.parameters.m_eq, ROT.parameters.m_eq, rtol=1e-6)
    assert math.isinf(device.parameters.c_1)
    for command in (
        ["features", str(fitted), "--format", "json"],
        ["response", str(fitted), "--quantity", "H_a", "--format", "json"],
        [
            "simulate",
            str(fitted),
            "--sine",
            "0.01,5",
            "--duration",
            "0.5",
            "--dt",
            "1e-3",
            "--output",
            str(tmp_path / "run.csv"),
        ],
        ["dyno", str(fitted), "--amplitude", "0.01", "--frequencies", "2", "5", "--format", "json"],
        [
            "ride",
            str(fitted),
            "--vehicle",
            "matlab",
            "--road-class",
            "C",
            "--speed",
            "20",
            "--c-a",
            "1000",
            "--format",
            "json",
        ],
    ):
        assert run(capsys, *command)[0] == 0, command
    # the correlation of the fitted log-parameters, a symmetric matrix with unit diagonal
    matrix = np.array(result["correlation"], dtype=float)
    assert matrix.shape == (len(result["fitted"]),) * 2
    assert_allclose(matrix, matrix.T)
    assert_allclose(np.diag(matrix), 1.0)
    assert run(capsys, "fit", str(data), "--quantity", "H_v", "--output", str(fitted))[0] == 2


def test_fit_with_fixed_values_and_a_table(capsys, tmp_path):
    data = tmp_path / "eha.csv"
    data.write_text(
        frequency_data_to_csv(
            synthesize_frequency(EHA.parameters, "c_t", np.logspace(-1, 3, 150), 0.01, 4, 1500.0)
        )
    )
    code, out, _ = run(
        capsys,
        "fit",
        str(data),
        "--quantity",
        "c_t",
        "--c-a",
        "1500",
        "--fix",
        "c_m=50",
        "--model",
        "leaky",
    )
    assert code == 0
    assert "model: leaky" in out
    assert "95 % interval" in out


def test_magnitude_phase_files_and_weights():
    text = "frequency_hz,magnitude,phase_deg,sigma\n1,2,90,0.1\n2,3,45,0.1\n"
    data = frequency_data_from_csv(text, "H_v")
    assert_allclose(data.response, [2j, 3 * np.exp(1j * np.pi / 4)], atol=1e-15)
    assert_allclose(data.sigma, [0.1, 0.1])
    weighted = frequency_data_from_csv("frequency_hz,real,imag,weight\n1,1,0,4\n", "H_v")
    assert_allclose(weighted.sigma, [0.25])


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("real,imag\n1,0\n", "line 1: missing column frequency_hz"),
        ("frequency_hz,real\n1,0\n", "give the columns real, imag or magnitude, phase_deg"),
        ("frequency_hz,real,imag\n1,1,0\n2,x,0\n", "line 3, column real: 'x' is not a number"),
        (
            "frequency_hz,real,imag\n1,1,0\n-2,1,0\n",
            r"line 3, column frequency_hz: -2\.0 must be > 0",
        ),
        ("frequency_hz,real,imag\n1,1,\n", "line 2, column imag: the cell is blank"),
        ("frequency_hz,real,imag\n1,1,0\n1,2,0\n", "a frequency appears twice"),
        ("", "the file is empty"),
    ],
)
def test_malformed_measurements_name_the_line_and_column(text, match):
    with pytest.raises(InputError, match=match):
        frequency_data_from_csv(text, "H_v", source="m.csv")


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["fit", "missing.csv", "--quantity", "H_v"], "cannot read data file"),
        (["fit", "x.csv", "--quantity", "time"], "cannot read record"),
        (["fit", "x.csv", "--quantity", "H_v", "--fix", "mass=3"], "NAME=VALUE"),
        (["synth", "eha", "--kind", "dyno", "--amplitude", "0", "--output", "d"], "amplitude"),
        (["synth", "eha", "--output", "d.txt"], "must end in .csv"),
        (["fit", "x.csv", "--quantity", "H_v", "--plot", "p.txt"], "--plot 'p.txt'"),
    ],
)
def test_bad_fit_input_exits_2(capsys, tmp_path, monkeypatch, argv, fragment):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1
    assert fragment in err
    assert list(tmp_path.iterdir()) == []


def test_dyno_records_round_trip_through_the_cli(capsys, tmp_path):
    # synth --kind dyno writes one record per frequency; fit --quantity time
    # reads them back (sine fits -> H_v -> parameters). With no noise the only
    # error is the dynamometer's time discretization, so 1 % holds with margin.
    records, fitted = tmp_path / "rig", tmp_path / "fitted.toml"
    code, _, _ = run(capsys, "synth", "eha", "--kind", "dyno", "--output", str(records))
    assert code == 0
    files = sorted(records.glob("*.csv"))
    assert len(files) == 12  # the dyno default grid
    code, out, _ = run(
        capsys,
        "fit",
        *map(str, files),
        "--quantity",
        "time",
        "--format",
        "json",
        "--output",
        str(fitted),
    )
    assert code == 0
    assert json.loads(out)["model"] == "leaky"
    got = read_device(fitted).parameters
    for name in ("m_eq", "c_eq", "c_1", "c_m", "k_m"):
        assert_allclose(getattr(got, name), getattr(EHA.parameters, name), rtol=1e-2)
    # a second run refuses to write into the filled directory and leaves it as it was
    before = {f.name: f.read_bytes() for f in files}
    code, _, err = run(capsys, "synth", "rot", "--kind", "dyno", "--output", str(records))
    assert code == 2
    assert "--force" in err
    assert {f.name: f.read_bytes() for f in sorted(records.glob("*.csv"))} == before


def test_fit_plot_shows_the_data_over_the_fitted_model(capsys, tmp_path):
    from emdamper.identification import fit_frequency
    from emdamper.plotting import fit_plot

    data = synthesize_frequency(EHA.parameters, "H_v", np.logspace(0, 2, 30), noise=0.01, seed=2)
    result = fit_frequency(data)
    figure = fit_plot([data], result)
    magnitude, phase = figure.axes
    markers = [line for line in magnitude.lines if line.get_linestyle() == "None"]
    assert len(markers) == 1
    assert_allclose(markers[0].get_ydata(), np.abs(data.response))
    # the phase markers sit on the model's branch: within a few degrees of it
    (curve_phase, marker_phase) = phase.lines
    model = np.interp(
        np.log(data.frequency_hz), np.log(curve_phase.get_xdata()), curve_phase.get_ydata()
    )
    assert np.max(np.abs(marker_phase.get_ydata() - model)) < 5.0
    # and through the CLI, an image file
    path = tmp_path / "s.csv"
    path.write_text(frequency_data_to_csv(data))
    plot = tmp_path / "fit.png"
    code, _, _ = run(capsys, "fit", str(path), "--quantity", "H_v", "--plot", str(plot))
    assert code == 0
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_a_broadband_record_takes_the_direct_route_through_the_cli(capsys, tmp_path):
    # synth --kind random writes one record of band-limited speed noise; fit
    # --quantity time sees that it is not a sine test and fits the simulated
    # force to the measured one. Noise-free: the engine's own data, so the
    # truth is recovered to 1e-6.
    record, fitted, plot = tmp_path / "r.csv", tmp_path / "fitted.toml", tmp_path / "fit.svg"
    code, _, _ = run(
        capsys, "synth", "rot", "--kind", "random", "--duration", "5", "--output", str(record)
    )
    assert code == 0
    assert record.read_text().splitlines()[0] == "time [s],velocity [m/s],force [N]"
    code, out, _ = run(
        capsys,
        "fit",
        str(record),
        "--quantity",
        "time",
        "--format",
        "json",
        "--output",
        str(fitted),
        "--plot",
        str(plot),
    )
    result = json.loads(out)
    assert code == 0
    assert result["model"] == "rigid"
    assert result["parameters"]["c_1"] == "inf"
    assert result["points"] == len(record.read_text().splitlines()) - 1
    got = read_device(fitted).parameters
    for name in ("m_eq", "c_eq", "c_m", "k_m"):
        assert_allclose(getattr(got, name), getattr(ROT.parameters, name), rtol=1e-6)
    assert plot.read_text().lstrip().startswith("<?xml")
    # the frequency route is refused for a broadband record, naming the record
    code, _, err = run(capsys, "fit", str(record), "--quantity", "time", "--route", "frequency")
    assert code == 2
    assert "record 0" in err
    assert err.count("\n") == 1


def test_fit_machine_reports_the_electrical_constants(capsys, tmp_path):
    # A driven machine's record (current loop, voltage measured), noise-free;
    # the constants come back to 1e-3 (the current's hold between samples).
    from emdamper.identification import synthesize_electrical
    from emdamper.io.records import record_to_csv
    from emdamper.machine import Machine
    from emdamper.simulation import band_limited_noise

    machine = Machine(k_t=0.5, k_e=0.5, R=0.8, L=2e-3, tau_m=0.01, bandwidth_hz=200.0)
    motion = band_limited_noise(0.1, 0.5, 100.0, 1.0, 1e-4, seed=1)
    command = 200.0 * band_limited_noise(1.0, 0.5, 100.0, 1.0, 1e-4, seed=2).velocity
    path = tmp_path / "drive.csv"
    path.write_text(record_to_csv(synthesize_electrical(ROT.parameters, machine, motion, command)))
    code, out, _ = run(
        capsys, "fit-machine", "rot", str(path), "--tau-m", "0.01", "--format", "json"
    )
    result = json.loads(out)
    assert code == 0
    assert result["mode"] == "current"
    truth = {"K_f": 50.0, "K_e": 50.0, "R": 0.8, "L": 2e-3, "k_t": 0.5, "k_e": 0.5}
    for name, value in truth.items():
        assert_allclose(result["values"][name], value, rtol=1e-3, err_msg=name)
        assert result["identifiable"][name]
    assert result["units"]["L"] == "H"
    # the transmission may come from a machine file instead
    from emdamper.io.machines import machine_to_toml

    spec = tmp_path / "machine.toml"
    spec.write_text(machine_to_toml(machine))
    code, out, _ = run(capsys, "fit-machine", "rot", str(path), "--machine", str(spec))
    assert code == 0
    assert "k_t" in out
    assert "N m/A" in out
    # a shunt fit without its resistance is one clear line and exit 2
    code, out, err = run(capsys, "fit-machine", "rot", str(path), "--mode", "shunt")
    assert code == 2
    assert out == ""
    assert "R_ext" in err
    assert err.count("\n") == 1
