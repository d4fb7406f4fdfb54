import cmath
import math

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy.optimize import minimize_scalar

import reference as ref
from emdamper import EHA, ROT, InputError, Parameters, evaluate, features
from strategies import log_uniform, parameters
from tolerances import ALGEBRAIC, NUMERIC


def dense_maximum(function, f_low=1e-4, f_high=1e6, points=20001):
    """Independent peak search: log grid, then a bounded scalar optimiser on log f."""
    f = np.logspace(math.log10(f_low), math.log10(f_high), points)
    values = function(f)
    i = int(np.argmax(values))
    if i in (0, points - 1):
        return math.nan, math.nan
    lo, hi = math.log10(f[i - 1]), math.log10(f[i + 1])
    best = minimize_scalar(
        lambda e: -function(np.array([10.0**e]))[0],
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-13},
    )
    return 10.0**best.x, -best.fun


def mp_peak(p, what):
    """High-precision stationary point of |H_a|, |H_v| or arg H_v (the paper's formulas, mpmath).

    Independent of emdamper: 40-digit arithmetic on the printed formulas and
    a bracketing root-finder on the numerical derivative.
    """
    m, c_eq, c_m, k = (mp.mpf(x) for x in (p.m_eq, p.c_eq, p.c_m, p.k_m))
    c_1 = None if math.isinf(p.c_1) else mp.mpf(p.c_1)

    def h_a(w):
        s = 1j * w
        if c_1 is None:
            return (k + s * c_m) / (m * s**2 + (c_eq + c_m) * s + k)
        return c_1 * (k + s * c_m) / (c_1 * (k + s * c_m) + (s * m + c_eq) * (k + s * (c_m + c_1)))

    functions = {
        "H_a": lambda w: abs(h_a(w)),
        "H_v": lambda w: abs(h_a(w) * (1j * w * m + c_eq)),
        "phase": lambda w: mp.arg(h_a(w) * (1j * w * m + c_eq)),
    }
    function = functions[what]

    def root(guess):
        # A bracketing solver on [guess (1 - 1e-6), guess (1 + 1e-6)]: the
        # derivative must change sign there, or our value is not the peak.
        derivative = lambda w: mp.diff(function, w)  # noqa: E731
        low, high = mp.mpf(guess) * (1 - mp.mpf("1e-6")), mp.mpf(guess) * (1 + mp.mpf("1e-6"))
        assert derivative(low) > 0 > derivative(high), f"{what}: no maximum near {guess}"
        return mp.findroot(derivative, (low, high), solver="anderson")

    return function, root


def magnitude(quantity, p):
    return lambda f: np.abs(quantity(ref.jw(f), *ref.values(p)))


def phase_of_force_per_speed(p):
    return lambda f: np.degrees(np.angle(ref.H_v(ref.jw(f), *ref.values(p)))) - 180.0


@pytest.mark.parametrize("device", [EHA, ROT], ids=["EHA", "ROT"])
def test_six_features_against_dense_search(device):
    p = device.parameters
    feat = features(p)
    f_a, peak_a = dense_maximum(magnitude(ref.H_a, p))
    f_v, peak_v = dense_maximum(magnitude(ref.H_v, p))
    f_p, peak_p = dense_maximum(phase_of_force_per_speed(p))
    # The optimiser locates a flat maximum to ~sqrt(eps): 1e-6 on frequency,
    # but the peak values agree to rounding.
    assert_allclose(feat.resonance_frequency_hz, f_a, rtol=1e-6)
    assert_allclose(feat.resonant_force_gain, peak_a, **NUMERIC)
    assert_allclose(feat.impedance_resonance_frequency_hz, f_v, rtol=1e-6)
    assert_allclose(feat.resonant_impedance_gain, peak_v, **NUMERIC)
    assert_allclose(feat.peak_phase_frequency_hz, f_p, rtol=1e-6)
    assert_allclose(feat.peak_phase_deg, peak_p, **NUMERIC)
    assert_allclose(feat.static_force_gain, abs(ref.H_a(0.0, *ref.values(p))), **ALGEBRAIC)
    assert_allclose(feat.static_impedance_gain, abs(ref.H_v(0.0, *ref.values(p))), **ALGEBRAIC)


