"""The command line on a full car: the JSON contract, the files, the refusals.

The reference for every number is the library itself
(:func:`emdamper.vehicle.metrics.ride_metrics` on the same model): the
command must print what the library computes, under the documented keys.
"""

import json

import numpy as np
import pytest

from emdamper import EHA, InputError
from emdamper.cli import main
from emdamper.io.vehicles import load_vehicle, vehicle_from_toml
from emdamper.vehicle import Law
from emdamper.vehicle.full_car import full_car
from emdamper.vehicle.full_ride import (
    CORNER_METRICS,
    build_full_ride,
    corner_metrics,
)
from emdamper.vehicle.metrics import ride_metrics
from emdamper.vehicle.modal import modal_skyhook

RIDE = ["ride", "eha", "--vehicle", "passenger-full", "--road-class", "C", "--speed", "20"]
LAW = ["--law", "skyhook", "--c-a", "1500"]


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("coherence", ["identical", "isotropic"])
def test_ride_json_on_a_full_car_has_the_body_and_every_corner(capsys, coherence):
    code, out, err = run(capsys, *RIDE, *LAW, "--coherence", coherence, "--format", "json")
    assert (code, err) == (0, "")
    data = json.loads(out)
    model = build_full_ride(full_car("passenger-full"), EHA.parameters, Law("skyhook", 1500.0))
    expected = ride_metrics(model, "C", 20.0, coherence=coherence)
    # The body's heave acceleration at the centre of gravity, as the quarter car's key.
    assert data["body_acceleration_rms"] == pytest.approx(expected.body_acceleration_rms, rel=1e-12)
    assert data["other_rms"]["roll_acceleration"] == pytest.approx(
        expected.other_rms["roll_acceleration"], rel=1e-9, abs=1e-12
    )
    assert {"pitch_acceleration", "roll_acceleration"} <= set(data["other_rms"])
    assert list(data["corners"]) == ["fl", "fr", "rl", "rr"]
    reference = corner_metrics(expected)
    for corner, values in data["corners"].items():
        assert list(values) == list(CORNER_METRICS)
        for key, value in values.items():
            assert value == pytest.approx(reference[corner][key], rel=1e-12), (corner, key)
    # The corners' powers add up to the car's.
    total = sum(values["mean_power_dissipated"] for values in data["corners"].values())
    assert total == pytest.approx(data["mean_power_dissipated"], rel=1e-12)
    harvest = sum(values["mean_power_harvestable"] for values in data["corners"].values())
    assert harvest == pytest.approx(data["mean_power_harvestable"], rel=1e-12)
    assert set(data["other_means"]) == {
        f"mean_power_{kind}_{place}"
        for kind in ("dissipated", "harvestable")
        for place in ("front_left", "front_right", "rear_left", "rear_right")
    }


def test_the_table_of_a_full_car_gives_each_corner(capsys):
    code, out, _ = run(capsys, *RIDE, *LAW, "--coherence", "independent")
    assert code == 0
    assert "per corner, EHA (the rows above give the front left's):" in out
    header = next(line for line in out.splitlines() if line.startswith("metric") and "fl" in line)
    assert header.split()[-4:] == ["fl", "fr", "rl", "rr"]


def test_a_full_car_file_with_a_corner_of_its_own(tmp_path, capsys):
    path = tmp_path / "car.toml"
    path.write_text(
        'name = "test car"\n'
        'm_s = "1200 kg"\nI_x = "450 kg m^2"\nI_y = "1800 kg m^2"\na = 1.2\nb = "1.5 m"\n'
        'track_f = "1550 mm"\ntrack_r = 1.5\nm_uf = 45\nm_ur = 40\n'
        'k_sf = "28 kN/m"\nk_sr = "24 kN/m"\nk_tf = "200 kN/m"\nk_tr = "200 kN/m"\n'
        'c_sf = "1.8 kN s/m"\nc_sr = 1600\nk_arb_f = "20 kN m/rad"\nh_cg = "550 mm"\n'
        '[corners.rear_right]\nk_s = "20 kN/m"\n'
    )
    car = load_vehicle(path)
    assert car.name == "test car"
    assert (car.track_f, car.k_arb_f, car.k_arb_r, car.h_cg) == (1.55, 20e3, 0.0, 0.55)
    assert car.axle("k_s") == (28e3, 28e3, 24e3, 20e3)
    code, out, _ = run(
        capsys,
        "ride",
        "none",
        "--vehicle",
        str(path),
        "--road-class",
        "B",
        "--speed",
        "15",
        "--format",
        "json",
    )
    assert code == 0
    data = json.loads(out)
    # The soft corner deflects more than its mirror image.
    assert (
        data["corners"]["rr"]["suspension_deflection_rms"]
        > data["corners"]["rl"]["suspension_deflection_rms"]
    )


