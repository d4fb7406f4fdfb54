"""Kernels written once as plain Python, run as such on small work, compiled by numba on large.

Importing numba takes most of a second, several times the rest of a command's
start-up, and a single device's features need a few hundred floating-point
operations. So a kernel module defines its loops as ordinary functions and
wraps them in a :class:`Kernels`; :meth:`Kernels.pick` hands out a plain
function for work below its threshold and numba's compilations of the very
same functions above it. The compiled versions are built on first use, with
each kernel's calls to the others resolved to their compiled versions, and
cached on disk by numba. Both routes run the same IEEE operations in the
same order, so they agree to the last bit or so (tests compare them).
"""

from __future__ import annotations

import types
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["Kernels"]


class _Quiet:
    """A plain kernel called with NumPy's floating-point warnings off.

    Compiled with ``error_model="numpy"``, a kernel divides by zero into
    ``inf`` or NaN silently; the plain route must behave the same.
    """

    def __init__(self, function: Callable[..., Any]) -> None:
        self._function = function

    def __call__(self, *args: Any) -> Any:
        with np.errstate(all="ignore"):
            return self._function(*args)


class Kernels:
    """The kernels of one module, as plain Python or compiled by numba.

    Parameters
    ----------
    namespace : dict
        The module's globals (``globals()``), where the plain functions live.
    names : sequence of str
        The kernels' names, every kernel after the kernels it calls.
    small : dict of str to int
        The kernels called from outside the module, each with the largest
        work (its count of inner iterations) that runs as plain Python.

    """

    def __init__(
        self, namespace: dict[str, Any], names: Sequence[str], small: Mapping[str, int]
    ) -> None:
        self._namespace = namespace
        self._names = tuple(names)
        self.small = dict(small)
        self._plain = {n: _Quiet(namespace[n]) for n in self.small}
        self._compiled: dict[str, Callable[..., Any]] | None = None

    def compiled(self, name: str) -> Callable[..., Any]:
        """An entry kernel compiled by numba (numba imported, all compiled, on first use).

        Parameters
        ----------
        name : str
            The kernel.

        Returns
        -------
        callable
            numba's dispatcher.

        """
        if self._compiled is None:
            import numba

            # A copy of the module's globals in which each kernel, in order,
            # is replaced by its compilation: numba resolves a kernel's calls
            # to the others in this namespace, where they are compiled too.
            scope = dict(self._namespace)
            for kernel in self._names:
                function = self._namespace[kernel]
                copy = types.FunctionType(
                    function.__code__,
                    scope,
                    function.__name__,
                    function.__defaults__,
                    function.__closure__,
                )
                copy.__qualname__ = function.__qualname__
                copy.__module__ = function.__module__
                copy.__doc__ = function.__doc__
                scope[kernel] = numba.njit(cache=True, nogil=True, error_model="numpy")(copy)
            self._compiled = {n: scope[n] for n in self.small}
        return self._compiled[name]

    def plain(self, name: str) -> Callable[..., Any]:
        """An entry kernel as plain Python (NumPy's floating-point warnings off).

        Parameters
        ----------
        name : str
            The kernel.

        Returns
        -------
        callable
            The function.

        """
        return self._plain[name]

    def pick(self, name: str, work: int) -> Callable[..., Any]:
        """The plain kernel for ``work <= small[name]``, the compiled one beyond.

        Parameters
        ----------
        name : str
            The kernel.
        work : int
            The number of inner iterations the call will run (devices, or
            devices times frequencies).

        Returns
        -------
        callable
            The kernel.

        """
        return self.plain(name) if work <= self.small[name] else self.compiled(name)
