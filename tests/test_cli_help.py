"""The command line's help: every option explained, every command with examples that work.

And its start-up: the parser of one command imports that command's module
only, so ``emdamper --help`` and ``emdamper features rot`` never load scipy,
numba, matplotlib or a wing they do not use.
"""

import argparse
import shlex
import subprocess
import sys

import pytest

from emdamper.cli import COMMANDS, _parser, main

#: Examples that need files of the user's own (the others make what they read).
NEEDS_USER_FILES = {"fit-machine", "study", "study-report"}
#: Examples that take tens of seconds; the report runs in test_report.
SLOW = {"report"}


def _subparser(command):
    parser = _parser([command])
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices[command]


def _examples(command):
    epilog = _subparser(command).epilog or ""
    head, _, body = epilog.partition("examples:\n")
    assert head == ""
    return [line.strip() for line in body.splitlines() if line.strip()]


@pytest.mark.parametrize("command", list(COMMANDS))
def test_every_option_of_every_command_has_help(command):
    parser = _subparser(command)
    actions = [a for a in parser._actions if not isinstance(a, argparse._HelpAction)]
    assert actions
    missing = [a.dest for a in actions if not a.help or a.help == argparse.SUPPRESS]
    assert missing == []


@pytest.mark.parametrize("command", list(COMMANDS))
def test_every_command_help_ends_with_examples_of_itself(command, capsys):
    with pytest.raises(SystemExit) as done:
        main([command, "--help"])
    assert done.value.code == 0
    text = capsys.readouterr().out
    examples = _examples(command)
    assert len(examples) >= 1
    assert text.rstrip().endswith(examples[-1])
    # Earlier lines may make the data a command reads (synth before fit).
    assert examples[-1].startswith(f"emdamper {command} ")
    assert all(line.startswith("emdamper ") for line in examples)


@pytest.mark.parametrize("command", list(COMMANDS))
def test_every_example_is_valid_and_the_self_contained_ones_run(command, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for line in _examples(command):
        words, _, redirect = line.partition(" > ")
        argv = shlex.split(words)[1:]
        parsed = _parser(argv).parse_args(argv)
        assert parsed.command == argv[0] in COMMANDS
        if command in NEEDS_USER_FILES or argv[0] in SLOW:
            continue
        result = subprocess.run(
            [sys.executable, "-m", "emdamper", *argv], capture_output=True, text=True
        )
        assert result.returncode == 0, (line, result.stderr)
        if redirect:
            (tmp_path / redirect.strip()).write_text(result.stdout)


def test_device_help_names_every_preset():
    from emdamper.presets import PRESETS
    from emdamper.vehicle import HALF_CARS, QUARTER_CARS

    help_text = {a.dest: a.help for a in _subparser("ride")._actions}
    for name in PRESETS:
        assert name.lower() in help_text["device"]
    for name in (*QUARTER_CARS, *HALF_CARS):
        assert name in help_text["vehicle"]


HEAVY = (
    "scipy",
    "numba",
    "matplotlib",
    "pint",
    "emdamper.vehicle",
    "emdamper.simulation",
    "emdamper.identification",
    *(f"emdamper.cli.{module}" for module in ("core", "vehicle", "simulation", "identification")),
)


def _loaded_after(argv):
    code = (
        "import sys, contextlib, io\n"
        "from emdamper.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try:\n"
        f"        main({argv!r})\n"
        "    except SystemExit:\n"
        "        pass\n"
        f"heavy = {HEAVY!r}\n"
        "print(','.join(h for h in heavy if h in sys.modules))\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    return set(filter(None, result.stdout.strip().split(",")))


def test_top_level_help_loads_no_command_module():
    assert _loaded_after(["--help"]) == set()


def test_features_of_a_preset_load_only_the_core_command_module():
    assert _loaded_after(["features", "rot"]) == {"emdamper.cli.core"}


def test_a_vehicle_command_loads_its_wing():
    # The check above could pass by loading nothing at all: here the wing must come.
    loaded = _loaded_after(["ride", "--help"])
    assert {"emdamper.cli.vehicle", "emdamper.vehicle"} <= loaded
    assert "emdamper.cli.core" not in loaded
