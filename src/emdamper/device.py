"""A named device: its lumped parameters and, when it has them, its rotary data."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from emdamper.errors import InputError
from emdamper.parameters import Parameters
from emdamper.transmission import RotaryDesign

__all__ = ["Device", "as_parameters"]


@dataclass(frozen=True, kw_only=True)
class Device:
    """An absorber with a name, as presets and device files provide it.

    Parameters
    ----------
    name : str
        Short name used in tables, legends, JSON keys and file names (the
        report's ``parameters_<name>.toml``): one line of at most 64
        characters, without a path separator or a control character.
    parameters : Parameters
        The five lumped parameters (one device).
    description : str
        Free text: what it is and where the numbers come from.
    rotary : RotaryDesign or None
        The rotary data the parameters were reduced from, if any.

    """

    name: str
    parameters: Parameters
    description: str = ""
    rotary: RotaryDesign | None = None

    def __post_init__(self) -> None:
        name = self.name
        bad = isinstance(name, str) and any(c in "/\\" or not c.isprintable() for c in name)
        if not isinstance(name, str) or not name.strip() or len(name) > 64 or bad:
            raise InputError(
                f"name = {name!r} is not allowed: a device name is 1 to 64 printable "
                "characters without / or \\ (it names files)"
            )

    @classmethod
    def from_rotary(cls, name: str, rotary: RotaryDesign, description: str = "") -> Device:
        """A device whose lumped parameters are reduced from ``rotary``."""
        return cls(
            name=name,
            parameters=rotary.parameters(),
            description=description,
            rotary=rotary,
        )


def as_parameters(value: Any, name: str = "params") -> Parameters:
    """The lumped parameters of ``value``: Parameters as given, a Device's own.

    Every function that takes a device takes either, so that a preset
    (``emdamper.ROT``, a :class:`Device`) works where its parameters do.

    Parameters
    ----------
    value : Parameters or Device
        The device(s).
    name : str
        The argument's name, for the message.

    Returns
    -------
    params : Parameters
        ``value`` itself, or the Device's parameters.

    Raises
    ------
    InputError
        For anything else, naming the argument and its type.

    Examples
    --------
    >>> from emdamper.presets import ROT
    >>> as_parameters(ROT) is ROT.parameters
    True
    >>> as_parameters('rot')
    Traceback (most recent call last):
        ...
    emdamper.errors.InputError: params must be Parameters or a Device (a preset such as ...

    """
    if isinstance(value, Parameters):
        return value
    if isinstance(value, Device):
        return value.parameters
    raise InputError(
        f"{name} must be Parameters or a Device (a preset such as emdamper.ROT), "
        f"got {type(value).__name__}"
    )
