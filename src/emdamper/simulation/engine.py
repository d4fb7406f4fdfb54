"""Stepping a sampled plant: the linear recursion, its lean output path, the nonlinear engine.

Every run steps the exact update of :mod:`emdamper.simulation.discretization`,
``x_{k+1} = Phi x_k + G_u u_k + G_d d_k``, in a compiled loop over a batch of
rows, each pairing one device with one input record.

* :func:`run_linear` returns the states; :func:`run_outputs` writes only the
  requested output rows of a plant driven by the speed alone (the fast path
  for long records and large batches).
* :func:`run_nonlinear` is the nonlinear engine: force and power limits of
  the drive and Coulomb friction (:class:`Limits`). The machine force
  ``F_a = limited(F_cmd - c_a v)`` (or ``- c_a v_eq``) and the friction
  ``-coulomb tanh(v_eq / coulomb_speed)`` enter as inputs held linearly over
  each step between their values at its two ends, the end value from a
  predictor step. The scheme is second order in the step; the force never
  exceeds its limit, because a line between two values within the limit
  stays within it. The energies are then exact for the inputs actually
  applied, so the balance still closes to rounding.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from emdamper.parameters import validate_value
from emdamper.simulation.discretization import Discrete
from emdamper.simulation.plant import Plant
from emdamper.simulation.signals import UNIFORM_TOLERANCE

__all__ = ["Limits", "run_linear", "run_nonlinear", "run_outputs", "segments"]

Array = NDArray[np.float64]
Index = NDArray[np.int64]
Progress = Callable[[float], None] | None


@dataclass(frozen=True, kw_only=True)
class Limits:
    """Nonlinear limits of the drive and of the device.

    Parameters
    ----------
    force : float
        Largest actuator force magnitude [N] (the current limit times the
        force constant); ``inf`` for none.
    power : float
        Largest mechanical power magnitude of the machine ``|F_a v_eq|`` [W];
        ``inf`` for none.
    coulomb : float
        Coulomb friction force on the equivalent mass [N], >= 0, in addition
        to ``c_eq``.
    coulomb_speed : float
        Regularisation speed [m/s]: the friction force is
        ``-coulomb tanh(v_eq / coulomb_speed)``, smooth through zero speed,
        within 1 % of ``coulomb`` above 2.65 ``coulomb_speed``.
    semi_active : float
        0 for a machine driven by a supply (active). Above 0, a semi-active
        machine, only shunted: it can only take power from the motion, at
        most as a damping of this value [N s/m] on ``v_eq`` (its
        short-circuit damping ``k_t^2 / R`` seen through the transmission;
        ``inf`` for no bound). The force asked for is clipped, after the
        force and power limits, to between 0 and ``-semi_active v_eq``.

    """

    force: float = math.inf
    power: float = math.inf
    coulomb: float = 0.0
    coulomb_speed: float = 1e-3
    semi_active: float = 0.0

    def __post_init__(self) -> None:
        checks = {
            "force": ("N", "> 0, or inf for no limit", 0.0, False, True),
            "power": ("W", "> 0, or inf for no limit", 0.0, False, True),
            "coulomb": ("N", "finite and >= 0", 0.0, True, False),
            "coulomb_speed": ("m/s", "finite and > 0", 0.0, False, False),
            "semi_active": ("N s/m", ">= 0 (0: an active machine), or inf", 0.0, True, True),
        }
        for name, (unit, allowed, lower, inclusive, inf) in checks.items():
            value = validate_value(name, getattr(self, name), unit, allowed, lower, inclusive, inf)
            object.__setattr__(self, name, float(value))

    @property
    def active(self) -> bool:
        """Whether any limit is set (so that the nonlinear engine is needed)."""
        return (
            math.isfinite(self.force)
            or math.isfinite(self.power)
            or self.coulomb > 0
            or self.semi_active > 0
        )


def segments(
    batch: int, samples: int, size: int = 2_000_000
) -> Iterator[tuple[slice, slice, float]]:
    """Blocks of batch rows and of time for a kernel, about ``size`` samples each.

    Successive time blocks share their boundary sample, so the state there
    carries over; blocks keep the kernels' arrays within the caches and let
    a long run report its progress.

    Parameters
    ----------
    batch : int
        Number of batch rows.
    samples : int
        Samples per row.
    size : int
        Samples per block, about.

    Yields
    ------
    rows, times : slice
        The block's batch rows and samples.
    done : float
        The fraction of the work done after the block, 0 to 1.

    """
    if samples < 2:
        raise ValueError(f"a run has at least two samples, not {samples}")
    per_row = max(1, size // samples)
    # (a block longer than the record is the record: the slices stop at its end)
    length = max(2, size)
    total = batch * (samples - 1)
    done = 0
    for first in range(0, batch, per_row):
        rows = slice(first, min(batch, first + per_row))
        count = rows.stop - rows.start
        for begin in range(0, max(1, samples - 1), length - 1):
            times = slice(begin, min(samples, begin + length))
            done += count * (times.stop - times.start - 1)
            yield rows, times, done / total


def run_linear(
    discrete: Discrete,
    U: Array,
    hold: str,
    x0: Array,
    device: Index,
    record: Index,
    progress: Progress = None,
) -> tuple[Array, Array, Array]:
    """States of the linear plant, and the inputs and slopes they were driven by.

    Parameters
    ----------
    discrete : Discrete
        The sampled plant (one device or a family).
    U : numpy.ndarray
        Input records, shape ``(records, K, m)``, in the plant's input units.
    hold : {"foh", "zoh"}
        How the inputs are held between samples.
    x0 : numpy.ndarray
        Initial state of each batch row, shape ``(batch, n)``.
    device, record : numpy.ndarray of int
        Per batch row, the device and the input record it pairs.
    progress : callable, optional
        Called with the completed fraction (0 to 1).

    Returns
    -------
    X : numpy.ndarray
        States, shape ``(batch, K, n)``.
    inputs, slopes : numpy.ndarray
        Each row's inputs at the samples and their changes over each step
        (zero under a zero-order hold), shape ``(batch, K, m)``.

    """
    from emdamper.simulation._kernels import linear_states

    Phi, G_u, G_d = discrete.flat()
    n = Phi.shape[-1]  # pragma: no mutate (Phi is square: any axis gives n)
    X = np.empty((len(device), U.shape[1], n))
    for rows, times, done in segments(len(device), U.shape[1]):
        start = X[rows, times.start] if times.start else x0[rows]
        linear_states(
            Phi,
            G_u,
            G_d,
            U[:, times],
            hold == "foh",
            np.ascontiguousarray(start),
            device[rows],
            record[rows],
            X[rows, times],
        )
        if progress is not None:
            progress(done)
    inputs = U[record]
    slopes = np.zeros_like(inputs)
    if hold == "foh":
        slopes[:, :-1] = np.diff(inputs, axis=1)
    return X, inputs, slopes


def run_outputs(
    plant: Plant,
    discrete: Discrete,
    speed: Array,
    hold: str,
    x0: Array,
    device: Index,
    record: Index,
    names: Sequence[str],
    time: Array,
) -> tuple[Array, int]:
    """Only the named outputs of a plant driven by its speed input alone, in one fused pass.

    Parameters
    ----------
    plant : Plant
        The plant (its output rows).
    discrete : Discrete
        The plant sampled with only its speed column
        (``discretize(..., columns=slice(0, 1))``).
    speed : numpy.ndarray
        Speed records [m/s], shape ``(records, K)``.
    hold : {"foh", "zoh"}
        How the speed is held between samples.
    x0 : numpy.ndarray
        Initial state of each batch row, shape ``(batch, n)``.
    device, record : numpy.ndarray of int
        Per batch row, the device and the record it pairs.
    names : sequence of str
        The outputs wanted (names of ``plant.outputs``).
    time : numpy.ndarray
        The sample times [s], shape ``(K,)``, checked for uniform steps in
        the same pass (:func:`~emdamper.simulation.signals.check_time`'s
        rule).

    Returns
    -------
    Y : numpy.ndarray
        Shape ``(batch, len(names), K)``, in each output's unit.
    problems : int
        0 when the records passed the checks of the pass; otherwise 1 when a
        speed is not finite, plus 2 when a step of ``time`` is not uniform
        (then ``Y`` is not to be used: the caller reports the first bad
        sample with its own checks).

    """
    from emdamper.simulation._kernels import linear_outputs

    index = [plant.outputs.index(name) for name in names]
    devices = math.prod(plant.C.shape[:-2])
    C = np.ascontiguousarray(plant.C[..., index, :].reshape(devices, len(index), plant.n_states))
    d = np.ascontiguousarray(plant.D[..., index, 0].reshape(devices, len(index)))
    V = np.ascontiguousarray(speed)  # (records, samples)
    Y = np.empty((len(device), len(index), V.shape[1]))
    Phi, G_u, G_d = discrete.flat()
    g_u, g_d = np.ascontiguousarray(G_u[..., 0]), np.ascontiguousarray(G_d[..., 0])
    t = np.ascontiguousarray(time, dtype=float)
    status = np.empty(len(device), dtype=np.int64)
    linear_outputs(
        Phi, g_u, g_d, C, d, V, hold == "foh", x0, device, record, t, UNIFORM_TOLERANCE, status, Y
    )
    return Y, int(np.bitwise_or.reduce(status, initial=0))


def run_nonlinear(
    discrete: Discrete,
    plant: Plant,
    U: Array,
    hold: str,
    x0: Array,
    device: Index,
    record: Index,
    c_a: float,
    closure: str,
    limits: Limits,
    progress: Progress,
    law_state: Array | None = None,
    v_eq: int | Sequence[int] = 1,
) -> tuple[Array, Array, Array]:
    """States, applied inputs and their per-step slopes under the nonlinear engine.

    The law is the absorber's ``F_cmd - c_a v`` (closure ``free-end``) or
    ``F_cmd - c_a v_eq`` (``machine``), for a plant with the input columns
    ``[v, F_a, F_f]``. For a vehicle, ``law_state`` replaces it and the
    plant's input columns are the external ones followed by each machine's
    ``[F_a, F_f]``.

    Parameters
    ----------
    discrete : Discrete
        The sampled plant, its law left out (``F_a`` an input).
    plant : Plant
        The plant itself (its number of states).
    U : numpy.ndarray
        Input records, shape ``(records, K, q)``: the external inputs, and
        for the absorber its force command [N] in column 1.
    hold : {"foh", "zoh"}
        How the external inputs are held between samples.
    x0 : numpy.ndarray
        Initial state of each batch row, shape ``(batch, n)``.
    device, record : numpy.ndarray of int
        Per batch row, the device and the input record it pairs.
    c_a : float
        Damping-law gain [N s/m] of the absorber's law.
    closure : {"free-end", "machine"}
        The speed the absorber's law feeds back.
    limits : Limits
        The force, power and friction limits of every machine.
    progress : callable or None
        Called with the completed fraction (0 to 1).
    law_state : numpy.ndarray, optional
        A vehicle's laws: per machine, the row over the states whose product
        with the state is the force it asks for, shape ``(m, n)``.
    v_eq : int or sequence of int
        The index of each machine's ``v_eq`` state, where its power limit
        and friction act.

    Returns
    -------
    X : numpy.ndarray
        States, shape ``(batch, K, n)``.
    inputs, slopes : numpy.ndarray
        The inputs actually applied and their changes over each step, shape
        ``(batch, K, q)``.

    """
    from emdamper.simulation._kernels import nonlinear_states

    Phi, G_u, G_d = discrete.flat()
    batch, samples, q = len(device), U.shape[1], U.shape[2]
    n = plant.n_states
    rows = Phi.shape[0]
    # The kernel's index type (numpy's default integer on 64-bit Linux too).
    machines = np.atleast_1d(np.asarray(v_eq, dtype=np.int64))  # pragma: no mutate
    m = machines.size
    state = np.zeros((rows, m, n))
    inputs_row = np.zeros((rows, m, q))
    if law_state is not None:
        state[:] = law_state  # (m, n): one row per machine, broadcast to every device
    else:
        # The absorber: its command F_cmd is sampled in column 1.
        inputs_row[:, 0, 1] = 1.0
        if closure == "free-end":
            inputs_row[:, 0, 0] = -c_a
        else:
            state[:, 0, 1] = -c_a
    X = np.empty((batch, samples, n))
    inputs = np.empty((batch, samples, q))
    slopes = np.empty((batch, samples, q))
    for block, times, done in segments(batch, samples):
        start = X[block, times.start] if times.start else x0[block]
        nonlinear_states(
            Phi,
            G_u,
            G_d,
            U[:, times],
            hold == "foh",
            np.ascontiguousarray(start),
            device[block],
            record[block],
            state,
            inputs_row,
            machines,
            limits.force,
            limits.power,
            limits.semi_active,
            limits.coulomb,
            limits.coulomb_speed,
            X[block, times],
            inputs[block, times],
            slopes[block, times],
        )
        if progress is not None:
            progress(done)
    return X, inputs, slopes
