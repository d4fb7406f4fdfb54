import json

import numpy as np
import pytest

from emdamper import EHA, ROT
from emdamper.cli import main
from emdamper.io import device_from_toml

# The paper numbers its figures 6 to 9: H_a, F/v, then c_t of the EHA and the ROT.
FIGURES = ["fig6_H_a", "fig7_F_over_v", "fig8_c_t_EHA", "fig9_c_t_ROT"]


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
    assert page.count("data:image/png;base64,") == 5  # Figures 6 to 9 and the control designs
    assert "<table>" in page
    assert "resonance frequency" in page
    assert "A Generalized Model to Describe Electromagnetic Shock Absorbers" in page
    assert "http://" not in page
    assert "https://" not in page


def test_report_refuses_a_non_empty_directory(report_dir, capsys):
    before = {p.name: p.stat().st_mtime_ns for p in report_dir.iterdir()}
    assert main(["report", "--output", str(report_dir)]) == 2
    assert "not empty" in capsys.readouterr().err
    assert {p.name: p.stat().st_mtime_ns for p in report_dir.iterdir()} == before


@pytest.mark.slow
def test_report_force_rewrites(report_dir, capsys):
    assert main(["report", "--output", str(report_dir), "--force"]) == 0
    out, err = capsys.readouterr()
    assert "resonance frequency" in out
    assert err.splitlines()[-1].startswith(f"emdamper report: report written to {report_dir}/")


@pytest.mark.slow
def test_progress_callback_reports_every_figure():
    from emdamper.report import build_report

    messages = []
    build_report(frequency_hz=np.logspace(-1, 3, 50), progress=messages.append)
    assert [m.split(":")[0] for m in messages] == [
        *(f"rendering figure {i}/4" for i in range(1, 5)),
        "designing controllers through each device",
    ]


@pytest.mark.slow
def test_a_line_per_stage_when_not_a_terminal_and_none_when_quiet(tmp_path, capsys):
    assert main(["report", "--output", str(tmp_path / "r")]) == 0
    lines = capsys.readouterr().err.splitlines()
    stems = ["fig6_H_a", "fig7_F_over_v", "fig8_c_t_EHA", "fig9_c_t_ROT"]
    assert lines[:-1] == [
        *(f"report: rendering figure {i}/4: {s}" for i, s in enumerate(stems, 1)),
        "report: designing controllers through each device",
    ]
    files = len(list((tmp_path / "r").iterdir()))
    assert lines[-1] == (
        f"emdamper report: report written to {tmp_path / 'r'}/ ({files} files, open index.html)"
    )
    assert main(["report", "--output", str(tmp_path / "q"), "--quiet"]) == 0
    assert capsys.readouterr().err == ""


def test_page_sets_table_2_beside_the_computed_values(report_dir):
    from emdamper.presets import TABLE_2
    from emdamper.report import _half_unit

    page = (report_dir / "index.html").read_text()
    assert "Table 2" in page
    # The published resonance frequencies (2.6 Hz and 30 Hz) are on the page,
    # each beside the computed value that agrees with it to the paper's digits.
    for name, device in (("EHA", EHA), ("ROT", ROT)):
        from emdamper import features

        computed = features(device.parameters).resonance_frequency_hz
        published = TABLE_2[name]["resonance_frequency_hz"]
        assert abs(computed - published) <= _half_unit(published)
    # The static gains the paper prints are the curves' values at 0.1 Hz: the
    # page says so for the EHA (0.95 published, 0.944 at 0 Hz, 0.9453 at 0.1 Hz).
    assert "the published value is the curve&#x27;s at 0.1 Hz (0.9453)" in page


@pytest.mark.parametrize(
    ("published", "half"), [(2.6, 0.05), (30.0, 5.0), (948.0, 0.5), (0.95, 0.005), (-161.0, 0.5)]
)
def test_half_unit_in_the_last_published_digit(published, half):
    from emdamper.report import _half_unit

    assert _half_unit(published) == pytest.approx(half)


def test_each_impedance_figure_is_explained_for_its_own_device(report_dir):
    import html
    import re

    from emdamper import features

    page = html.unescape((report_dir / "index.html").read_text())
    captions = re.findall(r"<figcaption>(.*?)</figcaption>", page)
    assert len(captions) == 5  # the paper's four, then the control designs'
    for caption, device in zip(captions[2:4], (EHA, ROT), strict=True):
        other = ROT if device is EHA else EHA
        driven = features(device.parameters, 3000.0)
        assert caption.count(f"{device.name} under the free-end law") == 1
        assert f"{other.name} under" not in caption
        assert f"from {driven.active_band_start_hz:.3g} to {driven.active_band_end_hz:.3g} Hz" in (
            caption
        )
    # Figure 7: the ROT's mass shows as an inerter well below its resonance
    # (c_eq / (2 pi m_eq) = 250 / (2 pi 5.6) = 7.11 Hz against 29.5 Hz); the
    # EHA's corner, 1000 / (2 pi 100) = 1.59 Hz, is too near its 2.57 Hz.
    assert "an inerter band from c_eq / (2 pi m_eq) = 7.11 Hz" in captions[1]
    assert "hardly an inerter: c_eq / (2 pi m_eq) = 1.59 Hz" in captions[1]
    assert "open-circuit damping" in captions[1]