@settings(max_examples=60)
@given(parameters(zero_damping=False))
def test_peaks_are_exact_stationary_points(p):
    """Relative accuracy 1e-9 of every peak location and value (issue 2, section 4)."""
    mp.mp.dps = 40
    feat = features(p)
    checks = [
        ("H_a", feat.resonance_frequency_hz, feat.resonant_force_gain),
        ("H_v", feat.impedance_resonance_frequency_hz, feat.resonant_impedance_gain),
        ("phase", feat.peak_phase_frequency_hz, feat.peak_phase_deg),
    ]
    # The phase peak's location is set by m_eq k_m - c_eq^2 (features.py): where
    # the two nearly cancel, the rounding of the inputs themselves moves it,
    # by a factor of the gap's reciprocal (hypothesis found k_m = 1e3 + 1e-12
    # with m_eq k_m = c_eq^2 = 1e4). No float route is 1e-9 accurate there.
    mk = p.m_eq * p.k_m
    ill_conditioned = abs(mk - p.c_eq**2) <= 1e-6 * max(mk, p.c_eq**2)
    for what, f_hz, value in checks:
        if math.isnan(f_hz) or (what == "phase" and ill_conditioned):
            continue
        function, root = mp_peak(p, what)
        omega = root(2 * math.pi * f_hz)
        assert abs(2 * math.pi * f_hz - omega) <= 1e-9 * omega, what
        exact = function(omega)
        exact = mp.degrees(exact) - 180 if what == "phase" else exact
        assert abs(value - exact) <= 1e-9 * abs(exact), what


@given(parameters(zero_damping=False))
def test_no_grid_point_exceeds_the_exact_peak(p):
    feat = features(p)
    f = np.logspace(-4, 6, 4001)
    grid = np.abs(ref.H_a(ref.jw(f), *ref.values(p)))
    if feat.has_force_resonance:
        assert grid.max() <= feat.resonant_force_gain * (1 + 1e-12)
    else:
        # No interior peak: |H_a| never rises above its DC value.
        assert grid.max() <= feat.static_force_gain * (1 + 1e-9)
        assert math.isnan(feat.resonance_frequency_hz)
        assert math.isnan(feat.resonant_force_gain)


def test_heavily_damped_device_reports_no_resonance():
    p = Parameters(m_eq=1.0, c_eq=5e4, c_1=math.inf, c_m=0.0, k_m=1e4)
    feat = features(p)
    assert feat.has_force_resonance is False
    assert math.isnan(feat.resonance_frequency_hz)
    assert feat.bandwidth_hz > 0


@given(parameters(zero_damping=False))
def test_bandwidth_is_the_minus_3_db_crossing(p):
    feat = features(p)
    value = np.abs(ref.H_a(ref.jw(feat.bandwidth_hz), *ref.values(p)))
    assert_allclose(value, feat.static_force_gain / math.sqrt(2.0), rtol=1e-8)
    above = np.abs(ref.H_a(ref.jw(feat.bandwidth_hz * np.logspace(0.001, 4, 200)), *ref.values(p)))
    assert np.all(above < feat.static_force_gain / math.sqrt(2.0))


def test_natural_frequency_damping_ratio_and_high_frequency_impedance():
    p = ROT.parameters
    feat = features(p)
    # Rigid ROT: D = m s^2 + (c_eq + c_m) s + k_m (the paper's rigid limit).
    assert_allclose(feat.natural_frequency_hz, math.sqrt(2e5 / 5.6) / (2 * math.pi), **ALGEBRAIC)
    assert_allclose(feat.damping_ratio, 300.0 / (2 * math.sqrt(2e5 * 5.6)), **ALGEBRAIC)
    assert feat.high_frequency_impedance == 50.0
    eha = features(EHA.parameters)
    assert_allclose(eha.high_frequency_impedance, 50.0 * 1.7e4 / (1.7e4 + 50.0), **ALGEBRAIC)
    assert_allclose(
        eha.high_frequency_impedance,
        abs(ref.H_v(ref.jw(1e9), *ref.values(EHA.parameters))),
        rtol=1e-6,
    )


