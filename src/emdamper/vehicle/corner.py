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
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from emdamper.errors import InputError
from emdamper.machine import Machine
from emdamper.parameters import Parameters
from emdamper.simulation.forms import QuadraticForm
from emdamper.simulation.plant import Plant, build_plant
from emdamper.vehicle.loop import Law, OpenLoop

__all__ = [
    "Corner",
    "LimitedCorner",
    "build_open_loop",
    "couple",
    "element_plant",
    "law_row",
    "pick",
]

Array = NDArray[np.float64]


def law_row(law: Law, body: Array, wheel: Array, v_eq_index: int | None) -> Array:
    """The force the law asks for, as a row over the state.

    ``body`` and ``wheel`` are the rows of the body's speed at the mount and
    of the wheel's speed; ``v_eq_index`` is the absorber's ``v_eq`` state.
    """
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
    """A force element between a body mount and a wheel, in the full state."""

    rows: Array | None  # (..., na, n): the element's own equations, None if it has no states
    force: Array  # (..., n): its force on the body
    actuator: Array  # (..., n): the force its machine applies
    forms: dict[str, QuadraticForm]  # dissipations, in x
    harvest: (
        QuadraticForm | None
    )  # what its machine (or an ideal actuator) takes from the mechanics
    # The same with the machine force F_in and the friction F_f left as inputs
    # (the law not folded in): rows and forces over x, and their input columns.
    open_rows: Array | None = None  # (..., na, n)
    open_inputs: Array | None = None  # (..., na, 2): columns F_in, F_f
    open_force: Array | None = None  # (..., n) and (..., 2)
    open_force_inputs: Array | None = None
    open_actuator: Array | None = None
    open_actuator_inputs: Array | None = None
    law: Array | None = None  # (n,): the force the law asks for


def couple(
    element: Parameters | str | None,
    law: Law,
    body: Array,
    wheel: Array,
    offset: int,
    plant: Plant | None,
    mode: str,
) -> Corner:
    """Couple one element (``plant`` when it is an absorber) into the state at ``offset``."""
    n = body.size
    v_row = body - wheel  # the free-end speed v = body - wheel
    if plant is None:
        force = np.zeros(n) if element is None else law_row(law, body, wheel, None)
        # -F v, ideal actuator
        harvest = None if element is None else QuadraticForm.product(force, v_row, -1.0)
        return Corner(None, force, force, {}, harvest)
    na = plant.n_states
    asked = law_row(law, body, wheel, offset + 1)
    # w_a = [x_a; v; F_in; F_f] = T x
    T = np.zeros((na + 3, n))
    T[:na, offset : offset + na] = np.eye(na)
    T[na] = v_row
    if mode != "shunt":
        T[na + 1] = asked
    equations = np.concatenate([plant.A, plant.B], axis=-1)
    C_F, D_F = plant.output("F")
    C_A, D_A = plant.output("F_a")
    F_row, A_row = np.concatenate([C_F, D_F], axis=-1), np.concatenate([C_A, D_A], axis=-1)
    forms = {
        name: form.substituted(T)
        for name, form in plant.forms.items()
        if plant.balance.get(name, 0) < 0
    }
    # The machine takes -F_a v_eq from the mechanics (harvested, if shunted).
    harvest = (
        plant.forms["harvested"].substituted(T)
        if mode == "shunt"
        else -plant.forms["machine"].substituted(T)
    )
    corner = Corner(_times(equations, T), _times(F_row, T), _times(A_row, T), forms, harvest)
    if plant.A.ndim > 2:
        return corner  # a sweep: limited runs (the open form) take one device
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


def _times(X: Array, T: Array) -> Array:
    """``X @ T`` for a stack ``X`` (..., k) and one ``T`` (k, n), as a single product."""
    return (X.reshape(-1, X.shape[-1]) @ T).reshape(*X.shape[:-1], T.shape[-1])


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
    if isinstance(element, Parameters):
        return build_plant(element, 0.0, "free-end", machine, mode, fold_law=False, R_ext=R_ext)
    return None


@dataclass(frozen=True)
class LimitedCorner:
    """A corner whose machine the limited run steps: where it sits and pushes."""

    corner: Corner
    offset: int  # index of its first state
    direction: Array  # (n,): how a unit force of it enters x' (body +, wheel -)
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
        assert c.open_rows is not None and c.open_inputs is not None
        assert c.open_force is not None and c.open_force_inputs is not None
        rows, columns = (
            slice(item.offset, item.offset + c.open_rows.shape[-2]),
            slice(k + 2 * a, k + 2 * a + 2),
        )
        A[rows] = c.open_rows
        Bo[rows, columns] = c.open_inputs
        A += np.outer(item.direction, c.open_force - c.force)
        Bo[:, columns] += np.outer(item.direction, c.open_force_inputs)
    return A, Bo


def _open_forces(limited: list[LimitedCorner], width: int, k: int) -> dict[str, Any]:
    """The absorber and actuator forces of the limited corners, as open outputs."""
    outputs = {}
    for a, item in enumerate(limited):
        c = item.corner
        assert c.open_force is not None and c.open_force_inputs is not None
        assert c.open_actuator is not None and c.open_actuator_inputs is not None
        for name, row, direct in (
            ("absorber_force", c.open_force, c.open_force_inputs),
            ("actuator_force", c.open_actuator, c.open_actuator_inputs),
        ):
            D = np.zeros(width)
            D[k + 2 * a : k + 2 * a + 2] = direct
            outputs[name + item.suffix] = (row, D)
    return outputs


def build_open_loop(
    closed: Array, B: Array, limited: list[LimitedCorner], outputs: Any
) -> OpenLoop:
    """Assemble :class:`OpenLoop`; ``outputs(A, B)`` gives the car's other outputs."""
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
