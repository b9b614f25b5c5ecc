"""Which package code a rule's results depend on, as a hash that changes when that code does.

Snakemake re-runs a job when its rule's script changes (the ``code`` trigger),
but the script is a few lines that call this package; a change to the package
would go unnoticed. Each rule therefore carries a param
``code=package_code("<script>.py")`` (``workflow/rules/common.smk``): the hash
of every ``humanjoint`` module the script imports, directly or through other
modules (imports anywhere in a module count, also inside functions, and so do
the ``"humanjoint.module:attribute"`` entries of a registry, which are
imported when first used). When that
hash changes, Snakemake's ``params`` trigger re-runs the rule's jobs and what
follows them; jobs whose code did not change are left alone.

Only code counts: each module's syntax tree is hashed without docstrings,
comments or layout, so that editing documentation re-runs nothing. A new
Python version may print syntax trees differently and so re-run everything
once.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import re
from pathlib import Path

PACKAGE = "humanjoint"
#: A lazily loaded registry entry (humanjoint/registry.py): "humanjoint.module:attribute".
_LAZY_TARGET = re.compile(rf"^{PACKAGE}(\.\w+)+:[\w.]+$")
#: The package's folder (the editable install's checkout).
ROOT = Path(__file__).resolve().parent.parent


def _module_file(name: str, root: Path) -> Path | None:
    parts = name.split(".")
    if parts[0] != PACKAGE:
        return None
    base = root.joinpath(*parts[1:])
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


@functools.cache
def _parse(path: Path, mtime_ns: int) -> ast.Module:
    return ast.parse(path.read_text(), filename=str(path))


def _tree(path: Path) -> ast.Module:
    return _parse(path, path.stat().st_mtime_ns)


def _imports(tree: ast.Module, module: str, is_package: bool, root: Path) -> set[str]:
    """Names of the package's modules ``tree`` imports (``module`` is its dotted name)."""
    package = module if is_package else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names if alias.name.split(".")[0] == PACKAGE}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != PACKAGE:
                continue
            found.add(target)
            # `from . import status` imports a module; `from .io import read_trial` a name,
            # which a package that loads its names lazily (a `_LAZY` table) maps to a module
            lazy = _lazy_names(target, root)
            for alias in node.names:
                if _module_file(f"{target}.{alias.name}", root):
                    found.add(f"{target}.{alias.name}")
                elif alias.name in lazy:
                    found.add(lazy[alias.name])
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and _LAZY_TARGET.match(node.value):
            # a registry entry "humanjoint.module:attribute", imported when the entry is first used
            found.add(node.value.partition(":")[0])
    # importing a.b.c runs a/__init__ and a/b/__init__ first
    for name in list(found):
        parts = name.split(".")
        found |= {".".join(parts[:i]) for i in range(1, len(parts))}
    return {name for name in found if _module_file(name, root)}


def _lazy_names(package: str, root: Path) -> dict[str, str]:
    """Name -> module of a package's ``_LAZY = {name: module}`` table (absolute or relative names)."""
    path = _module_file(package, root)
    if path is None or path.name != "__init__.py":
        return {}
    for node in _tree(path).body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "_LAZY" for t in node.targets):
            try:
                table = ast.literal_eval(node.value)
            except ValueError:
                return {}
            return {name: package + module if module.startswith(".") else module for name, module in table.items()}
    return {}


@functools.cache
def _module_imports(name: str, path: Path, mtime_ns: int, root: Path) -> frozenset[str]:
    return frozenset(_imports(_tree(path), name, path.name == "__init__.py", root))


def code_closure(*entries, root: Path = ROOT) -> dict[str, Path]:
    """The package modules ``entries`` (module names or paths of scripts) import, by name."""
    todo, seen = [], {}
    for entry in entries:
        path = Path(entry)
        if path.suffix == ".py" and path.is_file():
            todo += sorted(_imports(_tree(path), "__script__", False, root))
        else:
            todo.append(str(entry))
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        path = _module_file(name, root)
        if path is None:
            raise ValueError(f"{name} is not a module of {root}")
        seen[name] = path
        todo += sorted(_module_imports(name, path, path.stat().st_mtime_ns, Path(root)) - set(seen))
    return dict(sorted(seen.items()))


@functools.cache
def _code_only(path: Path, mtime_ns: int) -> str:
    """The module's syntax tree without docstrings, as text (comments and layout are not in it)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) \
                    and isinstance(first.value.value, str):
                node.body = node.body[1:] or [ast.Pass()]
    return ast.dump(tree, annotate_fields=False, include_attributes=False)


def code_hash(*entries, root: Path = ROOT) -> str:
    """16 hex digits identifying the code of every module :func:`code_closure` finds."""
    digest = hashlib.sha256()
    for name, path in code_closure(*entries, root=root).items():
        digest.update(name.encode() + b"\0" + _code_only(path, path.stat().st_mtime_ns).encode() + b"\0")
    return digest.hexdigest()[:16]
