"""Output feedback: LQG, the H2 optimum, the closure of a controller with states.

References: python-control's ``h2syn`` (SLICOT) for the H2 optimum, the
two-Riccati formula of the optimal H2 norm, the LQR limit of LQG as the
sensor noise of a full measurement vanishes, and python-control's
``interconnect`` of the plant and the controller for the closed loop.
"""

import dataclasses
import itertools
import math

import control as ct
import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import linalg

from emdamper import EHA, ROT, InputError
from emdamper.control import (
    DEFAULT_WEIGHTS,
    closed_loop,
    generalized_plant,
    h2,
    lqg,
    lqr,
    road_intensity,
    stability_margins,
)
from emdamper.control.closure import close
from emdamper.control.controller import readings
from emdamper.control.plant import Driven, build_car
from emdamper.control.sampled import sampled_loop
from emdamper.machine import Machine
from emdamper.vehicle import half_car, quarter_car, ride_metrics

CAR = quarter_car("passenger")
SENSORS = ("body_acceleration", "suspension_deflection")
W = road_intensity("C", 20.0)


def test_the_road_intensity_is_half_the_one_sided_velocity_psd():
    # ISO 8608 class C (G_d(n0) = 256e-6 m^3 at n0 = 0.1 cycle/m), w = 2:
    # G_v = (2 pi)^2 G_d(n0) n0^2 V, constant in frequency.
    assert road_intensity("C", 20.0) == pytest.approx(
        0.5 * (2 * math.pi) ** 2 * 256e-6 * 0.1**2 * 20.0, rel=1e-12
    )


@pytest.mark.parametrize(
    ("design_model", "sensors"),
    [
        ("absorber", SENSORS),
        ("ideal", SENSORS),
        ("first-order:5", SENSORS),
        # With tyre damping the road reaches the wheel's acceleration
        # directly: the filter's noise is correlated with the road's.
        ("absorber", ("wheel_acceleration", "machine_speed")),
        ("ideal", ("wheel_acceleration", "relative_speed")),
    ],
)
def test_lqg_and_h2_are_the_same_controller_by_two_sets_of_formulas(design_model, sensors):
    # LQG: the Kalman filter with its own noise matrices; H2: the four
    # blocks of the generalized plant. For white road and noise they agree.
    car = dataclasses.replace(CAR, c_tyre=80.0) if "wheel_acceleration" in sensors else CAR
    plant = generalized_plant(car, EHA, design_model)
    if "wheel_acceleration" in sensors:
        assert plant.sensor("wheel_acceleration")[1].any()
    a = lqg(plant, DEFAULT_WEIGHTS, sensors, road_intensity=W)
    b = h2(plant, DEFAULT_WEIGHTS, sensors, road_intensity=W)
    for x, y in zip(a.system, b.system, strict=True):
        # (a first-order lag's filter gains reach 1e6: relative to the largest)
        assert_allclose(x, y, rtol=0, atol=1e-7 * np.abs(y).max())
    assert a.cost == pytest.approx(b.cost, rel=1e-9)
    assert a.stable and b.stable
    assert a.method == "lqg" and b.method == "h2"
    assert len(a.closed_loop_poles) == 2 * len(plant.states)


def _blocks(plant, sensors, noise):
    from emdamper.control.lqg import blocks

    b = blocks(plant, DEFAULT_WEIGHTS, sensors, noise, W)
    return b.C1, b.D12, b.B1, b.C2, b.D_yw, b.D21, b.D22, b.noise


