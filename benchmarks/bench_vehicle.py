"""Benchmarks of the vehicle analysis (issue 4, section 6), measured in one run.

    python benchmarks/bench_vehicle.py           # full sizes, ~1 minute
    python benchmarks/bench_vehicle.py --quick

(1) The stationary metrics of one configuration (ROT on the MATLAB quarter
car, class C at 20 m/s). (2) A sweep over design variants, against looping
python-control (``control.lyap`` on each closed loop) and a naive per-design
spectral integration; the peers are timed on a subset and multiplied out.
(3) The time simulation of 10 km of class C road at 20 m/s sampled at 1 kHz,
as a factor of real time.
"""

from __future__ import annotations

import argparse
import math
import time

import control
import numba
import numpy as np

from emdamper import ROT, Parameters
from emdamper.ride import Law, build_ride
from emdamper.ride_metrics import _weighted, ride_metrics
from emdamper.ride_simulation import simulate_ride
from emdamper.road import random_road
from emdamper.vehicle import quarter_car
from timing import best_time


def designs(count: int) -> Parameters:
    rng = np.random.default_rng(0)
    return Parameters(
        m_eq=10 ** rng.uniform(0.5, 1.5, count),
        c_eq=10 ** rng.uniform(2, 2.7, count),
        c_1=math.inf,
        c_m=50.0,
        k_m=10 ** rng.uniform(5, 6, count),
    )


def with_control(car, p, law) -> float:
    """The peer: python-control's Lyapunov solver on the same augmented loop."""
    model = build_ride(car, p, law)
    A, B, weighted = _weighted(model, ("Wk",))
    P = control.lyap(A, B @ B.T * (2 * math.pi**2 * 256e-6 * 0.01 * 20.0))
    C, _ = weighted["Wk"]
    return float(np.sqrt(C @ P @ C))


def naive_spectral(car, p, law) -> float:
    """The peer: a per-design spectral integral on a dense grid (4000 points)."""
    model = build_ride(car, p, law)
    f = np.logspace(-3, 3, 4000)
    s = 2j * np.pi * f
    n = model.A.shape[0]
    x = np.linalg.solve(
        s[:, None, None] * np.eye(n) - model.A, np.broadcast_to(model.B, (f.size, n, 1))
    )[..., 0]
    acc = x @ model.outputs["body_acceleration"][0]
    return float(
        np.sqrt(
            np.trapezoid(np.abs(acc) ** 2 * 4 * math.pi**2 * 256e-6 * 0.01 * 20.0 * f, np.log(f))
        )
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    car, law = quarter_car("matlab"), Law("viscous", 1500.0)
    model = build_ride(car, ROT.parameters, law)
    ride_metrics(model, "C", 20.0)
    single = best_time(lambda: ride_metrics(model, "C", 20.0), repeat=50)
    single_with_build = best_time(
        lambda: ride_metrics(build_ride(car, ROT.parameters, law), "C", 20.0), repeat=50
    )
    print("\n(1) stationary metrics of one configuration (every metric, both weightings)")
    print(
        f"  ride_metrics: {1e3 * single:.3f} ms; with build_ride: {1e3 * single_with_build:.3f} ms"
    )

    count, peer_count = (1000, 50) if args.quick else (10_000, 200)
    family = designs(count)
    ride_metrics(build_ride(car, family[:2], law), "C", 20.0)
    threads = numba.get_num_threads()
    ours = best_time(lambda: ride_metrics(build_ride(car, family, law), "C", 20.0))
    numba.set_num_threads(1)
    ours_serial = best_time(lambda: ride_metrics(build_ride(car, family, law), "C", 20.0))
    numba.set_num_threads(threads)
    stable = int(np.sum(ride_metrics(build_ride(car, family, law), "C", 20.0).stable))
    singles = [family[i] for i in range(peer_count)]
    start = time.perf_counter()
    for p in singles:
        ride_metrics(build_ride(car, p, law), "C", 20.0)
    loop = (time.perf_counter() - start) * count / peer_count
    start = time.perf_counter()
    for p in singles:
        with_control(car, p, law)
    control_time = (time.perf_counter() - start) * count / peer_count
    start = time.perf_counter()
    for p in singles:
        naive_spectral(car, p, law)
    spectral_time = (time.perf_counter() - start) * count / peer_count
    print(f"\n(2) a sweep over {count} device designs ({stable} with a stable loop)")
    rows = [
        (f"emdamper, one call on the family ({threads} threads)", ours, "every metric"),
        ("emdamper, one call on the family (1 thread)", ours_serial, "every metric"),
        ("emdamper, looped design by design", loop, f"measured on {peer_count}"),
        ("python-control lyap, looped (Wk only)", control_time, f"measured on {peer_count}"),
        (
            "naive spectral integration, looped (body only)",
            spectral_time,
            f"measured on {peer_count}",
        ),
    ]
    for name, seconds, note in rows:
        print(f"  {name:<50} {seconds:9.3f} s  ({seconds / ours:6.1f}x)  {note}")
    print("  (ratios against the default call; the peers run on one thread)")

    road = random_road("C", 20.0, 500.0, 1e-3, seed=1)
    simulate_ride(model, random_road("C", 20.0, 1.0, 1e-3, seed=1))
    simulation = best_time(lambda: simulate_ride(model, road))
    print("\n(3) 10 km of class C at 20 m/s, 1 kHz (500 s, 5e5 samples)")
    print(f"  simulate_ride: {simulation:.3f} s = {500.0 / simulation:.0f}x faster than real time")

    verdict = {True: "met", False: "MISSED"}
    print(
        "\ntargets (issue 4, section 6)"
        + (" -- they are set for the full sizes:" if args.quick else ":")
    )
    factor = 500.0 / simulation
    print(f"  (1) well under 1 ms: {1e3 * single:.2f} ms -> {verdict[single < 1e-3]}")
    for name, peer in (("looping python-control", control_time), ("naive spectral", spectral_time)):
        print(
            f"  (2) >= 100x faster than {name}: {peer / ours:.1f}x -> {verdict[peer / ours >= 100]}"
            f" ({threads} threads; {peer / ours_serial:.1f}x on 1 thread)"
        )
    print(f"  (3) >= 1000x real time: {factor:.0f}x -> {verdict[factor >= 1000]}")


if __name__ == "__main__":
    main()
