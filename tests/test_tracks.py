"""Two parallel road tracks: the coherence models and their seeded realisations.

References: the isotropic surface's cross-spectrum integrated numerically
over its 2-D spectrum (an independent route to Basset's closed form), the
limits of the model, and the realisations' cross-spectrum over many seeds
against the model, within four standard errors of the seeds' own scatter.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import integrate

from emdamper import InputError
from emdamper.vehicle.road import random_road, random_tracks, temporal_psd, track_coherence


def _isotropic_by_quadrature(n, B, w):
    # gamma = int_0^inf S(sqrt(n^2 + m^2)) cos(2 pi m B) dm / int_0^inf S dm,
    # S(k) = k^-(w + 1) (the isotropic 2-D spectrum of a profile PSD n^-w).
    def S(m):
        return (n * n + m * m) ** (-(w + 1) / 2)

    # The peak at m = 0 is integrated apart from the oscillating tail.
    head = 10.0 * n
    near, _ = integrate.quad(lambda m: S(m) * math.cos(2 * math.pi * B * m), 0.0, head, limit=200)
    tail, _ = integrate.quad(S, head, np.inf, weight="cos", wvar=2 * math.pi * B)
    point, _ = integrate.quad(S, 0.0, np.inf)
    cross = near + tail
    return cross / point


@pytest.mark.parametrize("w", [2.0, 2.7, 1.6])
@pytest.mark.parametrize("nB", [0.005, 0.05, 0.2, 0.6, 1.5])
def test_the_isotropic_coherence_is_the_surfaces_own_cross_spectrum(w, nB):
    B = 1.5
    expected = _isotropic_by_quadrature(nB / B, B, w)
    assert track_coherence(nB / B, B, "isotropic", w) == pytest.approx(expected, rel=1e-6)


def test_the_coherence_models_and_their_limits():
    n = np.geomspace(1e-4, 10.0, 200)
    gamma = track_coherence(n, 1.5)
    assert gamma[0] == pytest.approx(1.0, abs=1e-5) and gamma[-1] < 1e-30
    assert np.all(np.diff(gamma) < 0)  # falls with n B
    assert track_coherence(0.0, 1.5) == 1.0
    # Only n B matters: the same coherence at twice the width and half the frequency.
    assert_allclose(track_coherence(n, 3.0), track_coherence(2 * n, 1.5), rtol=1e-12)
    # w = 2: x K_1(x), x = 2 pi n B; half at n B = 0.200 (the docstring's value).
    assert track_coherence(0.2, 1.0) == pytest.approx(0.5, abs=2e-4)
    assert_allclose(track_coherence(n, 1.5, "identical"), 1.0, rtol=0, atol=0)
    assert_allclose(track_coherence(n, 1.5, "independent"), 0.0, rtol=0, atol=0)


def _phasors(record, size):
    return 2.0 * np.fft.rfft(record.displacement) / size


def test_realisations_have_the_roads_psd_and_the_models_cross_spectrum():
    # 60 seeds of 20 s at 20 m/s on a 1.5 m track: per bin, the mean of
    # Z_l conj(Z_r) / a^2 against gamma, and of |Z|^2 / a^2 against 1, in
    # bands of spatial frequency, each within four standard errors of the
    # seeds' and bins' own scatter (and the errors themselves small).
    V, T, dt, B = 20.0, 20.0, 1e-3, 1.5
    size = round(T / dt) + 1
    f = np.fft.rfftfreq(size, dt)
    df = 1.0 / (size * dt)
    inside = (f >= 0.011 * V) & (f <= 2.83 * V) & (f > 0)
    a2 = np.zeros_like(f)
    a2[inside] = 2.0 * temporal_psd(f[inside], V, "C") * df
    gamma = track_coherence(f / V, B)
    cross, power = [], []
    for seed in range(60):
        left, right = random_tracks("C", V, T, dt, B, seed=seed)
        zl, zr = _phasors(left, size), _phasors(right, size)
        cross.append((zl * np.conj(zr)).real[inside] / a2[inside])
        power.append((np.abs(zl) ** 2)[inside] / a2[inside])
    cross, power = np.array(cross), np.array(power)
    n = f[inside] / V
    for low, high in ((0.011, 0.05), (0.05, 0.15), (0.15, 0.4), (0.4, 2.83)):
        band = (n >= low) & (n < high)
        for values, target in ((cross[:, band], gamma[inside][band]), (power[:, band], 1.0)):
            error = values - target
            se = error.std() / math.sqrt(error.size)
            assert abs(error.mean()) < 4 * se, (low, high)
            assert se < 0.02


def test_identical_tracks_are_one_road_and_a_delay_is_exact():
    V, T, dt = 20.0, 5.0, 1e-3
    left, right = random_tracks("C", V, T, dt, 1.5, "identical", seed=3)
    assert_allclose(left.displacement, right.displacement, rtol=0, atol=0)
    # Identical tracks are random_road's own realisation of the same seed's
    # common phases (its first draw).
    single = random_road("C", V, T, dt, seed=3)
    assert_allclose(left.displacement, single.displacement, rtol=1e-12, atol=1e-15)
    # The rear wheels' tracks, 5 samples later: the same records shifted.
    late, _ = random_tracks("C", V, T, dt, 1.5, "identical", seed=3, delay=5 * dt)
    scale = np.max(np.abs(left.displacement))
    assert_allclose(late.displacement, np.roll(left.displacement, 5), rtol=0, atol=1e-12 * scale)
    apart, other = random_tracks("C", V, T, dt, 1.5, "independent", seed=3)
    assert abs(np.corrcoef(apart.displacement, other.displacement)[0, 1]) < 0.5


def test_bad_track_input_is_refused_by_name():
    with pytest.raises(InputError, match="coherence model = 'smooth' is not allowed"):
        track_coherence(0.1, 1.5, "smooth")
    with pytest.raises(InputError, match="track_width"):
        track_coherence(0.1, 0.0)
    with pytest.raises(InputError, match=r"n \[cycles/m\] must be finite and >= 0"):
        track_coherence(-0.1, 1.5)
    with pytest.raises(InputError, match="track_width"):
        random_tracks("C", 20.0, 1.0, 1e-3, -1.0)
