"""Benchmarks of the time simulation (issue 3, section 6), measured in one run.

    python benchmarks/bench_simulation.py           # full sizes, ~1 minute
    python benchmarks/bench_simulation.py --quick   # smaller sizes

Peers that loop in Python (scipy.signal.lsim, python-control's
forced_response) are timed on a shorter record and their time per sample
multiplied out, as the table says. The floor of (1) is a compiled scalar
recursion of the same two-state system writing only the force; the floor of
(2) is writing the output array once (numpy.full).
"""

from __future__ import annotations

import argparse
import tracemalloc

import control
import numba
import numpy as np
from scipy import signal

from emdamper import ROT, Parameters, state_space
from emdamper.simulation import Limits, build_plant, discretize, simulate
from timing import best_time, best_times


@numba.njit(cache=True)
def scalar_recursion(p00, p01, p10, p11, u0, u1, e0, e1, c0, c1, dd, v, out):
    """The floor: x_{k+1} = Phi x_k + G_u v_k + G_d (v_{k+1} - v_k), F_k = C x_k + D v_k."""
    a = 0.0
    c = 0.0
    for k in range(v.size):
        out[k] = c0 * a + c1 * c + dd * v[k]
        if k < v.size - 1:
            slope = v[k + 1] - v[k]
            a, c = (
                p00 * a + p01 * c + u0 * v[k] + e0 * slope,
                p10 * a + p11 * c + u1 * v[k] + e1 * slope,
            )


def report(title: str, rows: list[tuple[str, float, str]], reference: float) -> None:
    print(f"\n{title}")
    print(f"  {'method':<56} {'time [s]':>10} {'ratio to emdamper':>18}")
    for name, seconds, note in rows:
        print(f"  {name:<56} {seconds:>10.4g} {seconds / reference:>18.3g}  {note}")


def bench_long(samples: int, peer_samples: int) -> tuple[float, float, float]:
    p = ROT.parameters
    dt = 1e-4
    t = np.arange(samples) * dt
    v = 0.1 * np.sin(2 * np.pi * 5 * t) + 0.05 * np.sin(2 * np.pi * 47 * t)
    full = best_time(lambda: simulate(p, t, velocity=v, c_a=500.0), repeat=1)
    plant = build_plant(p, 500.0)
    discrete = discretize(plant, dt, energy=False)
    Phi, G_u, G_d = discrete.Phi, discrete.G_u[:, 0], discrete.G_d[:, 0]
    C, D = plant.output("F")
    out = np.empty(samples)
    args = (
        Phi[0, 0],
        Phi[0, 1],
        Phi[1, 0],
        Phi[1, 1],
        G_u[0],
        G_u[1],
        G_d[0],
        G_d[1],
        C[0],
        C[1],
        D[0],
    )
    scalar_recursion(*args, v[:10], out[:10])
    ss = state_space(p, 500.0)

    def fair_peer():
        # The best use of SciPy for the same exact result: the first-order-hold
        # discretisation, its transfer function, and lfilter's compiled loop.
        discrete_ss = signal.cont2discrete((ss.A, ss.B, ss.C, ss.D), dt, method="foh")
        num, den = signal.ss2tf(*discrete_ss[:4])
        return signal.lfilter(num[0], den, v)

    # Taken in turns, so that a drifting machine moves all three alike.
    timed = best_times(
        {
            "ours": lambda: simulate(p, t, velocity=v, c_a=500.0, energy=False, outputs=["F"]),
            "lfilter": fair_peer,
            "floor": lambda: scalar_recursion(*args, v, out),
        },
        repeat=5,
    )
    ours, lfilter, floor = timed["ours"], timed["lfilter"], timed["floor"]
    reference = simulate(p, t, velocity=v, c_a=500.0, energy=False, outputs=["F"]).signals["F"]
    agreement = float(np.max(np.abs(fair_peer() - reference)) / np.max(np.abs(reference)))
    short_t, short_v = t[:peer_samples], v[:peer_samples]
    lsim = best_time(lambda: signal.lsim((ss.A, ss.B, ss.C, ss.D), short_v, short_t), repeat=1)
    sys = control.ss(ss.A, ss.B, ss.C, ss.D)
    forced = best_time(lambda: control.forced_response(sys, short_t, short_v), repeat=1)
    scale = samples / peer_samples
    note = f"(measured on {peer_samples:.0e} samples, x{scale:g})"
    rows = [
        ("emdamper.simulate, force only (fast path)", ours, ""),
        ("emdamper.simulate, every signal, power and energy", full, ""),
        (
            "fair peer: cont2discrete('foh') + ss2tf + lfilter",
            lfilter,
            f"(agrees to {agreement:.1e})",
        ),
        ("straw man: scipy.signal.lsim", lsim * scale, note),
        ("straw man: python-control forced_response", forced * scale, note),
        ("floor: compiled scalar recursion (numba)", floor, ""),
    ]
    report(f"(1) {samples:.0e} samples of the linear model (ROT, c_a = 500 N s/m)", rows, ours)
    # Peak memory of the run with every signal, traced on a tenth of the
    # record (numpy reports its buffers to tracemalloc) and given per sample.
    tenth = samples // 10
    tracemalloc.start()
    result = simulate(p, t[:tenth], velocity=v[:tenth], c_a=500.0)
    held, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    del result
    print(
        f"  every signal: peak memory {peak / tenth:.0f} bytes per sample "
        f"({peak / tenth * samples / 1e9:.2g} GB for {samples:.0e} samples), of which "
        f"the result holds {held / tenth:.0f}"
    )
    return lfilter / ours, lsim * scale / ours, forced * scale / ours, ours / floor


