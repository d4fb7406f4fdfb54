import math
import os
import stat

import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from emdamper import EHA, ROT, Device, InputError, RotaryDesign, tau_from_ball_screw, tau_from_pump
from emdamper.cli import main
from emdamper.io import (
    device_from_toml,
    device_to_toml,
    load_device,
    read_device,
    write_files,
    write_text,
)
from emdamper.io.machines import read_machine
from emdamper.io.measurements import read_frequency_data
from emdamper.io.records import read_record
from emdamper.io.vehicles import load_vehicle
from strategies import log_uniform, parameters
from tolerances import ALGEBRAIC

LUMPED = """
name = "ROT"
description = "the rotary prototype"
[parameters]
m_eq = "5.6 kg"
c_eq = "250 N s/m"
c_1 = inf
c_m = 50
k_m = "200 kN/m"
"""

ROTARY = """
name = "screw"
[rotary]
J_out = "2e-3 kg m^2"
Gamma_out = "0.01 N m s/rad"
lead = "20 mm"
m_linear = "500 g"
c_1 = inf
c_m = 50
k_m = "2e5 N/m"
"""


def test_lumped_file_with_unit_strings():
    device = device_from_toml(LUMPED, "stem")
    assert device.name == "ROT"
    assert device.description == "the rotary prototype"
    assert device.parameters == ROT.parameters


def test_rotary_file_reduces_to_lumped_parameters():
    device = device_from_toml(ROTARY, "stem")
    tau = 0.02 / (2 * math.pi)
    assert_allclose(device.parameters.m_eq, 2e-3 / tau**2 + 0.5, **ALGEBRAIC)
    assert_allclose(device.parameters.c_eq, 0.01 / tau**2, **ALGEBRAIC)
    assert device.rotary is not None
    assert device.rotary.tau == tau_from_ball_screw(0.02)


@pytest.mark.parametrize(
    ("transmission", "tau"),
    [
        ('tau = "3 mm/rad"', 0.003),
        ('tau = "3 mm/rev"', 0.003 / (2 * math.pi)),
        ('lead = "20 mm/rev"', 0.02 / (2 * math.pi)),
        ('lever_arm = "15 cm"', 0.15),
        ('displacement = "10 cm^3"\npiston_area = "10 cm^2"', tau_from_pump(1e-5, 1e-3)),
    ],
)
def test_every_transmission_form(transmission, tau):
    text = f"[rotary]\nJ_out = 1e-3\n{transmission}\nc_1 = 1e4\nc_m = 1\nk_m = 1e5\n"
    assert_allclose(device_from_toml(text, "x").rotary.tau, tau, **ALGEBRAIC)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (LUMPED.replace("k_m", "k_x"), r"unknown key parameters\.k_x"),
        (LUMPED.replace('k_m = "200 kN/m"', ""), r"missing key parameters\.k_m"),
        (
            LUMPED.replace('"5.6 kg"', '"5.6 N/m"'),
            r"parameters\.m_eq = '5.6 N/m' has the wrong unit: parameters\.m_eq is in kg",
        ),
        (LUMPED.replace('"5.6 kg"', '"-5.6 kg"'), r"m_eq = -5.6 kg is not allowed"),
        (LUMPED.replace('"5.6 kg"', "nan"), r"m_eq = nan"),
        (LUMPED.replace('"5.6 kg"', "true"), r"parameters\.m_eq = True"),
        (
            LUMPED.replace('"5.6 kg"', '"five kg"'),
            r"parameters\.m_eq = 'five kg' is not one number and a unit",
        ),
        (LUMPED.replace("c_m = 50", "c_m = inf"), r"c_m = inf N s/m is not allowed"),
        (LUMPED + "\n[rotary]\nJ_out = 1\n", r"exactly one of the tables"),
        ('name = "x"\n', r"exactly one of the tables"),
        ("name = 3\n[parameters]\n", r"name = 3 must be a string"),
        ("colour = 'red'\n" + LUMPED, r"unknown key colour"),
        ("[parameters\n", r"not valid TOML"),
        (ROTARY.replace('lead = "20 mm"', ""), r"exactly one of tau \| lead"),
        (ROTARY.replace('lead = "20 mm"', 'lead = "20 mm"\ntau = 0.1'), r"found: tau, lead"),
        (
            ROTARY.replace('lead = "20 mm"', 'displacement = "1 cm^3"'),
            r"missing key rotary\.piston_area",
        ),
        (
            ROTARY.replace('"2e-3 kg m^2"', '"2e-3 kg"'),
            r"rotary\.J_out = '2e-3 kg' has the wrong unit",
        ),
        (ROTARY.replace('lead = "20 mm"', 'lead = "0 mm"'), r"lead = 0.0 m"),
    ],
)
def test_bad_files_name_the_key(text, match):
    with pytest.raises(InputError, match=match):
        device_from_toml(text, "x", "dev.toml")


