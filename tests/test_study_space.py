"""A study's design space and its Pareto front.

References: NumPy's own ``linspace``/``logspace`` and an outer product by
hand; the Latin hypercube's defining property (one point in each of the
``count`` strata of every variable); a scrambled Sobol sample's balance
(each half of every variable holds half the points); and the Pareto front
against a brute-force dominance check of every pair, on random designs
with ties, duplicates and NaN.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import InputError
from emdamper.study import design_space, dominated, pareto_front


def test_a_grid_is_the_outer_product_in_the_order_given():
    space = design_space(
        {
            "vehicle.c_s": {"linspace": [0.0, 3000.0, 31]},
            "law.c_a": {"logspace": [2.0, 4.0, 21]},
            "road.speed": {"values": ["36 km/h", 20.0, 30]},
        }
    )
    assert space.kind == "grid" and space.shape == (31, 21, 3) and space.size == 1953
    designs = space.designs()
    assert_allclose(designs["vehicle.c_s"][:, 0, 0], np.linspace(0.0, 3000.0, 31), rtol=1e-15)
    assert_allclose(designs["law.c_a"][4, :, 1], np.logspace(2.0, 4.0, 21), rtol=1e-15)
    assert_allclose(designs["road.speed"][7, 3], [10.0, 20.0, 30.0], rtol=1e-15)
    assert [v.unit for v in space.variables] == ["N s/m", "N s/m", "m/s"]


def test_a_latin_hypercube_puts_one_point_in_each_stratum_of_every_variable():
    count = 50
    space = design_space(
        {"device.m_eq": {"bounds": ["1 kg", "101 kg"]}, "law.c_a": {"log_bounds": [1e2, 1e4]}},
        {"method": "lhs", "count": count, "seed": 7},
    )
    points = space.samples
    assert points.shape == (count, 2) and space.shape == (count,)
    linear = np.floor((points[:, 0] - 1.0) / 100.0 * count)
    logarithmic = np.floor((np.log10(points[:, 1]) - 2.0) / 2.0 * count)
    for strata in (linear, logarithmic):
        assert sorted(strata.astype(int)) == list(range(count))
    # Seeded: the same seed, the same sample; another seed, another.
    again = design_space(
        {"device.m_eq": {"bounds": ["1 kg", "101 kg"]}, "law.c_a": {"log_bounds": [1e2, 1e4]}},
        {"method": "lhs", "count": count, "seed": 7},
    )
    assert np.array_equal(again.samples, points)
    other = design_space(
        {"device.m_eq": {"bounds": [1.0, 101.0]}, "law.c_a": {"log_bounds": [1e2, 1e4]}},
        {"method": "lhs", "count": count, "seed": 8},
    )
    assert not np.array_equal(other.samples, points)


def test_a_sobol_sample_is_balanced_and_stays_in_its_box():
    space = design_space(
        {"vehicle.k_s": {"bounds": ["10 kN/m", "30 kN/m"]}, "law.alpha": {"bounds": [0.0, 1.0]}},
        {"method": "sobol", "count": 256, "seed": 1},
    )
    k_s, alpha = space.samples.T
    assert np.all((10e3 <= k_s) & (k_s <= 30e3)) and np.all((0 <= alpha) & (alpha <= 1))
    # A (scrambled) Sobol sequence of 2^m points has exactly 2^(m-1) in each half.
    assert np.sum(k_s < 20e3) == 128 and np.sum(alpha < 0.5) == 128


@pytest.mark.parametrize(
    ("variables", "sample", "match"),
    [
        ({"vehicle.wheels": {"values": [1]}}, None, "variables.vehicle.wheels: unknown place"),
        ({"law.c_a": {"range": [1, 2]}}, None, r"variables.law.c_a = .* give one of values"),
        ({"law.c_a": {"linspace": [1, 2]}}, None, r"law.c_a.linspace = \[1, 2\] .* 3 entries"),
        ({"law.c_a": {"linspace": [1, 2, 0]}}, None, r"linspace\[2\] = 0 .* integer >= 1"),
        ({"law.c_a": {"values": ["3 kg"]}}, None, "has the wrong unit"),
        ({"law.c_a": {"bounds": [5, 1]}}, {"count": 4}, "needs low < high"),
        ({"law.c_a": {"log_bounds": [0, 1]}}, {"count": 4}, "a log range needs low > 0"),
        ({"law.c_a": {"bounds": [0, 1]}}, None, r"need a \[sample\] table"),
        ({"law.c_a": {"values": [1]}}, {"count": 4}, r"a \[sample\] table is for variables"),
        (
            {"law.c_a": {"bounds": [0, 1]}, "law.alpha": {"values": [0.5]}},
            {"count": 4},
            "not both kinds",
        ),
        ({"law.c_a": {"bounds": [0, 1]}}, {"count": 4, "method": "grid"}, "sample.method = 'grid'"),
        ({"law.c_a": {"bounds": [0, 1]}}, {"count": 6, "method": "sobol"}, "a power of 2"),
        ({"law.c_a": {"bounds": [0, 1]}}, {"count": 4, "size": 4}, "sample: unknown key size"),
        ({}, None, "at least one variable"),
    ],
)
def test_bad_variables_are_refused_naming_the_key(variables, sample, match):
    with pytest.raises(InputError, match=match):
        design_space(variables, sample)


def _brute_force(values):
    # Every pair: p is on the front unless some feasible q dominates it.
    keep = []
    for i, p in enumerate(values):
        if np.any(np.isnan(p)):
            continue
        beaten = False
        for j, q in enumerate(values):
            if j != i and not np.any(np.isnan(q)) and np.all(q <= p) and np.any(q < p):
                beaten = True
                break
        if not beaten:
            keep.append(i)
    return keep


@pytest.mark.parametrize("objectives", [2, 3, 4])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_pareto_front_is_the_brute_force_one(objectives, seed):
    rng = np.random.default_rng(seed)
    # Rounded so that ties and duplicates occur; a few designs infeasible.
    values = np.round(rng.normal(size=(300, objectives)), 1)
    values[rng.choice(300, 15, replace=False), rng.integers(objectives)] = np.nan
    values[10] = values[20]  # a duplicate: both or neither on the front
    front = pareto_front(values)
    assert front.tolist() == _brute_force(values)
    assert len(front) > 1


def test_the_pareto_front_of_a_known_trade_off_and_its_refusals():
    # Points on the circle's quarter x^2 + y^2 = 1 trade off; those inside
    # the square beyond it are beaten.
    t = np.linspace(0.0, np.pi / 2, 11)
    front = np.column_stack([np.cos(t), np.sin(t)])
    beaten = front * 1.5 + 0.1
    values = np.vstack([beaten, front])
    assert pareto_front(values).tolist() == list(range(11, 22))
    assert dominated([1.0, 1.0], [[0.5, 1.0]]) and not dominated([1.0, 1.0], [[1.0, 1.0]])
    assert not dominated([1.0, 1.0], np.empty((0, 2)))
    with pytest.raises(InputError, match="one row per design"):
        pareto_front([1.0, 2.0])
    with pytest.raises(InputError, match="infinite"):
        pareto_front([[1.0, np.inf]])
