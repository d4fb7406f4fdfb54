"""Controller synthesis: the generalized plant, LQR and the closed loop on a real car.

References: a quarter car written out here from Newton's law (not from the
builders), SciPy's Riccati solver and python-control's ``lqr`` on it, the
closed loop's Lyapunov equation for the stationary cost.
"""

import math

import control as ct
import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import linalg

from emdamper import EHA, ROT, InputError
from emdamper.control import closed_loop, generalized_plant, lqr, stability_margins
from emdamper.vehicle import QuarterCar, half_car, quarter_car, ride_metrics

Q_CAR = QuarterCar(m_s=320.0, m_u=45.0, k_s=18e3, k_t=190e3, c_s=900.0, c_tyre=60.0)
WEIGHTS = {
    "body_acceleration": 1.0,
    "suspension_deflection": 1e4,
    "tyre_deflection": 1e5,
    "actuator_force": 1e-6,
}


def hand_quarter_car(q: QuarterCar):
    """x = [z_s - z_u, v_s, z_u - z_r, v_u], road speed w, force u up on the body."""
    m_s, m_u, k_s, k_t, c_s, c_t = q.m_s, q.m_u, q.k_s, q.k_t, q.c_s, q.c_tyre
    A = np.array(
        [
            [0.0, 1.0, 0.0, -1.0],
            [-k_s / m_s, -c_s / m_s, 0.0, c_s / m_s],
            [0.0, 0.0, 0.0, 1.0],
            [k_s / m_u, c_s / m_u, -k_t / m_u, -(c_s + c_t) / m_u],
        ]
    )
    B_w = np.array([[0.0], [0.0], [-1.0], [c_t / m_u]])
    B_u = np.array([[0.0], [1.0 / m_s], [0.0], [-1.0 / m_u]])
    # Weighted outputs: a_s (row 1 of the equations), z_s - z_u, z_u - z_r.
    C = np.vstack([A[1], np.eye(4)[0], np.eye(4)[2]])
    D = np.vstack([B_u[1], [0.0], [0.0]])
    return A, B_w, B_u, C, D


def test_lqr_on_an_ideal_actuator_is_the_riccati_gain_of_the_hand_written_car():
    A, B_w, B_u, C, D = hand_quarter_car(Q_CAR)
    W = np.diag([1.0, 1e4, 1e5])
    Q, N, R = C.T @ W @ C, C.T @ W @ D, D.T @ W @ D + 1e-6
    P = linalg.solve_continuous_are(A, B_u, Q, R, s=N)
    K = np.linalg.solve(R, B_u.T @ P + N.T)
    plant = generalized_plant(Q_CAR, ROT, "ideal")
    assert_allclose(plant.A, A, rtol=1e-14, atol=1e-12)
    assert_allclose(plant.B_w, B_w, rtol=1e-14)
    assert_allclose(plant.B_u, B_u, rtol=1e-14)
    controller = lqr(plant, WEIGHTS)
    assert_allclose(controller.gain, K, rtol=1e-9)
    # python-control's lqr on the same problem, an independent route.
    K_ct, _, poles = ct.lqr(A, B_u, Q, R, N)
    assert_allclose(controller.gain, K_ct, rtol=1e-8)
    # (the same poles: the same characteristic polynomial)
    assert_allclose(np.poly(controller.closed_loop_poles).real, np.poly(poles).real, rtol=1e-8)
    assert controller.stable
    assert_allclose(controller.cost, np.trace(B_w.T @ P @ B_w), rtol=1e-12)


@pytest.mark.parametrize("design_model", ["absorber", "ideal", "first-order:8"])
def test_the_stationary_cost_is_the_closed_loops_lyapunov_value(design_model):
    plant = generalized_plant(Q_CAR, EHA, design_model)
    controller = lqr(plant, WEIGHTS)
    K = controller.gain
    A_cl = plant.A - plant.B_u @ K
    X = linalg.solve_continuous_lyapunov(A_cl, -plant.B_w @ plant.B_w.T)
    J = 1e-6 * np.trace(K @ X @ K.T)
    for name, weight in (
        ("body_acceleration", 1.0),
        ("suspension_deflection", 1e4),
        ("tyre_deflection", 1e5),
    ):
        C, _, D_u = plant.output(name)
        row = C - D_u @ K
        J += weight * row @ X @ row
    assert_allclose(controller.cost, J, rtol=1e-8)


