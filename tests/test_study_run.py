"""A study run into a Zarr store: its numbers, its provenance, its resumption.

References: ``ride_metrics`` called design by design on the same car,
device and law (the study must give exactly its numbers); an uninterrupted
run (a run killed by SIGKILL and resumed must end bit for bit equal to it);
a chunk whose metrics were written but not its flag (recomputed, not kept).
"""

import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import xarray as xr

from emdamper import InputError, preset
from emdamper.study.run import run_study
from emdamper.study.spec import read_study, study_from_toml
from emdamper.vehicle import Law, build_ride, quarter_car, ride_metrics

GRID = """\
device = "rot"
vehicle = "matlab"
law = { name = "skyhook", c_a = 1000.0 }
road = { class = "C", speed = 20.0 }
metrics = ["body_acceleration_rms", "suspension_deflection_rms", "dynamic_tyre_load_rms", "stable"]
[variables]
"vehicle.c_s" = { linspace = [0.0, 3000.0, 7] }
"law.c_a" = { logspace = [2.0, 4.0, 5] }
"device.m_eq" = { values = ["2 kg", 8.0] }
[constraints]
suspension_deflection_rms = { max = "20 mm" }
stable = true
[objectives]
minimize = ["body_acceleration_rms", "dynamic_tyre_load_rms"]
"""


def test_a_grid_study_gives_ride_metrics_design_by_design(tmp_path):
    study = study_from_toml(GRID, "grid.toml")
    results = run_study(study, tmp_path / "grid.zarr", chunk=10)
    assert dict(results.sizes) == {"vehicle.c_s": 7, "law.c_a": 5, "device.m_eq": 2}
    assert set(results.data_vars) == {*study.metrics, "done"} and bool(results["done"].all())
    assert results.attrs["study"] == GRID and "emdamper_version" in results.attrs
    rot, car = preset("rot").parameters, quarter_car("matlab")
    for i, j, k in ((0, 0, 0), (3, 2, 1), (6, 4, 0), (5, 1, 1)):
        c_s = float(results["vehicle.c_s"][i])
        c_a = float(results["law.c_a"][j])
        m_eq = float(results["device.m_eq"][k])
        device = type(rot)(**{**rot.as_dict(), "m_eq": m_eq})
        import dataclasses

        model = build_ride(dataclasses.replace(car, c_s=c_s), device, Law("skyhook", c_a))
        direct = ride_metrics(model, "C", 20.0)
        for name in ("body_acceleration_rms", "suspension_deflection_rms", "dynamic_tyre_load_rms"):
            assert float(results[name][i, j, k]) == pytest.approx(getattr(direct, name), rel=1e-12)
        assert float(results["stable"][i, j, k]) == float(direct.stable)


def test_a_sampled_study_has_a_design_axis_with_its_values_as_coordinates(tmp_path):
    text = GRID.split("[variables]")[0] + textwrap.dedent(
        """\
        [variables]
        "vehicle.c_s" = { bounds = [0.0, "3 kN s/m"] }
        "road.speed" = { bounds = [10.0, 30.0] }
        [sample]
        method = "lhs"
        count = 12
        seed = 3
        """
    )
    results = run_study(study_from_toml(text, "sample.toml"), tmp_path / "s.zarr", chunk=5)
    assert dict(results.sizes) == {"design": 12}
    car, rot = quarter_car("matlab"), preset("rot").parameters
    import dataclasses

    for d in (0, 7, 11):
        c_s, speed = float(results["vehicle.c_s"][d]), float(results["road.speed"][d])
        model = build_ride(dataclasses.replace(car, c_s=c_s), rot, Law("skyhook", 1000.0))
        assert float(results["body_acceleration_rms"][d]) == pytest.approx(
            ride_metrics(model, "C", speed).body_acceleration_rms, rel=1e-12
        )


def test_a_killed_study_resumes_and_ends_as_an_uninterrupted_one(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(GRID)
    whole = run_study(read_study(path), tmp_path / "whole.zarr", chunk=10)
    store = tmp_path / "killed.zarr"
    # A child process that kills itself (SIGKILL) after its second chunk.
    child = textwrap.dedent(
        f"""
        import os, signal
        from emdamper.study.run import run_study
        from emdamper.study.spec import read_study
        def progress(done, total):
            if done >= 2 * 10:
                os.kill(os.getpid(), signal.SIGKILL)
        run_study(read_study({str(path)!r}), {str(store)!r}, chunk=10, progress=progress)
        """
    )
    result = subprocess.run([sys.executable, "-c", child], capture_output=True, env=os.environ)
    assert result.returncode == -signal.SIGKILL
    partial = xr.open_zarr(store, consolidated=False)
    assert 0 < int(partial["done"].sum()) < 7
    # A chunk whose metrics landed but whose flag did not: garbage, unflagged.
    first_open = int(np.argmin(partial["done"].values))
    xr.Dataset(
        {
            "body_acceleration_rms": (
                tuple(partial["body_acceleration_rms"].dims),
                np.full((1, 5, 2), -1.0),
            )
        }
    ).to_zarr(store, region={"vehicle.c_s": slice(first_open, first_open + 1)}, consolidated=False)
    resumed = run_study(read_study(path), store, chunk=10, resume=True)
    for name in ("body_acceleration_rms", "suspension_deflection_rms", "stable"):
        assert np.array_equal(resumed[name].values, whole[name].values, equal_nan=True), name
    with pytest.raises(InputError, match="exists: resume it"):
        run_study(read_study(path), store)
    other = tmp_path / "other.toml"
    other.write_text(GRID.replace("speed = 20.0", "speed = 25.0"))
    with pytest.raises(InputError, match="holds another study"):
        run_study(read_study(other), store, resume=True)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (("law = {", "lawn = {"), "unknown key lawn"),
        (
            ('"body_acceleration_rms", "dynamic_tyre_load_rms"]', '"comfort_index"]'),
            "unknown metric 'comfort_index'",
        ),
        (('max = "20 mm"', 'max = "20 kg"'), "has the wrong unit"),
        (('class = "C"', 'class = "Z"'), "road.class = 'Z'"),
        (('metrics = ["body_acceleration_rms", ', "metrics = ["), "not kept: add it to metrics"),
        (('vehicle = "matlab"', 'vehicle = "passenger-half"'), "takes a quarter car for now"),
        (("stable = true", "stable = false"), "give stable = true"),
    ],
)
def test_bad_study_files_name_the_key(change, match):
    with pytest.raises(InputError, match=match):
        study_from_toml(GRID.replace(*change), "bad.toml")


def test_a_local_dask_cluster_gives_the_same_numbers_bit_for_bit(tmp_path):
    # A real LocalCluster of two worker processes, started and stopped here.
    study = study_from_toml(GRID, "grid.toml")
    here = run_study(study, tmp_path / "here.zarr", chunk=10)
    there = run_study(study, tmp_path / "there.zarr", chunk=10, scheduler="local:2")
    for name in study.metrics:
        assert np.array_equal(there[name].values, here[name].values, equal_nan=True), name
    assert bool(there["done"].all())
    with pytest.raises(InputError, match="local:N takes N >= 1"):
        run_study(study, tmp_path / "bad.zarr", scheduler="local:0")
    with pytest.raises(InputError, match="give local:N or tcp://HOST:PORT"):
        run_study(study, tmp_path / "bad2.zarr", scheduler="cluster")
    assert not (tmp_path / "bad.zarr").exists() and not (tmp_path / "bad2.zarr").exists()