def test_the_h2_cost_is_the_two_riccati_formula_and_python_controls_optimum():
    plant = generalized_plant(CAR, EHA, "absorber")
    sensors = ("body_acceleration", "suspension_deflection", "machine_speed")
    controller = h2(plant, DEFAULT_WEIGHTS, sensors, road_intensity=W)
    Cz, Dz, B1, C2, _, D21, D22, _ = _blocks(plant, sensors, None)
    assert not D22.any()  # these sensors do not read the command directly
    A, B2 = plant.A, plant.B_u
    R1, R2 = Dz.T @ Dz, D21 @ D21.T
    X = linalg.solve_continuous_are(A, B2, Cz.T @ Cz, R1, s=Cz.T @ Dz)
    Y = linalg.solve_continuous_are(A.T, C2.T, B1 @ B1.T, R2, s=B1 @ D21.T)
    F = -np.linalg.solve(R1, B2.T @ X + Dz.T @ Cz)
    optimum = np.trace(B1.T @ X @ B1) + np.trace(R1 @ F @ Y @ F.T)
    assert controller.cost == pytest.approx(optimum, rel=1e-8)
    # python-control's h2syn (SLICOT SB10HD) needs D12 and D21 scaled to
    # orthonormal rows/columns: the problem is rescaled, the norm kept.
    _, s, vt = np.linalg.svd(Dz, full_matrices=False)
    Su = vt.T @ np.diag(1 / s) @ vt  # u = Su u' makes D12 Su orthonormal
    u2, s2, _ = np.linalg.svd(D21, full_matrices=False)
    Sy = u2 @ np.diag(1 / s2) @ u2.T  # y' = Sy y
    P = ct.ss(
        A,
        np.hstack([B1, B2 @ Su]),
        np.vstack([Cz, Sy @ C2]),
        np.block(
            [
                [np.zeros((Cz.shape[0], B1.shape[1])), Dz @ Su],
                [Sy @ D21, np.zeros((len(sensors), B2.shape[1]))],
            ]
        ),
    )
    K = ct.h2syn(P, len(sensors), B2.shape[1])
    loop = ct.lft(P, K) if hasattr(ct, "lft") else P.lft(K)
    X_cl = linalg.solve_continuous_lyapunov(loop.A, -loop.B @ loop.B.T)
    norm2 = np.trace(loop.C @ X_cl @ loop.C.T)
    assert norm2 == pytest.approx(optimum, rel=1e-6)


def test_lqg_tends_to_lqr_as_the_noise_of_a_full_measurement_vanishes():
    # A plant that measures every state: as the noise density falls by 10
    # the LQG cost falls towards the LQR cost under the same road, with the
    # LQR gain on the estimate throughout. Measured: by a factor of 3.4 to 5
    # per decade down to 1e-5, then tending to 10 (the gap linear in the
    # noise density), from 8 % of the cost at 0.1. (Before the Riccati
    # equations were scaled to unit noise, 1e-6 failed in SciPy.)
    plant = generalized_plant(CAR, EHA, "absorber")
    n, k, m = len(plant.states), plant.B_w.shape[1], plant.B_u.shape[1]
    full = dataclasses.replace(
        plant,
        sensors={
            name: (np.eye(n)[i], np.zeros(k), np.zeros(m)) for i, name in enumerate(plant.states)
        },
    )
    regulator = lqr(plant, DEFAULT_WEIGHTS)
    target = W * regulator.cost
    gaps = []
    for sigma in (1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7):
        controller = lqg(full, DEFAULT_WEIGHTS, plant.states, dict.fromkeys(plant.states, sigma), W)
        assert_allclose(controller.gain, regulator.gain, rtol=1e-9)
        gaps.append(controller.cost - target)
    assert all(g > 0 for g in gaps)
    ratios = [a / b for a, b in itertools.pairwise(gaps)]
    assert all(3.0 < r < 10.5 for r in ratios), ratios
    assert ratios[-1] > 9.0  # linear in the density at the end
    assert gaps[-1] / target < 1e-5


def _interconnected(controller, plant):
    # The plant (road and command in; performance outputs and sensors out)
    # and the controller joined by python-control on their signal names.
    C_y, D_yw, D_yu = plant.measured(controller.sensors)
    names = list(plant.outputs)
    C = np.vstack([np.array([plant.outputs[k][0] for k in names]), C_y])
    D = np.vstack(
        [np.array([np.concatenate(plant.outputs[k][1:]) for k in names]), np.hstack([D_yw, D_yu])]
    )
    system = ct.ss(
        plant.A,
        np.hstack([plant.B_w, plant.B_u]),
        C,
        D,
        inputs=[*plant.disturbances, *plant.commands],
        outputs=[*names, *controller.sensors],
    )
    return ct.interconnect(
        [system, controller.to_control()],
        inplist=list(plant.disturbances),
        outlist=[*names, *controller.commands],
        check_unused=False,  # the plant's sensor outputs the controller does not read
    )


