"""Benchmarks of the vehicle analysis (issue 4, section 6), measured in one run.

    python benchmarks/bench_vehicle.py           # full sizes, ~1 minute
    python benchmarks/bench_vehicle.py --quick

(1) The stationary metrics of one configuration (ROT on the MATLAB quarter
car, class C at 20 m/s). (2) A sweep over design variants, against looping
python-control (each design's loop assembled from ``control.ss`` blocks by
``control.feedback`` and ``control.series`` with the Wk filter, then
``control.lyap``; the solver's own share is printed too) and a naive
per-design spectral integration; the peers run on one thread, are timed on
a subset and multiplied out. Ours runs on numba's threads (and is also
timed on one).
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
from emdamper.simulation import build_plant
from emdamper.vehicle import (
    Law,
    QuarterCar,
    build_ride,
    quarter_car,
    random_road,
    ride_metrics,
    simulate_ride,
    weighting,
)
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


INTENSITY = 2 * math.pi**2 * 256e-6 * 0.01 * 20.0  # G_v / 2 of class C at 20 m/s


def vehicle_ss(q) -> control.StateSpace:
    """The quarter car in python-control.

    Inputs (road speed, absorber force), outputs (v, body acceleration).
    """
    A = np.array(
        [
            [0.0, 1.0, 0.0, -1.0],
            [-q.k_s / q.m_s, -q.c_s / q.m_s, 0.0, q.c_s / q.m_s],
            [0.0, 0.0, 0.0, 1.0],
            [q.k_s / q.m_u, q.c_s / q.m_u, -q.k_t / q.m_u, -(q.c_s + q.c_tyre) / q.m_u],
        ]
    )
    B = np.array([[0.0, 0.0], [0.0, 1.0 / q.m_s], [-1.0, 0.0], [q.c_tyre / q.m_u, -1.0 / q.m_u]])
    C = np.array([[0.0, 1.0, 0.0, -1.0], A[1]])
    D = np.array([[0.0, 0.0], [0.0, 1.0 / q.m_s]])
    return control.ss(A, B, C, D)


def device_ss(p, law) -> control.StateSpace:
    """One absorber with its viscous law, from v to the force on the body, wired as feedback.

    Inputs (v, body acc) and outputs (road speed, force), so that it closes
    the vehicle's loop from v to the force.
    """
    plant = build_plant(p, law.gain, "free-end")
    C_F, D_F = plant.output("F")
    B = plant.B[:, :1] @ np.array([[1.0, 0.0]])
    C = np.vstack([np.zeros_like(C_F), C_F])
    D = np.array([[0.0, 0.0], [D_F[0], 0.0]])
    return control.ss(plant.A, B, C, D)


def control_loop(car, p, law, wk) -> control.StateSpace:
    """The peer's assembly of one design: feedback of vehicle and absorber, then Wk in series."""
    closed = control.feedback(vehicle_ss(car), device_ss(p, law), sign=1)
    return control.series(closed[1, 0], wk)


def lyap_rms(system) -> float:
    """python-control's Lyapunov solver on one loop: the RMS of its output."""
    P = control.lyap(system.A, system.B @ system.B.T * INTENSITY)
    return float(np.sqrt(system.C @ P @ system.C.T)[0, 0])


