"""The values a TOML key may hold, and the errors that name the key, its line, the value and
what is allowed.

Each spec (`Number`, `Choice`, any string when it has no choices, `Flag`, `Numbers`) is a
pydantic validator of one value (`Annotated[float, spec.field]`): it accepts only what TOML
writes for that kind of value (no bool for a number, no float for a count, no numeric string),
and its rejection carries the words of `allowed()`. `Located` turns a pydantic
`ValidationError` (or a check of a combination) into a `ConfigError` with `file`, `line` (from
the document's `LineMap`), the dotted `key`, the `value` and `allowed`.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Annotated, Any, get_args

from pydantic import BaseModel, ConfigDict, PlainValidator, ValidationError, create_model
from pydantic_core import PydanticCustomError

from ..errors import ConfigError, ParameterError
from .lines import LineMap, Path


class Table(BaseModel):
    """A TOML table: unknown keys are errors, and the parsed value is read-only."""

    model_config = ConfigDict(extra="forbid", frozen=True, arbitrary_types_allowed=True)

    def given(self, key: str) -> bool:
        """`key` was written in the file (not left to its default)."""
        return key in self.model_fields_set


def as_float(value: Any) -> float | None:
    """`value` as a float, None for a non-number, a bool, or an integer too large for a float."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    try:
        return float(value)
    except OverflowError:
        return None


def show(value: Any, unit: str = "") -> str:
    """`value` for a message: its repr, shortened, with why a number is not one."""
    text = repr(value)
    if len(text) > 60:
        text = text[:40] + f"...({len(text)} characters)"
    if isinstance(value, int) and not isinstance(value, bool) and as_float(value) is None:
        text += " (too large for a float)"
    elif isinstance(value, str) and re.match(r"^\s*[-+]?(\d|\.\d)", value):
        text += f" (write the number alone{', in ' + unit if unit else ''}, without quotes)"
    return text


class _Spec:
    """Base of the value specs: `check` returns the value or None when it is not allowed."""

    unit = ""

    def allowed(self) -> str:  # pragma: no cover - abstract
        raise NotImplementedError

    def check(self, value: Any) -> Any:  # pragma: no cover - abstract
        raise NotImplementedError

    def ok(self, value: Any) -> bool:
        """`value` is allowed."""
        return self.check(value) is not None

    def __call__(self, value: Any) -> Any:
        out = self.check(value)
        if out is None:
            raise PydanticCustomError(
                "amm_value", "expected {allowed}", {"allowed": self.allowed(), "unit": self.unit}
            )
        return out

    @property
    def field(self) -> PlainValidator:
        """The pydantic validator of this spec (for `Annotated[type, spec.field]`)."""
        return PlainValidator(self)


@dataclass(frozen=True)
class Number(_Spec):
    """A number: finite, `lo` <= x (or < x with `open_lo`) <= `hi`, in `unit`; `integer` for
    counts (TOML integers only)."""

    lo: float = -math.inf
    hi: float = math.inf
    open_lo: bool = False
    unit: str = ""
    integer: bool = False
    note: str = ""

    def allowed(self) -> str:
        """What is allowed, in words."""
        if self.integer:
            return f"an integer in {self.lo:.0f}..{self.hi:.0f}"
        bounds = []
        if self.lo > -math.inf:
            bounds.append(f"{'>' if self.open_lo else '>='} {self.lo:g}")
        if self.hi < math.inf:
            bounds.append(f"<= {self.hi:g}")
        text = ", ".join(["finite", *bounds])
        if self.unit:
            text += f" {self.unit}" if bounds else f", in {self.unit}"
        return f"a number ({text}{': ' + self.note if self.note else ''})"

    def check(self, value: Any) -> Any:
        """The value (an int for a count, else a float), or None."""
        if self.integer:
            ok = isinstance(value, int) and not isinstance(value, bool) and self.lo <= value <= self.hi
            return int(value) if ok else None
        x = as_float(value)
        if x is None or not math.isfinite(x) or x > self.hi:
            return None
        return x if (x > self.lo if self.open_lo else x >= self.lo) else None


