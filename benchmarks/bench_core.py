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


def bench_features(n_devices: int, n_peer: int) -> float:
    p = family(n_devices, seed=1)
    ours = best_time(lambda: features(p), repeat=3)
    singles = [p[i] for i in range(n_peer)]
    start = time.perf_counter()
    dense = [dense_features(d) for d in singles]
    peer = (time.perf_counter() - start) * n_devices / n_peer
    exact = features(p)
    worst = max(abs(dense[i][2] / exact.resonant_force_gain[i] - 1) for i in range(n_peer))
    rows = [
        ("emdamper.features (exact stationary points)", ours, ""),
        (
            "dense grid (4000 pts) + bounded optimiser, looped",
            peer,
            f"(measured on {n_peer} devices, x{n_devices / n_peer:g})",
        ),
    ]
    report(f"(c) six features of {n_devices:.0e} devices", rows, ours)
    print(f"  largest relative difference of the resonant force gain, dense vs exact: {worst:.1e}")
    return peer / ours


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
    print(f"  (c) >= 1000x faster than grid + optimiser: {feats:.0f}x -> {verdict[feats >= 1000]}")


if __name__ == "__main__":
    main()
