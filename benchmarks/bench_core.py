"""Benchmarks of the core model (issue 2, section 8), measured in one run.

    python benchmarks/bench_core.py            # full sizes, ~2 minutes
    python benchmarks/bench_core.py --quick    # smaller sizes, a smoke run

Prints, for each task, the time of emdamper, of each peer and of the floor,
and the ratios. The peers are run on a subset of the devices when a full run
would take hours; their per-device time is then multiplied out, and the
table says so. The floor is one pass that only writes the complex output
array (``numpy.full``). Nothing here is a pass/fail test of the suite; the
targets are printed beside the measured ratios.
"""

from __future__ import annotations

import argparse
import math
import platform
import time
from collections.abc import Callable

import control
import numpy as np
import scipy
from scipy import optimize, signal

import emdamper
from emdamper import EHA, Parameters, features, response, transfer_function
from timing import best_time


def family(n: int, seed: int = 0) -> Parameters:
    """Random leaky devices spanning the two prototypes' ranges."""
    rng = np.random.default_rng(seed)
    return Parameters(
        m_eq=10 ** rng.uniform(0.5, 2.0, n),
        c_eq=10 ** rng.uniform(2.0, 3.0, n),
        c_1=10 ** rng.uniform(3.5, 5.0, n),
        c_m=50.0,
        k_m=10 ** rng.uniform(4.0, 5.5, n),
    )


def coefficients(p: Parameters, quantity: str = "H_v") -> tuple[np.ndarray, np.ndarray]:
    tf = transfer_function(p, quantity)
    return tf.numerator, tf.denominator


def report(title: str, rows: list[tuple[str, float, str]], reference: float) -> None:
    print(f"\n{title}")
    print(f"  {'method':<52} {'time [s]':>10} {'ratio to emdamper':>18}")
    for name, seconds, note in rows:
        print(f"  {name:<52} {seconds:>10.4g} {seconds / reference:>18.3g}  {note}")


def bench_single(n_frequencies: int) -> None:
    p = EHA.parameters
    f = np.logspace(-3, 5, n_frequencies)
    omega = 2 * np.pi * f
    num, den = coefficients(p)
    system = control.tf(num, den)
    ours = best_time(lambda: response(p, "H_v", f))

    def horner():
        # The fair peer: NumPy's best for the same exact values, Horner on j omega.
        s = 1j * omega
        return ((num[0] * s + num[1]) * s + num[2]) / ((den[0] * s + den[1]) * s + den[2])

    from emdamper._kernels import KERNELS

    kernel = KERNELS.compiled("rational_on_imaginary_axis")
    stacked = np.concatenate([num, den])[None, :]
    out = np.empty((1, n_frequencies), dtype=complex)
    kernel(stacked, omega, out)
    rows = [
        ("emdamper.response", ours, ""),
        ("fair peer: NumPy Horner on j omega", best_time(horner), ""),
        (
            "floor: the compiled kernel alone (output reused)",
            best_time(lambda: kernel(stacked, omega, out)),
            "",
        ),
        (
            "python-control TransferFunction.frequency_response",
            best_time(lambda: system.frequency_response(omega)),
            "",
        ),
        ("scipy.signal.freqs", best_time(lambda: signal.freqs(num, den, worN=omega)), ""),
        (
            "floor: numpy.full of the complex output",
            best_time(lambda: np.full(n_frequencies, 1j)),
            "",
        ),
    ]
    report(f"(a) one response at {n_frequencies:.0e} frequencies", rows, ours)


def bench_sweep(n_devices: int, n_frequencies: int, n_peer: int) -> tuple[float, float]:
    p = family(n_devices)
    f = np.logspace(-1, 3, n_frequencies)
    omega = 2 * np.pi * f
    num, den = coefficients(p)
    ours = best_time(lambda: response(p, "H_v", f), repeat=3)
    floor = best_time(lambda: np.full((n_devices, n_frequencies), 1j), repeat=3)

    def control_loop() -> None:
        for i in range(n_peer):
            control.tf(num[i], den[i]).frequency_response(omega)

    def scipy_loop() -> None:
        for i in range(n_peer):
            signal.freqs(num[i], den[i], worN=omega)

    scale = n_devices / n_peer
    control_time = best_time(control_loop, repeat=1) * scale
    scipy_time = best_time(scipy_loop, repeat=1) * scale
    note = f"(measured on {n_peer} devices, x{scale:g})"
    rows = [
        ("emdamper.response (one call, all devices)", ours, ""),
        ("python-control frequency_response, looped", control_time, note),
        ("scipy.signal.freqs, looped", scipy_time, note),
        ("floor: numpy.full of the complex output", floor, ""),
    ]
    report(f"(b) sweep of {n_devices:.0e} devices x {n_frequencies} frequencies", rows, ours)
    return control_time / ours, ours / floor


