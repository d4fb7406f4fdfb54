"""Hypothesis strategies for the model's parameters (the only place they live)."""

from __future__ import annotations

import math

from hypothesis import strategies as st

from emdamper import Parameters


def log_uniform(low: float, high: float) -> st.SearchStrategy[float]:
    """Floats whose logarithm is uniform on [log10 low, log10 high]."""
    return st.floats(math.log10(low), math.log10(high)).map(lambda e: 10.0**e)


def parameters(
    rigid: bool | None = None, zero_damping: bool = True
) -> st.SearchStrategy[Parameters]:
    """Devices spanning many decades; ``rigid`` forces (True) or forbids (False) c_1 = inf."""
    if rigid is True:
        c_1 = st.just(math.inf)
    elif rigid is False:
        c_1 = log_uniform(1e1, 1e7)
    else:
        c_1 = st.one_of(log_uniform(1e1, 1e7), st.just(math.inf))
    damping = log_uniform(1e-1, 1e5)
    if zero_damping:
        damping = st.one_of(st.just(0.0), damping)
    return st.builds(
        Parameters,
        m_eq=log_uniform(1e-2, 1e4),
        c_eq=damping,
        c_1=c_1,
        c_m=damping,
        k_m=log_uniform(1e2, 1e9),
    )
