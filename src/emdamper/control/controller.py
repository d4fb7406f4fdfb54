"""A state-feedback controller, and its loop on a real car and element.

A controller designed on one model (:mod:`emdamper.control.plant`) feeds
back that model's states. On the car it is evaluated on, each design state
is read from what the evaluation model has: the car's states by name, the
absorber's states by name, and a first-order design's lag force from the
force that reaches the suspension. The commands this gives,
``u = -K (M x + D_M u)``, are folded into the car as feedback laws
(:class:`~emdamper.vehicle.loop.Law`), so that every analysis of a
:class:`~emdamper.vehicle.loop.RideModel` runs on the closed loop: the
exact ride metrics, transmissibilities, stability with its unstable modes
named, time runs with the machines' limits.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from emdamper.control.plant import Element, build_car
from emdamper.display import Displayed, Table
from emdamper.errors import InputError
from emdamper.vehicle.half_car import HalfCar
from emdamper.vehicle.loop import Law, RideModel
from emdamper.vehicle.quarter_car import QuarterCar

__all__ = ["Controller", "closed_loop", "feedback", "readings"]

Array = NDArray[np.float64]


@dataclass(frozen=True, repr=False)
class Controller(Displayed):
    """A state-feedback controller ``u = -K x`` and how it was designed.

    Attributes
    ----------
    method : str
        ``lqr``.
    design_model : str
        The model it was designed on (``absorber``, ``ideal``,
        ``first-order:HZ``).
    states, commands : tuple of str
        The design model's states, and the commands ``u`` [N].
    gain : numpy.ndarray
        ``K``, ``(m, n)`` [N per unit state].
    weights : dict of str to float
        The cost's weights, in SI units (each multiplies the square of its
        output).
    closed_loop_poles : numpy.ndarray of complex
        The poles of the design model's closed loop [1/s].
    cost : float
        The stationary cost ``J`` when each road speed is independent white
        noise of unit intensity (``E[w(t) w(t + tau)] = delta(tau)``
        (m/s)^2 s): ``trace(B_w' P B_w)``. ``J`` scales with the intensity.

    """

    method: str
    design_model: str
    states: tuple[str, ...]
    commands: tuple[str, ...]
    gain: Array
    weights: dict[str, float]
    closed_loop_poles: NDArray[np.complex128]
    cost: float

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
            ("slowest_pole", float(np.max(self.closed_loop_poles.real)), "1/s"),
            ("cost", self.cost, ""),
            *((f"weight {k}", v, "SI") for k, v in self.weights.items()),
        ]
        return Table(f"Controller ({self.method})", rows)


def _readings(controller: Controller, model: RideModel) -> tuple[Array, Array]:
    """Each design state as ``M x + D_M u`` of the evaluation model."""
    commands = model.commands
    assert commands is not None
    n, m = model.A.shape[-1], len(commands.names)
    M = np.zeros((len(controller.states), n))
    D = np.zeros((len(controller.states), m))
    for i, name in enumerate(controller.states):
        if name in model.state_names:
            M[i, model.state_names.index(name)] = 1.0
        elif name in model.outputs and name.startswith("absorber_force"):
            # A first-order design's lag force: the force on the suspension.
            M[i] = model.outputs[name][0]
            D[i] = commands.outputs[name]
        else:
            raise InputError(
                f"the controller feeds back state {name!r}, which the car it is evaluated "
                f"on does not have (its states: {', '.join(model.state_names)}); a design "
                "on the absorber model needs the absorber to run on"
            )
    return M, D


def closed_loop(
    controller: Controller,
    vehicle: QuarterCar | HalfCar,
    element: Element,
    rear: Element = None,
    label: str = "",
) -> RideModel:
    """The car with the controller commanding its elements.

    Parameters
    ----------
    controller : Controller
        The controller.
    vehicle : QuarterCar or HalfCar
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
    model, rows = feedback(controller, vehicle, element, rear)
    assert model.commands is not None
    laws = {
        name: Law("feedback", row=tuple(row))
        for name, row in zip(model.commands.names, rows, strict=True)
    }
    closed = build_car(vehicle, element, _rear(element, rear), laws)
    return replace(closed, label=label) if label else closed


def _rear(element: Element, rear: Element) -> Element:
    """A half car's rear element: the front one unless given."""
    return element if rear is None else rear


def readings(
    controller: Controller, vehicle: QuarterCar | HalfCar, element: Element, rear: Element = None
) -> tuple[RideModel, Array, Array]:
    """The car with no law, and how it gives each state the controller feeds back.

    Parameters
    ----------
    controller : Controller
        The controller.
    vehicle : QuarterCar or HalfCar
        The car (one design).
    element, rear : Parameters, Device or "ideal"
        The elements, as for :func:`closed_loop`.

    Returns
    -------
    model : RideModel
        The car with its laws at zero (its ``commands`` are the controller's).
    M, D : numpy.ndarray
        Each design state as ``M x + D u`` over this car's state and
        commands, shapes ``(n_design, n)`` and ``(n_design, m)``.

    Raises
    ------
    InputError
        When the car's commands are not the controller's, or the controller
        feeds back a state the car does not have.

    """
    model = build_car(vehicle, element, _rear(element, rear))
    if model.commands is None or model.commands.names != controller.commands:
        have = model.commands.names if model.commands is not None else ()
        raise InputError(
            f"the controller commands {', '.join(controller.commands)}, this car's elements "
            f"take {', '.join(have) or 'no command'}"
        )
    M, D = _readings(controller, model)
    return model, M, D


def feedback(
    controller: Controller, vehicle: QuarterCar | HalfCar, element: Element, rear: Element = None
) -> tuple[RideModel, Array]:
    """The car with no law and the commands' rows ``u = F x`` the controller gives on it.

    Parameters
    ----------
    controller : Controller
        The controller.
    vehicle : QuarterCar or HalfCar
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
        As :func:`readings`, and for a feedback of the actuator force that
        closes an algebraic loop on this car.

    """
    model, M, D = readings(controller, vehicle, element, rear)
    K = controller.gain
    # u = -K (M x + D u)  =>  u = -(I + K D)^-1 K M x
    loop = np.eye(K.shape[0]) + K @ D
    if abs(np.linalg.det(loop)) < 1e-12:
        raise InputError(
            "the controller's feedback of the actuator force closes an algebraic loop "
            "(1 + K D = 0) on this car: it cannot run on it"
        )
    rows = np.asarray(-np.linalg.solve(loop, K @ M), dtype=np.float64)
    return model, rows
