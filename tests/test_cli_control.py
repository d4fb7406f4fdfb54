"""``emdamper control`` and ``ride --controller``: contracts, files, refusals."""

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import EHA, InputError
from emdamper.cli import main
from emdamper.control import (
    DEFAULT_WEIGHTS,
    closed_loop,
    generalized_plant,
    lqr,
    stability_margins,
)
from emdamper.io.controllers import controller_from_toml, controller_to_toml, load_controller
from emdamper.vehicle import quarter_car, ride_metrics

CAR = quarter_car("passenger")
WEIGHTS = "body_acceleration=2,suspension_deflection=3e4,tyre_deflection=1e5,actuator_force=1e-6"
PARSED = {
    "body_acceleration": 2.0,
    "suspension_deflection": 3e4,
    "tyre_deflection": 1e5,
    "actuator_force": 1e-6,
}


# The command's documented default weights.
DEFAULTS = {
    "body_acceleration": 1.0,
    "suspension_deflection": 1e4,
    "tyre_deflection": 1e5,
    "actuator_force": 1e-6,
}


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_control_json_contract_is_the_librarys_design(capsys):
    code, out, err = run(
        capsys, "control", "eha", "--vehicle", "passenger", "--weights", WEIGHTS, "--format", "json"
    )
    assert code == 0, err
    result = json.loads(out)
    expected = lqr(generalized_plant(CAR, EHA, "absorber"), PARSED)
    assert result["method"] == "lqr" and result["design_model"] == "absorber"
    assert result["states"] == list(expected.states)
    assert result["inputs"] == ["road_speed", "command"]
    assert "body_acceleration" in result["outputs"]
    assert result["stable"] is True and result["gamma"] is None
    margins = stability_margins(expected, CAR, EHA)
    assert result["margins"]["command"]["phase_margin_deg"] == margins.phase_margin_deg[0]
    assert result["margins"]["command"]["gain_margin"] in ("inf", margins.gain_margin[0])
    assert_allclose(result["gain"], expected.gain, rtol=1e-12)
    poles = np.array(result["closed_loop_poles"])
    assert poles.shape == (6, 2)
    assert_allclose(
        np.poly(poles[:, 0] + 1j * poles[:, 1]).real,
        np.poly(expected.closed_loop_poles).real,
        rtol=1e-9,
    )
    # The metrics are ride's, on the device, for the loop the library builds.
    _, ride_out, _ = run(
        capsys,
        "ride",
        "eha",
        "--vehicle",
        "passenger",
        "--road-class",
        "C",
        "--speed",
        "20",
        "--format",
        "json",
    )
    assert set(result["metrics"]) == set(json.loads(ride_out))
    direct = ride_metrics(closed_loop(expected, CAR, EHA), "C", 20.0)
    assert_allclose(
        result["metrics"]["body_acceleration_rms"], direct.body_acceleration_rms, rtol=1e-12
    )


def test_a_design_on_the_ideal_model_is_checked_on_the_device(capsys):
    # The metrics are the device's, not the design model's.
    code, out, err = run(
        capsys,
        "control",
        "eha",
        "--vehicle",
        "passenger",
        "--design-model",
        "ideal",
        "--format",
        "json",
    )
    assert code == 0, err
    designed = lqr(generalized_plant(CAR, EHA, "ideal"), DEFAULTS)
    on_device = ride_metrics(closed_loop(designed, CAR, EHA), "C", 20.0)
    on_ideal = ride_metrics(closed_loop(designed, CAR, "ideal"), "C", 20.0)
    got = json.loads(out)["metrics"]["actuator_force_rms"]
    assert_allclose(got, on_device.actuator_force_rms, rtol=1e-12)
    assert abs(got / on_ideal.actuator_force_rms - 1) > 1e-3


