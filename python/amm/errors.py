"""The exception tree of `amm`: everything it raises on purpose derives from `AmmError`."""


class AmmError(Exception):
    """Base of every error `amm` raises on purpose."""


class ParameterError(AmmError, ValueError):
    """A parameter, argument or drive value is invalid.

    The message names it, its value and what is allowed."""


class ConfigError(AmmError, ValueError):
    """A TOML configuration is invalid; the message names the key (and line where known)."""


class SolverError(AmmError, RuntimeError):
    """Strict mode: at least one system failed to integrate (see `WireBank.status`)."""


class SelectionError(AmmError, ValueError):
    """No matrix `(n, m)` meets the requested force and displacement."""