FULL = "m_s = 1200\nI_x = 450\nI_y = 1800\na = 1.2\nb = 1.5\ntrack_f = 1.55\ntrack_r = 1.5\n"
AXLES = "m_uf = 45\nm_ur = 40\nk_sf = 28e3\nk_sr = 24e3\nk_tf = 2e5\nk_tr = 2e5\n"


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (FULL + "m_uf = 45\n", "missing key m_ur"),
        (FULL + AXLES + "wheels = 4\n", "unknown key wheels; a full car's keys"),
        (FULL + AXLES + 'k_arb_f = "3 N"\n', "k_arb_f = '3 N' has the wrong unit"),
        (FULL + AXLES + "[corners.middle]\nk_s = 1\n", "unknown corner 'middle'"),
        (
            FULL + AXLES + "[corners.front_left]\nspring = 1\n",
            "corners.front_left: unknown key spring",
        ),
        (FULL + AXLES + "[corners.front_left]\nk_s = -1\n", "overrides.front_left.k_s"),
        (FULL + AXLES + "corners = 3\n", "corners must be tables"),
    ],
)
def test_bad_full_car_files_name_the_key(text, match):
    with pytest.raises(InputError, match=match):
        vehicle_from_toml(text, "x", "car.toml")


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (
            [
                "ride",
                "eha",
                "--vehicle",
                "passenger",
                "--road-class",
                "C",
                "--speed",
                "20",
                "--coherence",
                "isotropic",
            ],
            "--coherence isotropic is for a full car",
        ),
        ([*RIDE, "--coherence", "sideways"], "invalid choice"),
    ],
)
def test_what_a_full_car_cannot_take_exits_2_with_one_line(
    capsys, tmp_path, monkeypatch, argv, fragment
):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, *argv)
    assert (code, out) == (2, "")
    assert err.count("\n") == 1
    assert fragment in err
    assert list(tmp_path.iterdir()) == []


def test_manoeuvre_writes_histories_summary_and_plots_as_the_library_runs(capsys, tmp_path):
    out_dir = tmp_path / "turn"
    code, out, err = run(
        capsys,
        "manoeuvre",
        "eha",
        "--vehicle",
        "passenger-full",
        "--lateral",
        "steady:0.5g",
        "--longitudinal",
        "braking:4,start=2",
        "--duration",
        "4",
        "--output",
        str(out_dir),
        "--format",
        "json",
    )
    assert code == 0
    assert "written to" in err
    assert sorted(p.name for p in out_dir.iterdir()) == [
        "manoeuvre.csv",
        "manoeuvre.json",
        "manoeuvre.png",
        "manoeuvre.svg",
    ]
    summary = json.loads(out)
    assert summary == json.loads((out_dir / "manoeuvre.json").read_text())
    # The library's own run of the same manoeuvre.
    from emdamper.simulation.signals import Record
    from emdamper.vehicle.handling import braking, combined, steady_cornering
    from emdamper.vehicle.simulation import simulate_ride

    manoeuvre = combined(
        steady_cornering(0.5 * 9.80665, 4.0, 1e-3), braking(4.0, 4.0, 1e-3, start=2.0)
    )
    flat = Record(time=manoeuvre.time, velocity=np.zeros_like(manoeuvre.time))
    model = build_full_ride(full_car("passenger-full"), EHA.parameters, Law("skyhook", 1500.0))
    expected = simulate_ride(model, flat, speed=20.0, manoeuvre=manoeuvre)
    for name in ("roll_angle", "longitudinal_load_transfer", "actuator_force_rear_right"):
        peak = np.max(np.abs(expected.signals[name]))
        assert summary["peaks"][name]["peak"] == pytest.approx(peak, rel=1e-12), name
    rows = (out_dir / "manoeuvre.csv").read_text().splitlines()
    assert rows[0].split(",")[:4] == [
        "time",
        "lateral_acceleration",
        "longitudinal_acceleration",
        "roll_angle",
    ]
    assert len(rows) == 1 + manoeuvre.time.size
    # Run again: the directory is not written over without --force.
    code, _, err = run(
        capsys,
        "manoeuvre",
        "eha",
        "--vehicle",
        "passenger-full",
        "--lateral",
        "steady:3",
        "--output",
        str(out_dir),
    )
    assert code == 2 and "not empty; use --force" in err


