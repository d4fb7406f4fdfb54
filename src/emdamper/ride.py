"""Ride analysis: the quarter car with a force element and a control law.

The force element between body and wheel (:mod:`emdamper.vehicle`) is one of

* ``None`` — the vehicle's own passive damper only;
* ``"ideal"`` — an ideal actuator that applies the law's force exactly (with
  the viscous law: an ideal viscous damper of the same ``c_a``);
* an absorber's :class:`~emdamper.parameters.Parameters` — the law commands
  the machine force ``F_a``, and the absorber's inertia, compliance and
  leakage shape the force ``F`` that reaches the suspension
  (:mod:`emdamper.plant`; optionally through a machine's current loop or as a
  shunt).

Control laws (the force the law asks for, upward on the body):

* ``viscous`` — ``-c_a v`` with ``v = v_s - v_u`` (closure ``free-end``) or
  ``-c_a v_eq`` (closure ``machine``, absorbers only);
* ``skyhook`` — ``-c_a v_s``;
* ``groundhook`` — ``+c_a v_u`` (the wheel feels ``-c_a v_u``);
* ``hybrid`` — ``-c_a (alpha v_s - (1 - alpha) v_u)``.

The closed loop's stationary response to a random road is computed by
:mod:`emdamper.ride_metrics`, its time response by
:mod:`emdamper.ride_simulation`.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper.errors import InputError
from emdamper.forms import QuadraticForm
from emdamper.machine import Machine
from emdamper.network import check_closure, check_gain
from emdamper.parameters import Parameters
from emdamper.plant import build_plant
from emdamper.vehicle import QuarterCar

__all__ = [
    "LAWS",
    "QUANTITIES",
    "Law",
    "OpenLoop",
    "RideModel",
    "build_ride",
    "output_response",
    "response",
    "state_response",
    "transmissibility",
]

Array = NDArray[np.float64]
LAWS = ("viscous", "skyhook", "groundhook", "hybrid")

#: Transmissibility outputs and their units (per unit road displacement, the unit over m).
QUANTITIES = {
    "body_acceleration": "m/s^2",
    "suspension_deflection": "m",
    "tyre_deflection": "m",
    "dynamic_tyre_load": "N",
    "absorber_force": "N",
    "actuator_force": "N",
}

_SD, _VS, _TD, _VU = 0, 1, 2, 3  # vehicle state indices


@dataclass(frozen=True)
class Law:
    """A control law for the force element.

    Parameters
    ----------
    kind : {"viscous", "skyhook", "groundhook", "hybrid"}
    gain : float
        ``c_a`` [N s/m], >= 0.
    closure : {"free-end", "machine"}
        For the viscous law: the speed it feeds back.
    alpha : float
        Hybrid blend in [0, 1]: 1 is skyhook, 0 groundhook.

    """

    kind: str = "viscous"
    gain: float = 0.0
    closure: str = "free-end"
    alpha: float = 0.5

    def __post_init__(self) -> None:
        if self.kind not in LAWS:
            raise InputError(
                f"law = {self.kind!r} is not allowed: law must be one of {', '.join(LAWS)}"
            )
        object.__setattr__(self, "gain", float(check_gain(self.gain)))
        check_closure(self.closure)
        if not 0.0 <= self.alpha <= 1.0:
            raise InputError(f"alpha = {self.alpha!r} is not allowed: alpha must be in [0, 1]")


@dataclass(frozen=True)
class OpenLoop:
    """The loop with each machine's force and friction as inputs, for limited runs.

    ``x' = A x + B [road inputs, F_in_1, F_f_1, F_in_2, F_f_2, ...]`` with
    one pair of columns per limited machine (after the model's ``k`` road
    columns); ``laws[a] . x`` is the force the law asks of machine ``a``
    (before its limits); ``v_eq[a]`` indexes its absorber's ``v_eq`` state
    (where the power limit and the friction act); ``suffixes[a]`` names its
    signals (``""`` front or single, ``"_rear"``); each output is
    ``C x + D . inputs``.
    """

    A: Array
    B: Array
    outputs: dict[str, tuple[Array, Array]]
    laws: Array
    v_eq: tuple[int, ...]
    suffixes: tuple[str, ...]


@dataclass(frozen=True)
class RideModel:
    """The closed loop ``x' = A x + sum_i B_i dz_r(t - tau_i)/dt``, outputs and power forms.

    Attributes
    ----------
    A, B : numpy.ndarray
        ``(..., n, n)`` and ``(n, k)``; leading axes index designs of a
        sweep (``B`` has them too when a vehicle family varies the tyre's
        damping over the wheel's mass); column ``i`` of ``B`` takes the road
        speed delayed by ``delays[i]`` (a quarter car has one column, a half
        car two).
    outputs : dict of str to (numpy.ndarray, numpy.ndarray)
        Name -> ``(C row, D)``: the output is ``C x + D . u`` with ``D`` of
        shape ``(k,)``.
    forms : dict of str to QuadraticForm
        Power dissipated in each element, as a quadratic form in ``x``
        (:mod:`emdamper.forms`): dissipations are positive. :attr:`powers`
        gives their ``(..., n, n)`` matrices.
    harvest_form : QuadraticForm or None
        The power the machine(s) take from the mechanics; :attr:`harvest`
        gives its matrix.
    vehicle : QuarterCar or HalfCar
    label : str
    delays : tuple of float
        Delay of each input column [s].
    static_load : float or numpy.ndarray
        Static load of the (front) tyre [N], for the dynamic load ratio (per
        design for a vehicle family).
    energy_weights : numpy.ndarray
        Per state, the weight of its square in the stored energy (0 when it
        stores none): they scale the time discretisation. ``(..., n)``.

    A batch indexes like an array: ``model[i]`` is design ``i``.

    """

    A: Array
    B: Array
    outputs: dict[str, tuple[Array, Array]]
    forms: dict[str, QuadraticForm]
    harvest_form: QuadraticForm | None
    vehicle: Any
    label: str
    delays: tuple[float, ...] = (0.0,)
    static_load: Any = math.nan
    energy_weights: Array | None = None
    open_loop: OpenLoop | None = None

    def __getitem__(self, index: Any) -> RideModel:
        """One design (or a sub-batch) of a batch, by NumPy index on the designs' axes."""
        shape = self.A.shape[:-2]
        if not shape:
            raise InputError("this model is one design: there are no designs to index")

        def take(x: Any, tail: int) -> Any:
            # Arrays shared by the designs have no leading axes: keep them.
            x = np.asarray(x)
            if x.ndim <= tail:
                return x
            return np.broadcast_to(x, (*shape, *x.shape[x.ndim - tail :]))[index]

        vehicle = self.vehicle
        if getattr(vehicle, "shape", ()) != ():
            fields = {k: take(v, 0) for k, v in vehicle.parameters().items()}
            vehicle = type(vehicle)(**fields, name=vehicle.name, description=vehicle.description)
        return dataclasses.replace(
            self,
            A=take(self.A, 2),
            B=take(self.B, 2),
            outputs={name: (take(C, 1), take(D, 1)) for name, (C, D) in self.outputs.items()},
            forms={name: form.select(take) for name, form in self.forms.items()},
            harvest_form=None if self.harvest_form is None else self.harvest_form.select(take),
            vehicle=vehicle,
            static_load=take(self.static_load, 0),
            energy_weights=None if self.energy_weights is None else take(self.energy_weights, 1),
        )

    @functools.cached_property
    def powers(self) -> dict[str, Array]:
        """Power forms as symmetric ``(..., n, n)`` matrices in ``x``."""
        return {name: form.matrix() for name, form in self.forms.items()}

    @functools.cached_property
    def harvest(self) -> Array | None:
        """Matrix of the power the machine(s) take from the mechanics, if any."""
        return None if self.harvest_form is None else self.harvest_form.matrix()

    def poles(self) -> NDArray[np.complex128]:
        """Closed-loop eigenvalues [rad/s] (per design for a batch)."""
        return np.asarray(np.linalg.eigvals(self.A), dtype=np.complex128)

    def stable(self) -> Any:
        """Whether every pole is in the open left half-plane (per design)."""
        poles = self.poles()
        scale = np.maximum(1.0, np.max(np.abs(poles), axis=-1))
        return np.all(poles.real < -1e-12 * scale[..., None], axis=-1)

    def unstable_modes(self) -> list[dict[str, float]]:
        """Modes with a non-negative real part: frequency [Hz] and growth rate [1/s].

        A complex pair is one mode (reported once, from its upper pole). One
        design; a batch takes :meth:`stable`.
        """
        if self.A.ndim > 2:
            raise InputError(
                f"unstable_modes takes one design, not a batch of shape {self.A.shape[:-2]}: "
                "use stable() for a batch, or index the family"
            )
        poles = self.poles()
        scale = max(1.0, float(np.max(np.abs(poles))))
        return [
            {"frequency_hz": float(p.imag) / (2 * math.pi), "growth_rate": float(p.real)}
            for p in poles
            if p.real >= -1e-12 * scale and p.imag >= 0
        ]


def _law_row(law: Law, body: Array, wheel: Array, v_eq_index: int | None) -> Array:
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
class _Corner:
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


def _corner(
    element: Parameters | str | None,
    law: Law,
    body: Array,
    wheel: Array,
    offset: int,
    plant: Any,
    mode: str,
) -> _Corner:
    """Couple one element (``plant`` when it is an absorber) into the state at ``offset``."""
    n = body.size
    v_row = body - wheel  # the free-end speed v = body - wheel
    if plant is None:
        force = np.zeros(n) if element is None else _law_row(law, body, wheel, None)
        # -F v, ideal actuator
        harvest = None if element is None else QuadraticForm.product(force, v_row, -1.0)
        return _Corner(None, force, force, {}, harvest)
    na = plant.n_states
    law_row = _law_row(law, body, wheel, offset + 1)
    # w_a = [x_a; v; F_in; F_f] = T x
    T = np.zeros((na + 3, n))
    T[:na, offset : offset + na] = np.eye(na)
    T[na] = v_row
    if mode != "shunt":
        T[na + 1] = law_row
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
    corner = _Corner(_times(equations, T), _times(F_row, T), _times(A_row, T), forms, harvest)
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
        law=law_row,
    )


