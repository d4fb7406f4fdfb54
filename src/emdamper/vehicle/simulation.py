"""Time-domain ride runs: the quarter or half car over a road record.

The closed loop of :func:`emdamper.vehicle.quarter_car.build_ride`, extended with the
ISO 2631-1 ``Wk`` filter so that the weighted body acceleration is a signal
too, is stepped with the exact update of :mod:`emdamper.simulation.discretization`
(the road speed held linearly between samples by default) and the compiled
recursion of the absorber's simulation. A run over a long random road
estimates the stationary metrics that :func:`emdamper.vehicle.metrics.ride_metrics`
computes exactly (a cross-check, with the statistical error of a finite
record); a run over an event gives its transient.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from emdamper._threads import one_blas_thread
from emdamper.errors import InputError
from emdamper.simulation.discretization import HOLDS, discretize
from emdamper.simulation.engine import Limits, run_linear, run_nonlinear
from emdamper.simulation.forms import along
from emdamper.simulation.plant import Plant
from emdamper.simulation.signals import Record
from emdamper.vehicle.full_car import CORNER_BY_SUFFIX
from emdamper.vehicle.handling import Manoeuvre
from emdamper.vehicle.loop import RideModel

__all__ = ["RideRun", "simulate_ride"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class RideRun:
    """Time histories of a ride run.

    Attributes
    ----------
    time : numpy.ndarray
        [s]
    signals : dict of str to numpy.ndarray
        ``road_velocity`` [m/s] and every output of the ride model
        (``body_acceleration`` [m/s^2], ``suspension_deflection`` [m],
        ``tyre_deflection`` [m], ``dynamic_tyre_load`` [N],
        ``absorber_force`` [N], ``actuator_force`` [N]), plus
        ``weighted_body_acceleration`` [m/s^2] (``Wk``).
    power : dict of str to numpy.ndarray
        The model's power forms at the samples [W]: each mechanical
        dissipation, ``harvest`` (what the machine takes from the
        mechanics) and, with a machine model, ``copper`` and ``load``.

    """

    time: Array
    signals: dict[str, Array]
    power: dict[str, Array]

    def rms(self, settle: float = 0.0) -> dict[str, float]:
        """RMS of every signal after a settling time, and the mean of every power.

        Parameters
        ----------
        settle : float
            Time left out at the start [s], >= 0.

        Returns
        -------
        dict of str to float
            Each signal's RMS [its unit], and ``mean_<power>`` [W].

        Raises
        ------
        InputError
            When fewer than two samples are left.

        """
        keep = self.time >= self.time[0] + settle
        if keep.sum() < 2:
            raise InputError(f"settle = {settle!r} s leaves fewer than two samples")
        result = {k: float(np.sqrt(np.mean(v[keep] ** 2))) for k, v in self.signals.items()}
        result.update({f"mean_{k}": float(np.mean(v[keep])) for k, v in self.power.items()})
        return result


def _plant(model: RideModel) -> tuple[Plant, list[str]]:
    # The loop with the Wk filter appended, as a plant with the road speed as
    # its first input (the other two input columns are unused).
    A, B, weighted = model.weighted(("Wk",))
    C_w, D_w = weighted["Wk"]
    n, n_model, k = A.shape[0], model.A.shape[0], B.shape[1]
    names = [*model.outputs, "weighted_body_acceleration"]
    C = np.zeros((len(names), n))
    D = np.zeros((len(names), max(3, k)))
    for i, name in enumerate(model.outputs):
        C[i, :n_model], D[i, :k] = model.outputs[name]
    C[-1], D[-1, :k] = C_w, D_w
    B3 = np.zeros((n, max(3, k)))
    B3[:, :k] = B  # one column per input: roads (front, rear), then machine forces
    stored = np.zeros((n, n))
    # Energy weights of the vehicle's states: they scale the discretisation.
    if model.energy_weights is not None:
        stored[:n_model, :n_model] = np.diag(model.energy_weights)
    plant = Plant(
        A=A,
        B=B3,
        C=C,
        D=D,
        states=tuple(f"x{i}" for i in range(n)),
        outputs=tuple(names),
        stored=stored,
        forms={},
        balance={},
    )
    return plant, names


@one_blas_thread()  # thin products: (K, n) by (n, outputs)
def simulate_ride(
    model: RideModel,
    road: Record,
    hold: str = "foh",
    rear: Record | tuple[Record, Record] | None = None,
    limits: Limits | None = None,
    speed: float | None = None,
    right: Record | None = None,
    manoeuvre: Manoeuvre | None = None,
) -> RideRun:
    """Drive ``model`` over a road record (:mod:`emdamper.vehicle.road` builds them).

    Parameters
    ----------
    model : RideModel
        A stable closed loop (an unstable one is refused with its modes).
    road : Record
        Uniform samples of the road speed (``velocity`` [m/s]) under the
        (front) wheel.
    hold : {"foh", "zoh"}
        How the road speed is held between samples.
    rear : Record or tuple of Record, optional
        For a half car, the road under the rear wheel (the builders of
        :mod:`emdamper.vehicle.road` give it exactly with their ``delay``);
        for a full car, the left and the right rear wheels' pair, in place
        of ``speed``.
    limits : Limits, optional
        The machine's force and power limits and a Coulomb friction, for a
        vehicle with absorbers (each machine of a half car has them): the
        law's force is limited at every step by the nonlinear engine of
        :mod:`emdamper.simulation.engine` (a machine's current limit is one
        of them).
    speed : float, optional
        Vehicle speed [m/s], for a half car without ``rear``: the front
        record is shifted by the delay ``(a + b) / speed`` with linear
        interpolation (exact when the delay is a whole number of steps),
        and is zero before the record starts. A full car needs it: its
        rear wheels follow the front ones' tracks.
    right : Record, optional
        For a full car, the road speed on the right track (``road`` is the
        left one); the same as ``road`` by default (identical tracks). An
        event under one side's wheels: the event on one track, a flat road
        (zero speed) on the other.
    manoeuvre : Manoeuvre, optional
        For a full car, the body's lateral and longitudinal accelerations
        (:mod:`emdamper.vehicle.handling`), sampled as the road is.

    Returns
    -------
    RideRun
        The time histories of every output and power.

    Raises
    ------
    InputError
        For an unstable loop (with its modes), a road without speed, a rear
        record for a quarter car, a half car given both ``rear`` and
        ``speed`` or neither, and bad limits; a right track or a manoeuvre
        for a car that is not a full car, or a manoeuvre that is not
        sampled as the road.

    """
    if hold not in HOLDS:
        raise InputError(f"hold = {hold!r} is not allowed: hold must be one of {', '.join(HOLDS)}")
    unstable = model.unstable_modes()
    if unstable:
        modes = ", ".join(
            f"{m['frequency_hz']:.3g} Hz (growth {m['growth_rate']:.3g} 1/s)" for m in unstable
        )
        raise InputError(f"the closed loop is unstable ({modes}); it is not simulated")
    if road.velocity is None:
        raise InputError("the road record needs its speed (velocity [m/s])")
    dt = road.step
    roads = _road_inputs(model, road, rear, speed, right)
    if manoeuvre is not None:
        model, roads = _with_handling(model, roads, road, manoeuvre)
    if limits is not None and limits.active:
        return _limited_run(model, road, roads, dt, hold, limits)
    plant, names = _plant(model)
    # Only the roads' columns: the machine-force columns are unused here.
    k = roads.shape[1]
    discrete = discretize(plant, dt, energy=False, integrals=False, columns=slice(0, k))
    index = np.zeros(1, dtype=np.int64)
    X, _, _ = run_linear(discrete, roads[None], hold, np.zeros((1, plant.n_states)), index, index)
    states = X[0]
    Y = states @ plant.C.T + roads @ plant.D[:, :k].T
    signals = {"road_velocity": roads[:, 0], **{name: Y[:, i] for i, name in enumerate(names)}}
    n_model = model.A.shape[0]
    x = states[:, :n_model]
    power = along(model.power_forms, x)
    return RideRun(time=np.asarray(road.time, dtype=float), signals=signals, power=power)


def _with_handling(
    model: RideModel, roads: Array, road: Record, manoeuvre: Manoeuvre
) -> tuple[RideModel, Array]:
    """The model with the manoeuvre's two accelerations as inputs after the roads."""
    handling = model.handling
    if handling is None:
        raise InputError("a manoeuvre needs a full car (its body's roll and pitch)")
    if manoeuvre.time.shape != road.time.shape or not np.allclose(manoeuvre.time, road.time):
        raise InputError(
            f"the manoeuvre has {manoeuvre.time.size} samples from {manoeuvre.time[0]:g} s "
            f"and the road {road.time.size} from {road.time[0]:g} s: sample them alike"
        )
    k = roads.shape[1]

    def widened(
        outputs: dict[str, tuple[Array, Array]], width: int
    ) -> dict[str, tuple[Array, Array]]:
        # The handling's direct terms go in right after the roads' columns.
        result = {}
        for name, (C, D) in outputs.items():
            D_new = np.zeros(width + 2)
            D_new[:k], D_new[k + 2 :] = D[:k], D[k:]
            D_new[k : k + 2] = handling.outputs.get(name, 0.0)
            result[name] = (C, D_new)
        return result

    loop = model.open_loop
    if loop is not None:
        B_open = np.hstack([loop.B[:, :k], handling.B, loop.B[:, k:]])
        loop = replace(loop, B=B_open, outputs=widened(loop.outputs, loop.B.shape[1]))
    model = replace(
        model,
        B=np.hstack([model.B, handling.B]),
        outputs=widened(model.outputs, k),
        lags=(*model.lags, 0.0, 0.0),
        open_loop=loop,
    )
    accelerations = np.column_stack([manoeuvre.lateral, manoeuvre.longitudinal])
    return model, np.hstack([roads, accelerations])


