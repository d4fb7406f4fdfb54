"""A linear controller, and its loop on a real car and element.

A controller is a linear system from what it reads, ``y``, to the commands
``u`` [N]::

    x_k' = A_k x_k + B_k y,        u = C_k x_k + D_k y.

A state-feedback design (LQR) has no states of its own (``u = -K x``) and
reads the design model's states; an output-feedback design (LQG, H2,
H-infinity) reads sensors (:attr:`~emdamper.control.plant.GeneralizedPlant.sensors`).

On the car it is evaluated on, what the controller reads is taken from what
that car has: each design state by name (the car's and the absorber's
states, and a first-order design's lag force from the force that reaches
the suspension), each sensor by name. A state feedback gives the commands
``u = -K (M x + D_M u)``, folded into the car as feedback laws
(:class:`~emdamper.vehicle.loop.Law`); an output feedback adds its own
states to the car's (:mod:`emdamper.control.closure`). Either way every
analysis of a :class:`~emdamper.vehicle.loop.RideModel` runs on the closed
loop: the exact ride metrics, transmissibilities, stability with its
unstable modes named, time runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from emdamper.control.closure import close
from emdamper.control.plant import Element, build_car, measurements
from emdamper.display import Displayed, Table
from emdamper.errors import InputError
from emdamper.interop import require_control
from emdamper.vehicle.full_car import FullCar
from emdamper.vehicle.half_car import HalfCar
from emdamper.vehicle.loop import Law, RideModel
from emdamper.vehicle.quarter_car import QuarterCar

__all__ = ["Controller", "closed_loop", "feedback", "readings"]

Array = NDArray[np.float64]


@dataclass(frozen=True, repr=False)
class Controller(Displayed):
    """A linear controller and how it was designed.

    Attributes
    ----------
    method : str
        ``lqr`` (state feedback ``u = -K x``), ``lqg``, ``h2`` or ``hinf``
        (output feedback from :attr:`sensors`).
    design_model : str
        The model it was designed on (``absorber``, ``ideal``,
        ``first-order:HZ``).
    states, commands : tuple of str
        The design model's states, and the commands ``u`` [N].
    gain : numpy.ndarray
        ``K``, ``(m, n)`` [N per unit state]: the state-feedback gain (for
        an LQG design, the one applied to the state estimate; zeros for an
        H-infinity design, which has none: its controller is :attr:`system`).
    weights : dict of str to float
        The cost's weights, in SI units (each multiplies the square of its
        output).
    closed_loop_poles : numpy.ndarray of complex
        The poles of the design model's closed loop [1/s].
    cost : float
        The stationary cost ``J`` when each road speed is independent white
        noise of unit intensity (``E[w(t) w(t + tau)] = delta(tau)``
        (m/s)^2 s): ``trace(B_w' P B_w)``. ``J`` scales with the intensity.
        An output-feedback design gives its cost under the road intensity
        and sensor noise it was designed for.
    sensors : tuple of str
        What an output-feedback controller reads (empty for state feedback).
    system : tuple of numpy.ndarray, optional
        ``(A_k, B_k, C_k, D_k)`` of an output-feedback controller, shapes
        ``(q, q)``, ``(q, p)``, ``(m, q)``, ``(m, p)`` for ``q`` states and
        ``p`` sensors [SI units of the commands and sensors].
    controller_states : tuple of str
        The names of its ``q`` states.
    noise : dict of str to float
        Per sensor, the one-sided spectral density of its noise it was
        designed for [sensor unit/sqrt(Hz)]; ``road_intensity`` the road
        speed's two-sided intensity [(m/s)^2 s].
    gamma : float, optional
        An H-infinity design's achieved bound on the peak gain of its design
        loop, from the scaled road and noise to the weighted outputs [1].

    """

    method: str
    design_model: str
    states: tuple[str, ...]
    commands: tuple[str, ...]
    gain: Array
    weights: dict[str, float]
    closed_loop_poles: NDArray[np.complex128]
    cost: float
    sensors: tuple[str, ...] = ()
    system: tuple[Array, Array, Array, Array] | None = None
    controller_states: tuple[str, ...] = ()
    noise: dict[str, float] = field(default_factory=dict)
    gamma: float | None = None

    @property
    def inputs(self) -> tuple[str, ...]:
        """What it reads: the sensors, or the design states of a state feedback."""
        return self.sensors if self.system is not None else self.states

    def realization(self) -> tuple[Array, Array, Array, Array]:
        """The controller as ``(A_k, B_k, C_k, D_k)`` from :attr:`inputs` to the commands.

        Returns
        -------
        tuple of numpy.ndarray
            ``x_k' = A_k x_k + B_k y``, ``u = C_k x_k + D_k y``; a state
            feedback has no states (``D_k = -K``).

        """
        if self.system is not None:
            return self.system
        m, n = self.gain.shape
        return np.zeros((0, 0)), np.zeros((0, n)), np.zeros((m, 0)), -self.gain

    def to_control(self) -> Any:
        """The controller as a python-control ``StateSpace`` with named signals.

        Returns
        -------
        control.StateSpace
            Inputs :attr:`inputs`, outputs :attr:`commands`.

        """
        control = require_control()
        A, B, C, D = self.realization()
        return control.ss(
            A,
            B,
            C,
            D,
            inputs=list(self.inputs),
            outputs=list(self.commands),
            states=list(self.controller_states) or None,
        )

    def to_scipy(self) -> Any:
        """The controller as a SciPy ``StateSpace``.

        Returns
        -------
        scipy.signal.StateSpace
            From :attr:`inputs` to :attr:`commands`, in that order.

        """
        from scipy import signal  # (SciPy loads when the system is asked for)

        return signal.StateSpace(*self.realization())

    def discretized(self, sample_rate_hz: float, method: str = "zoh") -> tuple[Array, ...]:
        """The controller for a computer running at ``sample_rate_hz``.

        Parameters
        ----------
        sample_rate_hz : float
            The sample rate [Hz], finite and > 0.
        method : {"zoh", "tustin"}
            Zero-order hold of its input, or the bilinear (Tustin) map.

        Returns
        -------
        tuple of numpy.ndarray
            ``(A_d, B_d, C_d, D_d)``: ``x_k[i+1] = A_d x_k[i] + B_d y[i]``,
            ``u[i] = C_d x_k[i] + D_d y[i]``.

        Raises
        ------
        InputError
            For a rate that is not a finite number > 0 or an unknown method.

        """
        rate = float(sample_rate_hz)
        if not (math.isfinite(rate) and rate > 0.0):
            raise InputError(
                f"sample_rate_hz = {sample_rate_hz!r} Hz is not allowed: it must be a "
                "finite number > 0"
            )
        if method not in ("zoh", "tustin"):
            raise InputError(f"method = {method!r} is not allowed: use zoh or tustin")
        A, B, C, D = self.realization()
        if A.shape[0] == 0:
            return A, B, C, D  # a gain runs as it is at any rate
        from scipy import signal

        discrete = signal.cont2discrete(
            (A, B, C, D), 1.0 / rate, "zoh" if method == "zoh" else "bilinear"
        )
        return tuple(np.asarray(x, dtype=np.float64) for x in discrete[:4])

    @property
    def stable(self) -> bool:
        """Whether the design model's closed loop is stable."""
        return bool(np.all(self.closed_loop_poles.real < 0.0))

    def _table(self) -> Table:
        rows = [
            ("design_model", self.design_model, ""),
            ("states", len(self.states), ""),
            ("commands", ", ".join(self.commands), ""),
            ("stable", self.stable, ""),
            ("sensors", ", ".join(self.sensors) or "the design states", ""),
            ("controller_states", len(self.controller_states), ""),
            ("slowest_pole", float(np.max(self.closed_loop_poles.real)), "1/s"),
            ("cost", self.cost, ""),
            *((("gamma", self.gamma, ""),) if self.gamma is not None else ()),
            *((f"weight {k}", v, "SI") for k, v in self.weights.items()),
        ]
        return Table(f"Controller ({self.method})", rows)


def _state_row(name: str, model: RideModel) -> tuple[Array, Array]:
    """A design state as ``(M, D_M)``, ``M x + D_M u`` of the evaluation model."""
    commands = model.commands
    assert commands is not None
    if name in model.state_names:
        M = np.zeros(model.A.shape[-1])
        M[model.state_names.index(name)] = 1.0
        return M, np.zeros(len(commands.names))
    if name in model.outputs and name.startswith("absorber_force"):
        # A first-order design's lag force: the force on the suspension.
        return model.outputs[name][0], commands.outputs[name]
    raise InputError(
        f"the controller feeds back state {name!r}, which the car it is evaluated "
        f"on does not have (its states: {', '.join(model.state_names)}); a design "
        "on the absorber model needs the absorber to run on"
    )


def _reads(controller: Controller, model: RideModel) -> tuple[Array, Array, Array]:
    """What the controller reads on the evaluation model, ``M x + D_u u + D_w w``.

    Each input is a sensor of the car (:func:`~emdamper.control.plant.measurements`)
    or a design state read as it is (a state feedback's).
    """
    sensors = measurements(model)
    k = model.B.shape[-1]
    M, D_u, D_w = [], [], []
    for name in controller.inputs:
        if name in sensors:
            C, Dw, Du = sensors[name]
        elif controller.system is not None and name not in controller.states:
            raise InputError(
                f"the controller reads {name}, which the car it is evaluated on cannot "
                f"measure (it measures {', '.join(sensors)})"
            )
        else:
            (C, Du), Dw = _state_row(name, model), np.zeros(k)
        M.append(C)
        D_u.append(Du)
        D_w.append(Dw)
    return np.array(M), np.array(D_u), np.array(D_w)


def closed_loop(
    controller: Controller,
    vehicle: QuarterCar | HalfCar | FullCar,
    element: Element,
    rear: Element = None,
    label: str = "",
) -> RideModel:
    """The car with the controller commanding its elements.

    Parameters
    ----------
    controller : Controller
        The controller.
    vehicle : QuarterCar, HalfCar or FullCar
        The car to run it on (one design).
    element : Parameters, Device or "ideal"
        The element it commands (a half car's front one, and the rear one
        too unless ``rear`` is given): the real absorber, or an ideal
        actuator.
    rear : Parameters, Device or "ideal", optional
        A half car's rear element.
    label : str
        For tables and legends.

    Returns
    -------
    RideModel
        The closed loop, for every analysis of the vehicle wing.

    Raises
    ------
    InputError
        When the car's commands are not the controller's, or the controller
        feeds back a state the car does not have.

    """
    back = _rear(element, rear)
    if controller.system is not None:
        model, M, D_u, D_w = _open(controller, vehicle, element, rear)
        closed = close(
            lambda laws: build_car(vehicle, element, back, laws),
            model,
            (M, D_u, D_w),
            controller.realization(),
            controller.controller_states,
        )
        return replace(closed, label=label) if label else closed
    model, rows = feedback(controller, vehicle, element, rear)
    assert model.commands is not None
    laws = {
        name: Law("feedback", row=tuple(row))
        for name, row in zip(model.commands.names, rows, strict=True)
    }
    closed = build_car(vehicle, element, back, laws)
    return replace(closed, label=label) if label else closed


def _rear(element: Element, rear: Element) -> Element:
    """A half car's rear element: the front one unless given."""
    return element if rear is None else rear


def _open(
    controller: Controller, vehicle: QuarterCar | HalfCar | FullCar, element: Element, rear: Element
) -> tuple[RideModel, Array, Array, Array]:
    """The car with no law, and what the controller reads on it."""
    model = build_car(vehicle, element, _rear(element, rear))
    if model.commands is None or model.commands.names != controller.commands:
        have = model.commands.names if model.commands is not None else ()
        raise InputError(
            f"the controller commands {', '.join(controller.commands)}, this car's elements "
            f"take {', '.join(have) or 'no command'}"
        )
    return (model, *_reads(controller, model))


def readings(
    controller: Controller,
    vehicle: QuarterCar | HalfCar | FullCar,
    element: Element,
    rear: Element = None,
) -> tuple[RideModel, Array, Array]:
    """The car with no law, and how it gives what the controller reads.

    Parameters
    ----------
    controller : Controller
        The controller.
    vehicle : QuarterCar, HalfCar or FullCar
        The car (one design).
    element, rear : Parameters, Device or "ideal"
        The elements, as for :func:`closed_loop`.

    Returns
    -------
    model : RideModel
        The car with its laws at zero (its ``commands`` are the controller's).
    M, D : numpy.ndarray
        Each of :attr:`Controller.inputs` (the design states it feeds back,
        or its sensors) as ``M x + D u`` over this car's state and
        commands, shapes ``(p, n)`` and ``(p, m)``.

    Raises
    ------
    InputError
        When the car's commands are not the controller's, or the controller
        reads a state or a sensor the car does not have.

    """
    model, M, D, _ = _open(controller, vehicle, element, rear)
    return model, M, D


def feedback(
    controller: Controller,
    vehicle: QuarterCar | HalfCar | FullCar,
    element: Element,
    rear: Element = None,
) -> tuple[RideModel, Array]:
    """The car with no law and the commands' rows ``u = F x`` the controller gives on it.

    Parameters
    ----------
    controller : Controller
        The controller.
    vehicle : QuarterCar, HalfCar or FullCar
        The car (one design).
    element, rear : Parameters, Device or "ideal"
        The elements, as for :func:`closed_loop`.

    Returns
    -------
    model : RideModel
        The car with its laws at zero.
    F : numpy.ndarray
        ``(m, n)`` [N per unit state].

    Raises
    ------
    InputError
        As :func:`readings`, for a feedback of the actuator force that
        closes an algebraic loop on this car, and for an output-feedback
        controller (it has states of its own: :func:`closed_loop` adds them).

    """
    if controller.system is not None:
        raise InputError(
            f"a {controller.method} controller has states of its own: it is no row over "
            "the car's state (closed_loop adds its states to the car's)"
        )
    model, M, D = readings(controller, vehicle, element, rear)
    K = -controller.realization()[3]
    # u = -K (M x + D u)  =>  u = -(I + K D)^-1 K M x
    loop = np.eye(K.shape[0]) + K @ D
    if abs(np.linalg.det(loop)) < 1e-12:
        raise InputError(
            "the controller's feedback of the actuator force closes an algebraic loop "
            "(1 + K D = 0) on this car: it cannot run on it"
        )
    rows = np.asarray(-np.linalg.solve(loop, K @ M), dtype=np.float64)
    return model, rows
