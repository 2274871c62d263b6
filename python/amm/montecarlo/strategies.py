"""Drive strategies, vectorised over a chunk of AMMs: one `command` per control period.

A strategy sees an `Observation` (the measured sampling voltage of every channel, what a real
STM32-class controller measures) and returns a `Command`: the PWM duty of every channel for the
next period, which systems have finished heating this cycle, and the period length. The runner
makes one `WireBank.advance` call per period for the whole chunk.

Built in: `PulseStrategy` (the paper's open-loop 14 V / 300 ms / 6 s pulses, and the explosive
40 V / 50 ms drive), `SelfSensingStrategy` (heat until the sampling-voltage maximum, point B, is
seen; paper 4.4, Fig. 9), `PDHoldStrategy` (eq. 9 set-point and a PD law on the duty) and
`UserStrategy` (any Python callable). The self-sensing detector and PD law here are minimal
versions local to the Monte Carlo package (`amm.control` is being written alongside).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ConfigError

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass
class Observation:
    """What a controller measures at the start of a control period (all `(n, channels)` unless
    noted): `sampling_voltage` (V across the sampling resistor with the switch closed, with the
    sensor model applied), `supply` `(n, 1)` V, `time` in the cycle (s), `cycle`, `samples` `(n,)`."""

    cycle: int
    time: float
    sampling_voltage: FloatArray
    supply: FloatArray
    samples: NDArray[np.int64]


@dataclass
class Command:
    """Duty `(n, channels)` in [0, 1] for the next `period` seconds; `done` `(n,)`: the system has
    finished its heating phase this cycle (the runner holds its duty at 0 until the next cycle)."""

    duty: FloatArray
    done: BoolArray
    period: float


@dataclass
class Strategy:
    """Base class. `voltage` nominal supply (V; each sample scales it by its `supply_voltage`
    input), `cycle_time` (s, heating window + cooling), `heat_window` (longest heating phase, s),
    `dt` RK4 step while heating (s)."""

    name: str
    voltage: float = 14.0
    cycle_time: float = 6.3
    heat_window: float = 0.3
    dt: float = 1e-3
    kind: str = "base"

    def validate(self) -> None:
        """Raise `ConfigError` naming the key of an invalid setting."""
        key = f"strategies.{self.name}"
        for f in ("voltage", "cycle_time", "heat_window", "dt"):
            v = getattr(self, f)
            if not (np.isfinite(v) and v > 0):
                raise ConfigError(f"invalid `{key}.{f}`: {v} (allowed: finite and > 0)")
        if self.heat_window > self.cycle_time:
            raise ConfigError(f"invalid `{key}`: heating window {self.heat_window} s exceeds cycle_time")

    def begin_cycle(self, n: int, channels: int, cycle: int) -> None:
        """Reset per-cycle state for `n` systems of `channels` channels."""

    def command(self, obs: Observation) -> Command:  # pragma: no cover - abstract
        """The duty for the next period."""
        raise NotImplementedError

    def to_dict(self) -> dict[str, Any]:
        """Canonical settings (for the study hash)."""
        return {k: v for k, v in self.__dict__.items() if not k.startswith("_")}


@dataclass
class PulseStrategy(Strategy):
    """Open loop: every channel on at `voltage` for `heat_time`, then off until `cycle_time`."""

    heat_time: float = 0.3
    kind: str = "pulse"

    def validate(self) -> None:
        """Check the settings; the heating window is the pulse."""
        self.heat_window = self.heat_time
        super().validate()

    def command(self, obs: Observation) -> Command:
        """Full duty for the whole pulse, in one period."""
        n, ch = obs.sampling_voltage.shape
        return Command(np.ones((n, ch)), np.zeros(n, dtype=bool), self.heat_time)


@dataclass
class SelfSensingStrategy(Strategy):
    """Resistance self-feedback heating (paper 4.4): full voltage, sampling voltage read every
    `control_period`; point A is its minimum (found once it rises `threshold` (relative) above the
    running minimum), point B its maximum after A (found once it falls `threshold` below the
    running maximum); each channel is cut at B, or at `heat_window` at the latest."""

    control_period: float = 1e-3
    threshold: float = 5e-4
    kind: str = "self_sensing"
    _vmin: FloatArray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)
    _vmax: FloatArray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)
    _a: BoolArray = field(default_factory=lambda: np.zeros((0, 0), dtype=bool), repr=False)
    _cut: BoolArray = field(default_factory=lambda: np.zeros((0, 0), dtype=bool), repr=False)

    def validate(self) -> None:
        """Check the settings."""
        super().validate()
        key = f"strategies.{self.name}"
        if not (np.isfinite(self.control_period) and 0 < self.control_period <= self.heat_window):
            raise ConfigError(
                f"invalid `{key}.control_period`: {self.control_period} (allowed: (0, heat_window])")
        if not (np.isfinite(self.threshold) and 0 < self.threshold < 0.5):
            raise ConfigError(f"invalid `{key}.threshold`: {self.threshold} (allowed: (0, 0.5))")

    def begin_cycle(self, n: int, channels: int, cycle: int) -> None:
        """Forget the previous cycle's extrema."""
        self._vmin = np.full((n, channels), np.inf)
        self._vmax = np.full((n, channels), -np.inf)
        self._a = np.zeros((n, channels), dtype=bool)
        self._cut = np.zeros((n, channels), dtype=bool)

    def detect(self, v: FloatArray) -> BoolArray:
        """Update the A/B detector with one reading per channel; True where B has been seen."""
        self._vmin = np.minimum(self._vmin, v)
        self._a |= v > self._vmin * (1.0 + self.threshold)
        self._vmax = np.where(self._a, np.maximum(self._vmax, v), self._vmax)
        self._cut |= self._a & (v < self._vmax * (1.0 - self.threshold))
        return self._cut

    def command(self, obs: Observation) -> Command:
        """Full duty on channels that have not reached B."""
        cut = self.detect(obs.sampling_voltage)
        done = np.asarray(cut.all(axis=1), dtype=bool)
        return Command((~cut).astype(np.float64), done, self.control_period)


