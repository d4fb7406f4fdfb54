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


def test_the_study_report_gives_the_feasible_front_and_best_designs_that_ride_alike(
    capsys, tmp_path
):
    from emdamper.io import load_device
    from emdamper.io.vehicles import load_vehicle
    from emdamper.vehicle import Law, build_ride, ride_metrics

    text = STUDY.replace("metrics = [", 'metrics = ["dynamic_tyre_load_rms", ') + (
        '[constraints]\nsuspension_deflection_rms = { max = "5 mm" }\nstable = true\n'
        '[objectives]\nminimize = ["weighted_body_acceleration_rms", "dynamic_tyre_load_rms"]\n'
    )
    path = tmp_path / "s.toml"
    path.write_text(text)
    store, out_dir = tmp_path / "s.zarr", tmp_path / "report"
    assert run(capsys, "study", str(path), "--output", str(store), "-q")[0] == 0
    code, out, _ = run(capsys, "study-report", str(store), "--output", str(out_dir))
    assert code == 0 and "on the front over weighted_body_acceleration_rms" in out
    summary = json.loads((out_dir / "front.json").read_text())
    # Brute force over the store: feasible, then not beaten by a feasible one.
    results = xr.open_zarr(store, consolidated=False)
    comfort = results["weighted_body_acceleration_rms"].values.ravel()
    tyre = results["dynamic_tyre_load_rms"].values.ravel()
    ok = (results["suspension_deflection_rms"].values.ravel() <= 0.005) & (
        results["stable"].values.ravel() == 1.0
    )
    expected = {
        i
        for i in np.flatnonzero(ok)
        if not any(
            ok[j]
            and comfort[j] <= comfort[i]
            and tyre[j] <= tyre[i]
            and (comfort[j] < comfort[i] or tyre[j] < tyre[i])
            for j in range(ok.size)
        )
    }
    got = {float(r["weighted_body_acceleration_rms"]) for r in summary["front"]}
    assert got == {float(comfort[i]) for i in expected} and summary["feasible"] == int(ok.sum())
    assert {"front.csv", "front.png", "map.svg", "best_1_device.toml", "best_1_vehicle.toml"} <= {
        p.name for p in out_dir.iterdir()
    }
    # The best design's files ride as its row says.
    best = summary["front"][0]
    device = load_device(out_dir / "best_1_device.toml")
    car = load_vehicle(out_dir / "best_1_vehicle.toml")
    assert device.parameters.c_eq == pytest.approx(best["device.c_eq"], rel=1e-15)
    metrics = ride_metrics(build_ride(car, device.parameters, Law("viscous", 800.0)), "B", 25.0)
    assert metrics.weighted_body_acceleration_rms == pytest.approx(
        best["weighted_body_acceleration_rms"], rel=1e-12
    )
    # An objective that is not kept, and an unfinished study, are refused.
    code, _, err = run(
        capsys,
        "study-report",
        str(store),
        "--pareto",
        "absorber_force_rms",
        "--output",
        str(tmp_path / "r2"),
    )
    assert code == 2 and "the study keeps" in err
    xr.Dataset({"done": (("vehicle.c_s",), np.zeros(3, dtype=bool))}).to_zarr(
        store, region={"vehicle.c_s": slice(0, 3)}, consolidated=False
    )
    code, _, err = run(capsys, "study-report", str(store), "--output", str(tmp_path / "r3"))
    assert code == 2 and "not finished" in err
