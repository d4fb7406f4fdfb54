"""The closed loop of a car with its force elements and laws.

A car model (:mod:`~emdamper.vehicle.quarter_car`,
:mod:`~emdamper.vehicle.half_car`) puts a force element between each body
mount and its wheel (:mod:`~emdamper.vehicle.corner`), one of

* ``None`` — the vehicle's own passive damper only;
* ``"ideal"`` — an ideal actuator that applies the law's force exactly (with
  the viscous law: an ideal viscous damper of the same ``c_a``);
* an absorber's :class:`~emdamper.parameters.Parameters` — the law commands
  the machine force ``F_a``, and the absorber's inertia, compliance and
  leakage shape the force ``F`` that reaches the suspension
  (:mod:`emdamper.simulation.plant`; optionally through a machine's current
  loop or as a shunt).

Control laws (the force the law asks for, upward on the body):

* ``viscous`` — ``-c_a v`` with ``v = v_s - v_u`` (closure ``free-end``) or
  ``-c_a v_eq`` (closure ``machine``, absorbers only);
* ``skyhook`` — ``-c_a v_s``;
* ``groundhook`` — ``+c_a v_u`` (the wheel feels ``-c_a v_u``);
* ``hybrid`` — ``-c_a (alpha v_s - (1 - alpha) v_u)``.

The result is a :class:`RideModel`; its stationary response to a random
road is computed by :mod:`~emdamper.vehicle.metrics`, its time response by
:mod:`~emdamper.vehicle.simulation`, its transmissibilities by
:mod:`~emdamper.vehicle.transmissibility`.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from emdamper.errors import InputError
from emdamper.network import check_closure, check_gain
from emdamper.parameters import Value, validate_positive
from emdamper.simulation.forms import QuadraticForm
from emdamper.vehicle.comfort import append_weightings
from emdamper.vehicle.handling import Handling

__all__ = [
    "LAWS",
    "Commands",
    "Law",
    "OpenLoop",
    "RideModel",
    "Vehicle",
    "stable_poles",
]

Array = NDArray[np.float64]
#: The control laws a :class:`Law` may name.
LAWS = ("viscous", "skyhook", "groundhook", "hybrid")


class Vehicle(Protocol):
    """What a ride model needs of its car: a name and the shape of its family of designs."""

    @property
    def name(self) -> str:
        """For tables and legends."""

    @property
    def description(self) -> str:
        """Where the numbers come from."""

    @property
    def shape(self) -> tuple[int, ...]:
        """``()`` for one car, the family's shape otherwise."""

    def __getitem__(self, index: Any) -> Any:
        """One car (or a sub-family) of a family."""


@dataclass(frozen=True)
class Law:
    """A control law for the force element.

    Parameters
    ----------
    kind : {"viscous", "skyhook", "groundhook", "hybrid", "feedback"}
        A hand-set law of :data:`LAWS`, or ``"feedback"``: the force is
        ``row . x``, a row over the model's whole state (a state-feedback
        controller, :mod:`emdamper.control`).
    gain : float
        ``c_a`` [N s/m], >= 0 (hand-set laws).
    closure : {"free-end", "machine"}
        For the viscous law: the speed it feeds back.
    alpha : float
        Hybrid blend in [0, 1]: 1 is skyhook, 0 groundhook.
    row : sequence of float, optional
        For ``"feedback"``: the force asked for [N per unit state], one entry
        per state of the model it is built into.

    """

    kind: str = "viscous"
    gain: float = 0.0
    closure: str = "free-end"
    alpha: float = 0.5
    row: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if self.kind not in (*LAWS, "feedback"):
            raise InputError(
                f"law = {self.kind!r} is not allowed: law must be one of {', '.join(LAWS)} "
                "or feedback"
            )
        object.__setattr__(self, "gain", float(check_gain(self.gain)))
        check_closure(self.closure)
        if not 0.0 <= self.alpha <= 1.0:
            raise InputError(f"alpha = {self.alpha!r} is not allowed: alpha must be in [0, 1]")
        if (self.kind == "feedback") != (self.row is not None):
            raise InputError(
                f"row = {self.row!r} is not allowed with law = {self.kind}: a feedback law "
                "takes a row over the state, and only a feedback law does"
            )
        if self.row is not None:
            row = tuple(float(v) for v in np.ravel(np.asarray(self.row, dtype=float)))
            if not row or not all(math.isfinite(v) for v in row):
                raise InputError(
                    f"row = {self.row!r} is not allowed: a feedback row [N per unit state] "
                    "must be finite numbers, one per state"
                )
            object.__setattr__(self, "row", row)


