"""The import structure reads as the data flows: science at the bottom, plumbing above, no science writing files.

The science packages compute and return; :mod:`humanjoint.workflow` (paths,
atomic writes, provenance, status tables, stage functions), the command line
and the benchmarks sit above them. Every third-party module the package
imports is declared in ``pyproject.toml``.
"""

from __future__ import annotations

import ast
import functools
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "humanjoint"
#: Above the science: they may import it, it never imports them.
PLUMBING = ("humanjoint.workflow", "humanjoint.benchmark", "humanjoint.cli", "humanjoint.compare")
#: The model at the bottom: it imports nothing of the package but these.
NMM_MAY_IMPORT = ("humanjoint.nmm", "humanjoint.terms", "humanjoint.signals", "humanjoint.status", "humanjoint.errors",
                  "humanjoint.registry", "humanjoint.lazy")
#: Calls that write files.
WRITERS = {"to_csv", "to_parquet", "savefig", "write_text", "write_bytes", "write_table", "dump"}
#: Import name -> distribution name where they differ.
DISTRIBUTIONS = {"yaml": "pyyaml", "skimage": "scikit-image", "sklearn": "scikit-learn", "mat_io": "mat-io",
                 "matio": "mat-io"}


def modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


@functools.cache
def parsed(path: Path) -> ast.Module:
    """A module's syntax tree, parsed once for all the checks below (each module is read by three)."""
    return ast.parse(path.read_text())


def imports(name: str, path: Path) -> set[str]:
    """Absolute names of every module ``path`` imports (anywhere in it)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(parsed(path)):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            found.add(target)
            found |= {f"{target}.{alias.name}" for alias in node.names}
    return found


def is_plumbing(name: str) -> bool:
    return any(name == p or name.startswith(p + ".") for p in PLUMBING)


SCIENCE = {name: path for name, path in modules().items() if not is_plumbing(name) and name != "humanjoint"}


@pytest.mark.parametrize("name", sorted(SCIENCE))
def test_science_never_imports_the_plumbing(name):
    above = sorted(i for i in imports(name, SCIENCE[name]) if is_plumbing(i))
    assert not above, f"{name} imports {above}"


@pytest.mark.parametrize("name", sorted(n for n in SCIENCE if n.startswith("humanjoint.nmm")))
def test_the_model_is_at_the_bottom(name):
    inside = {i for i in imports(name, SCIENCE[name]) if i.startswith("humanjoint.")}
    upward = sorted(i for i in inside if not i.startswith(NMM_MAY_IMPORT))
    assert not upward, f"{name} imports {upward}"


def test_the_term_algebra_is_at_the_bottom_too():
    """humanjoint.terms, which the NMM's law builds on, imports nothing of the package."""
    inside = {i for i in imports("humanjoint.terms", SCIENCE["humanjoint.terms"]) if i.startswith("humanjoint.")}
    assert not inside, f"humanjoint.terms imports {sorted(inside)}"


@pytest.mark.parametrize("name", sorted(SCIENCE))
def test_science_writes_no_file(name):
    tree = parsed(SCIENCE[name])
    calls = {node.func.attr for node in ast.walk(tree)
             if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)}
    opened_for_writing = [node for node in ast.walk(tree) if isinstance(node, ast.Call)
                          and isinstance(node.func, ast.Name) and node.func.id == "open"
                          and any(isinstance(a, ast.Constant) and isinstance(a.value, str) and set(a.value) & set("wax")
                                  for a in node.args[1:2])]
    assert not (calls & WRITERS) and not opened_for_writing, f"{name} writes files: {sorted(calls & WRITERS)}"


def test_every_third_party_import_is_declared():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    declared = {dep.split(";")[0].split("[")[0].split("<")[0].split(">")[0].split("=")[0].split("~")[0].strip().lower()
                for dep in project["dependencies"]}
    third_party = set()
    for name, path in modules().items():
        for module in imports(name, path):
            top = module.split(".")[0]
            if top and top != "humanjoint" and top not in sys.stdlib_module_names:
                third_party.add(top)
    missing = sorted(m for m in third_party if DISTRIBUTIONS.get(m, m).lower() not in declared)
    assert not missing, f"imported but not declared in pyproject.toml: {missing}"
