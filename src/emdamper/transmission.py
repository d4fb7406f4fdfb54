"""Rotary-to-linear reduction: from shaft inertias and friction to ``m_eq``, ``c_eq``.

The transmission ratio is ::

    tau = v / omega_out   [m/rad]

with ``v`` the suspension's relative speed and ``omega_out`` the output
shaft's angular speed. Then ``m_eq = J_out / tau**2`` and
``c_eq = Gamma_out / tau**2``, plus any mass and damping that move linearly
with the free end (the EHA's piston).

Other tools state the ratio the other way round: Modelica's
``IdealGearR2T.ratio`` is ``omega/v`` [rad/m], and Simscape's leadscrew takes
the lead [m/rev], i.e. ``2 pi tau``. The converters below say which is which.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from emdamper.errors import InputError
from emdamper.parameters import Parameters, validate_non_negative, validate_positive

__all__ = [
    "RotaryDesign",
    "Stage",
    "reflect_stages",
    "tau_from_ball_screw",
    "tau_from_lever",
    "tau_from_modelica_ratio",
    "tau_from_pump",
    "tau_from_simscape_lead",
    "tau_to_modelica_ratio",
    "tau_to_simscape_lead",
]


def tau_from_ball_screw(lead: float) -> float:
    """Transmission ratio of a ball screw.

    Parameters
    ----------
    lead : float
        Axial travel per revolution of the screw [m/rev].

    Returns
    -------
    float
        ``tau = lead / (2 pi)`` [m/rad].

    Examples
    --------
    >>> round(tau_from_ball_screw(0.02), 6)
    0.003183

    """
    return float(validate_positive("lead", lead, "m")) / (2.0 * math.pi)


def tau_from_pump(displacement: float, piston_area: float) -> float:
    """Transmission ratio of a positive-displacement pump feeding a cylinder.

    Parameters
    ----------
    displacement : float
        Volume the pump moves per revolution [m^3/rev].
    piston_area : float
        Effective area of the piston [m^2].

    Returns
    -------
    float
        ``tau = D / (2 pi A)`` [m/rad]: the piston speed per shaft speed.

    Examples
    --------
    >>> round(tau_from_pump(8e-6, 1e-3), 6)
    0.001273

    """
    displacement = float(validate_positive("displacement", displacement, "m^3"))
    piston_area = float(validate_positive("piston_area", piston_area, "m^2"))
    return displacement / (2.0 * math.pi * piston_area)


def tau_from_lever(arm: float) -> float:
    """Transmission ratio of a lever (rocker arm) at its operating point.

    Parameters
    ----------
    arm : float
        Effective arm length, perpendicular to the rod [m].

    Returns
    -------
    float
        ``tau = arm`` [m/rad]: a point at that radius moves ``arm`` metres per
        radian.

    Examples
    --------
    >>> tau_from_lever(0.12)
    0.12

    """
    return float(validate_positive("lever_arm", arm, "m"))


def tau_to_modelica_ratio(tau: float) -> float:
    """Modelica's ``IdealGearR2T.ratio`` for a transmission ratio.

    Parameters
    ----------
    tau : float
        Transmission ratio [m/rad], > 0.

    Returns
    -------
    float
        ``ratio = 1 / tau`` [rad/m].

    Examples
    --------
    >>> tau_to_modelica_ratio(0.005)
    200.0

    """
    return 1.0 / float(validate_positive("tau", tau, "m/rad"))


def tau_from_modelica_ratio(ratio: float) -> float:
    """Transmission ratio from Modelica's ``IdealGearR2T.ratio``.

    Parameters
    ----------
    ratio : float
        ``IdealGearR2T.ratio`` [rad/m], > 0.

    Returns
    -------
    float
        ``tau = 1 / ratio`` [m/rad].

    Examples
    --------
    >>> tau_from_modelica_ratio(314.159)
    0.0031831015504887655

    """
    return 1.0 / float(validate_positive("ratio", ratio, "rad/m"))


def tau_to_simscape_lead(tau: float) -> float:
    """Simscape leadscrew lead for a transmission ratio.

    Simscape's leadscrew relates the two through ``2 pi / lead`` [rad/m],
    the inverse of ``tau``.

    Parameters
    ----------
    tau : float
        Transmission ratio [m/rad], > 0.

    Returns
    -------
    float
        ``lead = 2 pi tau`` [m/rev].

    Examples
    --------
    >>> round(tau_to_simscape_lead(0.005), 6)
    0.031416

    """
    return 2.0 * math.pi * float(validate_positive("tau", tau, "m/rad"))


def tau_from_simscape_lead(lead: float) -> float:
    """Transmission ratio from a Simscape leadscrew lead.

    Parameters
    ----------
    lead : float
        The lead [m/rev], > 0.

    Returns
    -------
    float
        ``tau = lead / (2 pi)`` [m/rad].

    Examples
    --------
    >>> round(tau_from_simscape_lead(0.02), 6)
    0.003183

    """
    return tau_from_ball_screw(lead)


@dataclass(frozen=True, kw_only=True)
class Stage:
    """One rotating element of a drive train.

    Parameters
    ----------
    inertia : float
        Its moment of inertia about its own axis [kg m^2], >= 0.
    friction : float
        Its viscous friction coefficient [N m s/rad], >= 0.
    speed_ratio : float
        Its angular speed per output-shaft angular speed, ``omega_i/omega_out``
        [-], > 0 (a speed multiplier's motor stage has a ratio above 1).

    """

    inertia: float
    friction: float = 0.0
    speed_ratio: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "inertia", float(validate_non_negative("inertia", self.inertia, "kg m^2"))
        )
        object.__setattr__(
            self, "friction", float(validate_non_negative("friction", self.friction, "N m s/rad"))
        )
        object.__setattr__(
            self, "speed_ratio", float(validate_positive("speed_ratio", self.speed_ratio, "-"))
        )


def reflect_stages(stages: Sequence[Stage]) -> tuple[float, float]:
    """Reflect a chain of rotating stages to the output shaft.

    Kinetic energy and dissipated power are preserved:
    ``J_out = sum J_i r_i**2`` and ``Gamma_out = sum Gamma_i r_i**2`` with
    ``r_i = omega_i / omega_out`` (the rotary-to-linear reduction).

    Parameters
    ----------
    stages : sequence of Stage
        The rotating elements, in any order.

    Returns
    -------
    tuple of float
        ``(J_out [kg m^2], Gamma_out [N m s/rad])``.

    Examples
    --------
    A motor turning 9 times faster than the output shaft of a two-stage
    planetary multiplier (3 x 3):

    >>> reflect_stages([Stage(inertia=1e-4, speed_ratio=9.0), Stage(inertia=2e-3)])
    (0.0101, 0.0)

    """
    if len(stages) == 0:
        raise InputError("stages = [] is not allowed: give at least one Stage")
    j_out = math.fsum(s.inertia * s.speed_ratio**2 for s in stages)
    gamma_out = math.fsum(s.friction * s.speed_ratio**2 for s in stages)
    return j_out, gamma_out


@dataclass(frozen=True, kw_only=True)
class RotaryDesign:
    """A device described by its rotating parts and its transmission.

    Parameters
    ----------
    J_out : float
        Every rotating inertia reflected to the output shaft [kg m^2], >= 0.
    Gamma_out : float
        Every viscous friction reflected to the output shaft [N m s/rad], >= 0.
    tau : float
        Transmission ratio ``v / omega_out`` [m/rad], > 0.
    c_1 : float
        Leakage damping [N s/m], > 0 or ``inf``.
    c_m : float
        Viscous loss of the compliance [N s/m], >= 0.
    k_m : float
        Transmission compliance stiffness [N/m], > 0.
    m_linear : float
        Mass moving linearly with the transmission output, added to ``m_eq``
        directly (the EHA's piston) [kg], >= 0.
    c_linear : float
        Linear viscous friction added to ``c_eq`` directly (piston seals)
        [N s/m], >= 0.

    Examples
    --------
    >>> design = RotaryDesign(J_out=2e-3, Gamma_out=0.0, tau=0.01, c_1=float("inf"),
    ...                       c_m=50.0, k_m=2e5, m_linear=0.5)
    >>> design.parameters().m_eq
    20.5

    """

    J_out: float
    Gamma_out: float
    tau: float
    c_1: float
    c_m: float
    k_m: float
    m_linear: float = 0.0
    c_linear: float = 0.0

    def __post_init__(self) -> None:
        checks = {
            "J_out": "kg m^2",
            "Gamma_out": "N m s/rad",
            "m_linear": "kg",
            "c_linear": "N s/m",
        }
        for name, unit in checks.items():
            object.__setattr__(
                self, name, float(validate_non_negative(name, getattr(self, name), unit))
            )
        object.__setattr__(self, "tau", float(validate_positive("tau", self.tau, "m/rad")))
        # The reduction divides by tau^2: it must neither underflow to 0 nor
        # carry an inertia or friction beyond a float.
        reflected = max(self.J_out, self.Gamma_out)
        if self.tau**2 == 0.0 or not math.isfinite(reflected / self.tau**2):
            raise InputError(
                f"tau = {self.tau!r} m/rad is not allowed: J_out / tau^2 and Gamma_out / tau^2 "
                "overflow a float (tau^2 underflows); tau must be far larger"
            )
        # c_1, c_m, k_m are checked by Parameters, with the same messages.
        self.parameters()

    def parameters(self) -> Parameters:
        """The lumped parameters of the rotary-to-linear reduction.

        ``m_eq = J_out/tau^2 + m_linear`` and ``c_eq = Gamma_out/tau^2 + c_linear``.

        Returns
        -------
        emdamper.Parameters
            ``m_eq`` [kg], ``c_eq`` [N s/m], and ``c_1``, ``c_m``, ``k_m`` as given.

        """
        return Parameters(
            m_eq=self.J_out / self.tau**2 + self.m_linear,
            c_eq=self.Gamma_out / self.tau**2 + self.c_linear,
            c_1=self.c_1,
            c_m=self.c_m,
            k_m=self.k_m,
        )
