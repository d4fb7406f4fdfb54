"""The absorber as a linear plant for time simulation, with its energy bookkeeping.

``MODEL.md``, "A state-space form" and "Power". The plant extends
:func:`emdamper.network.state_space` with what a simulation needs:

* the input vector ``u = [v, F_in, F_f]``: the free-end speed [m/s], the
  force input [N] (the actuator force of an ideal source, or the reference
  of a current loop) and an extra force on the equivalent mass [N] (Coulomb
  friction in the nonlinear engine);
* optionally a machine state (:mod:`emdamper.machine`): the force of a
  current-controlled machine, or the current of a shunted one;
* output rows (``F``, ``F_a``, ``v1``, ...), all linear in ``w = [x; u]``;
* every power term of ``MODEL.md`` as a quadratic form ``p = w^T Q w``, and
  the stored energy ``E = x^T S x``, with the signs in which they balance:
  ``dE/dt = sum_j sign_j p_j``.

The damping law ``F_a = F_cmd - c_a v`` (free-end closure) or
``F_a = F_cmd - c_a v_eq`` (machine closure) can be folded into the plant,
which is then linear in ``[v, F_cmd, F_f]``; the nonlinear engine leaves it
out and computes ``F_in`` itself at every step. As in
:mod:`emdamper.network`, ``c_1`` enters only as ``g = 1/c_1`` (exactly 0 when
rigid).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from emdamper.errors import InputError
from emdamper.machine import Machine
from emdamper.network import Closure, check_closure, check_gain
from emdamper.parameters import Parameters
from emdamper.simulation.forms import QuadraticForm

__all__ = ["INPUTS", "MODES", "Plant", "build_plant"]

Array = NDArray[np.float64]

#: The plant's inputs, in order.
INPUTS: tuple[str, ...] = ("v", "F_in", "F_f")

#: How the machine is represented: an ideal force source, a current loop of
#: finite bandwidth, or a machine shunted by a resistance.
MODES: tuple[str, ...] = ("ideal", "current", "shunt")


@dataclass(frozen=True)
class Plant:
    """A linear plant ``x' = A x + B u``, outputs ``y = C x + D u``, and its energies.

    Leading axes of every matrix index devices.

    Attributes
    ----------
    A, B, C, D : numpy.ndarray
        Shapes ``(..., n, n)``, ``(..., n, 3)``, ``(..., p, n)``, ``(..., p, 3)``.
    states, outputs : tuple of str
        Names of the states and of the output rows.
    stored : numpy.ndarray
        ``S``, shape ``(..., n, n)``: stored energy ``x^T S x`` [J].
    forms : dict of str to QuadraticForm
        Power terms [W] as quadratic forms in ``w`` (:mod:`emdamper.simulation.forms`);
        :attr:`powers` gives their matrices.
    balance : dict of str to float
        The sign of each power term in ``dE/dt`` (0 for terms that are only
        reported, such as the electrical input of a current-loop drive).

    """

    A: Array
    B: Array
    C: Array
    D: Array
    states: tuple[str, ...]
    outputs: tuple[str, ...]
    stored: Array
    forms: dict[str, QuadraticForm]
    balance: dict[str, float]

    @functools.cached_property
    def powers(self) -> dict[str, Array]:
        """Power terms [W] as symmetric ``(..., n + 3, n + 3)`` matrices in ``w``."""
        return {name: form.matrix() for name, form in self.forms.items()}

    @property
    def n_states(self) -> int:
        """Number of states."""
        return int(self.A.shape[-1])

    def output(self, name: str) -> tuple[Array, Array]:
        """The ``C`` and ``D`` rows of one output."""
        index = self.outputs.index(name)
        return self.C[..., index, :], self.D[..., index, :]


def build_plant(
    params: Parameters,
    c_a: float = 0.0,
    closure: Closure = "free-end",
    machine: Machine | None = None,
    mode: str = "ideal",
    fold_law: bool = True,
    R_ext: float | None = None,
) -> Plant:
    """Assemble the plant of one device or a family.

    Parameters
    ----------
    params : Parameters
        The device(s).
    c_a : float
        Damping-law gain [N s/m], folded in when ``fold_law`` is true.
    closure : {"free-end", "machine"}
        The speed the damping law feeds back.
    machine : Machine, optional
        Needed for ``mode="current"`` and ``mode="shunt"``.
    mode : {"ideal", "current", "shunt"}
        ``ideal``: ``F_a = F_in``. ``current``: ``F_a`` follows ``F_in``
        through a first-order current loop of the machine's bandwidth.
        ``shunt``: the machine's terminals are closed on ``R_ext``; ``F_in``
        is unused and no damping law applies.
    fold_law : bool
        Fold ``F_a = F_cmd - c_a (v or v_eq)`` into the plant (linear
        simulation); otherwise ``F_in`` is the force itself.
    R_ext : float, optional
        External resistance [ohm] of the shunt mode.

    """
    check_closure(closure)
    gain = float(check_gain(c_a))
    if mode not in MODES:
        raise InputError(f"mode = {mode!r} is not allowed: mode must be one of {', '.join(MODES)}")
    if mode != "ideal" and machine is None:
        raise InputError(f"mode = {mode!r} needs a machine description")
    if mode == "shunt" and gain != 0.0:
        raise InputError(
            f"c_a = {gain!r} N s/m is not allowed with a shunted machine: the shunt is the law"
        )
    g = params.inverse_c_1
    shape = params.shape
    m, c_eq, c_m, k = (
        np.broadcast_to(np.asarray(x, dtype=float), shape)
        for x in (params.m_eq, params.c_eq, params.c_m, params.k_m)
    )
    g = np.broadcast_to(np.asarray(g, dtype=float), shape)
    a = 1.0 / (1.0 + g * c_m)
    b = g * k * a
    extra = {"ideal": [], "current": ["F_a"], "shunt": ["current"]}[mode]
    states = ("delta", "v_eq", *extra)
    n = len(states)
    size = n + 3  # w = [x; u]
    zero = np.zeros(shape)

    def row() -> Array:
        return np.zeros((*shape, size))

    # Linear functionals of w for the quantities everything else is built from.
    V, F_IN, F_F = n, n + 1, n + 2
    delta, v_eq, v = row(), row(), row()
    delta[..., 0], v_eq[..., 1], v[..., V] = 1.0, 1.0, 1.0
    delta_rate = row()  # delta' = a (v - v_eq) - b delta
    delta_rate[..., V], delta_rate[..., 1], delta_rate[..., 0] = a, -a, -b
    spring_force = row()  # a (k delta + c_m (v - v_eq)), the force through the compliance
    spring_force[..., 0], spring_force[..., V], spring_force[..., 1] = a * k, a * c_m, -a * c_m
    force = -spring_force  # F, MODEL.md
    v1 = v - delta_rate

    # The force the machine applies to the equivalent mass.
    law = row()
    if fold_law and mode != "shunt":
        law[..., F_IN] = 1.0
        law[..., V if closure == "free-end" else 1] -= gain
    else:
        law[..., F_IN] = 1.0
    forms: dict[str, QuadraticForm] = {}
    balance: dict[str, float] = {}
    product = QuadraticForm.product
    outputs: dict[str, Array] = {}
    stored_rows: list[tuple[int, Any]] = [(0, 0.5 * k), (1, 0.5 * m)]
    machine_state = n - 1
    if mode == "ideal":
        actuator = law
    elif mode == "current":
        assert machine is not None
        actuator = row()
        actuator[..., machine_state] = 1.0
    else:
        assert machine is not None
        actuator = row()
        actuator[..., machine_state] = -machine.force_constant
    friction = row()
    friction[..., F_F] = 1.0

    # Equations of motion, row by row in w.
    rate = np.zeros((*shape, n, size))
    rate[..., 0, :] = delta_rate
    rate[..., 1, :] = (actuator + friction + spring_force - c_eq[..., None] * v_eq) / m[..., None]
    if mode == "current":
        assert machine is not None
        loop = machine.loop_rate  # 1 / time constant [1/s]
        rate[..., machine_state, :] = loop * (law - actuator)
        current = actuator / machine.force_constant
        current_rate = rate[..., machine_state, :] / machine.force_constant
        voltage = machine.R * current + machine.L * current_rate + machine.emf_constant * v_eq
        outputs["current"], outputs["voltage"] = current, voltage
        forms["copper"] = product(current, current, machine.R)
        forms["electrical_input"] = product(voltage, current)
        balance.update(copper=0.0, electrical_input=0.0)
    elif mode == "shunt":
        assert machine is not None
        if R_ext is None:
            raise InputError("mode = 'shunt' needs R_ext [ohm]")
        current = row()
        current[..., machine_state] = 1.0
        emf = machine.emf_constant * v_eq
        rate[..., machine_state, :] = (emf - (machine.R + R_ext) * current) / machine.L
        outputs["current"], outputs["voltage"] = current, R_ext * current
        forms["electromotive"] = product(emf, current)
        forms["copper"] = product(current, current, machine.R)
        forms["harvested"] = product(current, current, R_ext)
        balance.update(electromotive=1.0, copper=-1.0, harvested=-1.0)
        stored_rows.append((machine_state, 0.5 * machine.L))

    forms["suspension"] = product(force, v, -1.0)
    forms["machine"] = product(actuator, v_eq)
    forms["friction"] = product(friction, v_eq)
    forms["dissipated_eq"] = product(v_eq, v_eq, c_eq)
    # c_1 (v1 - v_eq)^2 written in g: c_1 ((1 - a)(v - v_eq) + b delta)^2
    # = g a^2 (c_m (v - v_eq) + k delta)^2, exactly 0 for a rigid device.
    leak = spring_force  # a (c_m (v - v_eq) + k delta)
    forms["dissipated_leakage"] = product(leak, leak, g)
    forms["dissipated_compliance"] = product(delta_rate, delta_rate, c_m)
    balance.update(
        suspension=1.0,
        machine=1.0,
        friction=1.0,
        dissipated_eq=-1.0,
        dissipated_leakage=-1.0,
        dissipated_compliance=-1.0,
    )

    outputs = {
        "F": force,
        "F_a": actuator,
        "v1": v1,
        "delta": delta,
        "v_eq": v_eq,
        **outputs,
    }
    C = np.stack([o[..., :n] for o in outputs.values()], axis=-2)
    D = np.stack([o[..., n:] for o in outputs.values()], axis=-2)
    stored = np.zeros((*shape, n, n))
    for index, weight in stored_rows:
        stored[..., index, index] = weight
    del zero
    # dE/dt = 2 x^T S x' = sum_i 2 S_ii x_i (R_i . w) with x' = R w: reported
    # (weight 0), since it is the left-hand side of the balance.
    rates = [product(np.eye(size)[i], rate[..., i, :], 2.0 * weight) for i, weight in stored_rows]
    forms["stored_rate"] = sum(rates[1:], rates[0])
    balance["stored_rate"] = 0.0
    return Plant(
        A=np.ascontiguousarray(rate[..., :n]),
        B=np.ascontiguousarray(rate[..., n:]),
        C=C,
        D=D,
        states=states,
        outputs=tuple(outputs),
        stored=stored,
        forms=forms,
        balance=balance,
    )
