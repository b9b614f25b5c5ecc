"""Names a package exports but imports only when first used (so that light imports stay light)."""

from __future__ import annotations

from importlib import import_module


def lazy_getattr(package: str, table: dict[str, str]):
    """A module ``__getattr__`` that imports ``table[name]`` (a module, absolute or relative to ``package``).

    A package writes ``_LAZY = {name: module}`` as a literal, so that
    :mod:`humanjoint.workflow.provenance` can read which module a name comes from.
    """

    def __getattr__(name: str):
        if name in table:
            return getattr(import_module(table[name], package), name)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    return __getattr__
