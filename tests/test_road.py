import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import integrate, signal

from emdamper import InputError
from emdamper.vehicle import (
    bump,
    class_roughness,
    displacement_psd,
    displacement_psd_angular,
    pothole,
    random_road,
    road_step,
    temporal_psd,
    velocity_psd,
)
from tolerances import ALGEBRAIC, PUBLISHED


def test_class_values_and_bounds():
    # ISO 8608 Table: G_d(n0) geometric means 16, 64, ... 262144 x 1e-6 m^3.
    for k, letter in enumerate("ABCDEFGH"):
        low, mean, high = class_roughness(letter)
        assert_allclose(mean, 16e-6 * 4**k, **ALGEBRAIC)
        assert high == 2 * mean
        assert low == 0.0 if letter == "A" else low == mean / 2
    assert class_roughness("c") == class_roughness("C")
    assert class_roughness(" d ") == class_roughness("D")
    for bad in ("Z", "", "AB", 3, None):
        with pytest.raises(InputError) as raised:
            class_roughness(bad)
        assert str(raised.value) == f"road class {bad!r} is not one of A, B, C, D, E, F, G, H"


def test_angular_convention_matches_the_iso_reference_values():
    # ISO 8608 quotes G_d(Omega0 = 1 rad/m) = 1e-6 m^3 for class A (w = 2), 4x per class.
    for k, letter in enumerate("ABC"):
        assert_allclose(displacement_psd_angular(1.0, letter), 1e-6 * 4**k, **PUBLISHED)


def test_both_conventions_carry_the_same_variance():
    n_band = (0.05, 2.0)
    spatial = integrate.quad(lambda n: displacement_psd(n, "D", 2.5), *n_band)[0]
    angular = integrate.quad(
        lambda o: displacement_psd_angular(o, "D", 2.5),
        2 * math.pi * n_band[0],
        2 * math.pi * n_band[1],
    )[0]
    assert_allclose(angular, spatial, rtol=1e-10)


def test_temporal_psds():
    V = 20.0
    f = np.array([0.5, 3.0, 30.0])
    assert_allclose(temporal_psd(f, V, "C"), displacement_psd(f / V, "C") / V, **ALGEBRAIC)
    # w = 2: the road speed is white, 4 pi^2 G_d(n0) n0^2 V.
    assert_allclose(velocity_psd(f, V, "C"), 4 * math.pi**2 * 256e-6 * 0.01 * V, rtol=1e-12)
    # Any other waviness, written out: (2 pi f)^2 G_d(n0) (f / (V n0))^-w / V.
    expected = (2 * math.pi * f) ** 2 * 256e-6 * (f / (V * 0.1)) ** -2.5 / V
    assert_allclose(velocity_psd([0.5, 3, 30], V, "C", w=2.5), expected, rtol=1e-12)


def test_realisation_is_seeded_and_has_the_psd():
    a = random_road("C", 20.0, 200.0, 1e-3, seed=5)
    b = random_road("C", 20.0, 200.0, 1e-3, seed=5)
    assert np.array_equal(a.displacement, b.displacement)
    # The variance is exactly the band integral of the PSD on the record's grid.
    f = np.fft.rfftfreq(a.time.size, 1e-3)
    df = f[1]
    inside = (f >= 0.011 * 20) & (f <= 2.83 * 20)
    assert_allclose(
        np.mean(a.displacement**2), np.sum(temporal_psd(f[inside], 20.0, "C")) * df, rtol=1e-9
    )
    # A Welch estimate follows G_z: 16.4 s segments, 21 bins (1.3 Hz) around
    # each frequency. Over 40 seeds the ratio scatters by 2.5 % (at most 7 %)
    # around biases below 0.8 %: the bound is four deviations plus the bias.
    fw, pw = signal.welch(a.displacement, fs=1000.0, nperseg=2**14)
    for target in (1.0, 5.0, 20.0):
        i = np.argmin(np.abs(fw - target))
        band = slice(i - 10, i + 11)
        assert_allclose(np.mean(pw[band]), np.mean(temporal_psd(fw[band], 20.0, "C")), rtol=0.11)
    # The speed is the exact derivative of the same sum of sines: bin by bin,
    # its transform is j 2 pi f times the displacement's.
    Z, V = np.fft.rfft(a.displacement), np.fft.rfft(a.velocity)
    assert_allclose(V, 2j * np.pi * f * Z, rtol=0, atol=1e-9 * np.abs(V).max())