def test_a_design_runs_on_its_own_element_as_its_design_loop():
    # closed_loop folds u = -K x into the builder as feedback laws: on the
    # element it was designed for, the loop is A - B_u K.
    for element, model in ((EHA, "absorber"), ("ideal", "ideal")):
        plant = generalized_plant(Q_CAR, EHA, model)
        controller = lqr(plant, WEIGHTS)
        loop = closed_loop(controller, Q_CAR, element)
        assert_allclose(loop.A, plant.A - plant.B_u @ controller.gain, rtol=1e-12, atol=1e-9)
        assert loop.stable()


def test_a_lag_design_reads_its_lag_force_from_the_force_on_the_suspension():
    # On an ideal actuator the lag's force is the command itself: u = -(K_x x
    # + k_F u) closes an algebraic loop, u = -K_x x / (1 + k_F).
    plant = generalized_plant(Q_CAR, EHA, "first-order:8")
    assert plant.states[-1] == "absorber_force"
    controller = lqr(plant, WEIGHTS)
    K_x, k_F = controller.gain[0, :4], controller.gain[0, 4]
    ideal = generalized_plant(Q_CAR, EHA, "ideal")
    loop = closed_loop(controller, Q_CAR, "ideal")
    expected = ideal.A - ideal.B_u @ (K_x / (1.0 + k_F))[None, :]
    assert_allclose(loop.A, expected, rtol=1e-12, atol=1e-9)
    # On the absorber it reads F = C_F x of the device's states.
    on_device = closed_loop(controller, Q_CAR, EHA)
    device = generalized_plant(Q_CAR, EHA, "absorber")
    C_F = device.output("absorber_force")[0]
    M = np.vstack([np.eye(6)[:4], C_F])
    assert_allclose(on_device.A, device.A - device.B_u @ controller.gain @ M, rtol=1e-12, atol=1e-9)


def test_the_first_order_lag_is_the_ideal_force_behind_its_pole():
    # Its transfer function from the command to the body acceleration is
    # the ideal one times omega_c / (s + omega_c).
    ideal = generalized_plant(Q_CAR, EHA, "ideal").to_control()
    lagged = generalized_plant(Q_CAR, EHA, "first-order:8").to_control()
    omega_c = 2 * math.pi * 8.0
    for f in (0.3, 1.2, 8.0, 40.0):
        s = 2j * math.pi * f
        want = ideal(s)[0, 1] * omega_c / (s + omega_c)
        assert_allclose(lagged(s)[0, 1], want, rtol=1e-10)


def test_a_half_car_takes_a_command_per_axle_and_its_design_runs_on_the_devices():
    car = half_car("passenger-half")
    plant = generalized_plant(car, ROT, "absorber", rear=EHA)
    assert plant.commands == ("command", "command_rear")
    assert plant.disturbances == ("road_speed", "road_speed_rear")
    controller = lqr(plant, {**WEIGHTS, "pitch_acceleration": 1.0})
    assert controller.gain.shape == (2, plant.A.shape[0])
    loop = closed_loop(controller, car, ROT, EHA)
    assert_allclose(loop.A, plant.A - plant.B_u @ controller.gain, rtol=1e-12, atol=1e-9)
    metrics = ride_metrics(loop, "C", speed=20.0)
    assert metrics.stable and math.isfinite(metrics.body_acceleration_rms)


def test_the_absorber_aware_design_rides_better_on_the_device_than_the_ideal_one():
    # Each design minimises its own model's cost: on the device, the one
    # designed through the device's dynamics does at least as well on the
    # weighted cost the road makes (the ride metrics' exact route).
    car = quarter_car("passenger")
    aware = closed_loop(lqr(generalized_plant(car, EHA, "absorber"), WEIGHTS), car, EHA)
    naive = closed_loop(lqr(generalized_plant(car, EHA, "ideal"), WEIGHTS), car, EHA)

    def cost(model):
        m = ride_metrics(model, "C", speed=20.0)
        return (
            m.body_acceleration_rms**2
            + 1e4 * m.suspension_deflection_rms**2
            + 1e5 * m.tyre_deflection_rms**2
            + 1e-6 * m.actuator_force_rms**2
        )

    assert cost(aware) <= cost(naive)