@pytest.mark.parametrize(
    ("extra", "fragment"),
    [
        (["--lateral", "spin:3"], "the profile must be one of steady, step, sine-with-dwell, none"),
        (["--lateral", "steady:fast"], "level 'fast' is not a number"),
        (
            ["--lateral", "steady:3,dwell=1"],
            "'dwell=1' is not an option of steady (ramp=..., start=...)",
        ),
        (["--longitudinal", "braking"], "give the level"),
        (["--road", "pothole:0.03"], "pothole:SIZE,LENGTH[,side=left|right|both]"),
        (["--road", "gravel"], "--road 'gravel': give flat, a class letter"),
        (["--vehicle", "passenger-half"], "which takes a full car"),
        (["--lateral", "sine-with-dwell:5", "--duration", "1"], "shorter than the sine with dwell"),
    ],
)
def test_bad_manoeuvres_exit_2_and_write_nothing(capsys, tmp_path, extra, fragment):
    argv = [
        "manoeuvre",
        "eha",
        "--vehicle",
        "passenger-full",
        "--lateral",
        "steady:3",
        "--output",
        str(tmp_path / "out"),
    ]
    for i in range(0, len(extra), 2):
        if extra[i] in argv:
            argv[argv.index(extra[i]) + 1] = extra[i + 1]
        else:
            argv += extra[i : i + 2]
    code, out, err = run(capsys, *argv)
    assert (code, out) == (2, "")
    assert err.count("\n") == 1
    assert fragment in err
    assert list(tmp_path.iterdir()) == []


def test_a_pothole_under_the_left_wheels_rolls_the_car(capsys, tmp_path):
    code, out, _ = run(
        capsys,
        "manoeuvre",
        "eha",
        "--vehicle",
        "passenger-full",
        "--road",
        "pothole:0.04,0.6,side=left",
        "--duration",
        "2",
        "--output",
        str(tmp_path / "hole"),
        "--format",
        "json",
    )
    assert code == 0
    peaks = json.loads(out)["peaks"]
    assert peaks["roll_angle"]["peak"] > 1e-3
    assert peaks["dynamic_tyre_load"]["peak"] > 2 * peaks["dynamic_tyre_load_front_right"]["peak"]


def test_ride_with_a_modal_skyhook_is_the_librarys(capsys):
    code, out, _ = run(capsys, *RIDE, "--modal-skyhook", "2500,1800,900", "--format", "json")
    assert code == 0
    car = full_car("passenger-full")
    laws = modal_skyhook(car, EHA.parameters, 2500.0, 1800.0, 900.0)
    expected = ride_metrics(build_full_ride(car, EHA.parameters, laws), "C", 20.0)
    data = json.loads(out)
    assert data["body_acceleration_rms"] == pytest.approx(expected.body_acceleration_rms, rel=1e-12)
    assert data["corners"]["rr"]["actuator_force_rms"] == pytest.approx(
        expected.other_rms["actuator_force_rear_right"], rel=1e-12
    )


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        ([*RIDE, "--modal-skyhook", "1,2"], "must be 3 numbers"),
        ([*RIDE, "--modal-skyhook", "1,2,3", "--c-a", "5"], "--c-a does not apply"),
        (
            ["ride", "none", *RIDE[2:], "--modal-skyhook", "1,2,3"],
            "a force element at every corner",
        ),
        (
            [
                "ride",
                "eha",
                "--vehicle",
                "passenger",
                "--road-class",
                "C",
                "--speed",
                "20",
                "--modal-skyhook",
                "1,2,3",
            ],
            "--modal-skyhook is for a full car",
        ),
    ],
)
def test_a_modal_skyhook_it_cannot_apply_is_refused(capsys, argv, fragment):
    code, out, err = run(capsys, *argv)
    assert (code, out) == (2, "")
    assert fragment in err and err.count("\n") == 1


