"""Every command that writes a directory checks its target once, the same way, before the work.

The three directory outputs (``report``, ``dyno --output``, ``synth --kind
dyno``) refuse a target that is a file, or a non-empty directory without
``--force``, before they compute anything: a refusal after several seconds
of rendering would waste them, and the rule is the one of
:func:`emdamper.io.write_files`.
"""

import json
import math

import pytest

import emdamper.cli.identification

# The command modules are imported here, before any test patches a name
# they import (the command line imports them lazily, on first use).
import emdamper.cli.report
import emdamper.cli.simulation
from emdamper.cli import main
from emdamper.errors import InputError
from emdamper.io import check_output_directory, write_files

COMMANDS = {
    "report": (["report", "--output"], emdamper.cli.report, "build_report"),
    "dyno": (
        ["dyno", "rot", "--amplitude", "0.01", "--frequencies", "2", "--output"],
        emdamper.cli.simulation,
        "dyno",
    ),
    "synth": (
        ["synth", "rot", "--kind", "dyno", "--output"],
        emdamper.cli.identification,
        "synthesize_dyno",
    ),
}


def _never(*args, **kwargs):
    raise AssertionError("the work ran before the target was checked")


@pytest.mark.parametrize("command", sorted(COMMANDS))
@pytest.mark.parametrize("target", ["file", "full directory"])
def test_a_bad_target_is_refused_before_the_work(command, target, tmp_path, capsys, monkeypatch):
    argv, module, work = COMMANDS[command]
    monkeypatch.setattr(module, work, _never)
    path = tmp_path / "out"
    if target == "file":
        path.write_text("keep me")
    else:
        path.mkdir()
        (path / "keep.txt").write_text("keep me")
    code = main([*argv, str(path)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1
    expected = "exists and is not a directory" if target == "file" else "is not empty"
    assert expected in err
    assert (path.read_text() if target == "file" else (path / "keep.txt").read_text()) == "keep me"


def test_the_check_is_the_writer_s_own(tmp_path):
    # The early check and write_files refuse the same targets with the same words.
    full = tmp_path / "full"
    full.mkdir()
    (full / "a").write_text("")
    afile = tmp_path / "afile"
    afile.write_text("")
    orphan = tmp_path / "no" / "such"
    for target in (full, afile, orphan):
        with pytest.raises(InputError) as early:
            check_output_directory(target, force=False)
        with pytest.raises(InputError) as late:
            write_files(target, {"x.txt": b"x"}, force=False)
        assert str(early.value) == str(late.value)
    assert check_output_directory(full, force=True) == full


def test_every_frequency_response_csv_has_one_layout(tmp_path, capsys):
    # response, transmissibility and synth write the same columns and number
    # format (full repr), and the measurement reader reads each back exactly.
    import numpy as np

    from emdamper import EHA, frequency_grid, response
    from emdamper.identification import FrequencyData
    from emdamper.io.measurements import frequency_data_to_csv, read_frequency_data
    from emdamper.vehicle import build_ride, quarter_car, transmissibility

    f = frequency_grid(0.5, 50.0, 7)
    main(
        ["response", "eha", "--quantity", "H_v", "--f-min", "0.5", "--f-max", "50", "--points", "7"]
    )
    from_response = capsys.readouterr().out
    main(
        [
            "synth",
            "eha",
            "--f-min",
            "0.5",
            "--f-max",
            "50",
            "--points",
            "7",
            "--output",
            str(tmp_path / "s.csv"),
        ]
    )
    from_synth = (tmp_path / "s.csv").read_text()
    argv = ["transmissibility", "eha", "--vehicle", "matlab", "--quantity", "body_acceleration"]
    main([*argv, "--f-min", "0.5", "--f-max", "50", "--points", "7"])
    from_ride = capsys.readouterr().out
    header = "frequency_hz,real,imag,magnitude,phase_deg"
    assert {t.splitlines()[0] for t in (from_response, from_synth, from_ride)} == {header}
    exact = response(EHA.parameters, "H_v", f).response
    expected = frequency_data_to_csv(FrequencyData(f, exact, "H_v"))
    assert from_response == expected
    (tmp_path / "r.csv").write_text(from_response)
    back = read_frequency_data(tmp_path / "r.csv", "H_v")
    assert np.array_equal(back.frequency_hz, f)
    assert np.array_equal(back.response, exact)
    ride = transmissibility(
        build_ride(quarter_car("matlab"), EHA.parameters), "body_acceleration", f
    )
    rows = np.array([[float(x) for x in line.split(",")] for line in from_ride.splitlines()[1:]])
    assert np.array_equal(rows[:, 1] + 1j * rows[:, 2], ride)


def _data_file(tmp_path):
    path = tmp_path / "data.csv"
    main(["synth", "rot", "--points", "30", "--output", str(path)])
    return str(path)


# Every option that writes a file, with a command that uses it.
WRITERS = {
    "response --output": lambda p, d: [
        "response", "rot", "--quantity", "H_v", "--output", p + ".csv",
    ],
    "bode --output": lambda p, d: ["bode", "rot", "--quantity", "H_a", "--output", p + ".svg"],
    "simulate --output": lambda p, d: [
        "simulate", "rot", "--sine", "0.01,2", "--duration", "0.1", "--dt", "1e-3",
        "--output", p + ".csv",
    ],
    "ride --plot": lambda p, d: [
        "ride", "rot", "--vehicle", "matlab", "--road-class", "C", "--speed", "20",
        "--plot", p + ".svg",
    ],
    "transmissibility --output": lambda p, d: [
        "transmissibility", "rot", "--vehicle", "matlab", "--quantity", "body_acceleration",
        "--output", p + ".csv",
    ],
    "fit --output": lambda p, d: ["fit", d, "--quantity", "H_v", "--output", p + ".toml"],
    "fit --plot": lambda p, d: ["fit", d, "--quantity", "H_v", "--plot", p + ".svg"],
    "synth --output": lambda p, d: ["synth", "rot", "--output", p + ".csv"],
}  # fmt: skip


@pytest.mark.parametrize("option", sorted(WRITERS))
def test_no_command_overwrites_a_file_without_force(option, tmp_path, capsys):
    data = _data_file(tmp_path)
    argv = WRITERS[option](str(tmp_path / "out"), data)
    target = tmp_path / argv[-1].rsplit("/", 1)[-1]
    target.write_text("keep me")
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "exists; use --force" in err
    assert target.read_text() == "keep me"
    assert main([*argv, "--force"]) == 0
    assert target.read_text() != "keep me"


#: Every command that writes files, the paths it writes (relative to the
#: working directory) and the note it gives on stderr.
NOTES = [
    (
        "bode rot --quantity H_v --output b.svg",
        ["b.svg"],
        "Bode plot of H_v (1 curve) written to b.svg",
    ),
    (
        "response rot --quantity H_v --points 5 --output r.csv",
        ["r.csv"],
        "H_v response written to r.csv",
    ),
    (
        "transmissibility rot --vehicle matlab --quantity tyre_deflection --points 5 "
        "--output t.json --format json",
        ["t.json"],
        "tyre_deflection transmissibility written to t.json",
    ),
    (
        "ride rot --vehicle matlab --road-class C --speed 20 --plot p.png",
        ["p.png"],
        "Bode plot of the body acceleration per road displacement written to p.png",
    ),
    (
        "synth rot --points 7 --output s.csv",
        ["s.csv"],
        "H_v of ROT at 7 frequencies written to s.csv",
    ),
    (
        "synth eha --kind dyno --points 2 --output d",
        ["d/dyno_1.csv", "d/dyno_2.csv"],
        "2 dyno records of EHA written to d/",
    ),
    (
        "synth rot --kind random --duration 0.5 --output n.csv",
        ["n.csv"],
        "a random-speed record of ROT (1001 samples) written to n.csv",
    ),
    (
        "simulate rot --sine 0.01,2 --duration 1 --dt 1e-3 --output h.csv",
        ["h.csv"],
        "time histories (1001 samples) written to h.csv",
    ),
    (
        "dyno rot --amplitude 0.01 --frequencies 2 --output y",
        ["y/dyno.csv", "y/dyno.json", "y/dyno_loops.png", "y/dyno_loops.svg"],
        "loops and table written to y/ (dyno.csv, dyno.json, dyno_loops.png, dyno_loops.svg)",
    ),
]


@pytest.mark.parametrize(("argv", "paths", "message"), NOTES, ids=[n[0].split()[0] for n in NOTES])
def test_every_writer_says_what_it_wrote_and_where(
    argv, paths, message, tmp_path, monkeypatch, capsys
):
    monkeypatch.chdir(tmp_path)
    command = argv.split()[0]
    assert main(argv.split()) == 0
    err = capsys.readouterr().err
    assert err.splitlines()[-1] == f"emdamper {command}: {message}"
    assert sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if p.is_file()) == paths
    # Quiet: the same files, no word.
    assert main([*argv.split(), "--force", "--quiet"]) == 0
    assert capsys.readouterr().err == ""


def test_fit_says_what_it_wrote_and_where(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["synth", "rot", "--points", "40", "--output", "s.csv", "-q"]) == 0
    argv = "fit s.csv --quantity H_v --output f.toml --plot f.png".split()
    assert main(argv) == 0
    err = capsys.readouterr().err.splitlines()
    assert err == [
        "emdamper fit: fitted device written to f.toml",
        "emdamper fit: plot of the data over the fit written to f.png",
    ]


def _files(directory):
    return {p.relative_to(directory): p.read_bytes() for p in directory.rglob("*") if p.is_file()}


@pytest.mark.parametrize(
    "argv",
    [
        "bode rot eha --quantity H_v --output out.svg",
        "bode rot eha --quantity c_t --c-a 100 1000 --output out.pdf",
        "bode rot --quantity H_a --output out.png",
        "dyno eha --amplitude 0.005 --frequencies 1 3 --output out",
        "synth rot --kind random --duration 0.2 --noise 0.01 --output out.csv",
    ],
)
def test_every_output_is_byte_identical_from_run_to_run(argv, tmp_path):
    # Two separate processes (ids, dates or hash seeds must not leak in).
    import subprocess
    import sys

    runs = []
    for name in ("first", "second"):
        work = tmp_path / name
        work.mkdir()
        subprocess.run(
            [sys.executable, "-m", "emdamper", *argv.split(), "-q"], cwd=work, check=True
        )
        runs.append(_files(work))
    assert runs[0].keys() == runs[1].keys()
    assert len(runs[0]) >= 1
    for name, content in runs[0].items():
        assert content == runs[1][name], name


@pytest.mark.slow
def test_the_report_is_byte_identical_from_run_to_run(tmp_path):
    first, second = tmp_path / "a", tmp_path / "b"
    assert main(["report", "--output", str(first), "-q"]) == 0
    assert main(["report", "--output", str(second), "-q"]) == 0
    assert _files(first) == _files(second)


def _strict(text):
    def refuse(constant):
        raise AssertionError(f"{constant} is not JSON")

    return json.loads(text, parse_constant=refuse)


def test_json_text_writes_no_nan_or_infinity():
    import numpy as np

    from emdamper.comparison import json_text

    data = {
        "a": math.nan,
        "b": [math.inf, -math.inf, np.float64(1.5), np.int64(3), np.bool_(True)],
        "c": np.array([1.0, np.nan]),
        "d": ("x", None),
    }
    assert _strict(json_text(data)) == {
        "a": None,
        "b": ["inf", "-inf", 1.5, 3, True],
        "c": [1.0, None],
        "d": ["x", None],
    }
    assert json_text({"a": 1}, indent=None) == '{"a": 1}\n'


@pytest.mark.parametrize(
    "argv",
    [
        "features eha rot --format json",
        "show rot --format json",
        "response rot --quantity c_t --c-a 2000 --points 20 --format json",
        "transmissibility rot --vehicle matlab --quantity dynamic_tyre_load --format json",
        "ride none --vehicle matlab --road-class C --speed 20 --compare none,rot --format json",
        "simulate rot --sine 0.01,2 --duration 0.5 --dt 1e-3 --format json",
        "dyno eha --amplitude 0.005 --frequencies 1 2 --format json",
    ],
)
def test_every_json_output_is_strict_json(argv, capsys):
    assert main([*argv.split(), "-q"]) == 0
    data = _strict(capsys.readouterr().out)
    assert data


def test_a_response_through_an_undamped_pole_is_strict_json(tmp_path, capsys):
    # No damping at all and a frequency exactly at the resonance: the value
    # there is not a number, which JSON can only hold as null.
    k = (2 * math.pi) ** 2
    device = tmp_path / "undamped.toml"
    device.write_text(f"[parameters]\nm_eq = 1.0\nc_eq = 0.0\nc_1 = inf\nc_m = 0.0\nk_m = {k!r}\n")
    argv = ["response", str(device), "--quantity", "H_a", "--frequencies", "0.5", "1", "--format"]
    assert main([*argv, "json"]) == 0
    data = _strict(capsys.readouterr().out)
    assert data["magnitude"][1] is None
    assert data["magnitude"][0] == pytest.approx(4 / 3, rel=1e-12)  # k / (k - m w^2) at f0/2


def test_fit_refuses_a_plot_it_cannot_write_before_it_writes_the_device(tmp_path, capsys):
    data = _data_file(tmp_path)
    capsys.readouterr()
    device = tmp_path / "a.toml"
    argv = ["fit", data, "--quantity", "H_v", "--output", str(device), "--plot"]
    assert main([*argv, str(tmp_path / "missing" / "p.png")]) == 2
    assert capsys.readouterr().err == (
        f"emdamper: directory {str(tmp_path / 'missing')!r} of "
        f"{str(tmp_path / 'missing' / 'p.png')!r} does not exist\n"
    )
    assert not device.exists()


def test_a_directory_where_a_file_goes_is_refused_even_with_force(tmp_path, capsys):
    target = tmp_path / "plot.png"
    target.mkdir()
    argv = ["bode", "rot", "--quantity", "H_v", "--output", str(target), "--force"]
    assert main(argv) == 2
    expected = f"emdamper: {str(target)!r} is a directory; give a file name\n"
    assert capsys.readouterr().err == expected


@pytest.mark.parametrize(
    "argv",
    [
        ["bode", "rot", "--quantity", "H_v", "--output", "/proc/emdamper-test.png"],
        ["synth", "rot", "--kind", "dyno", "--points", "2", "--output", "/proc/emdamper-test"],
    ],
)
def test_an_unwritable_target_is_one_line_and_exit_2(argv, capsys):
    # /proc accepts no new files, not even from root.
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("emdamper: cannot write '/proc/emdamper-test")
    assert err.count("\n") == 1


def test_the_leftovers_of_a_killed_run_are_removed_by_the_next_write(tmp_path):
    # A run killed outright leaves its temporary file (or staging directory)
    # under our prefix; the next write of the same target removes it.
    from emdamper.io import write_files, write_text

    stale_file = tmp_path / ".out.csv.k1ll3d.tmp"
    stale_file.write_text("half")
    stale_dir = tmp_path / ".report.k1ll3d.tmp"
    stale_dir.mkdir()
    (stale_dir / "fig.png").write_bytes(b"half")
    other = tmp_path / ".someone-else.tmp"
    other.write_text("not ours")
    write_text(tmp_path / "out.csv", "a,b\n")
    write_files(tmp_path / "report", {"index.html": b"<html>"})
    assert sorted(p.name for p in tmp_path.iterdir()) == [".someone-else.tmp", "out.csv", "report"]


def test_an_existing_empty_directory_is_filled_all_or_nothing(tmp_path, monkeypatch):
    from pathlib import Path

    from emdamper.io import write_files

    target = tmp_path / "report"
    target.mkdir()
    real = Path.write_bytes
    calls = []

    def fail_on_second(self, data):
        calls.append(self.name)
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        return real(self, data)

    monkeypatch.setattr(Path, "write_bytes", fail_on_second)
    with pytest.raises(InputError, match="No space left on device"):
        write_files(target, {"a.txt": b"a", "b.txt": b"b"})
    # Still empty, no staging left: a rerun is not refused as "not empty".
    assert list(target.iterdir()) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]
    monkeypatch.setattr(Path, "write_bytes", real)
    write_files(target, {"a.txt": b"a", "b.txt": b"b"})
    assert sorted(p.name for p in target.iterdir()) == ["a.txt", "b.txt"]


