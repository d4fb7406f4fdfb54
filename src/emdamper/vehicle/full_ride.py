"""The full car's closed loop: its equations, outputs, commands and handling inputs.

:func:`build_full_ride` puts a force element with its law at each corner of
a :class:`~emdamper.vehicle.full_car.FullCar`. Small angles, pitch
``theta`` nose up and roll ``phi`` left side up: the mount at ``(x, y)``
(``x`` forward, ``y`` to the left) moves ``z + x theta + y phi``. Each
axle's anti-roll bar [N m/rad] resists the difference of its two
suspensions' deflections: with ``d_l - d_r = track * angle`` it pushes the
left mount with ``-k_arb (d_l - d_r) / track^2`` and the right with the
opposite force, a roll moment of ``-k_arb angle``.

States: ``suspension_deflection`` at each corner [m] (suffixes ``""``,
``_front_right``, ``_rear_left``, ``_rear_right``), ``heave_speed`` [m/s],
``pitch_rate`` and ``roll_rate`` [rad/s], ``tyre_deflection`` and
``wheel_speed`` at each corner, then each corner's absorber's states.
Inputs: the road speed under each wheel, on the left track (front left,
rear left) and the right one, the rear wheels meeting the front ones'
tracks ``a + b`` later (``lags``).

Eight deflections for seven degrees of freedom: their combination
``c . (d + t)`` is the road's warp (``RideModel.warp``), which no rigid
body follows; identical tracks never excite it, and the stationary routes
leave it out (:func:`~emdamper.vehicle.tracks.on_one_track`).

Handling (``RideModel.handling``): the body's lateral acceleration ``a_y``
[m/s^2] (to the left) rolls it with the moment ``m_s a_y (h_cg - h_ra)``
through the springs and bars; the rest of the lateral load transfer, each
axle's share of the body's ``m_s a_y h_r / t`` at its roll centre, goes
through the links to the tyres directly (outer tyre loaded). A
longitudinal one ``a_x`` (forward) pitches it with ``m_s a_x (h_cg -
h_pc)`` and moves ``m_s a_x h_pc / (a + b)`` from the front tyres to the
rear directly. The wheels' own inertia in the turn is left out. In a
steady turn the lateral transfer of an axle is then the textbook
``m_s a_y (K_axle (h_cg - h_ra) / K + h_r l / (a + b)) / t`` (``K`` the roll
stiffnesses on rigid tyres, ``l`` the other axle's distance from the
centre of gravity), which the tests check.

A symmetric car on identical tracks does not roll: its heave and pitch are
those of the half car that carries half its body on one side
(:mod:`emdamper.vehicle.half_car`), a check the tests make.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from emdamper.device import Device
from emdamper.errors import InputError
from emdamper.machine import Machine
from emdamper.parameters import Parameters
from emdamper.simulation.forms import QuadraticForm
from emdamper.vehicle.corner import (
    Corner,
    build_commands,
    couple,
    element_plant,
    open_car,
    pick,
)
from emdamper.vehicle.full_car import CORNERS, SUFFIXES, FullCar
from emdamper.vehicle.handling import Handling
from emdamper.vehicle.loop import Law, RideModel
from emdamper.vehicle.metrics import RideMetrics
from emdamper.vehicle.stack import design, stack

__all__ = [
    "CORNER_METRICS",
    "SHORT",
    "STATES",
    "build_full_ride",
    "corner_metrics",
]

Array = NDArray[np.float64]

# State indices.
_D = (0, 1, 2, 3)
_VZ, _WY, _WX = 4, 5, 6
_T = (7, 8, 9, 10)
_U = (11, 12, 13, 14)
_SIZE = 15
#: The full car's own states, in order (the absorbers' follow, corner by
#: corner, ``absorber_*_front_left`` ...).
STATES = (
    *(f"suspension_deflection{s}" for s in SUFFIXES),
    "heave_speed",
    "pitch_rate",
    "roll_rate",
    *(f"tyre_deflection{s}" for s in SUFFIXES),
    *(f"wheel_speed{s}" for s in SUFFIXES),
)


Element = Parameters | Device | str | None


def _per_corner(value: object, what: str) -> list[object]:
    if isinstance(value, list | tuple):
        if len(value) != 4:
            raise InputError(f"{what}: give one for the car or four, one per corner ({CORNERS})")
        return list(value)
    return [value] * 4


_LOADS = tuple(f"dynamic_tyre_load{s}" for s in SUFFIXES)
# The outputs that are rows of the equations, by their state.
_ACCELERATIONS = {"body_acceleration": _VZ, "pitch_acceleration": _WY, "roll_acceleration": _WX}
#: Each corner's short name in reports (``fl``, ``fr``, ``rl``, ``rr``).
SHORT = dict(zip(CORNERS, ("fl", "fr", "rl", "rr"), strict=True))
#: The metrics reported per corner, in order.
CORNER_METRICS = (
    "suspension_deflection_rms",
    "tyre_deflection_rms",
    "dynamic_tyre_load_rms",
    "dynamic_load_ratio",
    "absorber_force_rms",
    "actuator_force_rms",
    "mean_power_dissipated",
    "mean_power_harvestable",
)

#: The load transfers [N]: half the difference of the tyres' loads (corner
#: indices added, then taken away), onto the right side of each axle and
#: onto the front axle.
_TRANSFERS = {
    "lateral_load_transfer_front": ((1,), (0,)),
    "lateral_load_transfer_rear": ((3,), (2,)),
    "longitudinal_load_transfer": ((0, 1), (2, 3)),
}


def build_full_ride(
    car: FullCar,
    elements: Element | Sequence[Element],
    laws: Law | Sequence[Law] | None = None,
    machine: Machine | None = None,
    mode: str = "ideal",
    R_ext: float | None = None,
    label: str = "",
    seat: tuple[float, float, float] | None = None,
) -> RideModel:
    """Assemble the full car with a force element at each corner.

    Parameters
    ----------
    car : FullCar
        The vehicle.
    elements : Parameters, Device, "ideal" or None, or four of them
        The element at every corner, or one per corner in the order of
        :data:`~emdamper.vehicle.full_car.CORNERS`. Families of devices
        (array fields), like a family of cars, broadcast together into a
        batch of designs, built one by one (:mod:`emdamper.vehicle.stack`).
    laws : Law or four Laws, optional
        The control law of every corner, or one per corner; viscous with
        ``c_a = 0`` by default. Skyhook feeds back the body's speed at that
        corner's mount.
    machine : Machine, optional
        The absorbers' machine, for ``mode`` ``"current"`` or ``"shunt"``.
    mode : {"ideal", "current", "shunt"}
        How each machine is represented.
    R_ext : float, optional
        Shunt resistance [ohm].
    label : str
        For tables.
    seat : tuple of float, optional
        A seat at ``(x, y, z)`` [m]: forward of and to the left of the
        centre of gravity, and above the ground. The model then has the
        seat's ``seat_vertical_acceleration`` (``a_z + x theta'' + y
        phi''``) and ``seat_lateral_acceleration`` (``a_y - (z - h_ra)
        phi''``, the roll about the roll axis; the tilt's share of gravity
        is left out, as the body's angle to the vertical is no state), which
        the ride metrics weight by ISO 2631-1's ``Wk`` and ``Wd``.

    Returns
    -------
    RideModel
        The closed loop with four road inputs (the rear ones ``a + b``
        behind, ``lags``), its outputs per corner and its commands.

    """
    chosen = [
        e.parameters if isinstance(e, Device) else e for e in _per_corner(elements, "elements")
    ]
    rules = [Law() if law is None else law for law in _per_corner(laws, "laws")]
    families = [e for e in (car, *chosen) if isinstance(e, Parameters | FullCar) and e.shape]
    if families:
        # Families of devices or cars: one loop per design, joined into a batch.
        shape = _shape(families)

        def one(index: tuple[int, ...]) -> RideModel:
            picked = [design(e, index, shape) for e in chosen]
            return build_full_ride(
                design(car, index, shape),
                cast("list[Element]", picked),
                cast("list[Law]", rules),
                machine,
                mode,
                R_ext,
                label,
                seat,
            )

        return stack([one(index) for index in np.ndindex(shape)], shape, car)
    plants = [element_plant(e, machine, mode, R_ext) for e in chosen]  # type: ignore[arg-type]
    sizes = [p.n_states if p is not None else 0 for p in plants]
    n = _SIZE + sum(sizes)
    offsets = tuple(_SIZE + sum(sizes[:i]) for i in range(4))
    bodies = [pick(n, _VZ) + x * pick(n, _WY) + y * pick(n, _WX) for x, y in car.positions]
    corners = [
        couple(e, law, body, pick(n, _U[i]), offsets[i], plants[i], mode)  # type: ignore[arg-type]
        for i, (e, law, body) in enumerate(zip(chosen, rules, bodies, strict=True))
    ]
    A, B = _equations(car, corners, bodies, offsets, sizes)
    outputs = _outputs(car, corners, A, B)
    forms, harvest_form, electrical = _powers(car, corners, bodies, n)
    directions = _directions(car, n)
    open_loop = commands = None
    if mode != "shunt":
        placed = list(zip(corners, offsets, directions, SUFFIXES, strict=True))
        more = None if seat is None else lambda rows: _seat(car, seat, rows, True)
        open_loop = open_car(placed, (A, B), outputs, _ACCELERATIONS, more)
        commands = build_commands(placed, outputs, _ACCELERATIONS)
    handling = _handling(car, outputs, n)
    if seat is not None:
        # (after the commands: a controller's outputs do not take the seat's)
        outputs.update(_seat(car, seat, outputs, True))
        handling.outputs.update(_seat(car, seat, handling.outputs, False))
        handling.outputs["seat_lateral_acceleration"][0] += 1.0  # the turn's own a_y
    names = [*STATES] + [
        f"absorber_{state}_{place}"
        for plant, place in zip(plants, CORNERS, strict=True)
        for state in (plant.states if plant else ())
    ]
    return RideModel(
        A=A,
        B=B,
        outputs=outputs,
        forms=forms,
        harvest_form=harvest_form,
        electrical_forms=electrical,
        vehicle=car,
        label=label,
        lags=(0.0, 0.0, car.wheelbase, car.wheelbase),
        static_loads=dict(zip(_LOADS, car.static_loads, strict=True)),
        energy_weights=_energy_weights(car, n),
        open_loop=open_loop,
        state_names=tuple(names),
        commands=commands,
        tracks=(0, 1, 0, 1),
        track_width=car.track_f,
        warp=_warp(car, n),
        handling=handling,
        corner_powers=_corner_powers(corners, forms, n),
    )


def _shape(families: list[Any]) -> tuple[int, ...]:
    """The batch's shape: the families' shapes broadcast together."""
    try:
        return tuple(np.broadcast_shapes(*(f.shape for f in families)))
    except ValueError:
        shapes = ", ".join(str(f.shape) for f in families)
        raise InputError(
            f"the car's and the devices' families have the shapes {shapes}, which do not "
            "broadcast together into one batch"
        ) from None


def _powers(
    car: FullCar, corners: list[Corner], bodies: list[Array], n: int
) -> tuple[dict[str, QuadraticForm], QuadraticForm | None, dict[str, QuadraticForm]]:
    """The dissipations by element, what the machines take, and where it goes (summed)."""
    c_s = car.axle("c_s")
    forms: dict[str, QuadraticForm] = {}
    for i, suffix in enumerate(SUFFIXES):
        v = bodies[i] - pick(n, _U[i])
        forms["passive_damper" + suffix] = QuadraticForm.product(v, v, c_s[i])
    for corner, name in zip(corners, CORNERS, strict=True):
        forms.update({f"{k}_{name}": v for k, v in corner.forms.items()})
    harvests = [c.harvest for c in corners if c.harvest is not None]
    electrical: dict[str, QuadraticForm] = {}
    for corner in corners:
        for name, form in corner.electrical.items():
            electrical[name] = electrical[name] + form if name in electrical else form
    harvest = sum(harvests[1:], harvests[0]) if harvests else None
    return forms, harvest, electrical


def _directions(car: FullCar, n: int) -> list[Array]:
    """Per corner, how a unit force between its mount and wheel enters ``x'``."""
    m_u = car.axle("m_u")
    return [
        pick(n, _VZ) / car.m_s
        + x * pick(n, _WY) / car.I_y
        + y * pick(n, _WX) / car.I_x
        - pick(n, _U[i]) / m_u[i]
        for i, (x, y) in enumerate(car.positions)
    ]


def _energy_weights(car: FullCar, n: int) -> Array:
    """Per state, the weight of its square in the stored energy."""
    weights = np.zeros(n)
    k_s, k_t, m_u = car.axle("k_s"), car.axle("k_t"), car.axle("m_u")
    for i in range(4):
        weights[_D[i]], weights[_T[i]], weights[_U[i]] = 0.5 * k_s[i], 0.5 * k_t[i], 0.5 * m_u[i]
    weights[_VZ], weights[_WY], weights[_WX] = 0.5 * car.m_s, 0.5 * car.I_y, 0.5 * car.I_x
    return weights


def _seat(
    car: FullCar, seat: tuple[float, float, float], rows: dict[str, Any], pairs: bool
) -> dict[str, Any]:
    """The seat's accelerations as the body's three combined (``build_full_ride``'s ``seat``).

    ``rows`` maps the body's accelerations to ``(C, D)`` pairs (``pairs``)
    or to plain arrays (the handling's direct terms).
    """
    x, y, z = (float(v) for v in seat)

    def combined(weights: dict[str, float]) -> Any:
        if not pairs:
            return sum(w * np.asarray(rows[k], dtype=float) for k, w in weights.items())
        return tuple(
            sum(w * np.asarray(rows[k][j], dtype=float) for k, w in weights.items()) for j in (0, 1)
        )

    return {
        "seat_vertical_acceleration": combined(
            {"body_acceleration": 1.0, "pitch_acceleration": x, "roll_acceleration": y}
        ),
        "seat_lateral_acceleration": combined({"roll_acceleration": car.roll_axis_height - z}),
    }


def _corner_powers(
    corners: list[Corner], forms: dict[str, QuadraticForm], n: int
) -> dict[str, QuadraticForm]:
    """Each corner's dissipated power (its damper's and absorber's) and harvestable one.

    Harvestable: what the machine puts into its load (or takes from its
    supply: negative), or, without a machine model, what it takes from the
    mechanics.
    """
    nothing = QuadraticForm.product(np.zeros(n), np.zeros(n), 0.0)
    powers = {}
    for corner, place, suffix in zip(corners, CORNERS, SUFFIXES, strict=True):
        dissipated = forms["passive_damper" + suffix]
        for form in corner.forms.values():
            dissipated = dissipated + form
        load = corner.electrical.get("load", corner.harvest)
        powers["dissipated_" + place] = dissipated
        powers["harvestable_" + place] = nothing if load is None else load
    return powers


def _handling(car: FullCar, outputs: dict[str, tuple[Array, Array]], n: int) -> Handling:
    """The lateral and longitudinal accelerations' columns and direct terms (module docstring)."""
    B = np.zeros((n, 2))
    B[_WX, 0] = car.m_s * (car.h_cg - car.roll_axis_height) / car.I_x
    B[_WY, 1] = car.m_s * (car.h_cg - car.h_pc) / car.I_y
    # Through the links: each axle's share of the body at its roll centre,
    # onto the outer (right, in a left turn) tyre; the pitch centre's share
    # from the front tyres to the rear.
    front, rear = car.m_s * car.b / car.wheelbase, car.m_s * car.a / car.wheelbase
    direct = {name: np.zeros(2) for name in outputs}
    direct["roll_acceleration"][0] = B[_WX, 0]
    direct["pitch_acceleration"][1] = B[_WY, 1]
    lateral = (
        -front * car.h_rf / car.track_f,
        front * car.h_rf / car.track_f,
        -rear * car.h_rr / car.track_r,
        rear * car.h_rr / car.track_r,
    )
    pitch = car.m_s * car.h_pc / (2 * car.wheelbase)
    longitudinal = (-pitch, -pitch, pitch, pitch)
    for suffix, y, x in zip(SUFFIXES, lateral, longitudinal, strict=True):
        direct["dynamic_tyre_load" + suffix] = np.array([y, x])
    loads = [direct["dynamic_tyre_load" + suffix] for suffix in SUFFIXES]
    for name, (plus, minus) in _TRANSFERS.items():
        direct[name] = 0.5 * (
            np.sum([loads[i] for i in plus], axis=0) - np.sum([loads[i] for i in minus], axis=0)
        )
    return Handling(B=B, outputs=direct)


def _warp(car: FullCar, n: int) -> Array:
    """The road's warp over the state: ``c . (d + t)`` with ``c`` normal to every rigid motion.

    Each corner's suspension and tyre deflections add up to its mount's
    height over the road, ``d_i + t_i = p_i - r_i``, and the mounts' heights
    ``p = z + x theta + y phi`` span three of four dimensions: ``c =
    (1/t_f, -1/t_f, -1/t_r, 1/t_r)`` is normal to them, so ``c . (d + t) =
    -c . r``, the road's own.
    """
    c = (1.0 / car.track_f, -1.0 / car.track_f, -1.0 / car.track_r, 1.0 / car.track_r)
    row = np.zeros(n)
    for i in range(4):
        row[_D[i]] = row[_T[i]] = c[i]
    return row


def _equations(
    car: FullCar,
    corners: list[Corner],
    bodies: list[Array],
    offsets: tuple[int, ...],
    sizes: list[int],
) -> tuple[Array, Array]:
    """``A`` and ``B`` of the closed loop (module docstring's states and inputs)."""
    n = _SIZE + sum(sizes)
    A = np.zeros((n, n))
    for corner, offset, size in zip(corners, offsets, sizes, strict=True):
        if corner.rows is not None:
            A[offset : offset + size] = corner.rows
    k_s, c_s = car.axle("k_s"), car.axle("c_s")
    k_t, c_t, m_u = car.axle("k_t"), car.axle("c_t"), car.axle("m_u")
    forces = []
    for i, corner in enumerate(corners):
        v = bodies[i] - pick(n, _U[i])
        A[_D[i]] = v
        forces.append(-k_s[i] * pick(n, _D[i]) - c_s[i] * v + corner.force)
    # The anti-roll bars: -k_arb (d_l - d_r) / track^2 on the left, the
    # opposite on the right.
    for left, right, k_arb, track in (
        (0, 1, car.k_arb_f, car.track_f),
        (2, 3, car.k_arb_r, car.track_r),
    ):
        bar = -k_arb / track**2 * (pick(n, _D[left]) - pick(n, _D[right]))
        forces[left], forces[right] = forces[left] + bar, forces[right] - bar
    A[_VZ] = sum(forces) / car.m_s
    A[_WY] = sum(x * F for (x, _), F in zip(car.positions, forces, strict=True)) / car.I_y
    A[_WX] = sum(y * F for (_, y), F in zip(car.positions, forces, strict=True)) / car.I_x
    B = np.zeros((n, 4))
    for i in range(4):
        A[_T[i], _U[i]] = 1.0
        A[_U[i]] = (-forces[i] - k_t[i] * pick(n, _T[i]) - c_t[i] * pick(n, _U[i])) / m_u[i]
        B[_T[i], i] = -1.0
        B[_U[i], i] = c_t[i] / m_u[i]
    return A, B


def _outputs(
    car: FullCar, corners: list[Corner], A: Array, B: Array
) -> dict[str, tuple[Array, Array]]:
    """Every output's ``(C row, D)``; the accelerations are rows of the equations."""
    n = A.shape[0]
    none = np.zeros(4)
    k_t, c_t = car.axle("k_t"), car.axle("c_t")
    outputs = {
        "body_acceleration": (A[_VZ].copy(), B[_VZ].copy()),
        "pitch_acceleration": (A[_WY].copy(), B[_WY].copy()),
        "roll_acceleration": (A[_WX].copy(), B[_WX].copy()),
    }
    for i, s in enumerate(SUFFIXES):
        direct = np.zeros(4)
        direct[i] = c_t[i]
        outputs["suspension_deflection" + s] = (pick(n, _D[i]), none)
        outputs["tyre_deflection" + s] = (pick(n, _T[i]), none)
        outputs["dynamic_tyre_load" + s] = (
            -(k_t[i] * pick(n, _T[i]) + c_t[i] * pick(n, _U[i])),
            direct,
        )
        outputs["absorber_force" + s] = (corners[i].force, none)
        outputs["actuator_force" + s] = (corners[i].actuator, none)
    # The body's attitude over the road's least-squares plane: the mounts'
    # heights over the road, d + t = R q - r, fitted by R^+ (exact where
    # the road has no warp).
    R = np.array([[1.0, x, y] for x, y in car.positions])
    fit = np.linalg.pinv(R)
    for row, name in ((1, "pitch_angle"), (2, "roll_angle")):
        C = np.zeros(n)
        for i in range(4):
            C[_D[i]] = C[_T[i]] = fit[row, i]
        outputs[name] = (C, none)
    outputs["pitch_rate"] = (pick(n, _WY), none)
    outputs["roll_rate"] = (pick(n, _WX), none)
    load = [outputs["dynamic_tyre_load" + s] for s in SUFFIXES]
    for name, (plus, minus) in _TRANSFERS.items():
        outputs[name] = tuple(  # type: ignore[assignment]
            0.5 * (sum(load[i][k] for i in plus) - sum(load[i][k] for i in minus)) for k in (0, 1)
        )
    return outputs


def corner_metrics(metrics: RideMetrics) -> dict[str, dict[str, Any]]:
    """A full car's ride metrics per corner, by its short name.

    Parameters
    ----------
    metrics : RideMetrics
        The full car's (:func:`~emdamper.vehicle.metrics.ride_metrics`).

    Returns
    -------
    dict
        ``fl``, ``fr``, ``rl``, ``rr`` -> :data:`CORNER_METRICS` -> value
        [m, N, - or W].

    Raises
    ------
    InputError
        For the metrics of a car that is not a full car.

    """
    if "mean_power_dissipated_front_left" not in metrics.other_means:
        raise InputError("corner_metrics takes a full car's metrics")
    table = {}
    for place, suffix in zip(CORNERS, SUFFIXES, strict=True):
        row: dict[str, Any] = {}
        for name in CORNER_METRICS:
            if name.startswith("mean_power"):
                row[name] = metrics.other_means[f"{name}_{place}"]
            elif not suffix:
                row[name] = getattr(metrics, name)
            else:
                key = name.removesuffix("_rms") + suffix
                row[name] = metrics.other_rms[key]
        table[SHORT[place]] = row
    return table