@dataclass(frozen=True)
class Choice(_Spec):
    """A string, one of `choices` when given."""

    choices: tuple[str, ...] = ()

    def allowed(self) -> str:
        """What is allowed, in words."""
        return f"one of {', '.join(map(repr, self.choices))}" if self.choices else "a string"

    def check(self, value: Any) -> Any:
        """The string, or None."""
        ok = isinstance(value, str) and (not self.choices or value in self.choices)
        return value if ok else None


@dataclass(frozen=True)
class Flag(_Spec):
    """`true` or `false`."""

    def allowed(self) -> str:
        """What is allowed, in words."""
        return "true or false"

    def check(self, value: Any) -> Any:
        """The bool, or None."""
        return value if isinstance(value, bool) else None


@dataclass(frozen=True)
class Numbers(_Spec):
    """A non-empty list of `item`s (`length` of them when given), as a tuple."""

    item: Number = Number()
    length: int | None = None

    @property
    def unit(self) -> str:  # type: ignore[override]
        return self.item.unit

    def allowed(self) -> str:
        """What is allowed, in words."""
        n = f"{self.length} " if self.length else "a non-empty list of "
        return f"{n}{'integers' if self.item.integer else 'numbers'} ({self.item.allowed()} each)"

    def check(self, value: Any) -> Any:
        """The tuple of items, or None."""
        if (
            not isinstance(value, list)
            or not value
            or (self.length is not None and len(value) != self.length)
        ):
            return None
        items = [self.item.check(v) for v in value]
        return None if any(v is None for v in items) else tuple(items)


Spec = Number | Choice | Flag | Numbers


def table_of(cls: type, specs: Mapping[str, Spec | Any], name: str) -> type[Table]:
    """The table model of dataclass `cls`: its fields named in `specs` (a value spec, or a type
    for a sub-table), each optional: a key left out takes the dataclass's default, so defaults
    are stated once, in the dataclass (see `dataclass_from`)."""
    fields = {
        f.name: (Annotated[Any, spec.field] if isinstance(spec, Spec) else spec | None, None)
        for f in dataclasses.fields(cls)
        if (spec := specs.get(f.name)) is not None
    }
    model: type[Table] = create_model(name, __base__=Table, **fields)  # type: ignore[call-overload]
    return model


def dataclass_from(cls: type, table: Table | None, **extra: Any) -> Any:
    """`cls` from the keys the file gives (the others: the dataclass's defaults) and `extra`."""
    given = table.model_dump(exclude_unset=True) if table is not None else {}
    return cls(**{**given, **extra})


def specs_of(model: type[BaseModel]) -> dict[str, Spec]:
    """The value spec of every key of a table model (keys that hold a sub-table are left out)."""
    out: dict[str, Spec] = {}
    for name, info in model.model_fields.items():
        for meta in info.metadata:
            func = getattr(meta, "func", None)
            if isinstance(func, Number | Choice | Flag | Numbers):
                out[name] = func
    return out


def is_plain_file_name(name: str) -> bool:
    """`name` can name a folder of its own: not "." or "..", no separator or control character."""
    return name not in (".", "..") and not any(c in "/\\" or ord(c) < 32 or ord(c) == 127 for c in name)


