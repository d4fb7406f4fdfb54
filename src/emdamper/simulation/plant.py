"""The absorber as a linear plant for time simulation, with its energy bookkeeping.

The state-space form and the power balance of the generalized model. The plant extends
:func:`emdamper.network.state_space` with what a simulation needs:

* the input vector ``u = [v, F_in, F_f]``: the free-end speed [m/s], the
  force input [N] (the actuator force of an ideal source, or the reference
  of a current loop) and an extra force on the equivalent mass [N] (Coulomb
  friction in the nonlinear engine);
* optionally a machine state (:mod:`emdamper.machine`): the force of a
  current-controlled machine, or the current of a shunted one;
* output rows (``F``, ``F_a``, ``v1``, ...), all linear in ``w = [x; u]``;
* every power term of the balance as a quadratic form ``p = w^T Q w``, and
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
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from emdamper.device import Device, as_parameters
from emdamper.errors import InputError
from emdamper.machine import Machine
from emdamper.network import Closure, check_closure, check_gain
from emdamper.parameters import Parameters, validate_non_negative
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
        """The ``C`` and ``D`` rows of one output.

        Parameters
        ----------
        name : str
            One of ``outputs``.

        Returns
        -------
        C, D : numpy.ndarray
            Shapes ``(..., n)`` and ``(..., 3)``: the output is ``C x + D u``.

        """
        index = self.outputs.index(name)
        return self.C[..., index, :], self.D[..., index, :]


def build_plant(
    params: Parameters | Device,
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
    params : Parameters or Device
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

    Returns
    -------
    Plant
        States ``delta`` [m], ``v_eq`` [m/s] (and the machine's), inputs
        ``[v, F_in, F_f]``, the outputs, the stored energy and every power
        term with its sign in the balance.

    Raises
    ------
    InputError
        For an unknown mode, a mode without its machine, a shunt with a
        damping law or without ``R_ext``.

    """
    params = as_parameters(params)
    check_closure(closure)
    gain = float(check_gain(c_a))
    _check_mode(mode, machine, gain, R_ext)
    shape = params.shape
    m, c_eq, c_m, k, g = (
        np.broadcast_to(np.asarray(x, dtype=float), shape)
        for x in (params.m_eq, params.c_eq, params.c_m, params.k_m, params.inverse_c_1)
    )
    a = 1.0 / (1.0 + g * c_m)
    b = g * k * a
    extra = {"ideal": [], "current": ["F_a"], "shunt": ["current"]}[mode]
    states = ("delta", "v_eq", *extra)
    n = len(states)
    build = _Build((*shape, n + 3), [(0, 0.5 * k), (1, 0.5 * m)])  # rows over w = [x; u]

    # Linear functionals of w for the quantities everything else is built from.
    V, F_IN, F_F = n, n + 1, n + 2
    delta, v_eq, v, friction = build.unit(0), build.unit(1), build.unit(V), build.unit(F_F)
    delta_rate = build.row()  # delta' = a (v - v_eq) - b delta
    delta_rate[..., V], delta_rate[..., 1], delta_rate[..., 0] = a, -a, -b
    spring_force = build.row()  # a (k delta + c_m (v - v_eq)), the force through the compliance
    spring_force[..., 0], spring_force[..., V], spring_force[..., 1] = a * k, a * c_m, -a * c_m
    force = -spring_force  # F, the force on the suspension
    # The force the machine is asked for, on the equivalent mass.
    law = build.unit(F_IN)
    if fold_law and mode != "shunt":
        law[..., V if closure == "free-end" else 1] -= gain

    # Equations of motion, row by row in w; the machine adds its own state.
    rate = np.zeros((*shape, n, n + 3))
    rate[..., 0, :] = delta_rate
    actuator = law if mode == "ideal" else _machine(build, mode, machine, R_ext, law, v_eq, rate)
    rate[..., 1, :] = (actuator + friction + spring_force - c_eq[..., None] * v_eq) / m[..., None]

    build.add("suspension", QuadraticForm.product(force, v, -1.0), 1.0)
    build.add("machine", QuadraticForm.product(actuator, v_eq), 1.0)
    build.add("friction", QuadraticForm.product(friction, v_eq), 1.0)
    build.add("dissipated_eq", QuadraticForm.product(v_eq, v_eq, c_eq), -1.0)
    # c_1 (v1 - v_eq)^2 written in g: c_1 ((1 - a)(v - v_eq) + b delta)^2
    # = g a^2 (c_m (v - v_eq) + k delta)^2, exactly 0 for a rigid device.
    leak = spring_force  # a (c_m (v - v_eq) + k delta)
    build.add("dissipated_leakage", QuadraticForm.product(leak, leak, g), -1.0)
    build.add("dissipated_compliance", QuadraticForm.product(delta_rate, delta_rate, c_m), -1.0)
    outputs = {
        "F": force,
        "F_a": actuator,
        "v1": v - delta_rate,
        "delta": delta,
        "v_eq": v_eq,
        **build.outputs,
    }
    stored = np.zeros((*shape, n, n))
    for index, weight in build.stored:
        stored[..., index, index] = weight
    # dE/dt = 2 x^T S x' = sum_i 2 S_ii x_i (R_i . w) with x' = R w: reported
    # (weight 0), since it is the left-hand side of the balance.
    rates = [
        QuadraticForm.product(np.eye(n + 3)[i], rate[..., i, :], 2.0 * weight)
        for i, weight in build.stored
    ]
    build.add("stored_rate", sum(rates[1:], rates[0]), 0.0)
    return Plant(
        A=np.ascontiguousarray(rate[..., :n]),
        B=np.ascontiguousarray(rate[..., n:]),
        C=np.stack([o[..., :n] for o in outputs.values()], axis=-2),
        D=np.stack([o[..., n:] for o in outputs.values()], axis=-2),
        states=states,
        outputs=tuple(outputs),
        stored=stored,
        forms=build.forms,
        balance=build.balance,
    )


