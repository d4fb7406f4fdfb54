"""The documentation site stays complete: every public module has its page."""

import pkgutil
import re
from pathlib import Path

import pytest

import emdamper

ROOT = Path(__file__).resolve().parents[1]
API = ROOT / "docs" / "api" / "index.rst"


def public_modules():
    # Every module a user can import without a leading underscore anywhere.
    names = [m.name for m in pkgutil.walk_packages(emdamper.__path__, "emdamper.")]
    public = sorted(n for n in names if not any(p.startswith("_") for p in n.split(".")))
    return ["emdamper", *public]


def test_every_public_module_has_an_api_page():
    listed = set(re.findall(r"^   (emdamper[\w.]*)$", API.read_text(), flags=re.M))
    missing = sorted(set(public_modules()) - listed)
    assert missing == []
    # And nothing listed that is not a module (a rename would leave a dead page).
    assert sorted(listed - set(public_modules())) == []


@pytest.mark.parametrize("folder", ["theory", "guide", "development"])
def test_every_page_is_in_its_table_of_contents(folder):
    index = (ROOT / "docs" / folder / "index.rst").read_text()
    pages = sorted(
        p.stem for p in (ROOT / "docs" / folder).glob("*.*") if p.suffix in (".rst", ".md")
    )
    pages.remove("index")
    assert pages, f"no pages in docs/{folder}"
    assert [p for p in pages if not re.search(rf"^   {p}$", index, flags=re.M)] == []


def test_every_gallery_example_is_a_plot_script_with_a_title():
    scripts = sorted((ROOT / "examples").glob("*.py"))
    assert len(scripts) >= 10
    for script in scripts:
        assert script.name.startswith("plot_"), script.name  # only these are executed
        head = script.read_text().split('"""')[1].strip().splitlines()
        assert len(head) >= 2 and set(head[1]) == {"="}, script.name


SKIPPED = {"_build", "generated", "generated_examples", "__pycache__"}


def project_files():
    # What a checkout holds (CI runs in a copy without .git): the top-level
    # files and every file of the project's folders, built output left out.
    yield from (ROOT / name for name in ("README.md", "CHANGELOG.md", "pyproject.toml"))
    yield ROOT / ".ci" / "run"
    for folder in ("src", "tests", "docs", "examples", "benchmarks", "fuzz"):
        for path in (ROOT / folder).rglob("*"):
            if path.is_file() and not SKIPPED & set(path.relative_to(ROOT).parts):
                yield path


def test_no_file_points_to_a_model_reference_outside_the_project():
    # The theory pages replaced it; a user has no such file.
    files = [p for p in project_files() if p.name != "test_documentation.py"]
    assert len(files) > 100
    offending = [str(p) for p in files if "MODEL.md" in p.read_text(errors="ignore")]
    assert offending == []


CORE = [
    "parameters",
    "transmission",
    "device",
    "presets",
    "network",
    "rational",
    "machine",
    "frequency",
    "features",
    "comparison",
    "interop",
    "symbolic",
    "errors",
]


@pytest.mark.parametrize("module", CORE)
def test_every_public_function_of_the_core_shows_an_example(module):
    # The examples run as doctests (test_package.py): they cannot go stale.
    import importlib
    import inspect

    mod = importlib.import_module(f"emdamper.{module}")
    functions = [
        name
        for name in mod.__all__
        if inspect.isfunction(getattr(mod, name)) and getattr(mod, name).__module__ == mod.__name__
    ]
    assert [n for n in functions if ">>> " not in (getattr(mod, n).__doc__ or "")] == []


def test_every_command_s_reference_has_an_example():
    # The CLI reference is each command's --help (docs/_ext/cli_reference.py).
    from emdamper.cli import COMMANDS, _parser

    for command in COMMANDS:
        subparsers = next(a for a in _parser([command])._actions if a.dest == "command")
        assert "\nexamples:\n  emdamper " in subparsers.choices[command].format_help(), command
