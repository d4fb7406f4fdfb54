"""Test-rig views: the damper dynamometer, and the energy of sinusoidal motion.

The dynamometer imposes a sinusoidal displacement ``X sin(2 pi f t)`` of the
free end (``X`` is half the stroke) at a list of frequencies and records the
force-displacement and force-velocity loops, the energy dissipated per cycle
and the peak force against the peak velocity.

Each frequency is simulated in the time domain (:func:`emdamper.simulation.simulate`)
from the periodic steady state of the linear plant, found from its resolvent
``(j omega I - A)^-1 B``: a linear run is periodic from its first cycle, and
with force, power or friction limits the run goes on cycle after cycle until
the energy per cycle settles. In the linear steady state the energy per cycle
is ``pi omega X^2 Re c_t(j omega)`` (:func:`sinusoidal_power` gives it, and
the mean powers, directly in the frequency domain).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper.errors import InputError
from emdamper.machine import Machine
from emdamper.network import Closure, evaluate
from emdamper.parameters import Parameters, validate_value
from emdamper.simulation.absorber import simulate
from emdamper.simulation.engine import Limits
from emdamper.simulation.plant import build_plant

__all__ = ["DynoResult", "SinusoidalPower", "dyno", "sinusoidal_power"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class DynoResult:
    """The dynamometer's table and loops, one entry per frequency.

    Attributes
    ----------
    frequency_hz, peak_velocity, peak_force, energy_per_cycle : numpy.ndarray
        [Hz], [m/s], [N], [J]: the table.
    cycles : numpy.ndarray
        Cycles simulated before the recorded one settled.
    loops : list of dict
        Per frequency, one steady cycle: ``time`` [s], ``displacement`` [m],
        ``velocity`` [m/s], ``force`` [N] (the force on the suspension,
        ``F``).
    amplitude : float
        Displacement amplitude [m].

    """

    frequency_hz: Array
    peak_velocity: Array
    peak_force: Array
    energy_per_cycle: Array
    cycles: Array
    loops: list[dict[str, Array]]
    amplitude: float

    def table(self) -> list[dict[str, float]]:
        """The table as a list of rows (the layout of ``emdamper dyno --format json``).

        Returns
        -------
        list of dict
            Per frequency: ``frequency_hz`` [Hz], ``peak_velocity`` [m/s],
            ``peak_force`` [N], ``energy_per_cycle`` [J].

        """
        return [
            {
                "frequency_hz": float(f),
                "peak_velocity": float(v),
                "peak_force": float(p),
                "energy_per_cycle": float(e),
            }
            for f, v, p, e in zip(
                self.frequency_hz,
                self.peak_velocity,
                self.peak_force,
                self.energy_per_cycle,
                strict=True,
            )
        ]


def _steady_state(
    params: Parameters,
    c_a: float,
    closure: Closure,
    machine: Machine | None,
    mode: str,
    R_ext: float | None,
    omega: float,
    amplitude: float,
) -> Array:
    # The plant's periodic response to v = X omega cos(omega t): the state
    # phasor (j omega I - A)^-1 B e_v X omega, taken at t = 0.
    plant = build_plant(params, c_a, closure, machine, mode, True, R_ext)
    n = plant.n_states
    phasor = np.linalg.solve(1j * omega * np.eye(n) - plant.A, plant.B[..., 0] * amplitude * omega)
    return np.asarray(phasor.real, dtype=float)


def dyno(
    params: Parameters,
    amplitude: float,
    frequencies_hz: ArrayLike,
    c_a: float = 0.0,
    closure: Closure = "free-end",
    machine: Machine | None = None,
    mode: str = "ideal",
    R_ext: float | None = None,
    limits: Limits | None = None,
    samples_per_cycle: int = 512,
    max_cycles: int = 200,
    tolerance: float = 1e-6,
) -> DynoResult:
    """Run the damper-dynamometer test of one device.

    Parameters
    ----------
    params : Parameters
        One device.
    amplitude : float
        Displacement amplitude ``X`` [m] (half the stroke).
    frequencies_hz : array_like
        Test frequencies [Hz].
    c_a : float
        Damping-law gain [N s/m].
    closure : {"free-end", "machine"}
        The speed the damping law feeds back.
    machine : Machine, optional
        For ``mode`` ``"current"`` or ``"shunt"``.
    mode : {"ideal", "current", "shunt"}
        How the machine is represented (:func:`~emdamper.simulation.absorber.simulate`).
    R_ext : float, optional
        Shunt resistance [ohm].
    limits : Limits, optional
        Force, power and friction limits.
    samples_per_cycle : int
        Time steps per cycle.
    max_cycles : int
        With limits, the most cycles to wait for the energy per cycle to
        settle (to ``tolerance``, relative).
    tolerance : float
        Relative cycle-to-cycle change of the energy per cycle that counts
        as settled [-].

    Returns
    -------
    DynoResult
        The table and one steady loop per frequency.

    Raises
    ------
    InputError
        For bad arguments, or when a limited run has not settled after
        ``max_cycles``.

    """
    if params.shape != ():
        raise InputError("the dyno test takes one device; index a family first (params[i])")
    amplitude = float(validate_value("amplitude", amplitude, "m", "finite and > 0", 0.0, False))
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    for i, value in enumerate(f):
        validate_value(f"frequencies_hz[{i}]", value, "Hz", "finite and > 0", 0.0, False)
    if samples_per_cycle < 16:
        raise InputError(f"samples_per_cycle = {samples_per_cycle!r} is too few: use at least 16")
    nonlinear = limits is not None and limits.active
    rows: list[tuple[float, float, float, int, dict[str, Array]]] = []
    for frequency in f:
        omega = 2.0 * math.pi * frequency
        period = 1.0 / frequency
        dt = period / samples_per_cycle
        # The linear steady state: exact without limits, a close start with them.
        x0 = _steady_state(params, c_a, closure, machine, mode, R_ext, omega, amplitude)
        energy_previous = math.nan
        for cycles in range(1, (max_cycles if nonlinear else 1) + 1):
            t = np.arange(samples_per_cycle + 1) * dt + (cycles - 1) * period
            run = simulate(
                params,
                t,
                velocity=amplitude * omega * np.cos(omega * t),
                c_a=c_a,
                closure=closure,
                machine=machine,
                mode=mode,
                R_ext=R_ext,
                limits=limits,
                initial_state=x0,
            )
            energy = float(run.energy["suspension"][-1])
            x0 = _final_state(run, mode)
            if not nonlinear or abs(energy - energy_previous) <= tolerance * abs(energy):
                break
            energy_previous = energy
        else:
            raise InputError(
                f"the limited dyno run at {frequency:g} Hz did not settle "
                f"within {max_cycles} cycles"
            )
        force = run.signals["F"]
        loop = {
            "time": t - t[0],
            "displacement": amplitude * np.sin(omega * t),
            "velocity": amplitude * omega * np.cos(omega * t),
            "force": force,
        }
        rows.append((amplitude * omega, float(np.max(np.abs(force))), energy, cycles, loop))
    return DynoResult(
        frequency_hz=f,
        peak_velocity=np.array([r[0] for r in rows]),
        peak_force=np.array([r[1] for r in rows]),
        energy_per_cycle=np.array([r[2] for r in rows]),
        cycles=np.array([r[3] for r in rows]),
        loops=[r[4] for r in rows],
        amplitude=amplitude,
    )


def _final_state(run: object, mode: str) -> Array:
    signals = run.signals  # type: ignore[attr-defined]
    state = [signals["delta"][-1], signals["v_eq"][-1]]
    if mode == "current":
        state.append(signals["F_a"][-1])
    elif mode == "shunt":
        state.append(signals["current"][-1])
    return np.array(state)


@dataclass(frozen=True)
class SinusoidalPower:
    """Mean powers of a steady sinusoidal motion of the free end.

    Attributes
    ----------
    frequency_hz : numpy.ndarray
        [Hz].
    mean_power_in : numpy.ndarray
        Mean power the suspension puts into the absorber,
        ``omega^2 X^2 Re c_t / 2`` [W].
    mean_power_machine : numpy.ndarray
        Mean power the machine puts in, ``Re(F_a conj(v_eq)) / 2`` [W]
        (negative when it brakes).
    harvest_share : numpy.ndarray
        ``-mean_power_machine / mean_power_in``: the share of the input the
        machine takes (before its electrical losses).
    energy_per_cycle : numpy.ndarray
        ``pi omega X^2 Re c_t`` [J].

    """

    frequency_hz: Array
    mean_power_in: Array
    mean_power_machine: Array
    harvest_share: Array
    energy_per_cycle: Array


def sinusoidal_power(
    params: Parameters,
    amplitude: float,
    frequencies_hz: ArrayLike,
    c_a: float = 0.0,
    closure: Closure = "free-end",
) -> SinusoidalPower:
    """Mean powers for ``x = X sin(omega t)`` in the linear steady state (frequency domain).

    Parameters
    ----------
    params : Parameters
        The device.
    amplitude : float
        Displacement amplitude ``X`` [m].
    frequencies_hz : array_like
        Frequencies [Hz].
    c_a : float
        Damping-law gain [N s/m].
    closure : {"free-end", "machine"}
        The speed the damping law feeds back.

    Returns
    -------
    SinusoidalPower
        Mean input and machine powers [W], the harvest share [-] and the
        energy per cycle [J] at each frequency.

    """
    amplitude = float(validate_value("amplitude", amplitude, "m", "finite and > 0", 0.0, False))
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    omega = 2.0 * np.pi * f
    ct = evaluate(params, "c_t", 1j * omega, c_a, closure)
    power_in = 0.5 * (amplitude * omega) ** 2 * ct.real
    plant = build_plant(params, c_a, closure)
    n = plant.n_states
    speed = amplitude * omega
    phasors = np.linalg.solve(
        1j * omega[:, None, None] * np.eye(n) - plant.A,
        (plant.B[..., 0] * speed[:, None])[..., None],
    )[..., 0]
    w = np.concatenate([phasors, speed[:, None] + 0j, np.zeros((f.size, 2))], axis=-1)
    C_a, D_a = plant.output("F_a")
    actuator = w[:, :n] @ C_a + w[:, n:] @ D_a
    v_eq = phasors[:, 1]
    power_machine = 0.5 * np.real(actuator * np.conj(v_eq))
    with np.errstate(divide="ignore", invalid="ignore"):
        share = np.where(power_in != 0, -power_machine / power_in, np.nan)
    return SinusoidalPower(
        frequency_hz=f,
        mean_power_in=power_in,
        mean_power_machine=power_machine,
        harvest_share=share,
        energy_per_cycle=math.pi * omega * amplitude**2 * ct.real,
    )
