"""The dynamic features that compare technologies (the paper's table of features).

Every feature is found at an exact stationary point: on ``s = j omega`` the
squared magnitudes, real parts and phase conditions of the model's rational
functions are polynomials of degree <= 3 in ``u = omega**2``
(:mod:`emdamper.rational`), so peaks, crossings and band edges are polynomial
roots, computed in closed form and polished by Newton steps. No frequency
grid is involved. Every feature of a device comes from one pass over its
coefficients (``emdamper._kernels.device_features``: plain Python for a few
devices, compiled for many).

When a feature does not exist (``|H_a|`` decreasing from DC, so no interior
peak; no active band), the value is NaN and a boolean field says so: a grid
edge is never passed off as a peak.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper._kernels import FEATURE_COLUMNS, KERNELS
from emdamper.device import Device, as_parameters
from emdamper.display import Displayed, Table, summary
from emdamper.network import Closure, check_closure, check_gain, transfer_functions
from emdamper.parameters import Parameters, Value

__all__ = ["FEATURE_UNITS", "Features", "features"]

#: Whether a feature exists: one device's bool, or an array of them.
Flag = bool | NDArray[np.bool_]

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
    h_a, h_v, c_t = transfer_functions(params, gain, closure)
    # Im(H_v num * conj D)/omega is linear in u; the generic coefficients
    # n2 d1 - n1 d2 and n1 d0 - n0 d1 cancel catastrophically when
    # c_m^2 ~ m_eq k_m or m_eq k_m ~ c_eq^2 and would create spurious
    # stationary points. Expanded by hand, the 1/c_1 terms cancel exactly:
    #   Q(u) = m_eq (c_m^2 - m_eq k_m) u + k_m (m_eq k_m - c_eq^2)
    mk = np.multiply(params.m_eq, params.k_m)
    imaginary = (
        params.m_eq * (np.square(params.c_m) - mk),
        params.k_m * (mk - np.square(params.c_eq)),
    )
    shape = np.broadcast_shapes(params.shape, np.shape(gain), c_t.shape)
    rows = [
        np.ascontiguousarray(np.broadcast_to(c, (*shape, 3)).reshape(-1, 3))
        for c in (
            h_a.numerator,
            h_a.denominator,
            h_v.numerator,
            h_v.denominator,
            c_t.numerator,
            c_t.denominator,
        )
    ]
    rows += [np.ascontiguousarray(np.broadcast_to(q, shape).reshape(-1)) for q in imaginary]
    raw = np.empty((rows[0].shape[0], len(FEATURE_COLUMNS)))
    KERNELS.pick("device_features", raw.shape[0])(*rows, raw)
    result: dict[str, Any] = {n: raw[:, k].reshape(shape) for k, n in enumerate(FEATURE_COLUMNS)}
    result["has_active_band"] = result["has_active_band"] > 0.0
    result["has_force_resonance"] = np.isfinite(result["resonance_frequency_hz"])
    result["c_a"] = gain
    return Features(
        closure=closure,
        **{k: _squeeze(np.broadcast_to(v, shape)) for k, v in result.items()},
    )
