"""The fits' shared machinery (emdamper.identification.fitting): solver, bounds, report, table.

Small problems with known optima, so that each of the solver's choices (the
analytic Jacobian, its fallback, the start clipped just inside the bounds,
the evaluation budget) is seen in what it does; the search bounds, the
uncertainty and the identifiability flags worked out by hand from their
rules on small Jacobians; the result's table row by row.
"""

import math
from types import SimpleNamespace

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import stats

from emdamper import Parameters
from emdamper.identification.fitting import (
    SEARCH_DECADES,
    FitResult,
    log_bounds,
    report,
    solve,
)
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


# --- report: the uncertainty and the identifiability flags, worked by hand ---

FIXED = {"m_eq": 5.0, "c_1": 2e4, "k_m": 1e6}  # f_n = sqrt(k_m / m_eq) / 2 pi = 71.2 Hz


class Linear:
    """Two free log-parameters (c_eq, c_m) on top of fixed ones."""

    free = ("c_eq", "c_m")

    def values(self, theta):
        return {**FIXED, "c_eq": math.exp(theta[0]), "c_m": math.exp(theta[1])}


START = (math.log(300.0), math.log(40.0))


def fitted(J, cost, x=START):
    return SimpleNamespace(x=np.array(x), cost=cost, jac=np.asarray(J, dtype=float))


WIDE = (np.array([-50.0, -50.0]), np.array([50.0, 50.0]))
J0 = np.array([[1.0, 0.2], [0.3, 2.0], [0.5, -0.4], [1.5, 0.1]])


def test_the_standard_errors_and_intervals_are_the_t_intervals_of_s2_inverse_jtj():
    n_obs, cost = 4, 0.02
    fit = report(fitted(J0, cost), Linear(), n_obs, (1.0, 200.0), "leaky", WIDE, 2)
    s2 = 2 * cost / (n_obs - 2)  # the residual sum of squares is 2 cost
    cov = s2 * np.linalg.inv(J0.T @ J0)
    sigma = np.sqrt(np.diag(cov))
    t = stats.t.ppf(0.975, n_obs - 2)
    for i, (name, value) in enumerate([("c_eq", 300.0), ("c_m", 40.0)]):
        assert_allclose(fit.standard_errors[name], value * sigma[i], rtol=1e-12)
        expected = (value / math.exp(t * sigma[i]), value * math.exp(t * sigma[i]))
        assert_allclose(fit.confidence_95[name], expected, rtol=1e-12)
    assert fit.standard_errors["m_eq"] == 0.0 and fit.confidence_95["m_eq"] == (5.0, 5.0)
    assert_allclose(fit.correlation, cov / np.outer(sigma, sigma), rtol=1e-12)
    assert_allclose(fit.residual_rms, math.sqrt(2 * cost / n_obs), rtol=1e-14)
    assert fit.points == 2 and fit.model == "leaky"
    assert all(fit.identifiable.values()) and fit.reasons == {}


def test_with_no_degree_of_freedom_left_the_spread_divides_by_one():
    J = J0[:2]
    fit = report(fitted(J, 0.01), Linear(), 2, (1.0, 200.0), "leaky", WIDE, 1)
    sigma = np.sqrt(np.diag(0.02 * np.linalg.inv(J.T @ J)))
    assert_allclose(fit.standard_errors["c_eq"], 300.0 * sigma[0], rtol=1e-12)


def test_correlated_residuals_take_the_sandwich():
    meat = np.array([[0.5, 0.1], [0.1, 0.2]])
    fit = report(fitted(J0, 0.02), Linear(), 4, (1.0, 200.0), "leaky", WIDE, 2, meat=meat)
    bread = np.linalg.inv(J0.T @ J0)
    sigma = np.sqrt(np.diag(bread @ meat @ bread))
    assert_allclose(fit.standard_errors["c_m"], 40.0 * sigma[1], rtol=1e-12)


def test_a_flat_direction_flags_the_parameters_in_it_and_carries_no_variance():
    J = np.array([[1.0, 1.0], [2.0, 2.0], [0.5, 0.5]])  # only c_eq + c_m is seen
    fit = report(fitted(J, 0.01), Linear(), 3, (1.0, 200.0), "leaky", WIDE, 3)
    for name in ("c_eq", "c_m"):
        assert not fit.identifiable[name]
        assert fit.reasons[name] == "lies in a flat direction of the fit"
    # The pseudo-inverse keeps the seen direction (1, 1)/sqrt 2 only: J'J =
    # 5.25 [[1, 1], [1, 1]] has the singular value 10.5 there, so each
    # parameter's variance is s^2 (1/2) / 10.5 = s^2 / 21, s^2 = 0.02 / 1.
    assert_allclose(fit.standard_errors["c_eq"], 300.0 * math.sqrt(0.02 / 21), rtol=1e-10)


