"""Frequency-response measurement CSV files: in for a fit, out from a synthesis.

A header row, then one row per frequency: ``frequency_hz`` [Hz] and either
``real``, ``imag`` or ``magnitude``, ``phase_deg``; optionally ``sigma``
(the standard deviation of the complex error, in the response's unit) or
``weight`` (its inverse). A column may carry its unit in brackets
(``frequency_hz [Hz]``, ``real [N s/m]``): it must then be the one named
here, since units are not converted, and a name may appear only once.
Other columns are ignored; lines starting with ``#`` are comments. The
response is ``H_v`` itself (not ``-H_v``), ``c_t`` or ``H_a``, as the caller
says. Every problem (a missing column, a blank or
non-numeric cell, a frequency that is not positive, a duplicate frequency)
is an error naming the file, the line and the column.
"""

from __future__ import annotations

import math
import os

import numpy as np

from emdamper.errors import InputError
from emdamper.frequency import UNITS
from emdamper.identification.frequency_fit import FrequencyData
from emdamper.io.files import csv_header, csv_rows, read_text
from emdamper.io.responses import response_to_csv

__all__ = ["frequency_data_from_csv", "frequency_data_to_csv", "read_frequency_data"]


def frequency_data_from_csv(
    text: str, quantity: str, c_a: float = 0.0, closure: str = "free-end", source: str = "<string>"
) -> FrequencyData:
    """Parse a frequency-response CSV (module docstring).

    Parameters
    ----------
    text : str
        The file's text.
    quantity : {"H_v", "c_t", "H_a"}
        What the values are (``H_v`` itself, not ``-H_v``).
    c_a : float
        Damping-law gain [N s/m] of ``c_t`` data.
    closure : {"free-end", "machine"}
        Its closure.
    source : str
        Where the text came from, prefixed to error messages.

    Returns
    -------
    FrequencyData
        The samples: frequencies [Hz], complex values [N s/m or N/N] and, when
        given, their standard deviations.

    Raises
    ------
    InputError
        For a missing column, a blank, non-numeric or non-finite cell, a
        frequency that is not positive or appears twice; the message names the
        line and the column.

    """
    rows = csv_rows(text, source)
    rows = [(n, c) for n, c in rows if c and not c[0].lstrip().startswith("#")]
    if not rows:
        raise InputError(f"{source}: the file is empty")
    unit = UNITS[quantity] if quantity in UNITS else "-"
    header = csv_header(
        rows[0][1],
        {
            "frequency_hz": "Hz",
            "real": unit,
            "imag": unit,
            "magnitude": unit,
            "sigma": unit,
            "phase_deg": "deg",
        },
        source,
    )
    if "frequency_hz" not in header:
        raise InputError(f"{source}, line 1: missing column frequency_hz")
    if {"real", "imag"} <= set(header):
        pair = ("real", "imag")
    elif {"magnitude", "phase_deg"} <= set(header):
        pair = ("magnitude", "phase_deg")
    else:
        raise InputError(f"{source}, line 1: give the columns real, imag or magnitude, phase_deg")
    names = ["frequency_hz", *pair, *[c for c in ("sigma", "weight") if c in header]]
    columns: dict[str, list[float]] = {n: [] for n in names}
    for number, cells in rows[1:]:
        for name in names:
            index = header[name]
            if index >= len(cells) or not cells[index].strip():
                raise InputError(f"{source}, line {number}, column {name}: the cell is blank")
            where = f"{source}, line {number}, column {name}"
            try:
                value = float(cells[index])
            except ValueError:
                raise InputError(f"{where}: {cells[index].strip()!r} is not a number") from None
            if not math.isfinite(value):
                raise InputError(f"{where}: {cells[index].strip()!r} is not finite")
            if name in ("frequency_hz", "magnitude", "sigma", "weight") and value <= 0:
                raise InputError(f"{source}, line {number}, column {name}: {value!r} must be > 0")
            columns[name].append(value)
    f = np.array(columns["frequency_hz"])
    if len(np.unique(f)) != f.size:
        raise InputError(f"{source}: a frequency appears twice")
    if pair == ("real", "imag"):
        response = np.array(columns["real"]) + 1j * np.array(columns["imag"])
    else:
        response = np.array(columns["magnitude"]) * np.exp(1j * np.radians(columns["phase_deg"]))
    sigma = None
    if "sigma" in columns:
        sigma = np.array(columns["sigma"])
    elif "weight" in columns:
        sigma = 1.0 / np.array(columns["weight"])
    try:
        return FrequencyData(f, response, quantity, c_a, closure, sigma)
    except InputError as error:
        raise InputError(f"{source}: {error}") from None


def read_frequency_data(
    path: str | os.PathLike[str], quantity: str, c_a: float = 0.0, closure: str = "free-end"
) -> FrequencyData:
    """Read a frequency-response CSV file.

    Parameters
    ----------
    path : str or path
        The file (:func:`frequency_data_from_csv` for its layout).
    quantity : {"H_v", "c_t", "H_a"}
        What the values are.
    c_a : float
        Damping-law gain [N s/m] of ``c_t`` data.
    closure : {"free-end", "machine"}
        Its closure.

    Returns
    -------
    FrequencyData
        The samples.

    """
    return frequency_data_from_csv(read_text(path, "data"), quantity, c_a, closure, str(path))


def frequency_data_to_csv(data: FrequencyData) -> str:
    """CSV of a data set, readable by :func:`frequency_data_from_csv`.

    Parameters
    ----------
    data : FrequencyData
        The samples; their phase is written as the principal angle.

    Returns
    -------
    str
        The layout of :mod:`emdamper.io.responses`, with ``sigma`` when the
        data carry it.

    """
    z = data.response
    return response_to_csv(data.frequency_hz, z, np.degrees(np.angle(z)), data.sigma)
