import math
import re

import numpy as np
import pytest

from emdamper import InputError, Parameters
from emdamper.parameters import COMPILED_CHECK, FIELDS, validate_value

GOOD = {"m_eq": 5.6, "c_eq": 250.0, "c_1": math.inf, "c_m": 50.0, "k_m": 2e5}
UNITS = {"m_eq": "kg", "c_eq": "N s/m", "c_1": "N s/m", "c_m": "N s/m", "k_m": "N/m"}


def with_value(name, value):
    return {**GOOD, name: value}


def test_valid_device_keeps_floats():
    p = Parameters(**GOOD)
    assert p.as_dict() == GOOD
    assert all(type(v) is float for v in p.as_dict().values())
    assert p.is_rigid
    assert p.inverse_c_1 == 0.0
    assert p.shape == ()


def test_keyword_only_and_frozen():
    with pytest.raises(TypeError):
        Parameters(5.6, 250.0, math.inf, 50.0, 2e5)  # type: ignore[misc]
    p = Parameters(**GOOD)
    with pytest.raises(AttributeError):
        p.m_eq = 1.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("m_eq", 0.0),
        ("m_eq", -1.0),
        ("m_eq", math.inf),
        ("k_m", 0.0),
        ("k_m", -3.0),
        ("k_m", math.inf),
        ("c_eq", -1e-9),
        ("c_eq", math.inf),
        ("c_m", -1.0),
        ("c_m", math.inf),
        ("c_1", 0.0),
        ("c_1", -5.0),
        ("c_1", -math.inf),
    ]
    + [(n, math.nan) for n in GOOD]
    + [(n, True) for n in GOOD]
    + [(n, "5") for n in GOOD]
    + [(n, None) for n in GOOD]
    + [(n, 1 + 2j) for n in GOOD]
    + [(n, [1.0, "a"]) for n in GOOD],
)
def test_each_rule_names_field_value_unit_and_range(name, value):
    with pytest.raises(InputError) as info:
        Parameters(**with_value(name, value))
    message = str(info.value)
    assert message.startswith(f"{name} = ")
    assert UNITS[name] in message
    assert "must be" in message


def test_zero_is_allowed_for_the_dampings():
    p = Parameters(**with_value("c_eq", 0.0) | {"c_m": 0.0})
    assert p.c_eq == 0.0
    assert p.c_m == 0.0


def test_integers_and_numpy_scalars_are_accepted():
    p = Parameters(m_eq=np.float32(2.0), c_eq=np.int64(3), c_1=10, c_m=0, k_m=100)
    assert p.m_eq == 2.0
    assert type(p.c_eq) is float


def test_arrays_are_validated_elementwise_and_read_only():
    p = Parameters(
        m_eq=np.array([1.0, 2.0]), c_eq=0.0, c_1=np.array([np.inf, 1e4]), c_m=1.0, k_m=1e5
    )
    assert p.shape == (2,)
    assert p.is_rigid.tolist() == [True, False]
    with pytest.raises(ValueError):
        p.m_eq[0] = 5.0
    with pytest.raises(InputError, match=r"m_eq = -2.0 kg"):
        Parameters(m_eq=np.array([1.0, -2.0]), c_eq=0.0, c_1=1.0, c_m=0.0, k_m=1.0)
    with pytest.raises(InputError, match="c_eq"):
        Parameters(**with_value("c_eq", np.array([True, False])))


def test_indexing_a_family_gives_one_device():
    p = Parameters(m_eq=np.array([1.0, 2.0]), c_eq=3.0, c_1=math.inf, c_m=1.0, k_m=1e5)
    assert p[1] == Parameters(m_eq=2.0, c_eq=3.0, c_1=math.inf, c_m=1.0, k_m=1e5)


def test_equality_is_by_value():
    assert Parameters(**GOOD) == Parameters(**GOOD)
    assert Parameters(**GOOD) != Parameters(**with_value("k_m", 1.0))


def test_a_family_whose_fields_do_not_broadcast_is_refused_at_construction():
    # One rule for every family (devices and vehicles): the error comes when
    # the family is made, naming each field's shape, not later from numpy.
    with pytest.raises(
        InputError,
        match=r"the device's fields do not broadcast together: "
        r"m_eq \(3,\), c_eq \(2,\), c_1 \(\), c_m \(\), k_m \(\)",
    ):
        Parameters(m_eq=np.ones(3), c_eq=np.ones(2), c_1=1e4, c_m=1.0, k_m=1e5)
    from emdamper.vehicle import QuarterCar

    with pytest.raises(
        InputError,
        match=r"the vehicle's fields do not broadcast together: "
        r"m_s \(3,\), m_u \(2,\)",
    ):
        QuarterCar(m_s=np.ones(3), m_u=np.ones(2), k_s=1.0, k_t=1.0)