def bench_batch(devices: int, samples: int) -> float:
    rng = np.random.default_rng(0)
    family = Parameters(
        m_eq=10 ** rng.uniform(0.5, 2.0, devices),
        c_eq=10 ** rng.uniform(2, 3, devices),
        c_1=10 ** rng.uniform(3.5, 5, devices),
        c_m=50.0,
        k_m=10 ** rng.uniform(4, 5.5, devices),
    )
    t = np.arange(samples) * 1e-4
    v = 0.1 * np.sin(2 * np.pi * 5 * t)
    simulate(family[:2], t, velocity=v, energy=False, outputs=["F"])
    ours = best_time(
        lambda: simulate(family, t, velocity=v, c_a=300.0, energy=False, outputs=["F"])
    )
    floor = best_time(lambda: np.full((devices, samples), 1.0))
    rows = [
        ("emdamper.simulate, batch, force only", ours, ""),
        ("floor: numpy.full of the output", floor, ""),
    ]
    report(f"(2) {devices} devices x {samples:.0e} samples", rows, ours)
    return ours / floor


def bench_nonlinear(samples: int) -> float:
    from emdamper.simulation.engine import run_linear, run_nonlinear

    p = ROT.parameters
    t = np.arange(samples) * 1e-4
    v = 0.3 * np.sin(2 * np.pi * 5 * t)
    limits = Limits(force=300.0, power=200.0, coulomb=20.0)
    simulate(p, t[:100], velocity=v[:100], c_a=3000.0, limits=limits)
    # The two time-stepping engines on the same plant and record.
    plant = build_plant(p, 3000.0, fold_law=False)
    discrete = discretize(plant, 1e-4, energy=False)
    U = np.zeros((1, samples, 3))
    U[0, :, 0] = v
    index, x0 = np.zeros(1, dtype=np.int64), np.zeros((1, 2))
    args = (U, "foh", x0, index, index)
    engines = best_times(
        {
            "linear": lambda: run_linear(discrete, *args, None),
            "nonlinear": lambda: run_nonlinear(
                discrete, plant, *args, 3000.0, "free-end", limits, None
            ),
        },
        repeat=5,
    )
    linear_engine, nonlinear_engine = engines["linear"], engines["nonlinear"]
    linear = best_time(lambda: simulate(p, t, velocity=v, c_a=3000.0), repeat=2)
    nonlinear = best_time(lambda: simulate(p, t, velocity=v, c_a=3000.0, limits=limits), repeat=2)
    rows = [
        ("linear engine (states, inputs, slopes)", linear_engine, ""),
        ("nonlinear engine: force/power limits + friction", nonlinear_engine, ""),
        ("emdamper.simulate, linear (every signal and energy)", linear, ""),
        ("emdamper.simulate, nonlinear (every signal and energy)", nonlinear, ""),
    ]
    report(f"(3) nonlinear engine, {samples:.0e} samples", rows, linear_engine)
    return nonlinear_engine / linear_engine


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    print(
        f"numpy {np.__version__}, numba {numba.__version__}, python-control {control.__version__}"
    )
    if args.quick:
        fair, lsim, forced, floor = bench_long(10**6, 10**5)
        batch = bench_batch(100, 10**4)
        nonlinear = bench_nonlinear(10**5)
    else:
        fair, lsim, forced, floor = bench_long(10**7, 10**6)
        batch = bench_batch(1000, 10**4)
        nonlinear = bench_nonlinear(10**6)
    verdict = {True: "met", False: "MISSED"}
    print(
        "\ntargets (issue 3, section 6)"
        + (" -- they are set for the full sizes:" if args.quick else ":")
    )
    print(f"  (1) ahead of the fair peer (lfilter): {fair:.2f}x -> {verdict[fair >= 1]}")
    print(f"      at or below the compiled floor: {1 / floor:.2f}x -> {verdict[floor <= 1.05]}")
    print(f"      >= 100x faster than lsim: {lsim:.0f}x -> {verdict[lsim >= 100]}")
    print(f"      >= 100x faster than forced_response: {forced:.0f}x -> {verdict[forced >= 100]}")
    print(f"      within 3x of the compiled scalar floor: {floor:.2f}x -> {verdict[floor <= 3]}")
    print(f"  (2) batch within 3x of writing the output: {batch:.2f}x -> {verdict[batch <= 3]}")
    ok = verdict[nonlinear <= 3]
    print(f"  (3) nonlinear engine within 3x of the linear one: {nonlinear:.2f}x -> {ok}")


if __name__ == "__main__":
    main()
