"""The shape of the package: what the documentation's Design page promises, checked.

The import contracts (layers, the core without wings, private kernels,
acyclic siblings) are checked by ``lint-imports`` in CI; these tests check
what import-linter cannot see.
"""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

SOURCE = Path(__file__).parent.parent / "src" / "emdamper"
MODULES = sorted(SOURCE.rglob("*.py"))

#: What a function may import on first use: heavy or optional libraries
#: (scipy's signal, stats and optimize take most of a second together), and
#: the compiled kernels (numba's start-up), threadpoolctl (tens of
#: milliseconds, for runs that last far longer). Anything else belongs at the
#: top of its module, where an import that delays nothing says so plainly.
LAZY = (
    "matplotlib",
    "pint",
    "sympy",
    "control",
    "slycot",
    "numba",
    "scipy",
    "threadpoolctl",
    "xarray",
    "dask",
    "distributed",
    "zarr",
)


def _name(path):
    parts = path.relative_to(SOURCE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path):
    """(module imported, names, line, inside a function) of every import in ``path``."""
    tree = ast.parse(path.read_text())
    inner = {
        id(node)
        for fn in ast.walk(tree)
        if isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef)
        for node in ast.walk(fn)
    }
    package = _name(path).split(".")
    if path.name != "__init__.py":
        package = package[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            module = ".".join([*base, *([node.module] if node.module else [])])
            yield module, [a.name for a in node.names], node.lineno, id(node) in inner
        elif isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, [], node.lineno, id(node) in inner


def _lazy_allowed(module):
    return module.split(".")[0] in LAZY or module.split(".")[-1] == "_kernels"


def test_imports_inside_functions_only_delay_what_is_heavy():
    bad = [
        f"{_name(p)}:{line} imports {module} inside a function"
        for p in MODULES
        for module, _, line, inside in _imports(p)
        if inside and not _lazy_allowed(module)
    ]
    assert bad == []


def _wing(module):
    parts = module.split(".")
    return ".".join(parts[:2]) if len(parts) > 2 else parts[0]


def test_no_private_name_is_imported_from_another_wing():
    bad = [
        f"{_name(p)}:{line} imports {name} from {module}"
        for p in MODULES
        for module, names, line, _ in _imports(p)
        if module.startswith("emdamper")
        for name in names
        if name.startswith("_") and not name.startswith("__") and _wing(module) != _wing(_name(p))
    ]
    assert bad == []


def test_no_import_runs_back_up_to_a_package_s_face():
    # A module inside a package never imports that package (or an ancestor)
    # itself: the face imports its modules, not the other way round.
    bad = []
    for p in MODULES:
        name = _name(p)
        ancestors = {".".join(name.split(".")[:k]) for k in range(1, name.count(".") + 1)}
        if p.name == "__init__.py":
            ancestors.discard(name)
        for module, _, line, _ in _imports(p):
            if module in ancestors and not module.endswith("__main__"):
                bad.append(f"{name}:{line} imports {module}")
    assert bad == []


def _code_lines(fn):
    # A function's length without its docstring: numpydoc sections are long
    # by design and are not what makes a function hard to read.
    body = fn.body
    documented = isinstance(body[0], ast.Expr) and isinstance(
        getattr(body[0], "value", None), ast.Constant
    )
    first = body[1] if documented and len(body) > 1 else body[0]
    return fn.end_lineno - first.lineno + 1


def test_no_module_over_600_lines_and_no_function_over_80():
    long_modules = [
        f"{_name(p)}: {n} lines" for p in MODULES if (n := len(p.read_text().splitlines())) > 600
    ]
    long_functions = [
        f"{_name(p)}.{fn.name}: {_code_lines(fn)} lines of code"
        for p in MODULES
        for fn in ast.walk(ast.parse(p.read_text()))
        if isinstance(fn, ast.FunctionDef) and _code_lines(fn) > 80
    ]
    assert long_modules == []
    assert long_functions == []


def _documented_layout():
    design = (SOURCE.parent.parent / "docs" / "development" / "design.md").read_text()
    block = design.split("<!-- layout -->", 1)[1].split("```", 2)[1]
    paths, stack = set(), []
    for line in block.strip("\n").splitlines()[1:]:  # below "emdamper/"
        depth = (len(line) - len(line.lstrip(" "))) // 2 - 1
        entry = line.split()[0]
        stack[depth:] = [entry.rstrip("/")]
        if entry.endswith(".py"):
            paths.add("/".join(stack))
    return paths


def test_the_documented_layout_is_the_tree():
    tree = {str(p.relative_to(SOURCE)) for p in MODULES if p.name != "__init__.py"}
    assert _documented_layout() == tree


WINGS = (
    "cli",
    "control",
    "identification",
    "interop",
    "io",
    "plotting",
    "report",
    "simulation",
    "vehicle",
)


@pytest.mark.parametrize("wing", WINGS)
def test_a_wing_is_an_attribute_of_the_package_loaded_on_first_use(wing):
    code = (
        "import sys, emdamper\n"
        f"assert 'emdamper.{wing}' not in sys.modules\n"
        f"module = emdamper.{wing}\n"
        f"assert module is sys.modules['emdamper.{wing}']\n"
        f"assert module.__name__ == 'emdamper.{wing}'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_importing_every_wing_loads_no_heavy_library():
    # The kernels (numba), scipy, matplotlib, pint, sympy and python-control
    # load when a computation needs them, not when any other module is
    # imported: the command line's start-up is numpy's and ours.
    code = (
        "import sys, importlib, pkgutil, emdamper\n"
        "for m in pkgutil.walk_packages(emdamper.__path__, 'emdamper.'):\n"
        "    if not m.name.endswith(('__main__', '_kernels')):\n"
        "        importlib.import_module(m.name)\n"
        "heavy = ('numba', 'scipy', 'matplotlib', 'pint', 'sympy', 'control')\n"
        "print(','.join(h for h in heavy if h in sys.modules))\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == ""