def test_ride_with_a_seat_reports_its_weighted_accelerations(capsys):
    code, out, _ = run(capsys, *RIDE, *LAW, "--seat", "0.3,0.4,0.9", "--format", "json")
    assert code == 0
    model = build_full_ride(
        full_car("passenger-full"), EHA.parameters, Law("skyhook", 1500.0), seat=(0.3, 0.4, 0.9)
    )
    expected = ride_metrics(model, "C", 20.0)
    other = json.loads(out)["other_rms"]
    for name in ("weighted_seat_vertical_acceleration", "weighted_seat_lateral_acceleration"):
        assert other[name] == pytest.approx(expected.other_rms[name], rel=1e-12, abs=1e-15)
    code, _, err = run(
        capsys,
        "ride",
        "eha",
        "--vehicle",
        "passenger",
        "--road-class",
        "C",
        "--speed",
        "20",
        "--seat",
        "0,0,1",
    )
    assert code == 2 and "--seat is for a full car" in err


def test_the_transmissibility_of_a_full_car_is_on_identical_tracks_at_the_speed(capsys):
    from emdamper.vehicle.transmissibility import transmissibility

    argv = [
        "transmissibility",
        "eha",
        "--vehicle",
        "passenger-full",
        "--quantity",
        "dynamic_tyre_load",
        "--frequencies",
        "1",
        "11",
        "--format",
        "json",
    ]
    code, _, err = run(capsys, *argv)
    assert code == 2 and "depends on the speed: give --speed V [m/s]" in err
    code, out, _ = run(capsys, *argv, "--speed", "20")
    assert code == 0
    model = build_full_ride(full_car("passenger-full"), EHA.parameters)
    expected = transmissibility(model, "dynamic_tyre_load", [1.0, 11.0], 20.0)
    assert json.loads(out)["magnitude"] == pytest.approx(np.abs(expected), rel=1e-12)


def test_a_controller_designed_on_the_full_car_rides_it(capsys, tmp_path):
    from emdamper.control.controller import closed_loop
    from emdamper.control.lqr import DEFAULT_WEIGHTS, lqr
    from emdamper.control.plant import generalized_plant

    path = tmp_path / "ctrl.toml"
    design = ["control", "eha", "--vehicle", "passenger-full", "--road-class", "C", "--speed", "20"]
    code, out, _ = run(capsys, *design, "--output", str(path), "--format", "json")
    assert code == 0
    summary = json.loads(out)
    assert "tyre_deflection_rear_right" not in summary["states"]  # the warp's, left out
    assert summary["inputs"][4:] == [
        "command",
        "command_front_right",
        "command_rear_left",
        "command_rear_right",
    ]
    car = full_car("passenger-full")
    controller = lqr(generalized_plant(car, EHA.parameters), DEFAULT_WEIGHTS)
    expected = ride_metrics(closed_loop(controller, car, EHA.parameters), "C", 20.0)
    assert summary["metrics"]["body_acceleration_rms"] == pytest.approx(
        expected.body_acceleration_rms, rel=1e-10
    )
    code, out, _ = run(
        capsys, *RIDE, "--controller", str(path), "--coherence", "isotropic", "--format", "json"
    )
    assert code == 0
    ride = json.loads(out)
    on_tracks = ride_metrics(
        closed_loop(controller, car, EHA.parameters), "C", 20.0, coherence="isotropic"
    )
    assert ride["other_rms"]["roll_acceleration"] == pytest.approx(
        on_tracks.other_rms["roll_acceleration"], rel=1e-8
    )
    assert list(ride["corners"]) == ["fl", "fr", "rl", "rr"]