@pytest.mark.parametrize("design_model", ["absorber", "ideal"])
def test_the_closed_loop_is_python_controls_interconnection_and_keeps_the_power_exact(
    design_model,
):
    # On the ideal actuator the body's acceleration reads the command
    # directly (D_yu = 1/m_s): the loop must take that term.
    plant = generalized_plant(CAR, EHA, design_model)
    sensors = ("body_acceleration", "suspension_deflection")
    if design_model == "absorber":
        sensors += ("machine_speed",)
    controller = lqg(plant, DEFAULT_WEIGHTS, sensors, road_intensity=W)
    loop = closed_loop(controller, CAR, EHA if design_model == "absorber" else "ideal")
    joined = _interconnected(controller, plant)
    X = linalg.solve_continuous_lyapunov(joined.A, -W * joined.B @ joined.B.T)
    variance = np.diag(joined.C @ X @ joined.C.T)
    names = [*plant.outputs, "command"]
    metrics = ride_metrics(loop, "C", 20.0)
    for key in ("body_acceleration", "suspension_deflection", "tyre_deflection", "actuator_force"):
        assert getattr(metrics, key + "_rms") == pytest.approx(
            math.sqrt(variance[names.index(key)]), rel=1e-8
        ), key
    # The machine's take, -F_a v_eq, from the joint covariance: F_a is the
    # command, v_eq the absorber's state (python-control's state order is
    # the plant's, then the controller's).
    n = len(plant.states)
    assert loop.state_names[n:] == controller.controller_states
    assert metrics.stable
    speed = np.zeros(joined.nstates)
    if design_model == "absorber":
        speed[plant.states.index("absorber_v_eq")] = 1.0
    else:  # an ideal actuator's take is -F v, v the deflection's rate
        speed[:n] = plant.sensor("relative_speed")[0]
    u_row = joined.C[names.index("command")]
    assert not joined.D[names.index("command")].any()
    assert metrics.mean_power_machine == pytest.approx(-(u_row @ X @ speed), rel=1e-8)


@pytest.mark.parametrize("vehicle", ["quarter", "half"])
def test_a_state_feedback_closed_as_a_system_is_the_builders_own_loop(vehicle):
    # The closure's rows (equations, outputs, every power form) lifted from
    # probe builds, against the builders given the gain's rows directly.
    car = CAR if vehicle == "quarter" else half_car("passenger-half")
    controller = lqr(generalized_plant(car, ROT, "absorber"), DEFAULT_WEIGHTS)
    direct = closed_loop(controller, car, ROT.parameters)
    model, M, D = readings(controller, car, ROT.parameters)
    lifted = close(
        lambda laws: build_car(car, ROT.parameters, ROT.parameters, laws),
        model,
        (M, D, np.zeros((M.shape[0], model.B.shape[-1]))),
        controller.realization(),
        (),
    )
    assert_allclose(lifted.A, direct.A, rtol=1e-12, atol=1e-9)
    for name, (C, D_) in direct.outputs.items():
        assert_allclose(lifted.outputs[name][0], C, rtol=1e-12, atol=1e-9, err_msg=name)
        assert_allclose(lifted.outputs[name][1], D_, rtol=0, atol=0, err_msg=name)
    for name, form in direct.power_forms.items():
        assert_allclose(
            lifted.power_forms[name].matrix(), form.matrix(), rtol=1e-10, atol=1e-6, err_msg=name
        )
    a = ride_metrics(lifted, "C", 20.0).as_dict()
    b = ride_metrics(direct, "C", 20.0).as_dict()
    for key, value in b.items():
        if isinstance(value, float) and math.isfinite(value):
            assert a[key] == pytest.approx(value, rel=1e-8), key


def test_a_half_car_lqg_reads_both_axles_and_runs_on_the_devices():
    car = half_car("passenger-half")
    plant = generalized_plant(car, EHA, "absorber")
    sensors = ("body_acceleration", "suspension_deflection", "suspension_deflection_rear")
    controller = lqg(plant, DEFAULT_WEIGHTS, sensors)
    assert controller.system[2].shape == (2, len(plant.states))
    loop = closed_loop(controller, car, EHA)
    assert loop.stable()
    # On its own design model the loop's poles are the design's.
    assert_allclose(
        np.sort_complex(loop.poles()), np.sort_complex(controller.closed_loop_poles), rtol=1e-7
    )
    metrics = ride_metrics(loop, "C", 20.0)
    passive = ride_metrics(build_car(car, EHA, EHA), "C", 20.0)
    # The body's acceleration, which the cost weights, is lower than the
    # uncommanded car's.
    assert metrics.body_acceleration_rms < passive.body_acceleration_rms