@pytest.mark.parametrize("device", [EHA, ROT], ids=["EHA", "ROT"])
@pytest.mark.parametrize("c_a", [1000.0, 3000.0])
def test_active_band_against_a_grid(device, c_a):
    p = device.parameters
    feat = features(p, c_a)
    assert feat.has_active_band
    f = np.logspace(-2, 4, 200001)
    real = ref.c_t(ref.jw(f), c_a, *ref.values(p)).real
    negative = f[real < 0]
    assert_allclose(feat.active_band_start_hz, negative[0], rtol=1e-3)
    assert_allclose(feat.active_band_end_hz, negative[-1], rtol=1e-3)
    for edge in (feat.active_band_start_hz, feat.active_band_end_hz):
        value = ref.c_t(ref.jw(edge), c_a, *ref.values(p))
        assert abs(value.real) <= 1e-9 * abs(value)
    assert_allclose(feat.active_band_min_real_part, real.min(), rtol=1e-6)
    assert feat.active_band_min_real_part < 0
    # Where the minimum is: the grid's deepest point, to its spacing.
    assert_allclose(feat.active_band_min_frequency_hz, f[np.argmin(real)], rtol=1e-3)


def test_no_active_band_at_zero_gain_or_with_the_machine_closure():
    for p in (EHA.parameters, ROT.parameters):
        assert not features(p).has_active_band
        assert not features(p, 5000.0, "machine").has_active_band
        assert math.isnan(features(p, 5000.0, "machine").active_band_start_hz)


def test_unbounded_band_without_compliance_loss():
    # c_m = 0: Re c_t |D|^2 is linear in omega^2 and can stay negative to infinity.
    p = Parameters(m_eq=5.0, c_eq=10.0, c_1=math.inf, c_m=0.0, k_m=1e5)
    feat = features(p, 2000.0)
    assert feat.has_active_band
    assert math.isinf(feat.active_band_end_hz)
    value = ref.c_t(ref.jw(feat.active_band_start_hz * 100), 2000.0, *ref.values(p))
    assert value.real < 0


@given(st.lists(parameters(), min_size=1, max_size=5), log_uniform(1.0, 1e4))
def test_arrays_of_devices_match_single_devices(devices, c_a):
    family = Parameters(
        **{
            k: np.array([getattr(d, k) for d in devices])
            for k in ("m_eq", "c_eq", "c_1", "c_m", "k_m")
        }
    )
    batch = features(family, c_a).as_dict()
    for i, d in enumerate(devices):
        single = features(d, c_a).as_dict()
        for key, value in single.items():
            if key == "closure":
                continue
            assert_allclose(
                np.asarray(batch[key])[i], value, **ALGEBRAIC, equal_nan=True, err_msg=key
            )


def test_bad_gain_and_closure():
    with pytest.raises(InputError, match=r"c_a = -1\.0"):
        features(EHA.parameters, -1.0)
    with pytest.raises(InputError, match="closure = 'x'"):
        features(EHA.parameters, 0.0, "x")


@pytest.mark.parametrize("device", [EHA, ROT], ids=["EHA", "ROT"])
def test_grid_maxima_converge_to_the_exact_peak(device):
    # Grid independence: a log grid's best point approaches the exact peak
    # from below and never passes it.
    p = device.parameters
    exact = features(p).resonant_force_gain
    errors = []
    for points in (100, 1000, 10000):
        f = np.logspace(-1, 3, points)
        errors.append(exact - np.abs(ref.H_a(ref.jw(f), *ref.values(p))).max())
    assert all(e >= -1e-12 * exact for e in errors)
    assert errors[2] < errors[1] < errors[0]
    assert errors[2] < 1e-5 * exact


def test_pole_zero_cancellation_has_no_spurious_peak():
    # c_eq/m_eq = k_m/c_m = 10 1/s: N and D of H_v share (s + 10)^2, so
    # |H_v| = 100/11 N s/m at every frequency (found by hypothesis).
    p = Parameters(m_eq=1.0, c_eq=10.0, c_1=100.0, c_m=10.0, k_m=100.0)
    flat = np.abs(ref.H_v(ref.jw(np.logspace(-3, 5, 50)), *ref.values(p)))
    assert_allclose(flat, 100.0 / 11.0, rtol=1e-12)
    feat = features(p)
    assert math.isnan(feat.resonant_impedance_gain)
    assert math.isnan(feat.peak_phase_deg)


