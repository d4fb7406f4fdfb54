"""The import paths of release 0.1, kept for one more release with a warning.

Release 0.1 had every module in one flat package; the time domain, the
vehicle and identification now live in wings (``emdamper.simulation``,
``emdamper.vehicle``, ``emdamper.identification``) and the unit parser in
``emdamper.io``. An old path still works: ``from emdamper.ride import
build_ride`` returns the same object as ``from emdamper.vehicle import
build_ride``, with a :class:`DeprecationWarning` that names the new module.
The old modules are made on demand by a finder at the end of
``sys.meta_path``, so nothing is loaded until an old path is used.
"""

from __future__ import annotations

import importlib
import types
import warnings
from collections.abc import Sequence
from importlib.abc import Loader, MetaPathFinder
from importlib.machinery import ModuleSpec
from typing import Any

__all__ = ["FINDER", "MOVED"]

#: Old module -> the modules that now hold its public names, searched in order.
MOVED: dict[str, tuple[str, ...]] = {
    "emdamper.signals": ("emdamper.simulation.signals",),
    "emdamper.plant": ("emdamper.simulation.plant",),
    "emdamper.discretization": ("emdamper.simulation.discretization",),
    "emdamper.nonlinear": ("emdamper.simulation.engine",),
    "emdamper.dyno": ("emdamper.simulation.dyno",),
    "emdamper.forms": ("emdamper.simulation.forms",),
    "emdamper.ride": (
        "emdamper.vehicle.loop",
        "emdamper.vehicle.transmissibility",
        "emdamper.vehicle.quarter_car",
    ),
    "emdamper.ride_metrics": ("emdamper.vehicle.metrics",),
    "emdamper.ride_simulation": ("emdamper.vehicle.simulation",),
    "emdamper.road": ("emdamper.vehicle.road",),
    "emdamper.comfort": ("emdamper.vehicle.comfort",),
    "emdamper.half_car": ("emdamper.vehicle.half_car",),
    "emdamper.time_fit": (
        "emdamper.identification.time_fit",
        "emdamper.identification.spectra",
        "emdamper.identification.synthesis",
    ),
    "emdamper.electrical_fit": (
        "emdamper.identification.electrical_fit",
        "emdamper.identification.synthesis",
    ),
    "emdamper.units": ("emdamper.io.units",),
}


class _MovedModule(types.ModuleType):
    """An old module: each public name is looked up in its new home, with a warning."""

    def __getattr__(self, name: str) -> Any:
        targets = MOVED[self.__name__]
        if name == "__all__":
            return sorted({n for t in targets for n in _public(importlib.import_module(t))})
        for target in targets:
            module = importlib.import_module(target)
            if name in _public(module):
                warnings.warn(
                    f"{self.__name__} is deprecated and goes in the next release: "
                    f"import {name} from {target}",
                    DeprecationWarning,
                    stacklevel=2,
                )
                return getattr(module, name)
        raise AttributeError(
            f"module {self.__name__!r} has no attribute {name!r} "
            f"(its names moved to {', '.join(targets)})"
        )


def _public(module: types.ModuleType) -> Sequence[str]:
    return getattr(module, "__all__", ())


class _Finder(MetaPathFinder, Loader):
    """Finds the old modules (and nothing else) and makes them."""

    def find_spec(
        self,
        fullname: str,
        path: Sequence[str] | None = None,
        target: types.ModuleType | None = None,
    ) -> ModuleSpec | None:
        return ModuleSpec(fullname, self) if fullname in MOVED else None

    def create_module(self, spec: ModuleSpec) -> types.ModuleType:
        return _MovedModule(spec.name)

    def exec_module(self, module: types.ModuleType) -> None:
        module.__doc__ = (
            f"Deprecated: the names of {module.__name__} now live in "
            f"{', '.join(MOVED[module.__name__])}."
        )


#: The one finder; ``emdamper/__init__`` puts it at the end of ``sys.meta_path``.
FINDER = _Finder()