def test_a_killed_report_leaves_nothing_behind(tmp_path):
    import signal
    import subprocess
    import sys

    process = subprocess.Popen(
        [sys.executable, "-m", "emdamper", "report", "--output", "r"],
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    # Killed as soon as it reports its first figure: three are still to render.
    assert process.stderr is not None
    first = process.stderr.readline()
    assert first.startswith(b"report: rendering figure 1/")
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 128 + signal.SIGTERM, err.decode(errors="replace")[-3000:]
    assert b"Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_a_kill_reshaped_by_a_library_still_exits_as_a_kill(monkeypatch, capsys):
    # The SIGTERM handler's exit can surface as another error when it is
    # raised inside a C extension's callback (matplotlib's PNG writer, say):
    # still the kill's exit code, and no traceback asking for a bug report.
    import argparse

    import emdamper.cli as cli

    def handler(args):
        cli._killed = 15  # what the handler records before it raises
        raise SystemError("<built-in method write> returned a result with an exception set")

    parser = argparse.ArgumentParser()
    parser.set_defaults(handler=handler)
    monkeypatch.setattr(cli, "_killed", None)
    monkeypatch.setattr(cli, "_parser", lambda argv: parser)
    assert cli.main([]) == 143
    assert "Traceback" not in capsys.readouterr().err
    # The same error without a kill is a bug, reported as one.
    monkeypatch.setattr(cli, "_killed", None)

    def failing(args):
        raise SystemError("a real bug")

    parser.set_defaults(handler=failing)
    assert cli.main([]) == 3
    assert "internal error" in capsys.readouterr().err