def test_the_plant_converts_to_python_control_with_its_names():
    plant = generalized_plant(Q_CAR, ROT, "absorber")
    system = plant.to_control()
    assert system.input_labels == ["road_speed", "command"]
    assert system.state_labels == list(plant.states)
    assert "body_acceleration" in system.output_labels
    C, D_w, D_u = plant.output("body_acceleration")
    k = system.output_labels.index("body_acceleration")
    assert_allclose(system.C[k], C)
    assert_allclose(system.D[k], [*D_w, *D_u])


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda p: lqr(p, {"comfort": 1.0}), "weight 'comfort' is not allowed"),
        (lambda p: lqr(p, {"actuator_force": -1.0}), "weight actuator_force = -1.0"),
        (lambda p: lqr(p, {"body_acceleration": 1.0}), "R is singular"),
        (lambda p: lqr(p, {"actuator_force": math.inf}), "finite number >= 0"),
        (lambda p: generalized_plant(Q_CAR, ROT, "first"), "design_model = 'first'"),
        (lambda p: generalized_plant(Q_CAR, ROT, "first-order:-2"), "bandwidth = '-2' Hz"),
        (lambda p: generalized_plant(Q_CAR, ROT, "first-order"), "first-order:HZ"),
        (lambda p: generalized_plant(Q_CAR, "ideal"), "device must be Parameters"),
        (lambda p: p.output("pitch_acceleration"), "output = 'pitch_acceleration'"),
        (
            lambda p: closed_loop(lqr(p, WEIGHTS), Q_CAR, "ideal"),
            "feeds back state 'absorber_delta'",
        ),
        (lambda p: closed_loop(lqr(p, WEIGHTS), Q_CAR, None), "this car's elements take no"),
    ],
)
def test_bad_designs_are_refused_by_name(call, message):
    plant = generalized_plant(Q_CAR, ROT, "absorber")
    with pytest.raises(InputError, match=message.replace("(", r"\(").replace(")", r"\)")):
        call(plant)


def _python_control_margins(controller, car, element, rear=None):
    from emdamper.control.controller import readings

    model, M, D = readings(controller, car, element, rear)
    return model, M, D


@pytest.mark.parametrize(
    ("design_model", "element"),
    [
        ("absorber", EHA),
        ("ideal", EHA),
        ("ideal", "ideal"),
        ("first-order:3", EHA),
        ("first-order:0.5", "ideal"),
    ],
)
def test_margins_against_python_control(design_model, element):
    # python-control's stability_margins on the loop broken at the command,
    # L = K (M (sI - A)^-1 B + D), built here from the model's own matrices.
    car = quarter_car("passenger")
    controller = lqr(generalized_plant(car, EHA, design_model), WEIGHTS)
    margins = stability_margins(controller, car, element)
    model, M, D = _python_control_margins(controller, car, element)
    system = ct.ss(model.A, model.commands.B, controller.gain @ M, controller.gain @ D)
    gm, pm, _, wpc, wgc, _ = ct.stability_margins(system, returnall=True)
    gm, pm = np.atleast_1d(gm), np.atleast_1d(pm)
    if gm.size and np.any(np.abs(np.log(gm)) < 30):
        k = np.argmin(np.abs(np.log(gm)))
        assert_allclose(margins.gain_margin[0], gm[k], rtol=1e-6)
        assert_allclose(margins.phase_crossover_hz[0], wpc[k] / (2 * np.pi), rtol=1e-6)
    else:
        assert margins.gain_margin[0] == math.inf
    if pm.size:
        k = np.argmin(np.abs(pm))
        assert_allclose(margins.phase_margin_deg[0], pm[k], rtol=1e-6)
        assert_allclose(margins.gain_crossover_hz[0], wgc[k] / (2 * np.pi), rtol=1e-6)
    else:
        assert margins.phase_margin_deg[0] == math.inf
    # The loop gain at a frequency, against the state space itself.
    s = 2j * np.pi * 1.7
    assert_allclose(margins_ratio(controller, car, element, s), complex(system(s)), rtol=1e-10)


def margins_ratio(controller, car, element, s):
    from emdamper.control.margins import return_ratio

    return return_ratio(controller, car, element, s)[0, 0]


