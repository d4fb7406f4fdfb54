"""Options that do not apply to a call are refused, never ignored; those that apply are used."""

import pytest

from emdamper.cli import main

LAW = "does not depend on the damping law (only c_t does)"
REFUSED = [
    (
        "response rot --quantity H_v --frequencies 1 2 --f-min 0.5 --points 9",
        "--f-min and --points do not apply: --frequencies gives the frequencies themselves",
    ),
    (
        "bode rot --quantity H_v --frequencies 1 2 --f-max 50 --output x.png",
        "--f-max does not apply: --frequencies gives the frequencies themselves",
    ),
    (
        "bode rot --quantity H_v --c-a 100 --output x.png",
        f"--c-a does not apply: --quantity H_v {LAW}",
    ),
    (
        "bode rot --quantity F/v --c-a 100 --closure machine --output x.png",
        f"--c-a and --closure do not apply: --quantity F/v {LAW}",
    ),
    (
        "response rot --quantity H_a --closure machine",
        f"--closure does not apply: --quantity H_a {LAW}",
    ),
    ("response rot --quantity H_v --c-a 0", f"--c-a does not apply: --quantity H_v {LAW}"),
    (
        "fit x.csv --quantity H_v --c-a 100",
        "--c-a does not apply: --quantity H_v data do not depend on the damping law (c_t data do)",
    ),
    (
        "synth rot --kind dyno --quantity c_t --output d",
        "--quantity does not apply: --kind dyno writes records of motion and force, "
        "not a response (--kind frequency)",
    ),
    ("synth rot --c-a 5 --output s.csv", f"--c-a does not apply: --quantity H_v {LAW}"),
    (
        "synth rot --amplitude 0.01 --output s.csv",
        "--amplitude does not apply: the stroke is for --kind dyno (this is --kind frequency)",
    ),
    (
        "synth rot --kind dyno --rms 0.2 --duration 3 --output d",
        "--rms and --duration do not apply: the speed RMS and the record length are for "
        "--kind random (this is --kind dyno)",
    ),
    (
        "synth rot --kind random --points 5 --output r.csv",
        "--points does not apply: --kind random writes one record, no grid",
    ),
    (
        "ride rot --vehicle matlab --road-class C --speed 20 --law skyhook --closure machine",
        "--closure does not apply: --law skyhook has no closure (the viscous law has)",
    ),
    (
        "ride rot --vehicle matlab --road-class C --speed 20 --alpha 0.3",
        "--alpha does not apply: the blend is for --law hybrid (this is --law viscous)",
    ),
    (
        "transmissibility rot --vehicle matlab --quantity body_acceleration --law groundhook "
        "--alpha 0.3",
        "--alpha does not apply: the blend is for --law hybrid (this is --law groundhook)",
    ),
]


@pytest.mark.parametrize(("argv", "message"), REFUSED, ids=[a for a, _ in REFUSED])
def test_an_option_that_does_not_apply_is_refused_and_nothing_written(
    argv, message, capsys, tmp_path, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    assert main(argv.split()) == 2
    out, err = capsys.readouterr()
    assert err == f"emdamper: {message}\n"
    assert out == ""
    assert list(tmp_path.iterdir()) == []


APPLIED = [
    "response rot --quantity H_v --frequencies 1 2 3",
    "response rot --quantity H_v --f-min 1 --f-max 10 --points 4",
    "bode rot --quantity c_t --c-a 100 1000 --closure machine --output x.png",
    "response rot --quantity c_t --c-a 100 --closure machine --points 3",
    "synth rot --quantity c_t --c-a 5 --closure machine --output s.csv",
    "synth rot --kind dyno --amplitude 0.01 --points 3 --output d",
    "synth rot --kind random --rms 0.2 --duration 1 --output r.csv",
    "ride rot --vehicle matlab --road-class C --speed 20 --closure machine --c-a 500",
    "ride rot --vehicle matlab --road-class C --speed 20 --law hybrid --alpha 0.3 --c-a 500",
]


@pytest.mark.parametrize("argv", APPLIED)
def test_the_same_options_where_they_apply_are_accepted(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main([*argv.split(), "--quiet"]) == 0
    assert capsys.readouterr().err == ""


def test_an_option_given_at_its_default_value_changes_the_result_where_it_applies(capsys):
    # The hybrid blend's default is 0.5: given as 0.5 it is accepted, and a
    # different value gives different metrics (the option is used, not parsed only).
    base = "ride rot --vehicle matlab --road-class C --speed 20 --law hybrid --c-a 2000".split()
    outputs = []
    for alpha in ("0.5", "1.0"):
        assert main([*base, "--alpha", alpha, "--format", "json"]) == 0
        outputs.append(capsys.readouterr().out)
    assert main([*base, "--format", "json"]) == 0
    assert capsys.readouterr().out == outputs[0]
    assert outputs[0] != outputs[1]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["response", "rot", "--quantity", "H_v", "--output", ""],
            "--output is empty: give a value",
        ),
        (["features", "rot", ""], "DEVICE is empty: give a value"),
        (["show", " "], "DEVICE is empty: give a value"),
        (
            ["ride", "rot", "--vehicle", "", "--road-class", "C", "--speed", "20"],
            "--vehicle is empty",
        ),
        (
            ["response", "rot", "--quantity", "H_v", "--output", "out.png"],
            "--output 'out.png': the file must end in .csv",
        ),
        (
            "transmissibility rot --vehicle matlab --quantity body_acceleration --format json "
            "--output t.csv".split(),
            "--output 't.csv': the file must end in .json",
        ),
    ],
)
def test_an_empty_value_or_a_file_of_the_wrong_kind_is_refused(
    argv, message, capsys, tmp_path, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert err.startswith(f"emdamper: {message}")
    assert err.count("\n") == 1
    assert out == ""
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("value", ["-1", "2.5", "x"])
def test_a_seed_must_be_an_integer_of_zero_or_more(value, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["synth", "rot", "--noise", "0.01", "--seed", value, "--output", "s.csv"]) == 2
    assert capsys.readouterr().err == (
        f"emdamper synth: argument --seed: {value!r} is not an integer >= 0\n"
    )
    assert list(tmp_path.iterdir()) == []


def _failing_command(monkeypatch, error):
    import emdamper.cli.core as core

    def handler(args):
        raise error

    monkeypatch.setattr(core, "_features", handler)


def test_a_bug_prints_its_traceback_and_asks_for_a_report(monkeypatch, capsys):
    _failing_command(monkeypatch, RuntimeError("boom"))
    assert main(["features", "rot"]) == 3
    err = capsys.readouterr().err
    assert "Traceback" in err and "RuntimeError: boom" in err
    assert err.splitlines()[-1] == (
        "emdamper: internal error: this is a bug in emdamper, not a problem with your input; "
        "please report it with the command line and the files it read"
    )


@pytest.mark.parametrize(
    ("error", "line"),
    [
        (OSError(28, "No space left on device", "/tmp/x"), "No space left on device (/tmp/x)"),
        (MemoryError(), "out of memory: ask for fewer devices, frequencies or samples"),
        (KeyboardInterrupt(), "interrupted"),
    ],
)
def test_the_environment_failing_is_one_line(error, line, monkeypatch, capsys):
    _failing_command(monkeypatch, error)
    code = main(["features", "rot"])
    assert code == (130 if isinstance(error, KeyboardInterrupt) else 2)
    assert capsys.readouterr().err == f"emdamper: {line}\n"
