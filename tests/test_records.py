import math

import pytest
from numpy.testing import assert_allclose

from emdamper import ROT, InputError
from emdamper.io.machines import machine_from_toml, machine_to_toml, read_machine
from emdamper.io.records import read_record, record_from_csv, record_to_csv, simulation_to_csv
from emdamper.machine import Machine
from emdamper.simulation import simulate, sine

GOOD = "time,velocity,actuator_force\n0.0,0.1,5\n0.001,0.2,6\n0.002,0.3,7\n"


def test_a_good_record():
    record = record_from_csv("# a comment\n" + GOOD)
    assert_allclose(record.time, [0, 0.001, 0.002])
    assert_allclose(record.actuator_force, [5, 6, 7])
    assert record.displacement is None


def test_header_units_and_displacement():
    record = record_from_csv("time [s],displacement [m],other\n0,0.0,x\n0.5,0.1,y\n")
    assert record.velocity is None
    assert_allclose(record.displacement, [0.0, 0.1])


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("velocity\n0.1\n", r"line 1: missing column time"),
        ("time,force\n0,1\n", r"line 1: give exactly one of the columns velocity"),
        ("time,velocity,displacement\n0,1,1\n", r"exactly one of the columns"),
        ("time,velocity\n0,0.1\n0.001,\n", r"line 3, column velocity: the cell is blank"),
        ("time,velocity\n0,0.1\n0.001\n", r"line 3, column velocity: the cell is blank"),
        ("time,velocity\n0,0.1\n0.001,fast\n", r"line 3, column velocity: 'fast' is not a number"),
        ("time,velocity\n0,0.1\n0.001,nan\n", r"line 3, column velocity: 'nan' is not finite"),
        ("time,velocity\n0,0.1\nx,0.2\n", r"line 3, column time: 'x' is not a number"),
        (
            "time,velocity\n0,0.1\n0.001,0.2\n0.0005,0.2\n",
            r"line 4, column time: 0.0005 s does not increase",
        ),
        (
            "time,velocity\n0,0.1\n0.001,0.2\n0.003,0.2\n",
            r"line 4, column time: 0.003 s breaks the uniform step 0.001 s",
        ),
        ("time,velocity\n0.1,1\n0.1,2\n", r"line 3, column time: time must increase"),
        ("time [ms],velocity\n0,1\n1,2\n", r"line 1, column time: unit \[ms\] given"),
        ("time,velocity\n0,1\n", r"at least two samples"),
        ("", r"the file is empty"),
    ],
)
def test_malformed_records_name_the_line_and_column(text, match):
    with pytest.raises(InputError, match=match):
        record_from_csv(text, "in.csv")


def test_missing_file():
    with pytest.raises(InputError, match="cannot read record"):
        read_record("/nonexistent/record.csv")


def test_simulation_csv_has_units_and_reads_back():
    record = sine(0.01, 5.0, 0.2, 1e-3)
    run = simulate(ROT.parameters, record.time, velocity=record.velocity, c_a=500.0)
    text = simulation_to_csv(run)
    header = text.splitlines()[0].split(",")
    assert header[:3] == ["time [s]", "F [N]", "F_a [N]"]
    assert "energy_suspension [J]" in header
    assert "balance_residual [J]" in header
    back = record_from_csv(text)  # the output is itself a valid input record
    assert_allclose(back.velocity, record.velocity, rtol=1e-15)


MACHINE = """
name = "PMSM"
[machine]
k_t = "0.5 N m/A"
k_e = "0.5 V s/rad"
R = "200 mohm"
L = "0.5 mH"
tau_m = "8 mm/rad"
current_limit = "50 A"
"""