def test_margins_of_an_output_feedback_against_python_control():
    plant = generalized_plant(CAR, EHA, "absorber")
    controller = lqg(plant, DEFAULT_WEIGHTS, SENSORS)
    margins = stability_margins(controller, CAR, EHA)
    model, M, D = readings(controller, CAR, EHA)
    G = ct.ss(model.A, model.commands.B, M, D)
    L = -ct.ss(*controller.realization()) * G
    _, pm, _, _, wgc, _ = ct.stability_margins(L, returnall=True)
    pm = np.atleast_1d(pm)
    k = np.argmin(np.abs(pm))
    assert_allclose(margins.phase_margin_deg[0], pm[k], rtol=1e-6)
    assert_allclose(margins.gain_crossover_hz[0], wgc[k] / (2 * np.pi), rtol=1e-6)
    # python-control's balanced disk margin of the same loop.
    alpha = ct.disk_margins(L, np.geomspace(1e-3, 1e4, 20000) * 2 * np.pi)[0]
    assert margins.disk_margin[0] == pytest.approx(float(np.min(alpha)), rel=1e-3)
    # The disk margin is the smallest distance: it bounds the classical ones.
    assert margins.disk_phase_margin_deg[0] <= abs(margins.phase_margin_deg[0]) + 1e-9


def test_a_sampled_output_feedback_is_stable_fast_and_unstable_slow():
    plant = generalized_plant(CAR, EHA, "absorber")
    controller = lqg(plant, DEFAULT_WEIGHTS, SENSORS)
    continuous = closed_loop(controller, CAR, EHA).poles()
    T = 1 / 5000.0
    for method in ("zoh", "tustin"):
        fast = sampled_loop(controller, CAR, EHA, 5000.0, method=method)
        # At 5 kHz the loop's poles map to exp(p T), to first order in T.
        assert fast.stable
        assert fast.spectral_radius == pytest.approx(
            np.max(np.abs(np.exp(continuous * T))), abs=2e-4
        )
        assert fast.method == method
    # The same loop by python-control: the car held between samples and the
    # controller discretised, joined in discrete time.
    model, M, D = readings(controller, CAR, EHA)
    G = ct.sample_system(ct.ss(model.A, model.commands.B, M, D), 1 / 50.0, "zoh")
    K = ct.sample_system(ct.ss(*controller.realization()), 1 / 50.0, "tustin")
    reference = ct.feedback(G, K, sign=1).poles()
    slow = sampled_loop(controller, CAR, EHA, 50.0, method="tustin")
    assert slow.spectral_radius == pytest.approx(np.max(np.abs(reference)), rel=1e-8)


def test_bad_output_feedback_designs_are_refused_by_name():
    plant = generalized_plant(CAR, EHA, "absorber")
    with pytest.raises(InputError, match="sensor = 'pitch_rate' is not allowed"):
        lqg(plant, DEFAULT_WEIGHTS, ("pitch_rate",))
    with pytest.raises(InputError, match="name each sensor once"):
        lqg(plant, DEFAULT_WEIGHTS, ("body_acceleration", "body_acceleration"))
    with pytest.raises(
        InputError, match=r"sensor noise body_acceleration = -1.0 m/s\^2/sqrt\(Hz\)"
    ):
        lqg(plant, DEFAULT_WEIGHTS, SENSORS, {"body_acceleration": -1.0})
    with pytest.raises(InputError, match="noise of machine_speed is given"):
        lqg(plant, DEFAULT_WEIGHTS, SENSORS, {"machine_speed": 1e-4})
    with pytest.raises(InputError, match=r"road_intensity = 0\.0"):
        h2(plant, DEFAULT_WEIGHTS, SENSORS, road_intensity=0.0)
    # An undamped car (no passive damper, no tyre damping) and a sensor that
    # reads nothing: the filter cannot see the modes nothing damps.
    bare = dataclasses.replace(CAR, c_s=0.0, c_tyre=0.0)
    ideal = generalized_plant(bare, EHA, "ideal")
    n, k, m = len(ideal.states), 1, 1
    blind = dataclasses.replace(ideal, sensors={"dead": (np.zeros(n), np.zeros(k), np.zeros(m))})
    with pytest.raises(
        InputError, match=r"sensors dead are not allowed: they do not see the mode at 11\.8 Hz"
    ):
        lqg(blind, DEFAULT_WEIGHTS, ("dead",))
    # An LQG design on the ideal model does not read the machine's speed.
    controller = lqg(generalized_plant(CAR, EHA, "absorber"), DEFAULT_WEIGHTS, ("machine_speed",))
    with pytest.raises(InputError, match="reads machine_speed, which the car"):
        closed_loop(controller, CAR, "ideal")