def test_a_saved_controller_reads_back_the_same_and_rides_as_designed(capsys, tmp_path):
    path = tmp_path / "ctrl.toml"
    code, out, err = run(
        capsys,
        "control",
        "eha",
        "--vehicle",
        "passenger",
        "--weights",
        WEIGHTS,
        "--design-model",
        "first-order:12",
        "--output",
        str(path),
    )
    assert code == 0, err
    assert "stable on the device: yes" in out and f"written to {path}" in err
    saved = load_controller(path)
    designed = lqr(generalized_plant(CAR, EHA, "first-order:12"), PARSED)
    assert saved.states == designed.states and saved.commands == designed.commands
    assert np.array_equal(saved.gain, designed.gain)  # every digit
    assert np.array_equal(saved.closed_loop_poles, designed.closed_loop_poles)
    assert saved.cost == designed.cost and saved.weights == designed.weights
    again = controller_from_toml(controller_to_toml(saved))
    assert np.array_equal(again.gain, saved.gain)
    code, out, err = run(
        capsys,
        "ride",
        "rot",
        "--vehicle",
        "passenger",
        "--road-class",
        "C",
        "--speed",
        "20",
        "--controller",
        str(path),
        "--format",
        "json",
    )
    assert code == 0, err
    from emdamper import ROT

    direct = ride_metrics(closed_loop(designed, CAR, ROT), "C", 20.0)
    result = json.loads(out)
    assert_allclose(result["actuator_force_rms"], direct.actuator_force_rms, rtol=1e-12)
    assert_allclose(result["tyre_deflection_rms"], direct.tyre_deflection_rms, rtol=1e-12)


def test_an_existing_controller_file_is_kept_without_force(capsys, tmp_path):
    path = tmp_path / "ctrl.toml"
    path.write_text("keep me")
    code, _, err = run(capsys, "control", "eha", "--vehicle", "passenger", "--output", str(path))
    assert code == 2 and "exists" in err and path.read_text() == "keep me"
    code, _, err = run(
        capsys, "control", "eha", "--vehicle", "passenger", "--output", str(path), "--force"
    )
    assert code == 0, err
    assert load_controller(path).design_model == "absorber"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--weights", "comfort=1"], "'comfort=1' is not NAME=VALUE"),
        (["--weights", "body_acceleration=x"], "the weight is not a number"),
        (["--weights", "body_acceleration=1,body_acceleration=2"], "given twice"),
        (["--weights", "body_acceleration=1"], "R is singular"),
        (["--weights", "actuator_force=-1"], "weight actuator_force = -1.0"),
        (["--design-model", "lagged"], "design_model = 'lagged'"),
        (["--design-model", "first-order:0"], "bandwidth = '0' Hz"),
        (["--speed", "0"], "--speed 0.0 m/s"),
        (["--output", "ctrl.json"], "must end in .toml"),
        (["--method", "lqe"], "invalid choice: 'lqe'"),
        (["--sensors", "body_acceleration"], "--sensors is not allowed with --method lqr"),
        (["--method", "lqg", "--sensors", "pitch"], "'pitch' is not a sensor"),
        (["--method", "lqg", "--sensors", "body_acceleration,body_acceleration"], "twice"),
        (
            ["--method", "lqg", "--sensor-noise", "body_acceleration=0"],
            "sensor noise body_acceleration = 0.0 m/s^2/sqrt(Hz) is not allowed",
        ),
        (
            ["--method", "h2", "--sensor-noise", "machine_speed=1e-4"],
            "sensor noise of machine_speed is given, but the sensors are",
        ),
        (["--method", "lqg", "--sensor-noise", "x=1"], "'x=1' is not SENSOR=DENSITY"),
        (["--sample-rate", "0"], "--sample-rate 0.0 Hz"),
    ],
)
def test_bad_control_input_is_one_line_and_exit_2(capsys, argv, message):
    code, out, err = run(capsys, "control", "eha", "--vehicle", "passenger", *argv)
    assert code == 2 and out == ""
    assert message in err and err.count("\n") == 1


