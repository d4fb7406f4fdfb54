"""The absorber in the car: roads, comfort, car models, the closed loop, its metrics and runs.

The pipeline of the wing, one module each::

    road (ISO 8608) | comfort (ISO 2631-1)
    loop (Law, RideModel) -> corner -> quarter_car | half_car | full_ride
        -> metrics (exact stationary values) | simulation (time runs)

* :mod:`~emdamper.vehicle.road` — ISO 8608 spectra in both conventions,
  seeded realisations and events;
* :mod:`~emdamper.vehicle.comfort` — the ISO 2631-1 weightings and comfort
  bands;
* :mod:`~emdamper.vehicle.loop` — control laws, the closed loop
  :class:`~emdamper.vehicle.loop.RideModel` and its transmissibilities;
* :mod:`~emdamper.vehicle.corner` — a force element between a body mount
  and a wheel, coupled into the car's state;
* :mod:`~emdamper.vehicle.quarter_car`, :mod:`~emdamper.vehicle.half_car` —
  the car models, their presets and their assembly;
* :mod:`~emdamper.vehicle.full_car`, :mod:`~emdamper.vehicle.full_ride` —
  the full car and its presets, and its closed loop on two tracks;
* :mod:`~emdamper.vehicle.handling` — the manoeuvres that roll and pitch a
  full car;
* :mod:`~emdamper.vehicle.metrics` — stationary metrics on a random road,
  by Lyapunov equations or spectral integrals, for one design or a sweep;
* :mod:`~emdamper.vehicle.simulation` — time runs over road records, with
  limited machines.
"""

from emdamper.vehicle.comfort import COMFORT_BANDS, WEIGHTINGS, Weighting, comfort_band, weighting
from emdamper.vehicle.full_car import FULL_CARS, FullCar, full_car
from emdamper.vehicle.full_ride import build_full_ride, corner_metrics
from emdamper.vehicle.half_car import HALF_CARS, HalfCar, build_half_ride, half_car
from emdamper.vehicle.handling import (
    Manoeuvre,
    braking,
    combined,
    sine_with_dwell,
    steady_cornering,
    step_steer,
)
from emdamper.vehicle.loop import LAWS, Law, OpenLoop, RideModel
from emdamper.vehicle.metrics import RideMetrics, ride_metrics
from emdamper.vehicle.modal import modal_skyhook
from emdamper.vehicle.quarter_car import GRAVITY, QUARTER_CARS, QuarterCar, build_ride, quarter_car
from emdamper.vehicle.road import (
    CLASSES,
    N0,
    OMEGA0,
    bump,
    class_roughness,
    displacement_psd,
    displacement_psd_angular,
    pothole,
    random_road,
    random_tracks,
    road_step,
    temporal_psd,
    velocity_psd,
)
from emdamper.vehicle.simulation import RideRun, simulate_ride
from emdamper.vehicle.transmissibility import QUANTITIES, transmissibility

__all__ = [
    "CLASSES",
    "COMFORT_BANDS",
    "FULL_CARS",
    "GRAVITY",
    "HALF_CARS",
    "LAWS",
    "N0",
    "OMEGA0",
    "QUANTITIES",
    "QUARTER_CARS",
    "WEIGHTINGS",
    "FullCar",
    "HalfCar",
    "Law",
    "Manoeuvre",
    "OpenLoop",
    "QuarterCar",
    "RideMetrics",
    "RideModel",
    "RideRun",
    "Weighting",
    "braking",
    "build_full_ride",
    "build_half_ride",
    "build_ride",
    "bump",
    "class_roughness",
    "combined",
    "comfort_band",
    "corner_metrics",
    "displacement_psd",
    "displacement_psd_angular",
    "full_car",
    "half_car",
    "modal_skyhook",
    "pothole",
    "quarter_car",
    "random_road",
    "random_tracks",
    "ride_metrics",
    "road_step",
    "simulate_ride",
    "sine_with_dwell",
    "steady_cornering",
    "step_steer",
    "temporal_psd",
    "transmissibility",
    "velocity_psd",
    "weighting",
]
