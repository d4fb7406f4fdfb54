"""The direct route: the simulated force fitted to the measured one."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import EHA, ROT, Parameters
from emdamper.errors import InputError
from emdamper.identification import (
    fit_frequency,
    fit_time,
    record_spectra,
    records_data,
    records_to_frequency,
    synthesize_dyno,
    synthesize_record,
)
from emdamper.identification.fitting import NAMES
from emdamper.network import evaluate
from emdamper.simulation import Record, band_limited_noise, sweep
from recovery import assert_recovered


def broadband(f_high=200.0, duration=10.0, seed=1):
    return band_limited_noise(0.1, 0.3, f_high, duration, 1.0 / (10 * f_high), seed)


@pytest.mark.slow
@pytest.mark.parametrize(("device", "model"), [(EHA, "leaky"), (ROT, "rigid")], ids=["EHA", "ROT"])
def test_noise_free_broadband_record_is_recovered_and_the_structure_selected(device, model):
    # Truth: the record is simulated by the same engine, so the exact
    # parameters give a zero residual; the fit starts from the H1 estimate.
    record = synthesize_record(device.parameters, broadband())
    result = fit_time(record)
    assert result.model == model
    assert_recovered(result, device.parameters, rtol=1e-6)
    assert all(result.identifiable.values())
    assert result.points == record.time.size


def test_displacement_sweep_and_unknown_initial_state():
    # A displacement record whose device was already moving at t = 0: the
    # initial state is solved for, so the whole record fits exactly.
    p = ROT.parameters
    motion = sweep(0.004, 1.0, 120.0, 6.0, 5e-4)
    from emdamper.simulation import simulate

    run = simulate(
        p, motion.time, displacement=motion.displacement, initial_state=[2e-5, -0.05], energy=False
    )
    record = Record(motion.time, None, motion.displacement, None, run.signals["F"])
    result = fit_time(record, model="rigid")
    assert_recovered(result, p, rtol=1e-6)
    assert result.residual_rms < 1e-9


@pytest.mark.slow
def test_actuator_force_records_are_fitted_with_both_paths():
    # The two-input H1 start separates H_v from H_a; the fit recovers the device.
    p = EHA.parameters
    motion = broadband(100.0, 20.0, seed=2)
    command = 300.0 * band_limited_noise(1.0, 0.3, 100.0, 20.0, 1e-3, seed=3).velocity
    record = synthesize_record(p, Record(motion.time, motion.velocity, None, command))
    assert_allclose(record.actuator_force, command)
    result = fit_time(record, model="leaky")
    assert_recovered(result, p, rtol=1e-6)


def test_several_records_with_their_own_steps_are_fitted_jointly():
    p = EHA.parameters
    records = [
        synthesize_record(p, band_limited_noise(0.05, 0.3, 10.0, 20.0, 1e-2, seed=4)),
        synthesize_record(p, band_limited_noise(0.05, 2.0, 100.0, 4.0, 1e-3, seed=5)),
    ]
    result = fit_time(records, model="leaky")
    assert_recovered(result, p, rtol=1e-6)
    assert result.points == sum(r.time.size for r in records)


def test_record_spectra_agree_with_the_exact_impedance():
    # Independent route: H_v from the network's closed form at the bins.
    p = ROT.parameters
    data = record_spectra(synthesize_record(p, broadband(duration=40.0)))
    exact = evaluate(p, "H_v", 2j * np.pi * data.frequency_hz)
    error = np.abs(data.response - exact) / np.abs(exact)
    # The sampled record differs from continuous time by the hold: a few
    # per cent near a tenth of the sampling rate (and at the band's lower
    # edge, where leakage counts), 2 % in between (leakage of each
    # segment's transient, even without noise).
    inner = (data.frequency_hz > 1.0) & (data.frequency_hz < 100.0)
    assert np.max(error[inner]) < 2e-2
    assert np.max(error) < 4e-2
    # Only the excited band 0.3 to 200 Hz is kept.
    assert data.frequency_hz.min() < 1.0
    assert 190.0 < data.frequency_hz.max() <= 201.0


@pytest.mark.slow
def test_sinusoidal_records_take_the_frequency_route_unless_asked():
    records = synthesize_dyno(EHA.parameters, 0.005, np.geomspace(0.5, 40, 8))
    auto = fit_time(records)
    # The same as the transfer-function route by hand.
    by_hand = fit_frequency(records_to_frequency(records))
    assert_allclose(
        [getattr(auto.parameters, n) for n in NAMES],
        [getattr(by_hand.parameters, n) for n in NAMES],
    )
    assert auto.points == 8
    direct = fit_time(records, route="direct", model="leaky")
    assert direct.points == sum(r.time.size for r in records)
    # The dyno records repeat one discretised cycle, exact only to the step:
    # the direct route lands within 5e-4 of the truth (c_1, the least
    # sensitive, is the worst).
    assert_recovered(direct, EHA.parameters, rtol=5e-4)
    assert len(records_data(records)) == 1


@pytest.mark.slow
def test_intervals_cover_the_truth_with_force_noise():
    # 1 % force noise, 40 seeded records: each of the four fitted parameters'
    # 95 % interval should hold the truth in about 95 % of the trials. With
    # 160 intervals the binomial standard error is 1.7 %; we accept 88 % to 99 %
    # (seeds 11 to 16 give 91 % to 96 %; intervals twice too wide would give
    # 100 %). The 300-trial check in test_time_fit_coverage is the tight one.
    p = ROT.parameters
    motion = sweep(0.004, 2.0, 100.0, 2.0, 1e-3)
    clean = synthesize_record(p, motion)
    rng = np.random.default_rng(11)
    scale = 0.01 * math.sqrt(float(np.mean(clean.force**2)))
    hits = []
    for _ in range(40):
        noisy = Record(
            clean.time,
            clean.velocity,
            None,
            None,
            clean.force + scale * rng.standard_normal(clean.force.size),
        )
        result = fit_time(noisy, model="rigid", guess=p.as_dict())
        for name in ("m_eq", "c_eq", "c_m", "k_m"):
            low, high = result.confidence_95[name]
            hits.append(low <= getattr(p, name) <= high)
    assert 0.88 <= np.mean(hits) <= 0.99
    # The residual is the noise, relative to the RMS force: over 240 records
    # (seeds 11-16) it scatters by 1.5 % around 0.0100, so four deviations.
    assert 0.0094 < result.residual_rms < 0.0106


def test_a_band_below_the_resonance_flags_the_inertia():
    p = ROT.parameters  # resonance near 30 Hz
    record = synthesize_record(p, broadband(5.0, 60.0), noise=0.01, seed=2)
    result = fit_time(record, model="rigid")
    assert not result.identifiable["m_eq"]
    assert "outside the measured band" in result.reasons["m_eq"]


def test_errors_name_what_is_wrong():
    motion = broadband()
    with pytest.raises(InputError, match="measured force"):
        fit_time(motion)
    with pytest.raises(InputError, match="at least one record"):
        fit_time([])
    record = synthesize_record(ROT.parameters, motion)
    with pytest.raises(InputError, match="route"):
        fit_time(record, route="fast")
    with pytest.raises(InputError, match="settle"):
        fit_time(record, settle=1.0)
    with pytest.raises(InputError, match="frequency route needs sinusoidal"):
        fit_time(record, route="frequency")
    with pytest.raises(InputError, match="unknown parameter"):
        fit_time(record, fixed={"mass": 1.0})
    flat = Record(
        motion.time, np.full(motion.time.size, 0.1), None, None, np.full(motion.time.size, 25.0)
    )
    with pytest.raises(InputError, match="coherent"):
        fit_time(flat)
    with pytest.raises(InputError, match="one device"):
        synthesize_record(Parameters(m_eq=[1.0, 2.0], c_eq=1, c_1=2, c_m=1, k_m=1e4), motion)


@pytest.mark.parametrize("tilt", [1.0, 1e-6], ids=["apart", "nearly parallel"])
def test_the_initial_state_projection_is_the_qr_projection(tilt):
    # The residual is made orthogonal to the two free responses: the same
    # projection as a QR factorisation's (the independent route), also when
    # the two are nearly parallel, and scaled columns weigh alike.
    from emdamper.identification.time_fit import _without

    rng = np.random.default_rng(5)
    first = rng.normal(size=(3, 400)) * 1e-6  # micrometres beside metres per second
    second = first * 1e6 + tilt * rng.normal(size=(3, 400))
    error = rng.normal(size=(3, 400))
    ours = _without(error, first, second)
    for n in range(3):
        Q, _ = np.linalg.qr(np.column_stack([first[n], second[n]]))
        expected = error[n] - Q @ (Q.T @ error[n])
        assert_allclose(ours[n], expected, rtol=0, atol=1e-9 * np.abs(error[n]).max())
        size = np.linalg.norm(error[n])
        assert abs(ours[n] @ first[n]) <= 1e-12 * np.linalg.norm(first[n]) * size
        assert abs(ours[n] @ second[n]) <= 1e-9 * np.linalg.norm(second[n]) * size


def test_a_free_response_inside_the_other_s_span_is_dropped():
    # Parallel responses span one direction: only it is projected out.
    from emdamper.identification.time_fit import _without

    rng = np.random.default_rng(6)
    first = rng.normal(size=(1, 300))
    error = rng.normal(size=(1, 300))
    u = first[0] / np.linalg.norm(first[0])
    expected = error[0] - u * (u @ error[0])
    assert_allclose(_without(error, first, 3.0 * first)[0], expected, atol=1e-12)
