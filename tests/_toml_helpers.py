"""TOML written by hand for the configuration fuzzers: any value the tests draw, and literals the
writers of TOML libraries would refuse (`Raw`)."""

from __future__ import annotations

import json
import math
from typing import Any


class Raw:
    """A TOML literal written as is (dates, hex, `+nan`, `1e999`, underscores)."""

    def __init__(self, text: str) -> None:
        self.text = text

    def __repr__(self) -> str:
        return self.text


def toml_str(s: str) -> str:
    """A TOML basic string: control characters, quotes and backslashes escaped, the rest as is."""
    return '"' + "".join(c if c >= " " and c not in '"\\\x7f' else f"\\u{ord(c):04x}" for c in s) + '"'


def toml_value(v: Any) -> str:
    """`v` (a `Raw`, bool, int, float with nan and inf, str, list or dict) as a TOML value."""
    if isinstance(v, Raw):
        return v.text
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return toml_str(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(x)}" for k, x in v.items()) + "}"


def set_at(data: dict[str, Any], path: str, value: Any) -> dict[str, Any]:
    """`data` with `value` put at the dotted `path` (a number indexes a list: `strategies.0.voltage`),
    tables on the way created; changes `data` and returns it."""
    *parents, last = path.split(".")
    node: Any = data
    for part in parents:
        node = node[int(part)] if isinstance(node, list) else node.setdefault(part, {})
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return data
