"""A study's design variables and the designs they span.

Each variable is named by its place in the study (``vehicle.c_s``,
``device.m_eq``, ``law.c_a``, ``road.speed``) and given as one of

* ``values = [...]`` — the values themselves;
* ``linspace = [start, stop, count]`` — evenly spaced, ends included;
* ``logspace = [start, stop, count]`` — evenly spaced exponents of 10, as
  NumPy's ``logspace`` (``[2, 4, 21]`` is 1e2 to 1e4);
* ``bounds = [low, high]`` or ``log_bounds = [low, high]`` — for a
  sampled study: a seeded Latin hypercube or scrambled Sobol sample over
  the box, uniform in the value or in its logarithm.

Values and bounds are SI numbers or strings with a unit (``"2 kN s/m"``);
``linspace`` and ``logspace`` take SI numbers (a logspace's are exponents).
A grid study's designs are the outer product of its variables, one axis per
variable in the order given; a sampled study's are ``count`` points, one
axis ``design``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from emdamper.errors import InputError
from emdamper.io.units import Unit, to_si
from emdamper.parameters import FIELDS

__all__ = ["PLACES", "DesignSpace", "Variable", "design_space"]

Array = NDArray[np.float64]

#: The places a variable may take, with their units: the quarter car's
#: fields, the absorber's five parameters, the law's gain and blend, the
#: road's speed.
PLACES: dict[str, str] = {
    "vehicle.m_s": "kg",
    "vehicle.m_u": "kg",
    "vehicle.k_s": "N/m",
    "vehicle.k_t": "N/m",
    "vehicle.c_s": "N s/m",
    "vehicle.c_tyre": "N s/m",
    **{f"device.{name}": unit for name, (unit, *_) in FIELDS.items()},
    "law.c_a": "N s/m",
    "law.alpha": "-",
    "road.speed": "m/s",
}
_KINDS = ("values", "linspace", "logspace", "bounds", "log_bounds")
#: The samplers of a sampled study.
METHODS = ("lhs", "sobol")


@dataclass(frozen=True)
class Variable:
    """One design variable.

    Attributes
    ----------
    name : str
        Its place (a key of :data:`PLACES`).
    unit : str
        Its SI unit.
    values : numpy.ndarray or None
        A grid variable's values [its unit].
    bounds : tuple of float or None
        A sampled variable's ``(low, high)`` [its unit].
    log : bool
        Whether a sampled variable is uniform in its logarithm.

    """

    name: str
    unit: str
    values: Array | None = None
    bounds: tuple[float, float] | None = None
    log: bool = False


@dataclass(frozen=True)
class DesignSpace:
    """The designs of a study.

    Attributes
    ----------
    variables : tuple of Variable
        In the study's order.
    kind : {"grid", "sample"}
        An outer product of the variables' values, or a sample over bounds.
    samples : numpy.ndarray or None
        A sampled study's points, ``(count, len(variables))`` [each
        variable's unit].
    method : str
        The sampler (``lhs``, ``sobol``) of a sampled study.
    seed : int
        Its seed.

    """

    variables: tuple[Variable, ...]
    kind: str
    samples: Array | None = None
    method: str = ""
    seed: int = 0

    @property
    def shape(self) -> tuple[int, ...]:
        """The designs' shape: one axis per variable (a grid) or one axis ``design``."""
        if self.kind == "sample":
            assert self.samples is not None
            return (self.samples.shape[0],)
        return tuple(len(v.values) for v in self.variables)  # type: ignore[arg-type]

    @property
    def size(self) -> int:
        """The number of designs."""
        return math.prod(self.shape)

    def designs(self) -> dict[str, Array]:
        """Each variable's value at every design, shaped as :attr:`shape`.

        Returns
        -------
        dict of str to numpy.ndarray
            Place -> values [its unit].

        """
        if self.kind == "sample":
            assert self.samples is not None
            return {v.name: self.samples[:, i] for i, v in enumerate(self.variables)}
        grids = np.meshgrid(*(np.asarray(v.values) for v in self.variables), indexing="ij")
        return {v.name: np.asarray(grid) for v, grid in zip(self.variables, grids, strict=True)}


