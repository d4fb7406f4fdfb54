"""The linear-quadratic regulator on a generalized plant.

Full-state feedback ``u = -K x`` minimising the stationary

    J = E[q_acc a_s^2 + q_susp (z_s - z_u)^2 + q_tyre (z_u - z_r)^2 + r F_a^2],

each weight multiplying the square of its output in SI units (a half car's
weights apply to the front and rear outputs alike; ``pitch_acceleration``
weights its pitch). With the weighted outputs ``z = C_z x + D_z u`` the cost
is ``x'Qx + 2 x'Nu + u'Ru`` with ``Q = C_z' W C_z``, ``N = C_z' W D_z`` and
``R = D_z' W D_z + r I``: ``r`` weights each command ``u`` (the machine
force ``F_a`` of an absorber, the demanded force of an ideal or lagged
actuator), and the cross term is there wherever a weighted output reaches
the commands directly (the body acceleration under an ideal force).
``K = R^-1 (B_u' P + N')`` with ``P`` the stabilising solution of the
continuous algebraic Riccati equation (SciPy's ``solve_continuous_are``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from emdamper.control.controller import Controller
from emdamper.control.plant import COMFORT_STATE, GeneralizedPlant
from emdamper.errors import InputError

__all__ = ["DEFAULT_WEIGHTS", "WEIGHTS", "check_weights", "lqr", "riccati", "weighted_outputs"]

Array = NDArray[np.float64]

# Every corner's suffix: a quarter car's, a half car's rear, a full car's others.
_CORNERS = ("", "_rear", "_front_right", "_rear_left", "_rear_right")
#: The weights of the cost, and the outputs each one weights (a deflection's
#: weight on every corner's).
WEIGHTS: dict[str, tuple[str, ...]] = {
    "body_acceleration": ("body_acceleration",),
    "pitch_acceleration": ("pitch_acceleration",),
    "roll_acceleration": ("roll_acceleration",),
    "suspension_deflection": tuple("suspension_deflection" + s for s in _CORNERS),
    "tyre_deflection": tuple("tyre_deflection" + s for s in _CORNERS),
    "actuator_force": (),  # the commands themselves: r u'u
    # ISO 2631-1 Wk-weighted, on a plant built with comfort=True.
    "weighted_body_acceleration": ("weighted_body_acceleration",),
}


#: Weights that trade comfort against travel and road holding for a passenger
#: car with a force of a few hundred newtons (SI units).
DEFAULT_WEIGHTS: dict[str, float] = {
    "body_acceleration": 1.0,
    "suspension_deflection": 1e4,
    "tyre_deflection": 1e5,
    "actuator_force": 1e-6,
}


def check_weights(weights: Mapping[str, float]) -> dict[str, float]:
    """Check the cost's weights by name and value.

    Parameters
    ----------
    weights : mapping of str to float
        Keys of :data:`WEIGHTS`, values [SI, on the square of each output],
        finite and >= 0.

    Returns
    -------
    dict of str to float
        The weights as floats.

    Raises
    ------
    InputError
        For an unknown name or a value that is negative or not finite.

    """
    checked = {}
    for name, value in weights.items():
        if name not in WEIGHTS:
            raise InputError(
                f"weight {name!r} is not allowed: the weights are {', '.join(WEIGHTS)}"
            )
        w = float(value)
        if not (math.isfinite(w) and w >= 0.0):
            raise InputError(
                f"weight {name} = {value!r} is not allowed: a weight (SI units, on the "
                "square of its output) must be a finite number >= 0"
            )
        checked[name] = w
    return checked


def riccati(A: Array, B: Array, Q: Array, R: Array, S: Array, what: str) -> Array:
    """The stabilising solution of ``A'X + XA - (XB + S) R^-1 (B'X + S') + Q = 0``.

    The inputs are rescaled to ``R = I`` first (``B R^-1/2``, ``S R^-1/2``;
    ``X`` does not change): a force weight of 1e-6, or sensor noise of
    1e-6, leaves ``R`` so small beside ``Q`` that SciPy's solver finds the
    problem too ill-conditioned to reorder.

    Parameters
    ----------
    A, B, Q, R, S : numpy.ndarray
        The equation's matrices [the units that make each term of ``Q``'s],
        ``R`` symmetric positive definite.
    what : str
        What is being designed, for the message.

    Returns
    -------
    numpy.ndarray
        ``X``, symmetric.

    Raises
    ------
    InputError
        When there is no stabilising solution.

    """
    from scipy import linalg  # (SciPy loads when a design is made)

    values, vectors = np.linalg.eigh(R)
    root = vectors @ np.diag(values**-0.5) @ vectors.T
    try:
        X = linalg.solve_continuous_are(A, B @ root, Q, np.eye(R.shape[0]), s=S @ root)
    except (np.linalg.LinAlgError, ValueError) as error:
        raise InputError(f"no stabilising {what} on this plant ({error})") from None
    return np.asarray(X, dtype=np.float64)


def weighted_outputs(plant: GeneralizedPlant, weights: Mapping[str, float]) -> tuple[Array, Array]:
    """The cost as the square of one output, ``J = E[|C_z x + D_z u|^2]``.

    Parameters
    ----------
    plant : GeneralizedPlant
        The design model.
    weights : mapping of str to float
        [SI, on the square of each output], as for :func:`lqr`.

    Returns
    -------
    C_z, D_z : numpy.ndarray
        One row per weighted output (its row times the square root of its
        weight), then one per command (``sqrt(r)`` on it), shapes ``(p, n)``
        and ``(p, m)``: ``Q = C_z' C_z``, ``N = C_z' D_z``, ``R = D_z' D_z``.

    Raises
    ------
    InputError
        For an unknown or negative weight, or weights that leave a command
        free (``R`` singular).

    """
    checked = check_weights(weights)
    rows, scale = [], []
    for name, value in checked.items():
        have = [output for output in WEIGHTS[name] if output in plant.outputs]
        if value > 0.0 and WEIGHTS[name] and not have:
            hint = " (build the plant with comfort=True)" if name.startswith("weighted") else ""
            raise InputError(
                f"weight {name} = {value:g} is not allowed: this plant has no output {name}{hint}"
            )
        for output in have:
            if value > 0.0:
                rows.append(plant.outputs[output])
                scale.append(math.sqrt(value))
    n, m = plant.B_u.shape
    root = np.array(scale).reshape(len(rows), 1)
    C = np.array([r[0] for r in rows]).reshape(len(rows), n) * root
    D = np.array([r[2] for r in rows]).reshape(len(rows), m) * root
    # r weights each command (F_a of an absorber, the demanded force of an
    # ideal or lagged actuator).
    r = math.sqrt(checked.get("actuator_force", 0.0))
    Cz = np.vstack([C, np.zeros((m, n))])
    Dz = np.vstack([D, r * np.eye(m)])
    R = Dz.T @ Dz
    if np.linalg.eigvalsh(R).min() <= 1e-12 * max(1.0, float(np.abs(R).max())):
        raise InputError(
            f"weights {checked} are not allowed: the cost does not weight every command "
            "(R is singular); give actuator_force > 0"
        )
    return Cz, Dz


def lqr(plant: GeneralizedPlant, weights: Mapping[str, float]) -> Controller:
    """Design the LQR state feedback on a generalized plant.

    Parameters
    ----------
    plant : GeneralizedPlant
        The design model (:func:`~emdamper.control.plant.generalized_plant`).
    weights : mapping of str to float
        ``body_acceleration`` (``q_acc`` [1/(m/s^2)^2]),
        ``suspension_deflection`` (``q_susp`` [1/m^2]), ``tyre_deflection``
        (``q_tyre`` [1/m^2]), ``actuator_force`` (``r`` [1/N^2], on each
        command) and, for a
        half or full car, ``pitch_acceleration`` [1/(rad/s^2)^2] (and a full
        car's ``roll_acceleration``); missing ones are 0. A deflection's
        weight applies to every corner's.

    Returns
    -------
    Controller
        The gain, the design loop's poles and the stationary cost.

    Raises
    ------
    InputError
        For an unknown or negative weight, weights that leave a command
        free (``R`` singular), or a plant the commands cannot stabilise.

    """
    checked = check_weights(weights)
    Cz, Dz = weighted_outputs(plant, checked)
    Q, N, R = Cz.T @ Cz, Cz.T @ Dz, Dz.T @ Dz
    P = riccati(plant.A, plant.B_u, Q, R, N, "LQR gain for these weights")
    K = np.asarray(np.linalg.solve(R, plant.B_u.T @ P + N.T), dtype=np.float64)
    poles = np.linalg.eigvals(plant.A - plant.B_u @ K).astype(np.complex128)
    cost = float(np.trace(plant.B_w.T @ P @ plant.B_w))
    return Controller(
        method="lqr",
        design_model=plant.design_model,
        states=plant.states,
        commands=plant.commands,
        gain=K,
        weights=checked,
        closed_loop_poles=poles,
        cost=cost,
        **_filter_in_controller(plant, K),
    )


def _filter_in_controller(plant: GeneralizedPlant, K: Array) -> dict[str, Any]:
    """A gain on a plant with the comfort filter: the filter runs in the controller.

    The filter's states are no car's: the controller integrates
    ``x_f' = A_f x_f + B_f a`` from the body's accelerometer ``a`` and
    commands ``u = -K_x x - K_f x_f`` from the car's states.
    """
    if plant.comfort_filter is None:
        return {}
    A_f, B_f = plant.comfort_filter
    filtered = [i for i, s in enumerate(plant.states) if s.startswith(COMFORT_STATE)]
    car = [i for i in range(len(plant.states)) if i not in filtered]
    reads = (*(plant.states[i] for i in car), "body_acceleration")
    B_k = np.hstack([np.zeros((len(filtered), len(car))), B_f])
    D_k = np.hstack([-K[:, car], np.zeros((K.shape[0], 1))])
    return {
        "sensors": reads,
        "system": (A_f, B_k, -K[:, filtered], D_k),
        "controller_states": tuple(plant.states[i] for i in filtered),
    }
