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
