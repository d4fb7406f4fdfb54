"""Benchmarks of the identification (issue 5, section 5), measured in one run.

    python benchmarks/bench_identification.py    # ~10 seconds

(1) A five-parameter fit of EHA's ``H_v`` on 200 frequency points with 1 %
noise, from the automatic guess. (2) A joint fit of ten sinusoidal dyno
records of about 1e4 samples each (sine fits to ``H_v``, then the fit),
and the same records by the direct route (the simulated force fitted to
the measured one).

The peer is ``scipy.optimize.curve_fit`` driving python-control: each model
evaluation builds a ``control.tf`` from the network's coefficients and
evaluates it on the imaginary axis. It gets the same start (our automatic
guess), the same log-parameters and the same relative complex residual, so
the ratio measures the evaluation and the optimiser, not the starting point.
For (2) the peer gets our phasors too: the sine fits are linear least squares
that any route shares.
"""

from __future__ import annotations

import math

import control
import numpy as np
from scipy import optimize

from emdamper import EHA
from emdamper.identification import (
    fit_frequency,
    fit_time,
    records_to_frequency,
    synthesize_dyno,
    synthesize_frequency,
)
from emdamper.identification.fitting import log_bounds
from emdamper.identification.frequency_fit import _initial_guess
from emdamper.network import evaluate, transfer_function
from emdamper.parameters import Parameters
from timing import best_time

NAMES = ("m_eq", "c_eq", "c_1", "c_m", "k_m")


def peer_fit(data) -> Parameters:
    """curve_fit on python-control evaluations of H_v (the leaky structure)."""
    s = 2j * math.pi * data.frequency_hz
    weight = 1.0 / (np.abs(data.response) if data.sigma is None else data.sigma)
    target = np.concatenate([data.response.real * weight, data.response.imag * weight])
    guess = _initial_guess([data])
    start = np.log([guess[n] for n in NAMES])

    def model(_, *logs):
        p = Parameters(**dict(zip(NAMES, np.exp(logs), strict=True)))
        rational = transfer_function(p, "H_v")
        system = control.tf(
            np.trim_zeros(rational.numerator, "f"), np.trim_zeros(rational.denominator, "f")
        )
        h = system(s) * weight
        return np.concatenate([h.real, h.imag])

    logs, _ = optimize.curve_fit(model, None, target, p0=start, maxfev=20000)
    return Parameters(**dict(zip(NAMES, np.exp(logs), strict=True)))


def fair_peer_fit(data) -> tuple[Parameters, np.ndarray]:
    """least_squares (trf, our tolerances) on the same residual, with its covariance.

    The residual is what a user would write with emdamper's own evaluation:
    the relative complex error of ``evaluate`` at the data's frequencies, in
    log-parameters, from our start and within our bounds; the Jacobian is
    scipy's 3-point differences, and the covariance ``s^2 (J'J)^-1`` from the
    returned Jacobian (no intervals, no identifiability report).
    """
    s = 2j * math.pi * data.frequency_hz
    weight = data.weights()
    guess = _initial_guess([data])
    start = np.log([guess[n] for n in NAMES])

    def residual(logs):
        p = Parameters(**dict(zip(NAMES, np.exp(logs), strict=True)))
        error = weight * (evaluate(p, "H_v", s) - data.response)
        return np.concatenate([error.real, error.imag])

    low, high = log_bounds(NAMES, {}, guess)
    start = np.clip(start, low + 1e-9, high - 1e-9)
    tol = {"ftol": 1e-15, "xtol": 1e-15, "gtol": 1e-15}
    result = optimize.least_squares(
        residual, start, bounds=(low, high), method="trf", x_scale="jac", **tol
    )
    J = result.jac
    dof = J.shape[0] - J.shape[1]
    covariance = np.linalg.inv(J.T @ J) * (2 * result.cost / dof)
    return Parameters(**dict(zip(NAMES, np.exp(result.x), strict=True))), covariance


def worst_error(p: Parameters) -> float:
    return max(abs(getattr(p, n) / getattr(EHA.parameters, n) - 1) for n in NAMES)


def main() -> None:
    truth = EHA.parameters
    sweep = synthesize_frequency(truth, "H_v", np.logspace(-1, 3, 200), noise=0.01, seed=0)
    ours = best_time(lambda: fit_frequency(sweep, "leaky"))
    ours_auto = best_time(lambda: fit_frequency(sweep))
    peer = best_time(lambda: peer_fit(sweep))
    fair = best_time(lambda: fair_peer_fit(sweep))
    print("(1) 200-point H_v fit, EHA, 1 % noise")
    fitted = fit_frequency(sweep, "leaky")
    error = worst_error(fitted.parameters)
    print(
        f"    emdamper, leaky, with covariance, intervals and identifiability report"
        f" {ours * 1e3:8.1f} ms   error {error:.2%}"
    )
    print(f"    emdamper, model selection (leaky and rigid, AIC) {ours_auto * 1e3:8.1f} ms")
    fair_fit, fair_cov = fair_peer_fit(sweep)
    relative = max(abs(getattr(fair_fit, n) / getattr(fitted.parameters, n) - 1) for n in NAMES)
    # Standard errors of the log-parameters, ours against the peer's covariance.
    spread = max(
        abs(fitted.standard_errors[n] / getattr(fitted.parameters, n) / np.sqrt(fair_cov[i, i]) - 1)
        for i, n in enumerate(NAMES)
    )
    print(
        f"    fair peer: least_squares (trf, same residual, tolerances and bounds, 3-point"
        f" Jacobian) + covariance {fair * 1e3:8.1f} ms   same estimate to {relative:.1e},"
        f" same standard errors to {spread:.1e}"
    )
    print(
        f"    straw man: curve_fit + python-control {peer * 1e3:7.1f} ms"
        f"   error {worst_error(peer_fit(sweep)):.2%}"
    )
    print(f"    ratio fair peer / emdamper (leaky): {fair / ours:.2f}x (target >= 1)")
    print(f"    ratio straw man / emdamper (leaky): {peer / ours:.1f}x")

    records = synthesize_dyno(
        truth,
        0.005,
        np.geomspace(0.5, 40.0, 10),
        noise=0.01,
        seed=0,
        cycles=10,
        samples_per_cycle=1000,
    )
    size = records[0].time.size

    def ours_records(model):
        return fit_frequency(records_to_frequency(records), model)

    phasors = best_time(lambda: records_to_frequency(records))
    joint = best_time(lambda: ours_records("leaky"))
    joint_auto = best_time(lambda: ours_records("auto"))
    data = records_to_frequency(records)
    peer = best_time(lambda: peer_fit(data))
    error = worst_error(ours_records("leaky").parameters)
    print(f"(2) ten dyno records of {size} samples (target < 2 s)")
    print(f"    phasors alone             {phasors * 1e3:8.1f} ms")
    print(f"    emdamper, phasors + leaky {joint * 1e3:8.1f} ms   error {error:.2%}")
    print(f"    emdamper, + model choice  {joint_auto * 1e3:8.1f} ms")
    print(
        f"    phasors + curve_fit + python-control {(phasors + peer) * 1e3:.1f} ms"
        f"   error {worst_error(peer_fit(data)):.2%}"
    )
    print(f"    ratio peer / emdamper (leaky): {(phasors + peer) / joint:.1f}x")
    direct = best_time(lambda: fit_time(records, "leaky", route="direct"), repeat=2)  # one warm
    error = worst_error(fit_time(records, "leaky", route="direct").parameters)
    print(f"    emdamper, direct route (simulated force, leaky) {direct:.2f} s   error {error:.2%}")


if __name__ == "__main__":
    main()
