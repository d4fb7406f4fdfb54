import json
import re

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import ROT, InputError
from emdamper.cli import main
from emdamper.io.vehicles import load_vehicle, vehicle_from_toml
from emdamper.vehicle import (
    Law,
    build_ride,
    comfort_band,
    quarter_car,
    ride_metrics,
    transmissibility,
)

CONTRACT = {
    "body_acceleration_rms",
    "weighted_body_acceleration_rms",
    "suspension_deflection_rms",
    "dynamic_tyre_load_rms",
    "mean_power_dissipated",
    "mean_power_harvestable",
    "stable",
}


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_ride_json_contract(capsys):
    code, out, err = run(
        capsys,
        "ride",
        "rot",
        "--vehicle",
        "matlab",
        "--road-class",
        "C",
        "--speed",
        "20",
        "--c-a",
        "1500",
        "--format",
        "json",
    )
    assert code == 0
    assert err == ""
    data = json.loads(out)
    assert CONTRACT <= set(data)
    assert data["stable"] is True
    expected = ride_metrics(
        build_ride(quarter_car("matlab"), ROT.parameters, Law("viscous", 1500.0)), "C", 20.0
    )
    assert_allclose(data["body_acceleration_rms"], expected.body_acceleration_rms, rtol=1e-12)


def test_ride_none_and_compare(capsys):
    code, out, _ = run(
        capsys,
        "ride",
        "none",
        "--vehicle",
        "passenger",
        "--road-class",
        "B",
        "--speed",
        "15",
        "--format",
        "json",
    )
    assert code == 0
    assert json.loads(out)["mean_power_harvestable"] == 0.0
    code, out, _ = run(
        capsys,
        "ride",
        "none",
        "--vehicle",
        "matlab",
        "--road-class",
        "C",
        "--speed",
        "20",
        "--c-a",
        "1000",
        "--compare",
        "none,ideal,eha,rot",
        "--format",
        "json",
    )
    data = json.loads(out)
    assert list(data) == ["none", "ideal", "EHA", "ROT"]
    assert all(CONTRACT <= set(v) for v in data.values())
    code, out, _ = run(
        capsys,
        "ride",
        "rot",
        "--vehicle",
        "matlab",
        "--road-class",
        "C",
        "--speed",
        "20",
        "--compare",
        "none,rot",
    )
    assert code == 0
    assert "weighted_body_acceleration_rms" in out
    assert "comfort" in out


def test_a_law_for_the_passive_car_alone_is_refused(capsys):
    # Alone, 'none' has nothing to apply --c-a through (in --compare it is the
    # baseline of the others, as above).
    argv = "ride none --vehicle matlab --road-class C --speed 20 --c-a 1000".split()
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    assert err.strip().splitlines() == [
        "emdamper: --c-a 1000.0 N s/m: the passive car 'none' has no force element "
        "for the law; give 'ideal' or a device"
    ]


def test_unstable_law_is_reported(capsys):
    code, out, err = run(
        capsys,
        "ride",
        "rot",
        "--vehicle",
        "matlab",
        "--road-class",
        "C",
        "--speed",
        "20",
        "--c-a",
        "3000",
        "--format",
        "json",
    )
    data = json.loads(out)
    assert code == 0
    assert data["stable"] is False
    assert data["body_acceleration_rms"] is None
    assert "unstable" in err
    assert "Hz" in err
    assert data["unstable_modes"][0]["growth_rate"] > 0


def test_transmissibility_json(capsys):
    code, out, _ = run(
        capsys,
        "transmissibility",
        "eha",
        "--vehicle",
        "matlab",
        "--quantity",
        "dynamic_tyre_load",
        "--frequencies",
        "1",
        "10",
        "--c-a",
        "500",
        "--format",
        "json",
    )
    data = json.loads(out)
    assert code == 0
    assert {"frequency_hz", "real", "imag", "magnitude", "phase_deg"} <= set(data)
    from emdamper import EHA

    model = build_ride(quarter_car("matlab"), EHA.parameters, Law("viscous", 500.0))
    expected = transmissibility(model, "dynamic_tyre_load", [1.0, 10.0])
    assert_allclose(np.array(data["real"]) + 1j * np.array(data["imag"]), expected, rtol=1e-12)


