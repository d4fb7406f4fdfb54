import math

import pytest

from emdamper import EHA, PRESETS, ROT, InputError, preset


def test_preset_values_are_the_model_table():
    # The paper's table of the two case studies.
    assert EHA.parameters.as_dict() == {
        "m_eq": 100.0,
        "c_eq": 1000.0,
        "c_1": 1.7e4,
        "c_m": 50.0,
        "k_m": 3.2e4,
    }
    assert ROT.parameters.as_dict() == {
        "m_eq": 5.6,
        "c_eq": 250.0,
        "c_1": math.inf,
        "c_m": 50.0,
        "k_m": 2e5,
    }
    assert "identified" in EHA.description
    assert "identified" in ROT.description


@pytest.mark.parametrize("name", ["eha", "EHA", "Eha", "rot", "ROT", "rOt"])
def test_lookup_ignores_case(name):
    assert preset(name) is PRESETS[name.upper()]


def test_unknown_name_lists_the_valid_ones():
    with pytest.raises(InputError, match="unknown preset 'xyz': valid presets are EHA, ROT"):
        preset("xyz")
