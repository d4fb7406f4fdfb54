"""The ride metrics' record and one design's last arithmetic, worked by hand."""

import math

import numpy as np
import pytest

from emdamper import ROT
from emdamper.vehicle import Law, build_ride, quarter_car, ride_metrics
from emdamper.vehicle import metrics as metrics_module

CAR = quarter_car("matlab")


def test_the_table_lists_every_metric_with_its_unit_then_comfort_and_stability():
    metrics = ride_metrics(build_ride(CAR, ROT.parameters, Law("viscous", 1000.0)), "C", 20.0)
    rows = metrics._table().rows
    expected = [
        (name, getattr(metrics, name), unit) for name, unit in metrics_module.METRIC_UNITS.items()
    ]
    assert rows[: len(expected)] == expected
    # The last two rows carry no unit: a comfort label and a flag.
    assert rows[len(expected) :] == [
        ("comfort (ISO 2631-1)", metrics.comfort, ""),
        ("stable", True, ""),
    ]


def test_a_variance_rounded_below_zero_reads_as_a_zero_rms():
    # A covariance a rounding below zero (an output that does not move) must
    # give an RMS of exactly 0, not the complex square root of a negative.
    model = build_ride(CAR, ROT.parameters, Law("viscous", 1000.0))
    n = model.A.shape[-1]
    rms, _ = metrics_module._one_design(model, -1e-30 * np.eye(n), [-1e-30, -1e-30])
    for name, value in rms.items():
        assert isinstance(value, float), name
        assert value == 0.0 or math.isinf(value), (name, value)
    assert rms["Wk"] == 0.0
    assert rms["body_acceleration"] == 0.0


def test_a_tyre_damper_on_either_axle_makes_the_half_car_s_road_power_infinite():
    # White road speed through a tyre damper is white force on the road:
    # E[F w] is infinite, while the RMS outputs that do not see it stay finite.
    import dataclasses

    from emdamper.vehicle import build_half_ride, half_car

    car = half_car("passenger-half")
    for axle in ("c_tf", "c_tr"):
        damped = dataclasses.replace(car, **{axle: 200.0})
        model = build_half_ride(damped, ROT.parameters, ROT.parameters, Law("viscous", 1000.0))
        metrics = ride_metrics(model, "C", 20.0)
        assert metrics.mean_power_road == math.inf, axle
        assert math.isfinite(metrics.suspension_deflection_rms)
    plain = ride_metrics(
        build_half_ride(car, ROT.parameters, ROT.parameters, Law("viscous", 1000.0)), "C", 20.0
    )
    assert math.isfinite(plain.mean_power_road) and plain.mean_power_road > 0


def test_an_unstable_design_s_record_names_its_route():
    model = build_ride(CAR, ROT.parameters, Law("viscous", 3000.0))  # unstable (test_ride)
    for w, method in ((2.0, "lyapunov"), (2.5, "modal")):
        metrics = ride_metrics(model, "C", 20.0, w=w)
        assert metrics.stable is False
        assert metrics.method == method


def test_every_route_reports_a_stable_design_as_stable():
    from emdamper.vehicle import build_half_ride, half_car

    model = build_ride(CAR, ROT.parameters, Law("viscous", 1000.0))
    for w, method in ((2.0, "lyapunov"), (2.5, "modal"), (2.5, "spectral")):
        assert ride_metrics(model, "C", 20.0, w=w, method=method).stable is True, method
    half = build_half_ride(half_car("passenger-half"), ROT.parameters, ROT.parameters)
    assert ride_metrics(half, "C", 20.0).stable is True
    assert ride_metrics(half, "C", 20.0, w=2.5).stable is True


def test_a_route_that_does_not_apply_is_refused_by_name():
    from emdamper import InputError
    from emdamper.vehicle import build_half_ride, half_car

    model = build_ride(CAR, ROT.parameters, Law("viscous", 1000.0))
    with pytest.raises(InputError) as error:
        ride_metrics(model, "C", 20.0, method="exact")
    assert str(error.value) == (
        "method = 'exact' is not allowed: lyapunov, dense, modal, spectral or auto"
    )
    with pytest.raises(InputError) as error:
        ride_metrics(model, "C", 20.0, w=2.5, method="lyapunov")
    assert str(error.value) == "the Lyapunov route needs w = 2 (a white road speed)"
    half = build_half_ride(half_car("passenger-half"), ROT.parameters, ROT.parameters)
    with pytest.raises(InputError) as error:
        ride_metrics(half, "C", 20.0, w=2.5, method="modal")
    assert str(error.value) == (
        "the modal route takes a quarter car (one road input), not a half car"
    )