@pytest.mark.slow
def test_every_device_gets_its_c_t_figure_and_its_place_on_the_page():
    # Three devices: the third's figure (number 10) must not be dropped.
    from emdamper import Device
    from emdamper.report import build_report

    third = Device(name="EHA2", parameters=EHA.parameters, description="a copy")
    rendered = build_report([EHA, ROT, third], frequency_hz=np.geomspace(0.1, 1000, 60))
    stems = [*FIGURES, "fig10_c_t_EHA2", "control_designs"]
    assert sorted(n for n in rendered.files if n.endswith(".svg")) == sorted(
        f"{s}.svg" for s in stems
    )
    page = rendered.files["index.html"].decode()
    assert page.count("<figure>") == 6
    for stem in stems:
        assert f'href="{stem}.svg"' in page
    assert "parameters_EHA2.toml" in rendered.files


def test_the_control_section_shows_each_devices_designs_as_computed(report_dir):
    # The section's tables and sentences against compare_designs itself.
    import html

    from emdamper.control import compare_designs
    from emdamper.vehicle import quarter_car

    page = html.unescape((report_dir / "index.html").read_text())
    section = page[page.index("<h2>Controller synthesis through the absorber</h2>") :]
    markdown = (report_dir / "control_designs.md").read_text()
    for device in (EHA, ROT):
        result = compare_designs(quarter_car("passenger"), device, road="C", speed=20.0)
        assert result.to_markdown() in markdown
        ideal = result.rows["ideal"]
        assert (
            f"the design for an ideal actuator promised a weighted body acceleration of "
            f"{ideal['promised_weighted_body_acceleration_rms']:.3g} m/s^2; through the device "
            f"it gives {ideal['weighted_body_acceleration_rms']:.3g} m/s^2"
        ) in section
    # Through the EHA (resonance 2.6 Hz) the ideal design rides worse than the
    # uncommanded device and draws power; the design through it does not.
    eha = compare_designs(quarter_car("passenger"), EHA).rows
    assert (
        eha["ideal"]["weighted_body_acceleration_rms"]
        > eha["uncommanded"]["weighted_body_acceleration_rms"]
        > eha["absorber"]["weighted_body_acceleration_rms"]
    )
    assert "W of mean machine power drawn from the supply" in section
    assert (report_dir / "control_designs.png").read_bytes()[:4] == b"\x89PNG"
    # The LQG from two sensors: designed for an ideal force it destabilises
    # both devices, with the mode the loop has; through each device it does not.
    for device in (EHA, ROT):
        sensed = compare_designs(
            quarter_car("passenger"), device, ("ideal", "absorber"), synthesis="lqg"
        )
        assert sensed.to_markdown() in markdown
        modes = ", ".join(f"{m['frequency_hz']:.3g} Hz" for m in sensed.unstable_modes["ideal"])
        assert (
            f"designed on the ideal model it destabilises the car through the device "
            f"(unstable at {modes}); designed on the absorber model it gives "
            f"{sensed.rows['absorber']['weighted_body_acceleration_rms']:.3g} m/s^2"
        ) in section


def test_the_page_keeps_its_content_within_a_narrow_window(report_dir):
    # Checked by eye in Chromium at 1400 px (nothing runs off the page); these
    # rules are what keeps it so: a bounded text column, figures that shrink,
    # parameter files that wrap.
    page = (report_dir / "index.html").read_text()
    style = page.split("<style>")[1].split("</style>")[0]
    assert "max-width:60em" in style
    assert "img{max-width:100%}" in style
    assert "pre{white-space:pre-wrap}" in style


@pytest.mark.slow
def test_the_report_never_loads_numba():
    # The main job must not wait for the compiled kernels (seconds to load,
    # a minute to compile in a fresh install): its control section takes
    # the dense Lyapunov route.
    import subprocess
    import sys

    code = (
        "import sys\n"
        "import numpy as np\n"
        "from emdamper.report import build_report\n"
        "build_report(frequency_hz=np.geomspace(0.1, 1000.0, 40))\n"
        "print('numba' in sys.modules)\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == "False"
