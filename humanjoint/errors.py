"""Error types shared across the package (kept import-light)."""


class ConfigError(ValueError):
    """A configuration that cannot be run; the message names the key."""