#: Every name a device may have (printable, no path separator, not blank).
NAMES = st.text(
    st.characters(blacklist_categories=("Cc", "Cs", "Zl", "Zp"), blacklist_characters="/\\"),
    min_size=1,
    max_size=20,
).filter(lambda n: n.strip() and n.isprintable())


@given(parameters(), NAMES, st.text(max_size=40))
def test_lumped_round_trip_is_exact(p, name, description):
    device = Device(name=name, parameters=p, description=description)
    assert device_from_toml(device_to_toml(device), "other") == device


@given(
    log_uniform(1e-6, 1.0),
    log_uniform(1e-4, 1.0),
    st.one_of(st.just(math.inf), log_uniform(1.0, 1e6)),
)
def test_rotary_round_trip_is_exact(j_out, tau, c_1):
    rotary = RotaryDesign(
        J_out=j_out, Gamma_out=1e-3, tau=tau, c_1=c_1, c_m=3.0, k_m=1e5, m_linear=0.25
    )
    device = Device.from_rotary("r", rotary, "d")
    again = device_from_toml(device_to_toml(device), "x")
    assert again == device
    assert again.rotary == rotary


def test_read_and_load(tmp_path):
    path = tmp_path / "my_device.toml"
    path.write_text(LUMPED.replace('name = "ROT"\n', ""))
    assert read_device(path).name == "my_device"
    assert load_device(str(path)).parameters == ROT.parameters
    assert load_device("eHa") is EHA
    with pytest.raises(InputError, match="neither a preset"):
        load_device("nothing-here")
    with pytest.raises(InputError, match="cannot read device file"):
        load_device(str(tmp_path / "missing.toml"))


def test_write_text_refuses_to_overwrite_and_is_atomic(tmp_path):
    path = tmp_path / "out.txt"
    write_text(path, "one")
    with pytest.raises(InputError, match="use --force"):
        write_text(path, "two")
    assert path.read_text() == "one"
    write_text(path, "three", force=True)
    assert path.read_text() == "three"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]
    mode = stat.S_IMODE(os.stat(path).st_mode)
    assert mode == 0o666 & ~_umask()


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_write_files_all_or_nothing(tmp_path):
    target = tmp_path / "report"
    write_files(target, {"a.txt": b"a", "b.txt": b"b"})
    assert sorted(p.name for p in target.iterdir()) == ["a.txt", "b.txt"]
    with pytest.raises(InputError, match="not empty"):
        write_files(target, {"a.txt": b"new"})
    assert (target / "a.txt").read_bytes() == b"a"
    write_files(target, {"a.txt": b"new"}, force=True)
    assert (target / "a.txt").read_bytes() == b"new"
    with pytest.raises(InputError, match="parent directory"):
        write_files(tmp_path / "no" / "such", {"a": b""})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]


def test_failure_while_writing_leaves_no_directory(tmp_path):
    with pytest.raises(TypeError):
        write_files(tmp_path / "r", {"a.txt": b"a", "b.txt": "not bytes"})  # type: ignore[dict-item]
    assert list(tmp_path.iterdir()) == []


