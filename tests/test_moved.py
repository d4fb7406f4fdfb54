"""The import paths of release 0.1 work for one more release, with a warning naming the new home."""

import importlib
import subprocess
import sys

import pytest

import emdamper
from emdamper._moved import MOVED

# One name of each old module (the README of 0.1 showed these), and where it lives now.
OLD = [
    ("emdamper.signals", "sine", "emdamper.simulation.signals"),
    ("emdamper.plant", "build_plant", "emdamper.simulation.plant"),
    ("emdamper.discretization", "discretize", "emdamper.simulation.discretization"),
    ("emdamper.nonlinear", "run_nonlinear", "emdamper.simulation.engine"),
    ("emdamper.dyno", "dyno", "emdamper.simulation.dyno"),
    ("emdamper.forms", "QuadraticForm", "emdamper.simulation.forms"),
    ("emdamper.ride", "Law", "emdamper.vehicle.loop"),
    ("emdamper.ride", "build_ride", "emdamper.vehicle.quarter_car"),
    ("emdamper.ride_metrics", "ride_metrics", "emdamper.vehicle.metrics"),
    ("emdamper.ride_simulation", "simulate_ride", "emdamper.vehicle.simulation"),
    ("emdamper.road", "random_road", "emdamper.vehicle.road"),
    ("emdamper.comfort", "weighting", "emdamper.vehicle.comfort"),
    ("emdamper.half_car", "HalfCar", "emdamper.vehicle.half_car"),
    ("emdamper.time_fit", "fit_time", "emdamper.identification.time_fit"),
    ("emdamper.time_fit", "synthesize_record", "emdamper.identification.synthesis"),
    ("emdamper.electrical_fit", "fit_electrical", "emdamper.identification.electrical_fit"),
    ("emdamper.units", "to_si", "emdamper.io.units"),
]


def test_every_old_module_is_covered():
    assert {old for old, _, _ in OLD} == set(MOVED)


@pytest.mark.parametrize(("old", "name", "new"), OLD, ids=[f"{o}.{n}" for o, n, _ in OLD])
def test_an_old_path_gives_the_same_object_with_a_warning(old, name, new):
    module = importlib.import_module(old)
    with pytest.warns(DeprecationWarning, match=rf"{old} is deprecated.*import {name} from {new}"):
        value = getattr(module, name)
    assert value is getattr(importlib.import_module(new), name)


def test_an_old_from_import_warns_where_the_user_wrote_it():
    # The warning points at the user's line, so Python shows it by default
    # in a script or notebook (DeprecationWarning is shown for __main__).
    code = "from emdamper.ride import build_ride\n"
    result = subprocess.run(
        [sys.executable, "-W", "default", "-c", code], capture_output=True, text=True, check=True
    )
    assert "<string>:1: DeprecationWarning: emdamper.ride is deprecated" in result.stderr


def test_an_unknown_name_of_an_old_module_says_where_its_names_went():
    module = importlib.import_module("emdamper.ride")
    with pytest.raises(AttributeError, match=r"moved to emdamper\.vehicle\.loop"):
        module.no_such_name  # noqa: B018


def test_the_new_paths_import_without_warnings():
    code = (
        "import warnings\nwarnings.simplefilter('error')\n"
        "from emdamper.vehicle import build_ride, ride_metrics\n"
        "from emdamper.simulation import simulate, sine\n"
        "from emdamper.identification import fit_time\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
    assert "ride" not in dir(emdamper)
