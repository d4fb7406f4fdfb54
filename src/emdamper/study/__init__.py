"""Design studies: a declared design space, its trade-off fronts.

* :mod:`~emdamper.study.space` — the design variables of a study (grids and
  seeded samples over bounds, in physical units) and the designs they make;
* :mod:`~emdamper.study.pareto` — the exact non-dominated designs over any
  number of objectives.
"""

from emdamper.study.pareto import dominated, pareto_front
from emdamper.study.space import PLACES, DesignSpace, Variable, design_space

__all__ = ["PLACES", "DesignSpace", "Variable", "design_space", "dominated", "pareto_front"]
