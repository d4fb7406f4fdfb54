import json

import numpy as np
import pytest

from emdamper import EHA, ROT
from emdamper.cli import main
from emdamper.io import device_from_toml

FIGURES = ["fig1_H_a", "fig2_F_over_v", "fig3_c_t_EHA", "fig4_c_t_ROT"]


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    target = tmp_path_factory.mktemp("out") / "report"
    assert main(["report", "--output", str(target)]) == 0
    return target


def test_report_writes_figures_tables_parameters_and_page(report_dir):
    names = {p.name for p in report_dir.iterdir()}
    for stem in FIGURES:
        assert f"{stem}.png" in names
        assert f"{stem}.svg" in names
        assert (report_dir / f"{stem}.png").read_bytes()[:4] == b"\x89PNG"
        assert b"<svg" in (report_dir / f"{stem}.svg").read_bytes()[:500]
    assert {"features.md", "features.csv", "features.json", "index.html"} <= names
    data = json.loads((report_dir / "features.json").read_text())
    assert set(data) == {"EHA", "ROT"}
    assert device_from_toml((report_dir / "parameters_EHA.toml").read_text(), "x") == EHA
    assert device_from_toml((report_dir / "parameters_ROT.toml").read_text(), "x") == ROT
    assert not [n for n in names if n.startswith(".")]


def test_index_is_self_contained(report_dir):
    page = (report_dir / "index.html").read_text()
    assert page.count("data:image/png;base64,") == 4
    assert "<table>" in page
    assert "resonance frequency" in page
    assert "http://" not in page
    assert "https://" not in page


def test_report_refuses_a_non_empty_directory(report_dir, capsys):
    before = {p.name: p.stat().st_mtime_ns for p in report_dir.iterdir()}
    assert main(["report", "--output", str(report_dir)]) == 2
    assert "not empty" in capsys.readouterr().err
    assert {p.name: p.stat().st_mtime_ns for p in report_dir.iterdir()} == before


def test_report_force_rewrites(report_dir, capsys):
    assert main(["report", "--output", str(report_dir), "--force"]) == 0
    out = capsys.readouterr().out
    assert "resonance frequency" in out
    assert "report written" in out


def test_progress_callback_reports_every_figure():
    from emdamper.report import build_report

    messages = []
    build_report(frequency_hz=np.logspace(-1, 3, 50), progress=messages.append)
    assert [m.split(":")[0] for m in messages] == [f"rendering figure {i}/4" for i in range(1, 5)]


def test_no_progress_output_when_not_a_terminal(tmp_path, capsys):
    assert main(["report", "--output", str(tmp_path / "r")]) == 0
    assert capsys.readouterr().err == ""