def with_control(car, p, law, wk) -> float:
    """The peer: each design's loop assembled in python-control, then ``control.lyap``."""
    return lyap_rms(control_loop(car, p, law, wk))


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
    # The fair peer: SciPy's Lyapunov solver on the same loop with the Wk and
    # Wd filters' states appended (20 states), given ready-made: the solve
    # alone, before any output or power is formed from it.
    from scipy.linalg import solve_continuous_lyapunov

    A, B, _ = model.weighted(("Wk", "Wd"))
    noise = np.outer(B[:, 0], B[:, 0])
    lyapunov = best_time(lambda: solve_continuous_lyapunov(A, -noise), repeat=50)
    print("\n(1) stationary metrics of one configuration (every metric, both weightings)")
    print(
        f"  ride_metrics: {1e6 * single:.0f} us; with build_ride: {1e6 * single_with_build:.0f} us"
    )
    print(
        f"  fair peer: scipy solve_continuous_lyapunov on the {A.shape[0]}-state loop with Wk and"
        f" Wd appended, the solve alone: {1e6 * lyapunov:.0f} us ({lyapunov / single:.1f}x)"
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
    wk = control.ss(*weighting("Wk").state_space())
    reference = ride_metrics(build_ride(car, family[:peer_count], law), "C", 20.0)
    start = time.perf_counter()
    peer = [with_control(car, p, law, wk) for p in singles]
    control_time = (time.perf_counter() - start) * count / peer_count
    # The peer computes the same number (where the loop is stable).
    stable_peers = reference.stable
    agreement = np.max(
        np.abs(
            np.array(peer)[stable_peers] / reference.weighted_body_acceleration_rms[stable_peers]
            - 1
        )
    )
    systems = [control_loop(car, p, law, wk) for p in singles]
    start = time.perf_counter()
    for system in systems:
        lyap_rms(system)
    lyap_time = (time.perf_counter() - start) * count / peer_count
    start = time.perf_counter()
    for p in singles:
        naive_spectral(car, p, law)
    spectral_time = (time.perf_counter() - start) * count / peer_count
    print(f"\n(2) a sweep over {count} device designs ({stable} with a stable loop)")
    rows = [
        (f"emdamper, one call on the family ({threads} threads)", ours, "every metric"),
        ("emdamper, one call on the family (1 thread)", ours_serial, "every metric"),
        ("emdamper, looped design by design", loop, f"measured on {peer_count}"),
        ("python-control, looped (Wk only)", control_time, f"measured on {peer_count}"),
        ("  of which lyap alone (loops prebuilt)", lyap_time, f"measured on {peer_count}"),
        (
            "naive spectral integration, looped (body only)",
            spectral_time,
            f"measured on {peer_count}",
        ),
    ]
    for name, seconds, note in rows:
        print(f"  {name:<50} {seconds:9.3f} s  ({seconds / ours:6.1f}x)  {note}")
    print("  (ratios against the default call; the peers run on one thread)")
    print(f"  python-control's Wk RMS against ours, stable designs: {agreement:.1e} relative")

    # (2b) the same against python-control for suspension designs (one device).
    rng = np.random.default_rng(1)
    vehicles = QuarterCar(
        m_s=300.0,
        m_u=rng.uniform(30.0, 80.0, count),
        k_s=rng.uniform(12e3, 30e3, count),
        k_t=190e3,
        c_s=rng.uniform(0.0, 2000.0, count),
    )
    ride_metrics(build_ride(vehicles[:2], ROT.parameters, law), "C", 20.0)
    ours_vehicles = best_time(
        lambda: ride_metrics(build_ride(vehicles, ROT.parameters, law), "C", 20.0)
    )
    start = time.perf_counter()
    for i in range(peer_count):
        lyap_rms(control_loop(vehicles[i], ROT.parameters, law, wk))
    control_vehicles = (time.perf_counter() - start) * count / peer_count
    print(f"\n(2b) a sweep over {count} vehicle designs (m_u, k_s, c_s) with the ROT")
    print(f"  emdamper, one call ({threads} threads): {ours_vehicles:.3f} s")
    print(
        f"  python-control, looped (Wk only): {control_vehicles:.3f} s "
        f"({control_vehicles / ours_vehicles:.1f}x), measured on {peer_count}"
    )

    # (2c) the family on a wavy road (w = 2.5): the exact modal route in one
    # call against the grid route (timed on a subset) and the w = 2 call.
    wavy_model = build_ride(car, family, law)
    ride_metrics(wavy_model[:2], "C", 20.0, w=2.5)
    wavy = best_time(lambda: ride_metrics(wavy_model, "C", 20.0, w=2.5), repeat=3)
    grid_count = 20 if args.quick else 100
    grid = best_time(
        lambda: ride_metrics(wavy_model[:grid_count], "C", 20.0, w=2.5, method="spectral"),
        repeat=1,
    )
    grid *= count / grid_count
    modal_part = ride_metrics(wavy_model[:grid_count], "C", 20.0, w=2.5)
    grid_part = ride_metrics(wavy_model[:grid_count], "C", 20.0, w=2.5, method="spectral")
    kept = modal_part.stable
    gaps = np.abs(
        grid_part.body_acceleration_rms[kept] / modal_part.body_acceleration_rms[kept] - 1
    )
    per_design = 1e6 * wavy / count
    print(f"\n(2c) the {count} device designs on a wavy road (w = 2.5)")
    print(f"  emdamper, modal route (exact), one call: {wavy:.3f} s = {per_design:.0f} us a design")
    print(
        f"  emdamper, spectral route (a grid of 200 points per decade): {grid:.3f} s "
        f"({grid / wavy:.0f}x the modal route), measured on {grid_count}"
    )
    print(
        f"  the w = 2 Lyapunov call on the same family: {ours:.3f} s "
        f"(the modal route costs {wavy / ours:.1f}x it)"
    )
    # A resonance with a damping ratio near 1e-3 falls between the grid's
    # points: there the grid is off, not the modal route (tests/test_power_law.py
    # holds the modal route to adaptive quadrature).
    print(
        "  the grid's body acceleration RMS against the modal route's: median "
        f"{np.median(gaps):.1e}, largest {np.max(gaps):.1e} (the most lightly damped design)"
    )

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
    print(
        f"  (1) well under SciPy's Lyapunov solve: {lyapunov / single:.1f}x"
        f" -> {verdict[lyapunov / single >= 2]} (under 100 us: {verdict[single < 1e-4]})"
    )
    for name, peer in (
        ("looping python-control", control_time),
        ("naive spectral", spectral_time),
    ):
        print(
            f"  (2) >= 100x faster than {name}: {peer / ours:.1f}x -> {verdict[peer / ours >= 100]}"
            f" ({threads} threads; {peer / ours_serial:.1f}x on 1 thread)"
        )
    ratio = control_vehicles / ours_vehicles
    print(
        f"  (2b) vehicle designs, >= 100x faster than looping python-control: {ratio:.1f}x"
        f" -> {verdict[ratio >= 100]}"
    )
    print(f"  (3) >= 1000x real time: {factor:.0f}x -> {verdict[factor >= 1000]}")


if __name__ == "__main__":
    main()