def _road_inputs(
    model: RideModel,
    road: Record,
    rear: Record | tuple[Record, Record] | None,
    speed: float | None,
    right: Record | None = None,
) -> Array:
    """The road speed under each wheel, shape ``(samples, k)`` (:func:`simulate_ride`)."""
    front = np.asarray(road.velocity)
    roads = np.zeros((front.size, model.B.shape[1]))
    roads[:, 0] = front
    if model.tracks:
        return _tracks(model, road, rear, speed, right)
    if right is not None:
        raise InputError("right is a full car's right track; this model has one track")
    if isinstance(rear, tuple):
        raise InputError("a pair of rear records is a full car's; this car has one rear wheel")
    if roads.shape[1] == 1:
        if rear is not None:
            raise InputError("rear is a half car's rear road; this model has one road input")
        return roads
    if rear is not None:
        if speed is not None:
            raise InputError(
                "give the rear road record or the speed, not both: the record fixes the delay"
            )
        if rear.velocity is None or rear.velocity.shape != front.shape:
            raise InputError("the rear road record must have the front's samples")
        roads[:, 1] = rear.velocity
        return roads
    t = road.time
    roads[:, 1] = np.interp(t - model.delays(speed)[1], t, front, left=0.0)
    return roads


def _tracks(
    model: RideModel,
    road: Record,
    rear: Record | tuple[Record, Record] | None,
    speed: float | None,
    right: Record | None,
) -> Array:
    """A full car's four wheels: each on its track, the rear ones delayed (or given)."""
    left = np.asarray(road.velocity)

    def samples(record: Record | None, what: str) -> Array:
        if record is None:
            return left
        if record.velocity is None or record.velocity.shape != left.shape:
            raise InputError(f"the {what} record must have the front left one's samples")
        return np.asarray(record.velocity)

    front = (left, samples(right, "right track's"))
    if rear is not None:
        if speed is not None or not isinstance(rear, tuple) or len(rear) != 2:
            raise InputError(
                "a full car's rear wheels take the speed (their tracks delayed) or a pair of "
                "rear records (left, right), not both"
            )
        behind = (samples(rear[0], "rear left"), samples(rear[1], "rear right"))
        return np.column_stack([*front, *behind])
    if speed is None:
        raise InputError("a full car's rear wheels meet its tracks later: give the speed")
    t = road.time
    roads = np.zeros((left.size, len(model.tracks)))
    for i, (track, delay) in enumerate(zip(model.tracks, model.delays(speed), strict=True)):
        v = front[track]
        roads[:, i] = v if delay == 0.0 else np.interp(t - delay, t, v, left=0.0)
    return roads


