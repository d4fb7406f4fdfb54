import csv
import io
import json
import math

import pytest

from emdamper import EHA, ROT, Device, InputError, Parameters, compare, features

NO_PEAK = Device(
    name="overdamped", parameters=Parameters(m_eq=1.0, c_eq=5e4, c_1=math.inf, c_m=0.0, k_m=1e4)
)


def test_csv_and_json_carry_every_feature_at_full_precision():
    comparison = compare([EHA, ROT, NO_PEAK], c_a=3000.0)
    rows = list(csv.DictReader(io.StringIO(comparison.to_csv())))
    assert [r["device"] for r in rows] == ["EHA", "ROT", "overdamped"]
    data = json.loads(comparison.to_json())
    for device, row in zip((EHA, ROT), rows, strict=False):
        exact = features(device.parameters, 3000.0)
        assert float(row["resonance_frequency_hz"]) == exact.resonance_frequency_hz
        assert data[device.name]["active_band_end_hz"] == exact.active_band_end_hz
    # An absent feature is explicit: null in JSON, "none" in text, nan in CSV.
    assert data["overdamped"]["resonance_frequency_hz"] is None
    assert data["overdamped"]["has_force_resonance"] is False
    assert rows[2]["resonance_frequency_hz"] == "nan"
    assert "none" in comparison.to_table()


def test_markdown_and_table_have_a_row_per_feature_and_a_column_per_device():
    comparison = compare([EHA, ROT])
    markdown = comparison.to_markdown().splitlines()
    assert markdown[0] == "| feature | unit | EHA | ROT |"
    assert len(markdown) == 2 + len(comparison.rows())
    assert any(line.startswith("| resonance frequency | Hz |") for line in markdown)
    table = comparison.to_table().splitlines()
    assert table[0].split()[:2] == ["feature", "unit"]
    assert len(table) == 2 + len(comparison.rows())


def test_render_checks_format_and_names():
    with pytest.raises(InputError, match="format = 'xml'"):
        compare([EHA]).render("xml")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="EHA given twice"):
        compare([EHA, EHA])
