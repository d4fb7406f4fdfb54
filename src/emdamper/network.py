"""The network's physics: ``D(s)``, ``H_a``, ``H_v``, ``c_t`` and the state-space form.

The generalized model's transfer functions: the MISO pair, the SISO
mechanical impedance and the state-space form (theory in the documentation,
"The generalized absorber"). Sign convention (written once, here):
``F`` is the force the absorber exerts on the suspension at its free end,
``v`` the free end's speed relative to the other mount, and ::

    F(s) = H_a(s) F_a(s) - H_v(s) v(s)

so the power into the absorber is ``-F v`` and ``F/v = -H_v``.

The ``c_1 = inf`` limit is taken in one place: every polynomial below is
the paper's divided by ``c_1``, i.e. written in ``g = 1/c_1``, which is
exactly 0 for a rigid transmission. With ``D~ = D / c_1``::

    D~(s)   = (k_m + s c_m) + (s m_eq + c_eq) (g k_m + s (g c_m + 1))
    H_a(s)  = (k_m + s c_m) / D~(s)
    H_v(s)  = (k_m + s c_m)(s m_eq + c_eq) / D~(s)

The damping law closes the loop in one of two ways (``closure``):

* ``"free-end"`` — ``F_a = -c_a v``, the paper's law: the machine is
  commanded from the measured suspension speed. Then
  ``c_t = -F/v = H_a (s m_eq + c_eq + c_a)``.
* ``"machine"`` — ``F_a = -c_a v_eq``, the machine brakes its own speed, as a
  shunted machine physically does. That is extra damping ``c_a`` in parallel
  with ``c_eq``, so ``c_t = H_v`` evaluated with ``c_eq + c_a``; it is passive
  for every ``c_a >= 0``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, get_args

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper.device import Device, as_parameters
from emdamper.errors import InputError
from emdamper.parameters import Parameters, validate_non_negative
from emdamper.rational import Rational

__all__ = [
    "CLOSURES",
    "MAX_GAIN",
    "QUANTITIES",
    "Closure",
    "Quantity",
    "StateSpace",
    "check_closure",
    "check_gain",
    "denominator",
    "evaluate",
    "state_space",
    "transfer_function",
    "transfer_functions",
]

#: The name of a transfer function of the model.
Quantity = Literal["H_a", "H_v", "c_t"]
#: The name of a damping-law closure: the speed the law feeds back.
Closure = Literal["free-end", "machine"]
#: Every transfer function's name.
QUANTITIES: tuple[str, ...] = get_args(Quantity)
#: Every closure's name.
CLOSURES: tuple[str, ...] = get_args(Closure)

Array = NDArray[np.float64]


def check_closure(closure: str) -> Closure:
    """Check a damping-law closure's name.

    Parameters
    ----------
    closure : str
        ``"free-end"`` or ``"machine"``.

    Returns
    -------
    str
        ``closure`` itself.

    Raises
    ------
    InputError
        For any other name.

    Examples
    --------
    >>> check_closure('machine')
    'machine'
    >>> check_closure('wheel')
    Traceback (most recent call last):
        ...
    emdamper.errors.InputError: closure = 'wheel' is not allowed: closure must be one of ...

    """
    if closure not in CLOSURES:
        raise InputError(
            f"closure = {closure!r} is not allowed: closure must be one of {', '.join(CLOSURES)}"
        )
    return closure  # type: ignore[return-value]


#: The largest damping-law gain [N s/m]: far beyond any damper (they stay
#: below 1e7), and far within what the features' polynomials can square
#: without overflow (they fail near 1e150).
MAX_GAIN = 1e12


def check_gain(c_a: ArrayLike) -> float | Array:
    """Validate the damping-law gain ``c_a`` (finite, from 0 to :data:`MAX_GAIN`).

    Parameters
    ----------
    c_a : float or array_like
        The gain [N s/m].

    Returns
    -------
    float or numpy.ndarray
        The gain [N s/m], a float for a scalar.

    Raises
    ------
    InputError
        For a negative, infinite, too large or non-numeric gain.

    Examples
    --------
    >>> check_gain(1500)
    1500.0
    >>> check_gain(-1.0)
    Traceback (most recent call last):
        ...
    emdamper.errors.InputError: c_a = -1.0 N s/m is not allowed: c_a must be finite and >= 0

    """
    gain = validate_non_negative("c_a", c_a, "N s/m")
    if np.any(np.asarray(gain) > MAX_GAIN):
        largest = float(np.max(gain))
        raise InputError(
            f"c_a = {largest!r} N s/m is not allowed: c_a must be at most {MAX_GAIN:.0e} N s/m"
        )
    return gain


def _stack(*columns: ArrayLike) -> Array:
    return np.stack(
        np.broadcast_arrays(*(np.asarray(c, dtype=np.float64) for c in columns)),
        axis=-1,
    )


def denominator(params: Parameters, c_eq_extra: ArrayLike = 0.0) -> Array:
    """Coefficients of ``D(s)/c_1``, highest power first [shape ``(..., 3)``].

    Parameters
    ----------
    params : Parameters or Device
        The device(s).
    c_eq_extra : float or array_like
        Damping added in parallel with ``c_eq`` [N s/m] (the machine-speed
        closure's ``c_a``).

    Returns
    -------
    numpy.ndarray
        ``[m_eq (1 + g c_m), c_m + g k_m m_eq + c (1 + g c_m), k_m (1 + g c)]``
        with ``g = 1/c_1`` and ``c = c_eq + c_eq_extra``; all positive.

    Examples
    --------
    >>> from emdamper.presets import ROT
    >>> denominator(ROT.parameters).tolist()
    [5.6, 300.0, 200000.0]

    """
    g = params.inverse_c_1
    c = np.add(params.c_eq, c_eq_extra)
    series = 1.0 + np.multiply(g, params.c_m)
    return _stack(
        np.multiply(params.m_eq, series),
        params.c_m + np.multiply(g, params.k_m) * params.m_eq + c * series,
        params.k_m * (1.0 + np.multiply(g, c)),
    )


def _compliance(params: Parameters) -> Array:
    # k_m + s c_m, padded to degree 2.
    return _stack(0.0, params.c_m, params.k_m)  # the zero broadcasts to the family


def _times_mass_branch(poly: Array, m_eq: ArrayLike, damping: ArrayLike) -> Array:
    # (p1 s + p0) (m s + c) for a degree-1 polynomial p stored as [0, p1, p0].
    p1, p0 = poly[..., 1], poly[..., 2]
    m_eq, damping = np.asarray(m_eq, dtype=np.float64), np.asarray(damping, dtype=np.float64)
    return _stack(p1 * m_eq, p1 * damping + p0 * m_eq, p0 * damping)


def transfer_function(
    params: Parameters | Device,
    quantity: Quantity,
    c_a: ArrayLike = 0.0,
    closure: Closure = "free-end",
) -> Rational:
    """The exact rational function of ``H_a``, ``H_v`` or ``c_t``.

    Parameters
    ----------
    params : Parameters or Device
        The device(s).
    quantity : {"H_a", "H_v", "c_t"}
        ``H_a`` = F/F_a [N/N] (a mechanical filter), ``H_v`` [N s/m] (the
        uncontrolled mechanical impedance, ``F = -H_v v`` when ``F_a = 0``),
        ``c_t = -F/v`` [N s/m] under the damping law of gain ``c_a``.
    c_a : float or array_like
        Damping-law gain [N s/m], used by ``c_t`` only.
    closure : {"free-end", "machine"}
        Which speed the damping law feeds back (module docstring).

    Returns
    -------
    Rational
        Numerator and denominator coefficients (the paper's polynomials
        divided by ``c_1``), exact for ``c_1 = inf``.

    Examples
    --------
    >>> from emdamper.presets import ROT
    >>> tf = transfer_function(ROT.parameters, "H_a")
    >>> tf.numerator.tolist(), tf.denominator.tolist()
    ([0.0, 50.0, 200000.0], [5.6, 300.0, 200000.0])

    """
    params = as_parameters(params)
    if quantity not in QUANTITIES:
        raise InputError(
            f"quantity = {quantity!r} is not allowed: quantity must be one of "
            f"{', '.join(QUANTITIES)}"
        )
    check_closure(closure)
    compliance = _compliance(params)
    if quantity == "H_a":
        return Rational(compliance, denominator(params))
    if quantity == "H_v":
        return Rational(
            _times_mass_branch(compliance, params.m_eq, params.c_eq),
            denominator(params),
        )
    return _closed(params, compliance, check_gain(c_a), closure)


def _closed(params: Parameters, compliance: Array, gain: float | Array, closure: str) -> Rational:
    # c_t: the mass branch's damping and (machine closure) D(s) take c_a.
    numerator = _times_mass_branch(compliance, params.m_eq, np.add(params.c_eq, gain))
    if closure == "free-end":
        return Rational(numerator, denominator(params))
    return Rational(numerator, denominator(params, gain))


def transfer_functions(
    params: Parameters | Device, c_a: ArrayLike = 0.0, closure: Closure = "free-end"
) -> tuple[Rational, Rational, Rational]:
    """``H_a``, ``H_v`` and ``c_t`` at once, sharing their common factors.

    The same rational functions as three calls of :func:`transfer_function`,
    for about a third of the work: the compliance and ``D(s)`` are built
    once, and ``c_t`` is ``H_v`` itself for a scalar ``c_a = 0``.

    Parameters
    ----------
    params : Parameters or Device
        The device(s).
    c_a : float or array_like
        Damping-law gain [N s/m] of ``c_t``.
    closure : {"free-end", "machine"}
        Which speed the damping law feeds back.

    Returns
    -------
    tuple of Rational
        ``(H_a, H_v, c_t)``, as :func:`transfer_function` gives them.

    Examples
    --------
    >>> from emdamper.presets import ROT
    >>> h_a, h_v, c_t = transfer_functions(ROT.parameters, c_a=100.0)
    >>> h_v.numerator.tolist(), c_t.numerator.tolist()
    ([280.0, 1132500.0, 50000000.0], [280.0, 1137500.0, 70000000.0])

    """
    params = as_parameters(params)
    check_closure(closure)
    gain = check_gain(c_a)
    compliance = _compliance(params)
    den = denominator(params)
    h_v = Rational(_times_mass_branch(compliance, params.m_eq, params.c_eq), den)
    # (an array of zeros still broadcasts c_t to its shape)
    scalar_zero = np.ndim(gain) == 0 and float(gain) == 0.0
    c_t = h_v if scalar_zero else _closed(params, compliance, gain, closure)
    return Rational(compliance, den), h_v, c_t


def evaluate(
    params: Parameters,
    quantity: Quantity,
    s: ArrayLike,
    c_a: ArrayLike = 0.0,
    closure: Closure = "free-end",
) -> NDArray[np.complex128]:
    """Evaluate ``H_a``, ``H_v`` or ``c_t`` at complex frequencies ``s``.

    The device shape and ``s`` broadcast: parameters of shape ``(N, 1)`` and
    ``s`` of shape ``(M,)`` give an ``(N, M)`` result.

    Parameters
    ----------
    params : Parameters or Device
        The device(s).
    quantity : {"H_a", "H_v", "c_t"}
        The transfer function (:func:`transfer_function`).
    s : array_like
        Complex frequencies [rad/s].
    c_a : float or array_like
        Damping-law gain [N s/m], used by ``c_t`` only.
    closure : {"free-end", "machine"}
        Which speed the damping law feeds back.

    Returns
    -------
    numpy.ndarray of complex
        The values [N/N for ``H_a``, N s/m otherwise].

    Examples
    --------
    >>> from emdamper.presets import EHA
    >>> round(complex(evaluate(EHA.parameters, "H_a", 0.0)).real, 12)  # 1 / (1 + c_eq / c_1)
    0.944444444444

    """
    return transfer_function(params, quantity, c_a, closure)(s)


@dataclass(frozen=True)
class StateSpace:
    """The 2-state form of the model: ``x' = A x + B u``, ``y = C x + D u``.

    States ``delta`` (compliance deflection ``x - x1`` [m]) and ``v_eq``
    (equivalent-mass speed [m/s]); inputs ``v`` [m/s] and ``F_a`` [N] (only
    ``v`` once a damping law closes the loop); output ``F`` [N].

    Attributes
    ----------
    A, B, C, D : numpy.ndarray
        Shapes ``(..., 2, 2)``, ``(..., 2, m)``, ``(..., 1, 2)``, ``(..., 1, m)``
        with ``m`` inputs; leading axes index devices.
    states, inputs, outputs : tuple of str
        Signal names, in order.

    """

    A: Array
    B: Array
    C: Array
    D: Array
    states: tuple[str, ...] = ("delta", "v_eq")
    inputs: tuple[str, ...] = ("v", "F_a")
    outputs: tuple[str, ...] = ("F",)

    def poles(self) -> NDArray[np.complex128]:
        """Eigenvalues of ``A``.

        Returns
        -------
        numpy.ndarray of complex
            The poles [rad/s], shape ``(..., 2)``.

        """
        return np.asarray(np.linalg.eigvals(self.A), dtype=np.complex128)

    def natural_frequency(self) -> Array:
        """Undamped natural frequency ``sqrt(det A)``.

        Returns
        -------
        numpy.ndarray
            [rad/s], one per device.

        """
        return np.asarray(np.sqrt(np.linalg.det(self.A)))

    def damping_ratio(self) -> Array:
        """Damping ratio ``-trace(A) / (2 sqrt(det A))``.

        Returns
        -------
        numpy.ndarray
            [-], one per device.

        """
        trace: Array = np.trace(self.A, axis1=-2, axis2=-1)
        return -trace / (2.0 * self.natural_frequency())


def state_space(
    params: Parameters | Device,
    c_a: ArrayLike | None = None,
    closure: Closure = "free-end",
) -> StateSpace:
    """The state-space form of the model (open loop, or closed by a damping law).

    With ``a = c_1/(c_1 + c_m)`` and ``b = k_m/(c_1 + c_m)``::

        delta'     = a (v - v_eq) - b delta
        m_eq v_eq' = F_a + a (k_m delta + c_m (v - v_eq)) - c_eq v_eq
        F          = -a (k_m delta + c_m (v - v_eq))

    Parameters
    ----------
    params : Parameters or Device
        The device(s).
    c_a : float or None
        ``None`` for the open loop (inputs ``v``, ``F_a``); a gain [N s/m] to
        close the damping law, leaving the single input ``v``.
    closure : {"free-end", "machine"}
        Which speed the law feeds back.

    Returns
    -------
    StateSpace
        States ``delta`` [m] and ``v_eq`` [m/s], output ``F`` [N].

    Examples
    --------
    >>> from emdamper.presets import ROT
    >>> ss = state_space(ROT.parameters)
    >>> ss.A.round(6).tolist()
    [[0.0, -1.0], [35714.285714, -53.571429]]

    """
    params = as_parameters(params)
    check_closure(closure)
    g = params.inverse_c_1
    a = 1.0 / (1.0 + np.multiply(g, params.c_m))
    b = np.multiply(g, params.k_m) * a
    m, k, c_m = params.m_eq, params.k_m, params.c_m
    c_eq = params.c_eq
    if c_a is not None and closure == "machine":
        c_eq = np.add(c_eq, check_gain(c_a))
    shape = np.broadcast_shapes(*(np.shape(x) for x in (a, b, m, k, c_m, c_eq)))
    A = np.zeros((*shape, 2, 2))
    B = np.zeros((*shape, 2, 2))
    C = np.zeros((*shape, 1, 2))
    D = np.zeros((*shape, 1, 2))
    A[..., 0, 0] = 0.0 - b  # +0.0, not -0.0, for a rigid device
    A[..., 0, 1] = -a
    A[..., 1, 0] = a * k / m
    A[..., 1, 1] = -(a * c_m + c_eq) / m
    B[..., 0, 0] = a
    B[..., 1, 0] = a * c_m / m
    B[..., 1, 1] = 1.0 / m
    C[..., 0, 0] = -a * k
    C[..., 0, 1] = a * c_m
    D[..., 0, 0] = -a * c_m
    if c_a is None:
        return StateSpace(A, B, C, D)
    if closure == "machine":
        return StateSpace(A, B[..., :1], C, D[..., :1], inputs=("v",))
    gain = np.asarray(check_gain(c_a))[..., None]
    # F_a = -c_a v: the v column absorbs -c_a times the F_a column.
    return StateSpace(A, (B[..., 0] - gain * B[..., 1])[..., None], C, D[..., :1], inputs=("v",))
