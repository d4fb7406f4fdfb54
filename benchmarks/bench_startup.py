"""Start-up times of the command line, measured in one run against the floor.

    python benchmarks/bench_startup.py            # 7 runs of each command
    python benchmarks/bench_startup.py --quick    # 3 runs, a smoke run

Each command runs in a fresh interpreter, as a user's shell runs it; the
time is the best of the runs (the least disturbed). The floor is a bare
``python -c "import numpy"``: no command can start faster than the array
library it computes with. The target (issue 11) is well under half a second
for ``emdamper --help`` and ``emdamper features rot``; nothing here is a
pass/fail test.
"""

from __future__ import annotations

import argparse
import platform
import subprocess
import sys

from timing import best_time

COMMANDS = [
    ("emdamper --help", ["--help"]),
    ("emdamper --version", ["--version"]),
    ("emdamper features rot", ["features", "rot"]),
    ("emdamper show eha", ["show", "eha"]),
    ("emdamper ride --help", ["ride", "--help"]),
    ("emdamper response rot --quantity H_v", ["response", "rot", "--quantity", "H_v"]),
]


def _run(argv: list[str]) -> None:
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def main() -> None:
    """Print the start-up time of each command and its ratio to the floor."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="3 runs instead of 7")
    repeat = 3 if parser.parse_args().quick else 7
    python = sys.executable
    print(f"python {platform.python_version()} on {platform.machine()}, best of {repeat} runs")
    # The first run of a kernel compiles it; numba's cache is then warm,
    # as it is for a user after the first call.
    for _, args in COMMANDS:
        _run([python, "-m", "emdamper", *args])
    floor = best_time(lambda: _run([python, "-c", "import numpy"]), repeat)
    bare = best_time(lambda: _run([python, "-c", "pass"]), repeat)
    print(f"  {'command':<40} {'time [s]':>9} {'x floor':>8}")
    print(f"  {'python -c pass':<40} {bare:>9.3f} {bare / floor:>8.2f}")
    floor_name = 'python -c "import numpy" (the floor)'
    print(f"  {floor_name:<40} {floor:>9.3f} {1.0:>8.2f}")
    for name, args in COMMANDS:
        seconds = best_time(lambda args=args: _run([python, "-m", "emdamper", *args]), repeat)
        print(f"  {name:<40} {seconds:>9.3f} {seconds / floor:>8.2f}")
    print("target: emdamper --help and emdamper features rot well under 0.5 s")


if __name__ == "__main__":
    main()