def test_lqr_keeps_its_guaranteed_margins_on_its_own_design_model():
    # Kalman's inequality: with no cross term (no weighted output reaches
    # the machine force directly) |1 + L(j w)| >= 1 for an LQR loop, hence
    # an infinite upward gain margin and at least 60 deg of phase.
    car = quarter_car("passenger")
    for weights in (
        WEIGHTS,
        {**WEIGHTS, "actuator_force": 1e-9},
        {**WEIGHTS, "tyre_deflection": 0.0},
    ):
        controller = lqr(generalized_plant(car, ROT, "absorber"), weights)
        margins = stability_margins(controller, car, ROT)
        assert margins.phase_margin_deg[0] >= 60.0
        assert margins.gain_margin[0] == math.inf or margins.gain_margin[0] <= 0.5


def test_the_margins_of_a_half_car_are_taken_loop_at_a_time():
    # Each channel broken with the other closed: the scalar loop it leaves,
    # written here as a state space (u_o = -y_o eliminated), through
    # python-control's stability_margins.
    car = half_car("passenger-half")
    controller = lqr(generalized_plant(car, EHA, "ideal"), {**WEIGHTS, "pitch_acceleration": 1.0})
    margins = stability_margins(controller, car, EHA)
    assert margins.commands == ("command", "command_rear")
    model, M, D = _python_control_margins(controller, car, EHA)
    A, B = model.A, model.commands.B
    C, DD = controller.gain @ M, controller.gain @ D
    for i in (0, 1):
        o = 1 - i
        # u_o = -(C_o x + D_oi u_i) / (1 + D_oo)
        scale = 1.0 / (1.0 + DD[o, o])
        A_i = A - scale * np.outer(B[:, o], C[o])
        B_i = B[:, i] - scale * B[:, o] * DD[o, i]
        C_i = C[i] - scale * DD[i, o] * C[o]
        D_i = DD[i, i] - scale * DD[i, o] * DD[o, i]
        loop = ct.ss(A_i, B_i[:, None], C_i[None, :], [[D_i]])
        gm, pm, _, _, wgc, _ = ct.stability_margins(loop, returnall=True)
        k = np.argmin(np.abs(pm))
        assert_allclose(margins.phase_margin_deg[i], pm[k], rtol=1e-6)
        assert_allclose(margins.gain_crossover_hz[i], wgc[k] / (2 * np.pi), rtol=1e-6)
        gm = np.atleast_1d(gm)
        near = gm[np.abs(np.log(gm)) < 30] if gm.size else gm
        if near.size:
            assert_allclose(
                margins.gain_margin[i], near[np.argmin(np.abs(np.log(near)))], rtol=1e-6
            )
        else:
            assert margins.gain_margin[i] == math.inf


def test_designs_compared_on_the_device_are_each_designs_own_loop():
    # Every row against the route it summarises, done here call by call.
    from emdamper.control import compare_designs
    from emdamper.vehicle import build_ride

    car = quarter_car("passenger")
    table = compare_designs(car, EHA, ("ideal", "absorber"), WEIGHTS, road="B", speed=25.0)
    assert list(table.rows) == ["uncommanded", "ideal", "absorber"]
    passive = ride_metrics(build_ride(car, EHA.parameters), "B", 25.0)
    assert table.rows["uncommanded"]["weighted_body_acceleration_rms"] == (
        passive.weighted_body_acceleration_rms
    )
    assert table.rows["uncommanded"]["actuator_force_rms"] == 0.0
    for model in ("ideal", "absorber"):
        controller = lqr(generalized_plant(car, EHA, model), WEIGHTS)
        direct = ride_metrics(closed_loop(controller, car, EHA), "B", 25.0)
        row = table.rows[model]
        for key in (
            "weighted_body_acceleration_rms",
            "suspension_deflection_rms",
            "mean_power_machine",
        ):
            assert_allclose(row[key], getattr(direct, key), rtol=1e-12)
        margins = stability_margins(controller, car, EHA)
        assert row["phase_margin_deg"] == margins.phase_margin_deg[0]
        assert row["stable_on_device"] is True and row["stable_on_design_model"] is True
    # The ideal design's promise is its ride on an ideal actuator; the
    # absorber design's is its ride on the device, which it delivers.
    ideal = lqr(generalized_plant(car, EHA, "ideal"), WEIGHTS)
    promise = ride_metrics(closed_loop(ideal, car, "ideal"), "B", 25.0)
    assert_allclose(
        table.rows["ideal"]["promised_weighted_body_acceleration_rms"],
        promise.weighted_body_acceleration_rms,
        rtol=1e-12,
    )
    absorber = table.rows["absorber"]
    assert (
        absorber["promised_weighted_body_acceleration_rms"]
        == absorber["weighted_body_acceleration_rms"]
    )
    assert "| design | stable_on_design_model |" in table.to_markdown()


