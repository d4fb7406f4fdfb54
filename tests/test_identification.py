import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import EHA, ROT, InputError, Parameters, features
from emdamper.identification import (
    FrequencyData,
    fit_frequency,
    records_to_frequency,
    synthesize_dyno,
    synthesize_frequency,
)
from emdamper.network import evaluate
from emdamper.simulation import Record
from recovery import assert_recovered

F = np.logspace(-1, 3, 200)


@pytest.mark.parametrize(("device", "model"), [(EHA, "leaky"), (ROT, "rigid")], ids=["EHA", "ROT"])
def test_noise_free_presets_are_recovered_and_the_structure_selected(device, model):
    result = fit_frequency(synthesize_frequency(device.parameters, "H_v", F))
    assert result.model == model
    assert_recovered(result, device.parameters, rtol=1e-6)
    assert all(result.identifiable.values())
    assert result.aic[model] < result.aic["rigid" if model == "leaky" else "leaky"]


def test_random_devices_over_many_decades_are_recovered():
    rng = np.random.default_rng(5)
    for _ in range(8):
        m, k = 10 ** rng.uniform(-1, 3), 10 ** rng.uniform(3, 7)
        c_crit = 2 * math.sqrt(k * m)
        truth = Parameters(
            m_eq=m,
            c_eq=c_crit * 10 ** rng.uniform(-1.5, -0.3),
            c_1=c_crit * 10 ** rng.uniform(0.5, 2),
            c_m=c_crit * 10 ** rng.uniform(-3, -1),
            k_m=k,
        )
        f_n = math.sqrt(k / m) / (2 * math.pi)
        data = synthesize_frequency(
            truth, "H_v", np.logspace(math.log10(f_n) - 2, math.log10(f_n) + 2, 200)
        )
        result = fit_frequency(data, model="leaky")
        assert_recovered(result, truth, rtol=1e-6)


@pytest.mark.slow
def test_a_band_that_misses_the_resonance_flags_the_inertia():
    # The EHA's natural frequency is 2.9 Hz: data from 20 Hz up cannot tell
    # the mass and the compliance apart reliably.
    data = synthesize_frequency(EHA.parameters, "H_v", np.logspace(1.3, 3, 100), noise=0.01, seed=1)
    result = fit_frequency(data, model="leaky")
    assert features(EHA.parameters).natural_frequency_hz < 20
    assert not result.identifiable["m_eq"]
    assert not result.identifiable["k_m"]
    assert (
        "outside the measured band" in result.reasons["m_eq"]
        or "factor 3" in result.reasons["m_eq"]
    )


def test_joint_fit_of_several_quantities_and_gains():
    sets = [
        synthesize_frequency(EHA.parameters, "H_v", F),
        synthesize_frequency(EHA.parameters, "c_t", F, c_a=2000.0),
        synthesize_frequency(EHA.parameters, "c_t", F, c_a=1000.0, closure="machine"),
    ]
    result = fit_frequency(sets)
    assert result.model == "leaky"
    assert result.points == 600
    assert_recovered(result, EHA.parameters, rtol=1e-6)


def test_force_transfer_alone_has_no_absolute_scale():
    # H_a is unchanged when every parameter is scaled by one factor: a flat
    # direction that the report names.
    result = fit_frequency(synthesize_frequency(EHA.parameters, "H_a", F), model="leaky")
    assert not all(result.identifiable.values())
    assert any("flat direction" in why for why in result.reasons.values())
    # Fixing one parameter restores the scale.
    fixed = fit_frequency(
        synthesize_frequency(EHA.parameters, "H_a", F), model="leaky", fixed={"m_eq": 100.0}
    )
    assert_recovered(fixed, EHA.parameters, rtol=1e-6)


