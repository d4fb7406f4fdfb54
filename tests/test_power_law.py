"""The exact route of a road with waviness w != 2 (emdamper.vehicle.power_law, band.modal_moments).

Oracles: scipy's adaptive quadrature of each output's |H(f)|^2 G(f) over the
band, with the resonances given as break points (independent of the modes);
the Lyapunov route at w = 2 over a band wide enough to hold all of the
variance; closed forms of the band integrals.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import quad

from emdamper import InputError, Parameters
from emdamper.machine import Machine
from emdamper.vehicle import (
    Law,
    QuarterCar,
    build_half_ride,
    build_ride,
    half_car,
    ride_metrics,
)
from emdamper.vehicle.comfort import weighting
from emdamper.vehicle.power_law import band_integrals, nodes, output_variance
from emdamper.vehicle.road import velocity_psd

CAR = QuarterCar(m_s=300.0, m_u=60.0, k_s=16e3, k_t=190e3, c_s=300.0, c_tyre=150.0)
SPEED = 20.0
BAND = (0.011 * SPEED, 2.83 * SPEED)


def by_quadrature(model, C, D, w, weight=None):
    """``int |C x(f) + D|^2 |weight(f)|^2 G_v(f) df`` over the band, adaptively."""
    n = model.A.shape[-1]

    def integrand(f):
        x = np.linalg.solve(2j * math.pi * f * np.eye(n) - model.A, model.B[:, 0])
        y = C @ x + D[0]
        if weight is not None:
            y = y * weighting(weight)(f)
        return abs(y) ** 2 * velocity_psd(f, SPEED, "C", w)

    poles = np.abs(np.linalg.eigvals(model.A)) / (2 * math.pi)
    points = [p for p in poles if BAND[0] < p < BAND[1]]
    value, _ = quad(integrand, *BAND, points=points, limit=1000, epsabs=0.0, epsrel=1e-13)
    return value


DESIGNS = [
    ("soft compliance", Parameters(m_eq=5.0, c_eq=300.0, c_1=math.inf, c_m=50.0, k_m=2e5), None),
    ("leaky, heavy", Parameters(m_eq=20.0, c_eq=200.0, c_1=3e4, c_m=80.0, k_m=5e5), None),
    ("stiff, 15 kHz", Parameters(m_eq=0.5, c_eq=300.0, c_1=math.inf, c_m=50.0, k_m=1e11), None),
    (
        "current loop",
        Parameters(m_eq=2.0, c_eq=300.0, c_1=math.inf, c_m=50.0, k_m=1e7),
        Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.5 / 60, current_limit=3.0),
    ),
]


@pytest.mark.parametrize("w", [1.5, 2.5, 3.0, 3.5])
@pytest.mark.parametrize(("label", "device", "machine"), DESIGNS, ids=[d[0] for d in DESIGNS])
def test_every_rms_matches_adaptive_quadrature(w, label, device, machine):
    mode = "current" if machine else "ideal"
    model = build_ride(CAR, device, Law("skyhook", 1500.0), machine, mode)
    metrics = ride_metrics(model, "C", SPEED, w=w)
    assert metrics.method == "modal"
    for name, field in [
        ("body_acceleration", "body_acceleration_rms"),
        ("suspension_deflection", "suspension_deflection_rms"),
        ("dynamic_tyre_load", "dynamic_tyre_load_rms"),
        ("absorber_force", "absorber_force_rms"),
    ]:
        C, D = model.outputs[name]
        expected = math.sqrt(by_quadrature(model, C, D, w))
        assert_allclose(getattr(metrics, field), expected, rtol=1e-10, err_msg=name)
    C, D = model.outputs["body_acceleration"]
    for weight, field in [
        ("Wk", "weighted_body_acceleration_rms"),
        ("Wd", "weighted_body_acceleration_rms_wd"),
    ]:
        expected = math.sqrt(by_quadrature(model, C, D, w, weight))
        assert_allclose(getattr(metrics, field), expected, rtol=1e-10, err_msg=weight)


@pytest.mark.parametrize("c_tyre", [0.0, 150.0])
@pytest.mark.parametrize("w", [1.5, 2.5, 3.0])
def test_the_road_s_power_matches_quadrature_and_closes_the_balance(w, c_tyre):
    # The road's power int Re(F_tyre(f)) G df against quadrature (with a
    # tyre damper, the tyre force has a direct path from the road speed), and
    # the balance: on the band the stored energy's mean rate is zero as well
    # (each frequency's cycle stores nothing on average), so the road puts in
    # what the car dissipates and the machine takes (without a tyre damper,
    # whose loss is not a form of the states).
    car = QuarterCar(m_s=300.0, m_u=60.0, k_s=16e3, k_t=190e3, c_s=300.0, c_tyre=c_tyre)
    machine = Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.5 / 60, current_limit=3.0)
    device = Parameters(m_eq=2.0, c_eq=300.0, c_1=2e4, c_m=50.0, k_m=1e6)
    model = build_ride(car, device, Law("viscous", 800.0), machine, "current")
    metrics = ride_metrics(model, "C", SPEED, w=w)
    n = model.A.shape[-1]
    C, D = model.outputs["dynamic_tyre_load"]
    assert (D[0] != 0) == (c_tyre > 0)

    def integrand(f):
        x = np.linalg.solve(2j * math.pi * f * np.eye(n) - model.A, model.B[:, 0])
        return (C @ x + D[0]).real * velocity_psd(f, SPEED, "C", w)

    poles = np.abs(np.linalg.eigvals(model.A)) / (2 * math.pi)
    points = [p for p in poles if BAND[0] < p < BAND[1]]
    road = quad(integrand, *BAND, points=points, limit=1000, epsabs=0.0, epsrel=1e-13)[0]
    assert_allclose(metrics.mean_power_road, road, rtol=1e-10)
    if c_tyre == 0.0:
        taken = metrics.mean_power_dissipated + metrics.mean_power_machine
        assert_allclose(metrics.mean_power_road, taken, rtol=1e-9)


def test_at_w_2_over_a_wide_band_it_is_the_lyapunov_route():
    # w = 2 by the modal route over 1e-7 .. 1e5 cycles/m holds all but a
    # negligible part of each variance: it matches the Lyapunov route, which
    # covers every frequency (an independent method: no modes, no band).
    model = build_ride(CAR, DESIGNS[0][1], Law("skyhook", 1500.0))
    exact = ride_metrics(model, "C", SPEED)
    modal = ride_metrics(model, "C", SPEED, method="modal", n_band=(1e-7, 1e5))
    for key in (
        "body_acceleration_rms",
        "weighted_body_acceleration_rms",
        "weighted_body_acceleration_rms_wd",
        "suspension_deflection_rms",
        "absorber_force_rms",
        "mean_power_dissipated",
    ):
        assert_allclose(getattr(modal, key), getattr(exact, key), rtol=1e-6, err_msg=key)


def test_a_batch_marks_its_unstable_designs_and_matches_each_design():
    rng = np.random.default_rng(4)
    devices = Parameters(
        m_eq=10 ** rng.uniform(-1, 1.5, 40), c_eq=300.0, c_1=math.inf, c_m=50.0, k_m=2e5
    )
    model = build_ride(CAR, devices, Law("viscous", 1000.0))
    batch = ride_metrics(model, "C", SPEED, w=2.5)
    assert_allclose(batch.stable, model.stable())
    assert 0 < batch.stable.sum() < 40  # heavy inertances with this law go unstable
    assert np.all(np.isnan(batch.body_acceleration_rms[~batch.stable]))
    assert np.all(np.isnan(batch.weighted_body_acceleration_rms[~batch.stable]))
    for i in np.flatnonzero(batch.stable)[:5]:
        single = ride_metrics(model[int(i)], "C", SPEED, w=2.5, method="spectral")
        # The spectral grid's own error is about 1e-6 here.
        assert_allclose(batch.body_acceleration_rms[i], single.body_acceleration_rms, rtol=1e-5)
        # Against the same exact route on the design alone: every metric, the
        # damped tyre's load (an output with a direct term) and the road's power.
        alone = ride_metrics(model[int(i)], "C", SPEED, w=2.5).as_dict()
        for name, value in batch.as_dict().items():
            if isinstance(alone[name], float):
                assert_allclose(value[i], alone[name], rtol=1e-9, err_msg=name)


def integral_by_quadrature(function, pole):
    """``int function(f) df`` over the band, split at the pole's frequency."""
    at = abs(pole) / (2 * math.pi)
    points = [at] if BAND[0] < at < BAND[1] else None
    options = {"points": points, "limit": 1000, "epsabs": 0.0, "epsrel": 1e-13}
    real = quad(lambda f: function(f).real, *BAND, **options)[0]
    imag = quad(lambda f: function(f).imag, *BAND, **options)[0]
    return real + 1j * imag


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
@pytest.mark.parametrize("beta", [-1.5, -1.0, -0.5, 0.5])
def test_band_integrals_match_quadrature(beta):
    # A light complex pair inside the band, a real pole far above it, one
    # below it; the quadrature's own error is about 1e-13.
    poles = np.array([-0.3 + 40.0j, -0.3 - 40.0j, -2e5 + 0j, -1.0 + 0j])
    L, T = band_integrals(poles, beta, BAND)
    for p, value in zip(poles, L, strict=True):
        expected = integral_by_quadrature(lambda f, p=p: f**beta / (2j * math.pi * f - p), p)
        assert_allclose(value, expected, rtol=1e-11)
    assert_allclose(T, quad(lambda f: f**beta, *BAND, epsrel=1e-14)[0], rtol=1e-13)


