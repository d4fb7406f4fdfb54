"""The five lumped parameters of the generalized absorber model.

The network of the generalized model (the paper *A Generalized Model to
Describe Electromagnetic Shock Absorbers*): an equivalent mass ``m_eq`` and
damping ``c_eq`` to the reference, a leakage damping ``c_1`` (infinite for a
mechanical transmission), and the transmission compliance ``k_m`` with its
viscous loss ``c_m``.

A :class:`Parameters` holds either one device (Python floats) or a family of
devices (NumPy arrays that broadcast against each other and, in the analyses,
against a frequency array). Operating choices such as the control gain
``c_a`` are arguments of the analyses, never fields of the device.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass
from typing import Any, ClassVar, TypeAlias

import numpy as np
from numpy.typing import NDArray

from emdamper.display import Table
from emdamper.errors import InputError

__all__ = [
    "FIELDS",
    "LARGEST",
    "SMALLEST",
    "Family",
    "Parameters",
    "Value",
    "validate_non_negative",
    "validate_positive",
    "validate_value",
]

#: A parameter value: one device (float) or many (array of floats).
Value: TypeAlias = float | NDArray[np.float64]

#: Field name -> (unit, allowed range as text, lower bound, bound inclusive,
#: infinity allowed). The single table every validation message comes from.
FIELDS: dict[str, tuple[str, str, float, bool, bool]] = {
    "m_eq": ("kg", "finite and > 0", 0.0, False, False),
    "c_eq": ("N s/m", "finite and >= 0", 0.0, True, False),
    "c_1": (
        "N s/m",
        "> 0, or inf for a rigid (leak-free) transmission",
        0.0,
        False,
        True,
    ),
    "c_m": ("N s/m", "finite and >= 0", 0.0, True, False),
    "k_m": ("N/m", "finite and > 0", 0.0, False, False),
}

#: The range of a lumped parameter's size (besides 0 and inf where they are
#: allowed) that the numerics honour: the responses and features multiply
#: up to four of them, and near 1e100 those products overflow (a gain of
#: 1e200 then reported no active band). Every combination of values within
#: 1e-15 to 1e15 gives finite, warning-free features; the wider range kept
#: here leaves room for limit studies (a stiffness of 1e23 N/m as a rigid
#: transmission), where a few combinations at its corners may warn.
SMALLEST, LARGEST = 1e-30, 1e30

#: From this many values an array is copied and checked by one compiled pass
#: (below it NumPy's copy and two reductions cost less than numba's call).
COMPILED_CHECK = 65536

# Types that numbers.Real or NumPy would take as numbers but a value is not.
_NOT_REAL = bool | np.bool_ | str | bytes | complex | np.complexfloating


def validate_value(
    name: str,
    value: Any,
    unit: str,
    allowed: str,
    lower: float = 0.0,
    inclusive: bool = True,
    allow_inf: bool = False,
) -> Value:
    """Check one physical value (scalar or array) and return it as float(s).

    Parameters
    ----------
    name : str
        Name used in the error message.
    value : float or array_like
        The value [in ``unit``]. Booleans, strings, complex numbers, NaN and
        objects that are not real numbers are refused.
    unit : str
        SI unit, for the message only.
    allowed : str
        Human description of the allowed range, for the message.
    lower : float
        Lower bound [in ``unit``].
    inclusive : bool
        Whether ``lower`` itself is allowed.
    allow_inf : bool
        Whether ``+inf`` is allowed.

    Returns
    -------
    float or numpy.ndarray
        A Python float for a scalar, a read-only float64 array otherwise.

    Raises
    ------
    InputError
        With the name, the offending value, the unit and the allowed range.

    Examples
    --------
    >>> validate_value('c_1', float('inf'), 'N s/m', '> 0, or inf', 0.0, False, True)
    inf
    >>> validate_value('m_eq', [1.0, -2.0], 'kg', 'finite and > 0', 0.0, False)
    Traceback (most recent call last):
        ...
    emdamper.errors.InputError: m_eq = -2.0 kg is not allowed: m_eq must be finite and > 0

    """

    def fail(bad: Any) -> InputError:
        return InputError(f"{name} = {bad!r} {unit} is not allowed: {name} must be {allowed}")

    # A plain float skips the type tests below (a few microseconds on every
    # scalar argument of a small call).
    if type(value) is float or (
        not isinstance(value, _NOT_REAL) and isinstance(value, numbers.Real)
    ):
        scalar = float(value)  # messages show plain numbers, not np.float64(...)
        if math.isnan(scalar) or (math.isinf(scalar) and not (allow_inf and scalar > 0)):
            raise fail(scalar)
        if scalar < lower or (scalar == lower and not inclusive):
            raise fail(scalar)
        return scalar
    if isinstance(value, _NOT_REAL):
        raise fail(value)
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):
        raise fail(value) from None
    if array.dtype.kind not in "iuf" or array.dtype == np.bool_:
        raise fail(value)
    if array.dtype == np.float64 and array.flags.c_contiguous and array.size > COMPILED_CHECK:
        # A long grid: the private copy and the check in one compiled pass.
        from emdamper._kernels import KERNELS

        copy = np.empty_like(array)
        args = (array.reshape(-1), float(lower), inclusive, allow_inf, copy.reshape(-1))
        bad = KERNELS.pick("checked_copy", array.size)(*args)
        if bad >= 0:
            raise fail(array.flat[bad].item())
        copy.setflags(write=False)
        return copy
    array = np.array(array, dtype=np.float64)  # a private copy, made read-only below
    # Two reductions, no temporary (a grid may hold 1e7 values): the least
    # value is NaN when any is, and fails the bound; the largest shows +inf.
    if array.size and not (
        (array.min() >= lower if inclusive else array.min() > lower)
        and (allow_inf or array.max() < np.inf)
    ):
        ok = array >= lower if inclusive else array > lower
        if not allow_inf:
            ok &= array < np.inf
        raise fail(array[~ok].flat[0].item())
    if array.ndim == 0:
        return float(array)
    array.setflags(write=False)
    return array


def validate_positive(name: str, value: Any, unit: str) -> Value:
    """Check that ``value`` [``unit``] is finite and > 0 (see :func:`validate_value`).

    Parameters
    ----------
    name : str
        Name used in the error message.
    value : float or array_like
        The value [in ``unit``].
    unit : str
        SI unit, for the message only.

    Returns
    -------
    float or numpy.ndarray
        As :func:`validate_value` returns it.

    Examples
    --------
    >>> validate_positive('k_m', 2e5, 'N/m')
    200000.0
    >>> validate_positive('k_m', 0.0, 'N/m')
    Traceback (most recent call last):
        ...
    emdamper.errors.InputError: k_m = 0.0 N/m is not allowed: k_m must be finite and > 0

    """
    return validate_value(name, value, unit, "finite and > 0", 0.0, False)


def validate_non_negative(name: str, value: Any, unit: str) -> Value:
    """Check that ``value`` [``unit``] is finite and >= 0 (see :func:`validate_value`).

    Parameters
    ----------
    name : str
        Name used in the error message.
    value : float or array_like
        The value [in ``unit``].
    unit : str
        SI unit, for the message only.

    Returns
    -------
    float or numpy.ndarray
        As :func:`validate_value` returns it.

    Examples
    --------
    >>> validate_non_negative('c_eq', 250, 'N s/m')
    250.0

    """
    return validate_value(name, value, unit, "finite and >= 0", 0.0, True)


class Family:
    """A frozen dataclass whose physical fields may be arrays: one design, or a family of them.

    The rule every family follows (a device's :class:`Parameters`, a
    vehicle's :class:`~emdamper.vehicle.quarter_car.QuarterCar`): the fields
    named in ``FAMILY_FIELDS`` broadcast together, checked when the family is
    made; a family indexes like an array (``family[i]`` is design ``i``, the
    other fields shared); two families are equal when every field is.
    Subclasses call ``_check_family`` at the end of ``__post_init__``.
    """

    #: The physical fields, which may be arrays (the others are shared).
    FAMILY_FIELDS: ClassVar[tuple[str, ...]] = ()
    #: What a design is, for messages ("device", "vehicle").
    FAMILY_KIND: ClassVar[str] = "family"

    def _validate_fields(self, units: dict[str, str], positive: tuple[str, ...]) -> None:
        """Validate each physical field: those in ``positive`` > 0, the others >= 0 (finite)."""
        for name, unit in units.items():
            check = validate_positive if name in positive else validate_non_negative
            value = check(name, getattr(self, name), unit)
            object.__setattr__(self, name, value)

    def _check_family(self) -> None:
        try:
            self.shape  # noqa: B018 - the broadcast is the check
        except ValueError:
            shapes = ", ".join(f"{k} {np.shape(getattr(self, k))}" for k in self.FAMILY_FIELDS)
            raise InputError(
                f"the {self.FAMILY_KIND}'s fields do not broadcast together: {shapes}"
            ) from None

    @property
    def shape(self) -> tuple[int, ...]:
        """Broadcast shape of the physical fields; ``()`` for a single design."""
        return np.broadcast_shapes(*(np.shape(getattr(self, k)) for k in self.FAMILY_FIELDS))

    def __getitem__(self, index: Any) -> Any:
        """One design (or a sub-family) of a family, by NumPy index."""
        values = np.broadcast_arrays(*(np.asarray(getattr(self, k)) for k in self.FAMILY_FIELDS))
        picked = {k: v[index] for k, v in zip(self.FAMILY_FIELDS, values, strict=True)}
        return dataclasses.replace(self, **picked)  # type: ignore[type-var]

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return all(
            np.array_equal(getattr(self, f.name), getattr(other, f.name))
            if f.name in self.FAMILY_FIELDS
            else getattr(self, f.name) == getattr(other, f.name)
            for f in dataclasses.fields(self)  # type: ignore[arg-type]
        )

    __hash__ = None  # type: ignore[assignment]


@dataclass(frozen=True, kw_only=True, eq=False)
class Parameters(Family):
    """Lumped parameters of one absorber, or of a family of absorbers.

    Parameters
    ----------
    m_eq : float or array_like
        Equivalent mass: every rotating inertia reflected to linear motion
        [kg], > 0.
    c_eq : float or array_like
        Equivalent viscous damping of all internal friction [N s/m], >= 0.
    c_1 : float or array_like
        Leakage (hydraulic bypass) damping [N s/m], > 0; ``math.inf`` for a
        transmission without leakage, treated exactly (never as a large
        number).
    c_m : float or array_like
        Viscous loss parallel to the compliance [N s/m], >= 0.
    k_m : float or array_like
        Transmission compliance stiffness [N/m], > 0.

    Raises
    ------
    InputError
        If a value is of the wrong type or out of range; the message names
        the field, the value, its unit and the allowed range.

    Examples
    --------
    >>> p = Parameters(m_eq=5.6, c_eq=250.0, c_1=float("inf"), c_m=50.0, k_m=2e5)
    >>> p.is_rigid
    True
    >>> Parameters(m_eq=-1.0, c_eq=0.0, c_1=1e4, c_m=0.0, k_m=1e5)
    Traceback (most recent call last):
    ...
    emdamper.errors.InputError: m_eq = -1.0 kg is not allowed: m_eq must be finite and > 0

    """

    m_eq: Value
    c_eq: Value
    c_1: Value
    c_m: Value
    k_m: Value

    FAMILY_FIELDS: ClassVar[tuple[str, ...]] = tuple(FIELDS)
    FAMILY_KIND: ClassVar[str] = "device"

    def __post_init__(self) -> None:
        for name, (unit, allowed, lower, inclusive, allow_inf) in FIELDS.items():
            checked = validate_value(
                name, getattr(self, name), unit, allowed, lower, inclusive, allow_inf
            )
            size = np.abs(np.asarray(checked))
            outside = (size != 0) & np.isfinite(size) & ((size < SMALLEST) | (size > LARGEST))
            if np.any(outside):
                value = float(np.asarray(checked)[outside].flat[0])
                extremes = "0 or " if inclusive else ""
                extremes += "inf or " if allow_inf else ""
                raise InputError(
                    f"{name} = {value!r} {unit} is not allowed: {name} must be {extremes}"
                    f"between {SMALLEST:g} and {LARGEST:g} {unit} (beyond, the responses' "
                    "products overflow)"
                )
            object.__setattr__(self, name, checked)
        self._check_family()

    @classmethod
    def assume_valid(cls, **values: Value) -> Parameters:
        """Parameters built without any check, for values known to be in range.

        For an inner loop that makes many candidates from values it has
        already bounded (a fit's log-parameters within their bounds): the
        checks cost a hundred times more than building the object. Nothing
        is validated or converted: out-of-range values, or arrays that do not
        broadcast, give wrong numbers later, not an error now.

        Parameters
        ----------
        **values
            ``m_eq`` [kg], ``c_eq`` [N s/m], ``c_1`` [N s/m], ``c_m`` [N s/m]
            and ``k_m`` [N/m], as floats or float arrays.

        Returns
        -------
        params : Parameters
            The object, as if built by the checked constructor.

        """
        params = object.__new__(cls)
        for name in FIELDS:
            object.__setattr__(params, name, values[name])
        return params

    @property
    def inverse_c_1(self) -> Value:
        """``1/c_1`` [m/(N s)]: exactly 0 for a rigid transmission.

        Every formula of :mod:`emdamper.network` is written in this variable,
        so that the ``c_1 = inf`` limit is taken analytically in one place.
        """
        return np.divide(1.0, self.c_1) if isinstance(self.c_1, np.ndarray) else 1.0 / self.c_1

    @property
    def is_rigid(self) -> bool | NDArray[np.bool_]:
        """Whether ``c_1`` is infinite (no leakage), per device."""
        return np.isinf(self.c_1) if isinstance(self.c_1, np.ndarray) else math.isinf(self.c_1)

    def _repr_html_(self) -> str:
        """The parameters as an HTML table with units, for Jupyter.

        Returns
        -------
        str
            One row per field (its value, or an array's size and range).

        """
        kind = "one device" if self.shape == () else f"{math.prod(self.shape)} devices"
        rows = [(name, getattr(self, name), FIELDS[name][0]) for name in FIELDS]
        return Table(f"Parameters ({kind})", rows).html()

    def as_dict(self) -> dict[str, Value]:
        """The five fields by name.

        Returns
        -------
        dict of str to float or numpy.ndarray
            ``m_eq`` [kg], ``c_eq``, ``c_1``, ``c_m`` [N s/m], ``k_m`` [N/m].

        """
        return {name: getattr(self, name) for name in FIELDS}

    def __getitem__(self, index: Any) -> Parameters:
        """One device (or a sub-family) of a family, by NumPy index."""
        picked: Parameters = super().__getitem__(index)
        return picked