@dataclass
class PDHoldStrategy(SelfSensingStrategy):
    """Self-sensing heating to B, then hold `V_d = V_max - eps_c (V_max - V_min)` (eq. 9) for
    `hold_time` with a PD law on the averaged PWM duty, `duty = clip(feedforward + kp e + kd de/dt)`,
    `e = (V_d - V) / (V_max - V_min)`. The sampling voltage is read every `control_period` until
    `fast_time`, then every `hold_period` (a fixed schedule, the same for every system)."""

    eps_c: float = 0.5
    hold_time: float = 2.0
    hold_period: float = 0.01
    kp: float = 0.5
    kd: float = 0.01
    feedforward: float = 0.03
    fast_time: float = 0.3
    heat_window: float = 2.5
    kind: str = "pd_hold"
    _vd: FloatArray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)
    _e: FloatArray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)
    _tb: FloatArray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)

    def validate(self) -> None:
        """Check the settings."""
        super().validate()
        key = f"strategies.{self.name}"
        if not 0.0 <= self.eps_c <= 1.0:
            raise ConfigError(f"invalid `{key}.eps_c`: {self.eps_c} (allowed: [0, 1])")
        for f in ("hold_time", "hold_period"):
            if not (np.isfinite(getattr(self, f)) and getattr(self, f) > 0):
                raise ConfigError(f"invalid `{key}.{f}`: {getattr(self, f)} (allowed: > 0)")

    def begin_cycle(self, n: int, channels: int, cycle: int) -> None:
        """Reset detector and holding state."""
        super().begin_cycle(n, channels, cycle)
        self._vd = np.full((n, channels), np.nan)
        self._e = np.zeros((n, channels))
        self._tb = np.full((n, channels), np.nan)

    def command(self, obs: Observation) -> Command:
        """Heat to B, then PD on the duty; done after `hold_time` past B."""
        v = obs.sampling_voltage
        was_cut = self._cut.copy()
        cut = self.detect(v)
        new = cut & ~was_cut
        with np.errstate(invalid="ignore"):
            vd = self._vmax - self.eps_c * (self._vmax - self._vmin)
        self._vd = np.where(new, vd, self._vd)
        self._tb = np.where(new, obs.time, self._tb)
        with np.errstate(invalid="ignore"):
            span = np.maximum(self._vmax - self._vmin, 1e-9)
            e = np.where(cut, (self._vd - v) / span, 0.0)
        # a fixed schedule (never the chunk's state): fast reads until `fast_time`, then `hold_period`
        period = self.control_period if obs.time < self.fast_time - 1e-12 else self.hold_period
        de = (e - self._e) / period
        self._e = e
        hold = np.clip(self.feedforward + self.kp * e + self.kd * de, 0.0, 1.0)
        finished = cut & (obs.time - np.nan_to_num(self._tb, nan=np.inf) >= self.hold_time)
        duty = np.where(cut, np.where(finished, 0.0, hold), 1.0)
        return Command(duty, np.asarray(finished.all(axis=1), dtype=bool), period)


