"""How the main paths grow with their size: time and peak memory per item.

    python benchmarks/bench_scaling.py           # up to 1e7 frequencies and samples, 1e6 designs
    python benchmarks/bench_scaling.py --quick   # a decade less everywhere

For each path the size grows by decades; the script prints the time, the
time per item (frequency, device, design or sample), the peak memory the
call allocated (traced by tracemalloc, to which NumPy reports its buffers)
per item, and what the result keeps. A path that scales linearly keeps its
time and memory per item flat.
"""

from __future__ import annotations

import argparse
import time
import tracemalloc
from collections.abc import Callable

import numpy as np

from emdamper import EHA, ROT, Parameters, features, response
from emdamper.simulation import simulate
from emdamper.vehicle import Law, build_ride, quarter_car, ride_metrics


def family(n: int) -> Parameters:
    rng = np.random.default_rng(0)
    return Parameters(
        m_eq=10 ** rng.uniform(0.5, 2.0, n),
        c_eq=10 ** rng.uniform(2.0, 3.0, n),
        c_1=np.inf,
        c_m=50.0,
        k_m=10 ** rng.uniform(4.5, 6.0, n),
    )


def measure(call: Callable[[], object]) -> tuple[float, int, int]:
    """Wall time [s], peak traced memory and memory the result holds [bytes]."""
    call()  # warm: compiled kernels loaded, caches filled
    tracemalloc.start()
    start = time.perf_counter()
    result = call()
    seconds = time.perf_counter() - start
    held, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    del result
    return seconds, peak, held


def table(title: str, unit: str, sizes: list[int], make: Callable[[int], Callable[[], object]]):
    print(f"\n{title}")
    print(f"  {unit:>10} {'time':>10} {'per ' + unit:>14} {'peak/item':>11} {'kept/item':>11}")
    for n in sizes:
        seconds, peak, held = measure(make(n))
        print(
            f"  {n:>10.0e} {seconds:>9.3g}s {1e9 * seconds / n:>11.3g} ns"
            f" {peak / n:>9.0f} B {held / n:>9.0f} B"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    top = 6 if args.quick else 7
    car, law = quarter_car("matlab"), Law("viscous", 1500.0)

    def one_response(n: int) -> Callable[[], object]:
        f = np.logspace(-1, 3, n)
        return lambda: response(EHA.parameters, "H_v", f)

    def sweep(n: int) -> Callable[[], object]:
        p, f = family(n // 500)[:, None], np.logspace(-1, 3, 500)
        return lambda: response(p, "H_v", f)

    def feature_batch(n: int) -> Callable[[], object]:
        p = family(n)
        return lambda: features(p)

    def ride_batch(n: int) -> Callable[[], object]:
        model = build_ride(car, family(n), law)
        return lambda: ride_metrics(model, "C", 20.0)

    def simulation(n: int) -> Callable[[], object]:
        t = np.arange(n) * 1e-4
        v = 0.1 * np.sin(2 * np.pi * 5 * t)
        return lambda: simulate(ROT.parameters, t, v, outputs=["F"], energy=False)

    def full_simulation(n: int) -> Callable[[], object]:
        t = np.arange(n) * 1e-4
        v = 0.1 * np.sin(2 * np.pi * 5 * t)
        return lambda: simulate(ROT.parameters, t, v)

    decades = [10**k for k in range(3, top + 1)]
    table("one response (EHA, H_v)", "freqs", decades, one_response)
    table("a sweep of devices x 500 frequencies", "values", decades[1:], sweep)
    table("features of a family", "devices", [10**k for k in range(2, top)], feature_batch)
    table(
        "ride metrics of a batch (ROT-like, MATLAB car)",
        "designs",
        [10**k for k in range(2, top)],
        ride_batch,
    )
    table("simulation, force only", "samples", [10**k for k in range(4, top + 1)], simulation)
    table(
        "simulation, every signal and energy",
        "samples",
        [10**k for k in range(4, top)],
        full_simulation,
    )


if __name__ == "__main__":
    main()
