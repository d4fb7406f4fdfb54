"""Shared test settings: hypothesis profiles and tolerance classes."""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

# CI runs derandomised so that a red build is reproducible; locally the
# default profile explores new examples on each run.
settings.register_profile(
    "ci",
    derandomize=True,
    max_examples=200,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", max_examples=100, deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")
