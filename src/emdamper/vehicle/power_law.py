"""Exact stationary moments under a band-limited power-law road spectrum (``w != 2``).

On an ISO 8608 road of waviness ``w`` the road speed has the one-sided PSD
``G(f) = g f^beta`` with ``beta = 2 - w`` over the band ``f1 <= f <= f2``.
For ``w = 2`` it is white and a Lyapunov equation gives the covariance; for
any other ``w`` no finite set of states produces ``f^beta``, and the
integrals are taken in the loop's modes instead.

A stable loop ``x' = A x + b u`` with ``A = V diag(lambda) V^-1`` responds to
the road speed with ``x(f) = V (j 2 pi f - lambda)^-1 beta_c``,
``beta_c = V^-1 b``. Every moment is then a combination of the band
integrals

``L(p) = int_f1^f2 f^beta / (j 2 pi f - p) df``

over the poles ``p``: with ``1 / ((j w - p)(-j w - conj(q)))
= (1 / (j w - p) + 1 / (-j w - conj(q))) / (-p - conj(q))``,

``P = int G Re(x x^H) df = g Re(V M V^H)``,
``M_kl = beta_k conj(beta_l) (L_k + conj(L_l)) / (-lambda_k - conj(lambda_l))``,

and the output ``y = d u + sum_p rho_p / (j w - p)`` has the variance
``g (d^2 T + 2 d Re sum_p rho_p L_p + Re sum_pq rho_p conj(rho_q)
(L_p + conj(L_q)) / (-p - conj(q)))``, ``T = int f^beta df``.

Each ``L`` is exact: with ``s = p / (j 2 pi)``,
``int f^beta / (f - s) df = s^beta [ln(f2 - s) - ln(f1 - s)]
+ int (f^beta - s^beta) / (f - s) df``. The last integrand has no
singularity on the band (``f = s`` is removable), and in ``t = ln f`` it is
analytic in a strip of half-width ``pi`` about the real axis, so
Gauss-Legendre nodes in ``t`` converge geometrically; :func:`nodes` takes
enough for a truncation error below ``1e-16`` (the rate follows from the
strip: the Bernstein ellipse through ``+-j pi``).
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from emdamper.vehicle.comfort import weighting

__all__ = [
    "band_integrals",
    "filter_integrals",
    "nodes",
    "output_variance",
    "state_moments",
    "weighted_residues",
]

Array = NDArray[np.float64]
Complex = NDArray[np.complex128]


def nodes(band: tuple[float, float]) -> int:
    """Gauss-Legendre nodes in ``ln f`` for a band's integrals to within ``1e-16``.

    The integrand is analytic within ``+-pi`` of the real ``ln f`` axis; on
    an interval of length ``ell = ln(f2 / f1)`` the error then falls as
    ``rho^(-2 n)`` with ``rho = b + sqrt(1 + b^2)``, ``b = 2 pi / ell``.

    Parameters
    ----------
    band : tuple of float
        ``(f1, f2)`` [Hz], ``0 < f1 < f2``.

    Returns
    -------
    int
        The node count (eight more than the rate asks, for the constant).

    Examples
    --------
    >>> nodes((0.22, 56.6))
    27

    """
    b = 2 * math.pi / math.log(band[1] / band[0])
    rho = b + math.sqrt(1 + b * b)
    return math.ceil(16 * math.log(10) / (2 * math.log(rho))) + 8


@functools.cache
def _gauss_legendre(count: int) -> tuple[Array, Array]:
    # NumPy's rule costs milliseconds to build (an eigenproblem and Newton
    # steps on the Legendre polynomial): once per node count.
    t, w = np.polynomial.legendre.leggauss(count)
    t.setflags(write=False)
    w.setflags(write=False)
    return t, w


def band_integrals(
    poles: Complex, exponent: float, band: tuple[float, float]
) -> tuple[Complex, float]:
    """``L(p) = int_f1^f2 f^beta / (j 2 pi f - p) df`` per pole, and ``T = int f^beta df``.

    Parameters
    ----------
    poles : numpy.ndarray of complex
        The poles ``p`` [rad/s], any shape, none on the band's
        ``j 2 pi f`` (a stable pole never is).
    exponent : float
        ``beta`` [-] of the spectrum ``f^beta``.
    band : tuple of float
        ``(f1, f2)`` [Hz].

    Returns
    -------
    L : numpy.ndarray of complex
        The shape of ``poles`` [Hz^beta s].
    T : float
        ``int_f1^f2 f^beta df`` [Hz^(beta + 1)].

    Examples
    --------
    For ``beta = 0`` and a real pole ``-a``, ``Re L = int a / (a^2 + w^2) df``
    ``= [atan(2 pi f / a)] / (2 pi)``:

    >>> import math
    >>> L, T = band_integrals(np.array([-1.0 + 0j]), 0.0, (0.1, 10.0))
    >>> exact = (math.atan(20 * math.pi) - math.atan(0.2 * math.pi)) / (2 * math.pi)
    >>> bool(np.isclose(L[0].real, exact, rtol=1e-14))
    True
    >>> round(T, 12)
    9.9

    """
    f1, f2 = band
    t, w = _gauss_legendre(nodes(band))
    low, high = math.log(f1), math.log(f2)
    f = np.exp(0.5 * (high - low) * t + 0.5 * (high + low))
    w = 0.5 * (high - low) * w * f  # df = f d(ln f)
    # (the division by 2j pi makes s complex whatever the poles' dtype)
    s = np.asarray(poles, dtype=complex) / (2j * math.pi)  # pragma: no mutate
    s_beta = s**exponent
    smooth = _quotient_sums(s, s_beta, f, f**exponent, w)
    K = s_beta * (np.log(f2 - s) - np.log(f1 - s)) + smooth
    # T without cancellation near beta = -1: f1^(beta+1) expm1((beta+1) ln(f2/f1)) / (beta+1).
    up = exponent + 1
    T = f1**up * math.expm1(up * (high - low)) / up if up else high - low
    return K / (2j * math.pi), T


def _flat(x: Any, shape: tuple[int, ...], tail: tuple[int, ...], dtype: Any = complex) -> Any:
    """``x`` broadcast to ``(*shape, *tail)`` as contiguous rows ``(-1, *tail)``.

    Without a copy where ``x`` has that shape already: for one design the
    wrappers' NumPy calls cost more than the kernels they feed.
    """
    # (every caller passes the kernels' own dtype already: eig's complex
    # residues and poles, float direct terms)
    x = np.asarray(x, dtype=dtype)  # pragma: no mutate
    if x.shape != (*shape, *tail):
        x = np.broadcast_to(x, (*shape, *tail))
    return np.ascontiguousarray(x).reshape(-1, *tail)  # pragma: no mutate (any size < 0 is -1)


def _quotient_sums(s: Complex, s_beta: Complex, f: Array, f_beta: Array, w: Array) -> Complex:
    """``sum_j w_j (f_j^beta - s^beta) / (f_j - s)`` per ``s``, in a compiled loop."""
    from emdamper.vehicle._kernels import quotient_sums

    out = np.empty(s.size, dtype=complex)
    quotient_sums(s.ravel(), np.ascontiguousarray(s_beta).ravel(), f, f_beta, w, out)
    return out.reshape(s.shape)


def _pair_forms(X: Complex, poles: Complex, L: Complex) -> Array:
    """``Re sum_pq X_ip conj(X_jq) (L_p + conj(L_q)) / (-p_p - conj(p_q))``, ``(..., m, m)``.

    For rows ``X`` ``(..., m, n)`` of residues over the poles on the last
    axis; compiled, one design at a time (the pair matrix is never stored
    for the batch).
    """
    from emdamper.vehicle._kernels import chunks, pair_forms

    shape, (m, n) = X.shape[:-2], X.shape[-2:]
    flat = _flat(X, shape, (m, n))
    count = flat.shape[0]
    out = np.empty((count, m, m))
    pair_forms(flat, _flat(poles, shape, (n,)), _flat(L, shape, (n,)), chunks(count), out)
    return out.reshape(*shape, m, m)


def output_variance(rho: Complex, poles: Complex, L: Complex, d: Any, T: float) -> Any:
    """Variance of ``y = d u + sum_p rho_p / (j w - p)`` for ``G = f^beta`` on the band.

    Parameters
    ----------
    rho, poles, L : numpy.ndarray of complex
        Residues [output unit / (input unit s)], poles [rad/s] and their
        :func:`band_integrals`, the poles on the last axis.
    d : float or numpy.ndarray
        The direct gain [output unit per input unit].
    T : float
        ``int f^beta df`` [Hz^(beta + 1)].

    Returns
    -------
    float or numpy.ndarray
        ``int |y|^2 f^beta df`` per design [output unit^2 / input unit^2
        Hz^(beta + 1)].

    """
    cross = (rho * L).sum(axis=-1).real
    pairs = _pair_forms(rho[..., None, :], poles, L)[..., 0, 0]
    return d * d * T + 2 * d * cross + pairs


def state_moments(
    A: Array, b: Array, exponent: float, band: tuple[float, float]
) -> tuple[Array, Array, Complex, Complex, Complex, Complex, float]:
    """The state covariance and the states' correlation with the input on the band.

    Parameters
    ----------
    A : numpy.ndarray
        The loops [1/s], ``(..., n, n)``, stable.
    b : numpy.ndarray
        The input column [state units per input unit], ``(..., n)``
        (broadcast against ``A``'s designs).
    exponent : float
        ``beta`` [-] of the input's spectrum ``f^beta``.
    band : tuple of float
        ``(f1, f2)`` [Hz].

    Returns
    -------
    P : numpy.ndarray
        ``int Re(x x^H) f^beta df``, ``(..., n, n)``.
    r : numpy.ndarray
        ``int Re(x) f^beta df``, ``(..., n)`` (``E[x u]`` for ``G = f^beta``).
    poles, V, coefficients, L : numpy.ndarray of complex
        The eigenvalues ``(..., n)``, eigenvectors ``(..., n, n)``,
        ``V^-1 b`` and the poles' :func:`band_integrals`: an output
        ``c x`` has the residues ``(c V) * coefficients``.
    T : float
        ``int f^beta df``.

    """
    poles, V, coefficients = _modal_form(A, b)
    L, T = band_integrals(poles, exponent, band)
    P = _pair_forms(V * coefficients[..., None, :], poles, L)
    r = (V @ (coefficients * L)[..., None])[..., 0].real
    return P, r, poles, V, coefficients, L, T


def _modal_form(A: Array, b: Array) -> tuple[Complex, Complex, Complex]:
    """``A = V diag(poles) V^-1`` and ``V^-1 b`` per design, compiled.

    LAPACK's ``geev`` costs 25 to 45 us on a 6x6 loop, most of it set-up;
    the unblocked kernel a few. A design the kernel cannot take (its QR not
    converging, a defective loop) goes to LAPACK.
    """
    from emdamper.vehicle._kernels import chunks, modes

    # (A is square and float already, NumPy reads any negative size as -1,
    # and a column per design gives the numbers of a shared one, the kernel
    # reading either: these lines' mutants change no number)
    shape, n = A.shape[:-2], A.shape[-1]  # pragma: no mutate
    flat = np.ascontiguousarray(np.reshape(A, (-1, n, n)), dtype=float)  # pragma: no mutate
    count = flat.shape[0]
    b = np.asarray(b, dtype=float)  # pragma: no mutate
    shared = math.prod(b.shape[:-1]) == 1  # pragma: no mutate
    column = (
        b.reshape(1, n) if shared else np.broadcast_to(b, (*shape, n)).reshape(count, n)
    )  # pragma: no mutate
    poles = np.empty((count, n), dtype=complex)
    V = np.empty((count, n, n), dtype=complex)
    coefficients = np.empty((count, n), dtype=complex)
    found = np.empty(count, dtype=bool)
    modes(flat, np.ascontiguousarray(column), chunks(count), poles, V, coefficients, found)
    for k in np.flatnonzero(~found):
        poles[k], V[k] = np.linalg.eig(flat[k])
        coefficients[k] = np.linalg.solve(V[k], column[0 if shared else k].astype(complex))
    return poles.reshape(*shape, n), V.reshape(*shape, n, n), coefficients.reshape(*shape, n)


@functools.lru_cache(maxsize=256)
def filter_integrals(name: str, exponent: float, band: tuple[float, float]) -> Complex:
    """The :func:`band_integrals` of a weighting filter's poles (the same for every design).

    Parameters
    ----------
    name : {"Wk", "Wd"}
        The ISO 2631-1 weighting.
    exponent : float
        ``beta`` [-] of the spectrum ``f^beta``.
    band : tuple of float
        ``(f1, f2)`` [Hz].

    Returns
    -------
    numpy.ndarray of complex
        One per pole of the filter, in the order of :func:`weighted_residues`
        (read-only: the result is kept for later calls).

    """
    L = band_integrals(_filter_modes(name)[0], exponent, band)[0]
    L.setflags(write=False)
    return L


@functools.cache
def _filter_modes(name: str) -> tuple[Complex, Complex, float]:
    """A weighting's modal form ``W(s) = D + sum_r kappa_r / (s - mu_r)``."""
    Af, Bf, Cf, Df = weighting(name).state_space()
    mu, Vf = np.linalg.eig(Af)
    kappa = (Cf[0] @ Vf) * np.linalg.solve(Vf, Bf[:, 0].astype(complex))
    return mu, kappa, float(Df[0, 0])


def weighted_residues(
    name: str, residues: Complex, poles: Complex, d: Any
) -> tuple[Complex, Complex, Any]:
    """The residues, poles and direct gain of ``W(s) H(s)`` for a weighting ``W``.

    ``H = d + sum_k g_k / (s - lambda_k)`` times ``W = D + sum_r kappa_r /
    (s - mu_r)`` has the residue ``g_k W(lambda_k)`` at each ``lambda_k``
    and ``kappa_r H(mu_r)`` at each ``mu_r`` (no pole of the loop on a
    filter's).

    Parameters
    ----------
    name : {"Wk", "Wd"}
        The ISO 2631-1 weighting.
    residues, poles : numpy.ndarray of complex
        ``g`` and ``lambda`` of ``H``, ``(..., n)``.
    d : float or numpy.ndarray
        ``H``'s direct gain.

    Returns
    -------
    residues, poles : numpy.ndarray of complex
        ``(..., n + r)``.
    direct : float or numpy.ndarray
        ``D d``.

    """
    from emdamper.vehicle._kernels import product_residues

    mu, kappa, D = _filter_modes(name)
    shape, n = poles.shape[:-1], poles.shape[-1]
    count = math.prod(shape)
    joined = np.empty((count, n + mu.size), dtype=complex)
    product_residues(
        _flat(residues, shape, (n,)),
        _flat(poles, shape, (n,)),
        _flat(d, shape, (), dtype=float),  # pragma: no mutate (d is float already)
        kappa,
        mu,
        D,
        joined,
    )
    poles_joined = np.concatenate([poles, np.broadcast_to(mu, (*shape, mu.size))], axis=-1)
    return joined.reshape(*shape, n + mu.size), poles_joined, D * d
