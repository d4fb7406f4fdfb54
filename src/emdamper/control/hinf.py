"""H-infinity output feedback: the worst case over the road and the sensors' noise.

The same generalized plant as the H2 design (:func:`~emdamper.control.lqg.blocks`):
the road speed and each sensor's noise scaled by their intensities, the
weighted outputs of the LQR cost (with the ISO 2631-1 ``Wk`` filter as the
comfort's weighting filter on a plant built with ``comfort=True``, in the
manner of MATLAB's active-suspension example). The controller minimises the
peak over frequency of the largest singular value of the loop from those
inputs to those outputs, ``||T_zw||_inf < gamma``. Each candidate ``gamma``
gets SLICOT's suboptimal controller (SB10FD, the Glover-Doyle formulas),
and a bisection keeps the smallest ``gamma`` whose controller is verified:
its loop is stable and its norm, computed here (:func:`hinf_norm`), is
below ``gamma``. (python-control's ``hinfsyn`` calls SB10AD, whose search
stops on the closed loop's stability alone: on these plants it reports a
``gamma`` several times below the norm its own controller reaches.) It
needs the optional ``slycot`` package (``pip install "emdamper[hinf]"``).
A sensor that reads the command directly (``D22 != 0``, the body's
acceleration under an ideal force) is handled by a loop shift: the design
is made on ``y - D22 u`` and the controller reads ``y``.

The commands and sensors are rescaled first (``D12'D12 = I``,
``D21 D21' = I``; the norm does not change): small force weights and
noise make the raw problem too near singular for the Riccati solvers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from emdamper.control.controller import Controller
from emdamper.control.lqg import blocks, design_loop, h2, loop_cost, noise_record
from emdamper.control.plant import GeneralizedPlant
from emdamper.errors import InputError
from emdamper.interop import require_control

__all__ = ["hinf", "hinf_norm"]

Array = NDArray[np.float64]
System = tuple[Array, Array, Array, Array]


def hinf_norm(
    system: tuple[Array, Array, Array, Array], f_min: float = 1e-3, f_max: float = 1e5
) -> tuple[float, float]:
    """The peak gain of a stable system over frequency, and where it is.

    Parameters
    ----------
    system : tuple of numpy.ndarray
        ``(A, B, C, D)``.
    f_min, f_max : float
        The band searched [Hz]; 0 and infinity are checked too.

    Returns
    -------
    norm : float
        ``max_f sigma_max(C (2 pi j f I - A)^-1 B + D)`` [output per input].
    frequency_hz : float
        Where it is reached [Hz].

    """
    from scipy import optimize

    A, B, C, D = system
    n = A.shape[0]
    poles, V = np.linalg.eig(A)
    modal = np.linalg.cond(V) < 1e8
    if modal:  # C (sI - A)^-1 B = sum_k c_k b_k / (s - lambda_k)
        left, right = C @ V, np.linalg.solve(V, B)
        residues = left.T[:, :, None] * right[:, None, :]

    def gain(f: float | Array) -> Array:
        s = 2j * np.pi * np.atleast_1d(np.asarray(f, dtype=float))
        if modal:
            H = np.tensordot(1.0 / (s[:, None] - poles), residues, axes=1) + D
        else:
            X = np.linalg.solve(
                s[:, None, None] * np.eye(n) - A, np.broadcast_to(B, (s.size, *B.shape))
            )
            H = C @ X + D
        return np.asarray(np.linalg.svd(H, compute_uv=False)[:, 0], dtype=np.float64)

    grid = np.geomspace(f_min, f_max, 4000)
    values = gain(grid)
    k = int(np.argmax(values))
    best, where = float(values[k]), float(grid[k])
    low, high = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    found = optimize.minimize_scalar(
        lambda f: -float(gain(f)[0]),
        bounds=(low, high),
        method="bounded",
        options={"xatol": 1e-9 * high},
    )
    if -found.fun > best:
        best, where = float(-found.fun), float(found.x)
    dc = float(np.linalg.svd(D - C @ np.linalg.solve(A, B), compute_uv=False)[0])
    top = float(np.linalg.svd(D, compute_uv=False)[0]) if D.size else 0.0
    if dc > best:
        best, where = dc, 0.0
    if top > best:
        best, where = top, math.inf
    return best, where


def _candidate(
    P: tuple[Array, Array, Array, Array], p: int, m: int, gamma: float
) -> tuple[Array, Array, Array, Array] | None:
    """SB10FD's controller at ``gamma`` (scaled problem), if it gives one."""
    from slycot import exceptions, sb10fd  # type: ignore[import-untyped]

    A, B, C, D = P
    try:
        K = sb10fd(A.shape[0], B.shape[1], C.shape[0], m, p, gamma, A, B, C, D)
    except (exceptions.SlycotError, ValueError, ArithmeticError):
        return None
    return tuple(np.asarray(x, dtype=float) for x in K[:4])  # type: ignore[return-value]