def test_the_node_count_is_converged():
    # Twice the nodes change nothing: the truncation error is below rounding.
    from emdamper.vehicle import power_law

    poles = np.array([-0.05 + 7.0j, -30.0 + 2e3j, -1e6 + 0j])
    L, _ = band_integrals(poles, -0.5, (0.01, 1e4))
    original = power_law.nodes
    try:
        power_law.nodes = lambda band: 2 * original(band)
        doubled, _ = band_integrals(poles, -0.5, (0.01, 1e4))
    finally:
        power_law.nodes = original
    assert_allclose(L, doubled, rtol=1e-13)
    assert nodes((0.01, 1e4)) > nodes((0.22, 56.6))  # a wider band takes more


def test_the_modal_route_takes_one_road_input():
    device = DESIGNS[0][1]
    model = build_half_ride(half_car("passenger-half"), device, device, Law("skyhook", 1500.0))
    with pytest.raises(InputError, match="modal route takes a quarter car"):
        ride_metrics(model, "C", SPEED, w=2.5, method="modal")
    assert ride_metrics(model, "C", SPEED, w=2.5).method == "spectral"


def test_an_output_with_a_direct_gain_has_the_variance_of_quadrature():
    # y = d u + sum_p rho_p / (j w - p): the direct term and its cross term
    # with the modes (no vehicle output reaches the modal route with d != 0,
    # so only this test checks them). Two designs in one batch.
    beta, band = 0.5, (0.1, 10.0)
    poles = np.array(
        [[-3.0 + 20.0j, -3.0 - 20.0j, -50.0 + 0j], [-1.0 + 5.0j, -1.0 - 5.0j, -7.0 + 0j]]
    )
    rho = np.array([[2.0 + 1.0j, 2.0 - 1.0j, 30.0 + 0j], [0.5 - 2.0j, 0.5 + 2.0j, -4.0 + 0j]])
    d = np.array([0.7, -1.3])
    L, T = band_integrals(poles, beta, band)
    ours = output_variance(rho, poles, L, d, T)
    for k in range(2):

        def integrand(f, k=k):
            y = d[k] + np.sum(rho[k] / (2j * math.pi * f - poles[k]))
            return abs(y) ** 2 * f**beta

        expected = quad(integrand, *band, limit=400, epsabs=0, epsrel=1e-12)[0]
        assert_allclose(ours[k], expected, rtol=1e-10)


