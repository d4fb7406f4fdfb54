"""The vehicle's compiled small-matrix linear algebra, against LAPACK and 40-digit arithmetic.

The modal route of a wavy road (``vehicle.power_law``) takes each loop's
eigendecomposition from ``vehicle._kernels.modes`` (balancing, Hessenberg
form, Francis' QR, inverse iteration) instead of LAPACK's ``geev``; these
tests hold it to LAPACK on random matrices and to mpmath on the stiff loops
where a weaker balancing or deflation loses the slow modes.
"""

import math

import mpmath
import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import Parameters
from emdamper.vehicle import Law, QuarterCar, build_ride
from emdamper.vehicle import power_law as power_law_module
from emdamper.vehicle._kernels import modes
from emdamper.vehicle._linalg_kernels import eigenvalues, hessenberg

CAR = QuarterCar(m_s=300.0, m_u=60.0, k_s=16e3, k_t=190e3, c_s=300.0, c_tyre=150.0)


def run_modes(A, b):
    N, n = A.shape[0], A.shape[-1]
    poles = np.empty((N, n), complex)
    V = np.empty((N, n, n), complex)
    c = np.empty((N, n), complex)
    found = np.empty(N, bool)
    modes(np.ascontiguousarray(A), np.ascontiguousarray(b), 3, poles, V, c, found)
    return poles, V, c, found


def matched(ours, reference):
    """``ours`` reordered to the nearest of ``reference`` (one to one)."""
    left, out = list(ours), []
    for r in reference:
        k = int(np.argmin([abs(z - r) for z in left]))
        out.append(left.pop(k))
    return np.array(out)


@pytest.mark.parametrize("n", [2, 3, 6, 9])
def test_the_modal_form_of_random_matrices_matches_lapack(n):
    rng = np.random.default_rng(n)
    A, b = rng.standard_normal((200, n, n)), rng.standard_normal((200, n))
    poles, V, c, found = run_modes(A, b)
    assert found.all()
    reference = np.linalg.eigvals(A)
    for k in range(len(A)):
        scale = np.linalg.norm(A[k], 2)
        assert_allclose(matched(poles[k], reference[k]), reference[k], atol=1e-12 * scale, rtol=0)
    # A V = V diag(poles), and V c rebuilds b (c = V^-1 b).
    residual = np.abs(A @ V - V * poles[:, None, :]).max(axis=(1, 2))
    assert residual.max() < 1e-12 * np.abs(V).max() * np.linalg.norm(A, 2, axis=(1, 2)).max()
    assert_allclose(np.einsum("kij,kj->ki", V, c), b, atol=1e-12)


def test_a_conjugate_pair_has_conjugate_vectors():
    rotation = np.array([[[0.0, -2.0], [2.0, -0.5]]])
    poles, V, _, _ = run_modes(rotation, np.ones((1, 2)))
    assert poles[0, 0] == np.conj(poles[0, 1])
    # s^2 + s / 2 + 4 = 0: s = -1/4 +- j sqrt(4 - 1/16).
    assert_allclose(abs(poles[0, 0].imag), math.sqrt(4.0 - 1.0 / 16.0), rtol=1e-14)
    assert_allclose(poles[0, 0].real, -0.25, rtol=1e-14)
    assert np.array_equal(V[0, :, 0], np.conj(V[0, :, 1]))


@pytest.mark.parametrize("k_m", [1e8, 1e11])
def test_a_stiff_loop_keeps_its_slow_modes_to_rounding(k_m):
    # The compliance mode sits 1e4 to 1e5 times above the body's: an
    # eigenvalue error of rounding times the matrix's norm would swamp the
    # body mode. 40-digit eigenvalues are the reference.
    device = Parameters(m_eq=0.5, c_eq=300.0, c_1=math.inf, c_m=50.0, k_m=k_m)
    A = build_ride(CAR, device, Law("skyhook", 1500.0)).A
    poles, _, _, found = run_modes(A[None], np.ones((1, A.shape[0])))
    assert found.all()
    mpmath.mp.dps = 40
    exact = np.array([complex(e) for e in mpmath.eig(mpmath.matrix(A.tolist()))[0]])
    ours = matched(poles[0], exact)
    assert_allclose(ours, exact, rtol=1e-12)


def test_a_tiny_subdiagonal_is_kept_where_it_sets_a_small_eigenvalue():
    # [[1, 1], [e, 2 e]] has the eigenvalues ~1 and ~e. The plain deflation
    # test (e small against the diagonal) would give 2 e for the second.
    e = 1e-20
    re, im = np.empty(2), np.empty(2)
    H = np.array([[1.0, 1.0], [e, 2 * e]])
    assert eigenvalues(H.copy(), re, im)
    # lambda^2 - (1 + 2e) lambda + e = 0: the small root e / (1 + 2 e).
    assert_allclose(sorted(re), [e / (1 + 2 * e), 1 + e], rtol=1e-14)
    assert np.all(im == 0)


def test_the_hessenberg_form_is_a_similarity():
    rng = np.random.default_rng(7)
    A = rng.standard_normal((7, 7))
    H, Q, v = A.copy(), np.empty((7, 7)), np.empty(7)
    hessenberg(H, Q, v)
    assert np.all(np.tril(H, -2) == 0) or np.abs(np.tril(H, -2)).max() < 1e-15
    assert_allclose(Q @ H @ Q.T, A, atol=1e-13)
    assert_allclose(Q.T @ Q, np.eye(7), atol=1e-14)


def test_a_design_the_kernel_gives_up_on_goes_to_lapack(monkeypatch):
    # The kernel's failure path: a row it marks as not found (a QR that
    # does not converge, a defective loop) is taken by LAPACK instead.
    import emdamper.vehicle._kernels as kernels

    real = kernels.modes

    def failing(A, b, chunks, poles, V, coefficients, found):
        real(A, b, chunks, poles, V, coefficients, found)
        found[1] = False
        poles[1], V[1], coefficients[1] = np.nan, np.nan, np.nan

    monkeypatch.setattr(kernels, "modes", failing)
    rng = np.random.default_rng(3)
    A, b = rng.standard_normal((3, 5, 5)), rng.standard_normal((3, 5))
    poles, V, c = power_law_module._modal_form(A, b)
    assert np.isfinite(poles).all()
    assert_allclose(np.einsum("kij,kj->ki", V, c), b, atol=1e-12)
    assert_allclose(A @ V, V * poles[:, None, :], atol=1e-11)