def dotted(path: Path) -> str:
    """`("drive", 1, "voltage")` -> "drive[1].voltage"."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else p)
    return out


def label(path: Path) -> str:
    """How a message names `path`: `[table]`, `[table] `key`` or `[[table]] #2 `key``."""
    if not path:
        return "the document"
    if len(path) == 1:
        return f"[{path[0]}]"
    head, rest = path[0], path[1:]
    if isinstance(rest[0], int):
        where, rest = f"[[{head}]] #{rest[0] + 1}", rest[1:]
    else:
        where = f"[{head}]"
    return where + (f" `{dotted(rest)}`" if rest else "")


class Located:
    """Errors about one TOML document, named by file and line: `where` names the document (a
    path, or "<config>"), `text` its contents (for the lines; "" when it came as data)."""

    def __init__(self, where: str, text: str = "") -> None:
        self.where = where
        self.text = text
        self._map: LineMap | None = None

    def line(self, path: Path) -> int | None:
        """The line of `path` in the document (None when it came as data or has no such key)."""
        if not self.text:
            return None
        if self._map is None:
            self._map = LineMap.of(self.text)
        return self._map.line(path)

    def error(
        self,
        path: Path,
        message: str,
        *,
        value: Any = None,
        allowed: str | None = None,
        top_key: bool = False,
    ) -> ConfigError:
        """A `ConfigError` about `path`: "<file>:<line>: <label>: <message>"; `top_key`: the path
        is a key outside every table (named `key`, not `[key]`)."""
        line = self.line(path)
        loc = f"{self.where}:{line}" if line else self.where
        what = f"`{path[0]}`" if top_key else label(path)
        return ConfigError(
            f"{loc}: {what}: {message}",
            file=self.where,
            line=line,
            key=dotted(path) or None,
            value=value,
            allowed=allowed,
        )

    def within(self, exc: ConfigError | ParameterError, path: Path) -> ConfigError:
        """An error of a builder that does not know the file (a strategy, a distribution, a
        dataclass's own checks) placed at `path`: its message after `file:line`, its key if it
        names one (`ConfigError.key`, `ParameterError.field`), else `path`."""
        line = self.line(path)
        loc = f"{self.where}:{line}" if line else self.where
        key = exc.key if isinstance(exc, ConfigError) else exc.field
        return ConfigError(
            f"{loc}: {exc}",
            file=self.where,
            line=line,
            key=key or dotted(path) or None,
            value=exc.value,
            allowed=exc.allowed,
        )

    def invalid(self, exc: ValidationError, model: type[BaseModel], prefix: Path = ()) -> ConfigError:
        """The first error of a pydantic validation of the table at `prefix`, as a `ConfigError`;
        an unknown key first (a misspelt required key is both unknown and missing: its spelling
        is the clue)."""
        errors = exc.errors(include_url=False)
        err = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
        path: Path = (*prefix, *err["loc"])
        kind, value, ctx = err["type"], err.get("input"), err.get("ctx") or {}
        if kind == "amm_value":
            return self.error(
                path,
                f"expected {ctx['allowed']}, got {show(value, ctx.get('unit', ''))}",
                value=value,
                allowed=ctx["allowed"],
            )
        if kind == "extra_forbidden":
            keys = keys_at(model, err["loc"][:-1])
            return self.error(
                path, f"unknown key (allowed: {', '.join(keys)})", value=value, allowed=", ".join(keys)
            )
        if kind == "missing":  # named on its table's line: the key is not in the file
            missing = self.error(path[:-1], f"missing `{path[-1]}`", allowed="a value")
            missing.key = dotted(path)
            return missing
        if kind in ("model_type", "model_attributes_type", "dataclass_type", "dict_type"):
            return self.error(path, f"expected a table, got {show(value)}", value=value, allowed="a table")
        if kind == "list_type":
            return self.error(
                path,
                f"expected an array of tables, got {show(value)}",
                value=value,
                allowed="an array of tables",
            )
        return self.error(path, f"{err['msg']}, got {show(value)}", value=value)


def keys_at(model: type[BaseModel], loc: Sequence[str | int]) -> list[str]:
    """The keys of the table at `loc` inside `model` (for "unknown key" messages)."""
    for part in loc:
        if isinstance(part, int):
            continue
        info = model.model_fields.get(part)
        if info is None:
            return []
        sub = _model_in(info.annotation)
        if sub is None:
            return []
        model = sub
    return list(model.model_fields)


def _model_in(annotation: Any) -> type[BaseModel] | None:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in get_args(annotation):
        found = _model_in(arg)
        if found is not None:
            return found
    return None
