"""The generalized plant of controller design: the car, its elements and their commands.

A controller asks each force element for a force ``u``; the car answers
through whatever sits between the body mount and the wheel. The generalized
plant is the linear model seen by the controller,

    x' = A x + B_w w + B_u u,        z = C x + D_w w + D_u u,

with ``w`` the road speed under each wheel [m/s] and ``u`` the commands [N].
Three design models put different things between the command and the car:

* ``absorber`` — the device itself: ``u`` is the machine force ``F_a`` and
  reaches the suspension through the absorber's inertance, compliance and
  leakage (its two states join the car's);
* ``ideal`` — a force source between body and wheel, ``F = u`` (what most
  published designs assume);
* ``first-order:HZ`` — a force source behind a first-order lag of that
  bandwidth, ``F' = 2 pi f_c (u - F)`` (the lag's force is a state).

A design made on one model is evaluated on another through
:func:`~emdamper.control.controller.closed_loop`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from emdamper.device import Device
from emdamper.errors import InputError
from emdamper.interop import require_control
from emdamper.machine import Machine
from emdamper.parameters import Parameters
from emdamper.vehicle.comfort import append_weightings, weighting
from emdamper.vehicle.full_car import CORNER_BY_SUFFIX, SUFFIXES, FullCar
from emdamper.vehicle.full_ride import build_full_ride
from emdamper.vehicle.half_car import HalfCar, build_half_ride
from emdamper.vehicle.loop import Law, RideModel
from emdamper.vehicle.quarter_car import QuarterCar, build_ride

__all__ = [
    "COMFORT_STATE",
    "DESIGN_MODELS",
    "Driven",
    "GeneralizedPlant",
    "build_car",
    "generalized_plant",
    "measurements",
]

Array = NDArray[np.float64]
#: The design models, ``first-order`` with its bandwidth as ``first-order:HZ``.
DESIGN_MODELS = ("absorber", "ideal", "first-order")


@dataclass(frozen=True)
class Driven:
    """An absorber commanded through its machine's current loop.

    The command is then the force the current loop is asked for,
    ``k_f i*`` [N] (the current command ``i*`` [A] times the machine's force
    constant ``k_f``, :attr:`~emdamper.machine.Machine.force_constant`); the
    machine force follows it with the loop's bandwidth (a state,
    ``absorber_F_a``), and the loop's electrical powers (the windings' copper
    loss, what the supply gives) join the car's power forms.

    Parameters
    ----------
    device : Parameters or Device
        The absorber.
    machine : Machine
        Its machine.

    """

    device: Parameters | Device
    machine: Machine

    def __post_init__(self) -> None:
        if not isinstance(self.device, Parameters | Device):
            raise InputError(
                f"device must be Parameters or a Device, got {type(self.device).__name__}"
            )
        if not isinstance(self.machine, Machine):
            raise InputError(f"machine must be a Machine, got {type(self.machine).__name__}")


Element = Parameters | Device | Driven | str | None


Plain = Parameters | Device | str | None


def _unpack(front: Element, rear: Element) -> tuple[Plain, Plain, Machine | None]:
    """The elements without their machine, and the machine (one for the car)."""
    machines = {e.machine for e in (front, rear) if isinstance(e, Driven)}
    if len(machines) > 1:
        raise InputError("a car's driven absorbers share one machine model")
    machine = machines.pop() if machines else None
    plain: list[Plain] = [e.device if isinstance(e, Driven) else e for e in (front, rear)]
    if machine is not None and any(
        isinstance(e, Parameters | Device) and not isinstance(o, Driven)
        for e, o in zip(plain, (front, rear), strict=True)
    ):
        raise InputError("either every absorber of the car is driven through the machine or none")
    return plain[0], plain[1], machine


@dataclass(frozen=True)
class GeneralizedPlant:
    """The linear model a controller is designed on (one design).

    Attributes
    ----------
    A, B_w, B_u : numpy.ndarray
        ``(n, n)``, ``(n, k)`` [per m/s of road speed] and ``(n, m)``
        [per N of command].
    outputs : dict of str to (numpy.ndarray, numpy.ndarray, numpy.ndarray)
        Performance output name -> ``(C, D_w, D_u)``: body (and pitch)
        acceleration [m/s^2, rad/s^2], suspension and tyre deflection [m],
        dynamic tyre load [N], the force on the suspension
        (``absorber_force``) and the command's force (``actuator_force``)
        [N]; rear signals carry ``_rear``. A plant with the comfort filter
        has ``weighted_body_acceleration`` [m/s^2] too.
    sensors : dict of str to (numpy.ndarray, numpy.ndarray, numpy.ndarray)
        What a real car and absorber can measure, as ``(C, D_w, D_u)``:
        ``body_acceleration`` [m/s^2], and per corner (``_rear`` for a half
        car's rear) ``suspension_deflection`` [m], ``relative_speed`` [m/s]
        (the deflection's rate), ``wheel_acceleration`` [m/s^2] and, on the
        ``absorber`` model, ``machine_speed`` (``v_eq`` [m/s], the motor's
        encoder through the transmission).
    states : tuple of str
        The name of each state.
    disturbances, commands : tuple of str
        The names of ``w`` (``road_speed``, ``road_speed_rear``) and ``u``
        (``command``, ``command_rear``).
    design_model : str
        ``absorber``, ``ideal`` or ``first-order:HZ``.
    model : RideModel
        The car it came from (its laws at zero): its vehicle, lags and
        static loads.
    comfort_filter : tuple of numpy.ndarray, optional
        ``(A_f, B_f)`` of the appended ``Wk`` filter, ``x_f' = A_f x_f + B_f a``
        for the body's acceleration ``a``: a state feedback runs it itself.

    """

    A: Array
    B_w: Array
    B_u: Array
    outputs: dict[str, tuple[Array, Array, Array]]
    sensors: dict[str, tuple[Array, Array, Array]]
    states: tuple[str, ...]
    disturbances: tuple[str, ...]
    commands: tuple[str, ...]
    design_model: str
    model: RideModel
    comfort_filter: tuple[Array, Array] | None = None

    def output(self, name: str) -> tuple[Array, Array, Array]:
        """``(C, D_w, D_u)`` of one performance output.

        Parameters
        ----------
        name : str
            A key of :attr:`outputs`.

        Returns
        -------
        tuple of numpy.ndarray
            ``(C, D_w, D_u)``, shapes ``(n,)``, ``(k,)`` and ``(m,)``.

        """
        if name not in self.outputs:
            raise InputError(
                f"output = {name!r} is not allowed: this plant has {', '.join(self.outputs)}"
            )
        return self.outputs[name]

    def sensor(self, name: str) -> tuple[Array, Array, Array]:
        """``(C, D_w, D_u)`` of one measured output.

        Parameters
        ----------
        name : str
            A key of :attr:`sensors`.

        Returns
        -------
        tuple of numpy.ndarray
            ``(C, D_w, D_u)``, shapes ``(n,)``, ``(k,)`` and ``(m,)``.

        """
        if name not in self.sensors:
            raise InputError(
                f"sensor = {name!r} is not allowed: this plant measures {', '.join(self.sensors)}"
            )
        return self.sensors[name]

    def measured(self, names: tuple[str, ...]) -> tuple[Array, Array, Array]:
        """The measured outputs ``y = C_y x + D_yw w + D_yu u`` of a sensor set.

        Each sensor's noise adds to its reading (``y + v``); it is the
        designer's choice (:mod:`emdamper.control.lqg`), not part of the plant.

        Parameters
        ----------
        names : tuple of str
            Keys of :attr:`sensors`, each once.

        Returns
        -------
        tuple of numpy.ndarray
            ``(C_y, D_yw, D_yu)``, shapes ``(p, n)``, ``(p, k)``, ``(p, m)``.

        Raises
        ------
        InputError
            For an unknown sensor, none, or one named twice.

        """
        if not names or len(set(names)) != len(names):
            raise InputError(
                f"sensors = {', '.join(names) or 'none'} is not allowed: name each sensor "
                f"once, at least one of {', '.join(self.sensors)}"
            )
        rows = [self.sensor(name) for name in names]
        return (
            np.array([r[0] for r in rows]),
            np.array([r[1] for r in rows]),
            np.array([r[2] for r in rows]),
        )

    def to_control(self, sensors: tuple[str, ...] = ()) -> Any:
        """The plant as a python-control ``StateSpace`` with named signals.

        Parameters
        ----------
        sensors : tuple of str
            Measured outputs to add (keys of :attr:`sensors`), each with a
            noise input of its own that adds to its reading (``noise_NAME``
            [the sensor's unit]), for an output-feedback design in
            python-control.

        Returns
        -------
        control.StateSpace
            Inputs ``disturbances``, then the sensors' noises, then
            ``commands``; outputs every performance output, then the
            sensors (``measured_NAME``, a sensor's name being an output's
            too); states :attr:`states`.

        """
        control = require_control()
        names = list(self.outputs)
        C = np.array([self.outputs[k][0] for k in names])
        D_w = np.array([self.outputs[k][1] for k in names])
        D_u = np.array([self.outputs[k][2] for k in names])
        n, p = self.A.shape[0], len(sensors)
        D_v = np.zeros((len(names), p))
        B = np.hstack([self.B_w, np.zeros((n, p)), self.B_u])
        if sensors:
            C_y, D_yw, D_yu = self.measured(sensors)
            C = np.vstack([C, C_y])
            D_w, D_v, D_u = (
                np.vstack([D_w, D_yw]),
                np.vstack([D_v, np.eye(p)]),
                np.vstack([D_u, D_yu]),
            )
        return control.ss(
            self.A,
            B,
            C,
            np.hstack([D_w, D_v, D_u]),
            inputs=[*self.disturbances, *(f"noise_{s}" for s in sensors), *self.commands],
            outputs=[*names, *(f"measured_{s}" for s in sensors)],
            states=list(self.states),
        )


def build_car(
    vehicle: QuarterCar | HalfCar | FullCar,
    front: Element,
    rear: Element,
    laws: dict[str, Law] | None = None,
) -> RideModel:
    """Build a car with a law per commanded corner (one design).

    Parameters
    ----------
    vehicle : QuarterCar, HalfCar or FullCar
        The car (one design).
    front, rear : Parameters, Device, Driven, "ideal" or None
        The elements; a quarter car takes ``front`` only, a full car each
        on both corners of its axle.
    laws : dict of str to Law, optional
        By command name (``command``, ``command_rear``; a full car's
        ``command``, ``command_front_right``, ``command_rear_left``,
        ``command_rear_right``); none by default.

    Returns
    -------
    RideModel
        The loop, with its :attr:`~emdamper.vehicle.loop.RideModel.commands`.

    """
    laws = laws or {}
    if isinstance(vehicle, QuarterCar):
        if vehicle.shape != ():
            raise InputError("controller design takes one vehicle, not a family")
        front, _, machine = _unpack(front, None)
        mode = "current" if machine is not None else "ideal"
        return build_ride(vehicle, front, laws.get("command"), machine, mode)
    if isinstance(vehicle, HalfCar):
        front, rear, machine = _unpack(front, rear)
        return build_half_ride(
            vehicle,
            front,
            rear,
            laws.get("command", Law()),
            laws.get("command_rear", Law()),
            machine,
            "current" if machine is not None else "ideal",
        )
    if isinstance(vehicle, FullCar):
        front, rear, machine = _unpack(front, rear)
        return build_full_ride(
            vehicle,
            [front, front, rear, rear],
            [laws.get("command" + suffix, Law()) for suffix in SUFFIXES],
            machine,
            "current" if machine is not None else "ideal",
        )
    raise InputError(
        f"vehicle must be a QuarterCar, a HalfCar or a FullCar, got {type(vehicle).__name__}"
    )


def _without_warp(
    model: RideModel,
    A: Array,
    B_w: Array,
    B_u: Array,
    outputs: dict[str, tuple[Array, Array, Array]],
) -> tuple[Array, Array, Array, dict[str, tuple[Array, Array, Array]], tuple[str, ...]]:
    """A full car's design model without the road's warp: its last deflection eliminated.

    The road's warp ``l x`` is no state a controller moves (a pole at 0 no
    command reaches, which no Riccati equation takes). On identical tracks
    ``l x = 0``: the last state with a share in it, the rear right tyre's
    deflection, follows from the others, ``x = T y``, and ``y' = S A T y +
    ...`` (``S`` keeping the other rows) is the design model, exact there,
    its states named as the car's.
    """
    warp = np.asarray(model.warp)
    last = int(np.flatnonzero(warp)[-1])
    keep = [i for i in range(A.shape[0]) if i != last]
    T = np.eye(A.shape[0])[:, keep]
    T[last] = -warp[keep] / warp[last]
    reduced = {name: (C @ T, D_w, D_u) for name, (C, D_w, D_u) in outputs.items()}
    states = tuple(model.state_names[i] for i in keep)
    return A[keep] @ T, B_w[keep], B_u[keep], reduced, states


def _design_model(design_model: str) -> tuple[str, float | None]:
    kind, _, hz = design_model.partition(":")
    if kind not in DESIGN_MODELS or (kind == "first-order") != bool(hz):
        raise InputError(
            f"design_model = {design_model!r} is not allowed: use absorber, ideal or "
            "first-order:HZ (the lag's bandwidth in Hz)"
        )
    if not hz:
        return kind, None
    try:
        bandwidth = float(hz)
    except ValueError:
        bandwidth = math.nan
    if not (math.isfinite(bandwidth) and bandwidth > 0.0):
        raise InputError(
            f"first-order bandwidth = {hz!r} Hz is not allowed: it must be a finite number > 0"
        )
    return kind, bandwidth


def _sensors(
    A: Array,
    B_w: Array,
    B_u: Array,
    outputs: dict[str, tuple[Array, Array, Array]],
    states: tuple[str, ...],
    suffixes: list[str],
) -> dict[str, tuple[Array, Array, Array]]:
    """The measured outputs: some are outputs, some states, some their rates."""

    def rate(row: Array) -> tuple[Array, Array, Array]:
        # d(row . x)/dt = row A x + row B_w w + row B_u u
        return row @ A, row @ B_w, row @ B_u

    def state(name: str) -> Array:
        row = np.zeros(len(states))
        row[states.index(name)] = 1.0
        return row

    sensors = {"body_acceleration": outputs["body_acceleration"]}
    for suffix in suffixes:
        deflection = outputs["suspension_deflection" + suffix]
        sensors["suspension_deflection" + suffix] = deflection
        sensors["relative_speed" + suffix] = rate(deflection[0])
        sensors["wheel_acceleration" + suffix] = rate(state("wheel_speed" + suffix))
        # The absorber's own speed: a quarter car names it absorber_v_eq, a
        # half car absorber_v_eq_front and absorber_v_eq_rear, a full car by
        # its corner (absorber_v_eq_front_left ...).
        half = "_front" if suffix == "" else "_rear"
        place = CORNER_BY_SUFFIX.get(suffix, "")
        for name in ("absorber_v_eq" + suffix, "absorber_v_eq" + half, "absorber_v_eq_" + place):
            if name in states:
                row = state(name)
                sensors["machine_speed" + suffix] = (
                    row,
                    np.zeros(B_w.shape[1]),
                    np.zeros(B_u.shape[1]),
                )
                break
    return sensors


def measurements(model: RideModel) -> dict[str, tuple[Array, Array, Array]]:
    """What a car with commanded elements can measure, as ``(C, D_w, D_u)``.

    Parameters
    ----------
    model : RideModel
        A car with its laws at zero and its
        :attr:`~emdamper.vehicle.loop.RideModel.commands` (:func:`build_car`).

    Returns
    -------
    dict of str to (numpy.ndarray, numpy.ndarray, numpy.ndarray)
        The sensors of :attr:`GeneralizedPlant.sensors`, over this car's
        state, road speeds and commands.

    """
    commands = model.commands
    if commands is None:
        raise InputError("this car takes no command, so there is nothing to measure for a loop")
    outputs = {name: (C, D, commands.outputs[name]) for name, (C, D) in model.outputs.items()}
    suffixes = [name.removeprefix("command") for name in commands.names]
    return _sensors(model.A, model.B, commands.B, outputs, model.state_names, suffixes)


#: The prefix of the comfort filter's states in a plant.
COMFORT_STATE = "Wk_filter_"


def _with_comfort(
    A: Array,
    B_w: Array,
    B_u: Array,
    outputs: dict[str, tuple[Array, Array, Array]],
    states: tuple[str, ...],
) -> tuple[Array, Array, Array, dict[str, tuple[Array, Array, Array]], tuple[str, ...]]:
    """The plant with the Wk filter driven by its body acceleration appended."""
    k = B_w.shape[1]
    C, D_w, D_u = outputs["body_acceleration"]
    A2, B2, rows = append_weightings(
        A, np.hstack([B_w, B_u]), C, np.concatenate([D_w, D_u]), ("Wk",)
    )
    q = A2.shape[0] - A.shape[0]
    padded = {
        name: (np.concatenate([C, np.zeros(q)]), D_w, D_u)
        for name, (C, D_w, D_u) in outputs.items()
    }
    C_wk, D_wk = rows["Wk"]
    padded["weighted_body_acceleration"] = (C_wk, D_wk[:k], D_wk[k:])
    names = (*states, *(f"{COMFORT_STATE}{i + 1}" for i in range(q)))
    return A2, B2[:, :k], B2[:, k:], padded, names


def _comfort_filter() -> tuple[Array, Array]:
    A_f, B_f, _, _ = weighting("Wk").state_space()
    return np.asarray(A_f, dtype=float), np.asarray(B_f, dtype=float).reshape(-1, 1)


def generalized_plant(
    vehicle: QuarterCar | HalfCar | FullCar,
    device: Parameters | Device | Driven,
    design_model: str = "absorber",
    rear: Parameters | Device | Driven | None = None,
    comfort: bool = False,
) -> GeneralizedPlant:
    """The generalized plant of a car with an absorber at each commanded corner.

    Parameters
    ----------
    vehicle : QuarterCar, HalfCar or FullCar
        The car (one design).
    device : Parameters, Device or Driven
        The absorber (at both axles of a half car unless ``rear`` is given),
        or a :class:`Driven` one, commanded through its machine's current
        loop; only the ``absorber`` design model uses it.
    design_model : str
        ``absorber``, ``ideal`` or ``first-order:HZ`` (module docstring).
    rear : Parameters, Device or Driven, optional
        A half car's rear absorber, when it differs.
    comfort : bool
        Append the ISO 2631-1 ``Wk`` filter driven by the body's
        acceleration, its states last (``Wk_filter_1``, ...), and the output
        ``weighted_body_acceleration`` [m/s^2] that a cost may weight
        instead of the plain acceleration. A controller designed on it runs
        the filter itself, from the body's accelerometer.

    Returns
    -------
    GeneralizedPlant
        The model with the road speeds and the commands as inputs.

    Raises
    ------
    InputError
        For an unknown design model, a bandwidth that is not positive, or
        a vehicle family.

    """
    if not isinstance(device, Parameters | Device | Driven):
        raise InputError(
            f"device must be Parameters, a Device or Driven, got {type(device).__name__}"
        )
    kind, bandwidth = _design_model(design_model)
    front: Element = device if kind == "absorber" else "ideal"
    back: Element = (rear if rear is not None else device) if kind == "absorber" else "ideal"
    model = build_car(vehicle, front, back)
    assert model.commands is not None  # every corner has an element here
    commands = model.commands
    suffixes = [name.removeprefix("command") for name in commands.names]
    outputs = {name: (C, D, commands.outputs[name]) for name, (C, D) in model.outputs.items()}
    A, B_w, B_u, states = model.A, model.B, commands.B, model.state_names
    if model.warp is not None:
        A, B_w, B_u, outputs, states = _without_warp(model, A, B_w, B_u, outputs)
    if bandwidth is not None:
        # The lag's force is a state: F' = omega_c (u - F); every direct term
        # of the ideal force moves onto it.
        n, m = B_u.shape
        omega = 2.0 * math.pi * bandwidth
        A = np.block([[A, B_u], [np.zeros((m, n)), -omega * np.eye(m)]])
        B_w = np.vstack([B_w, np.zeros((m, B_w.shape[1]))])
        B_u = np.vstack([np.zeros((n, m)), omega * np.eye(m)])
        outputs = {
            name: (np.concatenate([C, D_u]), D_w, np.zeros(m))
            for name, (C, D_w, D_u) in outputs.items()
        }
        states = (*states, *(f"absorber_force{s}" for s in suffixes))
    if comfort:
        A, B_w, B_u, outputs, states = _with_comfort(A, B_w, B_u, outputs, states)
    return GeneralizedPlant(
        A=A,
        B_w=B_w,
        B_u=B_u,
        outputs=outputs,
        sensors=_sensors(A, B_w, B_u, outputs, states, suffixes),
        states=states,
        disturbances=tuple(
            name.replace("dynamic_tyre_load", "road_speed") for name in model.static_loads
        ),
        commands=commands.names,
        design_model=design_model,
        model=model,
        comfort_filter=_comfort_filter() if comfort else None,
    )