def test_fixed_parameters_bounds_and_weights():
    data = synthesize_frequency(ROT.parameters, "H_v", F, noise=0.005, seed=3)
    result = fit_frequency(data, model="rigid", fixed={"c_m": 50.0})
    assert result.parameters.c_m == 50.0
    assert "c_m" not in result.fitted
    assert result.standard_errors["c_m"] == 0.0
    bounded = fit_frequency(data, model="rigid", bounds={"m_eq": (6.0, 10.0)})
    assert bounded.parameters.m_eq == pytest.approx(6.0, rel=1e-6)
    assert not bounded.identifiable["m_eq"]
    assert "bound" in bounded.reasons["m_eq"]
    assert 0.4 < data.weights()[0] * abs(data.response[0]) * 0.005 < 2.5  # 1/sigma weighting
    rigid_by_value = fit_frequency(
        synthesize_frequency(ROT.parameters, "H_v", F), fixed={"c_1": math.inf}
    )
    assert rigid_by_value.model == "rigid"


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (
            lambda: fit_frequency(synthesize_frequency(EHA.parameters, "H_v", F[:5])),
            "at least 6 points",
        ),
        (
            lambda: fit_frequency(synthesize_frequency(EHA.parameters, "H_v", F), model="stiff"),
            "model = 'stiff'",
        ),
        (
            lambda: fit_frequency(
                synthesize_frequency(EHA.parameters, "H_v", F), fixed={"mass": 1.0}
            ),
            "unknown parameter 'mass'",
        ),
        (
            lambda: fit_frequency(
                synthesize_frequency(EHA.parameters, "H_v", F), fixed={"k_m": -1.0}
            ),
            r"k_m = -1\.0 N/m",
        ),
        (
            lambda: FrequencyData(np.array([1.0, -2.0]), np.array([1.0, 1.0]), "H_v"),
            "frequency_hz must be finite and > 0",
        ),
        (
            lambda: FrequencyData(np.array([1.0, 2.0]), np.array([1.0, np.nan]), "H_v"),
            "finite and non-zero",
        ),
        (lambda: FrequencyData(np.array([1.0]), np.array([1.0]), "G"), "quantity = 'G'"),
        (  # eight points, but at two frequencies only
            lambda: fit_frequency(
                synthesize_frequency(EHA.parameters, "H_v", np.repeat([1.0, 10.0], 4))
            ),
            "2 distinct frequencies",
        ),
        (lambda: synthesize_frequency(EHA.parameters, "H_v", F, noise=-1.0), r"noise = -1\.0"),
    ],
)
def test_bad_identification_inputs(call, match):
    with pytest.raises(InputError, match=match):
        call()


DYNO_F = np.geomspace(0.5, 40.0, 12)


@pytest.mark.parametrize("device", [EHA, ROT], ids=["EHA", "ROT"])
def test_sine_fits_of_dyno_records_give_the_closed_form_transfer(device):
    # Reference: H_v of the network's closed form (the paper's) at each record's
    # frequency. The records come from the time-stepping dynamometer, so the
    # agreement also checks the simulation against the transfer function; the
    # residual 1e-4 is its discretization at 256 steps per cycle.
    data = records_to_frequency(synthesize_dyno(device.parameters, 0.005, DYNO_F))
    assert_allclose(data.frequency_hz, DYNO_F, rtol=1e-7)  # estimated, not copied
    expected = evaluate(device.parameters, "H_v", 2j * np.pi * data.frequency_hz)
    assert_allclose(data.response, expected, rtol=2e-4)


@pytest.mark.parametrize(("device", "model"), [(EHA, "leaky"), (ROT, "rigid")], ids=["EHA", "ROT"])
def test_noisy_dyno_records_recover_the_parameters_within_their_intervals(device, model):
    records = synthesize_dyno(device.parameters, 0.005, DYNO_F, noise=0.02, seed=3)
    result = fit_frequency(records_to_frequency(records))
    assert result.model == model
    assert_recovered(result, device.parameters, rtol=0.03)
    # the intervals come from the sine fits' residuals: the truth should lie
    # within about three standard errors of every estimate
    for name in result.fitted:
        error = abs(getattr(result.parameters, name) - getattr(device.parameters, name))
        assert error < 4 * result.standard_errors[name], name


def test_a_record_of_a_single_displacement_column_works_and_part_cycles_are_fine():
    (record,) = synthesize_dyno(EHA.parameters, 0.005, [3.0], cycles=6)
    cut = slice(0, record.time.size - 37)  # not a whole number of cycles
    displacement = Record(record.time[cut], None, record.displacement[cut], None, record.force[cut])
    data = records_to_frequency([displacement])
    # differentiating the displacement (one-sided at the ends) costs accuracy
    assert_allclose(data.frequency_hz, [3.0], rtol=1e-4)
    expected = evaluate(EHA.parameters, "H_v", 2j * np.pi * 3.0)
    assert_allclose(data.response, expected, rtol=5e-3)  # np.gradient's error at 256/cycle


