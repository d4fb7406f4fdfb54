"""How emdamper uses threads: a numba pool that sleeps when idle, one BLAS thread on thin work.

A laptop is rarely idle. Two defaults of the libraries underneath cost far
more than they gain there:

* numba's OpenMP threads busy-wait between parallel regions, so while
  another process holds a core every parallel call waits a scheduler
  timeslice for its spinning workers. :func:`prepare_numba` asks the OpenMP
  runtime to sleep instead (``OMP_WAIT_POLICY=PASSIVE``), unless the user
  chose a policy, before numba starts its pool.
* OpenBLAS splits even a thin product (a million rows by ten columns)
  across its threads, which then spin too. :func:`one_blas_thread` limits
  BLAS to one thread around the products that gain nothing from more.

Both leave a user's explicit settings alone (``OMP_WAIT_POLICY``,
``NUMBA_NUM_THREADS``, ``numba.set_num_threads``, threadpoolctl's limits
outside our calls).
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator
from typing import Any

__all__ = ["one_blas_thread", "prepare_numba"]

_controller: Any = None
_saw_scipy = False
_prepared = False


def prepare_numba() -> None:
    """Make numba's OpenMP workers sleep, not spin, when they wait (before its pool starts)."""
    global _prepared
    if _prepared:
        return
    # The OpenMP runtime reads the policy once, when numba first launches a
    # parallel region; a policy the user set is theirs.
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    os.environ.setdefault("KMP_BLOCKTIME", "0")  # Intel's runtime, if numba uses it
    _prepared = True


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """Run the enclosed products (NumPy's and SciPy's) on one BLAS thread, then restore the limits.

    Also a decorator (``@one_blas_thread()``). The limit costs about 20 us:
    meant around whole runs and fits, not inside their loops.

    Yields
    ------
    None

    """
    global _controller, _saw_scipy
    scipy = "scipy.linalg" in sys.modules  # SciPy ships a BLAS of its own
    if _controller is None or (scipy and not _saw_scipy):
        from threadpoolctl import ThreadpoolController

        # Finding the loaded BLAS libraries costs milliseconds: once, and
        # again only when SciPy has brought its own since.
        _controller, _saw_scipy = ThreadpoolController(), scipy
    with _controller.limit(limits=1, user_api="blas"):
        yield
