"""Frequency responses as records: frequency [Hz], complex response, magnitude, phase.

Frequencies are stored in hertz and converted to ``omega = 2 pi f`` [rad/s]
only to evaluate the model.

The phase-branch rule, written once (:func:`phase_deg`): each quantity's
phase is reported on the branch that contains its zero-frequency value. For
``H_a``, ``H_v`` and ``c_t`` that value is 0 deg (their DC values are
positive) and the phase provably stays within (-180, 180) deg of it, so the
principal angle is the continuous phase, independent of any grid. For
``F/v = -H_v`` the branch is the one at -180 deg at 0 Hz (the paper's convention): the
phase is ``arg H_v - 180`` and lies in [-270, -90] deg because
``Re H_v >= 0``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, get_args

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper.device import Device, as_parameters
from emdamper.display import Displayed, Table
from emdamper.errors import InputError
from emdamper.network import Closure, Quantity, transfer_function
from emdamper.parameters import Parameters, validate_non_negative, validate_positive
from emdamper.rational import Rational

__all__ = [
    "MAX_POINTS",
    "PLOT_QUANTITIES",
    "UNITS",
    "FrequencyResponse",
    "PlotQuantity",
    "frequency_grid",
    "phase_deg",
    "response",
]

#: The three model quantities plus ``F/v = -H_v``, which the paper plots.
PlotQuantity = Literal["H_a", "H_v", "c_t", "F/v"]
#: The quantities :func:`response` evaluates (``F/v`` is ``-H_v``).
PLOT_QUANTITIES: tuple[str, ...] = get_args(PlotQuantity)

#: Unit of each quantity.
UNITS: dict[str, str] = {"H_a": "N/N", "H_v": "N s/m", "c_t": "N s/m", "F/v": "N s/m"}

#: The most frequencies a grid may have (a response of one device is then
#: 160 MB; a family multiplies it).
MAX_POINTS = 10_000_000

#: Phase [deg] at zero frequency, which fixes the branch of each quantity.
_DC_PHASE_DEG: dict[str, float] = {"H_a": 0.0, "H_v": 0.0, "c_t": 0.0, "F/v": -180.0}


def phase_deg(response: ArrayLike, dc_phase_deg: float = 0.0) -> NDArray[np.float64]:
    """Phase on the branch within 180 deg of ``dc_phase_deg``.

    Parameters
    ----------
    response : array_like of complex
        Values of a transfer function [any unit: the phase does not depend on it].
    dc_phase_deg : float
        Its phase at zero frequency [deg], which selects the branch.

    Returns
    -------
    numpy.ndarray
        The phase [deg], in ``(dc_phase_deg - 180, dc_phase_deg + 180]``.

    Examples
    --------
    A slightly positive imaginary part moves ``-1`` below -180 deg:

    >>> round(float(phase_deg(-1.0 + 0.1j, dc_phase_deg=-180.0)), 4)
    -185.7106

    """
    turn = np.exp(-1j * np.radians(dc_phase_deg))
    return np.asarray(np.degrees(np.angle(np.asarray(response) * turn)) + dc_phase_deg)


@dataclass(frozen=True, repr=False)
class FrequencyResponse(Displayed):
    """A frequency response of one device (or a family).

    Attributes
    ----------
    frequency_hz : numpy.ndarray
        Frequencies [Hz], shape ``(M,)``.
    response : numpy.ndarray
        Complex values, shape ``device_shape + (M,)`` [``unit``].
    quantity : str
        ``"H_a"``, ``"H_v"``, ``"c_t"`` or ``"F/v"``.
    unit : str
        Unit of ``response``.
    c_a : float
        Damping-law gain [N s/m] (``c_t`` only).
    closure : str
        Damping-law closure (``c_t`` only).

    """

    frequency_hz: NDArray[np.float64]
    response: NDArray[np.complex128]
    quantity: str
    unit: str
    c_a: float = 0.0
    closure: str = "free-end"

    @property
    def magnitude(self) -> NDArray[np.float64]:
        """``|response|`` [``unit``]."""
        return np.abs(self.response)

    @property
    def phase_deg(self) -> NDArray[np.float64]:
        """Phase [deg] on the quantity's branch (module docstring).

        A quantity whose zero-frequency phase is not known (a vehicle
        transmissibility) gets the phase unwrapped along the frequencies,
        starting from the principal angle at the lowest one.
        """
        if self.quantity not in _DC_PHASE_DEG:
            return np.asarray(np.degrees(np.unwrap(np.angle(self.response), axis=-1)))
        return phase_deg(self.response, _DC_PHASE_DEG[self.quantity])

    def _table(self) -> Table:
        law = ""
        if self.quantity == "c_t":
            law = f", c_a = {self.c_a:g} N s/m, {self.closure} closure"
        rows = [
            ("frequency_hz", self.frequency_hz, "Hz"),
            ("magnitude", self.magnitude, self.unit),
            ("phase_deg", self.phase_deg, "deg"),
        ]
        return Table(f"FrequencyResponse of {self.quantity}{law}", rows)

    def as_dict(self) -> dict[str, list[float] | str | float]:
        """The record as plain Python values.

        Returns
        -------
        dict
            ``quantity``, ``unit``, ``c_a`` [N s/m], ``closure``, and the lists
            ``frequency_hz`` [Hz], ``real``, ``imag``, ``magnitude`` [``unit``] and
            ``phase_deg`` [deg] (one device).

        """
        return {
            "quantity": self.quantity,
            "unit": self.unit,
            "c_a": self.c_a,
            "closure": self.closure,
            "frequency_hz": self.frequency_hz.tolist(),
            "real": self.response.real.tolist(),
            "imag": self.response.imag.tolist(),
            "magnitude": self.magnitude.tolist(),
            "phase_deg": self.phase_deg.tolist(),
        }


def frequency_grid(
    f_min: float = 0.1, f_max: float = 1000.0, points: int = 500
) -> NDArray[np.float64]:
    """Logarithmically spaced frequencies from ``f_min`` to ``f_max``.

    Parameters
    ----------
    f_min : float
        Lowest frequency [Hz], finite and > 0.
    f_max : float
        Highest frequency [Hz], above ``f_min``.
    points : int
        Number of frequencies, from 2 to :data:`MAX_POINTS`.

    Returns
    -------
    numpy.ndarray
        The frequencies [Hz], both ends included.

    Raises
    ------
    InputError
        Unless ``0 < f_min < f_max`` (finite) and ``points >= 2``.

    Examples
    --------
    >>> frequency_grid(1.0, 100.0, 3).tolist()
    [1.0, 10.0, 100.0]

    """
    f_min = float(validate_positive("f_min", f_min, "Hz"))
    f_max = float(validate_positive("f_max", f_max, "Hz"))
    if f_max <= f_min:
        raise InputError(
            f"f_max = {f_max!r} Hz is not allowed: f_max must exceed f_min = {f_min!r} Hz"
        )
    if isinstance(points, bool) or not isinstance(points, int | np.integer) or points < 2:
        raise InputError(f"points = {points!r} is not allowed: points must be an integer >= 2")
    if points > MAX_POINTS:
        raise InputError(
            f"points = {points!r} is not allowed: at most {MAX_POINTS:.0e} frequencies "
            "(16 bytes each per device and quantity)"
        )
    return np.logspace(np.log10(f_min), np.log10(f_max), int(points))


def response(
    params: Parameters | Device,
    quantity: PlotQuantity,
    frequency_hz: ArrayLike,
    c_a: float = 0.0,
    closure: Closure = "free-end",
    out: NDArray[np.complex128] | None = None,
) -> FrequencyResponse:
    """The frequency response of a device at the given frequencies.

    Parameters
    ----------
    params : Parameters or Device
        The device(s).
    quantity : {"H_a", "H_v", "c_t", "F/v"}
        What to evaluate; ``"F/v"`` is ``-H_v`` (force per free-end speed).
    frequency_hz : array_like
        Frequencies [Hz], each finite and >= 0.
    c_a : float
        Damping-law gain [N s/m] for ``c_t``.
    closure : {"free-end", "machine"}
        Damping-law closure for ``c_t``.
    out : numpy.ndarray of complex, optional
        Where to write the values [the quantity's unit]: a writeable C-contiguous complex128 array
        of shape ``params.shape + (M,)``, reused by a sweep in chunks (a
        fresh output's first touch is a large part of a big sweep's time).
        The result's ``response`` is then ``out`` itself.

    Returns
    -------
    FrequencyResponse
        The complex values [N/N for ``H_a``, N s/m otherwise], shape
        ``params.shape + (M,)``, with magnitude and phase.

    Examples
    --------
    >>> from emdamper.presets import EHA
    >>> r = response(EHA.parameters, "F/v", [0.0])
    >>> round(float(r.magnitude[0]), 9), float(r.phase_deg[0])
    (944.444444444, -180.0)

    """
    params = as_parameters(params)
    if quantity not in PLOT_QUANTITIES:
        raise InputError(
            f"quantity = {quantity!r} is not allowed: quantity must be one of "
            f"{', '.join(PLOT_QUANTITIES)}"
        )
    f = np.atleast_1d(validate_non_negative("frequency_hz", frequency_hz, "Hz"))
    model_quantity: Quantity = "H_v" if quantity == "F/v" else quantity
    tf = transfer_function(params, model_quantity, c_a, closure)
    if quantity == "F/v":  # -H_v: the sign in the numerator, not a pass over the values
        tf = Rational(-tf.numerator, tf.denominator)
    values = tf.on_imaginary_axis(f, scale=2.0 * np.pi, out=out)
    return FrequencyResponse(
        frequency_hz=f,
        response=values,
        quantity=quantity,
        unit=UNITS[quantity],
        c_a=float(c_a),
        closure=closure,
    )