def test_families_index_and_compare_alike():
    from emdamper.vehicle import QuarterCar

    p = Parameters(m_eq=[1.0, 2.0], c_eq=1.0, c_1=np.inf, c_m=0.0, k_m=[3.0, 4.0])
    assert p[1] == Parameters(m_eq=2.0, c_eq=1.0, c_1=np.inf, c_m=0.0, k_m=4.0)
    cars = QuarterCar(m_s=[300.0, 400.0], m_u=40.0, k_s=2e4, k_t=2e5, name="two")
    assert cars[0] == QuarterCar(m_s=300.0, m_u=40.0, k_s=2e4, k_t=2e5, name="two")
    assert cars[0] != QuarterCar(m_s=300.0, m_u=40.0, k_s=2e4, k_t=2e5, name="other")
    assert p.shape == cars.shape == (2,)


@pytest.mark.parametrize(
    ("field", "value", "allowed"),
    [
        ("m_eq", 1e100, "between 1e-30 and 1e+30 kg"),
        ("k_m", 1e-31, "between 1e-30 and 1e+30 N/m"),
        ("c_eq", 1e31, "0 or between 1e-30 and 1e+30 N s/m"),
        ("c_1", 1e-40, "inf or between 1e-30 and 1e+30 N s/m"),
        ("c_m", 2e30, "0 or between 1e-30 and 1e+30 N s/m"),
    ],
)
def test_a_size_the_numerics_cannot_honour_is_refused(field, value, allowed):
    # At 1e100 the responses' products overflow into wrong features.
    import math

    base = {"m_eq": 5.6, "c_eq": 250.0, "c_1": math.inf, "c_m": 50.0, "k_m": 2e5}
    unit = FIELDS[field][0]
    with pytest.raises(InputError) as refused:
        Parameters(**{**base, field: value})
    assert str(refused.value) == (
        f"{field} = {value!r} {unit} is not allowed: {field} must be {allowed} "
        "(beyond, the responses' products overflow)"
    )
    # A family is checked element by element; the edges themselves are allowed.
    with pytest.raises(InputError, match=re.escape(f"{field} = {value!r}")):
        Parameters(**{**base, field: [1.0, value]})
    for edge in (1e-30, 1e30):
        assert Parameters(**{**base, field: edge})


def test_parameters_assumed_valid_are_the_checked_parameters():
    # The fit's inner loop builds candidates without the checks: for valid
    # values the object is equal field by field, arrays included, and its
    # responses are the same.
    from emdamper import EHA
    from emdamper.network import evaluate

    family = {
        "m_eq": np.array([[5.6], [100.0]]),
        "c_eq": np.array([[250.0], [1000.0]]),
        "c_1": np.array([[math.inf], [1.8e4]]),
        "c_m": np.array([[50.0], [50.0]]),
        "k_m": np.array([[2e5], [3.2e4]]),
    }
    for values in (EHA.parameters.as_dict(), family):
        fast, checked = Parameters.assume_valid(**values), Parameters(**values)
        assert fast == checked
        assert fast.shape == checked.shape
        s = 2j * np.pi * np.logspace(-1, 3, 7)
        np.testing.assert_array_equal(evaluate(fast, "H_v", s), evaluate(checked, "H_v", s))


@pytest.mark.parametrize(
    ("bad", "lower", "inclusive", "allow_inf"),
    [
        (np.nan, 0.0, True, False),
        (np.inf, 0.0, True, False),
        (-np.inf, 0.0, True, True),
        (-1e-300, 0.0, True, False),
        (0.0, 0.0, False, False),  # the bound itself, exclusive
        (0.5, 1.0, True, True),
    ],
)
@pytest.mark.parametrize("size", [1000, COMPILED_CHECK + 1000], ids=["numpy", "compiled"])
def test_long_arrays_are_checked_as_short_ones(bad, lower, inclusive, allow_inf, size):
    # Beyond COMPILED_CHECK values one compiled pass copies and checks: the
    # same first offender named, the same private read-only copy returned.
    values = np.linspace(2.0, 3.0, size).reshape(2, -1)
    values.flat[size // 3] = bad
    values.flat[size // 2] = bad * 2 if np.isfinite(bad) and bad else bad  # a second offender
    with pytest.raises(InputError, match=rf"^x = {re.escape(repr(float(bad)))} Hz is not"):
        validate_value("x", values, "Hz", "in range", lower, inclusive, allow_inf)
    good = np.linspace(2.0, 3.0, size).reshape(2, -1)
    good[0, 1] = np.inf if allow_inf else 2.5
    checked = validate_value("x", good, "Hz", "in range", lower, inclusive, allow_inf)
    assert checked is not good and not checked.flags.writeable
    np.testing.assert_array_equal(checked, good)
    good[0, 0] = -7.0  # the caller's array is not the result's
    assert checked[0, 0] == 2.0
