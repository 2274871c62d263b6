"""Checks of one argument that the Python layer makes in many places, each raising the
`ParameterError` that names the argument, shows its value and says what is allowed (and carries
them as `.field`, `.value`, `.allowed`)."""

from __future__ import annotations

from collections.abc import Collection, Iterable, Mapping
from typing import Any

import numpy as np

from .errors import ParameterError


def whole_number(name: str, value: object, *, least: int = 1, unit: str = "") -> int:
    """`value` as an int: an integer (Python or numpy, not a bool) of at least `least`."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < least:
        allowed = f"an integer >= {least}" + (f" {unit}" if unit else "")
        raise ParameterError(
            f"invalid `{name}`: {value!r} (allowed: {allowed})", field=name, value=value, allowed=allowed
        )
    return int(value)


def positive(name: str, value: float, *, unit: str = "s", allow_zero: bool = False) -> float:
    """`value` as a float that is finite and > 0 (>= 0 with `allow_zero`), in `unit`."""
    if not (np.isfinite(value) and (value >= 0 if allow_zero else value > 0)):
        allowed = f"finite and {'>=' if allow_zero else '>'} 0 {unit}"
        raise ParameterError(f"invalid `{name}`: {value} (allowed: {allowed})", field=name, value=value,
                             allowed=allowed)
    return float(value)


def entries(name: str, given: Iterable[str], allowed: Collection[str]) -> None:
    """Every entry of the list argument `name` is one of `allowed`."""
    for entry in given:
        if entry not in allowed:
            words = ", ".join(allowed)
            raise ParameterError(f"invalid `{name}` entry: {entry!r} (allowed: {words})", field=name,
                                 value=entry, allowed=words)


def keys(name: str, table: Mapping[str, Any], allowed: Collection[str], *, what: str = "") -> None:
    """Every key of the table argument `name` is one of `allowed` (`what` says what they are);
    the error's field is the dotted key, its value the key's value."""
    for key in table:
        if key not in allowed:
            words = ", ".join(allowed)
            raise ParameterError(
                f"invalid `{name}` key `{key}` (allowed: {what + ' ' if what else ''}{words})",
                field=f"{name}.{key}",
                value=table[key],
                allowed=words,
            )