# Every input file goes through one reader: the same refusals for every kind.
_READERS = {
    "device": (read_device, ".toml"),
    "machine": (read_machine, ".toml"),
    "vehicle": (load_vehicle, ".toml"),
    "record": (read_record, ".csv"),
    "data": (lambda path: read_frequency_data(path, "H_v"), ".csv"),
}


@pytest.mark.parametrize("kind", sorted(_READERS))
def test_every_reader_refuses_a_file_that_is_not_utf8(kind, tmp_path):
    read, suffix = _READERS[kind]
    path = tmp_path / f"latin1{suffix}"
    path.write_bytes("# r\xe9sum\xe9 of a test\n".encode("latin-1"))
    with pytest.raises(InputError, match=rf"^{kind} file '.*latin1\{suffix}' is not UTF-8 text"):
        read(path)


@pytest.mark.parametrize("kind", sorted(_READERS))
def test_every_reader_refuses_a_missing_file_and_a_directory(kind, tmp_path):
    read, suffix = _READERS[kind]
    with pytest.raises(InputError, match=rf"^cannot read {kind} file '.*missing\{suffix}'"):
        read(tmp_path / f"missing{suffix}")
    folder = tmp_path / f"folder{suffix}"
    folder.mkdir()
    with pytest.raises(InputError, match=rf"^cannot read {kind} file '.*folder\{suffix}'"):
        read(folder)


def test_a_latin1_vehicle_file_is_one_line_and_exit_2(tmp_path, capsys):
    path = tmp_path / "car.toml"
    path.write_bytes('name = "Citro\xebn"\nm_s = 300\n'.encode("latin-1"))
    code = main(["ride", "rot", "--vehicle", str(path), "--road-class", "C", "--speed", "20"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1
    assert "is not UTF-8 text" in err


TEMPLATE = "[parameters]\nm_eq = {m}\nc_eq = 300.0\nc_1 = {c_1}\nc_m = 50.0\nk_m = 2e5\n"


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ('"5,6 kg"', "m_eq = '5,6 kg' is not one number and a unit"),
        ('"3 4 kg"', "m_eq = '3 4 kg' is not one number and a unit"),
        ('"2**10 kg"', "m_eq = '2**10 kg' is not one number and a unit"),
        ('"9^9^9^9 kg"', "m_eq = '9^9^9^9 kg' is not one number and a unit"),
        ('"(5.6) kg"', "m_eq = '(5.6) kg' is not one number and a unit"),
        ('"nan kg"', "m_eq = 'nan kg' is not one number and a unit"),
        ('"1e400 kg"', "m_eq = '1e400 kg' is not allowed: the number 1e400 is too large"),
    ],
)
def test_a_value_string_is_one_number_and_a_unit_never_arithmetic(value, message):
    # pint would read "5,6 kg" as 56 kg and "2**10 kg" as 1024 kg, and never
    # finish a tower of powers.
    with pytest.raises(InputError) as refused:
        device_from_toml(TEMPLATE.format(m=value, c_1="inf"), "d")
    assert str(refused.value).startswith(f"d: {message}") or message in str(refused.value)


def test_value_strings_that_are_one_number_and_a_unit_read_as_before():
    cases = (('"5.6 kg"', 5.6), ('".5 kg"', 0.5), ('"5600 g"', 5.6), ('" 5.6e-3 t "', 5.6))
    for value, kg in cases:
        device = device_from_toml(TEMPLATE.format(m=value, c_1="inf"), "d")
        assert_allclose(device.parameters.m_eq, kg, rtol=1e-15)
    device = device_from_toml(TEMPLATE.format(m=5.6, c_1='"inf N s/m"'), "d")
    assert math.isinf(device.parameters.c_1)
    text = TEMPLATE.format(m=5.6, c_1='"2e4 N*s/m"').replace("2e5", '"200 kN/m"')
    stiff = device_from_toml(text, "d")
    assert (stiff.parameters.c_1, stiff.parameters.k_m) == (2e4, 2e5)


