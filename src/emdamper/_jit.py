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

import os
import types
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from emdamper._threads import prepare_numba

#: An environment variable: set to ``1``, every :meth:`Kernels.pick` gives
#: the plain Python kernel whatever the work. For mutation testing, whose
#: rewritten functions numba cannot compile (and for debugging a kernel).
PLAIN_KERNELS = "EMDAMPER_PLAIN_KERNELS"

__all__ = ["Kernels", "Parallel", "parallel"]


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
        """A kernel compiled by numba (numba imported, all compiled, on first use).

        Parameters
        ----------
        name : str
            The kernel: an entry, or a helper for other compiled code to
            call (a benchmark's floor, say).

        Returns
        -------
        callable
            numba's dispatcher.

        """
        if self._compiled is None:
            prepare_numba()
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
            self._compiled = {n: scope[n] for n in self._names}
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

        Always the plain one when :data:`PLAIN_KERNELS` is set to ``1``.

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
        plain = work <= self.small[name] or os.environ.get(PLAIN_KERNELS) == "1"
        return self.plain(name) if plain else self.compiled(name)


def _renamed(function: Callable[..., Any], suffix: str) -> Callable[..., Any]:
    """A copy of ``function`` under another qualified name (so numba caches it apart)."""
    copy = types.FunctionType(
        function.__code__,
        function.__globals__,
        function.__name__ + suffix,
        function.__defaults__,
        function.__closure__,
    )
    copy.__qualname__ = function.__qualname__ + suffix
    copy.__module__ = function.__module__
    copy.__doc__ = function.__doc__
    return copy


class Parallel:
    """A ``prange`` kernel compiled twice: across numba's threads for big calls, serial for small.

    Launching numba's thread pool costs tens of microseconds on an idle
    machine and a scheduler timeslice (milliseconds) on a busy one, and a
    split of little work gains nothing. So a call below ``minimum`` work, or
    with fewer rows than two, or with numba set to one thread, runs the
    serial compilation of the same source (``prange`` is then ``range``).
    A parallel call hands the rows out ``chunk`` at a time as threads come
    free, so a thread that shares its core with another process does not
    hold the others up.

    Parameters
    ----------
    function : callable
        The kernel, plain Python with ``numba.prange`` over its rows.
    rows : callable
        From the call's arguments, the number of ``prange`` iterations.
    work : callable
        From the call's arguments, the number of inner iterations in all.
    minimum : int
        The least work that runs in parallel.
    chunk : int
        The ``prange`` iterations a thread takes at a time.
    fastmath : set of str, optional
        numba's ``fastmath`` flags for both compilations (none by default).

    """

    def __init__(
        self,
        function: Callable[..., Any],
        *,
        rows: Callable[[tuple[Any, ...]], int],
        work: Callable[[tuple[Any, ...]], int],
        minimum: int,
        chunk: int = 1,
        fastmath: set[str] | None = None,
    ) -> None:
        self.__wrapped__ = function
        self.__doc__ = function.__doc__
        self._rows, self._work = rows, work
        self.minimum, self.chunk = minimum, chunk
        self._options: dict[str, Any] = {"cache": True, "nogil": True, "error_model": "numpy"}
        if fastmath:
            self._options["fastmath"] = set(fastmath)
        self._serial: Any = None
        self._parallel: Any = None

    def is_parallel(self, *args: Any) -> bool:
        """Whether a call with these arguments runs across threads.

        Parameters
        ----------
        *args
            The kernel's arguments.

        Returns
        -------
        bool
            True when numba has more than one thread, the call more than one
            row and at least :attr:`minimum` work.

        """
        prepare_numba()
        import numba

        # Cheapest first: numba's thread count costs microseconds to ask.
        return (
            self._rows(args) > 1
            and self._work(args) >= self.minimum
            and numba.get_num_threads() > 1
        )

    def __call__(self, *args: Any) -> Any:
        import numba

        if not self.is_parallel(*args):
            if self._serial is None:
                self._serial = numba.njit(**self._options)(_renamed(self.__wrapped__, "_serial"))
            return self._serial(*args)
        if self._parallel is None:
            self._parallel = numba.njit(**self._options, parallel=True)(self.__wrapped__)
        with numba.parallel_chunksize(self.chunk):
            return self._parallel(*args)


def parallel(
    *,
    rows: Callable[[tuple[Any, ...]], int],
    work: Callable[[tuple[Any, ...]], int],
    minimum: int,
    chunk: int = 1,
    fastmath: set[str] | None = None,
) -> Callable[[Callable[..., Any]], Parallel]:
    """Decorate a ``prange`` kernel as a :class:`Parallel` (the arguments are its).

    Parameters
    ----------
    rows, work : callable
        From the call's arguments, its ``prange`` iterations and its inner
        iterations in all.
    minimum : int
        The least work that runs in parallel.
    chunk : int
        The ``prange`` iterations a thread takes at a time.
    fastmath : set of str, optional
        numba's ``fastmath`` flags for both compilations.

    Returns
    -------
    callable
        The decorator.

    """

    def decorate(function: Callable[..., Any]) -> Parallel:
        return Parallel(
            function, rows=rows, work=work, minimum=minimum, chunk=chunk, fastmath=fastmath
        )

    return decorate
