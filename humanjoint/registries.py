"""Where each registry of a swappable step is declared (:class:`humanjoint.registry.Registry`).

The config schema names a registry with ``x-registry: <name>`` on the node
whose allowed values it gives; :func:`humanjoint.workflow.config.validate_schema`
fills that node's ``enum`` from it. The rule files build their wildcard
constraints from the same registries.
"""

from __future__ import annotations

from importlib import import_module

from .registry import Registry

#: registry name (as the schema writes it) -> "module:attribute" of the Registry
INDEX = {
    "paradigm": "humanjoint.paradigms.base:PARADIGMS",
    "raw_reader": "humanjoint.io.raw.readers:READERS",
    "profile_method": "humanjoint.profiles.methods:METHODS",
    "profile_regularization": "humanjoint.profiles.regularization:REGULARIZATION",
    "qp_backend": "humanjoint.profiles.backends:BACKENDS",
    "screen": "humanjoint.laws.methods:SCREENS",
    "selector": "humanjoint.laws.methods:SELECTORS",
    "standard_error": "humanjoint.laws.methods:SE_METHODS",
    "validation_strategy": "humanjoint.validation.strategies:STRATEGIES",
    "position_profile_method": "humanjoint.paradigms.impedance.paradigm:METHODS",
    "position_regularization": "humanjoint.paradigms.impedance.paradigm:REGULARIZATION",
}


def registry(name: str) -> Registry:
    """The registry ``name`` of :data:`INDEX`."""
    if name not in INDEX:
        raise ValueError(f"unknown registry {name!r}; registries are {', '.join(INDEX)}")
    module, _, attribute = INDEX[name].partition(":")
    return getattr(import_module(module), attribute)
