"""Benchmarks of controller synthesis (issue 14, section 5), measured in one run.

    python benchmarks/bench_control.py    # about a minute

(1) One LQR design on the quarter car through the EHA: emdamper's ``lqr``
from the generalized plant, against python-control's ``lqr`` given the
same ``A``, ``B``, ``Q``, ``R`` and ``N`` (the fair peer: the matrices
ready-made, which emdamper builds from the weights itself). (2) 1000 weight
sets, the same two looped (emdamper has no batched synthesis yet: the
ratio is that of the loop). (3) The margins at the actuator input: ours
against ``control.stability_margins`` on the same loop as a state space.

The floor of (1) and (2) is SciPy's ``solve_continuous_are`` alone, on the
same matrices: the Riccati solve both routes make.

(4) Output feedback from the accelerometer and the ride-height sensor: one
LQG design against python-control's ``lqe`` and ``lqr`` given the filter's
and the regulator's matrices (floor: the two Riccati solves); one
H-infinity design against python-control's ``hinfsyn`` on the same scaled
plant (one SB10AD call with its own gamma search), with the norm each
controller's loop reaches beside the gamma each reports (floor: one SB10FD
call, the controller at a given gamma). (5) H-infinity designs over the
weights, both looped, with how many of hinfsyn's loops keep the gamma it
reports: 20 by default (each design takes about half a second),
``--hinf-sets 1000`` for the full sweep (about ten minutes a side).
"""

from __future__ import annotations

import platform

import control
import numpy as np
import scipy
from scipy import linalg

import emdamper
from emdamper import EHA
from emdamper.control import generalized_plant, lqr, stability_margins
from emdamper.control.controller import readings
from emdamper.vehicle import quarter_car
from timing import best_times

CAR = quarter_car("passenger")


def _matrices(plant, weights):
    # The cost's matrices, written out here for the peers.
    names = ("body_acceleration", "suspension_deflection", "tyre_deflection")
    C = np.array([plant.outputs[n][0] for n in names])
    D = np.array([plant.outputs[n][2] for n in names])
    W = np.diag([weights[n] for n in names])
    R = D.T @ W @ D + weights["actuator_force"] * np.eye(plant.B_u.shape[1])
    return C.T @ W @ C, R, C.T @ W @ D


def main(hinf_sets: int = 20) -> None:
    print(
        f"emdamper {emdamper.__version__}, python-control {control.__version__}, "
        f"scipy {scipy.__version__}, Python {platform.python_version()}, {platform.machine()}"
    )
    plant = generalized_plant(CAR, EHA, "absorber")
    weights = {
        "body_acceleration": 1.0,
        "suspension_deflection": 1e4,
        "tyre_deflection": 1e5,
        "actuator_force": 1e-6,
    }
    Q, R, N = _matrices(plant, weights)
    A, B = plant.A, plant.B_u
    ours = lqr(plant, weights)
    K_peer, _, _ = control.lqr(A, B, Q, R, N)
    agreement = np.max(np.abs(ours.gain / K_peer - 1))
    print(f"\n(1) one LQR design, 6 states: gains agree to {agreement:.1e}")
    times = best_times(
        {
            "emdamper lqr (from the weights)": lambda: lqr(plant, weights),
            "python-control lqr (matrices given)": lambda: control.lqr(A, B, Q, R, N),
            "floor: scipy solve_continuous_are": lambda: linalg.solve_continuous_are(
                A, B, Q, R, s=N
            ),
        },
        repeat=50,
    )
    reference = times["emdamper lqr (from the weights)"]
    for name, seconds in times.items():
        print(f"  {name:<40} {seconds * 1e3:8.3f} ms  {seconds / reference:6.2f}x emdamper")

    rng = np.random.default_rng(0)
    sets = [
        {
            "body_acceleration": 1.0,
            "suspension_deflection": 10 ** rng.uniform(3, 5),
            "tyre_deflection": 10 ** rng.uniform(4, 6),
            "actuator_force": 10 ** rng.uniform(-8, -5),
        }
        for _ in range(1000)
    ]
    matrices = [_matrices(plant, w) for w in sets]
    times = best_times(
        {
            "emdamper lqr, looped": lambda: [lqr(plant, w) for w in sets],
            "python-control lqr, looped": lambda: [control.lqr(A, B, *m) for m in matrices],
            "floor: solve_continuous_are, looped": lambda: [
                linalg.solve_continuous_are(A, B, q, r, s=n) for q, r, n in matrices
            ],
        },
        repeat=3,
    )
    reference = times["emdamper lqr, looped"]
    print("\n(2) 1000 weight sets")
    for name, seconds in times.items():
        print(f"  {name:<40} {seconds:8.3f} s   {seconds / reference:6.2f}x emdamper")

    model, M, D = readings(ours, CAR, EHA)
    system = control.ss(model.A, model.commands.B, ours.gain @ M, ours.gain @ D)
    margins = stability_margins(ours, CAR, EHA)
    _, pm, _, _, _, _ = control.stability_margins(system, returnall=True)
    print(
        f"\n(3) margins on the EHA: phase {margins.phase_margin_deg[0]:.6g} deg "
        f"(python-control {float(np.min(np.abs(pm))):.6g})"
    )
    times = best_times(
        {
            "emdamper stability_margins": lambda: stability_margins(ours, CAR, EHA),
            "python-control stability_margins": lambda: control.stability_margins(system),
        },
        repeat=5,
    )
    reference = times["emdamper stability_margins"]
    for name, seconds in times.items():
        print(f"  {name:<40} {seconds * 1e3:8.2f} ms  {seconds / reference:6.2f}x emdamper")
    _output_feedback(hinf_sets)


