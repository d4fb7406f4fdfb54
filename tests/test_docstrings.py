"""Every public function and method documents its parameters (with units) and its result.

The API reference is generated from these docstrings (numpydoc), so they
are checked like code: each parameter of the signature has an entry in
``Parameters``; a numerical parameter's entry gives its unit in brackets
(``[N s/m]``, ``[-]`` when it has none); a function that returns something
has ``Returns`` (or ``Yields``).
"""

import importlib
import inspect
import pkgutil

import pytest
from numpydoc.docscrape import FunctionDoc

import emdamper

#: Parameter types that carry a physical value, whose entry must give its unit.
NUMERIC = ("float", "ArrayLike", "NDArray", "ndarray", "Value")


def _modules():
    for info in pkgutil.walk_packages(emdamper.__path__, "emdamper."):
        if not info.name.endswith(("__main__", "_kernels")):
            yield importlib.import_module(info.name)


def _public():
    """(qualified name, callable) of every public function and public method."""
    seen = set()
    for module in _modules():
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if getattr(obj, "__module__", None) != module.__name__ or id(obj) in seen:
                continue
            seen.add(id(obj))
            if inspect.isfunction(obj):
                yield f"{module.__name__}.{name}", obj
            elif inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    if attr.startswith("_") or not inspect.isfunction(member):
                        continue
                    yield f"{module.__name__}.{name}.{attr}", member


PUBLIC = sorted(_public(), key=lambda item: item[0])


def _parameters(function):
    signature = inspect.signature(function)
    return [
        p
        for p in signature.parameters.values()
        if p.name not in ("self", "cls") and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
    ]


def _problems(function):
    doc = FunctionDoc(function)
    documented = {}
    for entry in doc["Parameters"]:
        for name in entry.name.split(","):
            documented[name.strip()] = (entry.type, " ".join(entry.desc))
    problems = []
    for p in _parameters(function):
        if p.name not in documented:
            problems.append(f"parameter {p.name} is not documented")
            continue
        annotation = str(p.annotation)
        kind, text = documented[p.name]
        numeric = any(t in annotation for t in NUMERIC) and "Callable" not in annotation
        if numeric and "[" not in text + kind:
            problems.append(f"parameter {p.name} gives no unit")
    returns = function.__annotations__.get("return")  # a string: the modules defer annotations
    if returns not in (None, "None") and not (doc["Returns"] or doc["Yields"]):
        problems.append("no Returns section")
    return problems


@pytest.mark.parametrize(("name", "function"), PUBLIC, ids=[name for name, _ in PUBLIC])
def test_a_public_function_documents_its_parameters_and_result(name, function):
    assert _problems(function) == []


def _classes():
    seen = set()
    for module in _modules():
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if inspect.isclass(obj) and obj.__module__ == module.__name__ and id(obj) not in seen:
                seen.add(id(obj))
                yield f"{module.__name__}.{name}", obj


CLASSES = sorted(_classes(), key=lambda item: item[0])


def _fields(cls):
    """What a user sets or reads: a dataclass's fields, else ``__init__``'s parameters."""
    import dataclasses

    if dataclasses.is_dataclass(cls):
        return [f.name for f in dataclasses.fields(cls)]
    if issubclass(cls, BaseException) or "__init__" not in vars(cls):
        return []
    return [p.name for p in _parameters(cls.__init__)]


@pytest.mark.parametrize(("name", "cls"), CLASSES, ids=[name for name, _ in CLASSES])
def test_a_public_class_documents_its_fields(name, cls):
    from numpydoc.docscrape import ClassDoc

    doc = ClassDoc(cls, config={"show_class_members": False})
    assert doc["Summary"], "no summary"
    documented = {
        part.strip()
        for section in ("Parameters", "Attributes")
        for entry in doc[section]
        for part in entry.name.split(",")
    }
    assert [f for f in _fields(cls) if f not in documented] == []


def test_public_records_type_their_fields():
    # Every field of a public record has a real type, so that a user (and
    # the API reference) can tell a float from an array: no Any.
    import dataclasses

    loose = [
        f"{name}.{f.name}"
        for name, cls in CLASSES
        if dataclasses.is_dataclass(cls)
        for f in dataclasses.fields(cls)
        if "Any" in str(f.type)
    ]
    assert loose == []
