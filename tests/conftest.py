"""Shared test settings: hypothesis profiles and tolerance classes."""

from __future__ import annotations

import os
import sys
from pathlib import Path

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


def pytest_configure(config):
    """Under a mutant, import the project afresh (mutation testing, docs: Development).

    mutmut forks each mutant's test run from a process that has already
    imported emdamper and the tests, so code that runs at import time (the
    comfort weightings, say) or fills a cache would keep its unmutated
    result and its mutants would survive unseen. Forgetting every module of
    this checkout before the tests are collected makes them live.
    """
    if "__mutmut_" not in os.environ.get("MUTANT_UNDER_TEST", ""):
        return
    root = Path(__file__).resolve().parent.parent
    for name, module in list(sys.modules.items()):
        file = getattr(module, "__file__", None)
        if name != "conftest" and file and Path(file).resolve().is_relative_to(root):
            del sys.modules[name]


def pytest_runtest_setup(item):
    """While mutmut maps tests to functions, empty emdamper's caches before each test.

    A cached function runs only for the first test that calls it; without
    this, mutmut would credit that test alone and test its mutants against it.
    """
    if os.environ.get("MUTANT_UNDER_TEST") != "stats":
        return
    for name, module in list(sys.modules.items()):
        if name == "emdamper" or name.startswith("emdamper."):
            for value in list(vars(module).values()):
                clear = getattr(value, "cache_clear", None)
                if callable(clear):
                    clear()
