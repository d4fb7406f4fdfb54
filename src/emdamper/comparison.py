"""Side-by-side comparison of devices by their dynamic features.

A :class:`Comparison` holds one :class:`~emdamper.features.Features` per
device and renders them as a terminal table, Markdown, CSV or JSON. The JSON
form maps each device's name to its features: that is the contract of
``emdamper features --format json``.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal, get_args

import numpy as np

from emdamper.device import Device
from emdamper.display import format_number
from emdamper.errors import InputError
from emdamper.features import FEATURE_UNITS, Features, features
from emdamper.network import Closure

__all__ = [
    "FORMATS",
    "Comparison",
    "Format",
    "compare",
    "format_number",
    "json_number",
    "json_text",
]

#: The name of an output format of :meth:`Comparison.render`.
Format = Literal["table", "markdown", "csv", "json"]
#: The formats :meth:`Comparison.render` writes.
FORMATS: tuple[str, ...] = get_args(Format)

#: Rows shown in text tables, in order, with their labels.
_ROWS: tuple[tuple[str, str], ...] = (
    ("resonance_frequency_hz", "resonance frequency"),
    ("static_force_gain", "static force gain"),
    ("resonant_force_gain", "resonant force gain"),
    ("static_impedance_gain", "static impedance gain"),
    ("resonant_impedance_gain", "resonant impedance gain"),
    ("peak_phase_deg", "peak phase of F/v"),
    ("peak_phase_frequency_hz", "  reached at"),
    ("phase_at_force_resonance_deg", "phase of F/v at resonance"),
    ("bandwidth_hz", "-3 dB bandwidth of H_a"),
    ("natural_frequency_hz", "natural frequency"),
    ("damping_ratio", "damping ratio"),
    ("high_frequency_impedance", "high-frequency impedance"),
    ("active_band_start_hz", "active band from"),
    ("active_band_end_hz", "active band to"),
    ("active_band_min_real_part", "most negative Re c_t"),
)


def json_number(value: Any) -> Any:
    """A value as JSON allows it.

    Parameters
    ----------
    value : object
        A float or anything JSON can hold.

    Returns
    -------
    object
        ``None`` (``null``) for NaN (an absent feature), ``"inf"`` or
        ``"-inf"`` for infinity, the value itself otherwise.

    Examples
    --------
    >>> json_number(float('inf')), json_number(float('nan')), json_number(2.5)
    ('inf', None, 2.5)

    """
    if isinstance(value, float) and math.isnan(value):
        return None
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return value


def json_text(data: Any, indent: int | None = 2) -> str:
    """Strict JSON text of plain data: every float through :func:`json_number`.

    Python's ``json`` writes NaN and infinity as ``NaN`` and ``Infinity``,
    which are not JSON; every JSON file and output of emdamper goes through
    here, so none ever holds them.

    Parameters
    ----------
    data : object
        Dicts, lists, tuples, strings, numbers (NumPy scalars too), bools, None.
    indent : int or None
        Indentation; None for one line.

    Returns
    -------
    str
        The JSON text, ending in a newline.

    Examples
    --------
    >>> print(json_text({'c_1': float('inf'), 'k_m': 2e5}, indent=None))
    {"c_1": "inf", "k_m": 200000.0}

    """

    def clean(value: Any) -> Any:
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items()}
        if isinstance(value, list | tuple):
            return [clean(v) for v in value]
        if isinstance(value, np.ndarray):
            return clean(value.tolist())
        if isinstance(value, bool | np.bool_):
            return bool(value)
        if isinstance(value, float | np.floating):
            return json_number(float(value))
        if isinstance(value, np.integer):
            return int(value)
        return value

    return json.dumps(clean(data), indent=indent, allow_nan=False) + "\n"


@dataclass(frozen=True)
class Comparison:
    """Features of several named devices, under one damping law.

    Attributes
    ----------
    features : Mapping[str, Features]
        Device name -> its features (one device each), in display order.

    """

    features: Mapping[str, Features]

    def rows(self) -> list[tuple[str, str, list[Any]]]:
        """The rows of the text renderings.

        Returns
        -------
        list of (str, str, list)
            Per feature shown: its label, its unit and its value for each device,
            in display order.

        """
        return [
            (
                label,
                FEATURE_UNITS[key],
                [getattr(f, key) for f in self.features.values()],
            )
            for key, label in _ROWS
        ]

    def to_table(self) -> str:
        """A plain-text table for the terminal.

        Returns
        -------
        str
            One row per feature, one column per device, 6 significant digits.

        """
        header = ["feature", "unit", *self.features]
        body = [[label, unit, *map(format_number, values)] for label, unit, values in self.rows()]
        widths = [max(len(r[i]) for r in [header, *body]) for i in range(len(header))]
        lines = [
            "  ".join(
                c.ljust(w) if i < 2 else c.rjust(w)
                for i, (c, w) in enumerate(zip(r, widths, strict=True))
            )
            for r in [header, *body]
        ]
        lines.insert(1, "  ".join("-" * w for w in widths))
        return "\n".join(lines) + "\n"

    def to_markdown(self) -> str:
        """A GitHub-flavoured Markdown table.

        Returns
        -------
        str
            One row per feature, one column per device, 6 significant digits.

        """
        header = ["feature", "unit", *self.features]
        lines = [
            "| " + " | ".join(header) + " |",
            "|" + "---|" * 2 + "---:|" * len(self.features),
        ]
        for label, unit, values in self.rows():
            lines.append("| " + " | ".join([label, unit, *map(format_number, values)]) + " |")
        return "\n".join(lines) + "\n"

    def to_csv(self) -> str:
        """CSV: one row per device, one column per feature (full precision).

        Returns
        -------
        str
            A header row (``device``, every feature, ``closure``), then one row per
            device; numbers written with ``repr``.

        """
        buffer = io.StringIO()
        keys = list(FEATURE_UNITS)
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(["device", *keys, "closure"])
        for name, f in self.features.items():
            values = f.as_dict()
            writer.writerow(
                [
                    name,
                    *(repr(values[k]) if isinstance(values[k], float) else values[k] for k in keys),
                    f.closure,
                ]
            )
        return buffer.getvalue()

    def to_json(self) -> str:
        """JSON: device name -> feature name -> value (null when absent).

        Returns
        -------
        str
            One object, indented; NaN is ``null``, an unbounded band end ``"inf"``.

        """
        return json_text({name: f.as_dict() for name, f in self.features.items()})

    def render(self, fmt: Format) -> str:
        """Render in one of :data:`~emdamper.comparison.FORMATS`.

        Parameters
        ----------
        fmt : {"table", "markdown", "csv", "json"}
            The rendering.

        Returns
        -------
        str
            The text (see :meth:`to_table`, :meth:`to_markdown`, :meth:`to_csv`,
            :meth:`to_json`).

        Raises
        ------
        InputError
            For an unknown format.

        """
        renderers = {
            "table": self.to_table,
            "markdown": self.to_markdown,
            "csv": self.to_csv,
            "json": self.to_json,
        }
        if fmt not in renderers:
            raise InputError(
                f"format = {fmt!r} is not allowed: format must be one of {', '.join(FORMATS)}"
            )
        return renderers[fmt]()


def compare(
    devices: Sequence[Device], c_a: float = 0.0, closure: Closure = "free-end"
) -> Comparison:
    """Compute the features of each device for one damping law.

    Parameters
    ----------
    devices : sequence of Device
        The devices, each with a unique name (the columns' headers).
    c_a : float
        Damping-law gain [N s/m] of the features that depend on it.
    closure : {"free-end", "machine"}
        The speed the damping law feeds back.

    Returns
    -------
    Comparison
        The devices' features, in the order given.

    Raises
    ------
    InputError
        If two devices share a name (their columns would be confused).

    Examples
    --------
    >>> from emdamper.presets import EHA, ROT
    >>> table = compare([EHA, ROT])
    >>> [round(f.resonance_frequency_hz, 2) for f in table.features.values()]
    [2.57, 29.47]

    """
    names = [d.name for d in devices]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise InputError(f"device names must be unique: {', '.join(duplicates)} given twice")
    return Comparison({d.name: features(d.parameters, c_a, closure) for d in devices})
