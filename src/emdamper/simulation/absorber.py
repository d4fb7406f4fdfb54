"""Time-domain simulation of the absorber, with every power term and its energy.

The free end is driven by a sampled speed (or displacement) record; the
machine applies a sampled force, a damping law, or both (``F_a = F_cmd - c_a
v`` or ``- c_a v_eq``), optionally through a current loop or as a shunted
machine (:mod:`emdamper.simulation.plant`). The linear model is stepped exactly
(:mod:`emdamper.simulation.discretization`); with force, power or friction limits the
nonlinear engine steps the same exact update with the nonlinear force held
linearly over each step (a predictor-corrector, second order in the step).

Samples must be uniform in time: every step must equal the first to within
``1e-6`` of the step (relative, so that long records written with rounded
times pass and a missing sample does not).

A displacement record is differentiated consistently with the hold: under a
zero-order hold the speed over a step is that of the straight line between
two samples, ``(x_{k+1} - x_k)/h``, so the stroke reproduces the record
exactly at the samples; under a first-order hold the speed samples are the
second-order central differences of the record.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper._threads import one_blas_thread
from emdamper.device import Device, as_parameters
from emdamper.display import Displayed, Table
from emdamper.errors import InputError
from emdamper.machine import Machine
from emdamper.network import Closure, check_closure, check_gain
from emdamper.parameters import Parameters
from emdamper.simulation.discretization import HOLDS, Discrete
from emdamper.simulation.engine import Limits, run_linear, run_nonlinear, run_outputs
from emdamper.simulation.plant import Plant
from emdamper.simulation.prepared import prepared_discrete, prepared_plant
from emdamper.simulation.signals import check_time

__all__ = ["SUMMARY_UNITS", "Simulation", "simulate"]

Array = NDArray[np.float64]
Index = NDArray[np.int64]


#: Unit of each entry of :meth:`Simulation.summary`.
SUMMARY_UNITS = {
    "peak_force": "N",
    "rms_force": "N",
    "energy_in": "J",
    "energy_machine": "J",
    "energy_harvested": "J",
    "energy_dissipated": "J",
    "energy_copper": "J",
    "energy_supply": "J",
    "efficiency": "-",
    "balance_residual": "- (of throughput)",
}


@dataclass(frozen=True, repr=False)
class Simulation(Displayed):
    """Time histories of a simulation; the last axis of every array is time.

    Attributes
    ----------
    time : numpy.ndarray
        Sample times [s], shape ``(K,)``.
    signals : dict of str to numpy.ndarray
        ``velocity`` [m/s], ``F`` [N] (force on the suspension), ``F_a`` [N],
        ``F_f`` [N] (friction force), ``v1`` [m/s], ``delta`` [m],
        ``v_eq`` [m/s], ``x_eq`` [m], ``stroke`` [m] (free-end displacement)
        and, with a machine, ``current`` [A] and ``voltage`` [V].
    power : dict of str to numpy.ndarray
        Each power term at the samples [W]: ``suspension`` (``-F v``, into the
        absorber), ``machine`` (``F_a v_eq``), ``friction``, the
        dissipations ``dissipated_eq``, ``dissipated_leakage``,
        ``dissipated_compliance`` and, with a machine, ``copper``,
        ``harvested``, ``electromotive`` or ``electrical_input``.
    energy : dict of str to numpy.ndarray
        The exact integral of each power term from the first sample [J].
    stored_energy : numpy.ndarray
        ``m_eq v_eq^2/2 + k_m delta^2/2`` (+ ``L i^2/2`` shunted) [J].
    balance_residual : numpy.ndarray
        ``stored(t) - stored(0) - sum(sign_j energy_j(t))`` [J]: zero but for
        rounding, at every sample.
    balance : dict of str to float
        The sign of each power term in the balance.
    hold : str
        ``"zoh"`` or ``"foh"``.

    """

    time: Array
    signals: dict[str, Array]
    power: dict[str, Array] = field(default_factory=dict)
    energy: dict[str, Array] = field(default_factory=dict)
    stored_energy: Array | None = None
    balance_residual: Array | None = None
    balance: dict[str, float] = field(default_factory=dict)
    hold: str = "foh"

    def _table(self) -> Table:
        rows = [("samples", self.time.shape[-1], ""), ("time", self.time, "s")]
        rows += [(k, v, SUMMARY_UNITS[k]) for k, v in self.summary().items()]
        return Table(f"Simulation ({self.hold} hold)", rows)

    def summary(self) -> dict[str, Any]:
        """Peak and RMS force, energies and the balance residual.

        Returns
        -------
        dict of str to float or numpy.ndarray
            ``peak_force`` and ``rms_force`` [N]; with the energies, ``energy_in``
            (what the suspension put into the absorber), ``energy_machine`` (what
            the machine put in, negative when it brakes), ``energy_harvested``
            (what the machine took out: ``-energy_machine``, or the energy into
            ``R_ext`` when shunted), ``energy_dissipated`` (every loss together)
            [J], and ``balance_residual``, the largest residual relative to the
            energy throughput [-]; with a machine, ``energy_copper``,
            ``energy_supply`` [J] and ``efficiency`` [-]. Floats for one run,
            arrays for a batch.

        """
        force = self.signals["F"]
        result: dict[str, Any] = {
            "peak_force": np.max(np.abs(force), axis=-1),
            "rms_force": np.sqrt(np.mean(force**2, axis=-1)),
        }
        if not self.energy:
            return {k: _plain(v) for k, v in result.items()}
        final = {k: v[..., -1] for k, v in self.energy.items()}
        dissipated = (
            sum(final[k] for k, sign in self.balance.items() if sign < 0) - final["friction"]
        )
        harvested = final["harvested"] if "harvested" in final else 0.0 - final["machine"]
        throughput = sum(np.max(np.abs(v), axis=-1) for v in self.energy.values())
        assert self.balance_residual is not None  # computed with the energies
        residual = np.max(np.abs(self.balance_residual), axis=-1)
        result.update(
            energy_in=final["suspension"],
            energy_machine=final["machine"],
            energy_harvested=harvested,
            energy_dissipated=dissipated,
            balance_residual=np.where(
                throughput > 0, residual / np.where(throughput > 0, throughput, 1.0), 0.0
            ),
        )
        result.update(_electrical(final))
        return {k: _plain(v) for k, v in result.items()}


def _electrical(final: dict[str, Any]) -> dict[str, Any]:
    """Copper loss, supply or harvested energy and the conversion efficiency.

    Efficiency is electrical energy out per mechanical energy in while
    harvesting, mechanical out per electrical in while motoring; NaN when
    the machine exchanged no energy.
    """
    if "copper" not in final:
        return {}
    mechanical = -final["machine"]  # energy the machine took from the mechanics
    if "harvested" in final:
        electrical = final["harvested"]
        out = {"energy_copper": final["copper"]}
    else:
        electrical = -final["electrical_input"]  # energy returned to the supply
        out = {"energy_copper": final["copper"], "energy_supply": final["electrical_input"]}
    with np.errstate(divide="ignore", invalid="ignore"):
        efficiency = np.where(mechanical > 0, electrical / mechanical, mechanical / electrical)
    out["efficiency"] = np.where((mechanical == 0) & (electrical == 0), np.nan, efficiency)
    return out


def _plain(value: Any) -> Any:
    array = np.asarray(value)
    return array.item() if array.ndim == 0 else array


def _speed(displacement: Array, dt: float, hold: str) -> Array:
    if hold == "zoh":
        speed = np.empty_like(displacement)
        speed[..., :-1] = np.diff(displacement, axis=-1) / dt
        speed[..., -1] = speed[..., -2]
        return speed
    return np.gradient(displacement, dt, axis=-1, edge_order=2)


def _records(
    velocity: ArrayLike | None,
    displacement: ArrayLike | None,
    actuator_force: ArrayLike | None,
    samples: int,
    dt: float,
    hold: str,
    finite: bool = True,
) -> tuple[Array, Array | None, Array | None]:
    """The speed and force records (records..., K) and the displacement, if given.

    ``finite=False`` leaves the motion's finiteness to the caller's own pass.
    """
    from emdamper.simulation._kernels import all_finite

    if (velocity is None) == (displacement is None):
        raise InputError("give exactly one of velocity [m/s] and displacement [m]")
    name = "velocity" if velocity is not None else "displacement"
    unit = "m/s" if velocity is not None else "m"
    data = np.asarray(velocity if velocity is not None else displacement, dtype=float)
    if data.shape[-1:] != (samples,):
        raise InputError(
            f"{name} has {data.shape[-1] if data.ndim else 0} samples, time has {samples}"
        )
    if finite and not all_finite(data):
        raise InputError(f"{name} has a value that is not finite [{unit}]")
    speed = data if velocity is not None else _speed(data, dt, hold)
    force = None
    if actuator_force is not None:
        force = np.asarray(actuator_force, dtype=float)
        if force.shape[-1:] != (samples,) or not all_finite(force):
            raise InputError(f"actuator_force must be {samples} finite samples [N]")
        speed, force = np.broadcast_arrays(speed, force)
    return speed, force, (data if displacement is not None else None)


def _batch(
    plant_shape: tuple[int, ...], record_shape: tuple[int, ...]
) -> tuple[tuple[int, ...], NDArray[np.int64], NDArray[np.int64]]:
    try:
        shape = np.broadcast_shapes(plant_shape, record_shape)
    except ValueError:
        raise InputError(
            f"the device shape {plant_shape} and the record shape {record_shape} do not broadcast"
        ) from None
    device = np.broadcast_to(np.arange(math.prod(plant_shape)).reshape(plant_shape), shape)
    record = np.broadcast_to(np.arange(math.prod(record_shape)).reshape(record_shape), shape)
    return shape, device.ravel(), record.ravel()


def simulate(
    params: Parameters | Device,
    time: ArrayLike,
    velocity: ArrayLike | None = None,
    displacement: ArrayLike | None = None,
    actuator_force: ArrayLike | None = None,
    c_a: float = 0.0,
    closure: Closure = "free-end",
    hold: str = "foh",
    machine: Machine | None = None,
    mode: str = "ideal",
    R_ext: float | None = None,
    limits: Limits | None = None,
    initial_state: ArrayLike | None = None,
    energy: bool = True,
    outputs: Sequence[str] | None = None,
    progress: Callable[[float], None] | None = None,
) -> Simulation:
    """Simulate the absorber for sampled inputs.

    Parameters
    ----------
    params : Parameters or Device
        The device(s); a family broadcasts against the records' leading axes
        (``(N, 1)`` devices and ``(R,)`` records give ``N x R`` runs).
    time : array_like
        Uniform sample times [s], shape ``(K,)``.
    velocity, displacement : array_like
        Exactly one: the free end's speed [m/s] or displacement [m], shape
        ``(..., K)``.
    actuator_force : array_like, optional
        Commanded machine force ``F_cmd`` [N], shape ``(..., K)``.
    c_a : float
        Damping-law gain [N s/m]: ``F_a = F_cmd - c_a v`` (or ``v_eq``).
    closure : {"free-end", "machine"}
        The speed the law feeds back.
    hold : {"foh", "zoh"}
        How inputs are held between samples (:mod:`emdamper.simulation.discretization`).
    machine : Machine, optional
        For ``mode="current"`` (current loop; its current limit applies) and
        ``mode="shunt"``.
    mode : {"ideal", "current", "shunt"}
        How the machine is represented (:mod:`emdamper.simulation.plant`).
    R_ext : float, optional
        Shunt resistance [ohm] for ``mode="shunt"``.
    limits : Limits, optional
        Force, power and friction limits (the nonlinear engine).
    initial_state : array_like, optional
        Initial plant state (``delta`` [m], ``v_eq`` [m/s], then the machine
        state), shape ``(..., n)``; zero (rest) by default.
    energy : bool
        Compute the power terms, energies and balance residual.
    outputs : sequence of str, optional
        The signals wanted (names of ``Simulation.signals``). A linear
        run without energies and without a force command then computes only
        these, in one fused pass (the fast path for long records and large
        batches); otherwise every signal is returned.
    progress : callable, optional
        Called with the completed fraction (0 to 1) during long runs.

    Returns
    -------
    Simulation

    """
    params = as_parameters(params)
    check_closure(closure)
    gain = float(check_gain(c_a))
    if hold not in HOLDS:
        raise InputError(f"hold = {hold!r} is not allowed: hold must be one of {', '.join(HOLDS)}")
    t = np.asarray(time, dtype=float)
    # The passes over every sample (uniform time, finite motion) come later:
    # the fast path does them inside its own.
    dt = check_time(t, every_step=False)
    records = (velocity, displacement, actuator_force, t.size, dt, hold)
    speed, force, measured_displacement = _records(*records, finite=False)
    limits = limits if limits is not None else Limits()
    if mode == "current" and machine is not None and math.isfinite(machine.force_limit):
        limits = Limits(
            force=min(limits.force, machine.force_limit),
            power=limits.power,
            coulomb=limits.coulomb,
            coulomb_speed=limits.coulomb_speed,
        )
    if mode == "shunt" and (limits.force < math.inf or limits.power < math.inf):
        raise InputError("force and power limits do not apply to a shunted machine")
    nonlinear = limits.active
    plant = prepared_plant(params, gain, closure, machine, mode, not nonlinear, R_ext)
    shape, device, record = _batch(params.shape, speed.shape[:-1])
    n = plant.n_states
    x0 = np.zeros((len(device), n))
    if initial_state is not None:
        given = np.asarray(initial_state, dtype=float)
        if given.shape[-1:] != (n,) or not np.all(np.isfinite(given)):
            raise InputError(
                f"initial_state must end in {n} finite values ({', '.join(plant.states)})"
            )
        x0[:] = np.broadcast_to(given, (*shape, n)).reshape(-1, n)
    if outputs is not None:
        unknown = sorted(set(outputs) - set(plant.outputs) - {"velocity", "F_f", "x_eq", "stroke"})
        if unknown:
            raise InputError(
                f"unknown output {unknown[0]!r}; signals are {', '.join(plant.outputs)}, ..."
            )
        lean = set(outputs) <= set(plant.outputs)
        if lean and not nonlinear and not energy and force is None:
            fast = prepared_discrete(plant, dt, energy=False, integrals=False, columns=slice(0, 1))
            flat = speed.reshape(-1, t.size)
            Y, problems = run_outputs(plant, fast, flat, hold, x0, device, record, outputs, t)
            if problems:  # name the first bad sample, as the other routes do
                check_time(t)
                _records(*records)
                raise AssertionError(f"the fused checks found problems {problems}, the full none")
            if progress is not None:
                progress(1.0)
            signals = {name: Y[:, i].reshape(*shape, t.size) for i, name in enumerate(outputs)}
            signals["velocity"] = np.broadcast_to(speed, (*shape, t.size))
            return Simulation(time=t, signals=signals, balance=dict(plant.balance), hold=hold)
    check_time(t)
    _records(*records)
    discrete = prepared_discrete(plant, dt, energy=energy)
    U = np.zeros((*speed.shape, 3))
    U[..., 0] = speed
    if force is not None:
        U[..., 1] = force
    flat_U = U.reshape(-1, t.size, 3)
    if nonlinear:
        X, inputs, slopes = run_nonlinear(
            discrete, plant, flat_U, hold, x0, device, record, gain, closure, limits, progress
        )
    else:
        X, inputs, slopes = run_linear(discrete, flat_U, hold, x0, device, record, progress)
    return _assemble(
        plant, discrete, t, shape, device, X, inputs, slopes, hold, measured_displacement, energy
    )


@one_blas_thread()  # thin products: (K, n) by (n, outputs)
def _assemble(
    plant: Plant,
    discrete: Discrete,
    time: Array,
    shape: tuple[int, ...],
    device: Index,
    X: Array,
    inputs: Array,
    slopes: Array,
    hold: str,
    measured_displacement: Array | None,
    energy: bool,
) -> Simulation:
    """Outputs, integrals and energies from the sampled states (vectorised)."""

    def per_device(a: Array) -> Array:
        return np.asarray(a.reshape(-1, *a.shape[-2:])[device], dtype=np.float64)

    n = plant.n_states
    W = np.concatenate([X, inputs], axis=-1)  # w_k = [x_k; u_k]
    C = np.concatenate([per_device(plant.C), per_device(plant.D)], axis=-1)
    Y = W @ np.swapaxes(C, -1, -2)  # (batch, K, outputs)
    signals = {name: Y[..., i] for i, name in enumerate(plant.outputs)}
    signals["velocity"] = inputs[..., 0]
    signals["F_f"] = inputs[..., 2]
    result_power: dict[str, Array] = {}
    result_energy: dict[str, Array] = {}
    stored = residual = None
    Z = np.concatenate([W, slopes], axis=-1)[:, :-1]  # z_k for each step
    assert discrete.integral is not None
    integral = Z @ np.swapaxes(per_device(discrete.integral), -1, -2)
    signals["x_eq"] = _cumulative(integral[..., 1])
    stroke = _cumulative(integral[..., n])
    if energy:
        for name, Q in plant.powers.items():
            result_power[name] = _quadratic(W, per_device(Q))
            increments = _quadratic(Z, per_device(discrete.energy[name]))
            result_energy[name] = _cumulative(increments)
        S = per_device(plant.stored)
        stored = _quadratic(X, S)
        total = sum(sign * result_energy[k] for k, sign in plant.balance.items() if sign)
        residual = stored - stored[:, :1] - total
    if measured_displacement is not None:
        start = np.broadcast_to(measured_displacement[..., :1], (*shape, 1)).reshape(-1, 1)
        stroke = stroke + start
    signals["stroke"] = stroke

    def shaped(a: Array) -> Array:
        return a.reshape(*shape, a.shape[-1])

    return Simulation(
        time=time,
        signals={k: shaped(v) for k, v in signals.items()},
        power={k: shaped(v) for k, v in result_power.items()},
        energy={k: shaped(v) for k, v in result_energy.items()},
        stored_energy=None if stored is None else shaped(stored),
        balance_residual=None if residual is None else shaped(residual),
        balance=dict(plant.balance),
        hold=hold,
    )


def _quadratic(vectors: Array, forms: Array) -> Array:
    """``v_k^T Q v_k`` for each row of ``vectors`` (batch, K, n); ``forms`` is (batch, n, n)."""
    return np.asarray(np.sum((vectors @ forms) * vectors, axis=-1))


def _cumulative(increments: Array) -> Array:
    out = np.zeros((*increments.shape[:-1], increments.shape[-1] + 1))
    np.cumsum(increments, axis=-1, out=out[..., 1:])
    return out
