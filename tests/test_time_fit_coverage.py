"""Monte Carlo coverage of the direct time fit's 95 % intervals.

Each trial draws a broadband record of the ROT (band-limited speed noise,
2 to 100 Hz, 2 s at 1 kHz), adds 1 % relative Gaussian noise to the force,
to the measured speed or to both, fits the rigid structure by the direct
route and asks whether each 95 % interval holds the true value.

300 trials x 4 parameters: the pooled coverage of a right 95 % interval
falls in [0.925, 0.975] (the checks within a trial are correlated, so the
window is about 2.5 standard errors of the pooled rate either way; other
seed blocks, 300 to 599, gave 0.960 and 0.938); a 90 % interval (0.90)
falls outside it, as do intervals too wide. The standardised errors
``z = log(estimate / truth) / sigma_log`` must have a spread within 15 % of
1 for every parameter (standard error of a 300-sample spread: 4 %).
Before the sandwich covariance, noise on the speed gave a pooled coverage
near 0.5 and spreads of 3 to 5.
"""

from dataclasses import replace

import numpy as np
import pytest

from emdamper import ROT
from emdamper.identification.synthesis import noisy, synthesize_record
from emdamper.identification.time_fit import fit_time
from emdamper.simulation.signals import band_limited_noise

pytestmark = pytest.mark.slow

NAMES = ("m_eq", "c_eq", "c_m", "k_m")
TRIALS = 300


def _trials(noise_on: str) -> tuple[np.ndarray, np.ndarray]:
    params = ROT.parameters
    hits = np.zeros((TRIALS, len(NAMES)), dtype=bool)
    z = np.zeros((TRIALS, len(NAMES)))
    for trial in range(TRIALS):
        rng = np.random.default_rng(trial)
        clean = synthesize_record(params, band_limited_noise(0.1, 2.0, 100.0, 2.0, 1e-3, rng))
        speed = clean.velocity if noise_on == "force" else noisy(clean.velocity, 0.01, rng)
        force = clean.force if noise_on == "motion" else noisy(clean.force, 0.01, rng)
        fit = fit_time(replace(clean, velocity=speed, force=force), model="rigid")
        for j, name in enumerate(NAMES):
            low, high = fit.confidence_95[name]
            true = float(getattr(params, name))
            hits[trial, j] = low <= true <= high
            sigma = np.log(high / low) / (2 * 1.96)
            z[trial, j] = np.log(float(getattr(fit.parameters, name)) / true) / sigma
    return hits, z


@pytest.mark.parametrize("noise_on", ["force", "motion", "both"])
def test_direct_fit_intervals_cover_the_truth_95_percent_of_the_time(noise_on):
    hits, z = _trials(noise_on)
    assert 0.925 <= hits.mean() <= 0.975, f"pooled coverage {hits.mean():.3f}"
    spread = z.std(axis=0)
    for name, s in zip(NAMES, spread, strict=True):
        assert 0.85 <= s <= 1.15, f"{name}: spread of z = {s:.2f}"


def test_the_output_says_what_the_intervals_assume():
    rng = np.random.default_rng(0)
    record = synthesize_record(
        ROT.parameters, band_limited_noise(0.1, 2.0, 100.0, 2.0, 1e-3, rng), 0.01, rng
    )
    basis = fit_time(record, model="rigid").uncertainty_basis
    assert "force and motion" in basis
    assert "independent between records" in basis
