"""emdamper against data made by independent tools (tests/data/README.md)."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import PRESETS, evaluate, features
from tolerances import NUMERIC

DATA = Path(__file__).parent / "data"


def test_responses_match_python_control_on_the_model_polynomials():
    with (DATA / "preset_responses.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 2 * 2 * 41
    for row in rows:
        device = PRESETS[row["device"]]
        f = float(row["frequency_hz"])
        expected = complex(float(row["real"]), float(row["imag"]))
        value = complex(evaluate(device.parameters, row["quantity"], 2j * np.pi * f))
        assert abs(value - expected) <= 1e-12 * abs(expected), row


@pytest.mark.parametrize("name", ["EHA", "ROT"])
def test_features_match_the_40_digit_peaks(name):
    reference = json.loads((DATA / "preset_features.json").read_text())[name]
    computed = features(PRESETS[name].parameters).as_dict()
    for key, value in reference.items():
        assert_allclose(computed[key], value, **NUMERIC, err_msg=key)
