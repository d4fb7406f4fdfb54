import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import ROT
from emdamper.cli import main
from emdamper.simulation import dyno, simulate, sine

SUMMARY = {
    "peak_force",
    "rms_force",
    "energy_in",
    "energy_machine",
    "energy_dissipated",
    "balance_residual",
}
MACHINE = (
    '[machine]\nk_t = 0.5\nk_e = 0.5\nR = 0.2\nL = "0.5 mH"\n'
    'tau_m = 0.008333\ncurrent_limit = "40 A"\n'
)


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_simulate_json_summary_matches_the_library(capsys):
    code, out, err = run(
        capsys,
        "simulate",
        "rot",
        "--sine",
        "0.02,5",
        "--duration",
        "1",
        "--dt",
        "1e-4",
        "--c-a",
        "800",
        "--format",
        "json",
        "--quiet",
    )
    assert code == 0
    assert err == ""
    data = json.loads(out)
    assert SUMMARY <= set(data)
    record = sine(0.02, 5.0, 1.0, 1e-4)
    expected = simulate(ROT.parameters, record.time, velocity=record.velocity, c_a=800.0).summary()
    for key in SUMMARY:
        assert_allclose(data[key], expected[key], rtol=1e-12, atol=1e-300)
    assert data["balance_residual"] < 1e-9


def test_simulate_from_a_csv_to_a_csv(capsys, tmp_path):
    record = tmp_path / "in.csv"
    t = np.arange(200) * 1e-3
    record.write_text(
        "time,displacement\n"
        + "".join(
            f"{a!r},{b!r}\n"
            for a, b in zip(t.tolist(), (0.01 * np.sin(20 * t)).tolist(), strict=True)
        )
    )
    output = tmp_path / "out.csv"
    code, out, _ = run(
        capsys, "simulate", "eha", "--input", str(record), "--hold", "zoh", "--output", str(output)
    )
    assert code == 0
    assert "peak_force" in out
    lines = output.read_text().splitlines()
    assert lines[0].startswith("time [s],F [N]")
    assert len(lines) == 201
    code, _, err = run(capsys, "simulate", "eha", "--input", str(record), "--output", str(output))
    assert code == 2
    assert "--force" in err


def test_simulate_with_a_machine_and_limits(capsys, tmp_path):
    machine = tmp_path / "m.toml"
    machine.write_text(MACHINE)
    code, out, _ = run(
        capsys,
        "simulate",
        "rot",
        "--sine",
        "0.02,5",
        "--duration",
        "0.5",
        "--dt",
        "1e-4",
        "--c-a",
        "3000",
        "--machine",
        str(machine),
        "--format",
        "json",
    )
    data = json.loads(out)
    assert code == 0
    assert "energy_copper" in data
    assert data["balance_residual"] < 1e-9
    code, out, _ = run(
        capsys,
        "simulate",
        "rot",
        "--sine",
        "0.02,5",
        "--duration",
        "0.5",
        "--dt",
        "1e-4",
        "--machine",
        str(machine),
        "--r-ext",
        "2",
        "--format",
        "json",
    )
    data = json.loads(out)
    assert code == 0
    assert 0 < data["efficiency"] < 1
    code, out, _ = run(
        capsys,
        "simulate",
        "rot",
        "--noise",
        "0.2,1,30",
        "--duration",
        "1",
        "--dt",
        "1e-3",
        "--force-limit",
        "50",
        "--coulomb",
        "5",
        "--c-a",
        "2000",
        "--format",
        "json",
    )
    assert code == 0
    assert json.loads(out)["balance_residual"] < 1e-9