def _scaled(b):
    # The plant hinfsyn is given: the commands and sensors rescaled as hinf
    # does (D12'D12 = I, D21 D21' = I), so both solve the same problem.
    from emdamper.control.hinf import _inverse_root

    S_u, S_y = _inverse_root(b.D12.T @ b.D12), _inverse_root(b.D21 @ b.D21.T)
    p, m = b.C2.shape[0], b.B2.shape[1]
    parts = (b.A, np.hstack([b.B1, b.B2 @ S_u]), np.vstack([b.C1, S_y @ b.C2]))
    D = np.block(
        [[np.zeros((b.C1.shape[0], b.B1.shape[1])), b.D12 @ S_u], [S_y @ b.D21, np.zeros((p, m))]]
    )
    return (*parts, D), p, m


def _output_feedback_on(model: str, weights: dict, sensors: tuple) -> None:
    from slycot import sb10fd

    from emdamper.control import lqg
    from emdamper.control.hinf import hinf, hinf_norm
    from emdamper.control.lqg import blocks, design_loop

    plant = generalized_plant(CAR, EHA, model)
    b = blocks(plant, weights, sensors)
    W = b.intensity
    Q, R, N = b.C1.T @ b.C1, b.D12.T @ b.D12, b.C1.T @ b.D12
    Vy = np.diag(b.noise) + W * b.D_yw @ b.D_yw.T
    G = plant.B_w * np.sqrt(W)
    print(f"\n(4) output feedback on the {model} model, 2 sensors")
    times = best_times(
        {
            "emdamper lqg (from weights and noise)": lambda: lqg(plant, weights, sensors),
            "python-control lqe + lqr (matrices given)": lambda: (
                control.lqe(b.A, G, b.C2, np.eye(1), Vy),
                control.lqr(b.A, b.B2, Q, R, N),
            ),
            "floor: two solve_continuous_are": lambda: (
                linalg.solve_continuous_are(b.A.T, b.C2.T, G @ G.T, Vy),
                linalg.solve_continuous_are(b.A, b.B2, Q, R, s=N),
            ),
        },
        repeat=20,
    )
    reference = times["emdamper lqg (from weights and noise)"]
    for name, seconds in times.items():
        print(f"  {name:<44} {seconds * 1e3:8.3f} ms  {seconds / reference:6.2f}x emdamper")
    matrices, p, m = _scaled(b)
    P = control.ss(*matrices)
    ours = hinf(plant, weights, sensors)
    _, CL, gamma, _ = control.hinfsyn(P, p, m)
    reached = hinf_norm((CL.A, CL.B, CL.C, CL.D))[0]
    mine = hinf_norm(design_loop(b, ours.system))[0]
    print(
        f"  gamma: emdamper {ours.gamma:.4g} (its loop's norm {mine:.4g}); "
        f"hinfsyn {gamma:.4g} (its loop's norm {reached:.4g})"
    )
    n, inputs, outputs = b.A.shape[0], matrices[1].shape[1], matrices[2].shape[0]
    times = best_times(
        {
            "emdamper hinf (verified bisection)": lambda: hinf(plant, weights, sensors),
            "python-control hinfsyn (one SB10AD)": lambda: control.hinfsyn(P, p, m),
            "floor: one SB10FD at gamma": lambda: sb10fd(
                n, inputs, outputs, m, p, ours.gamma * 1.01, *matrices
            ),
        },
        repeat=3,
    )
    reference = times["emdamper hinf (verified bisection)"]
    for name, seconds in times.items():
        print(f"  {name:<44} {seconds * 1e3:8.1f} ms  {seconds / reference:6.2f}x emdamper")


def _hinf_sweep(weights: dict, sensors: tuple, count: int = 20) -> None:
    # A sweep of H-infinity designs over the weights, looped on both sides
    # (count sets: each design takes about half a second either way).
    from emdamper.control.hinf import hinf, hinf_norm
    from emdamper.control.lqg import blocks

    plant = generalized_plant(CAR, EHA, "absorber")
    rng = np.random.default_rng(1)
    sets = [
        {**weights, "suspension_deflection": 10 ** rng.uniform(3, 5), "actuator_force": 1e-6}
        for _ in range(count)
    ]
    problems = [_scaled(blocks(plant, w, sensors)) for w in sets]
    peers = []
    times = best_times(
        {
            "emdamper hinf, looped": lambda: [hinf(plant, w, sensors) for w in sets],
            "python-control hinfsyn, looped": lambda: peers.extend(
                control.hinfsyn(control.ss(*mats), p, m) for mats, p, m in problems
            ),
        },
        repeat=1,
    )
    honest = sum(
        hinf_norm((cl.A, cl.B, cl.C, cl.D))[0] <= g * (1 + 1e-6) for _, cl, g, _ in peers[:count]
    )
    print(f"\n(5) {count} H-infinity designs over the weights (absorber model)")
    reference = times["emdamper hinf, looped"]
    for name, seconds in times.items():
        print(f"  {name:<44} {seconds:8.2f} s   {seconds / reference:6.2f}x emdamper")
    print(f"  hinfsyn's loops within the gamma it reports: {honest} of {count}")


def _output_feedback(hinf_sets: int) -> None:
    sensors = ("body_acceleration", "suspension_deflection")
    weights = {
        "body_acceleration": 1.0,
        "suspension_deflection": 1e4,
        "tyre_deflection": 1e5,
        "actuator_force": 1e-6,
    }
    for model in ("absorber", "first-order:10"):
        _output_feedback_on(model, weights, sensors)
    _hinf_sweep(weights, sensors, hinf_sets)


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--hinf-sets", type=int, default=20, help="weight sets of the H-infinity sweep (20)"
    )
    main(parser.parse_args().hinf_sets)