def test_the_return_ratio_by_modes_and_by_solves_agree(monkeypatch):
    # The modal sum is the default; a loop whose modes are near-defective
    # takes a solve per frequency. Both routes, forced, on the same loops.
    from emdamper.control import margins as module

    car = quarter_car("passenger")
    s = 2j * np.pi * np.geomspace(0.05, 200.0, 40)
    for model, element in (("absorber", EHA), ("first-order:0.5", "ideal")):
        controller = lqr(generalized_plant(car, EHA, model), WEIGHTS)
        modal = module.return_ratio(controller, car, element, s)
        monkeypatch.setattr(module, "_MODAL_CONDITION", 0.0)
        solved = module.return_ratio(controller, car, element, s)
        monkeypatch.undo()
        assert_allclose(modal, solved, rtol=1e-9)
        assert modal.shape == (40, 1, 1)


def test_a_sampled_loop_is_the_car_held_between_samples():
    # Phi = exp(A T) and Gamma from Van Loan's block exponential, written
    # here; at a fast rate the loop's eigenvalues are exp(p T) of the
    # continuous loop's poles, at a slow one the loop goes unstable.
    from emdamper.control import sampled_loop
    from emdamper.control.controller import feedback

    car = quarter_car("passenger")
    controller = lqr(generalized_plant(car, EHA, "absorber"), WEIGHTS)
    model, F = feedback(controller, car, EHA)
    A, B = model.A, model.commands.B
    n, m = B.shape
    T = 1.0 / 400.0
    block = linalg.expm(np.block([[A, B], [np.zeros((m, n + m))]]) * T)
    loop = sampled_loop(controller, car, EHA, 400.0)
    assert_allclose(loop.Phi, linalg.expm(A * T), rtol=1e-9, atol=1e-12)
    assert_allclose(loop.Gamma, block[:n, n:], rtol=1e-9, atol=1e-15)
    assert_allclose(loop.gain, F)
    poles = closed_loop(controller, car, EHA).poles()
    fast = sampled_loop(controller, car, EHA, 1e4)
    continuous = np.log(fast.eigenvalues) * 1e4
    for p in poles:
        assert np.min(np.abs(continuous - p)) < 5e-3 * abs(p)
    assert fast.stable and loop.stable
    slow = sampled_loop(controller, car, EHA, 10.0)
    assert not slow.stable and slow.spectral_radius > 1.0
    for rate in (0.0, -5.0, math.inf, math.nan):
        with pytest.raises(InputError, match="sample_rate_hz"):
            sampled_loop(controller, car, EHA, rate)


def test_a_controlled_car_in_time_reproduces_its_stationary_metrics_and_obeys_limits():
    # The LQR through the EHA driven over a 400 s class C realisation on the
    # band 1e-4 to 5 cycles/m, against the spectral route on the same band.
    # Over 18 seeds (0-11, 100-105) the relative errors scatter with standard
    # deviations of 3e-4 to 1.4e-3 around biases of at most 1.5e-3 (the tyre
    # load's, from sampling); each bound is the bias plus four deviations.
    from emdamper.simulation import Limits
    from emdamper.vehicle import random_road, simulate_ride

    car = quarter_car("passenger")
    model = closed_loop(lqr(generalized_plant(car, EHA, "absorber"), WEIGHTS), car, EHA)
    band = (1e-4, 5.0)
    exact = ride_metrics(model, "C", 20.0, n_band=band, method="spectral")
    road = random_road("C", 20.0, 400.0, 1e-3, seed=11, n_band=band)
    rms = simulate_ride(model, road).rms(settle=5.0)
    for key, rtol in (
        ("body_acceleration", 3.1e-3),
        ("weighted_body_acceleration", 2.3e-3),
        ("suspension_deflection", 5.9e-3),
        ("dynamic_tyre_load", 3.4e-3),
        ("actuator_force", 2.4e-3),
    ):
        assert_allclose(rms[key], getattr(exact, key + "_rms"), rtol=rtol, err_msg=key)
    # The machine's force limit acts on the controller's command (the
    # nonlinear engine); a limit never reached changes nothing.
    short = random_road("C", 20.0, 60.0, 1e-3, seed=11, n_band=band)
    free = simulate_ride(model, short).rms(settle=5.0)
    loose = simulate_ride(model, short, limits=Limits(force=1e7)).rms(settle=5.0)
    for key in ("body_acceleration", "suspension_deflection", "actuator_force"):
        assert_allclose(loose[key], free[key], rtol=5e-4, err_msg=key)
    tight = simulate_ride(model, short, limits=Limits(force=150.0))
    assert np.max(np.abs(tight.signals["actuator_force"])) == pytest.approx(150.0, rel=1e-12)
    assert tight.rms(settle=5.0)["actuator_force"] < free["actuator_force"]


