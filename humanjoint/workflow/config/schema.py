"""The configuration schema: loaded with its ``x-registry`` nodes filled in from the registries, and checked.

Kept free of Snakemake, so that tests and command-line tools check a
configuration as the workflow does.
"""

from __future__ import annotations

import copy
import functools
import os

from ...errors import ConfigError
from ...registries import registry
from .registry_schema import MARKER, fill_settings, nest_flat_settings, settings_message

__all__ = ["load_schema", "validate_schema"]


def validate_schema(config: dict, schema_path, *, set_defaults: bool = True) -> dict:
    """Check ``config`` against the JSON schema once, filling in its defaults; return it.

    One pass of a JSON-schema (2020-12) validator that also sets every
    property's ``default`` as it goes (the extension of the jsonschema
    documentation that Snakemake's ``validate`` uses, so the filled config is
    the one Snakemake's would be). Every error becomes one short line naming the
    key path, what is wrong, and what is allowed; they are raised together as
    one :class:`ConfigError`. ``config`` is changed in place: before the check,
    a chosen entry's settings given flat move into its block
    (:func:`.registry_schema.nest_flat_settings`).
    """
    import jsonschema

    schema = load_schema(schema_path)
    nest_flat_settings(config, schema)  # {method: fixed, weight: 1} -> {method: fixed, fixed: {weight: 1}}
    base = jsonschema.Draft202012Validator
    validator_class = jsonschema.validators.extend(base, {"properties": _properties_with_defaults(base)}) \
        if set_defaults else base
    errors = sorted(validator_class(schema).iter_errors(config), key=lambda e: list(map(str, e.absolute_path)))
    if not errors:
        return config
    lines = [_schema_message(e) for e in errors[:8]]
    more = f"\n  ... and {len(errors) - 8} more" if len(errors) > 8 else ""
    raise ConfigError("invalid configuration:\n  " + "\n  ".join(lines) + more)


def load_schema(schema_path) -> dict:
    """The config schema with its ``x-registry`` nodes filled in from the registries (:mod:`humanjoint.registries`).

    ``x-registry: NAME`` -> ``enum`` of the registry's names (for a node with
    ``items``, the items'); ``x-registry-default: NAME`` -> ``default``, the
    registry's default names (a list where the node is an array, else its one
    default, :meth:`~humanjoint.registry.Registry.default`);
    ``x-registry-properties: {registry: NAME, schema: S}`` -> one property
    ``S`` per name; ``x-registry-settings`` -> the settings every entry's
    constructor takes (:mod:`.registry_schema`), filled first, so that the
    markers inside them are filled too.
    """
    stat = os.stat(schema_path)
    # a fresh copy each call: fill() below writes into it, and the registries may have changed since
    schema = copy.deepcopy(_parsed_schema(os.path.realpath(schema_path), stat.st_mtime_ns, stat.st_size))

    def fill(node):
        if isinstance(node, dict):
            if MARKER in node:
                fill_settings(node)
            if "x-registry" in node:
                node["enum"] = list(registry(node["x-registry"]).names())
            if "x-registry-default" in node:
                reg = registry(node["x-registry-default"])
                node["default"] = list(reg.defaults()) if node.get("type") == "array" or "items" in node \
                    else reg.default()
            if "x-registry-properties" in node:
                spec = node["x-registry-properties"]
                for name in registry(spec["registry"]).names():
                    node.setdefault("properties", {}).setdefault(name, copy.deepcopy(spec["schema"]))
            for value in node.values():
                fill(value)
        elif isinstance(node, list):
            for value in node:
                fill(value)

    fill(schema)
    return schema


@functools.lru_cache(maxsize=8)
def _parsed_schema(path: str, mtime_ns: int, size: int) -> dict:
    """The schema file as YAML parsed it, once per file version (parsing is most of a config check's time)."""
    import yaml

    with open(path) as fh:
        return yaml.safe_load(fh)


def _properties_with_defaults(validator_class):
    validate_properties = validator_class.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, schema):
        if isinstance(instance, dict):
            for name, subschema in properties.items():
                if "default" in subschema:
                    instance.setdefault(name, copy.deepcopy(subschema["default"]))
        yield from validate_properties(validator, properties, instance, schema)

    return set_defaults


def _schema_message(error) -> str:
    key = ".".join(str(p) for p in error.absolute_path) or "(top level)"
    settings = settings_message(error, key)
    if settings:
        return settings
    if error.validator == "dependentRequired":
        needs = {k: v for k, v in error.validator_value.items() if k in error.instance}
        return "; ".join(f"{key}: {k} needs {', '.join(v)} as well" for k, v in needs.items())
    if error.validator == "additionalProperties" and isinstance(error.schema.get("properties"), dict):
        allowed = ", ".join(error.schema["properties"])
        unexpected = sorted(set(error.instance) - set(error.schema["properties"]))
        return f"{key}: unknown key(s) {', '.join(unexpected)}; allowed keys: {allowed}"
    if error.validator == "anyOf" and {"raw_dir", "synthetic"} <= set(error.schema.get("properties", {})):
        return f"{key}: a subject needs raw_dir (real data) or synthetic (a ground truth)"
    if error.validator in ("minItems", "maxItems") and isinstance(error.instance, list):
        low, high = error.schema.get("minItems"), error.schema.get("maxItems")
        wanted = f"exactly {low}" if low == high else (f"at least {low}" if error.validator == "minItems"
                                                      else f"at most {high}")
        pair = " ([lower, upper])" if low == high == 2 else ""
        return f"{key}: {error.instance!r} has {len(error.instance)} item(s); it needs {wanted}{pair}"
    if error.validator == "enum":
        return f"{key}: {error.instance!r} is not allowed; allowed values: {', '.join(map(str, error.validator_value))}"
    return f"{key}: {error.message}"