def test_ride_refuses_a_controller_that_cannot_run_on_the_element(capsys, tmp_path):
    path = tmp_path / "ctrl.toml"
    assert run(capsys, "control", "eha", "--vehicle", "passenger", "--output", str(path))[0] == 0
    base = ["ride", "--vehicle", "passenger", "--road-class", "C", "--speed", "20"]
    cases = [
        (["ideal", "--controller", str(path)], "feeds back state 'absorber_delta'"),
        (["none", "--controller", str(path)], "needs a force element"),
        (["eha", "--controller", str(path), "--c-a", "100"], "--c-a does not apply"),
        (["eha", "--controller", str(path), "--law", "skyhook"], "--law does not apply"),
        (["eha", "--controller", str(tmp_path / "missing.toml")], "missing.toml"),
    ]
    for extra, message in cases:
        code, out, err = run(capsys, *base[:1], extra[0], *base[1:], *extra[1:])
        assert code == 2 and out == "", extra
        assert message in err and err.count("\n") == 1, err
    # A half car's controller commands two elements: a quarter car has one.
    half = tmp_path / "half.toml"
    assert (
        run(capsys, "control", "eha", "--vehicle", "passenger-half", "--output", str(half))[0] == 0
    )
    code, _, err = run(capsys, "ride", "eha", *base[1:], "--controller", str(half))
    assert code == 2 and "commands command, command_rear" in err


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            lambda t: t.replace('format = "emdamper-controller"', 'format = "x"'),
            "not a controller file",
        ),
        (lambda t: t.replace("version = 1", "version = 2"), "version 2 is unknown"),
        (lambda t: t.replace('method = "lqr"', 'method = "lqe"'), "method = 'lqe'"),
        (
            lambda t: t.replace('design_model = "absorber"', 'design_model = "x"'),
            "not a design model",
        ),
        (lambda t: t.replace("cost = ", "extra = 1\ncost = "), "unknown key(s) extra"),
        (lambda t: t.replace('    "absorber_v_eq",\n', ""), "gain has shape (1, 6), not (1, 5)"),
        (lambda t: t.replace("cost = ", "cost = nan\nold_cost = "), "unknown key(s) old_cost"),
    ],
)
def test_a_controller_file_is_checked_as_it_is_read(edit, message):
    text = controller_to_toml(lqr(generalized_plant(CAR, EHA, "absorber"), PARSED))
    with pytest.raises(InputError, match=message.replace("(", r"\(").replace(")", r"\)")):
        controller_from_toml(edit(text), "ctrl.toml")


def test_the_loop_sampled_at_a_rate_is_reported(capsys):
    from emdamper.control import sampled_loop

    code, out, err = run(
        capsys,
        "control",
        "eha",
        "--vehicle",
        "passenger",
        "--sample-rate",
        "10",
        "--format",
        "json",
    )
    assert code == 0, err
    sampled = json.loads(out)["sampled"]
    designed = lqr(generalized_plant(CAR, EHA, "absorber"), DEFAULTS)
    expected = sampled_loop(designed, CAR, EHA, 10.0)
    assert sampled == {
        "sample_rate_hz": 10.0,
        "method": "zoh",
        "spectral_radius": expected.spectral_radius,
        "stable": False,
    }
    code, out, _ = run(capsys, "control", "eha", "--vehicle", "passenger", "--sample-rate", "200")
    assert "sampled at 200 Hz (zero-order hold) on the device: stable" in out
    code, out, _ = run(capsys, "control", "eha", "--vehicle", "passenger", "--format", "json")
    assert json.loads(out)["sampled"] is None