def test_the_modal_route_itself_marks_unstable_designs_nan_and_one_design_with_a_bool():
    from emdamper.vehicle.band import modal_moments

    rng = np.random.default_rng(4)
    devices = Parameters(
        m_eq=10 ** rng.uniform(-1, 1.5, 12), c_eq=300.0, c_1=math.inf, c_m=50.0, k_m=2e5
    )
    model = build_ride(CAR, devices, Law("viscous", 1000.0))
    gain = float(velocity_psd(1.0, SPEED, "C", 2.5))
    rms, _, stable = modal_moments(model, gain, -0.5, BAND)
    assert 0 < stable.sum() < 12
    for name in ("Wk", "Wd", "body_acceleration"):
        values = np.asarray(rms[name])
        assert values.dtype == float, name
        assert np.all(np.isnan(values[~stable])) and np.all(np.isfinite(values[stable])), name
    one = int(np.flatnonzero(stable)[0])
    _, _, single = modal_moments(model[one], gain, -0.5, BAND)
    assert single is True


@pytest.mark.parametrize("shared", [True, False])
def test_the_designs_the_compiled_eigensolver_leaves_go_to_lapack_with_the_same_numbers(
    monkeypatch, shared
):
    # The compiled kernel reports each design it solved; one it did not (a
    # QR that does not converge) is taken by LAPACK. Pretending it solved
    # none sends every design there: the metrics must not change, with the
    # road's column shared by the designs or one per design.
    import emdamper.vehicle._kernels as kernels

    devices = Parameters(
        m_eq=np.array([2.0, 8.0, 20.0]), c_eq=300.0, c_1=math.inf, c_m=50.0, k_m=2e5
    )
    vehicles = (
        CAR
        if shared
        else QuarterCar(m_s=300.0, m_u=[40.0, 50.0, 60.0], k_s=16e3, k_t=190e3, c_tyre=30.0)
    )
    model = build_ride(vehicles, devices, Law("skyhook", 1500.0))
    if not shared:
        assert model.B.ndim > 2  # the tyre damper over each wheel's mass: a column per design
    expected = ride_metrics(model, "C", SPEED, w=2.5)
    original = kernels.modes

    def unsolved(A, b, chunks, poles, V, coefficients, found):
        original(A, b, chunks, poles, V, coefficients, found)
        found[:] = False

    monkeypatch.setattr(kernels, "modes", unsolved)
    got = ride_metrics(model, "C", SPEED, w=2.5)
    for name in (
        "body_acceleration_rms",
        "weighted_body_acceleration_rms",
        "dynamic_tyre_load_rms",
    ):
        assert_allclose(getattr(got, name), getattr(expected, name), rtol=1e-9, err_msg=name)
