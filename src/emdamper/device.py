"""A named device: its lumped parameters and, when it has them, its rotary data."""

from __future__ import annotations

from dataclasses import dataclass

from emdamper.parameters import Parameters
from emdamper.transmission import RotaryDesign

__all__ = ["Device"]


@dataclass(frozen=True, kw_only=True)
class Device:
    """An absorber with a name, as presets and device files provide it.

    Parameters
    ----------
    name : str
        Short name used in tables, legends and JSON keys.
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

    @classmethod
    def from_rotary(cls, name: str, rotary: RotaryDesign, description: str = "") -> Device:
        """A device whose lumped parameters are reduced from ``rotary``."""
        return cls(
            name=name,
            parameters=rotary.parameters(),
            description=description,
            rotary=rotary,
        )
