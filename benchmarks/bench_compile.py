"""numba's compilation: each compiled path's first call, cold (empty cache) and warm (cached).

    python benchmarks/bench_compile.py

Each workload runs in a fresh interpreter twice with the same, initially
empty, numba cache directory (``NUMBA_CACHE_DIR``): the first run compiles
and writes the cache, the second loads it, as every later session does. The
time is that of the first call only (imports excluded), against the same
call warm in the same process.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import textwrap

SETUP = """
import numpy as np
from emdamper import EHA, ROT, Parameters, features, response
from emdamper.simulation import Limits, simulate
from emdamper.vehicle import Law, build_ride, quarter_car, ride_metrics
rng = np.random.default_rng(0)
def family(n):
    return Parameters(m_eq=10 ** rng.uniform(0.5, 2, n), c_eq=10 ** rng.uniform(2, 3, n),
                      c_1=np.inf, c_m=50.0, k_m=10 ** rng.uniform(4.5, 6, n))
car, law = quarter_car("matlab"), Law("viscous", 1500.0)
t = np.arange(2000) * 1e-4
v = np.sin(2 * np.pi * 5 * t)
"""

WORKLOADS = {
    "features of 1e4 devices (core kernels)": "features(family(10_000))",
    "one response at 1e5 frequencies": (
        "response(EHA.parameters, 'H_v', np.logspace(-1, 3, 100_000))"
    ),
    "simulate one device, force only": (
        "simulate(ROT.parameters, t, v, outputs=['F'], energy=False)"
    ),
    "simulate one device, every signal": "simulate(ROT.parameters, t, v)",
    "simulate 1000 devices (parallel)": (
        "simulate(family(1000), t, v, outputs=['F'], energy=False)"
    ),
    "simulate with limits (nonlinear engine)": (
        "simulate(ROT.parameters, t, v, c_a=2000.0, limits=Limits(force=300.0))"
    ),
    "ride_metrics of one design": "ride_metrics(build_ride(car, ROT.parameters, law), 'C', 20.0)",
    "ride_metrics of 1000 designs (parallel)": (
        "ride_metrics(build_ride(car, family(1000), law), 'C', 20.0)"
    ),
    "ride_metrics of 1000 designs on a wavy road (modal route)": (
        "ride_metrics(build_ride(car, family(1000), law), 'C', 20.0, w=2.5)"
    ),
}

PROBE = """
import json, time
{setup}
start = time.perf_counter()
{call}
first = time.perf_counter() - start
start = time.perf_counter()
{call}
again = time.perf_counter() - start
print(json.dumps([first, again]))
"""


def first_call(call: str, cache: str) -> tuple[float, float]:
    """The first and the second call's time [s] in a fresh interpreter."""
    code = PROBE.format(setup=textwrap.dedent(SETUP), call=call)
    env = {**os.environ, "NUMBA_CACHE_DIR": cache}
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    first, again = json.loads(out.stdout.strip().splitlines()[-1])
    return first, again


def main() -> None:
    print(f"{'workload':<44} {'cold':>9} {'warm':>9} {'then':>9}")
    cold_total = warm_total = 0.0
    for name, call in WORKLOADS.items():
        with tempfile.TemporaryDirectory() as cache:
            cold, _ = first_call(call, cache)
            warm, then = first_call(call, cache)
        cold_total, warm_total = cold_total + cold, warm_total + warm
        print(f"{name:<44} {cold:8.2f}s {warm:8.2f}s {1e3 * then:7.1f}ms")
    print(
        f"\nin all: {cold_total:.1f} s to compile (once, after installation), "
        f"{warm_total:.1f} s to load from the cache"
    )


if __name__ == "__main__":
    main()
