"""A frequency response as a file: the one CSV and JSON layout of every command.

``emdamper response``, ``emdamper transmissibility`` and the frequency
data of ``emdamper synth`` all write a header row, then one row per
frequency::

    frequency_hz,real,imag,magnitude,phase_deg[,sigma]

``frequency_hz`` [Hz]; the complex value and its magnitude in the
response's unit; ``phase_deg`` [deg] on the branch the caller chose (the
quantity's branch rule, an unwrapped phase, or the principal angle);
``sigma`` the standard deviation of the complex error, when known. Every
number is written with ``repr``, which reads back exactly. The JSON
layout is one object: the caller's header fields (device, quantity, unit,
...), then the arrays under the same names as the CSV columns. The
measurement reader (:mod:`emdamper.io.measurements`) reads the CSV back.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from emdamper.comparison import json_text

__all__ = ["COLUMNS", "response_to_csv", "response_to_json"]

#: The columns of a frequency-response file, in order (``sigma`` when known).
COLUMNS: tuple[str, ...] = ("frequency_hz", "real", "imag", "magnitude", "phase_deg")


def _columns(
    frequency_hz: ArrayLike, response: ArrayLike, phase_deg: ArrayLike, sigma: ArrayLike | None
) -> dict[str, list[float]]:
    z = np.asarray(response, dtype=complex)
    columns = {
        "frequency_hz": np.asarray(frequency_hz, dtype=float),
        "real": z.real,
        "imag": z.imag,
        "magnitude": np.abs(z),
        "phase_deg": np.asarray(phase_deg, dtype=float),
    }
    if sigma is not None:
        columns["sigma"] = np.asarray(sigma, dtype=float)
    return {name: [float(x) for x in values] for name, values in columns.items()}


def response_to_csv(
    frequency_hz: ArrayLike,
    response: ArrayLike,
    phase_deg: ArrayLike,
    sigma: ArrayLike | None = None,
) -> str:
    """CSV text of one frequency response (module docstring).

    Parameters
    ----------
    frequency_hz : array_like
        Frequencies [Hz], shape ``(M,)``.
    response : array_like of complex
        Values at those frequencies [the response's unit], shape ``(M,)``.
    phase_deg : array_like
        Their phase [deg], on the branch the caller chose.
    sigma : array_like, optional
        Standard deviation of each value's complex error [the response's
        unit]; adds the column ``sigma``.

    Returns
    -------
    str
        The header row and one row per frequency, each ending in a newline.

    """
    columns = _columns(frequency_hz, response, phase_deg, sigma)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in zip(*columns.values(), strict=True):
        writer.writerow([repr(x) for x in row])
    return buffer.getvalue()


def response_to_json(
    frequency_hz: ArrayLike,
    response: ArrayLike,
    phase_deg: ArrayLike,
    header: Mapping[str, Any],
) -> str:
    """JSON text of one frequency response: ``header``'s fields, then the columns as arrays.

    Parameters
    ----------
    frequency_hz : array_like
        Frequencies [Hz], shape ``(M,)``.
    response : array_like of complex
        Values at those frequencies [the response's unit], shape ``(M,)``.
    phase_deg : array_like
        Their phase [deg], on the branch the caller chose.
    header : mapping
        What the response is (``device``, ``quantity``, ``unit``, ...), written
        first and in order.

    Returns
    -------
    str
        One JSON object on one line, ending in a newline.

    """
    return json_text({**header, **_columns(frequency_hz, response, phase_deg, None)}, indent=None)
