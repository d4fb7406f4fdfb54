"""The fits' statistics against their definitions and against Monte Carlo.

Each reported number is checked two ways where it can be: the formula it
claims (a Student quantile, Akaike's criterion, a delta-method error), and
the spread of estimates over seeded repetitions (two-sided bounds, as tight
as the number of repetitions allows).
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import stats

from emdamper import EHA, ROT, evaluate, features, state_space
from emdamper.identification import (
    fit_electrical,
    fit_frequency,
    records_to_frequency,
    synthesize_dyno,
    synthesize_electrical,
    synthesize_frequency,
)
from emdamper.identification.fitting import NAMES, akaike
from emdamper.machine import Machine
from emdamper.simulation import band_limited_noise

F = np.logspace(-1, 2.5, 120)


def test_the_95_percent_interval_is_the_student_quantile_of_the_fit_s_dof():
    data = synthesize_frequency(EHA.parameters, "H_v", F, noise=0.01, seed=3)
    result = fit_frequency(data, model="leaky")
    dof = 2 * F.size - len(result.fitted)
    t = stats.t.ppf(0.975, dof)
    for name in result.fitted:
        value = float(getattr(result.parameters, name))
        sigma_log = result.standard_errors[name] / value  # the delta method, backwards
        low, high = result.confidence_95[name]
        assert_allclose(math.log(high / value), t * sigma_log, rtol=1e-12, err_msg=name)
        assert_allclose(math.log(value / low), t * sigma_log, rtol=1e-12, err_msg=name)


def test_akaike_s_criterion_is_n_log_rss_over_n_plus_twice_the_parameters():
    # cost is scipy's half sum of squares.
    assert akaike(cost=2.5, n_obs=100, n_params=5) == pytest.approx(100 * math.log(5.0 / 100) + 10)
    assert akaike(cost=2.5, n_obs=100, n_params=4) == pytest.approx(100 * math.log(5.0 / 100) + 8)
    # An exact fit is floored at rounding level, so fewer parameters still win.
    floor = akaike(0.0, 100, 4)
    assert floor == pytest.approx(100 * math.log(1e-24) + 8)
    assert floor < akaike(0.0, 100, 5)


def monte_carlo(trials, first_seed):
    """Coverage of each 95 % interval, and the correlations: estimated and reported."""
    hits = dict.fromkeys(NAMES, 0)
    estimates, reported = [], []
    for seed in range(first_seed, first_seed + trials):
        data = synthesize_frequency(EHA.parameters, "H_v", F, noise=0.01, seed=seed)
        result = fit_frequency(data, model="leaky")
        for name in NAMES:
            low, high = result.confidence_95[name]
            hits[name] += low <= getattr(EHA.parameters, name) <= high
        estimates.append([math.log(getattr(result.parameters, n)) for n in result.fitted])
        reported.append(result.correlation)
    coverage = {name: hits[name] / trials for name in NAMES}
    return coverage, np.corrcoef(np.array(estimates).T), np.mean(reported, axis=0)


@pytest.mark.slow
@pytest.mark.parametrize("first_seed", [1000, 5000])
def test_the_intervals_and_correlations_are_those_of_the_estimates_spread(first_seed):
    # 300 seeded fits of 1 % noise (two blocks of seeds, so that the check
    # does not hang on one). A true coverage of 0.95 lands in [0.925, 0.975]
    # with a probability above 0.99 for each parameter; a 90 % interval
    # passed off as a 95 % one (coverage 0.90) does not. A sample correlation
    # of 300 estimates has a standard error of (1 - rho^2) / sqrt(300): the
    # reported one must be within four of them.
    trials = 300
    coverage, sample, reported = monte_carlo(trials, first_seed)
    for name, value in coverage.items():
        assert 0.925 <= value <= 0.975, (name, coverage)
    assert_allclose(reported, reported.T, atol=1e-12)
    assert_allclose(np.diag(reported), 1.0, atol=1e-12)
    bound = 4 * (1 - reported**2) / math.sqrt(trials) + 1e-12
    assert np.all(np.abs(sample - reported) <= bound), np.abs(sample - reported) / bound


def test_a_dyno_point_s_standard_deviation_is_the_spread_of_its_estimate():
    # records_to_frequency reports sigma, the standard deviation of each
    # point's complex error: over seeds, E|H - H_true|^2 = sigma^2. The
    # ratio of the mean squared error to the mean sigma^2 over 80 seeds and
    # 4 frequencies (320 complex errors, 640 degrees of freedom) has a
    # relative standard error of about 0.06: [0.8, 1.2] holds it, and a sigma
    # off by sqrt(2) (ratio 0.5 or 2) does not pass.
    frequencies = [1.0, 3.0, 8.0, 20.0]
    exact = evaluate(ROT.parameters, "H_v", 2j * np.pi * np.array(frequencies))
    squared, variances = [], []
    for seed in range(80):
        records = synthesize_dyno(ROT.parameters, 0.005, frequencies, noise=0.02, seed=seed)
        data = records_to_frequency(records)
        squared.append(np.abs(data.response - exact) ** 2)
        variances.append(data.sigma**2)
    ratio = np.mean(squared) / np.mean(variances)
    assert 0.8 <= ratio <= 1.2, ratio


def test_the_rotary_constants_and_their_errors_scale_with_the_transmission():
    machine = Machine(k_t=0.5, k_e=0.5, R=0.8, L=2e-3, tau_m=0.01, bandwidth_hz=200.0)
    motion = band_limited_noise(0.1, 0.5, 60.0, 4.0, 2e-4, seed=2)
    command = 30.0 * np.sin(2 * np.pi * 3.0 * motion.time)
    record = synthesize_electrical(ROT.parameters, machine, motion, command, noise=0.01, seed=5)
    result = fit_electrical(record, ROT.parameters, tau_m=machine.tau_m)
    for rotary, linear in (("k_t", "K_f"), ("k_e", "K_e")):
        assert_allclose(result.values[rotary], result.values[linear] * machine.tau_m, rtol=1e-14)
        assert_allclose(
            result.standard_errors[rotary],
            result.standard_errors[linear] * machine.tau_m,
            rtol=1e-14,
        )
        low, high = result.confidence_95[linear]
        assert_allclose(
            result.confidence_95[rotary], (low * machine.tau_m, high * machine.tau_m), rtol=1e-12
        )


@pytest.mark.parametrize("closure", ["free-end", "machine"])
@pytest.mark.parametrize("c_a", [0.0, 800.0, 3000.0])
def test_the_natural_frequency_and_damping_are_the_closed_loop_s(closure, c_a):
    # The closed loop's poles (the state-space form under the same law) give
    # omega_n^2 = det A and 2 zeta omega_n = -trace A, independently.
    for device in (EHA, ROT):
        A = state_space(device.parameters, c_a, closure).A
        omega_n = math.sqrt(np.linalg.det(A))
        f = features(device.parameters, c_a, closure)
        assert_allclose(f.natural_frequency_hz, omega_n / (2 * math.pi), rtol=1e-12)
        assert_allclose(f.damping_ratio, -np.trace(A) / (2 * omega_n), rtol=1e-12)
