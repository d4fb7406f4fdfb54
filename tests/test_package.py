import doctest
import importlib
import pkgutil
import subprocess
import sys

import pytest

import emdamper

# Every module, the wings' included (a kernel module's doctests would compile numba).
MODULES = sorted(
    m.name
    for m in pkgutil.walk_packages(emdamper.__path__, "emdamper.")
    if not m.name.endswith(("__main__", "_kernels"))
)


def test_import_loads_no_heavy_optional_library():
    code = (
        "import sys, emdamper, emdamper.io, emdamper.cli, emdamper.features\n"
        "emdamper.vehicle, emdamper.simulation, emdamper.identification\n"
        "heavy = [m for m in ('matplotlib', 'pint', 'sympy', 'control') if m in sys.modules]\n"
        "print(','.join(heavy))"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == ""


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    failures, _ = doctest.testmod(
        module, optionflags=doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS
    )
    assert failures == 0


def test_public_names_are_documented():
    for name in emdamper.__all__:
        obj = getattr(emdamper, name)
        if callable(obj):
            assert obj.__doc__, name


def test_installed_distribution_carries_the_mit_license():
    # The package metadata says MIT; the license text must ship with it.
    from importlib.metadata import distribution

    dist = distribution("emdamper")
    assert dist.metadata["License-Expression"] == "MIT"
    files = [f for f in dist.files or () if f.name == "LICENSE"]
    assert len(files) == 1
    text = files[0].read_text(encoding="utf-8")
    assert text.startswith("MIT License\n")
    assert 'THE SOFTWARE IS PROVIDED "AS IS"' in text
