"""The absorber in time: input records, the exact sampled plant, the engines, the rig.

The pipeline of the wing, one module each::

    signals (Record, builders) -> plant (with its power forms) -> discretization
        -> engine (linear and nonlinear stepping) -> absorber (simulate) -> dyno

* :mod:`~emdamper.simulation.signals` —
  :class:`~emdamper.simulation.signals.Record` and the motions that drive
  the free end (sines, sweeps, noise, steps);
* :mod:`~emdamper.simulation.plant` — the absorber as a linear plant with
  every power term as a quadratic form (:mod:`~emdamper.simulation.forms`);
* :mod:`~emdamper.simulation.discretization` — the exact update and the
  exact energy of every step;
* :mod:`~emdamper.simulation.engine` — the compiled stepping, with force,
  power and friction :class:`~emdamper.simulation.engine.Limits`;
* :mod:`~emdamper.simulation.absorber` — :func:`~emdamper.simulation.absorber.simulate` and its
  :class:`~emdamper.simulation.absorber.Simulation` record;
* :mod:`~emdamper.simulation.dyno` — the damper-dynamometer test and the
  powers of sinusoidal motion.
"""

from emdamper.simulation.absorber import Simulation, simulate
from emdamper.simulation.discretization import HOLDS, Discrete, discretize
from emdamper.simulation.dyno import DynoResult, SinusoidalPower, dyno, sinusoidal_power
from emdamper.simulation.engine import Limits
from emdamper.simulation.forms import QuadraticForm
from emdamper.simulation.plant import INPUTS, MODES, Plant, build_plant
from emdamper.simulation.signals import (
    UNIFORM_TOLERANCE,
    Record,
    band_limited_noise,
    check_time,
    multisine,
    ramp,
    sine,
    step,
    sweep,
    times,
)

__all__ = [
    "HOLDS",
    "INPUTS",
    "MODES",
    "UNIFORM_TOLERANCE",
    "Discrete",
    "DynoResult",
    "Limits",
    "Plant",
    "QuadraticForm",
    "Record",
    "Simulation",
    "SinusoidalPower",
    "band_limited_noise",
    "build_plant",
    "check_time",
    "discretize",
    "dyno",
    "multisine",
    "ramp",
    "simulate",
    "sine",
    "sinusoidal_power",
    "step",
    "sweep",
    "times",
]
