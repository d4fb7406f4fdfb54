"""Conversion to scipy.signal and python-control objects.

The state-space form (:func:`emdamper.network.state_space`) converts to
:class:`scipy.signal.StateSpace` (MISO) and, with the ``control`` extra, to a
named python-control ``StateSpace``; a single transfer function converts to
:class:`scipy.signal.TransferFunction` or python-control's
``TransferFunction``; the MISO pair ``F = H_a F_a - H_v v`` converts to a
python-control ``TransferFunction`` with inputs ``v``, ``F_a`` and output
``F``. python-control is imported only when one of its converters is called.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from emdamper.device import Device, as_parameters
from emdamper.errors import InputError
from emdamper.network import Closure, Quantity, StateSpace, state_space, transfer_function
from emdamper.parameters import Parameters
from emdamper.rational import Rational

__all__ = [
    "proper_coefficients",
    "require_control",
    "to_control_miso",
    "to_control_state_space",
    "to_control_transfer_function",
    "to_scipy_state_space",
    "to_scipy_transfer_function",
]


def _single(params: Parameters) -> None:
    if params.shape != ():
        raise InputError(
            f"conversion needs one device, got parameters of shape {params.shape}; "
            "index the family first (params[i])"
        )


def proper_coefficients(rational: Rational) -> tuple[list[float], list[float]]:
    """Numerator and denominator with leading zeros removed, checked to be proper.

    Parameters
    ----------
    rational : Rational
        One device's transfer function.

    Returns
    -------
    numerator, denominator : list of float
        Coefficients, highest power first, without leading zeros.

    Raises
    ------
    InputError
        If the numerator's degree exceeds the denominator's (an improper
        transfer function has no state-space realisation), or the
        denominator is zero.

    Examples
    --------
    >>> from emdamper.network import transfer_function
    >>> from emdamper.presets import ROT
    >>> proper_coefficients(transfer_function(ROT.parameters, 'H_a'))
    ([50.0, 200000.0], [5.6, 300.0, 200000.0])

    """
    num = np.trim_zeros(np.asarray(rational.numerator, dtype=float), "f")
    den = np.trim_zeros(np.asarray(rational.denominator, dtype=float), "f")
    if num.ndim != 1 or den.ndim != 1:
        raise InputError("conversion needs the coefficients of one device")
    if den.size == 0:
        raise InputError("the transfer function's denominator is zero")
    if num.size == 0:
        num = np.zeros(1)
    if num.size > den.size:
        raise InputError(
            f"the transfer function is improper (numerator degree {num.size - 1} > "
            f"denominator degree {den.size - 1}); it has no state-space realisation"
        )
    return num.tolist(), den.tolist()


def to_scipy_state_space(
    params: Parameters | Device, c_a: float | None = None, closure: Closure = "free-end"
) -> Any:
    """:class:`scipy.signal.StateSpace` of one device.

    Parameters
    ----------
    params : Parameters or Device
        One device.
    c_a : float, optional
        Damping-law gain [N s/m] that closes the loop (input ``v`` only);
        None for the open loop (inputs ``v`` [m/s], ``F_a`` [N]).
    closure : {"free-end", "machine"}
        The speed the damping law feeds back.

    Returns
    -------
    scipy.signal.StateSpace
        States ``delta`` [m], ``v_eq`` [m/s]; output ``F`` [N].

    Raises
    ------
    InputError
        For a family of devices.

    Examples
    --------
    >>> from emdamper.presets import ROT
    >>> ss = to_scipy_state_space(ROT.parameters)
    >>> ss.A.shape, ss.B.shape
    ((2, 2), (2, 2))

    """
    params = as_parameters(params)
    _single(params)
    ss = state_space(params, c_a, closure)
    from scipy import signal  # slow to import: kept out of start-up

    return signal.StateSpace(ss.A, ss.B, ss.C, ss.D)


def to_scipy_transfer_function(
    params: Parameters | Device, quantity: Quantity, c_a: float = 0.0, closure: Closure = "free-end"
) -> Any:
    """:class:`scipy.signal.TransferFunction` of ``H_a``, ``H_v`` or ``c_t``.

    Parameters
    ----------
    params : Parameters or Device
        One device.
    quantity : {"H_a", "H_v", "c_t"}
        The transfer function.
    c_a : float
        Damping-law gain [N s/m] of ``c_t``.
    closure : {"free-end", "machine"}
        The speed the damping law feeds back.

    Returns
    -------
    scipy.signal.TransferFunction
        The same function of ``s`` [rad/s].

    Raises
    ------
    InputError
        For a family of devices.

    Examples
    --------
    >>> from emdamper.presets import ROT
    >>> tf = to_scipy_transfer_function(ROT.parameters, 'H_v')
    >>> round(float(tf.num[-1] / tf.den[-1]), 6)
    250.0

    """
    params = as_parameters(params)
    _single(params)
    num, den = proper_coefficients(transfer_function(params, quantity, c_a, closure))
    from scipy import signal  # slow to import: kept out of start-up

    return signal.TransferFunction(num, den)


def require_control() -> Any:
    """python-control, or a clear error naming the extra that installs it.

    Returns
    -------
    module
        The ``control`` package.

    Raises
    ------
    InputError
        When python-control is not installed.

    Examples
    --------
    >>> require_control().__name__
    'control'

    """
    try:
        import control
    except ImportError:
        raise InputError(
            "python-control is not installed; install the extra: pip install 'emdamper[control]'"
        ) from None
    return control


def to_control_state_space(
    params: Parameters | Device,
    c_a: float | None = None,
    closure: Closure = "free-end",
    name: str = "absorber",
) -> Any:
    """python-control ``StateSpace`` with named states, inputs and output.

    Parameters
    ----------
    params : Parameters or Device
        One device.
    c_a : float, optional
        Damping-law gain [N s/m] that closes the loop (input ``v`` only);
        None for the open loop (inputs ``v``, ``F_a``).
    closure : {"free-end", "machine"}
        The speed the damping law feeds back.
    name : str
        The system's name.

    Returns
    -------
    control.StateSpace
        States ``delta`` [m], ``v_eq`` [m/s]; output ``F`` [N].

    Raises
    ------
    InputError
        For a family of devices, or when python-control is not installed.

    Examples
    --------
    >>> from emdamper.presets import ROT
    >>> sys = to_control_state_space(ROT, c_a=1500.0)
    >>> sys.state_labels, sys.input_labels, sys.output_labels
    (['delta', 'v_eq'], ['v'], ['F'])

    """
    params = as_parameters(params)
    control = require_control()
    _single(params)
    ss: StateSpace = state_space(params, c_a, closure)
    return control.ss(
        ss.A,
        ss.B,
        ss.C,
        ss.D,
        states=list(ss.states),
        inputs=list(ss.inputs),
        outputs=list(ss.outputs),
        name=name,
    )


def to_control_transfer_function(
    rational: Rational, input_name: str, output_name: str, name: str | None = None
) -> Any:
    """python-control SISO ``TransferFunction`` of a :class:`~emdamper.rational.Rational`.

    Parameters
    ----------
    rational : Rational
        One device's transfer function.
    input_name, output_name : str
        The signals' names.
    name : str, optional
        The system's name.

    Returns
    -------
    control.TransferFunction
        The same function of ``s`` [rad/s].

    Raises
    ------
    InputError
        For an improper function, or when python-control is not installed.

    Examples
    --------
    >>> from emdamper.network import transfer_function
    >>> from emdamper.presets import ROT
    >>> tf = to_control_transfer_function(transfer_function(ROT, 'H_a'), 'F_a', 'F')
    >>> round(float(abs(tf(0))), 12)
    1.0

    """
    control = require_control()
    num, den = proper_coefficients(rational)
    return control.tf(num, den, inputs=[input_name], outputs=[output_name], name=name)


def to_control_miso(params: Parameters | Device, name: str = "absorber") -> Any:
    """python-control MISO ``TransferFunction`` ``F = [-H_v, H_a] [v, F_a]^T``.

    Parameters
    ----------
    params : Parameters or Device
        One device.
    name : str
        The system's name.

    Returns
    -------
    control.TransferFunction
        Inputs ``v`` [m/s] and ``F_a`` [N], output ``F`` [N].

    Raises
    ------
    InputError
        For a family of devices, or when python-control is not installed.

    Examples
    --------
    >>> from emdamper.presets import ROT
    >>> sys = to_control_miso(ROT)
    >>> sys.ninputs, sys.noutputs
    (2, 1)

    """
    params = as_parameters(params)
    control = require_control()
    _single(params)
    h_v = proper_coefficients(transfer_function(params, "H_v"))
    h_a = proper_coefficients(transfer_function(params, "H_a"))
    return control.tf(
        [[[-c for c in h_v[0]], h_a[0]]],
        [[h_v[1], h_a[1]]],
        inputs=["v", "F_a"],
        outputs=["F"],
        name=name,
    )
