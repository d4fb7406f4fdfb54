"""Two threads against one, on an idle machine and on one with a core kept busy.

    python benchmarks/bench_threads.py           # full sizes, about a minute
    python benchmarks/bench_threads.py --quick   # smaller sizes

Each workload is timed with numba and BLAS on one thread (numba's
``set_num_threads(1)`` and threadpoolctl's limit) and on the machine's
default of two, first idle, then while a busy loop in another process holds
one core (the loop is started here and stopped when the script ends). A
ratio above 1 means two threads were slower than one.
"""

from __future__ import annotations

import argparse
import contextlib
import subprocess
import sys

import numba
import numpy as np
from threadpoolctl import threadpool_limits

from emdamper import ROT, Parameters
from emdamper.simulation import simulate
from emdamper.vehicle import (
    Law,
    build_ride,
    quarter_car,
    random_road,
    ride_metrics,
    simulate_ride,
)
from timing import best_time


def workloads(quick: bool) -> dict[str, object]:
    """The calls to time, each a function of no arguments."""
    scale = 0.1 if quick else 1.0
    t3 = np.arange(1000) * 1e-3
    v3 = np.sin(2 * np.pi * 5 * t3)
    rows = int(1000 * scale)
    t4 = np.arange(10_000) * 1e-4
    v4 = np.sin(2 * np.pi * 5 * t4) * np.linspace(0.5, 1.5, rows)[:, None]
    long = int(1e6 * scale)
    t6 = np.arange(long) * 1e-4
    v6 = np.sin(2 * np.pi * 5 * t6)
    car, law = quarter_car("matlab"), Law("viscous", 1500.0)
    rng = np.random.default_rng(1)

    def family(count: int) -> Parameters:
        return Parameters(
            m_eq=10 ** rng.uniform(0.5, 2.0, count),
            c_eq=10 ** rng.uniform(2, 3, count),
            c_1=np.inf,
            c_m=50.0,
            k_m=10 ** rng.uniform(4.5, 6, count),
        )

    ten, many = build_ride(car, family(10), law), build_ride(car, family(int(1e4 * scale)), law)
    one = build_ride(car, ROT.parameters, law)
    road = random_road("C", 20.0, 500.0 * scale, 1e-3, seed=3)
    return {
        "simulate 1 device x 1e3 samples, force only": lambda: simulate(
            ROT.parameters, t3, v3, outputs=["F"], energy=False
        ),
        f"simulate {rows} devices x 1e4 samples, force only": lambda: simulate(
            ROT.parameters, t4, v4, outputs=["F"], energy=False
        ),
        f"simulate 1 device x {long:.0e} samples, every signal and energy": lambda: simulate(
            ROT.parameters, t6, v6
        ),
        "ride_metrics of 1 design": lambda: ride_metrics(one, "C", 20.0),
        "ride_metrics of 10 designs": lambda: ride_metrics(ten, "C", 20.0),
        f"ride_metrics of {many.A.shape[0]} designs": lambda: ride_metrics(many, "C", 20.0),
        f"simulate_ride, {road.samples:.0e} samples": lambda: simulate_ride(one, road),
    }


@contextlib.contextmanager
def threads(count: int):
    """numba and BLAS on ``count`` threads."""
    before = numba.get_num_threads()
    numba.set_num_threads(count)
    try:
        with threadpool_limits(limits=count, user_api="blas"):
            yield
    finally:
        numba.set_num_threads(before)


@contextlib.contextmanager
def busy_core():
    """Another process that keeps one core busy until the block ends."""
    loop = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        yield
    finally:
        loop.kill()
        loop.wait()


def measure(calls: dict[str, object], repeat: int) -> dict[str, tuple[float, float]]:
    """Per workload, the best time on one thread and on two [s]."""
    out = {}
    for name, call in calls.items():
        call()  # compile and warm
        with threads(1):
            one = best_time(call, repeat)
        with threads(2):
            two = best_time(call, repeat)
        out[name] = (one, two)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    if numba.config.NUMBA_NUM_THREADS < 2:
        sys.exit("numba has one thread on this machine: nothing to compare")
    calls = workloads(args.quick)
    repeat = 3 if args.quick else 7
    idle = measure(calls, repeat)
    with busy_core():
        loaded = measure(calls, repeat)
    print(
        f"{'workload':<58} {'idle 1 / 2 threads':>22} {'ratio':>6}"
        f" {'busy core 1 / 2':>20} {'ratio':>6}"
    )
    worst = 0.0
    for name in calls:
        (i1, i2), (l1, l2) = idle[name], loaded[name]
        worst = max(worst, i2 / i1, l2 / l1)
        print(
            f"{name:<58} {_ms(i1):>10} / {_ms(i2):<9} {i2 / i1:6.2f}"
            f" {_ms(l1):>9} / {_ms(l2):<8} {l2 / l1:6.2f}"
        )
    print(f"\nworst ratio of 2 threads to 1: {worst:.2f} (target <= 1: two threads never slower)")


def _ms(seconds: float) -> str:
    return f"{1e3 * seconds:.3g} ms"


if __name__ == "__main__":
    main()