def test_an_overflowing_number_is_refused_where_inf_would_be_allowed():
    # c_1 may be infinite (rigid), so 1e400 would silently make a leaky device rigid.
    with pytest.raises(InputError) as refused:
        device_from_toml(TEMPLATE.format(m=5.6, c_1="1e400"), "d", "d.toml")
    assert str(refused.value) == (
        "d.toml: the number 1e400 is too large for a float (at most 1.8e308); "
        "write inf where an infinite value is meant"
    )
    assert math.isinf(device_from_toml(TEMPLATE.format(m=5.6, c_1="inf"), "d").parameters.c_1)


@pytest.mark.parametrize("body", ["x = " + "[" * 100_000 + "]" * 100_000, "x = 1e999"])
def test_every_toml_reader_refuses_deep_nesting_and_overflow_in_one_line(body):
    from emdamper.io.machines import machine_from_toml
    from emdamper.io.vehicles import vehicle_from_toml

    readers = [
        lambda text: device_from_toml(text, "f", "f.toml"),
        lambda text: machine_from_toml(text, "f.toml"),
        lambda text: vehicle_from_toml(text, "f", "f.toml"),
    ]
    expected = "f.toml: not valid TOML" if "[" in body else "f.toml: the number 1e999 is too"
    for reader in readers:
        with pytest.raises(InputError) as refused:
            reader(body + "\n")
        assert str(refused.value).startswith(expected)
        assert "\n" not in str(refused.value)


def test_special_files_are_refused_not_read_forever(tmp_path):
    # /dev/zero would be read until memory runs out; a FIFO blocks forever.
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    for path in ("/dev/zero", str(fifo)):
        with pytest.raises(InputError) as refused:
            read_device(path)
        assert str(refused.value) == f"cannot read device file {path!r}: not a regular file"


def test_an_input_file_too_large_is_refused_before_it_is_read(tmp_path, monkeypatch):
    import emdamper.io.files as files

    path = tmp_path / "big.toml"
    path.write_text("x" * 100)
    monkeypatch.setattr(files, "MAX_INPUT_BYTES", 99)
    with pytest.raises(InputError) as refused:
        read_device(path)
    assert str(refused.value) == (
        f"cannot read device file {str(path)!r}: 100 bytes, more than the 1e+02 an input "
        "file may have"
    )


@pytest.mark.parametrize("reader", ["record", "frequency"])
def test_a_csv_cell_over_the_field_limit_is_one_line(reader, tmp_path):
    path = tmp_path / "big.csv"
    path.write_text("time,velocity\n0," + "1" * 200_000 + "\n1,2\n")
    with pytest.raises(InputError) as refused:
        if reader == "record":
            read_record(path)
        else:
            read_frequency_data(path, "H_v")
    assert str(refused.value) == (f"{path}: not valid CSV: field larger than field limit (131072)")


@pytest.mark.parametrize("name", ["a/b", "a\\b", "tab\there", "", "   ", "x" * 65])
def test_a_device_name_that_cannot_name_a_file_is_refused(name):
    import json

    # A JSON string is a valid TOML basic string (the same escapes).
    text = f"name = {json.dumps(name)}\n[parameters]\nm_eq=1\nc_eq=1\nc_1=inf\nc_m=1\nk_m=1e5\n"
    with pytest.raises(InputError) as refused:
        device_from_toml(text, "d", "d.toml")
    assert str(refused.value) == (
        f"d.toml: name = {name!r} is not allowed: a device name is 1 to 64 printable "
        "characters without / or \\ (it names files)"
    )