def _verified(
    P: tuple[Array, Array, Array, Array], p: int, m: int, gamma: float
) -> tuple[Array, Array, Array, Array] | None:
    """The controller at ``gamma`` when its loop is stable with norm below ``gamma``."""
    K = _candidate(P, p, m, gamma)
    if K is None:
        return None
    A, B, C, D = P
    k = B.shape[1] - m
    # The loop of the scaled problem: D22 = 0 there.
    loop = _lft(A, B[:, :k], B[:, k:], C[:-p], D[:-p, :k], D[:-p, k:], C[-p:], D[-p:, :k], K)
    if not np.all(np.linalg.eigvals(loop[0]).real < 0):
        return None
    return K if hinf_norm(loop)[0] <= gamma * (1 + 1e-9) else None


def _lft(
    A: Array,
    B1: Array,
    B2: Array,
    C1: Array,
    D11: Array,
    D12: Array,
    C2: Array,
    D21: Array,
    K: tuple[Array, Array, Array, Array],
) -> tuple[Array, Array, Array, Array]:
    # u = C_k x_k + D_k y, y = C2 x + D21 w (no D22).
    A_k, B_k, C_k, D_k = K
    return (
        np.block([[A + B2 @ D_k @ C2, B2 @ C_k], [B_k @ C2, A_k]]),
        np.vstack([B1 + B2 @ D_k @ D21, B_k @ D21]),
        np.hstack([C1 + D12 @ D_k @ C2, D12 @ C_k]),
        D11 + D12 @ D_k @ D21,
    )


def _bisect(
    P: Any, p: int, m: int, high: float, tolerance: float
) -> tuple[tuple[Array, Array, Array, Array], float]:
    """The smallest verified ``gamma`` below ``high`` to ``tolerance``, and its controller."""
    matrices: System = tuple(  # type: ignore[assignment]
        np.asarray(x, dtype=np.float64) for x in (P.A, P.B, P.C, P.D)
    )
    best = None
    for _ in range(40):
        best = _verified(matrices, p, m, high)
        if best is not None:
            break
        high *= 2.0
    if best is None:
        raise InputError("no stabilising H-infinity controller on this plant")
    low = 0.0
    while high - low > tolerance * high:
        middle = 0.5 * (low + high)
        K = _verified(matrices, p, m, middle)
        if K is None:
            low = middle
        else:
            best, high = K, middle
    return best, high


def _inverse_root(R: Array) -> Array:
    values, vectors = np.linalg.eigh(R)
    return np.asarray(vectors @ np.diag(values**-0.5) @ vectors.T)