def _number(where: str, value: Any, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise InputError(f"{where} = {value!r} is not allowed: give a number or a quantity")
    return to_si(where, value, Unit(unit, unit.replace(" ", "*").replace("-", "dimensionless")))


def _count(where: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise InputError(f"{where} = {value!r} is not allowed: the count must be an integer >= 1")
    return value


def _variable(name: str, spec: Any) -> Variable:
    """One variable from its table (module docstring)."""
    where = f"variables.{name}"
    if name not in PLACES:
        raise InputError(f"{where}: unknown place {name!r}; a variable may be {', '.join(PLACES)}")
    if not isinstance(spec, Mapping) or len(spec) != 1 or next(iter(spec)) not in _KINDS:
        raise InputError(
            f"{where} = {spec!r} is not allowed: give one of {', '.join(_KINDS)}, say "
            "{ linspace = [0.0, 3000.0, 31] }"
        )
    kind, given = next(iter(spec.items()))
    unit = PLACES[name]
    size = {"linspace": 3, "logspace": 3, "bounds": 2, "log_bounds": 2}.get(kind)
    if not isinstance(given, list) or (size is not None and len(given) != size) or not given:
        expected = f"{size} entries" if size else "a list of values"
        raise InputError(f"{where}.{kind} = {given!r} is not allowed: it takes {expected}")
    if kind == "values":
        values = np.array([_number(f"{where}.values", v, unit) for v in given])
        return Variable(name, unit, values=values)
    if kind in ("linspace", "logspace"):
        start, stop = (
            _number(f"{where}.{kind}", v, "-" if kind == "logspace" else unit) for v in given[:2]
        )
        count = _count(f"{where}.{kind}[2]", given[2])
        values = (np.linspace if kind == "linspace" else np.logspace)(start, stop, count)
        return Variable(name, unit, values=np.asarray(values, dtype=float))
    low, high = (_number(f"{where}.{kind}", v, unit) for v in given)
    if not (math.isfinite(low) and math.isfinite(high) and low < high):
        raise InputError(f"{where}.{kind} = {given!r} is not allowed: it needs low < high, finite")
    if kind == "log_bounds" and low <= 0:
        raise InputError(
            f"{where}.log_bounds = {given!r} is not allowed: a log range needs low > 0"
        )
    return Variable(name, unit, bounds=(low, high), log=kind == "log_bounds")


def design_space(
    variables: Mapping[str, Any], sample: Mapping[str, Any] | None = None
) -> DesignSpace:
    """The design space of a study's ``[variables]`` (and ``[sample]``) tables.

    Parameters
    ----------
    variables : mapping
        Place -> ``{ values | linspace | logspace | bounds | log_bounds = ... }``
        (module docstring).
    sample : mapping, optional
        ``method`` (``lhs`` or ``sobol``), ``count`` and ``seed``: for
        variables given by bounds; every variable is then sampled.

    Returns
    -------
    DesignSpace
        The grid or the sample.

    Raises
    ------
    InputError
        For an unknown place or kind, a malformed range, grid variables and
        sampled ones mixed, bounds without a ``[sample]`` table or the
        reverse; each message names the key.

    """
    if not variables:
        raise InputError("variables: a study needs at least one variable")
    parsed = tuple(_variable(name, spec) for name, spec in variables.items())
    bounded = [v.bounds is not None for v in parsed]
    if any(bounded) and not all(bounded):
        raise InputError(
            "variables: give every variable values (a grid) or every one bounds (a sample), "
            "not both kinds in one study"
        )
    if not any(bounded):
        if sample:
            raise InputError("sample: a [sample] table is for variables given by bounds")
        return DesignSpace(parsed, "grid")
    if not sample:
        raise InputError(
            "sample: variables given by bounds need a [sample] table: method, count, seed"
        )
    return _sampled(parsed, sample)


def _sampled(variables: tuple[Variable, ...], sample: Mapping[str, Any]) -> DesignSpace:
    """A seeded Latin hypercube or Sobol sample over the variables' boxes."""
    from scipy.stats import qmc  # (SciPy loads when a study is sampled)

    unknown = sorted(set(sample) - {"method", "count", "seed"})
    if unknown:
        raise InputError(f"sample: unknown key {unknown[0]}; allowed keys are method, count, seed")
    method = sample.get("method", "lhs")
    if method not in METHODS:
        raise InputError(f"sample.method = {method!r} is not allowed: {', '.join(METHODS)}")
    count = _count("sample.count", sample.get("count"))
    seed = sample.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError(f"sample.seed = {seed!r} is not allowed: an integer >= 0")
    d = len(variables)
    if method == "lhs":
        unit_cube = qmc.LatinHypercube(d=d, seed=seed).random(count)
    else:
        if count & (count - 1):
            raise InputError(
                f"sample.count = {count} is not allowed for sobol: a power of 2 keeps the "
                "sample balanced (say 1024)"
            )
        unit_cube = qmc.Sobol(d=d, scramble=True, seed=seed).random(count)
    points = np.empty((count, d))
    for i, v in enumerate(variables):
        low, high = v.bounds  # type: ignore[misc]
        if v.log:
            points[:, i] = np.exp(np.log(low) + unit_cube[:, i] * (np.log(high) - np.log(low)))
        else:
            points[:, i] = low + unit_cube[:, i] * (high - low)
    return DesignSpace(variables, "sample", samples=points, method=method, seed=seed)
