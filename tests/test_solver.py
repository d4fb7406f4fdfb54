"""The shared least-squares solver of the fits (emdamper.identification.fitting.solve).

Small problems with known optima, so that each of the solver's choices (the
analytic Jacobian, its fallback, the start clipped just inside the bounds,
the evaluation budget) is seen in what it does.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper.identification.fitting import solve

TARGET = np.array([0.3, -1.2])


class Quadratic:
    """``r(theta) = A (theta - target)`` with a counted Jacobian; the optimum is ``target``."""

    def __init__(self, with_jacobian=True):
        self.A = np.array([[2.0, 0.5], [0.0, 1.0], [1.0, -1.0]])
        self.points = []
        self.jacobian_calls = 0
        if with_jacobian:
            self.jacobian = self._jacobian

    def residual(self, theta):
        self.points.append(np.array(theta))
        return self.A @ (theta - TARGET)

    def _jacobian(self, theta):
        self.jacobian_calls += 1
        return self.A


BOUNDS = (np.array([-5.0, -5.0]), np.array([5.0, 5.0]))


def test_the_problem_s_own_jacobian_is_used():
    problem = Quadratic()
    result = solve(problem, np.zeros(2), BOUNDS)
    assert problem.jacobian_calls >= 1
    # With the exact Jacobian no residual is spent on differences: every
    # evaluation is one of the solver's own.
    assert result.nfev == len(problem.points)
    assert_allclose(result.x, TARGET, atol=1e-12)


def test_without_a_jacobian_it_takes_three_point_differences():
    problem = Quadratic(with_jacobian=False)
    result = solve(problem, np.zeros(2), BOUNDS)
    assert_allclose(result.x, TARGET, atol=1e-9)
    # Each Jacobian by 3-point differences costs 2 evaluations per parameter
    # beyond the residual's own.
    assert len(problem.points) >= result.nfev + 4


def test_a_start_on_a_bound_is_moved_just_inside_it():
    problem = Quadratic()
    start = np.array([-5.0, 5.0])  # on the lower and the upper bound
    solve(problem, start, BOUNDS)
    assert_allclose(problem.points[0], [-5.0 + 1e-9, 5.0 - 1e-9], rtol=0, atol=1e-12)


def test_the_evaluation_budget_is_kept():
    class Slow(Quadratic):
        # A curved residual that takes many steps from far away.
        def residual(self, theta):
            self.points.append(np.array(theta))
            return np.array([10.0 * (theta[1] - theta[0] ** 2), 1.0 - theta[0]])

        def _jacobian(self, theta):
            return np.array([[-20.0 * theta[0], 10.0], [-1.0, 0.0]])

    unlimited = solve(Slow(), np.array([-1.9, 2.0]), BOUNDS)
    assert unlimited.nfev > 3
    assert_allclose(unlimited.x, [1.0, 1.0], atol=1e-10)
    limited = solve(Slow(), np.array([-1.9, 2.0]), BOUNDS, max_nfev=3)
    assert limited.nfev <= 3
    assert limited.status == 0  # stopped by the budget, not converged


@pytest.mark.parametrize("start", [np.zeros(2), np.array([4.0, -4.0])])
def test_exact_data_are_fitted_to_rounding(start):
    # The tolerances at rounding level: the optimum to 1e-14, not 1e-8.
    result = solve(Quadratic(), start, BOUNDS)
    assert_allclose(result.x, TARGET, rtol=0, atol=1e-14)