@pytest.mark.parametrize(
    ("record", "match"),
    [
        (Record(np.arange(64.0), np.sin(np.arange(64.0))), "needs the measured force"),
        (
            Record(np.arange(64.0), np.sin(np.arange(64.0)), None, np.ones(64), np.ones(64)),
            "needs F_a = 0",
        ),
        (Record(np.arange(20.0), np.sin(np.arange(20.0)), None, None, np.ones(20)), "16 steady"),
        (  # 0.8 cycles of the sine in the steady half
            Record(np.arange(100.0), np.sin(0.1 * np.arange(100.0)), None, None, np.ones(100)),
            "a sine fit needs at least 2",
        ),
    ],
)
def test_unusable_records_are_refused(record, match):
    with pytest.raises(InputError, match=match):
        records_to_frequency([record])


def _sandwich_inputs(n=96, seed=1):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, 3))
    # A coloured residual: a moving average, so that smoothing matters.
    e = np.convolve(rng.normal(size=n + 4), [1.0, 0.6, 0.3, 0.1, 0.05], "valid")
    return X, e


def test_the_spectral_sandwich_unsmoothed_is_the_sample_autocovariance_sum():
    # Independent route: X' Gamma X with Gamma[t, s] the biased sample
    # autocovariance at lag |t - s|; exact when the periodogram is not smoothed.
    from emdamper.identification.fitting import spectral_sandwich

    X, e = _sandwich_inputs()
    n = e.size
    gamma = np.array([np.dot(e[: n - h], e[h:]) / n for h in range(n)])
    Gamma = gamma[np.abs(np.subtract.outer(np.arange(n), np.arange(n)))]
    assert_allclose(spectral_sandwich(X, e, 0), X.T @ Gamma @ X, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("half_width", [1, 3, 8])
def test_the_spectral_sandwich_smooths_with_a_mirrored_daniell_window(half_width):
    # The smoothing against scipy's running mean with mirrored ends (an
    # independent implementation of the same window).
    from scipy.ndimage import uniform_filter1d

    from emdamper.identification.fitting import spectral_sandwich

    X, e = _sandwich_inputs()
    n = e.size
    E, Xf = np.fft.rfft(e, 2 * n), np.fft.rfft(X, 2 * n, axis=0)
    smooth = uniform_filter1d(np.abs(E) ** 2 / n, 2 * half_width + 1, mode="mirror")
    weight = np.full(E.size, 2.0)
    weight[[0, -1]] = 1.0
    expected = np.real(np.conj(Xf).T @ (Xf * (weight * smooth / (2 * n))[:, None]))
    assert_allclose(spectral_sandwich(X, e, half_width), expected, rtol=1e-12)


def test_the_spectral_sandwich_smooths_over_17_bins_by_default():
    from emdamper.identification.fitting import spectral_sandwich

    X, e = _sandwich_inputs()
    assert_allclose(spectral_sandwich(X, e), spectral_sandwich(X, e, 8), rtol=0)
    for other in (7, 9):
        assert not np.allclose(spectral_sandwich(X, e), spectral_sandwich(X, e, other), rtol=1e-6)


@pytest.mark.parametrize(
    ("settle", "message"),
    [
        (-0.1, "settle = -0.1 [-] is not allowed: settle must be in [0, 1)"),
        (1.0, "settle = 1.0 [-] is not allowed: it must be in [0, 1)"),
        (math.nan, "settle = nan [-] is not allowed: settle must be in [0, 1)"),
    ],
)
def test_a_settle_fraction_outside_zero_to_one_is_refused(settle, message):
    from emdamper.identification.fitting import check_settle

    with pytest.raises(InputError) as refused:
        check_settle(settle)
    assert str(refused.value) == message
    assert check_settle(0.0) == 0.0
    assert check_settle(0.5) == 0.5


@pytest.mark.parametrize(
    ("quantity", "c_a", "closure"),
    [
        ("H_v", 0.0, "free-end"),
        ("H_a", 0.0, "free-end"),
        ("c_t", 800.0, "free-end"),
        ("c_t", 800.0, "machine"),
    ],
)
@pytest.mark.parametrize("rigid", [False, True])
def test_the_fit_jacobian_is_that_of_its_residual(quantity, c_a, closure, rigid):
    # The exact Jacobian (coefficients affine in each parameter) against
    # scipy's 3-point differences of the residual itself, at a point away
    # from the truth, for two data sets fitted jointly (one shuffled).
    from scipy.optimize._numdiff import approx_derivative

    from emdamper.identification.frequency_fit import FrequencyData, _Problem

    f = np.logspace(-1, 3, 60)
    rng = np.random.default_rng(5)
    order = rng.permutation(f.size)
    items = [
        FrequencyData(
            f,
            evaluate(EHA.parameters, quantity, 2j * np.pi * f, c_a, closure),
            quantity,
            c_a,
            closure,
        ),
        FrequencyData(f[order], evaluate(ROT.parameters, "H_v", 2j * np.pi * f[order]), "H_v"),
    ]
    fixed = {"c_1": math.inf} if rigid else {}
    free = tuple(n for n in ("m_eq", "c_eq", "c_1", "c_m", "k_m") if n not in fixed)
    problem = _Problem(items, free, fixed)
    theta = np.log([getattr(EHA.parameters, n) if n != "c_1" else 2e4 for n in free]) + 0.3
    exact = problem.jacobian(theta)
    numeric = approx_derivative(problem.residual, theta, method="3-point")
    assert exact.shape == (4 * f.size, len(free))
    for j, name in enumerate(free):
        scale = np.max(np.abs(exact[:, j]))
        assert scale > 0, name
        assert_allclose(exact[:, j], numeric[:, j], rtol=0, atol=1e-6 * scale, err_msg=name)


def _counted_solves(monkeypatch):
    from emdamper.identification import frequency_fit

    calls = []
    original = frequency_fit.solve

    def counted(*args, **kwargs):
        calls.append(1)
        return original(*args, **kwargs)

    monkeypatch.setattr(frequency_fit, "solve", counted)
    return calls


def _without_sigma(params, quantity, noise, seed):
    from emdamper.identification.frequency_fit import FrequencyData

    f = np.logspace(-1, 3, 200)
    h = evaluate(params, quantity, 2j * np.pi * f)
    rng = np.random.default_rng(seed)
    h = h * (1 + noise * (rng.normal(size=f.size) + 1j * rng.normal(size=f.size)))
    return FrequencyData(f, h, quantity)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_noise_alone_does_not_restart_a_fit(monkeypatch, seed):
    # 1 % noise without sigma leaves a relative RMS of about 1e-2, above the
    # 1e-3 of a poor fit, but white: the first solve stands.
    calls = _counted_solves(monkeypatch)
    result = fit_frequency(_without_sigma(EHA.parameters, "H_v", 0.01, seed), "leaky")
    assert len(calls) == 1
    assert 5e-3 < result.residual_rms < 2e-2
    assert abs(result.parameters.m_eq / EHA.parameters.m_eq - 1) < 0.02


def test_a_systematic_misfit_restarts_a_fit(monkeypatch):
    # A rigid model of a leaky device cannot fit: its residual is smooth
    # structure, and the fit tries the six other starts.
    leaky = Parameters(m_eq=100.0, c_eq=1000.0, c_1=3000.0, c_m=50.0, k_m=3.2e4)
    calls = _counted_solves(monkeypatch)
    result = fit_frequency(_without_sigma(leaky, "H_v", 0.001, 0), "rigid")
    assert result.residual_rms > 1e-2
    assert len(calls) == 7


def test_white_and_smooth_residuals_are_told_apart():
    from emdamper.identification.frequency_fit import FrequencyData, _systematic

    f = np.logspace(0, 2, 300)
    item = FrequencyData(f, np.ones(f.size, dtype=complex), "H_v")
    rng = np.random.default_rng(9)
    white = rng.normal(size=2 * f.size)
    smooth = np.concatenate([np.sin(np.log(f)), np.cos(np.log(f))])
    assert not _systematic([item], white)
    assert _systematic([item], smooth)
    assert not _systematic([item], np.zeros(2 * f.size))
    # The order is the frequencies', not the data's: shuffled data, same verdict.
    order = rng.permutation(f.size)
    shuffled = FrequencyData(f[order], np.ones(f.size, dtype=complex), "H_v")
    assert _systematic(
        [shuffled], np.concatenate([smooth[: f.size][order], smooth[f.size :][order]])
    )
