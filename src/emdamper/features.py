"""The dynamic features that compare technologies (the paper's table of features).

Every feature is found at an exact stationary point: on ``s = j omega`` the
squared magnitudes, real parts and phase conditions of the model's rational
functions are polynomials of degree <= 3 in ``u = omega**2``
(:mod:`emdamper.rational`), so peaks, crossings and band edges are polynomial
roots, computed in closed form (or from a 3x3 companion matrix) and polished
by Newton steps. No frequency grid is involved.

When a feature does not exist (``|H_a|`` decreasing from DC, so no interior
peak; no active band), the value is NaN and a boolean field says so: a grid
edge is never passed off as a peak.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper._kernels import KERNELS, KINDS
from emdamper.device import Device, as_parameters
from emdamper.display import Displayed, Table, summary
from emdamper.network import Closure, check_closure, check_gain, transfer_function
from emdamper.parameters import Parameters, Value
from emdamper.rational import (
    Rational,
    level_crossing,
    phase_stationary,
    quotient_stationary,
    real_roots,
)

__all__ = ["FEATURE_UNITS", "Features", "features"]

Array = NDArray[np.float64]
#: Whether a feature exists: one device's bool, or an array of them.
Flag = bool | NDArray[np.bool_]
TWO_PI = 2.0 * math.pi

#: Unit of every field of :class:`Features`, for tables and plots.
FEATURE_UNITS: dict[str, str] = {
    "resonance_frequency_hz": "Hz",
    "static_force_gain": "N/N",
    "resonant_force_gain": "N/N",
    "static_impedance_gain": "N s/m",
    "resonant_impedance_gain": "N s/m",
    "peak_phase_deg": "deg",
    "phase_at_force_resonance_deg": "deg",
    "has_force_resonance": "-",
    "impedance_resonance_frequency_hz": "Hz",
    "peak_phase_frequency_hz": "Hz",
    "bandwidth_hz": "Hz",
    "natural_frequency_hz": "Hz",
    "damping_ratio": "-",
    "high_frequency_impedance": "N s/m",
    "c_a": "N s/m",
    "active_band_start_hz": "Hz",
    "active_band_end_hz": "Hz",
    "active_band_min_real_part": "N s/m",
    "active_band_min_frequency_hz": "Hz",
    # Deprecated names of peak_phase_deg and peak_phase_frequency_hz, kept
    # for one release in the tables and files (their values are the same).
    "phase_at_resonance_deg": "deg",
    "phase_peak_frequency_hz": "Hz",
    "has_active_band": "-",
}


@dataclass(frozen=True, repr=False)
class Features(Displayed):
    """Dynamic features of one device or of an array of devices.

    The first six are the paper's (at ``c_a = 0``); the rest go beyond the
    paper. Each attribute is a float (one device) or an array (many).

    Attributes
    ----------
    resonance_frequency_hz : float or ndarray
        Frequency of the interior maximum of ``|H_a(j 2 pi f)|`` [Hz]; NaN when
        ``|H_a|`` has none (it then decreases monotonically from DC).
    static_force_gain : float or ndarray
        ``|H_a(0)| = 1 / (1 + c_eq/c_1)`` [N/N].
    resonant_force_gain : float or ndarray
        The interior maximum of ``|H_a|`` [N/N]; NaN when there is none.
    static_impedance_gain : float or ndarray
        ``|H_v(0)| = c_eq / (1 + c_eq/c_1)`` [N s/m].
    resonant_impedance_gain : float or ndarray
        The largest interior maximum of ``|H_v|`` [N s/m]; NaN when none.
    peak_phase_deg : float or ndarray
        The largest interior maximum of the phase of ``F/v = -H_v`` on the
        branch that is -180 deg at 0 Hz [deg]; NaN when the phase has no
        interior maximum. The paper's "phase lag at resonance": it is
        reached below the force resonance (at 1.3 Hz for the EHA, 16 Hz for
        the ROT), where the absorber is most nearly an inerter.
    phase_at_force_resonance_deg : float or ndarray
        The phase of ``F/v`` at ``resonance_frequency_hz``, on the same
        branch [deg]; NaN without a force resonance.
    has_force_resonance : bool or ndarray
        Whether ``|H_a|`` has an interior maximum.
    impedance_resonance_frequency_hz, peak_phase_frequency_hz : float or ndarray
        Where the maxima of ``|H_v|`` and of the phase are [Hz].
    bandwidth_hz : float or ndarray
        The -3 dB bandwidth of ``H_a``: the frequency above which ``|H_a|``
        stays below ``|H_a(0)|/sqrt(2)`` [Hz] (that crossing is unique).
    natural_frequency_hz, damping_ratio : float or ndarray
        Undamped natural frequency [Hz] and damping ratio [-] of the
        closed-loop poles for ``c_a`` and ``closure``.
    high_frequency_impedance : float or ndarray
        ``lim |H_v(j omega)|`` as ``omega -> inf``: ``c_m c_1 / (c_1 + c_m)``,
        ``c_m`` and ``c_1`` in series [N s/m] (0 when ``c_m = 0``).
    c_a : float or ndarray
        The damping-law gain the active-band fields are for [N s/m].
    closure : str
        The damping-law closure the active-band fields are for.
    active_band_start_hz, active_band_end_hz : float or ndarray
        The band where ``Re c_t(j omega) < 0`` (the law pushes energy into the
        suspension) [Hz]; ``Re c_t |D|^2`` is a quadratic in ``omega^2``, so
        there is at most one band. NaN when there is none; the end is ``inf``
        when the band is unbounded.
    active_band_min_real_part, active_band_min_frequency_hz : float or ndarray
        The most negative ``Re c_t`` in the band [N s/m] and where [Hz].
    has_active_band : bool or ndarray
        Whether the band exists.

    """

    resonance_frequency_hz: Value
    static_force_gain: Value
    resonant_force_gain: Value
    static_impedance_gain: Value
    resonant_impedance_gain: Value
    peak_phase_deg: Value
    phase_at_force_resonance_deg: Value
    has_force_resonance: Flag
    impedance_resonance_frequency_hz: Value
    peak_phase_frequency_hz: Value
    bandwidth_hz: Value
    natural_frequency_hz: Value
    damping_ratio: Value
    high_frequency_impedance: Value
    c_a: Value
    closure: str
    active_band_start_hz: Value
    active_band_end_hz: Value
    active_band_min_real_part: Value
    active_band_min_frequency_hz: Value
    has_active_band: Flag

    @property
    def phase_at_resonance_deg(self) -> Value:
        """Deprecated name of ``peak_phase_deg`` (the peak phase is not at the resonance)."""
        warnings.warn(
            "Features.phase_at_resonance_deg is deprecated and goes in the next release: "
            "it is peak_phase_deg (the phase at the force resonance is "
            "phase_at_force_resonance_deg)",
            DeprecationWarning,
            stacklevel=2,
        )
        return self.peak_phase_deg

    @property
    def phase_peak_frequency_hz(self) -> Value:
        """Deprecated name of ``peak_phase_frequency_hz``."""
        warnings.warn(
            "Features.phase_peak_frequency_hz is deprecated and goes in the next release: "
            "it is peak_phase_frequency_hz",
            DeprecationWarning,
            stacklevel=2,
        )
        return self.peak_phase_frequency_hz

    def _table(self) -> Table:
        law = f"c_a = {summary(self.c_a)} N s/m, {self.closure} closure"
        return Table(
            f"Features ({law})",
            [
                (f.name, getattr(self, f.name), FEATURE_UNITS[f.name])
                for f in fields(self)
                if f.name not in ("c_a", "closure")
            ],
        )

    def as_dict(self) -> dict[str, Any]:
        """The features by name, as plain Python values.

        Returns
        -------
        dict
            Field name -> value (the units of :data:`FEATURE_UNITS`); NumPy
            scalars become Python floats and bools, arrays stay arrays. For
            one release it also holds the deprecated ``phase_at_resonance_deg``
            and ``phase_peak_frequency_hz`` (equal to ``peak_phase_deg`` and
            ``peak_phase_frequency_hz``), so that files keep their keys.

        """
        values = {f.name: _plain(getattr(self, f.name)) for f in fields(self)}
        values["phase_at_resonance_deg"] = values["peak_phase_deg"]
        values["phase_peak_frequency_hz"] = values["peak_phase_frequency_hz"]
        return values


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray) and value.ndim == 0:
        return value.item()
    if isinstance(value, np.generic):
        return value.item()
    return value


def _hz(u: Array) -> Array:
    return np.sqrt(u) / TWO_PI


def _best_maximum(derivative: Array, kind: str, tf: Rational) -> tuple[Array, Array]:
    """Per device, the largest interior maximum of a function of ``u = omega^2``.

    ``derivative`` (a quadratic or cubic in ``u``) has the sign of the
    function's derivative; the function (``kind``: magnitude, phase [deg] or
    minus the real part of ``tf`` at ``s = j omega``) is evaluated at its
    positive roots where it falls from + to -. Returns ``(u, value)``, NaN
    where no such root exists.
    """
    shape = np.broadcast_shapes(derivative.shape[:-1], tf.shape)
    padded = np.zeros((*shape, 4))
    padded[..., 4 - derivative.shape[-1] :] = derivative

    def rows(c: Array) -> Array:
        return np.ascontiguousarray(
            np.broadcast_to(c, (*shape, c.shape[-1])).reshape(-1, c.shape[-1])
        )

    u = np.empty(padded[..., 0].size)
    value = np.empty_like(u)
    kernel = KERNELS.pick("best_maximum", u.size)
    kernel(rows(padded), KINDS[kind], rows(tf.numerator), rows(tf.denominator), u, value)
    return u.reshape(shape), value.reshape(shape)


def _phase_at(tf: Rational, u: Array) -> Array:
    """The principal phase [deg] of ``tf`` at ``s = j sqrt(u)`` per device; NaN where ``u`` is."""
    omega = np.sqrt(np.where(np.isfinite(u), u, 0.0))
    # An undamped resonance is a pole on the axis: no phase there (NaN).
    with np.errstate(divide="ignore", invalid="ignore"):
        value = tf(1j * omega)
    defined = np.isfinite(u) & np.isfinite(value)
    return np.where(defined, np.degrees(np.angle(np.where(defined, value, 1.0))), np.nan)


def _squeeze(value: Any) -> Any:
    array = np.asarray(value)
    return array.item() if array.ndim == 0 else array


def features(
    params: Parameters | Device, c_a: ArrayLike = 0.0, closure: Closure = "free-end"
) -> Features:
    """Compute every dynamic feature of one device or an array of devices.

    Parameters
    ----------
    params : Parameters or Device
        The device(s); array fields give array features of the same shape.
    c_a : float or array_like
        Damping-law gain [N s/m] for the natural frequency, damping ratio and
        active band (the six paper features are at ``c_a = 0`` by
        definition).
    closure : {"free-end", "machine"}
        The damping law's closure (:mod:`emdamper.network`).

    Returns
    -------
    Features

    Examples
    --------
    >>> from emdamper.presets import ROT
    >>> f = features(ROT.parameters)
    >>> round(f.resonance_frequency_hz, 3), round(f.static_force_gain, 12)
    (29.468, 1.0)

    """
    params = as_parameters(params)
    closure = check_closure(closure)
    gain = check_gain(c_a)
    h_a = transfer_function(params, "H_a")
    h_v = transfer_function(params, "H_v")
    c_t = transfer_function(params, "c_t", gain, closure)

    # |H_a|: peak where d|H_a|^2/du changes sign + to -.
    num_a, den_a = h_a.squared_magnitude()
    u_a, peak_a = _best_maximum(quotient_stationary(num_a, den_a), "magnitude", h_a)
    static_force = np.abs(h_a.numerator[..., 2] / h_a.denominator[..., 2])

    num_v, den_v = h_v.squared_magnitude()
    u_v, peak_v = _best_maximum(quotient_stationary(num_v, den_v), "magnitude", h_v)
    static_impedance = np.abs(h_v.numerator[..., 2] / h_v.denominator[..., 2])

    # Im(H_v num * conj D)/omega is linear in u; the generic coefficients
    # n2 d1 - n1 d2 and n1 d0 - n0 d1 cancel catastrophically when
    # c_m^2 ~ m_eq k_m or m_eq k_m ~ c_eq^2 and would create spurious
    # stationary points. Expanded by hand, the 1/c_1 terms cancel exactly:
    #   Q(u) = m_eq (c_m^2 - m_eq k_m) u + k_m (m_eq k_m - c_eq^2)
    mk = np.multiply(params.m_eq, params.k_m)
    imaginary = np.stack(
        np.broadcast_arrays(
            np.zeros_like(mk),
            params.m_eq * (np.square(params.c_m) - mk),
            params.k_m * (mk - np.square(params.c_eq)),
        ),
        axis=-1,
    )
    # The phase of F/v = -H_v on its -180 deg branch is arg(H_v) - 180, and
    # arg(H_v) is the principal angle because Re H_v >= 0 (passivity).
    u_p, phase_peak = _best_maximum(phase_stationary(h_v.real_part(), imaginary), "phase_deg", h_v)
    phase_peak = phase_peak - 180.0
    phase_at_resonance = _phase_at(h_v, u_a) - 180.0

    # -3 dB: |H_a|^2 = |H_a(0)|^2 / 2, i.e. N(u) D(0) - N(0) D(u) / 2 = 0.
    crossing = level_crossing(num_a * den_a[..., 2:3], den_a, 0.5 * num_a[..., 2])
    crossing_roots = real_roots(crossing)
    bandwidth_u = np.nanmax(np.where(crossing_roots > 0, crossing_roots, np.nan), axis=-1)

    d2, d1, d0 = (c_t.denominator[..., i] for i in range(3))
    omega_n = np.sqrt(d0 / d2)
    zeta = d1 / (2.0 * np.sqrt(d2 * d0))

    n2, d2_v = h_v.numerator[..., 0], h_v.denominator[..., 0]
    high_frequency = np.abs(n2 / d2_v)

    band = _active_band(c_t)
    shape = params.shape
    result = {
        "resonance_frequency_hz": _hz(u_a),
        "static_force_gain": static_force,
        "resonant_force_gain": peak_a,
        "static_impedance_gain": static_impedance,
        "resonant_impedance_gain": peak_v,
        "peak_phase_deg": phase_peak,
        "phase_at_force_resonance_deg": phase_at_resonance,
        "has_force_resonance": np.isfinite(u_a),
        "impedance_resonance_frequency_hz": _hz(u_v),
        "peak_phase_frequency_hz": _hz(u_p),
        "bandwidth_hz": _hz(bandwidth_u),
        "natural_frequency_hz": omega_n / TWO_PI,
        "damping_ratio": zeta,
        "high_frequency_impedance": high_frequency,
        "c_a": gain,
        **band,
    }
    shape = np.broadcast_shapes(shape, np.shape(gain))
    return Features(
        closure=closure,
        **{k: _squeeze(np.broadcast_to(v, shape)) for k, v in result.items()},
    )


def _active_band(c_t: Rational) -> dict[str, Array]:
    """The interval of ``omega`` where ``Re c_t(j omega) < 0`` and its minimum."""
    real = c_t.real_part()  # Re(N conj D) = P(u), same sign as Re c_t
    roots = real_roots(real)
    roots = np.sort(np.where(roots > 0, roots, np.nan), axis=-1)
    p2, p1 = real[..., 0], real[..., 1]
    low, high = roots[..., 0], roots[..., 1]
    two_roots = np.isfinite(high)
    # P(u) has leading coefficient n2 d2 >= 0. Two positive roots: negative
    # between them. One positive root with P(0) > 0 and a falling line
    # (n2 = 0): negative beyond it, the band is unbounded.
    unbounded = ~two_roots & np.isfinite(low) & (p2 == 0) & (p1 < 0)
    start = np.where(two_roots | unbounded, low, np.nan)
    end = np.where(two_roots, high, np.where(unbounded, np.inf, np.nan))
    exists = np.isfinite(start)
    _, den = c_t.squared_magnitude()
    stationary = quotient_stationary(real, den)

    # The minimum of Re c_t is the maximum of -Re c_t: the same search.
    u_min, negative_min = _best_maximum(-stationary, "negative_real_part", c_t)
    inside = exists & np.isfinite(u_min) & (negative_min > 0)
    return {
        "active_band_start_hz": _hz(start),
        "active_band_end_hz": np.where(np.isinf(end), np.inf, _hz(end)),
        "active_band_min_real_part": np.where(inside, -negative_min, np.nan),
        "active_band_min_frequency_hz": np.where(inside, _hz(u_min), np.nan),
        "has_active_band": exists,
    }
