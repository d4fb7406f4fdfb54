"""The ``study`` command: the library's results in the store, refusals with one line."""

import json

import numpy as np
import pytest
import xarray as xr

from emdamper.cli import main
from emdamper.study.run import run_study
from emdamper.study.spec import read_study

STUDY = """\
device = "eha"
vehicle = "passenger"
law = { name = "viscous", c_a = 800.0 }
road = { class = "B", speed = 25.0 }
metrics = ["weighted_body_acceleration_rms", "suspension_deflection_rms", "stable"]
[variables]
"vehicle.c_s" = { values = [500.0, "1 kN s/m", 2000.0] }
"device.c_eq" = { linspace = [100.0, 900.0, 4] }
"""


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_the_study_command_writes_the_librarys_results(capsys, tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(STUDY)
    store = tmp_path / "s.zarr"
    code, out, err = run(capsys, "study", str(path), "--output", str(store), "--format", "json")
    assert code == 0 and "results of 12 designs written to" in err
    assert json.loads(out)["dimensions"] == {"vehicle.c_s": 3, "device.c_eq": 4}
    expected = run_study(read_study(path), tmp_path / "library.zarr")
    got = xr.open_zarr(store, consolidated=False)
    for name in ("weighted_body_acceleration_rms", "suspension_deflection_rms", "stable"):
        assert np.array_equal(got[name].values, expected[name].values), name
    # A second run over the store is refused, one line, nothing changed.
    code, out, err = run(capsys, "study", str(path), "--output", str(store))
    assert (code, out) == (2, "") and err.count("\n") == 1 and "resume it (--resume)" in err
    code, _, _ = run(capsys, "study", str(path), "--output", str(store), "--resume")
    assert code == 0


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        (
            STUDY.replace('"device.c_eq"', '"device.colour"'),
            "variables.device.colour: unknown place",
        ),
        (
            STUDY.replace("[variables]", '[variables]\n"law.c_a" = { bounds = [1, 2] }'),
            "not both kinds",
        ),
        (STUDY.replace('device = "eha"', 'device = "warp-drive"'), "warp-drive"),
    ],
)
def test_a_bad_study_exits_2_with_one_line_and_writes_nothing(capsys, tmp_path, text, fragment):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    store = tmp_path / "bad.zarr"
    code, out, err = run(capsys, "study", str(path), "--output", str(store))
    assert (code, out) == (2, "") and err.count("\n") == 1 and fragment in err
    assert not store.exists()