def test_an_ideal_actuator_lqg_can_destabilise_the_car_through_the_absorber():
    # Designed for a force source, read from body acceleration and
    # deflection: on the EHA its loop has an unstable mode well above the
    # wheel hop, the absorber's; the same design on the absorber model is stable.
    ideal = h2(generalized_plant(CAR, EHA, "ideal"), DEFAULT_WEIGHTS, SENSORS)
    aware = h2(generalized_plant(CAR, EHA, "absorber"), DEFAULT_WEIGHTS, SENSORS)
    on_device = closed_loop(ideal, CAR, EHA)
    assert closed_loop(ideal, CAR, "ideal").stable()
    assert not on_device.stable()
    modes = on_device.unstable_modes()
    assert modes and all(mode["frequency_hz"] > 20.0 for mode in modes)
    assert closed_loop(aware, CAR, EHA).stable()


def _comfort_weights():
    weights = dict(DEFAULT_WEIGHTS)
    weights["weighted_body_acceleration"] = weights.pop("body_acceleration")
    return weights


def _cost(weights, metrics):
    # J = sum of weight x mean square, from the ride metrics' own route
    # (their Wk filter, their Lyapunov solve), under the road's intensity.
    return (
        weights["weighted_body_acceleration"] * metrics.weighted_body_acceleration_rms**2
        + weights["suspension_deflection"] * metrics.suspension_deflection_rms**2
        + weights["tyre_deflection"] * metrics.tyre_deflection_rms**2
        + weights["actuator_force"] * metrics.actuator_force_rms**2
    )


@pytest.mark.parametrize(("design_model", "element"), [("absorber", EHA), ("ideal", "ideal")])
def test_an_lqr_on_the_comfort_weighted_acceleration_is_optimal_for_its_own_cost(
    design_model, element
):
    weights = _comfort_weights()
    plant = generalized_plant(CAR, EHA, design_model, comfort=True)
    assert plant.states[-1].startswith("Wk_filter_")
    controller = lqr(plant, weights)
    # The filter runs in the controller, from the accelerometer.
    assert controller.sensors[-1] == "body_acceleration"
    assert controller.controller_states == plant.states[-len(controller.controller_states) :]
    loop = closed_loop(controller, CAR, element)
    assert_allclose(
        np.sort_complex(loop.poles()), np.sort_complex(controller.closed_loop_poles), rtol=1e-8
    )
    J = _cost(weights, ride_metrics(loop, "C", 20.0))
    assert W * controller.cost == pytest.approx(J, rel=1e-7)
    # The plain-acceleration design, judged by the comfort-weighted cost,
    # does worse: the LQR is the optimum of its own cost.
    plain = lqr(generalized_plant(CAR, EHA, design_model), DEFAULT_WEIGHTS)
    assert _cost(weights, ride_metrics(closed_loop(plain, CAR, element), "C", 20.0)) > J * 1.001
    with pytest.raises(InputError, match="build the plant with comfort=True"):
        lqr(generalized_plant(CAR, EHA, design_model), weights)


