"""A Device (a preset) works wherever its Parameters do, and anything else is refused."""

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from emdamper import EHA, ROT, InputError, features, response, state_space, transfer_function
from emdamper.identification import synthesize_dyno, synthesize_frequency
from emdamper.interop import to_scipy_state_space
from emdamper.machine import Machine, shunted_impedance
from emdamper.simulation import build_plant, dyno, simulate, sinusoidal_power
from emdamper.vehicle import Law, build_half_ride, build_ride, half_car, quarter_car

T = np.arange(200) * 1e-3
V = 0.1 * np.sin(2 * np.pi * 5 * T)
MACHINE = Machine(k_t=0.5, k_e=0.5, R=0.2, L=5e-4, tau_m=0.5 / 60)

CALLS = {
    "features": lambda d: features(d, 500.0).resonance_frequency_hz,
    "response": lambda d: response(d, "c_t", [0.5, 5.0, 50.0], 500.0).response,
    "transfer_function": lambda d: transfer_function(d, "H_v").numerator,
    "state_space": lambda d: state_space(d, 300.0).A,
    "simulate": lambda d: simulate(d, T, V, c_a=300.0).signals["F"],
    "build_plant": lambda d: build_plant(d, 300.0).A,
    "dyno": lambda d: dyno(d, 0.01, [1.0, 5.0]).peak_force,
    "sinusoidal_power": lambda d: sinusoidal_power(d, 0.01, 5.0, 300.0).mean_power_in,
    "to_scipy_state_space": lambda d: to_scipy_state_space(d, 300.0).A,
    "shunted_impedance": lambda d: shunted_impedance(d, MACHINE, 0.5, [5.0]),
    "synthesize_frequency": lambda d: (
        synthesize_frequency(d, "H_v", [1.0, 10.0], noise=0.0).response
    ),
    "synthesize_dyno": lambda d: synthesize_dyno(d, 0.005, [2.0], noise=0.0, seed=0)[0].force,
}


@pytest.mark.parametrize("name", sorted(CALLS))
@pytest.mark.parametrize("device", [EHA, ROT], ids=["EHA", "ROT"])
def test_a_device_gives_what_its_parameters_give(name, device):
    call = CALLS[name]
    assert_array_equal(np.asarray(call(device)), np.asarray(call(device.parameters)))


@pytest.mark.parametrize("name", sorted(CALLS))
def test_something_else_is_refused_with_its_type(name):
    with pytest.raises(InputError, match=r"must be Parameters or a Device.*got str"):
        CALLS[name]("rot")


def test_a_device_in_the_car_is_its_absorber_not_nothing():
    # A Device used to fall through to "no element": a passive car, silently.
    car, law = quarter_car("matlab"), Law("viscous", 1500.0)
    with_device = build_ride(car, ROT, law)
    with_parameters = build_ride(car, ROT.parameters, law)
    assert with_device.A.shape == with_parameters.A.shape == (6, 6)
    assert_array_equal(with_device.A, with_parameters.A)
    assert with_device.label == "ROT"
    half = build_half_ride(half_car("passenger-half"), EHA, ROT, law)
    reference = build_half_ride(half_car("passenger-half"), EHA.parameters, ROT.parameters, law)
    assert_array_equal(half.A, reference.A)
    with pytest.raises(
        InputError, match="element must be None, 'ideal', Parameters or a Device, got float"
    ):
        build_ride(car, 3.0, law)