@dataclass(frozen=True)
class OpenLoop:
    """The loop with each machine's force and friction as inputs, for limited runs.

    ``x' = A x + B [road inputs, F_in_1, F_f_1, F_in_2, F_f_2, ...]``, with
    one pair of columns per limited machine after the model's ``k`` road
    columns.

    Attributes
    ----------
    A, B : numpy.ndarray
        ``(n, n)`` and ``(n, k + 2 m)`` for ``m`` limited machines.
    outputs : dict of str to (numpy.ndarray, numpy.ndarray)
        Name -> ``(C row, D)``: each output is ``C x + D . inputs``.
    laws : numpy.ndarray
        ``(m, n)``: ``laws[a] . x`` is the force [N] the law asks of machine
        ``a``, before its limits.
    v_eq : tuple of int
        Per machine, the index of its absorber's ``v_eq`` state, where its
        power limit and friction act.
    suffixes : tuple of str
        Per machine, its signals' suffix (``""`` front or single, ``"_rear"``).

    """

    A: Array
    B: Array
    outputs: dict[str, tuple[Array, Array]]
    laws: Array
    v_eq: tuple[int, ...]
    suffixes: tuple[str, ...]


@dataclass(frozen=True)
class Commands:
    """How the force each element's law asks for enters the loop (one design).

    With the laws at zero, ``x' = A x + B_road w + B u`` for the commands
    ``u`` [N] (the machine force ``F_a`` of an absorber, the force of an
    ideal actuator), and each output gains ``outputs[name] . u``: the
    generalized plant of controller design (:mod:`emdamper.control`).

    Attributes
    ----------
    names : tuple of str
        One per commanded element: ``command`` (front or single),
        ``command_rear``.
    B : numpy.ndarray
        ``(n, m)`` [per N].
    outputs : dict of str to numpy.ndarray
        Output name -> its direct term in the commands, ``(m,)``.

    """

    names: tuple[str, ...]
    B: Array
    outputs: dict[str, Array]