def test_events():
    b = bump(0.05, 0.5, 10.0, 1.0, 1e-4)
    assert_allclose(b.displacement.max(), 0.05, rtol=1e-6)
    # Nothing but the bump: the road is flat, and still, before 0.5 s and
    # after 0.55 s (0.5 m at 10 m/s).
    outside = (b.time < 0.5) | (b.time > 0.55 + 1e-9)
    assert np.all(b.displacement[outside] == 0.0)
    assert np.all(b.velocity[outside] == 0.0)
    assert b.time[np.argmax(b.displacement)] == pytest.approx(0.525, abs=1e-4)
    integral = integrate.cumulative_trapezoid(b.velocity, dx=1e-4, initial=0.0)
    assert_allclose(integral, b.displacement, rtol=0, atol=1e-6)
    assert_allclose(pothole(0.03, 0.4, 10.0, 1.0, 1e-4).displacement.min(), -0.03, rtol=1e-6)
    # A pothole is the bump turned over, met at the time asked for.
    hole = pothole(0.03, 0.4, 10.0, 1.0, 1e-4, start=0.2)
    assert np.array_equal(hole.displacement, -bump(0.03, 0.4, 10.0, 1.0, 1e-4, 0.2).displacement)
    assert hole.time[np.argmin(hole.displacement)] == pytest.approx(0.2 + 0.02, abs=1e-4)
    s = road_step(0.02, 0.1, 10.0, 1.0, 1e-4)
    assert s.displacement[-1] == pytest.approx(0.02)
    assert s.displacement[0] == 0.0


def test_a_road_step_ramps_with_the_speed_its_profile_implies():
    s = road_step(0.02, 0.1, 10.0, 1.0, 1e-5, start=0.3)
    # Flat before the wheel reaches it (t < 0.3 s), at the height once past
    # the ramp (0.1 m at 10 m/s: 10 ms), half-way up in the middle.
    t = s.time
    assert np.all(s.displacement[t < 0.3] == 0.0)
    assert np.all(s.displacement[t > 0.31 + 1e-9] == pytest.approx(0.02))
    assert s.displacement[np.argmin(np.abs(t - 0.305))] == pytest.approx(0.01)
    # The speed is the derivative of the profile (the trapezoid rule's error
    # over the ramp is about 3e-8 m at this step); peak h pi V / (2 rise).
    integral = integrate.cumulative_trapezoid(s.velocity, dx=1e-5, initial=0.0)
    assert_allclose(integral, s.displacement, rtol=0, atol=1e-7)
    assert s.velocity.max() == pytest.approx(0.02 * math.pi * 10.0 / 0.2, rel=1e-6)
    assert np.all(s.velocity[(t < 0.3) | (t > 0.31 + 1e-9)] == 0.0)
    # A step down is the step up turned over.
    down = road_step(-0.02, 0.1, 10.0, 1.0, 1e-5, start=0.3)
    assert np.array_equal(down.displacement, -s.displacement)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (
            lambda: road_step(0.02, 0.0, 10.0, 1.0, 1e-3),
            "rise = 0.0 m is not allowed: rise must be finite and > 0",
        ),
        (
            lambda: road_step(0.02, 0.1, 0.0, 1.0, 1e-3),
            "speed = 0.0 m/s is not allowed: speed must be finite and > 0",
        ),
        (
            lambda: road_step(math.inf, 0.1, 10.0, 1.0, 1e-3),
            "height = inf m is not allowed: height must be finite",
        ),
        (
            lambda: bump(math.nan, 0.5, 10.0, 1.0, 1e-3),
            "height = nan m is not allowed: height must be finite",
        ),
        (
            lambda: bump(0.05, 0.0, 10.0, 1.0, 1e-3),
            "length = 0.0 m is not allowed: length must be finite and > 0",
        ),
        (
            lambda: bump(0.05, 0.5, -1.0, 1.0, 1e-3),
            "speed = -1.0 m/s is not allowed: speed must be finite and > 0",
        ),
        (
            lambda: random_road("C", 0.0, 1.0, 1e-3),
            "speed = 0.0 m/s is not allowed: speed must be finite and > 0",
        ),
        (
            lambda: temporal_psd([1.0], 0.0, "C"),
            "speed = 0.0 m/s is not allowed: speed must be finite and > 0",
        ),
        (
            lambda: temporal_psd([1.0], 1.0, 0.0),
            r"G_d(n0) = 0.0 m^3 is not allowed: G_d(n0) must be finite and > 0",
        ),
        (
            lambda: temporal_psd([1.0], 1.0, "C", w=0.0),
            "w = 0.0 - is not allowed: w must be finite and > 0",
        ),
    ],
)
def test_each_event_and_spectrum_names_the_value_it_refuses(call, message):
    with pytest.raises(InputError) as raised:
        call()
    assert str(raised.value) == message