def test_a_wide_interval_is_flagged_with_its_ends_and_an_unbounded_one_is_capped():
    # t sigma = ln 3.5: beyond the factor-3 limit; a tiny singular value
    # (above the flat-direction tolerance) gives t sigma > 700: capped.
    n_obs, cost = 4, 0.02
    s2 = 2 * cost / (n_obs - 2)
    t = stats.t.ppf(0.975, n_obs - 2)
    wanted = math.log(3.5) / t  # sigma of c_eq
    J = np.array([[math.sqrt(s2) / wanted, 0.0], [0.0, 2e-6], [0.0, 0.0], [0.0, 0.0]])
    fit = report(fitted(J, cost), Linear(), n_obs, (1.0, 200.0), "leaky", WIDE, 2)
    low, high = fit.confidence_95["c_eq"]
    assert_allclose((low, high), (300.0 / 3.5, 300.0 * 3.5), rtol=1e-10)
    assert fit.reasons["c_eq"] == (
        f"its 95 % interval spans more than a factor 3 ({low:.3g} to {high:.3g})"
    )
    assert_allclose(fit.confidence_95["c_m"], (40.0 / math.exp(700.0), 40.0 * math.exp(700.0)))


@pytest.mark.parametrize(("offset", "flagged"), [(5e-7, True), (2e-6, False)], ids=["at", "inside"])
def test_a_parameter_within_1e_6_of_a_bound_sits_at_it(offset, flagged):
    for x, expect in (
        ((WIDE[0][0] + offset, math.log(40.0)), "c_eq"),
        ((math.log(300.0), WIDE[1][1] - offset), "c_m"),
    ):
        fit = report(fitted(J0, 0.02, x), Linear(), 4, (1.0, 200.0), "leaky", WIDE, 2)
        assert (fit.reasons.get(expect) == "sits at a bound") == flagged


def test_a_natural_frequency_outside_the_band_flags_only_what_was_fitted():
    # f_n = 71.2 Hz outside 1 .. 50 Hz: m_eq and k_m are held here, so nothing
    # is flagged; with them free, both are.
    fit = report(fitted(J0, 0.02), Linear(), 4, (1.0, 50.0), "leaky", WIDE, 2)
    assert fit.reasons == {}

    class Mass(Linear):
        free = ("m_eq", "k_m")

        def values(self, theta):
            return {"c_eq": 300.0, "c_1": 2e4, "c_m": 40.0, "m_eq": 5.0, "k_m": 1e6}

    fit = report(fitted(J0, 0.02), Mass(), 4, (1.0, 50.0), "leaky", WIDE, 2)
    message = "the natural frequency 71.2 Hz lies outside the measured band"
    assert fit.reasons == {"m_eq": message, "k_m": message}


def test_a_direction_below_1e_7_of_the_largest_singular_value_is_flat():
    # Singular values 10 and 5e-7 (5e-8 of the largest): flat, although not
    # exactly zero; at 2e-6 (2e-7 of it) the direction is seen, barely.
    for small, flat in ((5e-7, True), (2e-6, False)):
        J = np.array([[10.0, 0.0], [0.0, small], [0.0, 0.0]])
        fit = report(fitted(J, 0.01), Linear(), 3, (1.0, 200.0), "leaky", WIDE, 3)
        assert (fit.reasons.get("c_m") == "lies in a flat direction of the fit") == flat
        assert fit.identifiable["c_eq"]


def test_the_band_and_the_bound_checks_include_their_edges():
    # f_n on the band's edge is inside the band; a parameter exactly 1e-6
    # inside its bound sits at it (both ends of each check are inclusive).
    f_n = math.sqrt(1e6 / 5.0) / (2 * math.pi)  # the report's own expression

    class Mass(Linear):
        free = ("m_eq", "k_m")

        def values(self, theta):
            return {"c_eq": 300.0, "c_1": 2e4, "c_m": 40.0, "m_eq": 5.0, "k_m": 1e6}

    for band in ((f_n, 200.0), (1.0, f_n)):
        fit = report(fitted(J0, 0.02), Mass(), 4, band, "leaky", WIDE, 2)
        assert fit.reasons == {}, band
    for x, name in (
        ((WIDE[0][0] + 1e-6, math.log(40.0)), "c_eq"),
        ((math.log(300.0), WIDE[1][1] - 1e-6), "c_m"),
    ):
        fit = report(fitted(J0, 0.02, x), Linear(), 4, (1.0, 200.0), "leaky", WIDE, 2)
        assert fit.reasons.get(name) == "sits at a bound"