def _times(X: Array, T: Array) -> Array:
    """``X @ T`` for a stack ``X`` (..., k) and one ``T`` (k, n), as a single product."""
    return (X.reshape(-1, X.shape[-1]) @ T).reshape(*X.shape[:-1], T.shape[-1])


def _element_plant(
    element: Parameters | str | None, machine: Machine | None, mode: str, R_ext: float | None
) -> Any:
    if isinstance(element, str) and element != "ideal":
        raise InputError(f"element {element!r} is not allowed: use None, 'ideal' or Parameters")
    if isinstance(element, Parameters):
        return build_plant(element, 0.0, "free-end", machine, mode, fold_law=False, R_ext=R_ext)
    return None


def build_ride(
    vehicle: QuarterCar,
    element: Parameters | str | None,
    law: Law | None = None,
    machine: Machine | None = None,
    mode: str = "ideal",
    R_ext: float | None = None,
    label: str = "",
) -> RideModel:
    """Assemble the quarter car with its force element and law (module docstring).

    A family of devices (array :class:`~emdamper.parameters.Parameters`), of
    vehicles (array :class:`~emdamper.vehicle.QuarterCar` fields), or both
    broadcast together, gives a batch of loops along leading axes, for
    design sweeps.
    """
    law = law if law is not None else Law()
    plant = _element_plant(element, machine, mode, R_ext)
    devices = element.shape if isinstance(element, Parameters) else ()
    try:
        shape = np.broadcast_shapes(devices, vehicle.shape)
    except ValueError:
        raise InputError(
            f"a device family of shape {devices} and a vehicle family of shape "
            f"{vehicle.shape} do not broadcast together"
        ) from None
    n = 4 + (plant.n_states if plant is not None else 0)
    corner = _corner(element, law, _unit(n, _VS), _unit(n, _VU), 4, plant, mode)
    v_row = _unit(n, _VS) - _unit(n, _VU)
    A = np.zeros((*shape, n, n))
    if corner.rows is not None:
        A[..., 4:, :] = corner.rows
    force = corner.force
    q = vehicle
    # The vehicle's values as columns, so that a family broadcasts against the rows.
    m_s, m_u, k_s, k_t, c_s, c_tyre = (
        np.asarray(getattr(q, name))[..., None]
        for name in ("m_s", "m_u", "k_s", "k_t", "c_s", "c_tyre")
    )
    A[..., _SD, :] = v_row
    A[..., _VS, :] = (-k_s * _unit(n, _SD) - c_s * v_row + force) / m_s
    A[..., _TD, _VU] = 1.0
    A[..., _VU, :] = (
        k_s * _unit(n, _SD) + c_s * v_row - force - k_t * _unit(n, _TD) - c_tyre * _unit(n, _VU)
    ) / m_u
    # The road speed enters through the tyre: per design only if its damping
    # over the wheel's mass varies.
    tyre = np.asarray(q.c_tyre / q.m_u)
    B = np.zeros((*tyre.shape, n, 1))
    B[..., _TD, 0] = -1.0
    B[..., _VU, 0] = tyre
    zero = np.zeros(1)
    outputs = {
        "body_acceleration": (A[..., _VS, :].copy(), B[..., _VS, :].copy()),
        "suspension_deflection": (_unit(n, _SD), zero),
        "tyre_deflection": (_unit(n, _TD), zero),
        # More load on the road is positive: -(k_t (z_u - z_r) + c_tyre (dz_u - dz_r)).
        "dynamic_tyre_load": (-(k_t * _unit(n, _TD) + c_tyre * _unit(n, _VU)), c_tyre),
        "absorber_force": (force, zero),
        "actuator_force": (corner.actuator, zero),
    }
    forms = {"passive_damper": QuadraticForm.product(v_row, v_row, q.c_s), **corner.forms}
    weights = np.zeros((*shape, n))
    for index, value in zip((_SD, _VS, _TD, _VU), (q.k_s, q.m_s, q.k_t, q.m_u), strict=True):
        weights[..., index] = 0.5 * value
    limited = corner.law is not None and shape == () and mode != "shunt"
    open_loop = _open_quarter_car(q, corner, n, B, A) if limited else None
    return RideModel(
        A=A,
        B=B,
        outputs=outputs,
        forms=forms,
        harvest_form=corner.harvest,
        vehicle=vehicle,
        label=label,
        static_load=q.static_tyre_load,
        energy_weights=weights,
        open_loop=open_loop,
    )


