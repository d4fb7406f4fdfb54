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


def best_times(functions: dict[str, Callable[[], object]], repeat: int = 3) -> dict[str, float]:
    """Best wall time of each function [s], the calls taken in turns.

    Rounds of one call each: a machine whose speed drifts (another tenant
    on the host, a clock that changes) then moves every timing alike, and
    the ratios between them stay fair.
    """
    best = dict.fromkeys(functions, math.inf)
    for _ in range(repeat):
        for name, function in functions.items():
            start = time.perf_counter()
            result = function()
            best[name] = min(best[name], time.perf_counter() - start)
            del result
    return best