def dense_features(p: Parameters) -> tuple[float, ...]:
    """The six features of one device by a dense grid plus a bounded optimiser.

    The straightforward route an engineer would script: evaluate on a dense
    log grid, then refine the best grid point with a bounded scalar optimiser
    to the same accuracy as emdamper's exact roots.
    """
    num_a, den = (np.asarray(c) for c in coefficients(p, "H_a"))
    num_v = coefficients(p, "H_v")[0]
    f = np.logspace(-3, 4, 4000)
    s = 2j * np.pi * f

    def peak(values_at: Callable[[np.ndarray], np.ndarray]) -> tuple[float, float]:
        values = values_at(s)
        i = int(np.clip(np.argmax(values), 1, f.size - 2))
        bounds = (math.log10(f[i - 1]), math.log10(f[i + 1]))
        best = optimize.minimize_scalar(
            lambda e: -values_at(np.array([2j * np.pi * 10**e]))[0],
            bounds=bounds,
            method="bounded",
            # 1e-10 in log10 f is ~2e-10 relative in f: the accuracy emdamper
            # delivers, so both routes answer the same question.
            options={"xatol": 1e-10},
        )
        return 10**best.x, -best.fun

    f_a, g_a = peak(lambda s: np.abs(np.polyval(num_a, s) / np.polyval(den, s)))
    _, g_v = peak(lambda s: np.abs(np.polyval(num_v, s) / np.polyval(den, s)))
    _, phase = peak(
        lambda s: np.degrees(np.angle(np.polyval(num_v, s) / np.polyval(den, s))) - 180.0
    )
    return f_a, abs(num_a[2] / den[2]), g_a, abs(num_v[2] / den[2]), g_v, phase


def six_features_kernel() -> Callable[..., None]:
    """The floor: the six paper features of each device in one compiled pass.

    The same definitions as emdamper.features, each polynomial expanded by
    hand for the one model (``H_a = (c_m s + k_m) / D``, ``H_v = H_a (m s +
    c)``, ``D / c_1`` as in emdamper.network.denominator) and the roots
    taken by emdamper's own compiled cubic: what a fused implementation of
    those six costs. On ``s = j omega`` each ``|H|^2 = Q(u) / P(u)`` in
    ``u = omega^2`` is stationary where ``Q' P - Q P'`` (a quadratic here)
    changes sign, and the phase ``atan(omega I(u) / R(u))`` of ``H_v``
    (``R + j omega I = N_v conj(D)``) where the cubic
    ``(I + 2 u I') R - 2 u I R'`` does.
    """
    import numba

    from emdamper._kernels import KERNELS

    cubic = KERNELS.compiled("_cubic")

    @numba.njit(cache=True, nogil=True)
    def falling(a, b, c, d):
        # The roots of a u^3 + b u^2 + c u + d, NaN where not positive and falling.
        r1, r2, r3 = cubic(a, b, c, d)
        return (
            r1 if r1 > 0.0 and (3.0 * a * r1 + 2.0 * b) * r1 + c < 0.0 else np.nan,
            r2 if r2 > 0.0 and (3.0 * a * r2 + 2.0 * b) * r2 + c < 0.0 else np.nan,
            r3 if r3 > 0.0 and (3.0 * a * r3 + 2.0 * b) * r3 + c < 0.0 else np.nan,
        )

    @numba.njit(cache=True, nogil=True)
    def kernel(m, c, g, c_m, k_m, out):
        for i in range(m.shape[0]):
            series = 1.0 + g[i] * c_m[i]
            d2 = m[i] * series
            d1 = c_m[i] + g[i] * k_m[i] * m[i] + c[i] * series
            d0 = k_m[i] * (1.0 + g[i] * c[i])
            P2, P1, P0 = d2 * d2, d1 * d1 - 2.0 * d0 * d2, d0 * d0
            out[i, 1] = k_m[i] / d0
            out[i, 3] = k_m[i] * c[i] / d0
            # |H_a|^2, Q = a1 u + a0.
            a1, a0 = c_m[i] * c_m[i], k_m[i] * k_m[i]
            out[i, 0] = out[i, 2] = np.nan
            for u in falling(0.0, -a1 * P2, -2.0 * a0 * P2, a1 * P0 - a0 * P1):
                if u == u:  # a quadratic has at most one falling root
                    out[i, 0] = math.sqrt(u) / (2.0 * math.pi)
                    out[i, 2] = math.sqrt((a1 * u + a0) / ((P2 * u + P1) * u + P0))
            # |H_v|^2, N_v = [n2, n1, n0].
            n2, n1, n0 = c_m[i] * m[i], c_m[i] * c[i] + k_m[i] * m[i], k_m[i] * c[i]
            Q2, Q1, Q0 = n2 * n2, n1 * n1 - 2.0 * n0 * n2, n0 * n0
            out[i, 4] = np.nan
            for u in falling(0.0, Q2 * P1 - Q1 * P2, 2.0 * (Q2 * P0 - Q0 * P2), Q1 * P0 - Q0 * P1):
                if u == u:
                    out[i, 4] = math.sqrt(((Q2 * u + Q1) * u + Q0) / ((P2 * u + P1) * u + P0))
            # The phase of H_v.
            R2, R1, R0 = n2 * d2, n1 * d1 - n0 * d2 - n2 * d0, n0 * d0
            I1, I0 = n2 * d1 - n1 * d2, n1 * d0 - n0 * d1
            best = -np.inf
            for u in falling(-I1 * R2, I1 * R1 - 3.0 * I0 * R2, 3.0 * I1 * R0 - I0 * R1, I0 * R0):
                if u == u:
                    phase = math.atan2(math.sqrt(u) * (I1 * u + I0), (R2 * u + R1) * u + R0)
                    best = max(best, math.degrees(phase) - 180.0)
            out[i, 5] = best if best > -np.inf else np.nan

    return kernel


