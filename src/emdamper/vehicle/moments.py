"""From a loop's state covariance to its mean powers, shared by every route of the ride metrics.

Each power of the balance (the passive damper's, the absorber's elements',
the machine's take) is a quadratic form of the states, so its mean is
``tr(Q P)`` for the state covariance ``P``, whichever route gave ``P``
(a Lyapunov equation, a spectral grid or the loop's modes).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from emdamper.vehicle.loop import RideModel

__all__ = ["completed", "mean_powers", "plain"]


def plain(value: Any) -> Any:
    """A float for a 0-d value, a float array otherwise.

    Parameters
    ----------
    value : float or array_like
        A metric [its unit].

    Returns
    -------
    float or numpy.ndarray
        The same numbers.

    Examples
    --------
    >>> plain(np.float64(2.0)), plain([1, 2])
    (2.0, array([1., 2.]))

    """
    array = np.asarray(value, dtype=float)
    return float(array) if array.ndim == 0 else array


def completed(mean: dict[str, Any]) -> dict[str, Any]:
    """The balance's terms that a model without them lacks: zero, and ``load`` all of ``harvest``.

    Parameters
    ----------
    mean : dict
        Mean powers by name [W]; changed in place.

    Returns
    -------
    dict
        ``mean`` with ``harvest``, ``copper`` and ``load``.

    Examples
    --------
    >>> completed({"passive_damper": 3.0})
    {'passive_damper': 3.0, 'harvest': 0.0, 'copper': 0.0, 'load': 0.0}

    """
    mean.setdefault("harvest", 0.0)
    mean.setdefault("copper", 0.0)
    mean.setdefault("load", mean["harvest"])
    return mean


def mean_powers(model: RideModel, P: Any) -> dict[str, Any]:
    """Mean of each power of ``model`` for the state covariance ``P`` (the road's aside).

    Parameters
    ----------
    model : RideModel
        The closed loop.
    P : numpy.ndarray
        Its state covariance [state units squared], ``(..., n, n)``.

    Returns
    -------
    dict
        Power name -> mean [W], completed by :func:`completed`.

    """
    forms = model.power_forms
    return completed({name: plain(form.mean(P)) for name, form in forms.items()})
