"""Controller TOML files: a linear controller with its signals and design.

::

    format = "emdamper-controller"
    version = 1
    method = "lqr"
    design_model = "absorber"        # absorber, ideal or first-order:HZ
    states = ["suspension_deflection", "body_speed", ...]
    commands = ["command"]
    gain = [[-1234.5, 678.9, ...]]   # K [N per unit state]: u = -K x
    cost = 3589.8                    # the stationary cost per unit road intensity
    closed_loop_poles = [[-5.6, 7.1], ...]   # (real, imaginary) [1/s]

    [weights]                        # SI, each on the square of its output
    body_acceleration = 1.0
    actuator_force = 1e-6

An output-feedback controller (``method = "lqg"`` or ``"h2"``, and an
``lqr`` that runs the comfort filter) adds what it reads, its states and
its matrices, ``x_k' = A x_k + B y``, ``u = C x_k + D y``, and the noise it
was designed for::

    sensors = ["body_acceleration", "suspension_deflection"]
    controller_states = ["estimate_suspension_deflection", ...]
    [system]
    A = [[...], ...]                 # (q, q) [1/s]
    B = [[...], ...]                 # (q, p)
    C = [[...]]                      # (m, q)
    D = [[0.0, 0.0]]                 # (m, p)
    [noise]                          # one-sided densities [unit/sqrt(Hz)]
    body_acceleration = 0.001
    road_intensity = 1.3e-3          # the road speed's two-sided intensity [(m/s)^2 s]

and an ``hinf`` controller its achieved bound, ``gamma = 0.395``.

Floats are written to their last digit, so a file reads back the same
controller. A file is checked as it is read: the gain's shape against the
states and commands, every number finite.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np
import tomli_w

from emdamper.control.controller import Controller
from emdamper.control.plant import DESIGN_MODELS
from emdamper.errors import InputError
from emdamper.io.files import parse_toml, read_text, write_text

__all__ = ["controller_from_toml", "controller_to_toml", "load_controller", "save_controller"]

_FORMAT = "emdamper-controller"
_KEYS = {
    "format",
    "version",
    "method",
    "design_model",
    "states",
    "commands",
    "gain",
    "cost",
    "closed_loop_poles",
    "weights",
    "sensors",
    "controller_states",
    "system",
    "noise",
    "gamma",
}
#: The methods a file may hold.
_METHODS = ("lqr", "lqg", "h2", "hinf")


def controller_to_toml(controller: Controller) -> str:
    """The controller as the text of a controller file.

    Parameters
    ----------
    controller : Controller
        The controller.

    Returns
    -------
    str
        TOML text (module docstring).

    """
    document = {
        "format": _FORMAT,
        "version": 1,
        "method": controller.method,
        "design_model": controller.design_model,
        "states": list(controller.states),
        "commands": list(controller.commands),
        "gain": controller.gain.tolist(),
        "cost": controller.cost,
        "closed_loop_poles": [[p.real, p.imag] for p in controller.closed_loop_poles.tolist()],
        "weights": dict(controller.weights),
    }
    if controller.system is not None:
        A, B, C, D = controller.system
        document["sensors"] = list(controller.sensors)
        document["controller_states"] = list(controller.controller_states)
        document["system"] = {"A": A.tolist(), "B": B.tolist(), "C": C.tolist(), "D": D.tolist()}
        document["noise"] = dict(controller.noise)
    if controller.gamma is not None:
        document["gamma"] = controller.gamma
    return tomli_w.dumps(document)


def _names(document: dict[str, Any], key: str, source: str) -> tuple[str, ...]:
    value = document.get(key)
    if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
        raise InputError(f"{source}: {key} must be a non-empty list of names")
    return tuple(value)


def _matrix(value: Any, rows: int, columns: int, key: str, source: str) -> np.ndarray:
    try:
        matrix = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{source}: {key} must be a table of numbers") from None
    if matrix.shape != (rows, columns):
        raise InputError(
            f"{source}: {key} has shape {matrix.shape}, not ({rows}, {columns}) "
            "(one row per command, one column per state)"
            if key == "gain"
            else f"{source}: {key} has shape {matrix.shape}, not ({rows}, {columns})"
        )
    if not np.all(np.isfinite(matrix)):
        raise InputError(f"{source}: {key} must hold finite numbers")
    return matrix


def controller_from_toml(text: str, source: str = "<string>") -> Controller:
    """Parse a controller file.

    Parameters
    ----------
    text : str
        The file's text.
    source : str
        Where it came from, to start messages.

    Returns
    -------
    Controller
        The controller it holds.

    Raises
    ------
    InputError
        For a file that is not a controller file, an unknown key, or a gain
        whose shape does not match its states and commands.

    """
    document = parse_toml(text, source)
    if document.get("format") != _FORMAT:
        raise InputError(f"{source}: not a controller file (format = {_FORMAT!r} is missing)")
    if document.get("version") != 1:
        raise InputError(
            f"{source}: controller file version {document.get('version')!r} is unknown"
        )
    unknown = sorted(set(document) - _KEYS)
    if unknown:
        raise InputError(f"{source}: unknown key(s) {', '.join(unknown)}")
    method = document.get("method")
    if method not in _METHODS:
        raise InputError(
            f"{source}: method = {method!r} is not allowed: this version reads "
            f"{', '.join(_METHODS)}"
        )
    design_model = document.get("design_model")
    if not isinstance(design_model, str) or design_model.partition(":")[0] not in DESIGN_MODELS:
        raise InputError(f"{source}: design_model = {design_model!r} is not a design model")
    states = _names(document, "states", source)
    commands = _names(document, "commands", source)
    gain = _matrix(document.get("gain"), len(commands), len(states), "gain", source)
    raw = document.get("closed_loop_poles")
    count = len(raw) if isinstance(raw, list) else 0
    poles = _matrix(raw, max(count, 1), 2, "closed_loop_poles", source)
    cost = document.get("cost")
    if not isinstance(cost, int | float) or not math.isfinite(cost):
        raise InputError(f"{source}: cost must be a finite number")
    weights = document.get("weights", {})
    if not isinstance(weights, dict) or not all(
        isinstance(v, int | float) and math.isfinite(v) and v >= 0 for v in weights.values()
    ):
        raise InputError(f"{source}: weights must be a table of finite numbers >= 0")
    dynamic = _dynamic(document, method, len(commands), source)
    return Controller(
        method=method,
        design_model=design_model,
        states=states,
        commands=commands,
        gain=gain,
        weights={k: float(v) for k, v in weights.items()},
        closed_loop_poles=poles[:, 0] + 1j * poles[:, 1],
        cost=float(cost),
        **dynamic,
    )


def _dynamic(document: dict[str, Any], method: str, m: int, source: str) -> dict[str, Any]:
    """An output-feedback controller's sensors, states, matrices and noise."""
    keys = ("sensors", "controller_states", "system")
    if method == "lqr" and not any(key in document for key in keys):
        return {}  # a plain gain (an lqr on a comfort plant runs its filter: it has these)
    sensors = _names(document, "sensors", source)
    names = _names(document, "controller_states", source)
    system = document.get("system")
    if not isinstance(system, dict) or sorted(system) != ["A", "B", "C", "D"]:
        raise InputError(f"{source}: system must be a table of the matrices A, B, C and D")
    q, p = len(names), len(sensors)
    shapes = {"A": (q, q), "B": (q, p), "C": (m, q), "D": (m, p)}
    matrices = tuple(_matrix(system[key], *shapes[key], f"system.{key}", source) for key in "ABCD")
    noise = document.get("noise", {})
    if not isinstance(noise, dict) or not all(
        isinstance(v, int | float) and math.isfinite(v) and v > 0 for v in noise.values()
    ):
        raise InputError(f"{source}: noise must be a table of finite numbers > 0")
    gamma = document.get("gamma")
    if (method == "hinf") != (gamma is not None) or not (
        gamma is None or (isinstance(gamma, int | float) and math.isfinite(gamma) and gamma > 0)
    ):
        raise InputError(
            f"{source}: gamma = {gamma!r} is not allowed: an hinf controller has its gamma "
            "(a finite number > 0), and only an hinf controller does"
        )
    return {
        "sensors": sensors,
        "controller_states": names,
        "system": matrices,
        "noise": {k: float(v) for k, v in noise.items()},
        "gamma": None if gamma is None else float(gamma),
    }


def save_controller(
    path: str | os.PathLike[str], controller: Controller, force: bool = False
) -> None:
    """Write a controller file (refusing to overwrite one unless ``force``).

    Parameters
    ----------
    path : str or path-like
        The file.
    controller : Controller
        The controller.
    force : bool
        Overwrite an existing file.

    """
    write_text(path, controller_to_toml(controller), force)


def load_controller(path: str | os.PathLike[str]) -> Controller:
    """Read a controller file.

    Parameters
    ----------
    path : str or path-like
        The file.

    Returns
    -------
    Controller
        The controller it holds.

    """
    return controller_from_toml(read_text(path, "controller file"), str(path))