def _check_mode(mode: str, machine: Machine | None, gain: float, R_ext: float | None) -> None:
    if mode not in MODES:
        raise InputError(f"mode = {mode!r} is not allowed: mode must be one of {', '.join(MODES)}")
    if mode != "ideal" and machine is None:
        raise InputError(f"mode = {mode!r} needs a machine description")
    if mode == "shunt" and gain != 0.0:
        raise InputError(
            f"c_a = {gain!r} N s/m is not allowed with a shunted machine: the shunt is the law"
        )
    if mode == "shunt" and R_ext is None:
        raise InputError("mode = 'shunt' needs R_ext [ohm]")
    if R_ext is not None:
        # A short circuit (0 ohm) is a shunt too; negative or NaN is no resistor.
        validate_non_negative("R_ext", R_ext, "ohm")
        if mode != "shunt":
            raise InputError(
                f"R_ext = {R_ext!r} ohm is not allowed with mode = {mode!r}: "
                "only a shunted machine has an external resistance"
            )


@dataclass
class _Build:
    """What the assembly of a plant gathers: rows over ``w``, power forms, stored energy."""

    row_shape: tuple[int, ...]  # (..., n + 3): one row over w = [x; u] per device
    stored: list[tuple[int, Any]]  # (state, weight of its square in the stored energy)
    forms: dict[str, QuadraticForm] = field(default_factory=dict)
    balance: dict[str, float] = field(default_factory=dict)
    outputs: dict[str, Array] = field(default_factory=dict)

    def row(self) -> Array:
        return np.zeros(self.row_shape)

    def unit(self, index: int) -> Array:
        row = self.row()
        row[..., index] = 1.0
        return row

    def add(self, name: str, form: QuadraticForm, sign: float) -> None:
        self.forms[name], self.balance[name] = form, sign


def _machine(
    build: _Build,
    mode: str,
    machine: Machine | None,
    R_ext: float | None,
    law: Array,
    v_eq: Array,
    rate: Array,
) -> Array:
    """The machine's state, rate row, outputs and powers; returns its force on the mass.

    ``current``: the force follows the law's request through the current
    loop; ``shunt``: the winding's current, driven by the EMF through
    ``R + R_ext`` and ``L``, brakes the mass.
    """
    assert machine is not None and rate.shape[-2] >= 3
    state = rate.shape[-2] - 1
    product = QuadraticForm.product
    if mode == "current":
        actuator = build.unit(state)
        rate[..., state, :] = machine.loop_rate * (law - actuator)
        current = actuator / machine.force_constant
        current_rate = rate[..., state, :] / machine.force_constant
        voltage = machine.R * current + machine.L * current_rate + machine.emf_constant * v_eq
        build.outputs.update(current=current, voltage=voltage)
        # Reported, not in the balance: the supply is outside the mechanics.
        build.add("copper", product(current, current, machine.R), 0.0)
        build.add("electrical_input", product(voltage, current), 0.0)
        return actuator
    assert R_ext is not None
    current = build.unit(state)
    emf = machine.emf_constant * v_eq
    rate[..., state, :] = (emf - (machine.R + R_ext) * current) / machine.L
    build.outputs.update(current=current, voltage=R_ext * current)
    build.add("electromotive", product(emf, current), 1.0)
    build.add("copper", product(current, current, machine.R), -1.0)
    build.add("harvested", product(current, current, R_ext), -1.0)
    build.stored.append((state, 0.5 * machine.L))
    return -machine.force_constant * current
