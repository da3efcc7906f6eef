"""numpydoc-style docstrings on the public API (the way python-control's docstrings_test.py checks its own): every
public callable has a summary, a ``Parameters`` section naming every parameter of its signature, and a
``Returns`` (or ``Yields``) section unless it returns nothing.  Units go into the parameter descriptions (SI, in
square brackets)."""

import importlib
import inspect

import pytest
from numpydoc.docscrape import ClassDoc, FunctionDoc

# The public API: the __all__ of these modules.
PUBLIC = [
    "workbench",
    "workbench.io",
    "workbench.paper",
    "workbench.datasets",
    "workbench.ranges",
    "workbench.physics",
    "workbench.squeal",
    "workbench.case",
    "workbench.campaign",
    "workbench.wheelfe",
    "workbench.wheel_model",
    "workbench.notebook_report",
]
# Modules whose docstrings are still being brought to the standard (issue "One house"); must end empty.  A module
# listed here that passes makes the test fail (strict xfail), so the list only shrinks.
PENDING: set[str] = set()


def _documented_names(doc) -> set[str]:
    names = set()
    for p in doc["Parameters"] + doc["Other Parameters"]:
        for n in p.name.replace("*", "").split(","):
            names.add(n.strip())
    return names


def _problems_of_function(qualname: str, fun) -> list[str]:
    try:
        sig = inspect.signature(fun)
    except (TypeError, ValueError):
        return []
    text = inspect.getdoc(fun) or ""
    if not text.strip():
        return [f"{qualname}: no docstring"]
    doc = FunctionDoc(fun)
    out = []
    if not doc["Summary"]:
        out.append(f"{qualname}: no summary line")
    params = [p for p in sig.parameters.values() if p.name not in ("self", "cls")]
    wanted = {p.name for p in params if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)}
    missing = wanted - _documented_names(doc)
    if missing:
        out.append(f"{qualname}: parameters not documented: {sorted(missing)}")
    returns_nothing = sig.return_annotation in (None, "None")
    if not returns_nothing and not (doc["Returns"] or doc["Yields"]):
        out.append(f"{qualname}: no Returns section")
    return out


def _checked_elsewhere(module_name: str, obj) -> bool:
    """A name re-exported from a more specific public module is checked there (``workbench.load_events`` under
    ``workbench.io``, ``workbench.paper_case`` under ``workbench.case``), so each object has one verdict."""
    home = getattr(obj, "__module__", "") or ""
    return any(
        other != module_name and other.startswith(module_name + ".") and (home == other or home.startswith(other + "."))
        for other in PUBLIC
    )


def problems(module_name: str) -> list[str]:
    module = importlib.import_module(module_name)
    out = []
    for name in getattr(module, "__all__", []):
        obj = getattr(module, name)
        if inspect.ismodule(obj) or not callable(obj) or _checked_elsewhere(module_name, obj):
            continue
        qual = f"{module_name}.{name}"
        if inspect.isclass(obj):
            if issubclass(obj, BaseException):
                continue
            if not (inspect.getdoc(obj) or "").strip():
                out.append(f"{qual}: no docstring")
                continue
            ClassDoc(obj)  # parses
            for meth_name, meth in vars(obj).items():
                if meth_name.startswith("_") or not inspect.isfunction(meth):
                    continue
                out += _problems_of_function(f"{qual}.{meth_name}", meth)
        else:
            out += _problems_of_function(qual, obj)
    return out


@pytest.mark.parametrize(
    "module_name",
    [pytest.param(m, marks=pytest.mark.xfail(strict=True, reason="pending")) if m in PENDING else m for m in PUBLIC],
)
def test_public_docstrings(module_name):
    found = problems(module_name)
    assert not found, "\n".join(found)
