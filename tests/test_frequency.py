import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import reference as ref
from emdamper import (
    EHA,
    ROT,
    InputError,
    Parameters,
    frequency_grid,
    phase_deg,
    response,
    transfer_function,
)
from emdamper.frequency import FrequencyResponse
from strategies import parameters
from tolerances import ALGEBRAIC


def test_record_fields_and_units():
    f = frequency_grid(0.1, 1000.0, 50)
    r = response(EHA.parameters, "H_v", f)
    assert r.frequency_hz.shape == (50,)
    assert r.unit == "N s/m"
    assert_allclose(r.response, ref.H_v(ref.jw(f), *ref.values(EHA.parameters)), **ALGEBRAIC)
    assert_allclose(r.magnitude, np.abs(r.response), **ALGEBRAIC)
    data = r.as_dict()
    assert data == {
        "quantity": "H_v",
        "unit": "N s/m",
        "c_a": 0.0,
        "closure": "free-end",
        "frequency_hz": f.tolist(),
        "real": r.response.real.tolist(),
        "imag": r.response.imag.tolist(),
        "magnitude": np.abs(r.response).tolist(),
        "phase_deg": r.phase_deg.tolist(),
    }
    # c_t keeps the law it was computed for; F/v is -H_v, in N s/m.
    c_t = response(EHA.parameters, "c_t", f, 3000.0, "machine")
    assert (c_t.c_a, c_t.closure, c_t.unit, c_t.quantity) == (3000.0, "machine", "N s/m", "c_t")
    machine = transfer_function(EHA.parameters, "c_t", 3000.0, "machine")
    assert_allclose(c_t.response, machine.on_imaginary_axis(2 * np.pi * f), rtol=1e-14)
    free_end = response(EHA.parameters, "c_t", f, 3000.0).response
    assert np.max(np.abs(free_end - c_t.response)) > 1e-3 * np.max(np.abs(c_t.response))
    f_v = response(EHA.parameters, "F/v", f)
    assert np.array_equal(f_v.response, -r.response)
    assert (f_v.unit, f_v.quantity) == ("N s/m", "F/v")
    assert response(EHA.parameters, "H_a", f).unit == "N/N"


@given(parameters())
def test_force_per_speed_phase_is_on_the_minus_180_branch(p):
    f = np.logspace(-3, 5, 300)
    phase = response(p, "F/v", f).phase_deg
    # Passivity puts the phase of -H_v in [-270, -90]; at DC it is -180 when c_eq > 0.
    assert np.all(phase >= -270 - 1e-9)
    assert np.all(phase <= -90 + 1e-9)
    if p.c_eq > 0:
        assert_allclose(response(p, "F/v", [0.0]).phase_deg, -180.0, atol=1e-12)
    h_v_phase = response(p, "H_v", f).phase_deg
    assert_allclose(phase, h_v_phase - 180.0, atol=1e-9)


def test_phase_is_continuous_on_a_dense_grid():
    f = np.logspace(-3, 5, 20000)
    for device in (EHA, ROT):
        for quantity in ("H_a", "F/v", "c_t"):
            phase = response(device.parameters, quantity, f, 3000.0).phase_deg
            assert np.max(np.abs(np.diff(phase))) < 5.0, (device.name, quantity)


def test_phase_rule():
    # The branch is (dc - 180, dc + 180]: by default (-180, 180], for any dc.
    assert_allclose(phase_deg(np.exp(-1j * np.radians(179.5))), -179.5, **ALGEBRAIC)
    assert_allclose(phase_deg(np.exp(1j * np.radians(250.0)), 90.0), 250.0, **ALGEBRAIC)
    assert_allclose(phase_deg(np.exp(1j * np.radians(-60.0)), -200.0), -60.0, **ALGEBRAIC)
    assert_allclose(phase_deg(np.exp(1j * np.radians(-60.0)), 200.0), 300.0, **ALGEBRAIC)
    assert phase_deg(-1.0 + 0j, -180.0) == -180.0
    assert_allclose(phase_deg(1j, 0.0), 90.0, **ALGEBRAIC)
    assert_allclose(phase_deg(-1j, -180.0), -90.0, **ALGEBRAIC)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (
            lambda: frequency_grid(0.0, 10.0, 5),
            "f_min = 0.0 Hz is not allowed: f_min must be finite and > 0",
        ),
        (
            lambda: frequency_grid(10.0, 1.0, 5),
            "f_max = 1.0 Hz is not allowed: f_max must exceed f_min = 10.0 Hz",
        ),
        (
            lambda: frequency_grid(10.0, 10.0, 5),
            "f_max = 10.0 Hz is not allowed: f_max must exceed f_min = 10.0 Hz",
        ),
        (
            lambda: frequency_grid(1.0, 10.0, 1),
            "points = 1 is not allowed: points must be an integer >= 2",
        ),
        (
            lambda: frequency_grid(1.0, 10.0, True),
            "points = True is not allowed: points must be an integer >= 2",
        ),
        (
            lambda: frequency_grid(1.0, 10.0, 2.5),
            "points = 2.5 is not allowed: points must be an integer >= 2",
        ),
        (
            lambda: frequency_grid(1.0, math.inf, 5),
            "f_max = inf Hz is not allowed: f_max must be finite and > 0",
        ),
        (
            lambda: response(EHA.parameters, "H_a", [-1.0]),
            "frequency_hz = -1.0 Hz is not allowed: frequency_hz must be finite and >= 0",
        ),
        (
            lambda: response(EHA.parameters, "G", [1.0]),
            "quantity = 'G' is not allowed: quantity must be one of H_a, H_v, c_t, F/v",
        ),
    ],
)
def test_bad_frequency_inputs(call, message):
    # Each refusal names the parameter, its value, its unit and what is allowed.
    with pytest.raises(InputError) as raised:
        call()
    assert str(raised.value) == message


