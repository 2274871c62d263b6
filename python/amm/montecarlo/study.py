"""Study definition: the AMM, the wire population, the strategies, thresholds and life law.

A study is built in Python (`Study(...)`) or read from TOML (`Study.from_toml(path)`); see
`amm/montecarlo/studies/*.toml` for annotated examples. Every invalid key raises
`amm.errors.ConfigError` naming it.

Choices documented here (MODEL.md section 6, all exposed):

- Overheating: a wire overheats in a cycle when its peak temperature exceeds
  `A_f + sigma_max/C_A + overheat_margin` (its own, scattered `A_f` and `C_A`, and its highest
  stress in that cycle). The ageing threshold defaults to 150 C (no sourced value; a common working
  assumption).
- Stress-life: Basquin through two vendor anchors, `N(sigma) = N1 (sigma/sigma1)^(-b)` with
  `(sigma1, N1) = (172 MPa, 1e6)` and `(sigma2, N2) = (100 MPa, 1e7)`, so
  `b = log(N2/N1)/log(sigma1/sigma2) = 4.24`, evaluated at each wire's highest stress in each
  cycle; damage adds by Miner's rule, `D = sum 1/N`; an optional `endurance_limit` makes cycles
  below it harmless. Predicted cycles to failure: `cycles / D` of the most damaged wire.
- Functional fatigue: the core's plastic strain (bearing stress, `trip_coefficient`,
  `fatigue_coefficient`).
- Measurement and protection come from `amm.control`: the controllers read the sampling voltage
  through `[sensor]` (`SamplingVoltageSensor`, a 12-bit ADC with 2 mV rms noise by default) and
  `[watchdog]` configures an `amm.control.Watchdog`.
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._core import Load, WireParams, parameter_names
from ..errors import ConfigError, ParameterError
from .distributions import Distribution, input_names
from .strategies import Hardware, Strategy, strategy_from_dict

#: Most SDSs, channels or strands of a study's AMM (the core's limit per level).
MAX_COUNT = 4096
#: Most samples, cycles per sample and chunks per strategy of a study.
MAX_SAMPLES = 10_000_000
MAX_CYCLES = 1_000_000
MAX_CHUNKS = 100_000

LOAD_KINDS = ("bias_spring", "constant", "linear_spring", "blocked")


def _check_keys(d: Mapping[str, Any], allowed: set[str], prefix: str) -> None:
    for k in d:
        if k not in allowed:
            raise ConfigError(f"unknown key `{prefix}{k}` (allowed: {', '.join(sorted(allowed))})")


def _table(d: Mapping[str, Any], key: str, prefix: str) -> dict[str, Any]:
    """`d[key]` as a dict (empty when absent), or a ConfigError when it is not a table."""
    v = d.get(key, {})
    if not isinstance(v, Mapping):
        raise ConfigError(f"invalid `{prefix}{key}`: {str(v)[:60]!r} (allowed: a table [{prefix}{key}])")
    return dict(v)


def _shown(v: Any) -> str:
    """`v` for a message, shortened (a 400-digit integer is not worth printing)."""
    text = repr(v)
    return text if len(text) <= 60 else f"{text[:40]}...({len(text)} characters)"


def _finite(v: Any) -> bool:
    """A finite real number (not a bool; an integer too large for a float is not one)."""
    if isinstance(v, bool) or not isinstance(v, int | float):
        return False
    try:
        return math.isfinite(v)
    except OverflowError:
        return False


def _num(d: Mapping[str, Any], key: str, default: float, prefix: str, positive: bool = False) -> float:
    v = d.get(key, default)
    if not _finite(v) or (positive and v <= 0):
        what = "a finite number > 0" if positive else "a finite number"
        raise ConfigError(f"invalid `{prefix}{key}`: {_shown(v)} (allowed: {what})")
    return float(v)


def _int(d: Mapping[str, Any], key: str, default: int, prefix: str, minimum: int = 1,
         maximum: int | None = None) -> int:
    v = d.get(key, default)
    if isinstance(v, bool) or not isinstance(v, int) or v < minimum or (maximum is not None and v > maximum):
        allowed = f"an integer in {minimum}..{maximum}" if maximum is not None else f"an integer >= {minimum}"
        raise ConfigError(f"invalid `{prefix}{key}`: {_shown(v)} (allowed: {allowed})")
    return int(v)


@dataclass(frozen=True)
class LoadSpec:
    """The load on each AMM chain: `kind` in `LOAD_KINDS`, `stiffness` (N/m), `preload`/`force` (N)."""

    kind: str = "bias_spring"
    stiffness: float = 500.0
    force: float = 0.0

    def build(self) -> Load:
        """The core `Load`."""
        if self.kind == "bias_spring":
            return Load.bias_spring(self.stiffness, preload=self.force)
        if self.kind == "linear_spring":
            return Load.linear_spring(self.stiffness, force_at_zero=self.force)
        if self.kind == "constant":
            return Load.constant(self.force)
        return Load.blocked()


@dataclass(frozen=True)
class AmmSpec:
    """The AMM of every sample: `sds` in series (m), `channels` per SDS (n), `strands` in series per
    channel. Defaults: the paper's 4 x 4 demo with two 80 mm strands per channel and 2.38 ohm of
    leads, so a channel ("set") is 2 x 4.56 + 2.38 = 11.5 ohm at room temperature (the paper's set
    resistance), with the 1 ohm sampling resistor in series."""

    sds: int = 4
    channels: int = 4
    strands: int = 2
    sampling_resistance: float = 1.0
    lead_resistance: float = 2.38
    silicone_stiffness: float = 0.0
    load: LoadSpec = field(default_factory=LoadSpec)

    @property
    def wires(self) -> int:
        """Wires per AMM."""
        return self.sds * self.channels * self.strands

    @property
    def n_channels(self) -> int:
        """Channels per AMM."""
        return self.sds * self.channels


@dataclass(frozen=True)
class Thresholds:
    """Overheating thresholds (C): `overheat_margin` above `A_f + sigma/C_A`, `ageing_temperature`."""

    overheat_margin: float = 20.0
    ageing_temperature: float = 150.0


@dataclass(frozen=True)
class LifeLaw:
    """Basquin stress-life law through two anchors, Miner's rule (see the module docstring)."""

    stress1: float = 172e6
    cycles1: float = 1e6
    stress2: float = 100e6
    cycles2: float = 1e7
    endurance_limit: float = 0.0

    def __post_init__(self) -> None:
        for name in ("stress1", "cycles1", "stress2", "cycles2"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ParameterError(f"invalid `life.{name}`: {v!r} (allowed: a finite number > 0)")
        if self.stress1 == self.stress2 or self.cycles1 == self.cycles2:
            raise ParameterError(
                f"invalid `life`: the anchors ({self.stress1:g} Pa, {self.cycles1:g}) and "
                f"({self.stress2:g} Pa, {self.cycles2:g}) must differ in stress and in cycles"
            )
        if not (math.isfinite(self.endurance_limit) and self.endurance_limit >= 0):
            raise ParameterError(
                f"invalid `life.endurance_limit`: {self.endurance_limit!r} (allowed: a finite number >= 0)"
            )

    @property
    def exponent(self) -> float:
        """Basquin exponent `b` in `N = N1 (sigma/sigma1)^(-b)`."""
        return float(np.log(self.cycles2 / self.cycles1) / np.log(self.stress1 / self.stress2))

    def cycles_to_failure(self, stress: np.ndarray) -> np.ndarray:
        """Cycles to failure at a maximum stress (Pa); infinite at or below zero or the endurance limit."""
        s = np.asarray(stress, dtype=np.float64)
        with np.errstate(divide="ignore"):
            n = self.cycles1 * (np.maximum(s, 0.0) / self.stress1) ** (-self.exponent)
        return np.where((s <= 0) | (s <= self.endurance_limit), np.inf, n)


@dataclass(frozen=True)
class WatchdogSpec:
    """Settings of the `amm.control.Watchdog` that guards every strategy (TOML `[watchdog]`); 0
    switches a check off. `max_on_time`: equivalent full-power on-time, a leaky integral of the
    duty with time constant `on_time_tau` (s); `max_temperature`: hottest strand of a channel (C,
    the true temperature: only a simulation can see it); `max_current`: measured channel current
    (A, from the sampling voltage); `resistance_rise`: relative rise of the filtered set
    resistance above its minimum once it has dropped `resistance_arm_drop` below its cold value
    (what hardware can do), filtered over `resistance_filter` s. Every breach is recorded per
    sample; with `enforce` a breaching channel is latched off for the rest of the heating phase.
    The watchdog checks after every sensor reading (every control period, and every
    `solver.record_interval` within a longer one) and is re-armed (records kept) at the start of
    every cycle and after every period with all switches open (a new heating follows), so the
    on-time integral restarts at 0 then (after a 6 s cooling it would be down to e^-3 anyway)."""

    max_on_time: float = 0.0
    on_time_tau: float = 2.0
    max_temperature: float = 0.0
    max_current: float = 0.0
    resistance_rise: float = 0.0
    resistance_arm_drop: float = 0.05
    resistance_filter: float = 5e-3
    enforce: bool = False

    @property
    def active(self) -> bool:
        """Some check is switched on."""
        return any(v > 0 for v in (self.max_on_time, self.max_temperature, self.max_current,
                                   self.resistance_rise))

    def build(self) -> Any:
        """The `amm.control.Watchdog` (or `None` when every check is off)."""
        from ..control import Watchdog

        if not self.active:
            return None

        def opt(v: float) -> float | None:
            return v if v > 0 else None

        return Watchdog(enforce=self.enforce, max_on_time=opt(self.max_on_time),
                        on_time_tau=self.on_time_tau, temperature_limit=opt(self.max_temperature),
                        resistance_rise=opt(self.resistance_rise),
                        resistance_arm_drop=self.resistance_arm_drop,
                        resistance_filter=self.resistance_filter, current_limit=opt(self.max_current))


@dataclass(frozen=True)
class SensorSpec:
    """The sampling-voltage sensor every controller reads (TOML `[sensor]`): the
    `amm.control.SamplingVoltageSensor` of a 12-bit ADC at a 3.3 V reference (`bits`, `reference`,
    `gain`, `offset`, `sample_phase`, `min_on_time`) with `noise` V rms at the sampling resistor
    (2 mV by default: the value `amm.control.hold` assumes for the paper's board). The noise is
    counter-based: reading `k` of channel `c` of sample `s` is a function of `(seed, s, c, k)`
    only, so it does not depend on the chunk, the thread count or the worker. `seed = -1` (the
    default) uses the study seed."""

    bits: int = 12
    reference: float = 3.3
    gain: float = 1.0
    noise: float = 2e-3
    offset: float = 0.0
    sample_phase: float = 0.5
    min_on_time: float = 2e-6
    seed: int = -1

    def __post_init__(self) -> None:
        if self.seed < -1:
            raise ConfigError(f"invalid `sensor.seed`: {self.seed} (allowed: -1 or an integer >= 0)")
        try:
            self.build(0)
        except ParameterError as exc:
            raise ConfigError(f"invalid `sensor`: {exc}") from exc

    def build(self, study_seed: int) -> Any:
        """The `amm.control.SamplingVoltageSensor`."""
        from ..control import SamplingVoltageSensor

        return SamplingVoltageSensor(bits=self.bits, reference=self.reference, gain=self.gain,
                                     noise=self.noise, offset=self.offset, sample_phase=self.sample_phase,
                                     min_on_time=self.min_on_time,
                                     seed=study_seed if self.seed < 0 else self.seed)


@dataclass(frozen=True)
class SolverSpec:
    """Integration: RK4 at each strategy's `dt` while heating (records every `record_interval`),
    adaptive Dormand-Prince (`rtol`, `atol`, `h_max`) while cooling, which gives every system its
    own step."""

    record_interval: float = 0.01
    rtol: float = 1e-4
    atol: float = 1e-5
    h_max: float = 0.5


@dataclass
class Study:
    """A Monte Carlo study. `samples` AMMs drawn with `seed`, each run through `cycles` cycles of
    every strategy; `chunk_size` AMMs per batched bank."""

    name: str = "study"
    seed: int = 0
    samples: int = 100
    cycles: int = 10
    chunk_size: int = 256
    amm: AmmSpec = field(default_factory=AmmSpec)
    wire: dict[str, float] = field(default_factory=dict)
    inputs: list[Distribution] = field(default_factory=list)
    strategies: list[Strategy] = field(default_factory=list)
    thresholds: Thresholds = field(default_factory=Thresholds)
    life: LifeLaw = field(default_factory=LifeLaw)
    watchdog: WatchdogSpec = field(default_factory=WatchdogSpec)
    sensor: SensorSpec = field(default_factory=SensorSpec)
    solver: SolverSpec = field(default_factory=SolverSpec)
    output: str = ""

    def __post_init__(self) -> None:
        if self.samples < 1 or self.cycles < 1 or self.chunk_size < 1:
            raise ParameterError("invalid `samples`/`cycles`/`chunk_size`: must be >= 1")
        if not self.strategies:
            raise ConfigError("missing `strategies`: a study needs at least one strategy")
        names = [s.name for s in self.strategies]
        if len(set(names)) != len(names):
            raise ConfigError(f"invalid `strategies`: duplicate names {names}")
        inames = [d.name for d in self.inputs]
        if len(set(inames)) != len(inames):
            raise ConfigError(f"invalid `inputs`: duplicate names {inames}")
        self.inputs = sorted(self.inputs, key=lambda d: d.name)
        self.wire_params()  # validates `wire`

    def wire_params(self) -> WireParams:
        """Nominal wire: paper Table A1 with the `[wire]` replacements."""
        try:
            return WireParams.table_a1().replace(**self.wire) if self.wire else WireParams.table_a1()
        except (ValueError, TypeError) as exc:
            raise ConfigError(f"invalid `wire`: {exc}") from exc

    def hardware(self, strategy: Strategy) -> Hardware:
        """What `strategy`'s controller knows: the sensor and the nominal AMM at its supply."""
        from ..matrix import AMM, DriveElectronics

        a = self.amm
        nominal = AMM(n=a.channels, m=a.sds, strands_per_channel=a.strands, params=self.wire_params(),
                      drive=DriveElectronics(supply_voltage=strategy.voltage,
                                             sampling_resistance=a.sampling_resistance),
                      lead_resistance=a.lead_resistance, silicone_stiffness=a.silicone_stiffness)
        return Hardware(self.sensor.build(self.seed), nominal)

    def strategy(self, name: str) -> Strategy:
        """The strategy called `name`."""
        for s in self.strategies:
            if s.name == name:
                return s
        names = [s.name for s in self.strategies]
        raise ParameterError(f"invalid strategy name: {name!r} (allowed: {names})")

    # ---- serialisation ----------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """Canonical dictionary (round-trips through `from_dict`)."""
        a = self.amm
        return {
            "study": {"name": self.name, "seed": self.seed, "samples": self.samples, "cycles": self.cycles,
                      "chunk_size": self.chunk_size, "output": self.output},
            "amm": {"sds": a.sds, "channels": a.channels, "strands": a.strands,
                    "sampling_resistance": a.sampling_resistance, "lead_resistance": a.lead_resistance,
                    "silicone_stiffness": a.silicone_stiffness,
                    "load": {"kind": a.load.kind, "stiffness": a.load.stiffness, "force": a.load.force}},
            "wire": dict(sorted(self.wire.items())),
            "inputs": {d.name: d.to_dict() for d in self.inputs},
            "strategies": [s.to_dict() for s in self.strategies],
            "thresholds": self.thresholds.__dict__.copy(),
            "life": self.life.__dict__.copy(),
            "watchdog": self.watchdog.__dict__.copy(),
            "sensor": self.sensor.__dict__.copy(),
            "solver": self.solver.__dict__.copy(),
        }

    def fingerprint(self) -> str:
        """SHA-256 of everything that determines the results (not chunk size or output place)."""
        d = self.to_dict()
        d["study"] = {k: v for k, v in d["study"].items() if k not in ("chunk_size", "output")}
        return hashlib.sha256(json.dumps(d, sort_keys=True, default=str).encode()).hexdigest()

    @classmethod
    def from_toml(cls, path: str | Path) -> Study:
        """Read a TOML study file."""
        p = Path(path)
        try:
            data = tomllib.loads(p.read_text(encoding="utf-8"))
        except FileNotFoundError as exc:
            raise ConfigError(f"study file not found: {p}") from exc
        except (tomllib.TOMLDecodeError, ValueError) as exc:  # UnicodeDecodeError is a ValueError
            raise ConfigError(f"invalid TOML in {p}: {exc}") from exc
        except RecursionError as exc:
            raise ConfigError(f"invalid TOML in {p}: arrays or tables nested too deeply") from exc
        except OSError as exc:
            raise ConfigError(f"cannot read the study file {p}: {exc.strerror or exc}") from exc
        return cls.from_dict(data)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Study:
        """Build from the TOML structure (see the example studies)."""
        _check_keys(data, {"study", "amm", "wire", "inputs", "strategies", "thresholds", "life",
                           "watchdog", "sensor", "solver"}, "")
        st = _table(data, "study", "")
        _check_keys(st, {"name", "seed", "samples", "cycles", "chunk_size", "output"}, "study.")
        seed = st.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ConfigError(f"invalid `study.seed`: {seed!r} (allowed: an integer >= 0)")
        am = _table(data, "amm", "")
        _check_keys(am, {"sds", "channels", "strands", "sampling_resistance", "lead_resistance",
                         "silicone_stiffness", "load"}, "amm.")
        ld = _table(am, "load", "amm.")
        _check_keys(ld, {"kind", "stiffness", "preload", "force"}, "amm.load.")
        kind = ld.get("kind", "bias_spring")
        if kind not in LOAD_KINDS:
            raise ConfigError(f"invalid `amm.load.kind`: {kind!r} (allowed: {', '.join(LOAD_KINDS)})")
        load = LoadSpec(kind=kind, stiffness=_num(ld, "stiffness", 500.0, "amm.load."),
                        force=_num(ld, "force", _num(ld, "preload", 0.0, "amm.load."), "amm.load."))
        amm_spec = AmmSpec(
            sds=_int(am, "sds", 4, "amm.", maximum=MAX_COUNT),
            channels=_int(am, "channels", 4, "amm.", maximum=MAX_COUNT),
            strands=_int(am, "strands", 2, "amm.", maximum=MAX_COUNT),
            sampling_resistance=_num(am, "sampling_resistance", 1.0, "amm."),
            lead_resistance=_num(am, "lead_resistance", 2.38, "amm."),
            silicone_stiffness=_num(am, "silicone_stiffness", 0.0, "amm."), load=load)
        wire = _table(data, "wire", "")
        for k in list(wire):
            if k not in parameter_names():
                raise ConfigError(f"unknown key `wire.{k}` (allowed: {', '.join(parameter_names())})")
            wire[k] = _num(wire, k, 0.0, "wire.")
        try:
            base = WireParams.table_a1().replace(**wire) if wire else WireParams.table_a1()
        except (ValueError, TypeError) as exc:
            raise ConfigError(f"invalid `wire`: {exc}") from exc
        inputs_d = data.get("inputs", {})
        if not isinstance(inputs_d, Mapping):
            raise ConfigError("invalid `inputs`: expected tables [inputs.NAME]")
        for name in inputs_d:
            if name not in input_names():
                raise ConfigError(f"unknown input `inputs.{name}` (allowed: {', '.join(input_names())})")
            if not isinstance(inputs_d[name], Mapping):
                raise ConfigError(
                    f"invalid `inputs.{name}`: {inputs_d[name]!r} (allowed: a table [inputs.{name}])")
        inputs = [Distribution.from_dict(n, d, base) for n, d in inputs_d.items()]
        strat_d = data.get("strategies", [])
        if not isinstance(strat_d, list) or not strat_d:
            raise ConfigError("missing `strategies`: add at least one [[strategies]] table")
        for i, d in enumerate(strat_d):
            if not isinstance(d, Mapping):
                raise ConfigError(f"invalid `strategies[{i}]`: {d!r} (allowed: a [[strategies]] table)")
        strategies = [strategy_from_dict(d, i) for i, d in enumerate(strat_d)]

        def sub(key: str, cls_: Any) -> Any:
            d = _table(data, key, "")
            fields = cls_.__dataclass_fields__
            _check_keys(d, set(fields), f"{key}.")
            kw: dict[str, Any] = {}
            for k, v in d.items():
                if isinstance(fields[k].default, bool):
                    if not isinstance(v, bool):
                        raise ConfigError(f"invalid `{key}.{k}`: {v!r} (allowed: true or false)")
                    kw[k] = v
                elif isinstance(fields[k].default, int):
                    kw[k] = _int(d, k, 0, f"{key}.", minimum=-1)
                else:
                    kw[k] = _num(d, k, 0.0, f"{key}.")
            return cls_(**kw)

        name, output = st.get("name", "study"), st.get("output", "")
        if not isinstance(name, str) or not name or name in (".", "..") or any(
                c in "/\\" or ord(c) < 32 for c in name):
            raise ConfigError(f"invalid `study.name`: {name!r} (allowed: a plain file name: it names "
                              "the output folder)")
        if not isinstance(output, str) or any(ord(c) < 32 for c in output):
            raise ConfigError(f"invalid `study.output`: {output!r} (allowed: a folder path)")
        samples = _int(st, "samples", 100, "study.", maximum=MAX_SAMPLES)
        chunk_size = _int(st, "chunk_size", 256, "study.", maximum=MAX_SAMPLES)
        if -(-samples // chunk_size) > MAX_CHUNKS:
            raise ConfigError(f"invalid `study.chunk_size`: {chunk_size} gives {-(-samples // chunk_size)} "
                              f"chunks of {samples} samples (allowed: at most {MAX_CHUNKS} chunks)")
        try:
            return cls(
                name=name, seed=int(seed),
                samples=samples, cycles=_int(st, "cycles", 10, "study.", maximum=MAX_CYCLES),
                chunk_size=chunk_size, output=output,
                amm=amm_spec, wire=wire, inputs=inputs, strategies=strategies,
                thresholds=sub("thresholds", Thresholds), life=sub("life", LifeLaw),
                watchdog=sub("watchdog", WatchdogSpec), sensor=sub("sensor", SensorSpec),
                solver=sub("solver", SolverSpec))
        except ParameterError as exc:
            raise ConfigError(str(exc)) from exc
