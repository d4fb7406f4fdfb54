# Test extras: a missing one fails here instead of skipping the module.
import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

import reference as ref
from emdamper import EHA, ROT, InputError, Parameters, transfer_function
from emdamper.interop import (
    proper_coefficients,
    to_control_miso,
    to_control_state_space,
    to_control_transfer_function,
    to_scipy_state_space,
    to_scipy_transfer_function,
)
from emdamper.rational import Rational

OMEGA = 2 * np.pi * np.logspace(-2, 3, 60)


@pytest.mark.parametrize("device", [EHA, ROT], ids=["EHA", "ROT"])
def test_python_control_state_space_and_miso(device):
    p = device.parameters
    ss = to_control_state_space(p)
    assert ss.input_labels == ["v", "F_a"]
    assert ss.output_labels == ["F"]
    assert ss.state_labels == ["delta", "v_eq"]
    response = ss.frequency_response(OMEGA).complex
    assert_allclose(response[0, 0], -ref.H_v(1j * OMEGA, *ref.values(p)), rtol=1e-10)
    assert_allclose(response[0, 1], ref.H_a(1j * OMEGA, *ref.values(p)), rtol=1e-10)
    miso = to_control_miso(p)
    assert miso.input_labels == ["v", "F_a"]
    assert_allclose(
        miso.frequency_response(OMEGA).complex[0, 1],
        ref.H_a(1j * OMEGA, *ref.values(p)),
        rtol=1e-10,
    )


def test_closed_loop_and_siso_conversions():
    p = EHA.parameters
    closed = to_control_state_space(p, 2000.0)
    assert closed.input_labels == ["v"]
    assert_allclose(
        closed.frequency_response(OMEGA).complex.ravel(),
        -ref.c_t(1j * OMEGA, 2000.0, *ref.values(p)),
        rtol=1e-10,
    )
    tf = to_control_transfer_function(transfer_function(p, "c_t", 2000.0), "v", "F")
    assert_allclose(
        tf.frequency_response(OMEGA).complex.ravel(),
        ref.c_t(1j * OMEGA, 2000.0, *ref.values(p)),
        rtol=1e-10,
    )
    scipy_tf = to_scipy_transfer_function(ROT.parameters, "H_a")
    _, h = signal.freqresp(scipy_tf, OMEGA)
    assert_allclose(h, ref.H_a(1j * OMEGA, *ref.values(ROT.parameters)), rtol=1e-10)
    scipy_ss = to_scipy_state_space(ROT.parameters, 500.0, "machine")
    assert scipy_ss.B.shape == (2, 1)


def test_improper_and_family_inputs_give_clear_errors():
    improper = Rational(np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 1.0]))
    with pytest.raises(InputError, match="improper"):
        to_control_transfer_function(improper, "u", "y")
    with pytest.raises(InputError, match="improper"):
        proper_coefficients(improper)
    family = Parameters(m_eq=np.array([1.0, 2.0]), c_eq=1.0, c_1=1.0, c_m=1.0, k_m=1.0)
    with pytest.raises(InputError, match="one device"):
        to_control_state_space(family)