@dataclass
class UserStrategy(Strategy):
    """A user controller: `controller(obs) -> duty` or `-> (duty, done)`, `duty` broadcastable to
    `(n, channels)`. In TOML, `callable = "package.module:factory"` names a zero-argument factory
    returning the controller (a fresh one per chunk). `period` is the control period."""

    controller: Callable[[Observation], Any] | None = None
    callable: str = ""
    period: float = 1e-3
    kind: str = "user"

    def validate(self) -> None:
        """Resolve the callable."""
        super().validate()
        if self.controller is None:
            if not self.callable:
                raise ConfigError(f"missing `strategies.{self.name}.callable` (\"module:factory\")")
            self.controller = load_callable(self.callable, f"strategies.{self.name}.callable")()

    def command(self, obs: Observation) -> Command:
        """Ask the user controller."""
        assert self.controller is not None
        out = self.controller(obs)
        n, ch = obs.sampling_voltage.shape
        if isinstance(out, tuple):
            duty, done = out
        else:
            duty, done = out, np.zeros(n, dtype=bool)
        duty = np.clip(np.broadcast_to(np.asarray(duty, dtype=np.float64), (n, ch)), 0.0, 1.0)
        return Command(duty, np.broadcast_to(np.asarray(done, dtype=bool), (n,)).copy(), self.period)

    def to_dict(self) -> dict[str, Any]:
        """Canonical settings; an in-process controller is named by its qualified name."""
        d = super().to_dict()
        c = d.pop("controller", None)
        if not d.get("callable") and c is not None:
            d["callable"] = f"{getattr(c, '__module__', '?')}:{getattr(c, '__qualname__', repr(c))}"
        return d


def load_callable(spec: str, key: str) -> Callable[[], Any]:
    """Import `module:attribute`."""
    mod, _, attr = spec.partition(":")
    if not mod or not attr:
        raise ConfigError(f"invalid `{key}`: {spec!r} (allowed: \"module:attribute\")")
    try:
        obj = getattr(importlib.import_module(mod), attr)
    except (ImportError, AttributeError) as exc:
        raise ConfigError(f"invalid `{key}`: cannot import {spec!r} ({exc})") from exc
    if not callable(obj):
        raise ConfigError(f"invalid `{key}`: {spec!r} is not callable")
    return obj


#: Strategy kinds and their classes.
KINDS: dict[str, type[Strategy]] = {
    "pulse": PulseStrategy,
    "self_sensing": SelfSensingStrategy,
    "pd_hold": PDHoldStrategy,
    "user": UserStrategy,
}
#: Presets from the paper (section 4.3-4.4).
PRESETS: dict[str, dict[str, Any]] = {
    "paper_pulse": {"kind": "pulse", "voltage": 14.0, "heat_time": 0.3, "cycle_time": 6.3, "dt": 1e-3},
    "explosive": {"kind": "pulse", "voltage": 40.0, "heat_time": 0.05, "cycle_time": 6.05, "dt": 2e-4},
    "self_sensing": {"kind": "self_sensing", "voltage": 14.0, "heat_window": 0.3, "cycle_time": 6.3},
    "pd_hold": {"kind": "pd_hold", "voltage": 14.0, "eps_c": 0.5, "hold_time": 2.0, "cycle_time": 8.3},
}


def strategy_from_dict(d: Mapping[str, Any], index: int = 0) -> Strategy:
    """Build a strategy from a TOML table: `name`, `kind` (or `preset`), then its settings."""
    d = dict(d)
    preset = d.pop("preset", None)
    if preset is not None:
        if preset not in PRESETS:
            raise ConfigError(
                f"invalid `strategies[{index}].preset`: {preset!r} (allowed: {', '.join(PRESETS)})")
        d = {**PRESETS[preset], **d}
        d.setdefault("name", preset)
    name = str(d.pop("name", f"strategy{index}"))
    kind = d.pop("kind", None)
    if kind not in KINDS:
        raise ConfigError(f"invalid `strategies.{name}.kind`: {kind!r} (allowed: {', '.join(KINDS)})")
    cls = KINDS[kind]
    allowed = {f for f in cls.__dataclass_fields__ if not f.startswith("_") and f not in ("name", "kind")}
    allowed.discard("controller")
    for k in d:
        if k not in allowed:
            raise ConfigError(f"unknown key `strategies.{name}.{k}` (allowed: {', '.join(sorted(allowed))})")
    try:
        s = cls(name=name, **d)
    except TypeError as exc:
        raise ConfigError(f"invalid `strategies.{name}`: {exc}") from exc
    s.validate()
    return s
