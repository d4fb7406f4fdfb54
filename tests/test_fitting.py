"""The fits' shared machinery (emdamper.identification.fitting): solver, search bounds, table.

Small problems with known optima, so that each of the solver's choices (the
analytic Jacobian, its fallback, the start clipped just inside the bounds,
the evaluation budget) is seen in what it does; the search bounds worked out
by hand from their rule; the result's table row by row.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import Parameters
from emdamper.identification.fitting import SEARCH_DECADES, FitResult, log_bounds, solve
from emdamper.parameters import FIELDS, LARGEST, SMALLEST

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


GUESS = {"m_eq": 5.0, "c_eq": 300.0, "c_1": 2e4, "c_m": 40.0, "k_m": 1e6}
WINDOW = SEARCH_DECADES * math.log(10.0)  # 8 decades either way, in natural logs


def test_without_bounds_the_search_spans_eight_decades_either_way():
    assert SEARCH_DECADES == 8.0
    low, high = log_bounds(("m_eq", "c_m"), {}, GUESS)
    assert_allclose(low, [math.log(5.0 / 1e8), math.log(40.0 / 1e8)], rtol=1e-14)
    assert_allclose(high, [math.log(5.0 * 1e8), math.log(40.0 * 1e8)], rtol=1e-14)


def test_a_user_s_bounds_are_taken_where_they_are_usable():
    # A positive lower bound and a finite upper one are the user's; a lower
    # bound of 0 (or below) and an infinite upper one leave the default.
    low, high = log_bounds(
        ("m_eq", "c_eq", "c_m"),
        {"m_eq": (0.5, 50.0), "c_eq": (0.0, math.inf), "c_m": (-1.0, 80.0)},
        GUESS,
    )
    assert_allclose(low, [math.log(0.5), math.log(300.0) - WINDOW, math.log(40.0) - WINDOW])
    assert_allclose(high, [math.log(50.0), math.log(300.0) + WINDOW, math.log(80.0)])


@pytest.mark.parametrize(
    ("guess", "scale"),
    [
        ({"c_eq": 300.0, "k_m": 1e6, "m_eq": 5.0}, math.sqrt(1e6 * 5.0)),  # sqrt(k m) larger
        ({"c_eq": 9e3, "k_m": 1e6, "m_eq": 5.0}, 9e3),  # c_eq larger
    ],
)
def test_a_free_c_1_is_capped_at_1e9_times_the_damping_scale(guess, scale):
    full = {**GUESS, **guess}
    low, high = log_bounds(("c_1", "c_eq"), {}, full)
    assert_allclose(high[0], math.log(1e9 * scale), rtol=1e-14)
    assert_allclose(low[0], math.log(full["c_1"]) - WINDOW, rtol=1e-14)
    assert_allclose(high[1], math.log(full["c_eq"]) + WINDOW, rtol=1e-14)
    # The user's own bound on c_1 replaces the cap.
    _, given = log_bounds(("c_1",), {"c_1": (1.0, 1e20)}, full)
    assert_allclose(given, [math.log(1e20)], rtol=1e-14)


def test_no_bound_goes_beyond_the_sizes_a_device_may_have():
    floor, ceiling = math.log(SMALLEST), math.log(LARGEST)
    tiny = {**GUESS, "m_eq": 1e-25, "c_m": 1e25}
    low, high = log_bounds(("m_eq", "c_m"), {}, tiny)
    assert low[0] == floor and high[1] == ceiling
    assert_allclose([high[0], low[1]], [math.log(1e-25) + WINDOW, math.log(1e25) - WINDOW])
    # A user's bounds beyond the range are brought inside it too.
    low, high = log_bounds(("m_eq", "c_m"), {"m_eq": (1e35, 1e36), "c_m": (1e-40, 1e-35)}, GUESS)
    assert list(low) == [ceiling, floor] and list(high) == [ceiling, floor]


def result(identifiable):
    p = Parameters(m_eq=5.0, c_eq=300.0, c_1=2e4, c_m=40.0, k_m=1e6)
    names = tuple(FIELDS)
    return FitResult(
        model="leaky",
        parameters=p,
        standard_errors={n: 0.01 * float(getattr(p, n)) for n in names},
        confidence_95={
            n: (0.98 * float(getattr(p, n)), 1.02 * float(getattr(p, n))) for n in names
        },
        correlation=np.eye(5),
        fitted=names,
        identifiable={n: n not in identifiable for n in names},
        reasons={},
        residual_rms=0.0123,
        points=200,
    )


def test_the_table_gives_each_parameter_its_unit_and_flags_only_what_is_not_identifiable():
    table = result(identifiable={"c_1"})._table()
    rows = {name: (value, unit) for name, value, unit in table.rows}
    for name, (unit, *_) in FIELDS.items():
        value, shown_unit = rows[name]
        assert shown_unit == unit
        assert value.endswith(", NOT IDENTIFIABLE") == (name == "c_1"), name
    assert rows["m_eq"][0] == "5 ± 0.05 [4.9, 5.1]"
    assert rows["residual_rms"] == (0.0123, "-")
    assert rows["points"] == (200, "")