def bench_features(n_devices: int, n_peer: int) -> tuple[float, float]:
    p = family(n_devices, seed=1)
    ours = best_time(lambda: features(p), repeat=3)
    kernel = six_features_kernel()
    columns = [
        np.ascontiguousarray(np.broadcast_to(v, p.shape))
        for v in (p.m_eq, p.c_eq, p.inverse_c_1, p.c_m, p.k_m)
    ]
    six = np.empty((n_devices, 6))
    kernel(*columns, six)
    floor = best_time(lambda: kernel(*columns, six), repeat=3)
    singles = [p[i] for i in range(n_peer)]
    start = time.perf_counter()
    dense = [dense_features(d) for d in singles]
    peer = (time.perf_counter() - start) * n_devices / n_peer
    exact = features(p)
    worst = max(abs(dense[i][2] / exact.resonant_force_gain[i] - 1) for i in range(n_peer))
    names = (
        "resonance_frequency_hz",
        "static_force_gain",
        "resonant_force_gain",
        "static_impedance_gain",
        "resonant_impedance_gain",
        "peak_phase_deg",
    )
    agreement = max(
        float(np.nanmax(np.abs(six[:, k] / getattr(exact, name) - 1)))
        for k, name in enumerate(names)
    )
    rows = [
        ("emdamper.features (exact stationary points, 20 fields)", ours, ""),
        ("floor: the six paper features fused, compiled", floor, "(same definitions)"),
        (
            "dense grid (4000 pts) + bounded optimiser, looped",
            peer,
            f"(measured on {n_peer} devices, x{n_devices / n_peer:g})",
        ),
    ]
    report(f"(c) six features of {n_devices:.0e} devices", rows, ours)
    print(f"  largest relative difference of the resonant force gain, dense vs exact: {worst:.1e}")
    print(f"  the floor's six features against emdamper's: {agreement:.1e} relative at most")
    return peer / ours, ours / floor


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes")
    args = parser.parse_args()
    print(
        f"emdamper {emdamper.__version__}, numpy {np.__version__}, scipy {scipy.__version__}, "
        f"python-control {control.__version__}, Python {platform.python_version()}, "
        f"{platform.machine()}"
    )
    response(EHA.parameters, "H_a", [1.0])  # load the compiled kernel before timing
    if args.quick:
        bench_single(10**5)
        sweep = bench_sweep(10**4, 500, 50)
        feats = bench_features(10**4, 10)
    else:
        bench_single(10**6)
        sweep = bench_sweep(10**5, 500, 200)
        feats = bench_features(10**5, 40)
    print(
        "\ntargets (issue 2, section 8)"
        + (" -- they are set for the full sizes:" if args.quick else ":")
    )
    verdict = {True: "met", False: "MISSED"}
    control_ratio, floor_ratio = sweep
    print(f"  (b) >= 50x faster than looping python-control: {control_ratio:.0f}x")
    print(f"      -> {verdict[control_ratio >= 50]}")
    print(f"  (b) within 3x of the floor: {floor_ratio:.2f}x -> {verdict[floor_ratio <= 3]}")
    grid_ratio, fused_ratio = feats
    print(f"  (c) >= 1000x faster than grid + optimiser: {grid_ratio:.0f}x")
    print(f"      -> {verdict[grid_ratio >= 1000]}")
    print(
        f"  (c) within 2x of a fused closed form: {fused_ratio:.1f}x -> {verdict[fused_ratio <= 2]}"
    )


if __name__ == "__main__":
    main()