@dataclass(frozen=True)
class _Limited:
    """A corner whose machine the limited run steps: where it sits and pushes."""

    corner: _Corner
    offset: int  # index of its first state
    direction: Array  # (n,): how a unit force of it enters x' (body +, wheel -)
    suffix: str


def _open_form(closed: Array, B: Array, limited: list[_Limited]) -> tuple[Array, Array]:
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


def _open_forces(limited: list[_Limited], width: int, k: int) -> dict[str, Any]:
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


def _open_loop(closed: Array, B: Array, limited: list[_Limited], outputs: Any) -> OpenLoop:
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


def _open_quarter_car(q: QuarterCar, corner: _Corner, n: int, B: Array, closed: Array) -> OpenLoop:
    """The quarter car with F_in and F_f as inputs (see :class:`OpenLoop`)."""
    direction = _unit(n, _VS) / q.m_s - _unit(n, _VU) / q.m_u
    limited = [_Limited(corner, 4, direction, "")]

    def outputs(A: Array, Bo: Array) -> dict[str, tuple[Array, Array]]:
        zero = np.zeros(Bo.shape[1])
        load = np.zeros(Bo.shape[1])
        load[0] = q.c_tyre
        return {
            "body_acceleration": (A[_VS].copy(), Bo[_VS].copy()),
            "suspension_deflection": (_unit(n, _SD), zero),
            "tyre_deflection": (_unit(n, _TD), zero),
            "dynamic_tyre_load": (-(q.k_t * _unit(n, _TD) + q.c_tyre * _unit(n, _VU)), load),
        }

    return _open_loop(closed, B, limited, outputs)


