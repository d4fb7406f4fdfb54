"""Test-rig views: the damper dynamometer, and the energy of sinusoidal motion.

The dynamometer imposes a sinusoidal displacement ``X sin(2 pi f t)`` of the
free end (``X`` is half the stroke) at a list of frequencies and records the
force-displacement and force-velocity loops, the energy dissipated per cycle
and the peak force against the peak velocity.

A linear device's steady state is exact: the plant's resolvent
``(j omega I - A)^-1 B`` gives the phasors of every state and force (any
machine mode included), so the table is exact whatever the sampling of the
loop: the peak force ``|F_hat|`` and the energy per cycle, which for the
ideal machine is ``pi omega X^2 Re c_t(j omega)`` (:func:`sinusoidal_power`
gives it and the mean powers). With force, power or friction limits the
time-stepping engine (:func:`emdamper.simulation.absorber.simulate`) runs
cycle after cycle from that linear steady state until the energy per cycle
settles; the peak is then the sampled cycle's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper.device import Device, as_parameters
from emdamper.display import Displayed, Table
from emdamper.errors import InputError
from emdamper.machine import Machine
from emdamper.network import Closure, evaluate
from emdamper.parameters import Parameters, validate_positive
from emdamper.simulation.absorber import simulate
from emdamper.simulation.engine import Limits
from emdamper.simulation.plant import Plant, build_plant

__all__ = ["DynoResult", "SinusoidalPower", "dyno", "sinusoidal_power"]

Array = NDArray[np.float64]


@dataclass(frozen=True, repr=False)
class DynoResult(Displayed):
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
        ``F``) and ``actuator_force`` [N] (the machine's, ``F_a``).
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

    def _table(self) -> Table:
        rows: list[tuple[str, object, str]] = [("amplitude", self.amplitude, "m")]
        columns = (self.frequency_hz, self.peak_velocity, self.peak_force, self.energy_per_cycle)
        for f, v, F, E in zip(*columns, strict=True):
            rows.append((f"at {f:g} Hz", f"{v:.4g} m/s, {F:.4g} N, {E:.4g} J per cycle", ""))
        return Table(f"DynoResult ({self.frequency_hz.size} frequencies)", rows)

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


def _steady_state(plant: Plant, omega: float, amplitude: float) -> Array:
    """The plant's periodic state for ``v = X omega cos(omega t)``: its complex phasor.

    ``x(t) = Re(x_hat e^{j omega t})`` with ``x_hat = (j omega I - A)^-1 B e_v X omega``.
    """
    n = plant.n_states
    return np.asarray(
        np.linalg.solve(1j * omega * np.eye(n) - plant.A, plant.B[..., 0] * amplitude * omega)
    )


def _output_phasor(plant: Plant, name: str, state: Array, speed: float) -> complex:
    """An output's phasor from the state's and the speed's (``F_in = F_f = 0``)."""
    C, D = plant.output(name)
    return complex(C @ state + D[0] * speed)


def _exact_cycle(
    plant: Plant, omega: float, amplitude: float, t: Array
) -> tuple[float, float, dict[str, Array]]:
    """Peak force [N], energy per cycle [J] and the loop of a linear device's steady state.

    ``F_hat`` is the force's phasor: the peak is ``|F_hat|`` and the energy
    the suspension puts in over a cycle ``pi X Re(-F_hat)`` (``v`` in phase
    with the cosine, of amplitude ``X omega``), exactly, whatever the
    sampling of the loop.
    """
    speed = amplitude * omega
    state = _steady_state(plant, omega, amplitude)
    turn = np.exp(1j * omega * t)
    force = _output_phasor(plant, "F", state, speed)
    actuator = _output_phasor(plant, "F_a", state, speed)
    loop = {
        "force": np.real(force * turn),
        "actuator_force": np.real(actuator * turn),
    }
    return abs(force), math.pi * amplitude * (-force.real), loop


def _settled_cycle(
    params: Parameters,
    plant: Plant,
    settings: dict[str, Any],
    omega: float,
    amplitude: float,
    samples_per_cycle: int,
    max_cycles: int,
    tolerance: float,
) -> tuple[float, float, int, Array, dict[str, Array]]:
    """A limited device's cycle, simulated from the linear steady state until it settles."""
    period = 2.0 * math.pi / omega
    dt = period / samples_per_cycle
    x0 = np.real(_steady_state(plant, omega, amplitude))  # a close start
    energy_previous = math.nan
    for cycles in range(1, max_cycles + 1):
        t = np.arange(samples_per_cycle + 1, dtype=np.float64) * dt + (cycles - 1) * period
        run = simulate(
            params, t, velocity=amplitude * omega * np.cos(omega * t), initial_state=x0, **settings
        )
        energy = float(run.energy["suspension"][-1])
        x0 = _final_state(run, settings["mode"])
        if abs(energy - energy_previous) <= tolerance * abs(energy):
            loop = {"force": run.signals["F"], "actuator_force": run.signals["F_a"]}
            return float(np.max(np.abs(loop["force"]))), energy, cycles, t, loop
        energy_previous = energy
    raise InputError(
        f"the limited dyno run at {omega / (2 * math.pi):g} Hz did not settle "
        f"within {max_cycles} cycles"
    )


def dyno(
    params: Parameters | Device,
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
    params : Parameters or Device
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
    params = as_parameters(params)
    if params.shape != ():
        raise InputError("the dyno test takes one device; index a family first (params[i])")
    amplitude = float(validate_positive("amplitude", amplitude, "m"))
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    for i, value in enumerate(f):
        validate_positive(f"frequencies_hz[{i}]", value, "Hz")
    if samples_per_cycle < 16:
        raise InputError(f"samples_per_cycle = {samples_per_cycle!r} is too few: use at least 16")
    nonlinear = limits is not None and limits.active
    plant = build_plant(params, c_a, closure, machine, mode, True, R_ext)
    settings = {
        "c_a": c_a,
        "closure": closure,
        "machine": machine,
        "mode": mode,
        "R_ext": R_ext,
        "limits": limits,
    }
    rows: list[tuple[float, float, float, int, dict[str, Array]]] = []
    for frequency in f:
        omega = 2.0 * math.pi * frequency
        t = np.arange(samples_per_cycle + 1) / (frequency * samples_per_cycle)
        cycles = 1
        if nonlinear:
            peak, energy, cycles, t, forces = _settled_cycle(
                params, plant, settings, omega, amplitude, samples_per_cycle, max_cycles, tolerance
            )
        else:
            peak, energy, forces = _exact_cycle(plant, omega, amplitude, t)
        loop = {
            "time": t - t[0],
            "displacement": amplitude * np.sin(omega * t),
            "velocity": amplitude * omega * np.cos(omega * t),
            **forces,
        }
        rows.append((amplitude * omega, peak, energy, cycles, loop))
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
    params: Parameters | Device,
    amplitude: float,
    frequencies_hz: ArrayLike,
    c_a: float = 0.0,
    closure: Closure = "free-end",
) -> SinusoidalPower:
    """Mean powers for ``x = X sin(omega t)`` in the linear steady state (frequency domain).

    Parameters
    ----------
    params : Parameters or Device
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
    params = as_parameters(params)
    amplitude = float(validate_positive("amplitude", amplitude, "m"))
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
