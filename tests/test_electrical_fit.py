"""The electrical constants from records with measured current and voltage."""

from __future__ import annotations

import numpy as np
import pytest

from emdamper import ROT
from emdamper.errors import InputError
from emdamper.identification import fit_electrical, synthesize_electrical
from emdamper.io.records import record_from_csv, record_to_csv
from emdamper.machine import Machine
from emdamper.simulation import Record, band_limited_noise

P = ROT.parameters
MACHINE = Machine(k_t=0.5, k_e=0.5, R=0.8, L=2e-3, tau_m=0.01, bandwidth_hz=200.0)
# The truth in the linear domain: K_f = k_t / tau_m, K_e = k_e / tau_m (machine.py).
K_F, K_E = MACHINE.force_constant, MACHINE.emf_constant


def motion(duration=2.0, seed=1):
    return band_limited_noise(0.1, 0.5, 100.0, duration, 1e-4, seed=seed)


def command(f_high=100.0, duration=2.0):
    return 200.0 * band_limited_noise(1.0, 0.5, f_high, duration, 1e-4, seed=2).velocity


def relative(a, b):
    return abs(a - b) / abs(b)


def test_a_driven_machine_gives_every_constant():
    # Noise-free records from the current-loop simulation. The fit sees the
    # current only at the samples (the hold between them is an approximation),
    # so the constants come back to 1e-3, not to rounding.
    record = synthesize_electrical(P, MACHINE, motion(), command())
    result = fit_electrical(record, P, tau_m=MACHINE.tau_m)
    truth = {"K_f": K_F, "K_e": K_E, "R": MACHINE.R, "L": MACHINE.L, "k_t": 0.5, "k_e": 0.5}
    for name, value in truth.items():
        assert relative(result.values[name], value) < 1e-3, name
        assert result.identifiable[name], name
    assert result.units()["K_f"] == "N/A"
    assert result.units()["k_e"] == "V s/rad"
    assert result.residual_rms["force"] < 1e-3
    assert result.residual_rms["voltage"] < 1e-3


def test_one_percent_noise_still_gives_the_constants_to_half_a_percent():
    # The state-variable filter keeps the noise of di/dt from biasing L.
    for seed in range(3):
        record = synthesize_electrical(P, MACHINE, motion(), command(), noise=0.01, seed=seed)
        result = fit_electrical(record, P)
        for name, value in {"K_f": K_F, "K_e": K_E, "R": MACHINE.R, "L": MACHINE.L}.items():
            assert relative(result.values[name], value) < 5e-3, (seed, name)
        # Without tau_m only the linear-domain constants are reported.
        assert "k_t" not in result.values


def test_a_shunted_machine_gives_only_ratios_unless_k_e_equals_k_t():
    record = synthesize_electrical(P, MACHINE, motion(), mode="shunt", R_ext=2.0)
    result = fit_electrical(record, P, mode="shunt", R_ext=2.0)
    R_total = MACHINE.R + 2.0
    truth = {
        "K_f": K_F,
        "R_total/K_e": R_total / K_E,
        "L/K_e": MACHINE.L / K_E,
        # The shunt's damping at low frequency, k_t k_e / (tau_m^2 (R + R_ext)).
        "c_sh": K_F * K_E / R_total,
    }
    assert set(result.values) == set(truth)
    for name, value in truth.items():
        assert relative(result.values[name], value) < 1e-3, name
    # With the lossless assumption the absolute values follow, and say so.
    assumed = fit_electrical(record, P, mode="shunt", R_ext=2.0, assume_equal=True, tau_m=0.01)
    for name, value in {"K_e": K_E, "R": MACHINE.R, "L": MACHINE.L, "k_e": 0.5}.items():
        assert relative(assumed.values[name], value) < 1e-3, name
        assert "assumes k_e = k_t" in assumed.reasons[name]


def test_a_constant_current_leaves_the_inductance_undetermined():
    # A constant command: after the loop's first milliseconds di/dt is noise
    # only, so nothing in the voltage measures L; R and the EMF still are.
    steady = np.full(motion(4.0).time.size, 100.0)
    record = synthesize_electrical(P, MACHINE, motion(4.0), steady, noise=0.01, seed=4)
    result = fit_electrical(record, P)
    assert not result.identifiable["L"]
    # Its interval alone would not say so: the noisy regressor pulls the
    # estimate towards 0 with a small error. Its term in the voltage does.
    assert "cannot tell it from noise" in result.reasons["L"]
    assert all(result.identifiable[name] for name in ("K_f", "R", "K_e"))
    assert relative(result.values["R"], MACHINE.R) < 5e-3


def test_records_with_current_and_voltage_round_trip_through_csv():
    record = synthesize_electrical(P, MACHINE, motion(0.2), command(duration=0.2))
    back = record_from_csv(record_to_csv(record))
    np.testing.assert_array_equal(back.current, record.current)
    np.testing.assert_array_equal(back.voltage, record.voltage)
    header = record_to_csv(record).splitlines()[0]
    assert header == "time [s],velocity [m/s],force [N],current [A],voltage [V]"


def test_errors_name_what_is_missing():
    record = synthesize_electrical(P, MACHINE, motion(0.2), command(duration=0.2))
    no_voltage = Record(record.time, record.velocity, None, None, record.force, record.current)
    with pytest.raises(InputError, match=r"voltage \[V\]"):
        fit_electrical(no_voltage, P)
    with pytest.raises(InputError, match="R_ext"):
        fit_electrical(record, P, mode="shunt")
    with pytest.raises(InputError, match="mode"):
        fit_electrical(record, P, mode="open")
    with pytest.raises(InputError, match="tau_m"):
        fit_electrical(record, P, tau_m=-1.0)
    with pytest.raises(InputError, match="at least one record"):
        fit_electrical([], P)


@pytest.mark.slow
def test_the_intervals_hold_with_noise_on_every_channel():
    # 1 % noise on the measured motion, force, current and voltage, over 60
    # seeds: the spread of each constant against its stated standard error,
    # and how often the 95 % interval holds the truth. (A Newey-West
    # covariance with a short lag window gave K_f a spread of 2.5 times its
    # standard error here.) L and R read high by about one standard error,
    # as the filtered derivative of the noisy current is still a noisy
    # regressor, hence their lower coverage (about 0.85 over 200 seeds,
    # against 0.92 for K_f and 0.97 for K_e).
    truth = {"K_f": K_F, "K_e": K_E, "R": MACHINE.R, "L": MACHINE.L}
    values = {name: [] for name in truth}
    errors = {name: [] for name in truth}
    covered = {name: 0 for name in truth}
    seeds = 60
    for seed in range(seeds):
        record = synthesize_electrical(P, MACHINE, motion(), command(), noise=0.01, seed=100 + seed)
        result = fit_electrical(record, P)
        for name, value in truth.items():
            values[name].append(result.values[name])
            errors[name].append(result.standard_errors[name])
            low, high = result.confidence_95[name]
            covered[name] += low <= value <= high
    for name in truth:
        ratio = np.std(values[name], ddof=1) / np.mean(errors[name])
        assert 0.6 < ratio < 1.4, (name, ratio)
        assert covered[name] / seeds >= (0.7 if name in ("L", "R") else 0.8), (name, covered[name])