def _unit(n: int, index: int) -> Array:
    row = np.zeros(n)
    row[index] = 1.0
    return row


def transmissibility(
    model: RideModel, quantity: str, frequency_hz: ArrayLike
) -> NDArray[np.complex128]:
    """Response of ``quantity`` per unit road displacement [unit/m] at ``frequency_hz``.

    ``H(s) = s sum_i (C (sI - A)^-1 B_i + D_i) e^{-s tau_i}``: the road
    displacement's derivative is the input, met at each delay ``tau_i``.
    Shape ``(f,)``, or ``(..., f)`` for a batch of designs.
    """
    if quantity not in model.outputs:
        allowed = ", ".join(model.outputs)
        raise InputError(f"quantity = {quantity!r} is not allowed: use one of {allowed}")
    s = 2j * np.pi * np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    return np.asarray(s * response(model, quantity, frequency_hz), dtype=np.complex128)


def state_response(
    model: RideModel, frequency_hz: ArrayLike
) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
    """The state per unit road speed, delays included, and the inputs' delay factors.

    Returns ``x`` of shape ``(..., f, n)``, ``sum_i (sI - A)^-1 B_i e^{-s tau_i}``
    (the leading axes those of a batch of designs), and ``e^{-s tau_i}`` of
    shape ``(f, k)``.
    """
    s = 2j * np.pi * np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    n, k = model.B.shape[-2:]
    # One (n, n) system per design and frequency: designs lead, frequencies next.
    M = s[:, None, None] * np.eye(n) - model.A[..., None, :, :]
    B = model.B[..., None, :, :] if model.B.ndim > 2 else model.B
    per_input = np.linalg.solve(M, np.broadcast_to(B, (*M.shape[:-1], k)))
    delay = np.exp(-s[:, None] * np.asarray(model.delays)[None, :])
    return np.einsum("...fnk,fk->...fn", per_input, delay), delay


def response(model: RideModel, quantity: str, frequency_hz: ArrayLike) -> NDArray[np.complex128]:
    """Response of ``quantity`` per unit road speed, delays included, shape ``(..., f)``."""
    x, delay = state_response(model, frequency_hz)
    return output_response(x, delay, *model.outputs[quantity])


def output_response(x: Any, delay: Any, C: Array, D: Array) -> NDArray[np.complex128]:
    """``C x + D . delay`` at each frequency, from :func:`state_response`'s two results.

    ``C`` and ``D`` may be shared (``(n,)``, ``(k,)``) or per design
    (``(..., n)``, ``(..., k)``); the result has shape ``(..., f)``.
    """
    direct = np.sum(delay * np.asarray(D)[..., None, :], axis=-1)
    return np.asarray(
        np.sum(x * np.asarray(C)[..., None, :], axis=-1) + direct, dtype=np.complex128
    )
