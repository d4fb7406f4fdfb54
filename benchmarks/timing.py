"""The one timing helper the benchmark scripts share."""

from __future__ import annotations

import math
import time
from collections.abc import Callable


def best_time(function: Callable[[], object], repeat: int = 3) -> float:
    """Best wall time of ``repeat`` calls [s] (the least disturbed one)."""
    best = math.inf
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
        del result
    return best
