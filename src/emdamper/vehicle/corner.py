"""A force element between a body mount and a wheel, coupled into a vehicle's state.

Every car model (:mod:`~emdamper.vehicle.quarter_car`,
:mod:`~emdamper.vehicle.half_car`) is assembled from corners: a body mount
and a wheel whose speeds are rows over the car's state, and between them
nothing (the passive damper only), an ideal actuator, or an absorber whose
own states (:mod:`emdamper.simulation.plant`) join the car's. :func:`couple`
turns the element and its law into rows over the full state: its equations,
its force on the body, the force its machine applies and its power forms.
For a run with limited machines (:class:`~emdamper.vehicle.loop.OpenLoop`)
it also keeps the open form, with the machine force and the friction left
as inputs.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from emdamper.errors import InputError
from emdamper.machine import Machine
from emdamper.parameters import Parameters
from emdamper.simulation.forms import QuadraticForm
from emdamper.simulation.plant import Plant, build_plant
from emdamper.vehicle.loop import Commands, Law, OpenLoop

#: The absorber's mechanical losses, by the names of its plant's power forms.
MECHANICAL_LOSSES = ("dissipated_eq", "dissipated_leakage", "dissipated_compliance")

__all__ = [
    "MECHANICAL_LOSSES",
    "Corner",
    "LimitedCorner",
    "build_commands",
    "build_open_loop",
    "couple",
    "element_plant",
    "law_row",
    "open_car",
    "pick",
]

Array = NDArray[np.float64]


def law_row(law: Law, body: Array, wheel: Array, v_eq_index: int | None) -> Array:
    """The force the law asks for, as a row over the state.

    Parameters
    ----------
    law : Law
        The law.
    body, wheel : numpy.ndarray
        Rows of the body's speed at the mount and of the wheel's speed.
    v_eq_index : int or None
        The absorber's ``v_eq`` state, for the machine-speed closure.

    Returns
    -------
    numpy.ndarray
        The row [N per unit state]: its product with the state is the force
        asked for, upward on the body.

    Raises
    ------
    InputError
        For the machine-speed closure without an absorber.

    """
    if law.row is not None:
        if len(law.row) != body.size:
            raise InputError(
                f"a feedback row of {len(law.row)} entries is not allowed here: "
                f"this model has {body.size} states"
            )
        return np.array(law.row)
    c = law.gain
    if law.kind == "viscous" and law.closure == "machine":
        if v_eq_index is None:
            raise InputError("the machine-speed closure needs an absorber (it feeds back v_eq)")
        row = np.zeros_like(body)
        row[v_eq_index] = -c
        return row
    blend = {"viscous": (1.0, 1.0), "skyhook": (1.0, 0.0), "groundhook": (0.0, 1.0)}
    on_body, on_wheel = blend.get(law.kind, (law.alpha, 1.0 - law.alpha))
    return np.asarray(-c * (on_body * body - on_wheel * wheel))


@dataclass(frozen=True)
class Corner:
    """A force element between a body mount and a wheel, as rows over the car's state ``x``.

    Attributes
    ----------
    rows : numpy.ndarray or None
        The element's own equations, ``(..., na, n)``; None when it has no
        states (nothing, or an ideal actuator).
    force : numpy.ndarray
        Its force on the body [N per unit state], ``(..., n)``.
    actuator : numpy.ndarray
        The force its machine applies [N per unit state], ``(..., n)``.
    forms : dict of str to QuadraticForm
        Its mechanical dissipations [W] (internal friction, leakage,
        compliance), in ``x``.
    harvest : QuadraticForm or None
        What its machine (or an ideal actuator) takes from the mechanics
        [W]: ``-F_a v_eq`` (``-F v`` for an ideal actuator).
    electrical : dict of str to QuadraticForm
        With a machine model, where that power goes: ``copper`` (the
        winding's loss) and ``load`` (into ``R_ext``, or back to the
        supply of a current loop; negative when drawn from it) [W].
    open_rows, open_inputs : numpy.ndarray or None
        The equations with the machine force ``F_in`` and the friction
        ``F_f`` left as inputs (the law not folded in): rows over ``x``
        ``(..., na, n)`` and over ``(F_in, F_f)`` ``(..., na, 2)``; one
        device only.
    open_force, open_force_inputs : numpy.ndarray or None
        Its force on the body in that open form, over ``x`` and over
        ``(F_in, F_f)``.
    open_actuator, open_actuator_inputs : numpy.ndarray or None
        The machine's force in that open form.
    law : numpy.ndarray or None
        The force the law asks for [N per unit state], ``(n,)``.

    """

    rows: Array | None
    force: Array
    actuator: Array
    forms: dict[str, QuadraticForm]
    harvest: QuadraticForm | None
    electrical: dict[str, QuadraticForm] = dataclasses.field(default_factory=dict)
    open_rows: Array | None = None
    open_inputs: Array | None = None
    open_force: Array | None = None
    open_force_inputs: Array | None = None
    open_actuator: Array | None = None
    open_actuator_inputs: Array | None = None
    law: Array | None = None


def couple(
    element: Parameters | str | None,
    law: Law,
    body: Array,
    wheel: Array,
    offset: int,
    plant: Plant | None,
    mode: str,
) -> Corner:
    """Couple one element (``plant`` when it is an absorber) into the state at ``offset``.

    Parameters
    ----------
    element : Parameters, "ideal" or None
        The force element between the body mount and the wheel.
    law : Law
        Its control law.
    body, wheel : numpy.ndarray
        Rows over the car's state of the mount's and the wheel's speeds
        [m/s per unit state].
    offset : int
        Index of the element's first state in the car's state.
    plant : Plant or None
        The absorber's open plant (:func:`element_plant`).
    mode : {"ideal", "current", "shunt"}
        How the machine is represented.

    Returns
    -------
    Corner
        The element's equations, its force on the body [N], its machine's
        force, its power forms and (one device) its open form.

    """
    n = body.size
    v_row = body - wheel  # the free-end speed v = body - wheel
    if element is None:
        if law.gain != 0 or law.row is not None:
            raise InputError(
                f"law = {law.kind} with gain {law.gain} N s/m needs a force element: "
                "give 'ideal' or a device, not None"
            )
        return Corner(None, np.zeros(n), np.zeros(n), {}, None)
    if plant is None:  # an ideal actuator, which takes -F v
        force = law_row(law, body, wheel, None)
        return Corner(None, force, force, {}, QuadraticForm.product(force, v_row, -1.0))
    na = plant.n_states
    asked = law_row(law, body, wheel, offset + 1)
    # w_a = [x_a; v; F_in; F_f] = T x
    T = np.zeros((na + 3, n))
    T[:na, offset : offset + na] = np.eye(na)
    T[na] = v_row
    if mode != "shunt":  # pragma: no mutate (a shunted machine has no F_in column to take it)
        T[na + 1] = asked
    equations = np.concatenate([plant.A, plant.B], axis=-1)
    C_F, D_F = plant.output("F")
    C_A, D_A = plant.output("F_a")
    F_row, A_row = np.concatenate([C_F, D_F], axis=-1), np.concatenate([C_A, D_A], axis=-1)
    forms = {name: plant.forms[name].substituted(T) for name in MECHANICAL_LOSSES}
    # The machine takes -F_a v_eq from the mechanics; with a machine model it
    # goes into the copper and the load (R_ext, or back to the supply).
    harvest = -plant.forms["machine"].substituted(T)
    electrical = {}
    if mode != "ideal":
        electrical["copper"] = plant.forms["copper"].substituted(T)
        load = plant.forms["harvested"] if mode == "shunt" else -plant.forms["electrical_input"]
        electrical["load"] = load.substituted(T)
    corner = Corner(
        _times(equations, T), _times(F_row, T), _times(A_row, T), forms, harvest, electrical
    )
    # A sweep: limited runs (the open form) take one device, and the car
    # builds no open loop for it, so this only saves the work.
    if plant.A.ndim > 2:  # pragma: no mutate (the open form of a sweep would go unused)
        return corner
    # Open form: F_in and F_f are inputs; T_open maps x, T_in maps (F_in, F_f).
    T_open = T.copy()
    T_open[na + 1] = 0.0
    T_in = np.zeros((na + 3, 2))
    T_in[na + 1, 0], T_in[na + 2, 1] = 1.0, 1.0
    return dataclasses.replace(
        corner,
        open_rows=equations @ T_open,
        open_inputs=equations @ T_in,
        open_force=F_row @ T_open,
        open_force_inputs=F_row @ T_in,
        open_actuator=A_row @ T_open,
        open_actuator_inputs=A_row @ T_in,
        law=asked,
    )


def _command_input(
    corner: Corner, offset: int, direction: Array
) -> tuple[Array, float, float] | None:
    """How the force a corner's law asks for enters the loop, for controller design.

    Parameters
    ----------
    corner : Corner
        The corner (one design).
    offset : int
        Index of its element's first state.
    direction : numpy.ndarray
        How a unit force between its mount and wheel enters ``x'`` [1/kg].

    Returns
    -------
    tuple or None
        ``(column, force, actuator)``: the column [per N] by which the
        command enters ``x'``, and its direct terms [N/N] in the force on the
        body and in the machine's force; None for a corner with no element
        (nothing to command) or in a sweep (which keeps no open form).

    """
    if corner.harvest is None:
        return None
    if corner.rows is None:  # an ideal actuator applies the command itself
        return direction.copy(), 1.0, 1.0
    if corner.open_inputs is None:
        return None
    assert corner.open_force_inputs is not None
    assert corner.open_actuator_inputs is not None
    column = np.zeros(direction.size)
    column[offset : offset + corner.open_inputs.shape[-2]] = corner.open_inputs[:, 0]
    # (the force on the suspension has no direct term in either force input:
    # both act on the absorber's mass)
    force = float(corner.open_force_inputs[0])  # pragma: no mutate
    return column, force, float(corner.open_actuator_inputs[0])


def build_commands(
    corners: list[tuple[Corner, int, Array, str]],
    outputs: dict[str, tuple[Array, Array]],
    accelerations: dict[str, int],
) -> Commands | None:
    """The :class:`~emdamper.vehicle.loop.Commands` of a car's corners (one design).

    Parameters
    ----------
    corners : list of (Corner, int, numpy.ndarray, str)
        Each corner with its element's first state, the direction in which
        its force enters ``x'`` and its signals' suffix (``""``, ``"_rear"``).
    outputs : dict
        The car's outputs (their names get a direct term each).
    accelerations : dict of str to int
        The outputs that are rows of the equations, by the state whose
        derivative they are: the commands reach them through ``B``.

    Returns
    -------
    Commands or None
        None when no corner takes a command.

    """
    names, columns, direct = [], [], []
    for corner, offset, direction, suffix in corners:
        command = _command_input(corner, offset, direction)
        if command is not None:
            names.append("command" + suffix)
            columns.append(command[0])
            direct.append(
                {"absorber_force" + suffix: command[1], "actuator_force" + suffix: command[2]}
            )
    if not names:
        return None
    B = np.stack(columns, axis=-1)  # pragma: no mutate (1-D columns: axis 1 is axis -1)
    terms = {name: np.zeros(len(names)) for name in outputs}
    for name, state in accelerations.items():
        terms[name] = B[state].copy()
    for j, own in enumerate(direct):
        for name, value in own.items():
            terms[name][j] = value
    return Commands(names=tuple(names), B=B, outputs=terms)


def _times(X: Array, T: Array) -> Array:
    """``X @ T`` for a stack ``X`` (..., k) and one ``T`` (k, n), as a single product."""
    rows = X.reshape(-1, X.shape[-1])  # pragma: no mutate (numpy reads any size < 0 as -1)
    return (rows @ T).reshape(*X.shape[:-1], T.shape[1])


def element_plant(
    element: Parameters | str | None, machine: Machine | None, mode: str, R_ext: float | None
) -> Plant | None:
    """The absorber's plant for a corner, or None for no element and an ideal actuator.

    Parameters
    ----------
    element : Parameters, "ideal" or None
        The force element.
    machine : Machine or None
        The absorber's machine, for ``mode`` ``"current"`` or ``"shunt"``.
    mode : {"ideal", "current", "shunt"}
        How the machine is represented (:mod:`emdamper.simulation.plant`).
    R_ext : float or None
        Shunt resistance [ohm].

    Returns
    -------
    Plant or None
        The absorber's open plant (its law left out), None without one.

    Raises
    ------
    InputError
        For an element that is none of these.

    """
    if isinstance(element, str) and element != "ideal":
        raise InputError(f"element {element!r} is not allowed: use None, 'ideal' or Parameters")
    if element is not None and not isinstance(element, str | Parameters):
        raise InputError(
            f"element must be None, 'ideal', Parameters or a Device, got {type(element).__name__}"
        )
    if isinstance(element, Parameters):
        # No law in the plant (c_a = 0): F_in stays the force the car's law asks for.
        return build_plant(element, machine=machine, mode=mode, R_ext=R_ext)
    return None


@dataclass(frozen=True)
class LimitedCorner:
    """A corner whose machine a limited run steps: where it sits and where it pushes.

    Attributes
    ----------
    corner : Corner
        The corner.
    offset : int
        Index of its first state in the car's state.
    direction : numpy.ndarray
        How a unit force of it enters ``x'`` [1/kg per N], ``(n,)``: up on
        the body, down on the wheel.
    suffix : str
        Its signals' suffix: ``""`` (front or single), ``"_rear"``.

    """

    corner: Corner
    offset: int
    direction: Array
    suffix: str


def _open_form(closed: Array, B: Array, limited: list[LimitedCorner]) -> tuple[Array, Array]:
    """``A`` and ``B`` of :class:`OpenLoop` from the closed loop (law folded in).

    Each limited corner's equations are replaced by their open form, and its
    force on body and wheel by the open force, whose ``F_in``, ``F_f``
    columns follow the road columns.
    """
    n, k = B.shape
    A = closed.copy()
    Bo = np.zeros((n, k + 2 * len(limited)))
    Bo[:, :k] = B
    for a, item in enumerate(limited):
        c = item.corner
        assert c.open_rows is not None
        assert c.open_inputs is not None
        # The absorber's force on the body has no direct term in F_in or F_f
        # (both act on m_eq, and reach F through the states), so opening the
        # law changes the absorber's own equations only, not the car's rows.
        assert not np.any(c.open_force_inputs)  # pragma: no mutate (an invariant: never fires)
        start = k + 2 * a
        rows = slice(item.offset, item.offset + c.open_rows.shape[-2])
        A[rows] = c.open_rows
        Bo[rows, start : start + 2] = c.open_inputs
    return A, Bo


def _open_forces(limited: list[LimitedCorner], width: int, k: int) -> dict[str, Any]:
    """The absorber and actuator forces of the limited corners, as open outputs."""
    outputs = {}
    for a, item in enumerate(limited):
        c = item.corner
        assert c.open_force is not None
        assert c.open_force_inputs is not None
        assert c.open_actuator is not None
        assert c.open_actuator_inputs is not None
        start = k + 2 * a
        for name, row, direct in (
            ("absorber_force", c.open_force, c.open_force_inputs),
            ("actuator_force", c.open_actuator, c.open_actuator_inputs),
        ):
            D = np.zeros(width)
            D[start : start + 2] = direct
            outputs[name + item.suffix] = (row, D)
    return outputs


def build_open_loop(
    closed: Array, B: Array, limited: list[LimitedCorner], outputs: Any
) -> OpenLoop:
    """Assemble the :class:`~emdamper.vehicle.loop.OpenLoop` of a car with limited machines.

    Parameters
    ----------
    closed : numpy.ndarray
        The closed loop's ``A``, shape ``(n, n)``.
    B : numpy.ndarray
        Its road input columns, shape ``(n, k)``.
    limited : list of LimitedCorner
        The corners whose machines a limited run steps.
    outputs : callable
        ``outputs(A_open, B_open)`` gives the car's other outputs over the
        open inputs (the limited forces are added here).

    Returns
    -------
    OpenLoop
        The loop with each machine's force and friction as inputs.

    """
    A, Bo = _open_form(closed, B, limited)
    k = B.shape[1]
    laws = np.array([item.corner.law for item in limited])
    return OpenLoop(
        A=A,
        B=Bo,
        outputs={**outputs(A, Bo), **_open_forces(limited, Bo.shape[1], k)},
        laws=laws,
        v_eq=tuple(item.offset + 1 for item in limited),
        suffixes=tuple(item.suffix for item in limited),
    )


def open_car(
    corners: Sequence[tuple[Corner, int, Array, str]],
    closed: tuple[Array, Array],
    outputs: dict[str, tuple[Array, Array]],
    accelerations: dict[str, int],
    more: Callable[[dict[str, tuple[Array, Array]]], dict[str, tuple[Array, Array]]] | None = None,
) -> OpenLoop | None:
    """A car's loop with each commanded machine's force left open, for limited runs.

    Parameters
    ----------
    corners : sequence of (Corner, int, numpy.ndarray, str)
        Each corner with its element's first state, the direction in which
        its force enters ``x'`` and its signals' suffix.
    closed : tuple of numpy.ndarray
        The closed loop's ``A`` and road columns ``B``.
    outputs : dict
        The closed loop's outputs: widened to the open inputs.
    accelerations : dict of str to int
        The outputs that are rows of the equations, by their state: taken
        from the open equations instead.
    more : callable, optional
        Outputs made from the others (a seat's), recomputed on the open loop.

    Returns
    -------
    OpenLoop or None
        None when no corner's law commands a machine.

    """
    limited = [LimitedCorner(*item) for item in corners if item[0].law is not None]
    if not limited:
        return None

    def open_outputs(A_open: Array, B_open: Array) -> dict[str, tuple[Array, Array]]:
        width = B_open.shape[1]
        widened = {}
        for name, (C, D) in outputs.items():
            padded = np.zeros(width)
            padded[: D.size] = D
            widened[name] = (C, padded)
        for name, row in accelerations.items():
            widened[name] = (A_open[row].copy(), B_open[row].copy())
        if more is not None:
            widened.update(more(widened))
        return widened

    return build_open_loop(*closed, limited, open_outputs)


def pick(n: int, index: int) -> Array:
    """The row of length ``n`` that picks state ``index``.

    Parameters
    ----------
    n : int
        Number of states.
    index : int
        The state picked.

    Returns
    -------
    numpy.ndarray
        Zeros but for a 1 at ``index``.

    """
    row = np.zeros(n)
    row[index] = 1.0
    return row
