"""How results show themselves: a concise text table for ``repr`` and an HTML one for notebooks.

Every record a user meets (parameters, features, responses, simulations,
dyno tests, ride metrics, fits) builds a :class:`Table` of its headline
values with their units; ``repr`` prints it as aligned text and Jupyter
renders ``_repr_html_`` as a small HTML table. Arrays are summarised by
their shape and range, never printed whole: a record of a million samples
shows in a few lines.
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Displayed", "Table", "format_number", "summary"]


def format_number(value: Any) -> str:
    """A value as a table shows it.

    Parameters
    ----------
    value : object
        A float, a bool or anything else.

    Returns
    -------
    str
        6 significant digits for a float, ``"none"`` for NaN, ``"inf"`` for
        infinity, ``"yes"``/``"no"`` for a bool, ``str(value)`` otherwise.

    """
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, float | np.floating):
        if math.isnan(value):
            return "none"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return f"{float(value):.6g}"
    return str(value)


def summary(value: Any) -> str:
    """A scalar as :func:`format_number` writes it; an array by its size and range.

    Parameters
    ----------
    value : object
        A number, a bool, an array or anything else.

    Returns
    -------
    str
        For example ``"2e+05"``, or ``"100 values, 1 to 40"`` for an array
        (``"100 values, all 50"`` when they are equal; NaN left out of the
        range; ``"100 values, 37 yes"`` for flags).

    """
    array = np.asarray(value) if isinstance(value, np.ndarray | list | tuple) else None
    if array is None or array.ndim == 0:
        return format_number(value.item() if isinstance(value, np.ndarray) else value)
    count = f"{array.size} values" if array.ndim == 1 else f"{'x'.join(map(str, array.shape))}"
    if array.dtype == np.bool_:
        return f"{count}, {int(array.sum())} yes"
    if array.size == 0 or not np.issubdtype(array.dtype, np.number):
        return count
    finite = array[~np.isnan(array)] if np.issubdtype(array.dtype, np.floating) else array
    if finite.size == 0:
        return f"{count}, all none"
    low, high = finite.min(), finite.max()
    if low == high:
        return f"{count}, all {format_number(low)}"
    return f"{count}, {format_number(low)} to {format_number(high)}"


@dataclass(frozen=True)
class Table:
    """A titled table of ``(name, value, unit)`` rows.

    Attributes
    ----------
    title : str
        What the record is (its type and a few words).
    rows : sequence of (str, object, str)
        Name, value (summarised by :func:`summary`) and unit of each row.

    """

    title: str
    rows: Sequence[tuple[str, object, str]]

    def _cells(self) -> list[tuple[str, str, str]]:
        return [(name, summary(value), unit) for name, value, unit in self.rows]

    def text(self) -> str:
        """The table as aligned text.

        Returns
        -------
        str
            The title, then one line per row: name, value, unit.

        """
        cells = self._cells()
        if not cells:
            return self.title
        name_width = max(len(name) for name, _, _ in cells)
        value_width = max(len(value) for _, value, _ in cells)
        lines = [self.title]
        for name, value, unit in cells:
            lines.append(f"  {name:<{name_width}}  {value:>{value_width}}  {unit}".rstrip())
        return "\n".join(lines)

    def html(self) -> str:
        """The table as HTML, for notebooks.

        Returns
        -------
        str
            A ``<table>`` with the title as its caption; every text escaped.

        """
        body = "".join(
            f"<tr><td>{html.escape(name)}</td>"
            f'<td style="text-align:right">{html.escape(value)}</td>'
            f"<td>{html.escape(unit)}</td></tr>"
            for name, value, unit in self._cells()
        )
        return (
            f'<table><caption style="text-align:left"><b>{html.escape(self.title)}</b></caption>'
            f"<tr><th>name</th><th>value</th><th>unit</th></tr>{body}</table>"
        )


class Displayed:
    """A record that shows itself through ``_table``: ``repr`` and ``_repr_html_``.

    A dataclass using it is declared with ``repr=False``, so that its own
    generated ``repr`` (which prints every array whole) does not replace this
    one.
    """

    def _table(self) -> Table:
        raise NotImplementedError

    def __repr__(self) -> str:
        return self._table().text()

    def _repr_html_(self) -> str:
        """The record as an HTML table, for Jupyter.

        Returns
        -------
        str
            :meth:`Table.html` of the record.

        """
        return self._table().html()