def test_the_phase_at_the_force_resonance_is_not_the_peak_phase():
    # The paper's "phase lag at resonance" is the peak of the phase of F/v,
    # reached below the force resonance; at the resonance itself the phase
    # of F/v = -H_v is arg H_v(j omega_r) - 180 deg (the network directly).
    for device, below in ((EHA, 2.0), (ROT, 20.0)):
        feat = features(device.parameters)
        omega = 2 * math.pi * feat.resonance_frequency_hz
        direct = math.degrees(cmath.phase(complex(evaluate(device.parameters, "H_v", 1j * omega))))
        assert_allclose(feat.phase_at_force_resonance_deg, direct - 180.0, rtol=1e-12)
        assert feat.peak_phase_frequency_hz < below < feat.resonance_frequency_hz
        assert feat.phase_at_force_resonance_deg < feat.peak_phase_deg
    # No force resonance, no phase there.
    flat = features(Parameters(m_eq=1.0, c_eq=1e4, c_1=math.inf, c_m=0.0, k_m=1e2))
    assert not flat.has_force_resonance
    assert math.isnan(flat.phase_at_force_resonance_deg)


def test_the_old_phase_names_still_answer_with_a_warning():
    feat = features(EHA.parameters)
    with pytest.warns(DeprecationWarning, match="peak_phase_deg"):
        assert feat.phase_at_resonance_deg == feat.peak_phase_deg
    with pytest.warns(DeprecationWarning, match="peak_phase_frequency_hz"):
        assert feat.phase_peak_frequency_hz == feat.peak_phase_frequency_hz
    values = feat.as_dict()
    assert values["phase_at_resonance_deg"] == values["peak_phase_deg"]


def test_the_paper_features_are_at_zero_gain_by_default():
    # The six features are defined at c_a = 0; the default must be that gain.
    assert features(ROT.parameters).c_a == 0.0
    # Under the machine closure the gain moves the poles: the default's are
    # those of c_a = 0 (under the free-end closure the poles do not depend
    # on c_a: the law only scales the numerator).
    machine = features(ROT.parameters, closure="machine")
    assert machine.damping_ratio == features(ROT.parameters, 0.0, "machine").damping_ratio
    assert machine.damping_ratio != features(ROT.parameters, 1.0, "machine").damping_ratio


def test_no_band_below_the_threshold_gain_reports_nothing_of_one():
    # ROT at c_a = 300 N s/m: the real part's middle coefficient is negative
    # but its roots are complex, so Re c_t never goes negative (a grid says
    # so independently): no start, no end, no minimum.
    p = ROT.parameters
    f = np.logspace(-2, 4, 20001)
    assert ref.c_t(ref.jw(f), 300.0, *ref.values(p)).real.min() > 0
    feat = features(p, 300.0)
    assert not feat.has_active_band
    for name in (
        "active_band_start_hz",
        "active_band_end_hz",
        "active_band_min_real_part",
        "active_band_min_frequency_hz",
    ):
        assert math.isnan(getattr(feat, name)), name


def test_a_band_just_above_its_threshold_keeps_its_small_minimum():
    # Just above the gain where the band appears its deepest real part is a
    # fraction of a N s/m: it is still a band with a negative minimum.
    from scipy.optimize import brentq

    from emdamper.network import transfer_function

    p = ROT.parameters

    def discriminant(c_a):
        # Re(N conj D) on s = j omega, a quadratic in u = omega^2, written out.
        tf = transfer_function(p, "c_t", c_a)
        (n2, n1, n0), (d2, d1, d0) = tf.numerator, tf.denominator
        r = (n2 * d2, n1 * d1 - n0 * d2 - n2 * d0, n0 * d0)
        return r[1] ** 2 - 4 * r[0] * r[2]

    threshold = brentq(discriminant, 300.0, 500.0, xtol=1e-12)
    feat = features(p, threshold * (1 + 1e-6))
    assert feat.has_active_band
    assert -1.0 < feat.active_band_min_real_part < 0.0
    assert feat.active_band_start_hz < feat.active_band_min_frequency_hz < feat.active_band_end_hz


def test_the_table_leaves_the_law_to_its_title():
    rows = [row[0] for row in features(ROT.parameters, 1000.0)._table().rows]
    assert "resonance_frequency_hz" in rows
    assert "c_a" not in rows and "closure" not in rows