@pytest.mark.parametrize("method", ["lqg", "h2", "hinf"])
def test_output_feedback_json_is_the_librarys_design_and_reads_back(capsys, tmp_path, method):
    from emdamper import ROT
    from emdamper.control import h2, lqg
    from emdamper.control.hinf import hinf

    path = tmp_path / "ctrl.toml"
    sensors = "body_acceleration,suspension_deflection,machine_speed"
    code, out, err = run(
        capsys,
        "control",
        "eha",
        "--vehicle",
        "passenger",
        "--method",
        method,
        "--sensors",
        sensors,
        "--sensor-noise",
        "body_acceleration=2e-3",
        "--output",
        str(path),
        "--format",
        "json",
    )
    assert code == 0, err
    result = json.loads(out)
    design = {"lqg": lqg, "h2": h2, "hinf": hinf}[method]
    plant = generalized_plant(CAR, EHA, "absorber")
    expected = design(
        plant, DEFAULT_WEIGHTS, tuple(sensors.split(",")), {"body_acceleration": 2e-3}
    )
    assert result["method"] == method and result["sensors"] == list(expected.sensors)
    assert result["inputs"] == ["road_speed", *(f"noise_{s}" for s in expected.sensors), "command"]
    assert result["controller_states"] == list(expected.controller_states)
    assert result["noise"]["body_acceleration"] == pytest.approx(2e-3, rel=1e-15)
    assert (result["gamma"] is None) == (method != "hinf")
    assert (result["gain"] is None) == (method == "hinf")
    if method == "hinf":
        assert result["gamma"] == pytest.approx(expected.gamma, rel=1e-12)
    direct = ride_metrics(closed_loop(expected, CAR, EHA), "C", 20.0)
    assert_allclose(
        result["metrics"]["body_acceleration_rms"], direct.body_acceleration_rms, rtol=1e-9
    )
    # The file holds the controller to its last digit; ride runs it on ROT.
    saved = load_controller(path)
    for a, b in zip(saved.system, expected.system, strict=True):
        assert_allclose(a, b, rtol=1e-9, atol=1e-9 * np.abs(b).max())
    again = controller_from_toml(controller_to_toml(saved))
    assert all(np.array_equal(a, b) for a, b in zip(again.system, saved.system, strict=True))
    assert again.gamma == saved.gamma and again.noise == saved.noise
    code, out, err = run(
        capsys,
        "ride",
        "rot",
        "--vehicle",
        "passenger",
        "--road-class",
        "C",
        "--speed",
        "20",
        "--controller",
        str(path),
        "--format",
        "json",
    )
    assert code == 0, err
    on_rot = closed_loop(saved, CAR, ROT)
    got = json.loads(out)
    assert got["stable"] == bool(on_rot.stable())


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda t: t.replace("[system]", "[systems]"), "unknown key"),
        (
            lambda t: t.replace("[system]\nA = ", "[system]\nE = "),
            "system must be a table of the matrices",
        ),
        (
            lambda t: t.replace('method = "lqg"', 'method = "lqr"').replace("[noise]", "[noise]"),
            None,
        ),
        (
            lambda t: t.replace("cost = ", "gamma = 0.4\ncost = "),
            "an hinf controller has its gamma",
        ),
        (
            lambda t: t.replace(
                '"suspension_deflection",\n]', '"suspension_deflection", "x",\n]', 1
            ),
            "system.B has shape",
        ),
    ],
)
def test_an_output_feedback_file_is_checked_as_it_is_read(edit, message):
    from emdamper.control import lqg

    controller = lqg(generalized_plant(CAR, EHA, "absorber"), DEFAULT_WEIGHTS, SENSORS2)
    text = edit(controller_to_toml(controller))
    if message is None:  # an lqr that runs a filter reads back as one
        assert controller_from_toml(text).system is not None
        return
    with pytest.raises(InputError, match=message):
        controller_from_toml(text, "ctrl.toml")


SENSORS2 = ("body_acceleration", "suspension_deflection")


def test_a_machine_puts_the_current_loop_in_the_design_and_its_losses_in_the_metrics(
    capsys, tmp_path
):
    from emdamper.control.plant import Driven
    from emdamper.io.machines import read_machine

    spec = tmp_path / "machine.toml"
    spec.write_text('[machine]\nk_t = 0.5\nk_e = 0.5\nR = 0.8\nL = "2 mH"\ntau_m = 0.01\n')
    path = tmp_path / "ctrl.toml"
    code, out, err = run(
        capsys,
        "control",
        "eha",
        "--vehicle",
        "passenger",
        "--machine",
        str(spec),
        "--output",
        str(path),
        "--format",
        "json",
    )
    assert code == 0, err
    result = json.loads(out)
    assert "absorber_F_a" in result["states"]
    driven = Driven(EHA, read_machine(spec))
    designed = lqr(generalized_plant(CAR, driven, "absorber"), DEFAULT_WEIGHTS)
    direct = ride_metrics(closed_loop(designed, CAR, driven), "C", 20.0)
    assert result["metrics"]["mean_power_copper"] == pytest.approx(
        direct.mean_power_copper, rel=1e-12
    )
    assert direct.mean_power_copper > 0
    base = ["ride", "eha", "--vehicle", "passenger", "--road-class", "C", "--speed", "20"]
    code, out, err = run(
        capsys, *base, "--controller", str(path), "--machine", str(spec), "--format", "json"
    )
    assert code == 0, err
    assert json.loads(out)["mean_power_copper"] == pytest.approx(direct.mean_power_copper)
    # Without the machine the design's current-loop state is missing.
    code, out, err = run(capsys, *base, "--controller", str(path))
    assert code == 2 and "feeds back state 'absorber_F_a'" in err
    code, out, err = run(
        capsys, *base, "--controller", str(path), "--machine", str(spec), "--r-ext", "1"
    )
    assert code == 2 and "--r-ext does not apply" in err