def test_designs_compared_by_output_feedback_are_each_designs_own_loop():
    from emdamper.control import compare_designs

    result = compare_designs(CAR, EHA, ("ideal", "absorber"), synthesis="h2")
    for model, element in (("ideal", "ideal"), ("absorber", EHA)):
        controller = h2(generalized_plant(CAR, EHA, model), DEFAULT_WEIGHTS, SENSORS)
        assert result.rows[model]["stable_on_design_model"] == controller.stable
        loop = closed_loop(controller, CAR, EHA)
        assert result.rows[model]["stable_on_device"] == bool(loop.stable())
        if model == "ideal":  # its own car keeps the promise
            promised = ride_metrics(closed_loop(controller, CAR, element), "C", 20.0)
            assert result.rows[model]["promised_weighted_body_acceleration_rms"] == pytest.approx(
                promised.weighted_body_acceleration_rms, rel=1e-12
            )
    assert [m["frequency_hz"] for m in result.unstable_modes["ideal"]] == pytest.approx(
        [
            m["frequency_hz"]
            for m in closed_loop(
                h2(generalized_plant(CAR, EHA, "ideal"), DEFAULT_WEIGHTS, SENSORS), CAR, EHA
            ).unstable_modes()
        ]
    )
    with pytest.raises(InputError, match="synthesis = 'mpc' is not allowed"):
        compare_designs(CAR, EHA, synthesis="mpc")


MACHINE = Machine(k_t=0.5, k_e=0.5, R=0.8, L=2e-3, tau_m=0.01, bandwidth_hz=50.0)


def test_a_driven_absorber_is_commanded_through_its_current_loop_and_pays_copper():
    # The current loop's state joins the plant; its command reaches the
    # machine force through the loop's pole, 2 pi 50 rad/s; the copper loss
    # is R i^2 with i = F_a / k_f, from the loop's own covariance.
    driven = Driven(EHA, MACHINE)
    plant = generalized_plant(CAR, driven, "absorber")
    i = plant.states.index("absorber_F_a")
    omega = 2 * math.pi * 50.0
    assert plant.B_u[i, 0] == pytest.approx(omega, rel=1e-12)
    assert plant.A[i, i] == pytest.approx(-omega, rel=1e-12)
    assert not np.delete(plant.B_u[:, 0], i).any()
    controller = lqg(plant, DEFAULT_WEIGHTS, ("body_acceleration", "machine_speed"))
    loop = closed_loop(controller, CAR, driven)
    metrics = ride_metrics(loop, "C", 20.0)
    X = linalg.solve_continuous_lyapunov(loop.A, -W * loop.B @ loop.B.T)
    k_f = MACHINE.force_constant
    copper = MACHINE.R * X[i, i] / k_f**2
    assert metrics.mean_power_copper == pytest.approx(copper, rel=1e-8)
    # The supply gives the copper loss and what the machine puts into the
    # motion: load = -(copper + mechanical) on the mean.
    assert metrics.mean_power_load == pytest.approx(
        -(metrics.mean_power_copper - metrics.mean_power_machine), rel=1e-8
    )
    # A design without the current loop feeds back no F_a: it runs on the
    # driven absorber, and the one with the loop needs it.
    plain = lqr(generalized_plant(CAR, EHA, "absorber"), DEFAULT_WEIGHTS)
    assert closed_loop(plain, CAR, driven).stable()
    with pytest.raises(InputError, match="feeds back state 'absorber_F_a'"):
        closed_loop(lqr(plant, DEFAULT_WEIGHTS), CAR, EHA)
    with pytest.raises(InputError, match="machine must be a Machine"):
        Driven(EHA, "motor")


def test_the_plant_with_sensors_converts_to_python_control_with_a_noise_input_each():
    plant = generalized_plant(CAR, EHA, "ideal")
    system = plant.to_control(SENSORS)
    assert system.input_labels == ["road_speed", *(f"noise_{s}" for s in SENSORS), "command"]
    assert system.output_labels == [*plant.outputs, *(f"measured_{s}" for s in SENSORS)]
    C_y, D_yw, D_yu = plant.measured(SENSORS)
    k = len(plant.outputs)
    assert_allclose(system.C[k:], C_y, rtol=0, atol=0)
    assert_allclose(system.D[k:, 0:1], D_yw, rtol=0, atol=0)
    assert_allclose(system.D[k:, 1:3], np.eye(2), rtol=0, atol=0)  # the noise adds
    assert_allclose(system.D[k:, 3:], D_yu, rtol=0, atol=0)
    assert system.D[k, 3] == pytest.approx(1 / CAR.m_s)  # the ideal force on the body
    assert not system.D[:k, 1:3].any()  # no performance output reads the noise
    plain = plant.to_control()
    assert plain.input_labels == ["road_speed", "command"]