# A full car's corner by its signals' suffix.
_CORNER_OF = {
    "": "front_left",
    "_front_right": "front_right",
    "_rear_left": "rear_left",
    "_rear_right": "rear_right",
}


def _limited_run(
    model: RideModel, road: Record, roads: Array, dt: float, hold: str, limits: Limits
) -> RideRun:
    """A vehicle whose machines' forces are limited at every step."""
    loop = model.open_loop
    if loop is None:
        raise InputError("limits need a vehicle with an absorber (not shunted)")
    k = roads.shape[1]
    open_model = replace(
        model, A=loop.A, B=loop.B, outputs=loop.outputs, lags=(0.0,) * loop.B.shape[1]
    )
    plant, names = _plant(open_model)
    discrete = discretize(plant, dt, energy=False, integrals=False)
    U = np.zeros((1, roads.shape[0], loop.B.shape[1]))
    U[0, :, :k] = roads
    index = np.zeros(1, dtype=np.int64)
    laws = np.zeros((len(loop.v_eq), plant.n_states))
    laws[:, : loop.laws.shape[1]] = loop.laws
    x0 = np.zeros((1, plant.n_states))
    X, inputs, _ = run_nonlinear(
        discrete, plant, U, hold, x0, index, index, 0.0, "free-end", limits, None, laws, loop.v_eq
    )
    states, applied = X[0], inputs[0]
    Y = states @ plant.C.T + applied @ plant.D.T
    signals = {"road_velocity": roads[:, 0], **{name: Y[:, i] for i, name in enumerate(names)}}
    n_model = model.A.shape[0]
    x = states[:, :n_model]
    # The corners' dissipations are the states' (the harvest is the applied
    # force's, below).
    dissipated = {k: v for k, v in model.corner_powers.items() if k.startswith("dissipated_")}
    power = along({**model.forms, **dissipated}, x)
    # What each machine takes from the mechanics, -F_a v_eq, with the applied
    # force; the corners' shares add up.
    power["harvest"] = np.zeros(roads.shape[0])
    power["friction"] = np.zeros(roads.shape[0])
    for a, (v_eq, suffix) in enumerate(zip(loop.v_eq, loop.suffixes, strict=True)):
        friction = applied[:, k + 2 * a + 1]
        signals["friction_force" + suffix] = friction
        take = -signals["actuator_force" + suffix] * x[:, v_eq]
        power["harvest"] += take
        power["friction"] -= friction * x[:, v_eq]
        if model.tracks:  # a full car: each corner's take too (the front left's suffix is "")
            power["harvest_" + CORNER_BY_SUFFIX[suffix]] = take
    return RideRun(time=np.asarray(road.time, dtype=float), signals=signals, power=power)