def hinf(
    plant: GeneralizedPlant,
    weights: Mapping[str, float],
    sensors: tuple[str, ...],
    noise: Mapping[str, float] | None = None,
    road_intensity: float | None = None,
    tolerance: float = 1e-3,
) -> Controller:
    """Design the H-infinity output feedback.

    Parameters
    ----------
    plant : GeneralizedPlant
        The design model (with ``comfort=True`` to weight the ``Wk``-weighted
        acceleration).
    weights : mapping of str to float
        The weights of the outputs [SI, on the square of each output], as
        for :func:`~emdamper.control.lqr.lqr` (each output times the square
        root of its weight).
    sensors : tuple of str
        What the controller reads.
    noise : mapping of str to float, optional
        Per sensor, its noise's one-sided density [unit/sqrt(Hz)]
        (:data:`~emdamper.control.lqg.DEFAULT_NOISE` for the others): the
        scale of that sensor's disturbance input.
    road_intensity : float, optional
        The scale of the road input [(m/s)^2 s] (class C at 20 m/s).
    tolerance : float
        The bisection stops when ``gamma`` is known to this relative
        accuracy [-], in (0, 0.1].

    Returns
    -------
    Controller
        ``method = "hinf"``, its ``gamma`` [1] the achieved bound, its cost the
        design loop's H2 value (infinite when the controller has a direct
        term).

    Raises
    ------
    InputError
        When python-control or slycot is missing, as
        :func:`~emdamper.control.lqg.lqg` for bad input, or when no
        stabilising controller is found.

    """
    control = require_control()
    try:
        import slycot  # noqa: F401  (SLICOT's H-infinity routines)
    except ImportError:
        raise InputError(
            'H-infinity synthesis needs the slycot package: pip install "emdamper[hinf]"'
        ) from None
    if not (0.0 < tolerance <= 0.1):
        raise InputError(f"tolerance = {tolerance!r} is not allowed: it must be in (0, 0.1]")
    b = blocks(plant, weights, sensors, noise, road_intensity)
    p, m = len(b.sensors), b.B2.shape[1]
    # The commands and the sensors rescaled so that D12'D12 = I and
    # D21 D21' = I (the norm from w to z does not change): with a force
    # weight of 1e-6 and noise of 1e-5 the raw problem is too near singular
    # for SLICOT's Riccati solvers.
    S_u, S_y = _inverse_root(b.D12.T @ b.D12), _inverse_root(b.D21 @ b.D21.T)
    P = control.ss(
        b.A,
        np.hstack([b.B1, b.B2 @ S_u]),
        np.vstack([b.C1, S_y @ b.C2]),
        np.block(
            [
                [np.zeros((b.C1.shape[0], b.B1.shape[1])), b.D12 @ S_u],
                [S_y @ b.D21, np.zeros((p, m))],
            ]
        ),
    )
    # Start above the norm the H2 optimum reaches (a stabilising
    # controller), raised until SB10FD's own controller is verified.
    optimum = h2(plant, weights, sensors, noise, road_intensity).system
    assert optimum is not None
    start = design_loop(b, optimum)
    K, gamma = _bisect(P, p, m, 1.01 * hinf_norm(start)[0], tolerance)
    A0, B0, C0, D0 = (
        np.asarray(x, dtype=np.float64) for x in (K[0], K[1] @ S_y, S_u @ K[2], S_u @ K[3] @ S_y)
    )
    # Loop shift: K0 reads y - D22 u; with E = I + D0 D22 the controller
    # that reads y is u = E^-1 (C0 x_k + D0 y), x_k' = A0 x_k + B0 (y - D22 u).
    E = np.eye(m) + D0 @ b.D22
    C_k, D_k = np.linalg.solve(E, C0), np.linalg.solve(E, D0)
    system: System = tuple(  # type: ignore[assignment]
        np.asarray(x, dtype=np.float64)
        for x in (A0 - B0 @ b.D22 @ C_k, B0 - B0 @ b.D22 @ D_k, C_k, D_k)
    )
    loop = design_loop(b, system)
    poles, cost = loop_cost(loop)
    return Controller(
        method="hinf",
        design_model=plant.design_model,
        states=plant.states,
        commands=plant.commands,
        gain=np.zeros((m, len(plant.states))),
        weights=b.weights,
        closed_loop_poles=poles,
        cost=cost,
        sensors=b.sensors,
        system=system,
        controller_states=tuple(f"controller_{i + 1}" for i in range(A0.shape[0])),
        noise=noise_record(b),
        gamma=float(gamma),
    )
