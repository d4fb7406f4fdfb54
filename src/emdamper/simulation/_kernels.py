"""Compiled loops (numba) of the time domain: exact stepping and power means.

Imported lazily by the functions that need them, so importing the wing does
not pay for numba's start-up; cached on disk after the first compilation.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from emdamper._jit import parallel

__all__ = [
    "all_finite",
    "bilinear",
    "first_irregular_sample",
    "linear_outputs",
    "linear_states",
    "nonlinear_states",
]


# FMA contraction only, as in linear_outputs: a shorter chain, one rounding.
@numba.njit(cache=True, nogil=True, error_model="numpy", fastmath={"contract"})
def linear_states(
    Phi: NDArray[np.float64],
    G_u: NDArray[np.float64],
    G_d: NDArray[np.float64],
    U: NDArray[np.float64],
    foh: bool,
    x0: NDArray[np.float64],
    device: NDArray[np.int64],
    record: NDArray[np.int64],
    X: NDArray[np.float64],
) -> None:  # pragma: no cover - compiled
    """``X[b, k] = x_k`` of ``x_{k+1} = Phi x_k + G_u u_k + G_d d_k`` for each batch row.

    Batch row ``b`` pairs device ``device[b]`` (``Phi``, ``G_u``, ``G_d``)
    with input record ``record[b]`` (``U[r]``, shape ``(K, m)``) and starts
    from ``x0[b]``; ``d_k = u_{k+1} - u_k`` under a first-order hold, 0 under
    a zero-order hold. ``X[b, 0] = x0[b]``.
    """
    n = Phi.shape[1]
    m = U.shape[2]
    steps = U.shape[1]
    x = np.empty(n)
    new = np.empty(n)
    # The device's matrices transposed, so that the product runs down the
    # columns: the n sums then advance side by side (one vector lane each)
    # instead of one after the other.
    PT = np.empty((n, n))
    GuT = np.empty((m, n))
    GdT = np.empty((m, n))
    for b in range(X.shape[0]):
        d = device[b]
        r = record[b]
        for i in range(n):
            x[i] = x0[b, i]
            for j in range(n):
                PT[j, i] = Phi[d, i, j]
            for j in range(m):
                GuT[j, i] = G_u[d, i, j]
                GdT[j, i] = G_d[d, i, j]
        for k in range(steps):
            for i in range(n):
                X[b, k, i] = x[i]
            if k == steps - 1:
                break
            new[:] = 0.0
            for j in range(m):
                u = U[r, k, j]
                slope = U[r, k + 1, j] - u if foh else 0.0
                for i in range(n):
                    new[i] += GuT[j, i] * u + GdT[j, i] * slope
            for j in range(n):
                xj = x[j]
                for i in range(n):
                    new[i] += PT[j, i] * xj
            for i in range(n):
                x[i] = new[i]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _regular_step(
    time: NDArray[np.float64], k: int, h: float, tolerance: float
) -> bool:  # pragma: no cover - compiled
    # The uniform-step rule, written once: the step from sample k to k + 1
    # is h to within tolerance * h (false for a NaN time).
    return bool(abs(time[k + 1] - time[k] - h) <= tolerance * h)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _limited(
    request: float, v_eq: float, force_limit: float, power_limit: float, semi: float
) -> float:  # pragma: no cover
    # The force limit, then the power limit |F v_eq| <= P, as a force limit
    # P/|v_eq| that relaxes as the speed falls; then, for a semi-active
    # machine (semi > 0, its largest shunt damping), the force between 0 and
    # -semi v_eq: it can only take power from the motion.
    force = min(force_limit, max(-force_limit, request))
    if power_limit < np.inf and v_eq != 0.0:
        cap = power_limit / np.abs(v_eq)
        force = min(cap, max(-cap, force))
    if semi > 0.0:
        if v_eq == 0.0:
            return 0.0
        bound = -semi * v_eq
        force = min(max(bound, 0.0), max(min(bound, 0.0), force))
    return force


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _request(
    law_state: NDArray[np.float64],
    law_input: NDArray[np.float64],
    a: int,
    x: NDArray[np.float64],
    U: NDArray[np.float64],
    r: int,
    k: int,
) -> float:  # pragma: no cover
    # The force machine a's law asks for: law_state[a] . x + law_input[a] .
    # (inputs at k), indexed in place (a slice per step costs more than the sum).
    acc = 0.0
    for j in range(x.size):
        acc += law_state[a, j] * x[j]
    for j in range(U.shape[2]):
        acc += law_input[a, j] * U[r, k, j]
    return acc


@numba.njit(cache=True, nogil=True, error_model="numpy")
def nonlinear_states(
    Phi: NDArray[np.float64],
    G_u: NDArray[np.float64],
    G_d: NDArray[np.float64],
    U: NDArray[np.float64],
    foh: bool,
    x0: NDArray[np.float64],
    device: NDArray[np.int64],
    record: NDArray[np.int64],
    law_state: NDArray[np.float64],
    law_input: NDArray[np.float64],
    v_eq: NDArray[np.int64],
    force_limit: float,
    power_limit: float,
    semi_active: float,
    coulomb: float,
    coulomb_speed: float,
    X: NDArray[np.float64],
    inputs: NDArray[np.float64],
    slopes: NDArray[np.float64],
) -> None:  # pragma: no cover - compiled
    """Step the plant with the nonlinear machine forces and frictions.

    The plant has ``q = e + 2 m`` input columns for ``m`` machines: ``e``
    external records (speeds), then for machine ``a`` its force (column
    ``e + 2a``) and its friction (``e + 2a + 1``). At each sample machine
    ``a``'s force is ``limited(law_state[a] . x + law_input[a] . U_k)`` (the
    law: ``F_cmd - c_a v`` for an absorber, any linear law of a vehicle's
    states), with the power limit on ``|F v_eq|``, ``v_eq`` being state
    ``v_eq[a]``, and for a semi-active machine (``semi_active > 0``) clipped
    to between 0 and ``-semi_active v_eq``; its friction is ``-coulomb tanh(v_eq / coulomb_speed)``.
    Over a step both are held linearly between their values at the start and
    at the end; the end value comes from a predictor step with them held
    constant, the state from the corrector step with them held linearly
    (second order in the step). The inputs and slopes actually used are
    written to ``inputs`` and ``slopes`` for the exact energy accounting.
    """
    n = Phi.shape[1]
    steps = U.shape[1]
    q = U.shape[2]
    m = v_eq.size
    e = q - 2 * m
    x = np.empty(n)
    guess = np.empty(n)
    u = np.empty(q)
    d = np.empty(q)
    for b in range(X.shape[0]):
        dv = device[b]
        r = record[b]
        # This row's device, as 2-D views taken once (not per step).
        P, Gu, Gd = Phi[dv], G_u[dv], G_d[dv]
        laws, law_inputs = law_state[dv], law_input[dv]
        for i in range(n):
            x[i] = x0[b, i]
        for k in range(steps):
            for j in range(e):
                u[j] = U[r, k, j]
            for a in range(m):
                request = _request(laws, law_inputs, a, x, U, r, k)
                speed = x[v_eq[a]]
                u[e + 2 * a] = _limited(request, speed, force_limit, power_limit, semi_active)
                u[e + 2 * a + 1] = -coulomb * np.tanh(speed / coulomb_speed)
            for i in range(n):
                X[b, k, i] = x[i]
            for j in range(q):
                inputs[b, k, j] = u[j]
                slopes[b, k, j] = 0.0
            if k == steps - 1:
                break
            for j in range(e):
                d[j] = U[r, k + 1, j] - u[j] if foh else 0.0
            for j in range(e, q):
                d[j] = 0.0
            for stage in range(2):  # predictor, then corrector
                for i in range(n):
                    acc = 0.0
                    for j in range(n):
                        acc += P[i, j] * x[j]
                    for j in range(q):
                        acc += Gu[i, j] * u[j] + Gd[i, j] * d[j]
                    guess[i] = acc
                if stage == 0:
                    for a in range(m):
                        request = _request(laws, law_inputs, a, guess, U, r, k + 1)
                        speed = guess[v_eq[a]]
                        force = _limited(request, speed, force_limit, power_limit, semi_active)
                        d[e + 2 * a] = force - u[e + 2 * a]
                        d[e + 2 * a + 1] = (
                            -coulomb * np.tanh(speed / coulomb_speed) - u[e + 2 * a + 1]
                        )
            for j in range(q):
                slopes[b, k, j] = d[j]
            for i in range(n):
                x[i] = guess[i]


# Parallel from about 10 ms of work (a row is one device's whole record):
# below that, waking a thread that shares its core costs more than it gains.
# FMA contraction only (no reassociation): the recursion is latency-bound,
# and a fused multiply-add shortens its chain and rounds once instead of twice.
@parallel(
    rows=lambda a: a[-1].shape[0],
    work=lambda a: a[-1].size * a[0].shape[1],
    minimum=5_000_000,
    fastmath={"contract"},
)
def linear_outputs(
    Phi: NDArray[np.float64],
    g_u: NDArray[np.float64],
    g_d: NDArray[np.float64],
    C: NDArray[np.float64],
    d: NDArray[np.float64],
    V: NDArray[np.float64],
    foh: bool,
    x0: NDArray[np.float64],
    device: NDArray[np.int64],
    record: NDArray[np.int64],
    time: NDArray[np.float64],
    tolerance: float,
    status: NDArray[np.int64],
    Y: NDArray[np.float64],
) -> None:  # pragma: no cover - compiled
    """``Y[b, o, k] = C[o] x_k + d[o] v_k`` for a plant driven by the speed alone.

    The lean path of :func:`linear_states`: the single input column ``g_u``,
    ``g_d`` of the speed record ``V[r]`` (shape ``(K,)``), and only the
    requested output rows are written, batch rows in parallel; two-state
    plants (an ideal force source) take an unrolled loop, four rows stepped
    together (their chains interleaved: a single recursion is bound by the
    latency of its multiply-adds, not by the core's throughput).

    The record checks ride along in the same pass, where the latency-bound
    recursion leaves the core idle: ``status[b]`` gets 1 when row ``b``'s
    speed has a value that is not finite, plus 2 when (row 0 only, the
    samples times being shared) ``time`` breaks its first step ``h`` by more
    than ``tolerance * h`` at some sample, as :func:`first_irregular_sample`
    judges it. An empty ``time`` is not checked.
    """
    n = Phi.shape[1]
    rows = Y.shape[0]
    if n == 2:
        # Four rows at a time: their recursions are independent, so the core
        # overlaps four latency-bound chains (about 2x one row's throughput);
        # the rows left over, one at a time.
        full = rows // 4
        for item in numba.prange(full + rows % 4):
            args = (Phi, g_u, g_d, C, d, V, foh, x0, device, record, time, tolerance, status, Y)
            if item < full:
                _two_states(*args, 4 * item)
            else:
                _two_state_row(*args, 4 * full + item - full)
        return
    steps = V.shape[1]
    outputs = C.shape[1]
    for b in numba.prange(rows):
        dv = device[b]
        r = record[b]
        # probe stays 0 unless a speed is inf or nan (then inf * 0 = nan).
        probe = 0.0
        check = b == 0 and time.size > 0
        h = time[1] - time[0] if check else 0.0
        uniform = True
        x = x0[b].copy()
        new = np.empty(n)
        for k in range(steps):
            v = V[r, k]
            probe += v * 0.0
            for o in range(outputs):
                acc = d[dv, o] * v
                for j in range(n):
                    acc += C[dv, o, j] * x[j]
                Y[b, o, k] = acc
            if k < steps - 1:
                if check:
                    uniform = uniform and _regular_step(time, k, h, tolerance)
                slope = V[r, k + 1] - v if foh else 0.0
                for i in range(n):
                    acc = g_u[dv, i] * v + g_d[dv, i] * slope
                    for j in range(n):
                        acc += Phi[dv, i, j] * x[j]
                    new[i] = acc
                x[:] = new
        status[b] = (0 if probe == 0.0 else 1) + (0 if uniform else 2)


@numba.njit(cache=True, nogil=True, error_model="numpy", fastmath={"contract"})
def _further_outputs(
    Y: NDArray[np.float64],
    C: NDArray[np.float64],
    d: NDArray[np.float64],
    b: int,
    dv: int,
    k: int,
    v: float,
    a: float,
    c: float,
) -> None:  # pragma: no cover - compiled
    # The output rows after the first of a two-state plant at sample k.
    for o in range(1, C.shape[1]):
        Y[b, o, k] = d[dv, o] * v + C[dv, o, 0] * a + C[dv, o, 1] * c


@numba.njit(cache=True, nogil=True, error_model="numpy", fastmath={"contract"})
def _two_state_row(
    Phi: NDArray[np.float64],
    g_u: NDArray[np.float64],
    g_d: NDArray[np.float64],
    C: NDArray[np.float64],
    d: NDArray[np.float64],
    V: NDArray[np.float64],
    foh: bool,
    x0: NDArray[np.float64],
    device: NDArray[np.int64],
    record: NDArray[np.int64],
    time: NDArray[np.float64],
    tolerance: float,
    status: NDArray[np.int64],
    Y: NDArray[np.float64],
    b: int,
) -> None:  # pragma: no cover - compiled
    # linear_outputs for the one row b of a two-state plant (as _two_states
    # does four).
    dv, r, steps = device[b], record[b], V.shape[1]
    more = C.shape[1] > 1
    check = b == 0 and time.size > 0
    h = time[1] - time[0] if check else 0.0
    uniform = True
    a, c = x0[b, 0], x0[b, 1]
    p = _lane(Phi, g_u, g_d, C, d, dv)
    probe = 0.0  # stays 0 unless a speed is inf or nan (then inf * 0 = nan)
    for k in range(steps):
        v = V[r, k]
        probe += v * 0.0
        Y[b, 0, k] = p[10] * v + p[8] * a + p[9] * c
        if more:
            _further_outputs(Y, C, d, b, dv, k, v, a, c)
        if k == steps - 1:
            break
        if check:
            uniform = uniform and _regular_step(time, k, h, tolerance)
        a, c = _step(p, v, V[r, k + 1] - v if foh else 0.0, a, c)
    status[b] = (0 if probe == 0.0 else 1) + (0 if uniform else 2)


@numba.njit(cache=True, nogil=True, error_model="numpy", fastmath={"contract"})
def _two_states(
    Phi: NDArray[np.float64],
    g_u: NDArray[np.float64],
    g_d: NDArray[np.float64],
    C: NDArray[np.float64],
    d: NDArray[np.float64],
    V: NDArray[np.float64],
    foh: bool,
    x0: NDArray[np.float64],
    device: NDArray[np.int64],
    record: NDArray[np.int64],
    time: NDArray[np.float64],
    tolerance: float,
    status: NDArray[np.int64],
    Y: NDArray[np.float64],
    first: int,
) -> None:  # pragma: no cover - compiled
    # linear_outputs for the rows first .. first + 3 of two-state plants,
    # stepped together with every lane's state in a scalar (so in a
    # register).
    b0, b1, b2, b3 = first, first + 1, first + 2, first + 3
    d0, d1, d2, d3 = device[b0], device[b1], device[b2], device[b3]
    r0, r1, r2, r3 = record[b0], record[b1], record[b2], record[b3]
    steps = V.shape[1]
    more = C.shape[1] > 1
    check = first == 0 and time.size > 0
    h = time[1] - time[0] if check else 0.0
    uniform = True
    a0, c0, a1, c1 = x0[b0, 0], x0[b0, 1], x0[b1, 0], x0[b1, 1]
    a2, c2, a3, c3 = x0[b2, 0], x0[b2, 1], x0[b3, 0], x0[b3, 1]
    q0, q1, q2, q3 = 0.0, 0.0, 0.0, 0.0  # the probes for a value that is not finite
    # Each lane's constants as a tuple of scalars: the compiler cannot keep
    # array entries in registers across the stores to Y (they might alias).
    p0, p1 = _lane(Phi, g_u, g_d, C, d, d0), _lane(Phi, g_u, g_d, C, d, d1)
    p2, p3 = _lane(Phi, g_u, g_d, C, d, d2), _lane(Phi, g_u, g_d, C, d, d3)
    for k in range(steps):
        v0, v1, v2, v3 = V[r0, k], V[r1, k], V[r2, k], V[r3, k]
        q0 += v0 * 0.0
        q1 += v1 * 0.0
        q2 += v2 * 0.0
        q3 += v3 * 0.0
        Y[b0, 0, k] = p0[10] * v0 + p0[8] * a0 + p0[9] * c0
        Y[b1, 0, k] = p1[10] * v1 + p1[8] * a1 + p1[9] * c1
        Y[b2, 0, k] = p2[10] * v2 + p2[8] * a2 + p2[9] * c2
        Y[b3, 0, k] = p3[10] * v3 + p3[8] * a3 + p3[9] * c3
        if more:
            _further_outputs(Y, C, d, b0, d0, k, v0, a0, c0)
            _further_outputs(Y, C, d, b1, d1, k, v1, a1, c1)
            _further_outputs(Y, C, d, b2, d2, k, v2, a2, c2)
            _further_outputs(Y, C, d, b3, d3, k, v3, a3, c3)
        if k == steps - 1:
            break
        if check:
            uniform = uniform and _regular_step(time, k, h, tolerance)
        a0, c0 = _step(p0, v0, V[r0, k + 1] - v0 if foh else 0.0, a0, c0)
        a1, c1 = _step(p1, v1, V[r1, k + 1] - v1 if foh else 0.0, a1, c1)
        a2, c2 = _step(p2, v2, V[r2, k + 1] - v2 if foh else 0.0, a2, c2)
        a3, c3 = _step(p3, v3, V[r3, k + 1] - v3 if foh else 0.0, a3, c3)
    for b, q in ((b0, q0), (b1, q1), (b2, q2), (b3, q3)):
        status[b] = 0 if q == 0.0 else 1
    status[b0] += 0 if uniform else 2  # only a group with row 0 checks the time


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _lane(
    Phi: NDArray[np.float64],
    g_u: NDArray[np.float64],
    g_d: NDArray[np.float64],
    C: NDArray[np.float64],
    d: NDArray[np.float64],
    dv: int,
) -> tuple[float, ...]:  # pragma: no cover - compiled
    # A two-state plant's constants: Phi (4), g_u (2), g_d (2), the first
    # output's C (2) and d.
    return (
        Phi[dv, 0, 0],
        Phi[dv, 0, 1],
        Phi[dv, 1, 0],
        Phi[dv, 1, 1],
        g_u[dv, 0],
        g_u[dv, 1],
        g_d[dv, 0],
        g_d[dv, 1],
        C[dv, 0, 0],
        C[dv, 0, 1],
        d[dv, 0],
    )


@numba.njit(cache=True, nogil=True, error_model="numpy", fastmath={"contract"})
def _step(
    p: tuple[float, ...], v: float, slope: float, a: float, c: float
) -> tuple[float, float]:  # pragma: no cover - compiled
    # One exact step of a two-state plant (constants from _lane); the
    # inputs' terms first, off the chain from x_k to x_k+1.
    ta = p[4] * v + p[6] * slope
    tc = p[5] * v + p[7] * slope
    return ta + p[0] * a + p[1] * c, tc + p[2] * a + p[3] * c


@numba.njit(cache=True, nogil=True)
def all_finite(x: NDArray[np.float64]) -> bool:  # pragma: no cover - compiled
    """Whether every value of ``x`` (any shape, contiguous or not) is finite.

    One pass that stops at the first bad value, without the boolean
    temporary of ``np.isfinite(x).all()`` (8 MB for a 1e6-sample record).
    """
    for value in x.flat:
        if not np.isfinite(value):
            return False
    return True


@numba.njit(cache=True, nogil=True)
def first_irregular_sample(time: NDArray[np.float64], tolerance: float) -> int:  # pragma: no cover
    """Index of the first sample that is not finite or breaks the uniform step, else -1.

    The step is ``time[1] - time[0]``; sample ``k`` breaks it when
    ``|time[k] - time[k-1] - step| > tolerance * step``. One pass, no
    temporary arrays (a record may hold 1e7 samples).
    """
    step = time[1] - time[0]
    for k in range(time.size):
        if not np.isfinite(time[k]):
            return k
        if k > 0 and not _regular_step(time, k - 1, step, tolerance):
            return k
    return -1


# Parallel from about 10 ms of work, a few thousand designs at a time.
@parallel(rows=lambda a: a[1].shape[0], work=lambda a: a[1].size, minimum=10_000_000, chunk=4096)
def bilinear(
    a: NDArray[np.float64], P: NDArray[np.float64], b: NDArray[np.float64], out: NDArray[np.float64]
) -> None:  # pragma: no cover - compiled
    """``out[k] = a[k] P[k] b[k]^T`` over a batch; ``a`` and ``b`` may be broadcast views."""
    n = P.shape[1]
    for k in numba.prange(P.shape[0]):
        total = 0.0
        for i in range(n):
            row = 0.0
            for j in range(n):
                row += P[k, i, j] * b[k, j]
            total += a[k, i] * row
        out[k] = total