def test_dyno_json_and_files(capsys, tmp_path):
    target = tmp_path / "dyno"
    code, out, _ = run(
        capsys,
        "dyno",
        "rot",
        "--amplitude",
        "0.01",
        "--frequencies",
        "1",
        "4",
        "--c-a",
        "500",
        "--output",
        str(target),
        "--format",
        "json",
    )
    assert code == 0
    rows = json.loads(out)
    assert [set(r) for r in rows] == [
        {"frequency_hz", "peak_velocity", "peak_force", "energy_per_cycle"}
    ] * 2
    expected = dyno(ROT.parameters, 0.01, [1.0, 4.0], 500.0).table()
    assert rows == expected
    assert {p.name for p in target.iterdir()} == {
        "dyno.csv",
        "dyno.json",
        "dyno_loops.png",
        "dyno_loops.svg",
    }
    assert json.loads((target / "dyno.json").read_text()) == expected
    code, _, err = run(
        capsys, "dyno", "rot", "--amplitude", "0.01", "--frequencies", "1", "--output", str(target)
    )
    assert code == 2
    assert "not empty" in err


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["simulate", "rot"], "one of the arguments --input --sine"),
        (["simulate", "rot", "--sine", "0.02"], "must be 2 numbers"),
        (["simulate", "rot", "--sine", "0.02,5"], "needs --duration T and --dt DT"),
        (["simulate", "rot", "--sine", "0.02,5", "--duration", "1", "--dt", "0"], "dt = 0.0 s"),
        (
            [
                "simulate",
                "rot",
                "--sine",
                "0.02,5",
                "--duration",
                "1",
                "--dt",
                "1e-3",
                "--mode",
                "shunt",
            ],
            "needs --machine",
        ),
        (["simulate", "rot", "--input", "missing.csv"], "cannot read record"),
        (
            ["simulate", "rot", "--sine=-1,5", "--duration", "1", "--dt", "1e-3"],
            "amplitude = -1.0 m",
        ),
        (
            [
                "simulate",
                "rot",
                "--sine",
                "0.02,5",
                "--duration",
                "1",
                "--dt",
                "1e-3",
                "--output",
                "x.txt",
            ],
            "must end in .csv",
        ),
        (["dyno", "rot", "--amplitude", "0.01"], "--frequencies"),
        (["dyno", "rot", "--amplitude", "-0.01", "--frequencies", "1"], "amplitude = -0.01 m"),
        (
            [
                "simulate",
                "rot",
                "--sine",
                "0.02,5",
                "--duration",
                "1",
                "--dt",
                "1e-3",
                "--force-limit",
                "-5",
            ],
            "force = -5.0 N",
        ),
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
    assert list(tmp_path.iterdir()) == []


def test_malformed_csv_exits_2_naming_line_and_column(capsys, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("time,velocity\n0,0.1\n0.001,oops\n")
    code, _, err = run(capsys, "simulate", "rot", "--input", str(bad))
    assert code == 2
    assert "line 3, column velocity" in err


def test_progress_lines_when_not_a_terminal_and_none_when_quiet(capsys):
    # Piped or in CI: a line per quarter of the work, rising to 100 %.
    argv = ["simulate", "rot", "--sine", "0.02,5", "--duration", "2", "--dt", "1e-5"]
    code, _, err = run(capsys, *argv)
    assert code == 0
    lines = err.splitlines()
    assert lines[-1] == "simulate: 100 %"
    percents = [int(line.removeprefix("simulate: ").removesuffix(" %")) for line in lines]
    assert percents == sorted(set(percents))
    assert set(percents) <= {0, 25, 50, 75, 100}
    code, _, err = run(capsys, *argv, "--quiet")
    assert (code, err) == (0, "")


def test_progress_bar_on_a_terminal(capsys, monkeypatch):
    import sys

    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    code = main(["simulate", "rot", "--sine", "0.02,5", "--duration", "1", "--dt", "1e-4"])
    err = capsys.readouterr().err
    assert code == 0
    assert "simulate: [" in err
    assert "100%" in err


@pytest.mark.parametrize("r_ext", ["-1", "nan", "inf"])
@pytest.mark.parametrize(
    "command",
    [
        "simulate rot --sine 0.01,2 --duration 0.5 --dt 1e-3",
        "dyno rot --amplitude 0.01 --frequencies 2",
        "ride rot --vehicle matlab --road-class C --speed 20",
    ],
)
def test_a_negative_or_non_finite_shunt_resistance_is_refused(command, r_ext, capsys, tmp_path):
    # Accepted, -1 ohm gave forces of 1e163 N and a balance residual of 0.
    machine = tmp_path / "m.toml"
    machine.write_text(MACHINE)
    argv = [*command.split(), "--machine", str(machine), f"--r-ext={r_ext}"]
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    shown = {"-1": "-1.0", "nan": "nan", "inf": "inf"}[r_ext]
    assert err == (f"emdamper: R_ext = {shown} ohm is not allowed: R_ext must be finite and >= 0\n")


def test_a_short_circuited_machine_is_a_valid_shunt(capsys, tmp_path):
    machine = tmp_path / "m.toml"
    machine.write_text(MACHINE)
    argv = "dyno rot --amplitude 0.01 --frequencies 2 --format json".split()
    code, out, _ = run(capsys, *argv, "--machine", str(machine), "--r-ext", "0", "-q")
    assert code == 0
    assert json.loads(out)[0]["peak_force"] > 0
