"""Ride metrics on a band-limited road spectrum of any waviness: the exact modal route and the grid.

A road of waviness ``w != 2`` has no white road speed, so the Lyapunov route
of :mod:`emdamper.vehicle.metrics` does not apply. Two routes integrate
over the road's band ``n_band * V`` instead:

* :func:`modal_moments`, for a loop with one road input (a quarter car, one
  design or a batch): exact, from the loop's modes and the band integrals
  of :mod:`emdamper.vehicle.power_law`; about one eigendecomposition of the
  loop per design.
* :func:`spectral_moments`, for any loop, a half car's delayed rear wheel
  included: the trapezoidal rule on a grid of 200 points per decade, one
  linear solve per design and frequency.

Both take a batch too large for memory in pieces along its first axis.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from emdamper.simulation.forms import QuadraticForm, bilinear
from emdamper.vehicle.comfort import SEAT_WEIGHTINGS, weighting
from emdamper.vehicle.loop import RideModel, stable_poles
from emdamper.vehicle.moments import completed, mean_powers, plain
from emdamper.vehicle.power_law import (
    filter_integrals,
    nodes,
    output_variance,
    state_moments,
    weighted_residues,
)
from emdamper.vehicle.transmissibility import input_responses, output_response

__all__ = ["modal_moments", "spectral_moments"]

Array = NDArray[np.float64]

#: The most complex numbers a route holds at once for a batch (about 1 GB);
#: a larger batch is taken along its first axis.
_BUDGET = 6e7


def modal_moments(
    model: RideModel, gain: float, exponent: float, band: tuple[float, float]
) -> tuple[dict[str, Any], dict[str, Any], Any]:
    """Exact RMS values and mean powers for the road-speed PSD ``gain f^exponent`` on ``band``.

    Parameters
    ----------
    model : RideModel
        A closed loop with one road input (one design or a batch).
    gain : float
        The PSD at 1 Hz [(m/s)^2/Hz].
    exponent : float
        ``2 - w`` [-].
    band : tuple of float
        ``(f1, f2)`` [Hz].

    Returns
    -------
    rms : dict
        Output name -> RMS [its unit], ``Wk`` and ``Wd`` included.
    mean : dict
        Power name -> mean [W], ``road`` included.
    stable : bool or numpy.ndarray of bool
        Per design (the moments of an unstable design are NaN).

    """
    shape, n = model.A.shape[:-2], model.A.shape[-1]  # pragma: no mutate (A is square)
    # (the budget only sets the pieces, whose results are the same)
    if shape and math.prod(shape) * _modal_size(n, band) > _BUDGET:  # pragma: no mutate
        return cast(
            "tuple[dict[str, Any], dict[str, Any], Any]",  # pragma: no mutate (a type)
            _in_pieces(modal_moments, model, _modal_size(n, band), gain, exponent, band),
        )
    P, r, poles, V, coefficients, L, T = state_moments(model.A, model.B[..., 0], exponent, band)
    stable = stable_poles(poles)
    P, r = gain * np.where(stable[..., None, None], P, np.nan), gain * r
    rms: dict[str, Any] = {}
    for name, (C, D) in model.outputs.items():
        variance = bilinear(C, P, C) + 2 * D[0] * np.sum(C * r, axis=-1) + gain * D[0] ** 2 * T
        rms[name] = plain(np.sqrt(np.maximum(variance, 0.0)))
    C_acc, D_acc = model.outputs["body_acceleration"]
    acc = (C_acc[..., None, :] @ V)[..., 0, :] * coefficients  # residues of H_acc
    for name in ("Wk", "Wd"):
        rho, p, d = weighted_residues(name, acc, poles, D_acc[0])
        # The filter's poles are the same for every design: their integrals once.
        filters = filter_integrals(name, float(exponent), (float(band[0]), float(band[1])))
        joined = np.concatenate([L, np.broadcast_to(filters, (*shape, filters.size))], axis=-1)
        variance = output_variance(rho, p, joined, d, T)
        # (plain makes a float array: None there would read as NaN too)
        weighted = np.sqrt(np.maximum(gain * variance, 0.0))
        rms[name] = plain(np.where(stable, weighted, np.nan))  # pragma: no mutate
    mean = mean_powers(model, P)
    # The road's power: the tyre's force against the road speed, int Re(F) G df.
    C_F, D_F = model.outputs[next(iter(model.static_loads))]
    mean["road"] = plain(np.sum(C_F * r, axis=-1) + gain * D_F[0] * T)
    return rms, mean, bool(stable) if stable.ndim == 0 else stable


def _modal_size(n: int, band: tuple[float, float]) -> int:
    """Complex numbers the modal route holds per design (the band's quotients dominate)."""
    # An estimate for the chunking only: the pieces' results are the same.
    return (n + 16) * nodes(band) + 4 * n * n  # pragma: no mutate


def spectral_moments(
    model: RideModel,
    psd: Callable[[Array], Array],
    band: tuple[float, float],
    speed: float,
    coherence: Callable[[Array], Array] | None = None,
) -> tuple[dict[str, Any], dict[str, Any]]:
    """RMS values and mean powers by the trapezoidal rule over the band, for any loop.

    ``int g(f) df = int g(f) f d(ln f)`` on a logarithmic grid fine enough to
    resolve resonances with damping ratios down to about 1e-3 (200 points per
    decade).

    A car on two tracks (``model.tracks``) whose left and right road speeds
    have the PSD ``G`` each and the real cross-spectrum ``gamma G`` takes
    them as three independent roads of PSD ``G``: one common to both tracks
    with weight ``gamma``, one under each track alone with weight
    ``1 - gamma`` (``L = sqrt(gamma) C + sqrt(1 - gamma) E_L``, and so for
    ``R``). Every output's PSD, ``h S h^H`` with the 4 x 4 cross-spectral
    matrix ``S`` of the wheels' inputs (delays included), is then
    ``G (gamma |h_L + h_R|^2 + (1 - gamma)(|h_L|^2 + |h_R|^2))``.

    Parameters
    ----------
    model : RideModel
        The closed loop (one design or a batch of quarter cars).
    psd : callable
        The road-speed PSD [(m/s)^2/Hz] at frequencies [Hz].
    band : tuple of float
        ``(f1, f2)`` [Hz].
    speed : float
        Vehicle speed [m/s], for the delays of a half car's rear wheel.
    coherence : callable, optional
        For a car on two tracks: their coherence ``gamma`` [-] at
        frequencies [Hz]; identical tracks (1) by default.

    Returns
    -------
    rms : dict
        Output name -> RMS [its unit], ``Wk`` and ``Wd`` included.
    mean : dict
        Power name -> mean [W], ``road`` included.

    """
    decades = math.log10(band[1] / band[0])
    count = int(200 * decades) + 2  # pragma: no mutate
    f = np.logspace(math.log10(band[0]), math.log10(band[1]), count)
    shape, n = model.A.shape[:-2], model.A.shape[-1]  # pragma: no mutate
    if shape and math.prod(shape) * f.size * n * n > _BUDGET:  # pragma: no mutate
        return cast(
            "tuple[dict[str, Any], dict[str, Any]]",  # pragma: no mutate (a type)
            # A batch is of quarter cars, whose loop has no delay to take the speed.
            _in_pieces(
                spectral_moments,
                model,
                f.size * n * n,
                psd,
                band,
                speed,  # pragma: no mutate
            ),
        )
    G = psd(f)
    parts = _roads(model, f, speed, coherence)

    def integral(values: Callable[[Any, Any], Array]) -> Any:
        total = sum(weight * values(x, delay) for weight, x, delay in parts)
        return plain(np.trapezoid(total * G * f, np.log(f)))

    def rms_of(C: Array, D: Array, weight: Any = 1.0) -> Any:
        return np.sqrt(
            integral(lambda x, delay: np.abs(output_response(x, delay, C, D) * weight) ** 2)
        )

    # One solve per design and frequency; every output is a combination.
    rms = {name: rms_of(C, D) for name, (C, D) in model.outputs.items()}
    for name in ("Wk", "Wd"):
        rms[name] = rms_of(*model.outputs["body_acceleration"], weighting(name)(f))
    for output, (metric, filter_name) in SEAT_WEIGHTINGS.items():
        if output in model.outputs:
            rms[metric] = rms_of(*model.outputs[output], weighting(filter_name)(f))
    rms = {name: plain(value) for name, value in rms.items()}
    # Mean of a power: int Re(x^H Q x) G df.
    forms = model.power_forms

    def power(form: QuadraticForm) -> Callable[[Any, Any], Array]:
        return lambda x, _: np.asarray(form.hermitian(x))

    mean = completed({name: integral(power(form)) for name, form in forms.items()})

    # The road's power: each tyre's force against the road speed under it.
    def road(x: Any, delay: Any) -> Array:
        return np.asarray(
            np.sum(
                [
                    np.real(output_response(x, delay, *model.outputs[name]) * np.conj(delay[:, i]))
                    for i, name in enumerate(model.static_loads)
                ],
                axis=0,
            )
        )

    mean["road"] = integral(road)
    return rms, mean


def _roads(
    model: RideModel, f: Array, speed: float, coherence: Callable[[Array], Array] | None
) -> list[tuple[Any, Any, Any]]:
    """The independent roads behind the inputs: ``(weight, state per unit road, delays)`` each.

    One road for a car on one track; for two tracks (:func:`spectral_moments`)
    the common road and each track's own, their delays zero on the columns
    they do not reach.
    """
    per_input, delay = input_responses(model, f, speed)
    if not model.tracks:
        return [(1.0, np.einsum("...fnk,fk->...fn", per_input, delay), delay)]
    gamma = np.ones_like(f) if coherence is None else np.asarray(coherence(f), dtype=float)
    roads: list[tuple[Any, Any, Any]] = [
        (gamma, np.einsum("...fnk,fk->...fn", per_input, delay), delay)
    ]
    for track in sorted(set(model.tracks)):
        own = delay * (np.asarray(model.tracks) == track)
        roads.append((1.0 - gamma, np.einsum("...fnk,fk->...fn", per_input, own), own))
    return roads


def _in_pieces(route: Callable[..., Any], model: RideModel, per_design: int, *args: Any) -> Any:
    """``route`` over a batch in pieces of as many designs as fit in :data:`_BUDGET`.

    Along the first axis; one index at a time, its own axes split in turn,
    when one alone does not fit. The same numbers either way (a batch is a
    quarter car: one road input, no delay).
    """
    shape = model.A.shape[:-2]
    row = math.prod(shape[1:]) * per_design  # one index of the first axis
    step = int(_BUDGET // row)  # pragma: no mutate (// and / agree under int)
    if step >= 1:
        pieces = [model[i : i + step] for i in range(0, shape[0], step)]
        join: Any = np.concatenate
    else:
        pieces, join = [model[i] for i in range(shape[0])], np.stack
    parts = [route(piece, *args) for piece in pieces]  # pragma: no mutate

    def joined(values: list[Any]) -> Any:
        # A value shared by a piece's designs (a zero copper loss) is a float.
        # (strict: the lists have one entry per piece by construction)
        pairs = zip(values, pieces, strict=True)  # pragma: no mutate
        return join([np.broadcast_to(v, c.A.shape[:-2]) for v, c in pairs])

    return tuple(
        {name: joined([p[k][name] for p in parts]) for name in part}
        if isinstance(part, dict)
        else joined([p[k] for p in parts])
        for k, part in enumerate(parts[0])  # pragma: no mutate (every part has the same keys)
    )
