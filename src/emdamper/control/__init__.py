"""Controller synthesis through the real absorber: the generalized plant, LQR, LQG, H2.

The pipeline of the wing, one module each::

    plant (GeneralizedPlant) -> closure -> controller (Controller, closed_loop)
        -> lqr | lqg | margins | sampled -> evaluation | sweep

* :mod:`~emdamper.control.plant` — the car with its elements' commands as
  inputs, on one of three design models (``absorber``, ``ideal``,
  ``first-order:HZ``);
* :mod:`~emdamper.control.closure` — the car closed by a controller with
  states of its own, every output and power form kept exact;
* :mod:`~emdamper.control.controller` — the linear controller (state or
  output feedback) and its loop on any car and element, as a
  :class:`~emdamper.vehicle.loop.RideModel` for every vehicle analysis;
* :mod:`~emdamper.control.lqr` — the linear-quadratic regulator with the
  ride cost's weights;
* :mod:`~emdamper.control.lqg` — output feedback from noisy sensors: the
  Kalman filter with the LQR gain, and the H2 optimum;
* :mod:`~emdamper.control.margins` — classical gain and phase margins at
  the actuator input (and the disk margin), on the car the controller runs on;
* :mod:`~emdamper.control.sampled` — the loop of a controller run at a
  sample rate, and its stability;
* :mod:`~emdamper.control.sweep` — a family of designs over their weights,
  the ride's trade-off curve;
* :mod:`~emdamper.control.evaluation` — designs on several models run on
  the real device, side by side.
"""

from emdamper.control.controller import Controller, closed_loop
from emdamper.control.evaluation import DesignComparison, compare_designs
from emdamper.control.lqg import DEFAULT_NOISE, h2, lqg, road_intensity
from emdamper.control.lqr import DEFAULT_WEIGHTS, WEIGHTS, lqr
from emdamper.control.margins import Margins, stability_margins
from emdamper.control.plant import DESIGN_MODELS, GeneralizedPlant, generalized_plant
from emdamper.control.sampled import SampledLoop, sampled_loop
from emdamper.control.sweep import WeightSweep, weight_sweep

__all__ = [
    "DEFAULT_NOISE",
    "DEFAULT_WEIGHTS",
    "DESIGN_MODELS",
    "WEIGHTS",
    "Controller",
    "DesignComparison",
    "GeneralizedPlant",
    "Margins",
    "SampledLoop",
    "WeightSweep",
    "closed_loop",
    "compare_designs",
    "generalized_plant",
    "h2",
    "lqg",
    "lqr",
    "road_intensity",
    "sampled_loop",
    "stability_margins",
    "weight_sweep",
]