def test_events_take_a_speed_or_a_length_just_above_zero():
    # The bounds are "> 0", not ">= 1": a slow crawl over a short event is fine.
    assert bump(0.05, 0.5, 0.5, 2.0, 1e-3).displacement.max() > 0
    assert road_step(0.02, 0.5, 0.5, 2.0, 1e-3).displacement[-1] == pytest.approx(0.02)
    assert random_road("C", 0.5, 10.0, 1e-2, seed=1).displacement.std() > 0
    assert temporal_psd([1.0], 0.5, 2e-4, w=0.5)[0] > 0


def test_the_band_holds_both_its_edges_and_not_the_mean():
    # 1e4 samples at 10 ms: bins every 0.01 Hz, so at 10 m/s the band edges
    # 0.01 and 1 cycles/m fall on bins 10 and 1000 exactly.
    road = random_road(2e-4, 10.0, 99.99, 1e-2, seed=4, n_band=(0.01, 1.0))
    spectrum = np.abs(np.fft.rfft(road.displacement))
    f = np.fft.rfftfreq(road.time.size, 1e-2)
    assert (f[10], f[1000]) == (0.01 * 10.0, 1.0 * 10.0)
    assert spectrum[10] > 0 and spectrum[1000] > 0, "an edge bin was left out"
    assert spectrum[9] < 1e-12 * spectrum[10] and spectrum[1001] < 1e-12 * spectrum[1000]
    # A band from 0 still leaves the mean out (G_d is infinite there).
    from_zero = random_road(2e-4, 10.0, 99.99, 1e-2, seed=4, n_band=(0.0, 1.0))
    assert np.all(np.isfinite(from_zero.displacement))
    assert abs(np.mean(from_zero.displacement)) < 1e-15


def test_a_realisation_follows_its_waviness_and_takes_a_generator():
    # The variance is the band integral of the PSD of the w asked for.
    road = random_road("C", 20.0, 200.0, 1e-3, seed=5, w=2.5)
    f = np.fft.rfftfreq(road.time.size, 1e-3)
    inside = (f >= 0.011 * 20) & (f <= 2.83 * 20)
    band = np.sum(temporal_psd(f[inside], 20.0, "C", w=2.5)) * f[1]
    assert_allclose(np.mean(road.displacement**2), band, rtol=1e-9)
    # A Generator is used as given, an int seeds a new one.
    by_generator = random_road("C", 20.0, 1.0, 1e-3, seed=np.random.default_rng(7))
    assert np.array_equal(
        by_generator.displacement, random_road("C", 20.0, 1.0, 1e-3, seed=7).displacement
    )