def test_a_weight_sweep_trades_comfort_for_force_point_by_point():
    # Every point is the design made alone; on the device it was designed
    # through (w = 2: the road speed is the LQR's white noise), raising the
    # acceleration's weight can only lower the acceleration it weights.
    from emdamper.control import weight_sweep

    car = quarter_car("passenger")
    q_acc = np.geomspace(0.1, 100.0, 6)[:, None]
    r = np.array([[1e-7, 1e-6]])
    sweep = weight_sweep(
        car, EHA, {**WEIGHTS, "body_acceleration": q_acc, "actuator_force": r}, road="C"
    )
    assert sweep.metrics["body_acceleration_rms"].shape == (6, 2) and sweep.stable.all()
    assert np.all(np.diff(sweep.metrics["body_acceleration_rms"], axis=0) < 0)
    one = {**WEIGHTS, "body_acceleration": float(q_acc[2, 0]), "actuator_force": 1e-6}
    alone = ride_metrics(
        closed_loop(lqr(generalized_plant(car, EHA, "absorber"), one), car, EHA), "C", 20.0
    )
    for key in ("weighted_body_acceleration_rms", "actuator_force_rms", "mean_power_machine"):
        assert sweep.metrics[key][2, 1] == getattr(alone, key)
    assert sweep.weights["actuator_force"][4, 0] == 1e-7
    with pytest.raises(InputError, match="do not broadcast"):
        weight_sweep(
            car, EHA, {**WEIGHTS, "body_acceleration": [1.0, 2.0], "actuator_force": [1e-6] * 3}
        )
    with pytest.raises(InputError, match="weight 'comfort'"):
        weight_sweep(car, EHA, {"comfort": [1.0]})


def test_the_sensors_are_what_a_car_and_its_absorber_measure():
    # Against the hand-written quarter car (a tyre damper, so that the road
    # reaches the wheel's acceleration directly) and the half car's geometry.
    A, B_w, B_u, _, _ = hand_quarter_car(Q_CAR)
    ideal = generalized_plant(Q_CAR, EHA, "ideal")
    C, D_w, D_u = ideal.sensor("relative_speed")
    assert_allclose(C, [0.0, 1.0, 0.0, -1.0], atol=0)
    assert not D_w.any()
    assert not D_u.any()
    C, D_w, D_u = ideal.sensor("wheel_acceleration")
    assert_allclose(C, A[3], rtol=1e-14)
    assert_allclose(D_w, B_w[3], rtol=1e-14)
    assert_allclose(D_u, B_u[3], rtol=1e-14)
    assert ideal.sensor("body_acceleration") is ideal.outputs["body_acceleration"]
    assert "machine_speed" not in ideal.sensors
    absorber = generalized_plant(Q_CAR, EHA, "absorber")
    C, _, _ = absorber.sensor("machine_speed")
    assert C[absorber.states.index("absorber_v_eq")] == 1.0 and C.sum() == 1.0
    car = half_car("passenger-half")
    half = generalized_plant(car, ROT, "absorber")
    C, _, _ = half.sensor("relative_speed_rear")
    expected = np.zeros(len(half.states))
    expected[half.states.index("heave_speed")] = 1.0
    expected[half.states.index("pitch_rate")] = -car.b
    expected[half.states.index("wheel_speed_rear")] = -1.0
    assert_allclose(C, expected, atol=1e-12)
    assert half.sensor("machine_speed_rear")[0][half.states.index("absorber_v_eq_rear")] == 1.0
    with pytest.raises(InputError, match="sensor = 'pitch_rate' is not allowed"):
        half.sensor("pitch_rate")
