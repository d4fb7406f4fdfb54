import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import InputError
from emdamper.vehicle import comfort_band, weighting
from tolerances import PUBLISHED

# ISO 2631-1:1997, Table 3: weighting factors x 1000 at the one-third-octave
# band centres (nominal frequencies), rounded to three digits in the standard.
THIRD_OCTAVES = [
    0.5,
    0.63,
    0.8,
    1.0,
    1.25,
    1.6,
    2.0,
    2.5,
    3.15,
    4.0,
    5.0,
    6.3,
    8.0,
    10.0,
    12.5,
    16.0,
    20.0,
    25.0,
    31.5,
    40.0,
    50.0,
    63.0,
    80.0,
]
WK = [
    418,
    459,
    477,
    482,
    484,
    494,
    531,
    631,
    804,
    967,
    1039,
    1054,
    1036,
    988,
    902,
    768,
    636,
    513,
    405,
    314,
    246,
    186,
    132,
]
WD = [853, 944, 992, 1011, 1008, 968, 890, 776, 642, 512, 409, 323, 253]


def test_wk_against_the_iso_2631_table():
    exact = 10 ** (np.round(10 * np.log10(THIRD_OCTAVES)) / 10)  # the exact band centres
    values = np.abs(weighting("Wk")(exact)) * 1000
    assert_allclose(values, WK, **PUBLISHED)


def test_wd_against_the_iso_2631_table():
    exact = 10 ** (np.round(10 * np.log10(THIRD_OCTAVES[: len(WD)])) / 10)
    assert_allclose(np.abs(weighting("Wd")(exact)) * 1000, WD, **PUBLISHED)


@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_state_space_realises_the_weighting(name):
    w = weighting(name)
    A, B, C, D = w.state_space()
    assert np.max(np.linalg.eigvals(A).real) < 0
    f = np.logspace(-2, 3, 40)
    direct = w(f)
    realised = [
        (C @ np.linalg.solve(2j * np.pi * x * np.eye(A.shape[0]) - A, B) + D)[0, 0] for x in f
    ]
    assert_allclose(realised, direct, rtol=1e-9)


def test_comfort_bands_overlap_as_in_the_standard():
    assert comfort_band(0.2) == "not uncomfortable"
    assert comfort_band(0.55) == "a little uncomfortable / fairly uncomfortable"
    assert comfort_band(3.0) == "extremely uncomfortable"
    with pytest.raises(InputError, match=r"'Wz' is not one of Wk, Wd$"):
        weighting("Wz")


def test_a_weighting_knows_its_name():
    assert weighting("Wk").name == "Wk"
    assert weighting("Wd").name == "Wd"


def test_each_band_holds_its_lower_edge_and_not_its_upper():
    # The standard's ranges run "from ... to less than ...": 0.315 m/s^2 is a
    # little uncomfortable, and nothing below it but still 0 is not.
    assert comfort_band(0.0) == "not uncomfortable"
    assert comfort_band(0.315) == "a little uncomfortable"
    assert comfort_band(0.5) == "a little uncomfortable / fairly uncomfortable"
    assert comfort_band(0.63) == "fairly uncomfortable"


def test_a_sweep_holds_each_bands_lower_edge_as_one_value_does():
    # The array route at every threshold of the standard, and a 0-d array
    # (one value given as an array) labelled as a float is.
    edges = np.array([0.315, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5])
    assert list(comfort_band(edges)) == [comfort_band(float(v)) for v in edges]
    assert comfort_band(edges)[0] == "a little uncomfortable"
    single = comfort_band(np.array(0.7))
    assert isinstance(single, str) and single == comfort_band(0.7) == "fairly uncomfortable"


def test_the_weightings_append_to_each_design_of_a_batch():
    from emdamper.vehicle.comfort import append_weightings

    rng = np.random.default_rng(3)
    A = rng.normal(size=(3, 4, 4))
    B = rng.normal(size=(4, 1))
    C, D = rng.normal(size=(3, 4)), rng.normal(size=1)
    big, inputs, rows = append_weightings(A, B, C, D, ("Wk", "Wd"))
    for i in range(3):
        one, one_inputs, one_rows = append_weightings(A[i], B, C[i], D, ("Wk", "Wd"))
        assert_allclose(big[i], one, rtol=0, atol=0)
        assert_allclose(inputs, one_inputs, rtol=0, atol=0)
        for name in ("Wk", "Wd"):
            assert_allclose(rows[name][0][i], one_rows[name][0], rtol=0, atol=0)
            assert_allclose(rows[name][1], one_rows[name][1], rtol=0, atol=0)


def test_comfort_bands_of_a_sweep_are_those_of_each_value():
    values = np.array([[0.2, 0.55, 0.9], [1.3, 3.0, np.nan]])
    bands = comfort_band(values)
    assert bands.shape == values.shape
    assert bands.dtype == object  # strings of any length, as documented
    row = comfort_band(values[0])  # a 1-D sweep is an array too, not one label
    assert list(row) == [comfort_band(float(v)) for v in values[0]]
    for index in np.ndindex(values.shape):
        assert bands[index] == comfort_band(float(values[index]))
    assert comfort_band(float("inf")) == ""  # no stationary value