def test_machine_file_with_units_round_trips(tmp_path):
    machine = machine_from_toml(MACHINE)
    assert machine == Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.008, current_limit=50.0)
    assert machine_from_toml(machine_to_toml(machine)) == machine
    unlimited = Machine(k_t=1.0, k_e=1.0, R=0.0, L=1e-3, tau_m=0.01)
    assert math.isinf(machine_from_toml(machine_to_toml(unlimited)).current_limit)
    path = tmp_path / "m.toml"
    path.write_text(MACHINE)
    assert read_machine(path) == machine


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (MACHINE.replace('L = "0.5 mH"', ""), r"missing key machine\.L"),
        (
            MACHINE.replace('R = "200 mohm"', 'R = "200 kg"'),
            r"machine\.R = '200 kg' has the wrong unit",
        ),
        (MACHINE.replace("k_t", "kt"), r"unknown key machine\.kt"),
        (MACHINE.replace('L = "0.5 mH"', "L = 0"), r"L = 0.0 H is not allowed"),
        ("[motor]\n", r"unknown key motor"),
        ('name = "x"\n', r"needs a \[machine\] table"),
    ],
)
def test_bad_machine_files_name_the_key(text, match):
    with pytest.raises(InputError, match=match):
        machine_from_toml(text, "m.toml")


def test_a_written_record_reads_back_with_its_force_column():
    record = record_from_csv("time,velocity,force [N]\n0,0.1,-5\n0.001,0.2,-6\n0.002,0.3,-7\n")
    assert_allclose(record.force, [-5, -6, -7])
    again = record_from_csv(record_to_csv(record))
    for name in ("time", "velocity", "force"):
        assert_allclose(getattr(again, name), getattr(record, name), rtol=0, atol=0)
    assert again.actuator_force is None
    assert again.displacement is None


# A Record validates itself on construction, so every consumer (simulate_ride,
# the fits, the writers) meets only good records and the same messages.
T = [0.0, 0.001, 0.002, 0.003]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"time": [0.0, 0.001, 0.003, 0.004]}, r"time is not uniform: the step from time\[1\]"),
        ({"time": [0.0, 0.0, 0.001, 0.002]}, "time must increase"),
        ({"time": [0.0, 0.001, float("nan"), 0.003]}, r"time\[2\] = nan s is not finite"),
        ({"time": [0.0]}, "at least 2 samples"),
        (
            {"velocity": None},
            r"needs the free end's motion: velocity \[m/s\] or displacement \[m\]",
        ),
        ({"velocity": [0.1, 0.2, 0.3]}, r"velocity has 3 samples; time has 4"),
        ({"velocity": [[0.1, 0.2, 0.3, 0.4]]}, r"velocity has shape \(1, 4\); time has 4 samples"),
        ({"force": [1.0, 2.0, float("inf"), 4.0]}, r"force\[2\] = inf N is not finite"),
        ({"current": [1.0, 2.0, 3.0]}, r"current has 3 samples; time has 4"),
        ({"voltage": ["a", "b", "c", "d"]}, r"voltage must be numbers \[V\]"),
        (
            {"displacement": [0.0, 1.0, float("nan"), 0.0]},
            r"displacement\[2\] = nan m is not finite",
        ),
    ],
)
def test_a_record_refuses_bad_channels_by_name(kwargs, match):
    from emdamper.simulation import Record

    fields = {"time": T, "velocity": [0.1, 0.2, 0.3, 0.4], **kwargs}
    with pytest.raises(InputError, match=match):
        Record(**fields)


def test_a_record_holds_float_arrays_and_knows_its_step():
    from emdamper.simulation import Record

    record = Record([0, 1, 2, 3], [1, 2, 3, 4], force=[0, 0, 1, 1])
    assert record.time.dtype == float
    assert record.force.dtype == float
    assert record.step == 1.0
    assert record.samples == 4


def test_consumers_meet_the_record_s_own_check():
    # A bad road record fails at its construction, with the record's words,
    # before simulate_ride or a fit ever sees it.
    from emdamper.simulation import Record

    with pytest.raises(InputError, match=r"velocity\[1\] = nan m/s is not finite"):
        Record([0.0, 0.1, 0.2], [0.0, float("nan"), 0.0])