def test_the_default_grid_spans_the_suspension_band():
    # 0.1 Hz to 1 kHz, 500 log-spaced points, as documented in the CLI help.
    grid = frequency_grid()
    assert grid.size == 500
    assert (grid[0], grid[-1]) == pytest.approx((0.1, 1000.0), rel=1e-14)


def test_the_grid_s_edges_are_allowed():
    # Two points, a numpy integer, and 0 Hz in a response are all allowed.
    assert_allclose(frequency_grid(1.0, 10.0, 2), [1.0, 10.0], rtol=1e-15)
    assert frequency_grid(0.5, 2.0, np.int64(3)).size == 3
    assert response(EHA.parameters, "H_a", [0.0]).response.shape == (1,)


@given(parameters(), st.floats(0.0, 1e6))
def test_compiled_imaginary_axis_matches_general_evaluation(p, f_hz):
    tf = transfer_function(p, "c_t", 1500.0)
    omega = np.array([2 * np.pi * f_hz])
    fused = tf.on_imaginary_axis(omega)
    general = tf(1j * omega)
    assert_allclose(fused, general, rtol=1e-13, atol=0, equal_nan=True)
    # In Hz: the coefficients scaled by (2 pi)^k instead of the grid by 2 pi.
    in_hz = tf.on_imaginary_axis(np.array([f_hz]), scale=2 * np.pi)
    assert_allclose(in_hz, general, rtol=1e-13, atol=0, equal_nan=True)


def test_outer_layout_of_devices_and_frequencies():
    p = Parameters(m_eq=np.ones((3, 1)), c_eq=1.0, c_1=np.inf, c_m=1.0, k_m=np.array([1e4, 2e4]))
    f = np.array([0.5, 1.0, 2.0, 4.0])
    r = response(p, "H_a", f)
    assert r.response.shape == (3, 2, 4)
    assert_allclose(r.response[2, 1], ref.H_a(ref.jw(f), 1.0, 1.0, np.inf, 1.0, 2e4), **ALGEBRAIC)


def test_a_quantity_without_a_known_dc_phase_is_unwrapped_along_frequency():
    # Pure delays of 0.01 and 0.02 s: the unwrapped phase is -360 f tau, row by
    # row, past many turns (a vehicle transmissibility takes this path).
    f = np.linspace(0.0, 200.0, 2001)
    tau = np.array([[0.01], [0.02]])
    record = FrequencyResponse(f, np.exp(-2j * np.pi * f * tau), "body_acceleration", "-")
    assert_allclose(record.phase_deg, -360.0 * f * tau, rtol=0, atol=1e-9)


def test_a_grid_too_large_for_memory_is_refused_up_front(monkeypatch):
    import emdamper.frequency as frequency

    with pytest.raises(InputError) as refused:
        frequency.frequency_grid(0.1, 1000.0, 10**9)
    assert str(refused.value) == (
        "points = 1000000000 is not allowed: at most 1e+07 frequencies "
        "(16 bytes each per device and quantity)"
    )
    monkeypatch.setattr(frequency, "MAX_POINTS", 5)
    assert frequency.frequency_grid(1.0, 10.0, 5).size == 5
    with pytest.raises(InputError, match="points = 6 is not allowed"):
        frequency.frequency_grid(1.0, 10.0, 6)


@pytest.mark.parametrize("quantity", ["H_v", "F/v", "c_t"])
def test_a_response_written_into_a_given_output_is_the_fresh_one(quantity):
    rng = np.random.default_rng(2)
    p = Parameters(m_eq=10 ** rng.uniform(0.5, 2, (30, 1)), c_eq=300.0, c_1=1e4, c_m=50.0, k_m=3e5)
    f = np.logspace(-1, 3, 3000)  # 9e4 values: the compiled route
    out = np.full((30, 1, f.size), np.nan + 0j)
    fresh = response(p, quantity, f, c_a=700.0)
    written = response(p, quantity, f, c_a=700.0, out=out)
    assert written.response is out
    np.testing.assert_array_equal(out, fresh.response)
    single = response(EHA.parameters, quantity, f[:5], c_a=700.0, out=np.empty(5, complex))
    np.testing.assert_array_equal(
        single.response, response(EHA.parameters, quantity, f[:5], c_a=700.0).response
    )


@pytest.mark.parametrize(
    "out",
    [
        np.empty((3, 7), complex),  # shape
        np.empty((3, 8), np.complex64),  # dtype
        np.empty((8, 3), complex).T,  # not C-contiguous
        [[0j] * 8] * 3,  # not an array
    ],
)
def test_an_output_that_does_not_fit_is_refused(out):
    p = Parameters(m_eq=np.array([1.0, 2.0, 3.0])[:, None], c_eq=1.0, c_1=np.inf, c_m=1.0, k_m=1e4)
    with pytest.raises(
        InputError,
        match=r"out must be a writeable C-contiguous complex128 array of shape \(3, 8\)",
    ):
        response(p[:, 0], "H_a", np.linspace(1, 8, 8), out=out)


def test_a_read_only_output_is_refused():
    out = np.empty(8, complex)
    out.setflags(write=False)
    with pytest.raises(InputError, match="writeable"):
        response(EHA.parameters, "H_a", np.linspace(1, 8, 8), out=out)
