"""Fail the build when a public name has no entry in the API reference.

Every name in the ``__all__`` of a public module must be documented on the
page of the module that defines it (a subpackage re-exports names it
imports; those are documented where they are defined). The check runs when
the build has read every page; a missing name is a warning, which ``-W``
turns into a failed build.
"""

from __future__ import annotations

import importlib
import pkgutil

from sphinx.application import Sphinx
from sphinx.environment import BuildEnvironment
from sphinx.util import logging

logger = logging.getLogger(__name__)


def public_names() -> dict[str, tuple[str, str, object]]:
    """Every public name: ``module.name`` -> (module, name, object)."""
    import emdamper

    modules = ["emdamper"] + [
        m.name
        for m in pkgutil.walk_packages(emdamper.__path__, "emdamper.")
        if not any(part.startswith("_") for part in m.name.split("."))
    ]
    names = {}
    for module in modules:
        imported = importlib.import_module(module)
        for name in getattr(imported, "__all__", ()):
            if not name.startswith("__"):
                names[f"{module}.{name}"] = (module, name, getattr(imported, name))
    return names


def _entries(module: str, name: str, obj: object, documented: set[str]) -> set[str]:
    # Where the name may be documented: in its module; where a function or
    # class is defined; or, for a package's re-export, in a submodule of it.
    places = {f"{module}.{name}"}
    defined = getattr(obj, "__module__", None)
    if isinstance(defined, str) and (callable(obj) or isinstance(obj, type)):
        places.add(f"{defined}.{name}")
    if module.count(".") < 2:  # emdamper or a wing: it re-exports
        places |= {d for d in documented if d.startswith(module + ".") and d.endswith("." + name)}
    return places & documented


def check(app: Sphinx, env: BuildEnvironment) -> None:
    """Warn for every public name the Python domain has no object for."""
    documented = {name for name, *_ in env.get_domain("py").get_objects()}
    missing = sorted(
        full
        for full, (module, name, obj) in public_names().items()
        if not _entries(module, name, obj, documented)
    )
    for full in missing:
        logger.warning("public name %s has no entry in the API reference", full)


def setup(app: Sphinx) -> dict[str, object]:
    """Register the check."""
    app.connect("env-check-consistency", check)
    return {"parallel_read_safe": True}
