import json
import math
import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose

import reference as ref
from emdamper import EHA, ROT, features
from emdamper.cli import main
from tolerances import ALGEBRAIC

CONTRACT = {
    "resonance_frequency_hz",
    "static_force_gain",
    "resonant_force_gain",
    "static_impedance_gain",
    "resonant_impedance_gain",
    "peak_phase_deg",
    "peak_phase_frequency_hz",
    "phase_at_force_resonance_deg",
    "phase_at_resonance_deg",  # deprecated, kept one release
}


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_features_json_contract(capsys):
    code, out, err = run(capsys, "features", "eha", "ROT", "--format", "json")
    assert code == 0
    assert err == ""
    data = json.loads(out)
    assert list(data) == ["EHA", "ROT"]
    for name, device in (("EHA", EHA), ("ROT", ROT)):
        assert CONTRACT <= set(data[name])
        expected = features(device.parameters)
        for key in CONTRACT:
            assert data[name][key] == expected.as_dict()[key]


def test_features_names_come_from_the_file_or_its_stem(capsys, tmp_path):
    named = tmp_path / "a.toml"
    named.write_text(
        'name = "Prototype 7"\n[parameters]\nm_eq=1\nc_eq=1\nc_1=inf\nc_m=1\nk_m=1e5\n'
    )
    stem = tmp_path / "my_stem.toml"
    stem.write_text("[parameters]\nm_eq=1\nc_eq=1\nc_1=inf\nc_m=1\nk_m=1e5\n")
    code, out, _ = run(capsys, "features", str(named), str(stem), "--format", "json")
    assert code == 0
    assert list(json.loads(out)) == ["Prototype 7", "my_stem"]


@pytest.mark.parametrize("fmt", ["table", "markdown", "csv"])
def test_features_text_formats(capsys, fmt):
    code, out, _ = run(capsys, "features", "eha", "rot", "--c-a", "3000", "--format", fmt)
    assert code == 0
    assert "EHA" in out
    assert "ROT" in out


def test_features_active_band_absent_is_null(capsys):
    code, out, _ = run(capsys, "features", "rot", "--format", "json")
    assert code == 0
    assert json.loads(out)["ROT"]["active_band_start_hz"] is None


def test_response_json_contract_is_H_v_itself(capsys):
    code, out, _ = run(
        capsys,
        "response",
        "eha",
        "--quantity",
        "H_v",
        "--frequencies",
        "0",
        "1",
        "10",
        "--format",
        "json",
    )
    assert code == 0
    data = json.loads(out)
    f = np.array(data["frequency_hz"])
    expected = ref.H_v(ref.jw(f), *ref.values(EHA.parameters))
    assert_allclose(np.array(data["real"]) + 1j * np.array(data["imag"]), expected, **ALGEBRAIC)
    assert_allclose(data["magnitude"], np.abs(expected), **ALGEBRAIC)
    assert data["real"][0] > 0
    assert data["phase_deg"][0] == 0.0


def test_response_csv_with_range_and_file_output(capsys, tmp_path):
    out_file = tmp_path / "r.csv"
    code, out, _ = run(
        capsys,
        "response",
        "rot",
        "--quantity",
        "c_t",
        "--c-a",
        "1000",
        "--f-min",
        "1",
        "--f-max",
        "100",
        "--points",
        "5",
        "--output",
        str(out_file),
    )
    assert code == 0
    assert out == ""
    lines = out_file.read_text().splitlines()
    assert lines[0] == "frequency_hz,real,imag,magnitude,phase_deg"
    assert len(lines) == 6
    first = [float(x) for x in lines[1].split(",")]
    expected = ref.c_t(ref.jw(1.0), 1000.0, *ref.values(ROT.parameters))
    assert_allclose(first[1] + 1j * first[2], expected, **ALGEBRAIC)
    code, _, err = run(capsys, "response", "rot", "--quantity", "H_a", "--output", str(out_file))
    assert code == 2
    assert "--force" in err
    assert out_file.read_text().splitlines()[0] == lines[0]
    assert len(out_file.read_text().splitlines()) == 6


def test_show_lumped_and_rotary(capsys, tmp_path):
    code, out, _ = run(capsys, "show", "rot")
    assert code == 0
    assert "k_m" in out
    assert "N/m" in out
    assert "inf" in out
    path = tmp_path / "screw.toml"
    path.write_text(
        '[rotary]\nJ_out="2e-3 kg m^2"\nlead="20 mm"\nc_1=inf\nc_m=50\nk_m="200 kN/m"\n'
    )
    code, out, _ = run(capsys, "show", str(path))
    assert code == 0
    assert "rotary inputs" in out
    assert "derived lumped parameters" in out
    assert "tau" in out
    code, out, _ = run(capsys, "show", str(path), "--format", "json")
    data = json.loads(out)
    assert data["parameters"]["c_1"] == "inf"
    assert math.isclose(data["rotary"]["tau"], 0.02 / (2 * math.pi))


def test_bode_writes_an_image(capsys, tmp_path):
    target = tmp_path / "b.png"
    code, _, err = run(
        capsys,
        "bode",
        "eha",
        "rot",
        "--quantity",
        "c_t",
        "--c-a",
        "0",
        "1000",
        "--output",
        str(target),
    )
    assert code == 0
    # Two devices times two gains; what was written, where, on stderr.
    assert err == f"emdamper bode: Bode plot of c_t (4 curves) written to {target}\n"
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    code, _, err = run(capsys, "bode", "eha", "--quantity", "H_v", "--output", str(target), "-q")
    assert (code, err) == (2, f"emdamper: {str(target)!r} exists; use --force to overwrite it\n")
    code, _, err = run(
        capsys, "bode", "eha", "--quantity", "H_v", "--output", str(target), "--force", "-q"
    )
    assert (code, err) == (0, "")


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["features", "nosuch"], "neither a preset"),
        (["features", "eha", "--c-a", "-5"], "c_a = -5.0 N s/m"),
        (["features", "eha", "--c-a", "abc"], "not a number"),
        (["features", "eha", "--format", "xml"], "invalid choice"),
        (["response", "eha"], "--quantity"),
        (["response", "eha", "--quantity", "H_v", "--f-min", "0"], "f_min = 0.0 Hz"),
        (["response", "eha", "--quantity", "H_v", "--frequencies", "-1"], "frequency_hz = -1.0 Hz"),
        (["response", "eha", "--quantity", "H_v", "--points", "1"], "points = 1"),
        (["bode", "eha", "--quantity", "H_a", "--output", "x.gif"], ".png, .svg, .pdf"),
        (["show", "bad.toml"], "cannot read device file"),
        (["frobnicate"], "invalid choice"),
        ([], "required"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(
    capsys, tmp_path, monkeypatch, argv, fragment
):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1
    assert fragment in err
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_bad_device_file_reports_the_key(capsys, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[parameters]\nm_eq="5 N/m"\nc_eq=1\nc_1=inf\nc_m=1\nk_m=1\n')
    code, _, err = run(capsys, "features", str(path))
    assert code == 2
    assert "parameters.m_eq" in err
    assert "kg" in err


@pytest.mark.slow
def test_module_and_console_script_entry_points(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "emdamper", "features", "rot", "--format", "json"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0
    assert "ROT" in json.loads(result.stdout)
    bad = subprocess.run(
        [sys.executable, "-m", "emdamper", "features", "nope"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert bad.returncode == 2
    assert bad.stderr.count("\n") == 1