def test_an_integer_too_large_for_a_float_is_one_line():
    text = "[parameters]\nm_eq = " + "9" * 400 + "\nc_eq=1\nc_1=inf\nc_m=1\nk_m=1e5\n"
    with pytest.raises(InputError) as refused:
        device_from_toml(text, "d", "d.toml")
    assert "too large for a float" in str(refused.value)
    assert str(refused.value).startswith("d.toml: parameters.m_eq = ")


MEASUREMENT_HEADERS = [
    ("frequency_hz [kHz],real,imag", ", column frequency_hz: unit [kHz] given", "[Hz]"),
    ("frequency_hz,magnitude [dB],phase_deg", ", column magnitude: unit [dB] given", "[N s/m]"),
    ("frequency_hz,magnitude,phase_deg [rad]", ", column phase_deg: unit [rad] given", "[deg]"),
]


@pytest.mark.parametrize(("header", "given", "unit"), MEASUREMENT_HEADERS)
def test_a_measurement_header_in_another_unit_is_refused(header, given, unit, tmp_path):
    # Units are not converted: a header in kHz or dB would be read as Hz or N s/m.
    path = tmp_path / "m.csv"
    path.write_text(header + "\n1,2,3\n2,3,4\n")
    with pytest.raises(InputError) as refused:
        read_frequency_data(path, "H_v")
    name = given.split("column ")[1].split(":")[0]
    assert str(refused.value) == f"{path}, line 1{given}, {name} must be in {unit}"


def test_a_measurement_column_given_twice_is_refused(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("frequency_hz,real,imag,real\n1,2,3,4\n2,3,4,5\n")
    with pytest.raises(InputError) as refused:
        read_frequency_data(path, "H_v")
    assert str(refused.value) == f"{path}, line 1: column real appears twice"


def test_a_measurement_header_in_the_right_units_reads():
    from emdamper.io.measurements import frequency_data_from_csv

    text = "frequency_hz [Hz],real [N/N],imag [N/N]\n1,0.5,0.1\n2,0.4,0.2\n"
    data = frequency_data_from_csv(text, "H_a")
    assert data.frequency_hz.tolist() == [1.0, 2.0]
    with pytest.raises(InputError, match=r"real must be in \[N s/m\]"):
        frequency_data_from_csv(text, "H_v")


def test_a_long_run_of_letters_is_refused_at_once():
    # Found by fuzzing: nested repeats in the value pattern backtracked
    # exponentially on a failing match (30 letters took minutes).
    from emdamper.io.units import Unit, to_si

    for text in ("1 " + "k" * 30 + "!", "1 " + "ab " * 30 + "#", "1 kg^9^9"):
        with pytest.raises(InputError, match="is not one number and a unit"):
            to_si("k_m", text, Unit("N/m", "N/m"))


def test_a_unit_pint_cannot_convert_is_one_line():
    # Found by fuzzing: pint asserts (an AssertionError) converting "Np/m".
    from emdamper.io.units import Unit, to_si

    with pytest.raises(InputError) as refused:
        to_si("k_m", "infNp/m", Unit("N/m", "N/m"))
    assert str(refused.value).startswith("k_m = 'infNp/m' cannot be converted to N/m")
    assert "\n" not in str(refused.value)


def test_a_header_cell_with_a_line_break_gives_a_one_line_message():
    # Found by fuzzing: a quoted header cell may hold a newline.
    from emdamper.io.records import record_from_csv

    with pytest.raises(InputError) as refused:
        record_from_csv('time,"velocity [m/s]\n5]"\n0,1\n1,2\n', "f.csv")
    assert str(refused.value) == (
        "f.csv, line 1, column velocity: unit 'm/s]\\n5' given, velocity must be in [m/s]"
    )


def test_every_input_error_is_one_line_even_with_a_line_break_in_the_user_s_text():
    # A quoted TOML key may hold a newline; the message must stay one line.
    with pytest.raises(InputError) as refused:
        device_from_toml('"a\\nb" = 1\n', "x", "x.toml")
    assert "\n" not in str(refused.value)
    assert "a\\nb" in str(refused.value)
