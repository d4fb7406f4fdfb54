"""CSV time records: measured motions in, simulation histories out.

Input: a header row naming the columns, then one row per sample. Required:
``time`` [s] and one of ``velocity`` [m/s] or ``displacement`` [m];
optional: ``actuator_force`` [N], a measured ``force`` [N], and the machine's
measured ``current`` [A] and terminal ``voltage`` [V]. A header cell may carry its unit in
brackets (``velocity [m/s]``), which must then be the expected one; other
columns are ignored; lines starting with ``#`` are comments. Every problem
(a missing column, a blank cell, text in a numeric column, NaN or infinity,
time not increasing or not uniform) is an error naming the file, the line
and the column.

Output: the time histories of a simulation, one column per signal, power
and energy, each header cell ``name [unit]``.
"""

from __future__ import annotations

import csv
import io
import math
import os

import numpy as np

from emdamper.errors import InputError
from emdamper.io.files import csv_header, csv_rows, read_text
from emdamper.simulation.absorber import Simulation
from emdamper.simulation.signals import CHANNELS, Record, RecordError

__all__ = ["SIGNAL_UNITS", "read_record", "record_from_csv", "record_to_csv", "simulation_to_csv"]

#: The columns of an input record, with their units: time and a Record's channels.
_INPUT_UNITS = {"time": "s", **CHANNELS}

#: Unit of every simulated signal.
SIGNAL_UNITS = {
    "velocity": "m/s",
    "F": "N",
    "F_a": "N",
    "F_f": "N",
    "v1": "m/s",
    "delta": "m",
    "v_eq": "m/s",
    "x_eq": "m",
    "stroke": "m",
    "current": "A",
    "voltage": "V",
}


def _header(cells: list[str], source: str) -> dict[str, int]:
    columns = csv_header(cells, _INPUT_UNITS, source)
    if "time" not in columns:
        raise InputError(f"{source}, line 1: missing column time [s]")
    motion = [c for c in ("velocity", "displacement") if c in columns]
    if len(motion) != 1:
        raise InputError(
            f"{source}, line 1: give exactly one of the columns velocity [m/s] and displacement [m]"
        )
    return {k: v for k, v in columns.items() if k in _INPUT_UNITS}


def record_from_csv(text: str, source: str = "<string>") -> Record:
    """Parse a CSV record (module docstring).

    Parameters
    ----------
    text : str
        The file's text.
    source : str
        Where the text came from, prefixed to error messages.

    Returns
    -------
    Record
        Times [s], the motion and the other columns in their units.

    Raises
    ------
    InputError
        Naming the line and the column of the first problem.

    """
    rows = csv_rows(text, source)
    rows = [(n, c) for n, c in rows if c and not c[0].lstrip().startswith("#")]
    if not rows:
        raise InputError(f"{source}: the file is empty")
    _, header = rows[0]
    columns = _header(header, source)
    values: dict[str, list[float]] = {name: [] for name in columns}
    lines: list[int] = []
    for number, cells in rows[1:]:
        lines.append(number)
        for name, index in columns.items():
            if index >= len(cells) or not cells[index].strip():
                raise InputError(f"{source}, line {number}, column {name}: the cell is blank")
            text_value = cells[index].strip()
            try:
                value = float(text_value)
            except ValueError:
                raise InputError(
                    f"{source}, line {number}, column {name}: {text_value!r} is not a number"
                ) from None
            if not math.isfinite(value):
                raise InputError(
                    f"{source}, line {number}, column {name}: {text_value!r} is not finite"
                )
            values[name].append(value)
    if len(lines) < 2:
        raise InputError(f"{source}: a record needs at least two samples")
    arrays = {k: np.array(v) for k, v in values.items()}
    time, velocity = arrays.pop("time"), arrays.pop("velocity", None)
    try:
        return Record(time, velocity, **arrays)
    except RecordError as error:
        # The record's own check, located in the file.
        where = f"line {lines[error.sample]}, " if error.sample is not None else "line 1, "
        raise InputError(f"{source}, {where}column {error.channel}: {error.detail}") from None


def read_record(path: str | os.PathLike[str]) -> Record:
    """Read a CSV record.

    Parameters
    ----------
    path : str or path
        The file (module docstring for its layout).

    Returns
    -------
    Record
        The record (one of displacement [m] has no velocity).

    Raises
    ------
    InputError
        For an unreadable file, or a malformed one (line and column named).

    """
    return record_from_csv(read_text(path, "record"), str(path))


def _csv(columns: dict[str, np.ndarray]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in np.column_stack(list(columns.values())).tolist():
        writer.writerow([repr(x) for x in row])
    return buffer.getvalue()


def record_to_csv(record: Record) -> str:
    """CSV of a record in the input format (:func:`record_from_csv` reads it back).

    The input format takes one motion column, so a record that knows both
    keeps its velocity.

    Parameters
    ----------
    record : Record
        The record.

    Returns
    -------
    str
        A header with units (``time [s]``, ...), then one row per sample.

    """
    columns: dict[str, np.ndarray] = {"time [s]": record.time}
    motion = "velocity" if record.velocity is not None else "displacement"
    for name in (motion, "actuator_force", "force", "current", "voltage"):
        values = getattr(record, name)
        if values is not None:
            columns[f"{name} [{_INPUT_UNITS[name]}]"] = np.asarray(values, dtype=float)
    return _csv(columns)


def simulation_to_csv(simulation: Simulation) -> str:
    """CSV of one simulation's histories, columns ``name [unit]``.

    Parameters
    ----------
    simulation : Simulation
        One run (index a batch first).

    Returns
    -------
    str
        Time, every signal, power and energy, the stored energy and the
        balance residual, one row per sample.

    Raises
    ------
    InputError
        For a batch of runs.

    """
    if simulation.signals["F"].ndim != 1:
        raise InputError("a CSV holds one simulation; index the batch first")
    columns: dict[str, np.ndarray] = {"time [s]": simulation.time}
    columns.update({f"{k} [{SIGNAL_UNITS[k]}]": v for k, v in simulation.signals.items()})
    columns.update({f"power_{k} [W]": v for k, v in simulation.power.items()})
    columns.update({f"energy_{k} [J]": v for k, v in simulation.energy.items()})
    if simulation.stored_energy is not None and simulation.balance_residual is not None:
        columns["stored_energy [J]"] = simulation.stored_energy
        columns["balance_residual [J]"] = simulation.balance_residual
    return _csv(columns)
