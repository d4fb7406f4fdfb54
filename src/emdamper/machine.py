"""The electric machine: constants, reflection to the linear domain, shunt damping.

The electric machine behind the ideal force source. The machine turns at ``omega_m`` with
the equivalent mass moving at ``v_eq = tau_m omega_m``; ``tau_m`` [m/rad]
reflects its constants to the linear domain::

    F_a = (k_t / tau_m) i        (force constant [N/A])
    e   = (k_e / tau_m) v_eq     (EMF constant [V s/m])

Two ways to run it (:mod:`emdamper.simulation.plant`):

* **current-controlled** — a drive makes ``i`` follow a reference through a
  first-order loop of bandwidth ``bandwidth_hz`` (default 1 kHz), limited to
  ``current_limit``; the ideal force source of the model is its limit of
  infinite bandwidth;
* **passive shunt** — the terminals are closed on ``R_ext``:
  ``L i' = e - (R + R_ext) i`` and ``F_a = -(k_t/tau_m) i``, a damping that
  acts on the machine's own speed, ::

      c_sh(s) = k_t k_e / (tau_m^2 (R + R_ext + s L))   [N s/m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper.device import Device, as_parameters
from emdamper.parameters import Parameters, validate_value

__all__ = ["Machine", "shunt_damping", "shunted_impedance"]


def _check(name: str, value: float, unit: str, allowed: str, inclusive: bool, inf: bool) -> float:
    return float(validate_value(name, value, unit, allowed, 0.0, inclusive, inf))


@dataclass(frozen=True, kw_only=True)
class Machine:
    """An electric machine and its reflection to the free end.

    Parameters
    ----------
    k_t : float
        Torque constant [N m/A], > 0.
    k_e : float
        Back-EMF constant [V s/rad], > 0 (equal to ``k_t`` in SI for a
        lossless conversion).
    R : float
        Winding resistance [ohm], >= 0.
    L : float
        Winding inductance [H], > 0.
    tau_m : float
        Speed of the equivalent mass per machine angular speed [m/rad], > 0.
    current_limit : float
        Largest current magnitude [A], > 0; ``inf`` for none.
    bandwidth_hz : float
        Bandwidth of the current loop [Hz], > 0.

    """

    k_t: float
    k_e: float
    R: float
    L: float
    tau_m: float
    current_limit: float = math.inf
    bandwidth_hz: float = 1000.0

    def __post_init__(self) -> None:
        checks = {
            "k_t": ("N m/A", "finite and > 0", False, False),
            "k_e": ("V s/rad", "finite and > 0", False, False),
            "R": ("ohm", "finite and >= 0", True, False),
            "L": ("H", "finite and > 0", False, False),
            "tau_m": ("m/rad", "finite and > 0", False, False),
            "current_limit": ("A", "> 0, or inf for no limit", False, True),
            "bandwidth_hz": ("Hz", "finite and > 0", False, False),
        }
        for name, (unit, allowed, inclusive, inf) in checks.items():
            object.__setattr__(
                self, name, _check(name, getattr(self, name), unit, allowed, inclusive, inf)
            )

    @property
    def force_constant(self) -> float:
        """``k_t / tau_m`` [N/A]: machine force on the equivalent mass per ampere."""
        return self.k_t / self.tau_m

    @property
    def emf_constant(self) -> float:
        """``k_e / tau_m`` [V s/m]: back-EMF per equivalent-mass speed."""
        return self.k_e / self.tau_m

    @property
    def force_limit(self) -> float:
        """Force at the current limit [N] (``inf`` without one)."""
        return self.force_constant * self.current_limit

    @property
    def short_circuit_damping(self) -> float:
        """``k_t k_e / (tau_m^2 R)`` [N s/m]: the DC damping with the terminals shorted.

        The open-circuit damping is zero: no current flows.
        """
        return self.force_constant * self.emf_constant / self.R if self.R > 0 else math.inf

    @property
    def loop_rate(self) -> float:
        """``2 pi bandwidth_hz`` [1/s]: inverse time constant of the current loop."""
        return 2.0 * math.pi * self.bandwidth_hz


def shunt_damping(machine: Machine, R_ext: float, s: ArrayLike) -> NDArray[np.complex128]:
    """The shunt's damping of the machine's speed.

    ``c_sh(s) = k_t k_e / (tau_m^2 (R + R_ext + s L))``.

    Parameters
    ----------
    machine : Machine
        The machine.
    R_ext : float
        External resistance [ohm], >= 0 (``inf`` is the open circuit).
    s : array_like
        Complex frequencies [rad/s].

    Returns
    -------
    numpy.ndarray of complex
        ``c_sh(s)`` [N s/m], reflected to the equivalent mass; zero for an
        open circuit.

    Examples
    --------
    >>> from emdamper.machine import Machine
    >>> machine = Machine(k_t=0.5, k_e=0.5, R=0.8, L=2e-3, tau_m=0.01)
    >>> complex(shunt_damping(machine, 1.2, 0.0))
    (1250+0j)

    """
    R_ext = _check("R_ext", R_ext, "ohm", ">= 0 (inf for an open circuit)", True, True)
    s = np.asarray(s, dtype=np.complex128)
    if math.isinf(R_ext):
        return np.zeros_like(s)
    constant = machine.force_constant * machine.emf_constant
    return np.asarray(constant / (machine.R + R_ext + s * machine.L), dtype=np.complex128)


def shunted_impedance(
    params: Parameters | Device, machine: Machine, R_ext: float, s: ArrayLike
) -> NDArray[np.complex128]:
    """``c_t(s) = -F/v`` of the device with its machine shunted by ``R_ext``.

    The shunt damping adds to ``c_eq`` in the mass branch, which is in series
    with ``c_1`` and the compliance (``H_v`` as a series impedance)::

        1/c_t = 1/(s m_eq + c_eq + c_sh(s)) + 1/c_1 + s/(k_m + s c_m)

    Parameters
    ----------
    params : Parameters or Device
        The device(s).
    machine : Machine
        Its machine.
    R_ext : float
        External resistance [ohm], >= 0 (``inf`` is the open circuit).
    s : array_like
        Complex frequencies [rad/s].

    Returns
    -------
    numpy.ndarray of complex
        ``c_t(s)`` [N s/m].

    Examples
    --------
    >>> from emdamper.machine import Machine
    >>> from emdamper.presets import ROT
    >>> machine = Machine(k_t=0.5, k_e=0.5, R=0.8, L=2e-3, tau_m=0.01)
    >>> round(abs(complex(shunted_impedance(ROT, machine, 1.2, 0.0))), 3)
    1500.0

    """
    params = as_parameters(params)
    s = np.asarray(s, dtype=np.complex128)
    mass_branch = s * params.m_eq + params.c_eq + shunt_damping(machine, R_ext, s)
    admittance = 1.0 / mass_branch + params.inverse_c_1 + s / (params.k_m + s * params.c_m)
    return np.asarray(1.0 / admittance, dtype=np.complex128)
