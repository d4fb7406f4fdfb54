"""The car closed by a controller that has states of its own.

An output-feedback controller reads sensors ``y = M x + D_u u + D_w w``
of the car (its laws at zero: ``x' = A x + B w + B_u u``) and answers with

    x_k' = A_k x_k + B_k y,        u = C_k x_k + D_k y.

With ``E = I - D_k D_u`` the commands are ``u = F z`` over the joint state
``z = [x; x_k]``, ``F = E^-1 [D_k M, C_k]`` (a road speed that reached the
commands directly, ``D_k D_w != 0``, would make the loop's outputs white
noise: it is refused), and

    z' = [[A, 0], [B_k M, A_k]] z + [[B_u], [B_k D_u]] F z + [[B], [B_k D_w]] w.

The car's builders take each command as a row over their own state
(:class:`~emdamper.vehicle.loop.Law` ``feedback``), and every row they make
from it, of the equations, the outputs and the power forms, is affine in
that row with one coefficient per command: ``r(F) = r(0) + sum_i a_i F_i``.
Building the car once with zero rows and once per command with a unit row
gives ``r(0)`` and the ``a_i``; the same rows over ``z`` are then
``[r(0), 0] + sum_i a_i F_i``. So the power each element dissipates or the
machines take, their copper losses, and every output stay exact on the
closed loop, whatever element sits at each corner.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from emdamper.errors import InputError
from emdamper.simulation.forms import QuadraticForm
from emdamper.vehicle.loop import Law, OpenLoop, RideModel

__all__ = ["close"]

Array = NDArray[np.float64]
Builder = Callable[[dict[str, Law]], RideModel]


def _lift(zero: Array, probes: list[Array], F: Array) -> Array:
    """A row ``r(F x)`` of the builders as the row over ``z``: ``[r(0), 0] + sum_i a_i F_i``."""
    q = F.shape[-1] - zero.shape[-1]
    lifted = np.concatenate([zero, np.zeros((*zero.shape[:-1], q))], axis=-1)
    for i, probe in enumerate(probes):
        # The unit row feeds back the first state: the change is a_i there.
        a = (probe - zero)[..., 0]
        lifted = lifted + np.asarray(a)[..., None] * F[i]
    return np.asarray(lifted, dtype=np.float64)


def _lift_form(zero: QuadraticForm, probes: list[QuadraticForm], F: Array) -> QuadraticForm:
    terms = []
    for t, (c, a, b) in enumerate(zero.terms):
        a_z = _lift(a, [p.terms[t][1] for p in probes], F)
        b_z = a_z if b is a else _lift(b, [p.terms[t][2] for p in probes], F)
        terms.append((c, a_z, b_z))
    return QuadraticForm(tuple(terms))


def close(
    build: Builder,
    model: RideModel,
    reads: tuple[Array, Array, Array],
    system: tuple[Array, Array, Array, Array],
    names: tuple[str, ...],
) -> RideModel:
    """The car and a dynamic controller as one ride model.

    Parameters
    ----------
    build : callable
        ``build(laws)``: the car with a law per command name (one design).
    model : RideModel
        The car with its laws at zero (``build({})``), with its commands.
    reads : tuple of numpy.ndarray
        ``(M, D_u, D_w)``: what the controller reads, over the car's state,
        commands and road speeds, shapes ``(p, n)``, ``(p, m)``, ``(p, k)``.
    system : tuple of numpy.ndarray
        ``(A_k, B_k, C_k, D_k)``, shapes ``(q, q)``, ``(q, p)``, ``(m, q)``,
        ``(m, p)``.
    names : tuple of str
        The controller's ``q`` states, appended to the car's.

    Returns
    -------
    RideModel
        The closed loop over ``[x; x_k]``: every output, power form and
        analysis of the car, and (with absorbers that are not shunted) the
        open loop of runs with limited machines.

    Raises
    ------
    InputError
        When the controller's direct term closes an algebraic loop, or lets
        the road speed reach the commands directly.

    """
    M, D_u, D_w = reads
    A_k, B_k, C_k, D_k = system
    commands = model.commands
    assert commands is not None
    n, m, q = model.A.shape[-1], len(commands.names), A_k.shape[0]
    if len(names) != q:
        raise InputError(f"the controller has {q} states but {len(names)} state names")
    E = np.eye(m) - D_k @ D_u
    if abs(np.linalg.det(E)) < 1e-12:
        raise InputError(
            "the controller's direct term closes an algebraic loop through the sensors "
            "(I - D_k D_u is singular) on this car: it cannot run on it"
        )
    if np.any(np.abs(D_k @ D_w) > 0.0):
        raise InputError(
            "the controller passes a sensor that the road speed reaches directly (the wheel "
            "acceleration with tyre damping) straight to the commands: the loop would "
            "answer white road noise with white force; read another sensor"
        )
    F = np.linalg.solve(E, np.hstack([D_k @ M, C_k]))  # u = F z
    rest = (0.0,) * (n - 1)
    zero = build({name: Law("feedback", row=(0.0, *rest)) for name in commands.names})
    probes = [
        build(
            {
                other: Law("feedback", row=(1.0 if other == name else 0.0, *rest))
                for other in commands.names
            }
        )
        for name in commands.names
    ]
    top = _lift(zero.A, [p.A for p in probes], F)
    bottom = B_k @ (np.hstack([M, np.zeros((M.shape[0], q))]) + D_u @ F)
    bottom[:, n:] += A_k
    outputs = {
        name: (_lift(C, [p.outputs[name][0] for p in probes], F), D)
        for name, (C, D) in zero.outputs.items()
    }

    def form(pick: Callable[[RideModel], QuadraticForm | None]) -> QuadraticForm:
        forms = [pick(model) for model in (zero, *probes)]
        assert all(f is not None for f in forms)  # every build has the same forms
        return _lift_form(forms[0], forms[1:], F)  # type: ignore[arg-type]

    def by_name(table: str, key: str) -> Callable[[RideModel], QuadraticForm | None]:
        return lambda model: getattr(model, table)[key]

    weights = zero.energy_weights
    return RideModel(
        A=np.vstack([top, bottom]),
        B=np.vstack([zero.B, B_k @ D_w]),
        outputs=outputs,
        forms={key: form(by_name("forms", key)) for key in zero.forms},
        harvest_form=None if zero.harvest_form is None else form(lambda r: r.harvest_form),
        vehicle=zero.vehicle,
        label=zero.label,
        lags=zero.lags,
        static_loads=zero.static_loads,
        energy_weights=None if weights is None else np.concatenate([weights, np.zeros(q)]),
        electrical_forms={
            key: form(by_name("electrical_forms", key)) for key in zero.electrical_forms
        },
        state_names=(*zero.state_names, *names),
        open_loop=_open_loop(zero, (M, D_u, D_w), system, F),
        # A full car's: its warp is still the road's alone (the controller's
        # states take no part in it), its corners' powers lifted as the others.
        tracks=zero.tracks,
        track_width=zero.track_width,
        warp=None if zero.warp is None else np.concatenate([zero.warp, np.zeros(q)]),
        corner_powers={key: form(by_name("corner_powers", key)) for key in zero.corner_powers},
    )


def _open_loop(
    zero: RideModel,
    reads: tuple[Array, Array, Array],
    system: tuple[Array, Array, Array, Array],
    F: Array,
) -> OpenLoop | None:
    """The joint loop with each machine's applied force as an input, for limited runs.

    The controller reads ``y = M x + D_w w`` and asks ``u = F z``. On a car
    with absorbers (the only one with limited machines) no sensor reads the
    machine force directly (``D_u = 0``: it acts on the absorber's mass);
    a reading that did would need the applied force, and gives None.
    """
    loop, commands = zero.open_loop, zero.commands
    M, D_u, D_w = reads
    A_k, B_k, _, _ = system
    if loop is None or commands is None or np.any(D_u):
        return None
    q, k = A_k.shape[0], zero.B.shape[-1]
    n, columns = loop.A.shape[0], loop.B.shape[1]
    order = [commands.names.index("command" + suffix) for suffix in loop.suffixes]
    inputs = np.zeros((q, columns))
    inputs[:, :k] = B_k @ D_w
    A = np.block([[loop.A, np.zeros((n, q))], [B_k @ M, A_k]])
    return OpenLoop(
        A=A,
        B=np.vstack([loop.B, inputs]),
        outputs={
            name: (np.concatenate([C, np.zeros(q)]), D) for name, (C, D) in loop.outputs.items()
        },
        laws=F[order],
        v_eq=loop.v_eq,
        suffixes=loop.suffixes,
    )