@dataclass(frozen=True)
class RideModel:
    """The closed loop ``x' = A x + sum_i B_i dz_r(t - tau_i)/dt``, outputs and power forms.

    Attributes
    ----------
    A, B : numpy.ndarray
        ``(..., n, n)`` and ``(n, k)``; leading axes index designs of a
        sweep (``B`` has them too when a vehicle family varies the tyre's
        damping over the wheel's mass); column ``i`` of ``B`` takes the road
        speed under the wheel that trails the first by ``lags[i]`` (a quarter
        car has one column, a half car two).
    outputs : dict of str to (numpy.ndarray, numpy.ndarray)
        Name -> ``(C row, D)``: the output is ``C x + D . u`` with ``D`` of
        shape ``(k,)``.
    forms : dict of str to QuadraticForm
        Power dissipated in each element, as a quadratic form in ``x``
        (:mod:`emdamper.simulation.forms`): dissipations are positive. :attr:`powers`
        gives their ``(..., n, n)`` matrices.
    harvest_form : QuadraticForm or None
        The power the machine(s) take from the mechanics, ``-F_a v_eq``
        (``-F v`` for an ideal actuator); :attr:`harvest` gives its matrix.
    electrical_forms : dict of str to QuadraticForm
        With a machine model, where the machines' power goes: ``copper``
        (the windings' loss) and ``load`` (into ``R_ext``, or back to a
        current loop's supply).
    vehicle : Vehicle
        The car (a :class:`~emdamper.vehicle.quarter_car.QuarterCar`, a
        :class:`~emdamper.vehicle.half_car.HalfCar`).
    label : str
        For tables and legends.
    lags : tuple of float
        Distance along the road [m] by which each input column trails the
        first: 0 for the front wheel, the wheelbase for a half car's rear.
        The model keeps this geometry; each analysis takes the speed and
        meets input ``i`` ``lags[i] / speed`` later (:meth:`delays`).
    static_loads : dict of str to float or numpy.ndarray
        Static load of each tyre [N], by the name of its dynamic-load output
        (``dynamic_tyre_load``, ``dynamic_tyre_load_rear``), for the dynamic
        load ratios (per design for a vehicle family).
    energy_weights : numpy.ndarray
        Per state, the weight of its square in the stored energy (0 when it
        stores none): they scale the time discretisation. ``(..., n)``.
    open_loop : OpenLoop or None
        The loop with the machines' forces as inputs, for runs with limited
        machines (one design with an absorber that is not shunted).
    state_names : tuple of str
        The name of each state (one design's builders name them).
    commands : Commands or None
        How each element's command enters (one design with elements that
        take one), for controller design.
    tracks : tuple of int
        A full car's track under each input column (0 left, 1 right);
        empty when every column is the one road.
    track_width : float
        The tracks' distance [m] (the front track's; per design in a batch).
    warp : numpy.ndarray or None
        For a car on four wheels, the row ``l`` with ``l A = 0``: ``l x``
        is the road's warp under the wheels, which no rigid body follows.
        Its pole at 0 is the road's: :meth:`poles` leaves it out, and
        identical tracks never excite it (:func:`~emdamper.vehicle.tracks.on_one_track`).
    handling : Handling or None
        How a full car's lateral and longitudinal accelerations enter.
    corner_powers : dict of str to QuadraticForm
        A full car's powers per corner (``dissipated_front_left`` ...).

    A batch indexes like an array: ``model[i]`` is design ``i``.

    """

    A: Array
    B: Array
    outputs: dict[str, tuple[Array, Array]]
    forms: dict[str, QuadraticForm]
    harvest_form: QuadraticForm | None
    vehicle: Vehicle
    label: str
    lags: tuple[float, ...] = (0.0,)
    static_loads: dict[str, Value] = dataclasses.field(default_factory=dict)
    energy_weights: Array | None = None
    open_loop: OpenLoop | None = None
    electrical_forms: dict[str, QuadraticForm] = dataclasses.field(default_factory=dict)
    state_names: tuple[str, ...] = ()
    commands: Commands | None = None
    tracks: tuple[int, ...] = ()
    track_width: float = 0.0
    warp: Array | None = None
    handling: Handling | None = None
    corner_powers: dict[str, QuadraticForm] = dataclasses.field(default_factory=dict)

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
        if vehicle.shape:
            # The vehicle family broadcasts against the batch: pick its designs
            # through the batch's index.
            own = vehicle.shape
            positions = np.broadcast_to(np.arange(math.prod(own)).reshape(own), shape)[index]
            vehicle = vehicle[np.unravel_index(positions, own)]
        return dataclasses.replace(
            self,
            A=take(self.A, 2),
            B=take(self.B, 2),
            outputs={name: (take(C, 1), take(D, 1)) for name, (C, D) in self.outputs.items()},
            forms={name: form.select(take) for name, form in self.forms.items()},
            harvest_form=None if self.harvest_form is None else self.harvest_form.select(take),
            electrical_forms={k: f.select(take) for k, f in self.electrical_forms.items()},
            corner_powers={k: f.select(take) for k, f in self.corner_powers.items()},
            vehicle=vehicle,
            static_loads={k: take(v, 0) for k, v in self.static_loads.items()},
            energy_weights=None if self.energy_weights is None else take(self.energy_weights, 1),
            warp=None if self.warp is None else take(self.warp, 1),
            track_width=float(take(self.track_width, 0)),
        )

    def delays(self, speed: float | None) -> tuple[float, ...]:
        """Delay of each input column [s] at a speed: ``lags[i] / speed``.

        Parameters
        ----------
        speed : float or None
            Vehicle speed [m/s], > 0. A model whose inputs all meet the road
            at once (a quarter car) needs none.

        Returns
        -------
        tuple of float
            One delay per input column [s].

        Raises
        ------
        InputError
            When the inputs are spread along the road and no valid speed is
            given.

        """
        if not any(self.lags):
            return (0.0,) * len(self.lags)
        if speed is None:
            raise InputError(
                "speed [m/s] is needed: the rear wheel meets the road "
                f"{max(self.lags):g} m behind the front one, so every analysis takes the speed"
            )
        V = float(validate_positive("speed", speed, "m/s"))
        return tuple(lag / V for lag in self.lags)

    @functools.cached_property
    def powers(self) -> dict[str, Array]:
        """Power forms as symmetric ``(..., n, n)`` matrices in ``x``."""
        return {name: form.matrix() for name, form in self.forms.items()}

    @functools.cached_property
    def power_forms(self) -> dict[str, QuadraticForm]:
        """Every power with a stationary mean: ``forms``, the machines' take, where it goes.

        Returns
        -------
        dict of str to QuadraticForm
            ``forms``, then ``harvest`` (``harvest_form``, when there
            is one) and ``electrical_forms`` (``copper``, ``load``).

        """
        forms = dict(self.forms)
        if self.harvest_form is not None:
            forms["harvest"] = self.harvest_form
        return {**forms, **self.electrical_forms, **self.corner_powers}

    @functools.cached_property
    def stationary_inputs(self) -> tuple[Array, Array, Array]:
        """The arrays the compiled stationary route takes, made once per model.

        Returns
        -------
        A : numpy.ndarray
            The designs' matrices, C-contiguous, shape ``(count, n, n)``.
        b, c : numpy.ndarray
            The road input's column and the body acceleration's row, shape
            ``(1, n)`` when the designs share it (passed once, not copied per
            design: only memory tells the two apart), else ``(count, n)``.

        """
        shape, n = self.A.shape[:-2], self.A.shape[-1]
        A = np.ascontiguousarray(self.A).reshape(math.prod(shape), n, n)

        def per_design(row: Array) -> Array:
            if np.ndim(row) == 1:  # pragma: no mutate
                return np.ascontiguousarray(row).reshape(1, n)
            return np.ascontiguousarray(np.broadcast_to(row, (*shape, n))).reshape(-1, n)

        return A, per_design(self.B[..., 0]), per_design(self.outputs["body_acceleration"][0])

    @functools.cached_property
    def road_power_gain(self) -> Value:
        """The mean power a white road puts in per unit of its two-sided intensity.

        For a model with one road input (a quarter car): ``E[F w] = W C B / 2``
        with ``F = C x`` the tyre's force, ``w`` the road speed of intensity
        ``W``; infinite when the road speed reaches the force directly (a
        tyre damper). A model with several inputs takes its delays into
        account per analysis instead.

        Returns
        -------
        float or numpy.ndarray
            [W per m^2/s], per design.

        Raises
        ------
        InputError
            For a model with more than one road input.

        """
        if self.B.shape[-1] != 1:
            raise InputError("the road power of several delayed inputs depends on the speed")
        C, D = self.outputs[next(iter(self.static_loads))]
        if np.any(np.asarray(D)[..., 0] != 0):
            return math.inf
        gain = 0.5 * np.sum(np.asarray(C) * self.B[..., 0], axis=-1)
        return float(gain) if np.ndim(gain) == 0 else gain

    @functools.cached_property
    def quadratic_metrics(self) -> tuple[tuple[str, ...], Array, tuple[bool, ...]]:
        """Every output's square and every power form, stacked, for one design's metrics.

        With ``P`` the state covariance, metric ``i`` is ``sum(Q[i] * P)``: an
        output's variance (the outputs first, in the order of
        ``outputs``) or a power's mean (``forms``, then the
        machines' ``harvest`` and ``electrical_forms``). One product then
        gives them all.

        Returns
        -------
        names : tuple of str
            The metrics, in the order of the stack.
        Q : numpy.ndarray
            Shape ``(..., len(names), n, n)``, symmetric.
        feedthrough : tuple of bool
            Per output, whether the road speed reaches it directly (``D != 0``
            for some design): white noise then gives it an infinite RMS.

        """
        squares = [C[..., :, None] * C[..., None, :] for C, _ in self.outputs.values()]
        forms = self.power_forms
        matrices = [*squares, *(form.matrix() for form in forms.values())]
        shape = np.broadcast_shapes(*(m.shape for m in matrices))
        Q = np.stack([np.broadcast_to(m, shape) for m in matrices], axis=-3)
        feedthrough = tuple(bool(np.any(D != 0)) for _, D in self.outputs.values())
        return (*self.outputs, *forms), Q, feedthrough

    @functools.cached_property
    def harvest(self) -> Array | None:
        """Matrix of the power the machine(s) take from the mechanics, if any."""
        return None if self.harvest_form is None else self.harvest_form.matrix()

    def weighted(
        self, names: tuple[str, ...]
    ) -> tuple[Array, Array, dict[str, tuple[Array, Array]]]:
        """The loop with ISO 2631-1 weighting filters driven by the body acceleration appended.

        Parameters
        ----------
        names : tuple of str
            The weightings (``"Wk"``, ``"Wd"``).

        Returns
        -------
        tuple
            ``(A, B, rows)`` of
            :func:`~emdamper.vehicle.comfort.append_weightings` for this loop.

        """
        C_acc, D_acc = self.outputs["body_acceleration"]
        return append_weightings(self.A, self.B, C_acc, D_acc, names)

    def poles(self) -> NDArray[np.complex128]:
        """The closed loop's eigenvalues (a full car's: the road's warp aside).

        Returns
        -------
        numpy.ndarray of complex
            The poles [rad/s], shape ``(..., n)`` (per design for a batch).

        """
        if self.warp is None:
            return np.asarray(np.linalg.eigvals(self.A), dtype=np.complex128)
        if self.A.ndim > 2:  # each design has its own warp
            return np.array([self[i].poles() for i in np.ndindex(self.A.shape[:-2])]).reshape(
                *self.A.shape[:-2], -1
            )
        # l A = 0 maps every state into l x = 0: A there has the car's poles.
        N = self.car_space
        return np.asarray(np.linalg.eigvals(N.T @ self.A @ N), dtype=np.complex128)

    @functools.cached_property
    def car_space(self) -> Array:
        """An orthonormal basis of the states with no road warp, ``(n, n - 1)``."""
        from scipy.linalg import null_space  # slow to import: a full car's only

        return np.asarray(null_space(np.atleast_2d(np.asarray(self.warp))))

    def stable(self) -> bool | NDArray[np.bool_]:
        """Whether every pole is in the open left half-plane.

        Returns
        -------
        bool or numpy.ndarray of bool
            Per design.

        """
        stable = stable_poles(self.poles())
        return bool(stable) if stable.ndim == 0 else stable

    def unstable_modes(self) -> list[dict[str, float]]:
        """Modes with a non-negative real part.

        A complex pair is one mode (reported once, from its upper pole). One
        design; a batch takes :meth:`stable`.

        Returns
        -------
        list of dict
            Per mode, ``frequency_hz`` [Hz] and ``growth_rate`` [1/s].

        Raises
        ------
        InputError
            For a batch.

        """
        if self.A.ndim > 2:
            raise InputError(
                f"unstable_modes takes one design, not a batch of shape {self.A.shape[:-2]}: "
                "use stable() for a batch, or index the family"
            )
        poles = self.poles()
        return [
            {"frequency_hz": float(p.imag) / (2 * math.pi), "growth_rate": float(p.real)}
            for p, unstable in zip(poles, _unstable(poles), strict=True)
            if unstable and p.imag >= 0
        ]


def stable_poles(poles: NDArray[np.complex128]) -> NDArray[np.bool_]:
    """Whether all of a design's poles lie in the open left half-plane.

    Parameters
    ----------
    poles : numpy.ndarray of complex
        The poles [rad/s], ``(..., n)``.

    Returns
    -------
    numpy.ndarray of bool
        ``(...)``: a real part above ``-1e-12`` times the largest pole's
        size (at least 1 rad/s) counts as on the axis, so not stable.

    """
    return np.asarray(~np.any(_unstable(poles), axis=-1))


def _unstable(poles: NDArray[np.complex128]) -> NDArray[np.bool_]:
    scale = np.maximum(1.0, np.max(np.abs(poles), axis=-1))
    return np.asarray(poles.real >= -1e-12 * scale[..., None])