def test_vehicle_file_with_units(tmp_path, capsys):
    path = tmp_path / "car.toml"
    path.write_text(
        'm_s = "400 kg"\nm_u = "40 kg"\nk_s = "20 kN/m"\nk_t = "200 kN/m"\nc_s = "1.2 kN s/m"\n'
    )
    car = load_vehicle(str(path))
    assert car.name == "car"
    assert car.k_s == 20e3
    assert car.c_s == 1200.0
    assert car.c_tyre == 0.0
    code, out, _ = run(
        capsys,
        "ride",
        "none",
        "--vehicle",
        str(path),
        "--road-class",
        "A",
        "--speed",
        "10",
        "--format",
        "json",
    )
    assert code == 0
    assert json.loads(out)["stable"]


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("m_s = 1\nm_u = 1\nk_s = 1\n", "missing key k_t"),
        ('m_s = "1 N"\nm_u = 1\nk_s = 1\nk_t = 1\n', "m_s = '1 N' has the wrong unit"),
        ("m_s = 1\nm_u = 1\nk_s = 1\nk_t = 1\nwheels = 4\n", "unknown key wheels"),
        ("m_s = 0\nm_u = 1\nk_s = 1\nk_t = 1\n", "m_s = 0.0 kg is not allowed"),
    ],
)
def test_bad_vehicle_files(text, match):
    with pytest.raises(InputError, match=match):
        vehicle_from_toml(text, "x", "car.toml")


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (
            ["ride", "rot", "--vehicle", "matlab", "--road-class", "Q", "--speed", "20"],
            "not an ISO 8608 class",
        ),
        (
            ["ride", "rot", "--vehicle", "bus", "--road-class", "C", "--speed", "20"],
            "neither a preset",
        ),
        (
            ["ride", "rot", "--vehicle", "matlab", "--road-class", "C", "--speed", "-3"],
            "speed = -3.0 m/s",
        ),
        (
            [
                "ride",
                "rot",
                "--vehicle",
                "matlab",
                "--road-class",
                "C",
                "--speed",
                "20",
                "--law",
                "magic",
            ],
            "invalid choice",
        ),
        (
            ["transmissibility", "rot", "--vehicle", "matlab", "--quantity", "noise"],
            "invalid choice",
        ),
    ],
)
def test_bad_input_exits_2(capsys, tmp_path, monkeypatch, argv, fragment):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1
    assert fragment in err
    assert list(tmp_path.iterdir()) == []


def test_ride_on_a_half_car(capsys):
    code, out, _ = run(
        capsys,
        "ride",
        "rot",
        "--vehicle",
        "passenger-half",
        "--road-class",
        "C",
        "--speed",
        "20",
        "--c-a",
        "1000",
        "--format",
        "json",
    )
    data = json.loads(out)
    assert code == 0
    assert CONTRACT <= set(data)
    assert data["stable"]
    assert {"pitch_acceleration", "suspension_deflection_rear"} <= set(data["other_rms"])
    code, out, _ = run(
        capsys,
        "transmissibility",
        "eha",
        "--vehicle",
        "passenger-half",
        "--quantity",
        "body_acceleration",
        "--speed",
        "15",
        "--frequencies",
        "1",
        "2",
        "--format",
        "json",
    )
    assert code == 0
    assert len(json.loads(out)["magnitude"]) == 2


def test_compare_writes_the_bode_plots(capsys, tmp_path):
    target = tmp_path / "compare.svg"
    code, _, _ = run(
        capsys,
        "ride",
        "none",
        "--vehicle",
        "matlab",
        "--road-class",
        "C",
        "--speed",
        "20",
        "--c-a",
        "1000",
        "--compare",
        "none,eha,rot",
        "--plot",
        str(target),
    )
    assert code == 0
    assert b"<svg" in target.read_bytes()[:400]
    code, _, err = run(
        capsys,
        "ride",
        "none",
        "--vehicle",
        "matlab",
        "--road-class",
        "C",
        "--speed",
        "20",
        "--compare",
        "none,eha",
        "--plot",
        str(target),
    )
    assert code == 2
    assert "--force" in err


def test_a_half_car_s_transmissibility_needs_the_speed_and_follows_it(capsys):
    argv = ["transmissibility", "rot", "--vehicle", "passenger-half"]
    argv += ["--quantity", "body_acceleration", "--frequencies", "2", "--format", "json"]
    assert main(argv) == 2
    assert "give --speed V [m/s]" in capsys.readouterr().err
    magnitudes = {}
    for speed in ("10", "30"):
        assert main([*argv, "--speed", speed]) == 0
        magnitudes[speed] = json.loads(capsys.readouterr().out)["magnitude"][0]
    assert magnitudes["10"] != magnitudes["30"]


def test_the_comparison_table_is_aligned_and_gives_each_device_its_comfort(capsys):
    argv = "ride none --vehicle matlab --road-class C --speed 20 --compare none,ideal,eha,rot"
    code, out, _ = run(capsys, *argv.split(), "--c-a", "1000")
    assert code == 0
    lines = out.splitlines()
    split = next(i for i, line in enumerate(lines) if line.startswith("comfort (ISO 2631-1)"))
    table, comfort = lines[:split], lines[split + 1 :]
    # Right-aligned columns: every row of the table ends at the same place,
    # and each cell ends where its header does.
    assert len({len(line) for line in table}) == 1
    header_ends = [m.end() for m in re.finditer(r"\S+", table[0])][2:]
    assert len(header_ends) == 4
    for line in table[1:]:
        ends = [m.end() for m in re.finditer(r"\S+", line)]
        assert ends[-4:] == header_ends, line
    assert [c.split()[0] for c in comfort] == ["none", "ideal", "EHA", "ROT"]
    # Each device's band is the one of its weighted acceleration.
    code, out, _ = run(capsys, *argv.split(), "--c-a", "1000", "--format", "json")
    data = json.loads(out)
    for line in comfort:
        name, band = line.split(maxsplit=1)
        assert band == data[name]["comfort"]
        assert band == comfort_band(data[name]["weighted_body_acceleration_rms"])
