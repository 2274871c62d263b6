"""Watchdog: maximum on-time, temperature or resistance cut-off, current limit; every breach
recorded per AMM (kind, first time, peak, duration), never clipped silently.

Checked once per control period for every channel of every AMM (vectorised; `check_pieces`
checks several consecutive periods at once, with the same records):

* ``on_time``: equivalent full-power on-time, a leaky integral of the duty,
  `q <- q exp(-T/tau) + duty T`, with `tau` about the thermal time constant of a bare 0.15 mm
  wire in still air (rho c d / (4 h) = 2.0 s for Table A1 and h = 100). Breach when
  `q > max_on_time`. Holding at a few % duty keeps `q` near `duty * tau`, a runaway full-power
  drive reaches the limit after `max_on_time`. That is a bare-wire heuristic: a wire cast in
  silicone needs several times the bare duty for seconds in a healthy hold (the cast soaks the
  heat) and trips it. **Physical instead** (`overheat_temperature`, `Watchdog.with_heat_model`):
  the watchdog runs a heat model of one strand (`amm.control.JouleHeatModel`: the lumped wire
  bare, the cast's radial conduction cast, from the attached `PlantModel`) fed the commanded
  duty times the most power the set can take at the nominal supply (over the range check's
  resistance band), without latent heat; breach when the model's wire passes
  `overheat_temperature`. The longest on-time is then the time the wire would take to reach
  that temperature at the commanded power: at full power and 12 V, 0.24 s bare and 7.2 s cast
  in the paper's Ecoflex sheet for 150 C (`JouleHeatModel.time_to`).
* ``temperature``: the hottest strand of a channel above `temperature_limit` (C). Only a
  simulation can do this (true state); hardware would need a thermocouple (paper Fig. 14).
* ``resistance``: what hardware can do. The set resistance is computed from the measured sampling
  voltage and smoothed (EMA, `resistance_filter` s). Once it has dropped `resistance_arm_drop`
  below its cold value (the set has transformed), a rise of `resistance_rise` above its running
  minimum means the austenite is heating past the finish (positive temperature coefficient).
  Its cold value and minimum belong to one heating: after the switches were open (a cool-down)
  `rearm` clears them, or a cooled wire would read as a rise over the last heating's minimum.
  A rise counts only while the channel is driven at `resistance_min_duty` or more: at a holding
  duty the loop and 2 mV of ADC noise move the filtered resistance a few 0.1 % about its
  minimum (the default tripped fault-free holds at eps_c = 0.2), and a wire cannot run away
  there faster than the on-time and plausibility checks see; a runaway is a full drive.
* ``current``: measured current `V_samp / R_samp` above `current_limit` (A).

Sensor checks (`FAULT_KINDS`, recorded apart from the limit breaches: `faults()`): they ask
whether the reading can be trusted, from the circuit and the wire's heat balance (`PlantModel`,
attached by the `ClosedLoop`), and cut the channel when it cannot:

* ``missing``: a reading was expected (the switch was on long enough) but is not a number
  (NaN or dropped samples); a leaky count of the missing time over `missing_window`, breach
  above `missing_limit` s (isolated dropouts are tolerated: the controller keeps its last duty).
* ``out_of_range``: the reading implies a set resistance outside `1 -/+ range_margin` of its
  cold value (a healthy unloaded wire reads -16 % .. +5 % of it from -40 to 400 C, its austenite
  shorter by `eps_r`: docs/model.md, Resistance), clipped to the ADC's range, for `range_samples` readings
  in a row: 0 V, a stuck or open input, a short to the rail, a large offset or drift.
* ``noise``: the scatter of the readings `sqrt(mean(d2^2) / 6)` from their second differences
  `d2` (mean over `noise_window`; a smooth trend adds only its curvature) above `noise_limit`
  V rms: ten times the 2 mV of the paper's board; a jump (a reading that breaks away) counts too.
* ``implausible``: energy against resistance. A lower bound of the channel's temperature is
  integrated from the delivered electrical energy alone (commanded duty, nominal supply, the
  set's power at the least favourable resistance of the band) with `implausible_h_factor` times
  the design heat loss; once that bound, less the latent heat, is `implausible_margin` K above
  `A_f`, every healthy wire has transformed and its set resistance has dropped; a filtered
  reading that has not dropped `implausible_drop` below the cold value (a reading that does not
  move while heating, a moderate offset or drift the range check lets through) is a fault.

`enforce=False` records breaches without acting (the watchdog "switched off"); with
`enforce=True` a breaching channel is latched off until `clear()`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._core import Sheath, WireParams
from ..errors import ParameterError
from ._thermal import JouleHeatModel

KINDS = ("on_time", "temperature", "resistance", "current")
#: Highest wire temperature a controller may let a sensor fault cause, C (the fault matrix's
#: bound; docs/reliability.md): the ageing threshold the Monte Carlo studies use
#: (`amm.montecarlo.Thresholds.ageing_temperature`), above which NiTi's transformation
#: temperatures shift with the time spent there.
SAFE_TEMPERATURE = 150.0
#: Default half-width of the range check's band of set resistances, relative to the cold value.
RESISTANCE_BAND = 0.25
#: Kinds of the sensor checks (records of `Watchdog.faults`).
SENSOR_CHECKS = ("missing", "out_of_range", "noise", "implausible")


@dataclass(frozen=True)
class PlantModel:
    """What the watchdog knows of the hardware it guards, per channel `(n_amms, channels)` or
    scalar: the set's cold resistance with its lead (`cold_resistance`, ohm; on hardware measured
    at commissioning) and the wires' part of it (`wire_resistance`), the `sampling_resistance`
    (ohm), the ADC's `full_scale` (V at the resistor), and the design values of the channel's
    strands: total `heat_capacity` (J/K), `surface` (m^2), `h` (W/m^2/K), `ambient` (C), `a_f`
    (C) and the latent heat as a temperature `latent_kelvin` (K). For the on-time check's heat
    model (`Watchdog.overheat_temperature`): the strands' `wire` parameters, their `sheath`
    (None: bare) and the `strands` per set."""

    cold_resistance: Any
    wire_resistance: Any
    sampling_resistance: float
    full_scale: float
    heat_capacity: float
    surface: float
    h: float
    ambient: float
    a_f: float
    latent_kelvin: float
    wire: WireParams | None = None
    sheath: Sheath | None = None
    strands: int = 1


@dataclass(frozen=True)
class Breach:
    """One breach of one kind by one AMM: first time, peak of the monitored quantity (s of
    on-time, C, relative resistance rise, A) and total time in breach (s)."""

    amm: int
    kind: str
    first_time: float
    peak: float
    duration: float


@dataclass
class Watchdog:
    """Safety monitor of a closed loop (see the module docstring); `None` switches a check off."""

    enforce: bool = True
    max_on_time: float | None = 0.4
    on_time_tau: float = 2.0
    overheat_temperature: float | None = None
    temperature_limit: float | None = None
    resistance_rise: float | None = 0.002
    resistance_arm_drop: float = 0.05
    resistance_filter: float = 5e-3
    resistance_min_duty: float = 0.3
    current_limit: float | None = 1.6
    missing_limit: float | None = 3e-3
    missing_window: float = 0.02
    range_margin: float | None = RESISTANCE_BAND
    range_samples: int = 1
    noise_limit: float | None = 0.02
    noise_window: float = 0.02
    implausible_margin: float | None = 10.0
    implausible_h_factor: float = 1.25
    implausible_drop: float = 0.01
    plant: PlantModel | None = field(default=None, repr=False)
    tripped: NDArray[np.bool_] = field(default_factory=lambda: np.zeros((0, 0), dtype=bool), repr=False)

    def __post_init__(self) -> None:
        def number(v: object) -> bool:
            return isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool)

        limits = {
            "max_on_time": "> 0 s",
            "temperature_limit": "finite C",
            "resistance_rise": "> 0",
            "current_limit": "> 0 A",
            "missing_limit": "> 0 s",
            "range_margin": "> 0",
            "noise_limit": "> 0 V",
            "implausible_margin": "finite K",
            "overheat_temperature": "finite C",
        }
        for name, allowed in limits.items():
            v = getattr(self, name)
            if v is None:
                continue
            signed = name in ("temperature_limit", "implausible_margin", "overheat_temperature")
            if not (number(v) and np.isfinite(v) and (signed or v > 0)):
                raise ParameterError(f"invalid `{name}`: {v!r} (allowed: {allowed}, or None for no check)")
        for name in (
            "on_time_tau",
            "resistance_filter",
            "missing_window",
            "noise_window",
            "implausible_h_factor",
        ):
            v = getattr(self, name)
            if not (number(v) and np.isfinite(v) and v > 0):
                raise ParameterError(f"invalid `{name}`: {v!r} (allowed: finite and > 0)")
        for name in ("resistance_arm_drop", "implausible_drop", "resistance_min_duty"):
            v = getattr(self, name)
            if not (number(v) and 0 <= v < 1):
                raise ParameterError(f"invalid `{name}`: {v!r} (allowed: 0 <= {name} < 1)")
        n = self.range_samples
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise ParameterError(f"invalid `range_samples`: {n!r} (allowed: an integer >= 1)")
        if self.overheat_temperature is not None and self.max_on_time is not None:
            raise ParameterError(
                f"invalid `max_on_time`: {self.max_on_time!r} with `overheat_temperature` "
                f"{self.overheat_temperature!r} (allowed: None; the on-time check is either the "
                "leaky integral or the heat model, e.g. Watchdog.with_heat_model())",
                field="max_on_time",
                value=self.max_on_time,
                allowed="None with overheat_temperature",
            )
        drop = self.resistance_arm_drop
        if not (number(drop) and 0 <= drop < 1):
            raise ParameterError(f"invalid `resistance_arm_drop`: {drop!r} (allowed: 0 <= drop < 1)")

    @staticmethod
    def off() -> Watchdog:
        """A watchdog that only records (no cut-offs enforced)."""
        return Watchdog(enforce=False)

    @staticmethod
    def with_heat_model(overheat_temperature: float = SAFE_TEMPERATURE, **changes: Any) -> Watchdog:
        """The default watchdog with its on-time check physical (module docstring): the heat
        model of the attached plant, bare or cast, breaching at `overheat_temperature` (C; default
        `SAFE_TEMPERATURE`); `changes` set any other field."""
        return Watchdog(max_on_time=None, overheat_temperature=overheat_temperature, **changes)

    @property
    def heat_temperature(self) -> NDArray[np.float64] | None:
        """The on-time check's heat model: its wire temperature per channel `(n_amms, channels)`,
        C (None without `overheat_temperature`, or before the first check)."""
        heat = getattr(self, "_heat", None)
        return None if heat is None else heat.wire.copy()

    @property
    def heat_peak(self) -> NDArray[np.float64] | None:
        """The heat model's highest wire temperature per channel since `reset`, C (None as
        `heat_temperature`)."""
        return None if getattr(self, "_heat", None) is None else self._heat_peak.copy()

    def reset(self, n_amms: int, channels: int) -> None:
        """Clear every state and record for `n_amms` AMMs of `channels` channels."""
        shape = (n_amms, channels)
        self.tripped = np.zeros(shape, dtype=bool)
        self._q = np.zeros(shape)
        self._r_filt = np.full(shape, np.nan)
        self._r_cold = np.full(shape, np.nan)
        self._r_min = np.full(shape, np.inf)
        self._armed = np.zeros(shape, dtype=bool)
        k = len(KINDS)
        self.first_time = np.full((n_amms, k), np.nan)
        self.peak = np.full((n_amms, k), -np.inf)
        self.duration = np.zeros((n_amms, k))
        self.trip_time = np.full(shape, np.nan)
        kf = len(SENSOR_CHECKS)
        self.fault_first_time = np.full((n_amms, kf), np.nan)
        self.fault_peak = np.full((n_amms, kf), -np.inf)
        self.fault_duration = np.zeros((n_amms, kf))
        self._missing = np.zeros(shape)
        self._out_run = np.zeros(shape, dtype=np.int64)
        self._v_last = np.full(shape, np.nan)
        self._v_last2 = np.full(shape, np.nan)
        self._dv2 = np.zeros(shape)
        self._t_low = np.full(shape, np.nan if self.plant is None else self.plant.ambient)
        self._heat: JouleHeatModel | None = None

    def attach(self, plant: PlantModel | None) -> None:
        """The hardware model of the sensor checks that need one (range, implausible); the
        `ClosedLoop` attaches its own. Kept by `reset` and `rearm`."""
        self.plant = plant
        if plant is not None and hasattr(self, "_t_low"):
            # attached after `reset`: the energy bound starts from the ambient
            self._t_low = np.where(np.isnan(self._t_low), plant.ambient, self._t_low)

    def rearm(self, idle: float = 0.0) -> None:
        """Start a new heating after the switches were open for `idle` s: the resistance
        check's references (cold value, running minimum, armed state, filter) belong to one
        heating and are cleared, since a wire that has cooled reads higher than the hot minimum
        of the last heating without any fault; the on-time integral decays over the idle time.
        Records and latched channels are kept."""
        if not hasattr(self, "_q"):
            raise ParameterError(
                "invalid call: `rearm` before `reset` (allowed: after reset(n_amms, channels))",
                field="rearm",
                value=None,
                allowed="after reset",
            )
        self._q = self._q * np.exp(-max(0.0, idle) / self.on_time_tau)
        if self._heat is not None:
            self._heat.step(0.0, max(0.0, idle))
        self._r_filt = np.full(self.tripped.shape, np.nan)
        self._r_cold = np.full(self.tripped.shape, np.nan)
        self._r_min = np.full(self.tripped.shape, np.inf)
        self._armed = np.zeros(self.tripped.shape, dtype=bool)
        self._missing = self._missing * np.exp(-max(0.0, idle) / self.missing_window)
        self._out_run[:] = 0
        self._v_last = np.full(self.tripped.shape, np.nan)
        self._v_last2 = np.full(self.tripped.shape, np.nan)
        self._dv2[:] = 0.0
        if self.plant is not None:
            p = self.plant
            tau = p.heat_capacity / (self.implausible_h_factor * p.h * p.surface)
            self._t_low = p.ambient + (self._t_low - p.ambient) * np.exp(-max(0.0, idle) / tau)

    def clear(self) -> None:
        """Release latched channels (records are kept)."""
        self.tripped[:] = False

    def gate(self, duty: NDArray[np.float64]) -> NDArray[np.float64]:
        """The duty with latched channels forced off (when enforcing)."""
        if not self.enforce:
            return duty
        return np.where(self.tripped, 0.0, duty)

    def check(
        self,
        t: float,
        period: float,
        duty: NDArray[np.float64],
        measured_voltage: NDArray[np.float64],
        sampling_resistance: float,
        supply_voltage: float,
        channel_temperature: NDArray[np.float64] | None,
        *,
        valid: NDArray[np.bool_] | None = None,
    ) -> None:
        """Update the monitors with one period's duty and measurement (and, for the temperature
        check, the true hottest-strand temperature per channel). `valid`: where a reading was
        expected (the switch was on long enough; default: where the duty is > 0)."""
        self.check_pieces(
            [t],
            period,
            np.asarray(duty)[None],
            np.asarray(measured_voltage)[None],
            sampling_resistance,
            supply_voltage,
            None if channel_temperature is None else np.asarray(channel_temperature)[None],
            valid=None if valid is None else np.asarray(valid)[None],
        )

    def check_pieces(
        self,
        times: Sequence[float],
        period: float,
        duty: NDArray[np.float64],
        measured_voltage: NDArray[np.float64],
        sampling_resistance: float,
        supply_voltage: float,
        channel_temperature: NDArray[np.float64] | None,
        *,
        valid: NDArray[np.bool_] | None = None,
    ) -> None:
        """`check` of `k` consecutive periods of length `period` ending at `times`, with arrays
        `(k, n_amms, channels)` (`duty` broadcastable to that): the same monitors and records
        as `check` called for each period in turn. Only the recurrences step through the
        periods; the rest is one array operation for all of them. A channel latched in one
        period is not gated in the later ones here: the caller passes several periods only
        when nothing can cut the drive meanwhile (not enforcing)."""
        v = np.asarray(measured_voltage, dtype=float)
        shape = v.shape
        duty = np.broadcast_to(np.asarray(duty, dtype=float), shape)
        times_a = np.asarray(times, dtype=float)
        conds: list[tuple[int, NDArray[np.bool_], NDArray[np.float64]]] = []
        if self.overheat_temperature is None:
            decay = np.exp(-period / self.on_time_tau)
            q = np.empty(shape)
            for j in range(len(v)):
                self._q = self._q * decay + duty[j] * period
                q[j] = self._q
            if self.max_on_time is not None:
                conds.append((0, q > self.max_on_time, q))
        else:
            hot = self._heat_model(period, duty, supply_voltage)
            conds.append((0, hot > self.overheat_temperature, hot))
        if self.temperature_limit is not None and channel_temperature is not None:
            conds.append((1, channel_temperature > self.temperature_limit, channel_temperature))
        ok = np.isfinite(v) & (v > 0)
        # the filtered set resistance: the resistance check's and the plausibility check's
        with np.errstate(divide="ignore", invalid="ignore"):
            r = sampling_resistance * (supply_voltage / v - 1.0)
        r_filt, armed, r_min = self._filter_resistance(r, ok, period)
        if self.resistance_rise is not None:
            driven = duty >= self.resistance_min_duty
            rise = np.where(armed & ok & driven, r_filt / r_min - 1.0, 0.0)
            conds.append((2, rise > self.resistance_rise, rise))
        if self.current_limit is not None:
            current = np.where(ok, v / sampling_resistance, 0.0)
            conds.append((3, current > self.current_limit, current))
        trips = self._record(times_a, period, conds, self.first_time, self.peak, self.duration)
        expected = np.asarray(duty > 0 if valid is None else valid, dtype=bool)
        sensor = self._sensor_checks(period, duty, v, expected, supply_voltage, r_filt)
        faults = (self.fault_first_time, self.fault_peak, self.fault_duration)
        trips = np.minimum(trips, self._record(times_a, period, sensor, *faults))
        if self.enforce:
            hit = np.isfinite(trips)
            self.trip_time = np.where(hit & ~self.tripped, trips, self.trip_time)
            self.tripped |= hit

    def _heat_model(
        self, period: float, duty: NDArray[np.float64], supply_voltage: float
    ) -> NDArray[np.float64]:
        """The on-time check's heat model (module docstring) through `k` periods of `duty`
        `(k, n_amms, channels)`: the model's wire temperature after each, C."""
        plant = self.plant
        if plant is None or plant.wire is None:
            raise ParameterError(
                "invalid watchdog: `overheat_temperature` needs the plant's wires (allowed: a "
                "PlantModel with `wire`, as a ClosedLoop attaches)",
                field="overheat_temperature",
                value=self.overheat_temperature,
                allowed="a plant model with wire parameters",
            )
        if self._heat is None:
            self._heat = JouleHeatModel(plant.wire, plant.sheath, self.tripped.shape)
            self._heat_peak = self._heat.wire
        rs, r0 = plant.sampling_resistance, np.asarray(plant.cold_resistance)
        rw = np.asarray(plant.wire_resistance)
        lead = r0 - rw
        # the most power a set takes over the range check's band (largest where f rw = lead + rs);
        # without the check, over the default band (a healthy austenite reads about 14 % below
        # the cold martensite of Table A1)
        m = self.range_margin if self.range_margin is not None else RESISTANCE_BAND
        lo, hi = 1.0 - m, 1.0 + m
        fs = (np.full(rw.shape, lo), np.full(rw.shape, hi), np.clip((lead + rs) / rw, lo, hi))
        power = np.maximum.reduce([supply_voltage**2 * f * rw / (f * rw + lead + rs) ** 2 for f in fs])
        per_strand = power / plant.strands
        hot = np.empty(duty.shape)
        for j in range(len(duty)):
            self._heat.step(duty[j] * per_strand, period)
            hot[j] = self._heat.wire
        self._heat_peak = np.maximum(self._heat_peak, hot.max(axis=0))
        return hot

    def _filter_resistance(
        self, r: NDArray[np.float64], ok: NDArray[np.bool_], period: float
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_], NDArray[np.float64]]:
        """Step the filtered set resistance (EMA over `resistance_filter`), and for the
        resistance check its cold value, armed state and running minimum, through the readings
        `r` (valid where `ok`); their values after each reading `(k, n_amms, channels)`."""
        a = 1.0 - np.exp(-period / self.resistance_filter)
        rising = self.resistance_rise is not None
        r_filt, armed, r_min = np.empty(r.shape), np.empty(r.shape, dtype=bool), np.empty(r.shape)
        for j in range(len(r)):
            first = ok[j] & ~np.isfinite(self._r_filt)
            self._r_filt = np.where(
                first, r[j], np.where(ok[j], self._r_filt + a * (r[j] - self._r_filt), self._r_filt)
            )
            r_filt[j] = self._r_filt
            if rising:
                self._r_cold = np.where(first, r[j], self._r_cold)
                self._armed |= ok[j] & (self._r_filt < (1.0 - self.resistance_arm_drop) * self._r_cold)
                lower = np.minimum(self._r_min, self._r_filt)
                self._r_min = np.where(self._armed & ok[j], lower, self._r_min)
                armed[j], r_min[j] = self._armed, self._r_min
        return r_filt, armed, r_min

    def _sensor_checks(
        self,
        period: float,
        duty: NDArray[np.float64],
        v: NDArray[np.float64],
        expected: NDArray[np.bool_],
        supply_voltage: float,
        r_filt: NDArray[np.float64],
    ) -> list[tuple[int, NDArray[np.bool_], NDArray[np.float64]]]:
        """The sensor checks of the module docstring through `k` readings `(k, n_amms,
        channels)`: (kind index, breach, monitored value), each `(k, n_amms, channels)`."""
        conds: list[tuple[int, NDArray[np.bool_], NDArray[np.float64]]] = []
        k = len(v)
        finite = expected & np.isfinite(v)
        missing_decay = np.exp(-period / self.missing_window)
        missing = np.empty(v.shape)
        for j in range(k):
            self._missing = self._missing * missing_decay + np.where(expected[j] & ~finite[j], period, 0.0)
            missing[j] = self._missing
        if self.missing_limit is not None:
            conds.append((0, missing > self.missing_limit, missing))
        plant = self.plant
        if plant is not None and self.range_margin is not None:
            rs, r0 = plant.sampling_resistance, np.asarray(plant.cold_resistance)
            lo = supply_voltage * rs / ((1.0 + self.range_margin) * r0 + rs)
            hi = supply_voltage * rs / ((1.0 - self.range_margin) * r0 + rs)
            fs = plant.full_scale
            out = finite & ((v < np.minimum(lo, fs)) | (v > np.minimum(hi, fs)))
            out_run = np.empty(v.shape, dtype=np.int64)
            for j in range(k):
                self._out_run = np.where(out[j], self._out_run + 1, np.where(finite[j], 0, self._out_run))
                out_run[j] = self._out_run
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.where(finite, rs * (supply_voltage / v - 1.0) / r0, np.nan)
            departure = np.abs(np.nan_to_num(ratio, posinf=1e9) - 1.0)
            conds.append((1, out_run >= self.range_samples, departure))
        # second differences: white noise of rms s gives mean(d2^2) = 6 s^2, a trend only its curvature
        a = 1.0 - np.exp(-period / self.noise_window)
        dv2 = np.empty(v.shape)
        for j in range(k):
            both = finite[j] & np.isfinite(self._v_last) & np.isfinite(self._v_last2)
            d2 = v[j] - 2.0 * self._v_last + self._v_last2
            self._dv2 = np.where(both, self._dv2 + a * (d2**2 - self._dv2), self._dv2)
            self._v_last2 = np.where(finite[j], self._v_last, self._v_last2)
            self._v_last = np.where(finite[j], v[j], self._v_last)
            dv2[j] = self._dv2
        if self.noise_limit is not None:
            rms = np.sqrt(dv2 / 6.0)
            conds.append((2, rms > self.noise_limit, rms))
        if plant is not None and self.implausible_margin is not None:
            conds.append(
                (3, *self._implausible(period, duty, supply_voltage, plant, self.implausible_margin, r_filt))
            )
        return conds

    def _implausible(
        self,
        period: float,
        duty: NDArray[np.float64],
        supply_voltage: float,
        plant: PlantModel,
        margin: float,
        r_filt: NDArray[np.float64],
    ) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
        """Energy against resistance: the lower bound of the temperature (module docstring)
        and whether the filtered set resistance `r_filt` has dropped since it passed `A_f`,
        through `k` periods of `duty` `(k, n_amms, channels)`."""
        rs, r0 = plant.sampling_resistance, np.asarray(plant.cold_resistance)
        rw = np.asarray(plant.wire_resistance)
        lead = r0 - rw
        # the wires' power is least at an end of the resistance band
        band = (1.0 - self.range_margin if self.range_margin else 0.9, 1.0)
        power = np.minimum(*(supply_voltage**2 * f * rw / (f * rw + lead + rs) ** 2 for f in band))
        loss = self.implausible_h_factor * plant.h * plant.surface
        t_inf = plant.ambient + duty * power / loss
        decay = np.exp(-period / (plant.heat_capacity / loss))
        t_low = np.empty(t_inf.shape)
        for j in range(len(t_inf)):
            self._t_low = t_inf[j] + (self._t_low - t_inf[j]) * decay
            t_low[j] = self._t_low
        excess = t_low - plant.latent_kelvin - (plant.a_f + margin)
        not_dropped = np.isfinite(r_filt) & (r_filt > (1.0 - self.implausible_drop) * r0)
        return (excess > 0) & not_dropped, np.where(not_dropped, excess, -np.inf)

    def _record(
        self,
        times: NDArray[np.float64],
        period: float,
        conds: list[tuple[int, NDArray[np.bool_], NDArray[np.float64]]],
        first_time: NDArray[np.float64],
        peak: NDArray[np.float64],
        duration: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """Book the breaches `conds` of `k` periods ending at `times`; returns per channel the
        first time one of them breached (inf: none), for the latch."""
        first_cut = np.full(conds[0][1].shape[1:] if conds else self.tripped.shape, np.inf)
        for k, cond, value in conds:
            any_amm = cond.any(axis=2)
            hit = any_amm.any(axis=0)
            first_time[:, k] = np.where(
                hit & np.isnan(first_time[:, k]), times[any_amm.argmax(axis=0)], first_time[:, k]
            )
            peak[:, k] = np.maximum(peak[:, k], np.where(cond, value, -np.inf).max(axis=(0, 2)))
            # the time in breach in the order `check` would add it, period by period
            steps = np.concatenate([duration[None, :, k], np.where(any_amm, period, 0.0)])
            duration[:, k] = np.add.accumulate(steps, axis=0)[-1]
            if self.enforce:
                cut = np.where(cond.any(axis=0), times[cond.argmax(axis=0)], np.inf)
                first_cut = np.minimum(first_cut, cut)
        return first_cut

    def breached(self, kind: str | None = None) -> NDArray[np.bool_]:
        """Per AMM: whether any limit breach (or the given kind: a limit of `KINDS` or a sensor
        check of `SENSOR_CHECKS`) occurred."""
        if kind is None:
            ft = self.first_time
        elif kind in SENSOR_CHECKS:
            ft = self.fault_first_time[:, [SENSOR_CHECKS.index(kind)]]
        elif kind in KINDS:
            ft = self.first_time[:, [KINDS.index(kind)]]
        else:
            raise ParameterError(
                f"invalid `kind`: {kind!r} (allowed: {', '.join(KINDS + SENSOR_CHECKS)})",
                field="kind",
                value=kind,
                allowed=", ".join(KINDS + SENSOR_CHECKS),
            )
        return np.isfinite(ft).any(axis=1)

    def faulted(self) -> NDArray[np.bool_]:
        """Per AMM: whether any sensor check found a fault."""
        return np.isfinite(self.fault_first_time).any(axis=1)

    def faults(self) -> list[Breach]:
        """Every sensor fault as a record (one per AMM and check that found one; `peak`: the
        monitored quantity: s of missing readings, relative resistance departure, V rms, K
        above the implausibility bound)."""
        return _records(SENSOR_CHECKS, self.fault_first_time, self.fault_peak, self.fault_duration)

    def breaches(self) -> list[Breach]:
        """Every breach as a record (one per AMM and kind that occurred)."""
        return _records(KINDS, self.first_time, self.peak, self.duration)


def _records(
    names: Sequence[str], first: NDArray[np.float64], peak: NDArray[np.float64], duration: NDArray[np.float64]
) -> list[Breach]:
    """One `Breach` per (AMM, kind) whose first time is set, from the per-kind arrays."""
    amms, kinds = np.nonzero(np.isfinite(first))
    return [
        Breach(int(a), names[int(k)], float(first[a, k]), float(peak[a, k]), float(duration[a, k]))
        for a, k in zip(amms, kinds, strict=True)
    ]
