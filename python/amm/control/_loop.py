"""The closed-loop stepper: one control period for every AMM of an ensemble, and runs of them.

`ClosedLoop.step` is the one place where a period happens, in these stages:

1. **duty**: the controller turns the last measurement into duties `(n_amms, channels)` (or
   the caller gives the duty itself), quantised to the PWM timer (`quantise=True`);
2. **filter**: the loop's `duty_filter` hook, e.g. the ankle's thermal ceiling;
3. **gate**: the watchdog forces latched channels off;
4. **advance**: the core advances all AMMs by the period, in `pieces` equal sub-periods;
5. **sample**: after each piece the sensor reads every channel's sampling voltage;
6. **check**: the watchdog checks the reading (the safety checks live here and only here),
   and re-gates the duty, so a channel that trips is off for the rest of the same period.

When nothing can act between the pieces of a period (no `on_sample` callback, and no watchdog
that latches: none, or `enforce=False`), stages 5 and 6 run once after the last piece for all
of them (`SamplingVoltageSensor.sample_pieces`, `Watchdog.check_pieces`): the same readings and
records, in a few array operations per period instead of per piece. `step(readouts=...)`
keeps bank readouts at every piece's end for the caller (the Monte Carlo runner's accounting).

`ClosedLoop.run` repeats `step` for a duration and records; the ankle's hold
(`amm.ankle.hold_angles`) and the Monte Carlo runner (`amm.montecarlo`) step it themselves.
The number of Python calls per period does not depend on the number of AMMs.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import entries, positive, whole_number
from .._core import WireBank
from ..errors import ParameterError
from ..matrix import AMM
from ._controllers import Controller, Measurement
from ._sensor import SamplingVoltageSensor
from ._watchdog import PlantModel, Watchdog

#: Quantities `ClosedLoop.run` can record every `record_every` periods.
RECORDABLE = (
    "duty",
    "voltage",
    "true_voltage",
    "temperature",
    "martensite_fraction",
    "resistance_ratio",
    "displacement",
    "force",
)
#: `WireBank` readouts `ClosedLoop.step` can keep at the end of every piece (`readouts=`).
READOUTS = (
    "temperature",
    "martensite_fraction",
    "strain",
    "stress",
    "plastic_strain",
    "resistance",
    "contraction",
    "peak_temperature",
    "energy_electrical",
    "energy_lost",
    "energy_latent",
    "sds_contraction",
    "displacement",
    "force",
    "channel_resistance",
)
MAX_RECORDED_VALUES = 2e9  # 16 GB of float64
DEFAULT_RECORD = ("duty", "voltage", "true_voltage", "temperature", "martensite_fraction", "displacement")

#: A duty-filter hook: the quantised duty `(n_amms, channels)` in, the duty to apply out.
DutyFilter = Callable[[NDArray[np.float64]], NDArray[np.float64]]


@dataclass(frozen=True)
class Sample:
    """One sensor reading inside a control period: the piece that ended at `time` (s) lasted
    `duration` (s) at `duty` (after filter and gate); `measurement` is the ADC reading and
    `true_voltage` the switch-closed sampling voltage at the piece's end (V)."""

    time: float
    duration: float
    duty: NDArray[np.float64]
    measurement: Measurement
    true_voltage: NDArray[np.float64]


@dataclass(frozen=True)
class Period:
    """What one control period produced: its `samples` (one per piece, in time order), and the
    bank `readouts` asked of `ClosedLoop.step` at the end of every piece, stacked
    `(pieces, ...)`."""

    samples: tuple[Sample, ...]
    readouts: dict[str, NDArray[Any]] = field(default_factory=dict)

    @property
    def time(self) -> float:
        """End of the period, s."""
        return self.samples[-1].time

    @property
    def duty(self) -> NDArray[np.float64]:
        """Duty applied over the period's last piece (a channel latched during the period is
        off here)."""
        return self.samples[-1].duty

    @property
    def measurement(self) -> Measurement:
        """The period's last reading (what the controller sees next)."""
        return self.samples[-1].measurement

    @property
    def true_voltage(self) -> NDArray[np.float64]:
        """Switch-closed sampling voltage at the end of the period, V."""
        return self.samples[-1].true_voltage


@dataclass
class LoopResult:
    """Records of a closed-loop run. Channel arrays have shape `(samples, n_amms, channels)`:
    `temperature` is the hottest strand of each channel (C), `martensite_fraction` the mean
    over its strands, `resistance_ratio` the set resistance over its cold value; `displacement`
    and `force` are per chain `(samples, n_amms, chains)`."""

    time: NDArray[np.float64]
    data: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    peak_temperature: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    watchdog: Watchdog | None = None
    periods: int = 0

    def __getattr__(self, name: str) -> Any:
        data = self.__dict__.get("data", {})
        if name in data:
            return data[name]
        raise AttributeError(f"LoopResult has no field {name!r}; fields: {', '.join(sorted(data))}")


@dataclass
class ClosedLoop:
    """An ensemble of AMMs with their sensor, drive and (optional) watchdog, stepped one
    control period at a time (`step`) or for a duration (`run`).

    `bank` is a `WireBank` built by `amm.build(n_amms, ...)`; `amm_ids` name the AMMs for the
    counter-based sensor noise (default `0..n_amms-1`; give `[k]` to rerun AMM `k` alone).
    `sample_index` counts the sensor's readings (the noise's second key). The core's
    integrator: `method` with `dt` (RK4 step) or `rtol`, `atol`, `h_max` (adaptive), on
    `threads`. `quantise=False` skips the rounding to the PWM timer (the duty goes to the
    filter as commanded); `duty_filter` is applied before the watchdog's gate.
    """

    amm: AMM
    bank: WireBank
    sensor: SamplingVoltageSensor = field(default_factory=SamplingVoltageSensor)
    watchdog: Watchdog | None = None
    amm_ids: NDArray[np.int64] | None = None
    method: str = "rk4"
    dt: float = 1e-4
    sample_index: int = 0
    rtol: float = 1e-6
    atol: float = 1e-6
    h_max: float | None = None
    threads: int | None = None
    quantise: bool = True
    duty_filter: DutyFilter | None = None

    def __post_init__(self) -> None:
        n = int(self.bank.n_systems)
        self.amm_ids = (
            np.arange(n, dtype=np.int64) if self.amm_ids is None else np.asarray(self.amm_ids, np.int64)
        )
        if self.amm_ids.shape != (n,):
            raise ParameterError(
                f"invalid `amm_ids`: shape {self.amm_ids.shape} (allowed: ({n},))",
                field="amm_ids",
                value=self.amm_ids.shape,
                allowed=f"shape ({n},)",
            )
        self.shape = (n, int(self.bank.channels_per_system))
        self._cold_set = np.asarray(self.bank.channel_resistance) + np.asarray(self.bank.lead_resistance)
        if self.watchdog is not None:
            self.watchdog.attach(self.plant_model())
            self.watchdog.reset(*self.shape)
        #: The loop's clock, s: the end of the last step (the bank's time when it was made).
        self.time = float(np.asarray(self.bank.time)[0])
        #: The last reading (`None` before the first one, or after `begin`).
        self.measurement: Measurement | None = None
        self._v_prev: NDArray[np.float64] | None = None

    def plant_model(self) -> PlantModel:
        """What the watchdog's sensor checks know of the hardware: the sets' cold resistances
        (the bank's at the loop's start) and the design values of the AMM's wires."""
        p, strands = self.amm.params, self.amm.strands_per_channel
        heat_capacity = strands * p.density * p.specific_heat * np.pi * p.diameter**2 / 4 * p.length
        surface, h = strands * np.pi * p.diameter * p.length, p.h0
        sheath = self.amm.sheath
        if sheath is not None:
            # cast: the energy check's lower bound of the wire's temperature is the cell's mean (the
            # wire is its hottest node while it heats): all of the cell's heat capacity, losing
            # through the sheet's faces only (docs/physics.md, "Holding on the cast")
            r_c = sheath.cell_radius
            cell = sheath.density * sheath.specific_heat * np.pi * (r_c**2 - (p.diameter / 2) ** 2) * p.length
            heat_capacity += strands * cell
            surface, h = strands * sheath.outer_area_ratio * 2 * np.pi * r_c * p.length, sheath.outer_h
        return PlantModel(
            cold_resistance=self._cold_set,
            wire_resistance=np.asarray(self.bank.channel_resistance, dtype=float).copy(),
            sampling_resistance=self.amm.drive.sampling_resistance,
            full_scale=self.sensor.full_scale,
            heat_capacity=heat_capacity,
            surface=surface,
            h=h,
            ambient=p.ambient_temperature,
            a_f=p.a_f,
            latent_kelvin=p.latent_heat / p.specific_heat,
            wire=p,
            sheath=sheath,
            strands=strands,
        )

    @property
    def n_amms(self) -> int:
        """AMMs in the ensemble."""
        return self.shape[0]

    def channel_temperature(self) -> NDArray[np.float64]:
        """Hottest strand of every channel, C (true state)."""
        return self.amm_view(self.bank.temperature).max(axis=2)

    def amm_view(self, per_wire: ArrayLike) -> NDArray[np.float64]:
        """Per-wire array as `(n_amms, channels, strands)`."""
        a = np.asarray(per_wire, dtype=float)
        return a.reshape(self.shape[0], self.shape[1], -1)

    # ----- one control period ---------------------------------------------------------------
    def begin(self, time: float | None = None) -> None:
        """Start a new series of steps: the controller has no measurement yet and the next step
        reads the switch-closed sampling voltage afresh (the switches were open, or the bank was
        advanced outside the loop). `time` sets the loop's clock (default: the bank's time)."""
        self.time = float(np.asarray(self.bank.time)[0]) if time is None else float(time)
        self.measurement = None
        self._v_prev = None

    def idle(self, duration: float, **advance: Any) -> None:
        """Every switch open for `duration` s (the core advances without drive, `advance` are
        `WireBank.advance` options): nothing is measured, and the watchdog's per-heating
        references are re-armed (`Watchdog.rearm`) because the wire has cooled meanwhile."""
        if duration > 0:
            self.bank.advance(duration, **advance)
        self.begin()
        if self.watchdog is not None:
            self.watchdog.rearm(duration)

    def step(
        self,
        controller: Controller | ArrayLike,
        *,
        period: float | None = None,
        pieces: int = 1,
        supply_voltage: ArrayLike | None = None,
        nominal_voltage: float | None = None,
        dt: float | None = None,
        on_sample: Callable[[Sample], None] | None = None,
        readouts: Sequence[str] = (),
    ) -> Period:
        """One control period: duty, filter, gate, advance, sample, check (module docstring).

        `controller` is a `Controller` (asked for its duty with the last measurement) or the
        duty itself, broadcast to `(n_amms, channels)`. `period` defaults to the drive's PWM
        period; `pieces` splits it into equal sub-periods, each sampled and checked, with
        `on_sample(sample)` called after each (a breach latches the channel for the rest of
        the period). `supply_voltage` (default: the drive's; per AMM or channel allowed)
        drives the channels and the sampling voltage; `nominal_voltage` is the supply the
        controller believes, for the watchdog's resistance estimate (default: the drive's).
        `dt` overrides the loop's RK4 step for this period. `readouts` names `WireBank`
        readouts (of `READOUTS`, e.g. ``"temperature"``) to keep at the end of every piece, in
        `Period.readouts`."""
        entries("readouts", readouts, READOUTS)
        drive = self.amm.drive
        period = drive.pwm_period if period is None else float(period)
        pieces = self._check_pieces(pieces, period)
        vs = drive.supply_voltage if supply_voltage is None else supply_voltage
        v_nominal = drive.supply_voltage if nominal_voltage is None else float(nominal_voltage)
        duty = self._gate(self._filter(self._command(controller)))
        h = period / pieces
        t0 = self.time
        wd = self.watchdog
        kept = tuple(readouts)
        if wd is not None and wd.temperature_limit is not None and "temperature" not in kept:
            kept += ("temperature",)
        # with nothing to act between pieces, they are read and checked together at the end
        together = on_sample is None and (wd is None or not wd.enforce)
        duties: list[NDArray[np.float64]] = []
        volts: list[NDArray[np.float64]] = []
        rows: dict[str, list[NDArray[Any]]] = {name: [] for name in kept}
        samples: list[Sample] = []
        for i in range(pieces):
            self._advance(h, duty, vs, period, self.dt if dt is None else dt)
            duties.append(duty)
            volts.append(np.asarray(self.bank.sampling_voltage(vs)))
            for name, lst in rows.items():
                lst.append(np.asarray(getattr(self.bank, name)))
            if not together:
                sample = self._read(t0, h, duties[i:], volts[i:], rows, i, v_nominal)[0]
                samples.append(sample)
                if on_sample is not None:
                    on_sample(sample)
                duty = self._gate(duty)
        if together:
            samples = self._read(t0, h, duties, volts, rows, 0, v_nominal)
        self.time = t0 + period
        return Period(tuple(samples), {name: np.stack(rows[name]) for name in readouts})

    def _read(
        self,
        t0: float,
        h: float,
        duties: list[NDArray[np.float64]],
        volts: list[NDArray[np.float64]],
        rows: dict[str, list[NDArray[Any]]],
        first: int,
        nominal_voltage: float,
    ) -> list[Sample]:
        """Sample and check the pieces `first, first + 1, ...` of the step that started at `t0`
        (pieces of `h` s, at `duties`, ending at the switch-closed sampling voltages `volts`)."""
        assert self.amm_ids is not None
        k = len(volts)
        times = [t0 + (first + j + 1) * h for j in range(k)]
        v_ends = np.stack(volts)
        duty = np.stack(duties) if any(d is not duties[0] for d in duties) else duties[0][None]
        # the first reading after `begin` interpolates from its own end (nothing before it)
        v_start = v_ends[0] if self._v_prev is None else self._v_prev
        v_meas, valid = self.sensor.sample_pieces(
            v_start, v_ends, duty, h, self.amm_ids, self.sample_index, times
        )
        wd = self.watchdog
        if wd is not None:
            temp = None
            if wd.temperature_limit is not None:
                t_wires = np.stack(rows["temperature"][first:])
                temp = t_wires.reshape(k, self.shape[0], self.shape[1], -1).max(axis=3)
            wd.check_pieces(
                times, h, duty, v_meas, self.amm.drive.sampling_resistance, nominal_voltage, temp, valid=valid
            )
        samples = []
        for j, t in enumerate(times):
            self.sample_index += 1
            self.measurement = Measurement(t, self.sample_index, v_meas[j], valid[j])
            samples.append(Sample(t, h, duties[j], self.measurement, v_ends[j]))
        self._v_prev = v_ends[-1]
        return samples

    def _check_pieces(self, pieces: int, period: float) -> int:
        pieces = whole_number("pieces", pieces)
        positive("period", period)
        # a resolved PWM cycle starts at every advance call: pieces would restart it
        if pieces > 1 and self.amm.drive.pwm == "resolved":
            raise ParameterError(
                f"invalid `pieces`: {pieces} with resolved PWM (allowed: 1; sample an averaged drive)",
                field="pieces",
                value=pieces,
                allowed="1 with pwm='resolved'",
            )
        return pieces

    def _command(self, controller: Controller | ArrayLike) -> NDArray[np.float64]:
        raw = (
            controller.duty(self.time, self.measurement) if isinstance(controller, Controller) else controller
        )
        duty = np.broadcast_to(np.asarray(raw, dtype=float), self.shape)
        return self.amm.drive.quantise(duty) if self.quantise else duty

    def _filter(self, duty: NDArray[np.float64]) -> NDArray[np.float64]:
        return duty if self.duty_filter is None else self.duty_filter(duty)

    def _gate(self, duty: NDArray[np.float64]) -> NDArray[np.float64]:
        return duty if self.watchdog is None else self.watchdog.gate(duty)

    def _advance(self, h: float, duty: NDArray[np.float64], vs: ArrayLike, period: float, dt: float) -> None:
        drive = self.amm.drive
        self.bank.advance(
            h,
            voltage=vs,
            duty=duty,
            pwm=drive.pwm,
            pwm_period=period if drive.pwm == "resolved" else None,
            method=self.method,
            dt=dt,
            rtol=self.rtol,
            atol=self.atol,
            h_max=self.h_max,
            threads=self.threads,
        )

    # ----- a run of periods -----------------------------------------------------------------
    def run(
        self,
        controller: Controller,
        duration: float,
        *,
        record: Sequence[str] = DEFAULT_RECORD,
        record_every: int = 1,
        supply_voltage: float | None = None,
        supervisor: Callable[[ClosedLoop, float, Measurement], None] | None = None,
        supervisor_every: int = 1,
    ) -> LoopResult:
        """Run `controller` for `duration` seconds (whole PWM periods) from the bank's state.

        `supervisor(loop, t, measurement)` is called after every `supervisor_every` periods,
        once the period's measurement and watchdog check are done: an outer loop that moves the
        controller's set-point through its public API (e.g. `PDHolder.set_eps_c`), as the
        ankle's encoder loop does (Fig. 11). It sees the loop (and so the bank) and acts on the
        next period's duty."""
        vs = self.amm.drive.supply_voltage if supply_voltage is None else float(supply_voltage)
        n_periods = self._check_run(duration, record, record_every, supervisor_every)
        controller.reset(self.shape)
        rows: dict[str, list[NDArray[np.float64]]] = {name: [] for name in record}
        times: list[float] = []
        self.bank.reset_peaks()
        self.begin()
        for k in range(n_periods):
            out = self.step(controller, supply_voltage=vs, nominal_voltage=vs)
            if supervisor is not None and (k + 1) % supervisor_every == 0:
                supervisor(self, out.time, out.measurement)
            if (k + 1) % record_every == 0:
                times.append(out.time)
                self._record(rows, out)
        data = {name: np.array(v) for name, v in rows.items()}
        peak = self.amm_view(self.bank.peak_temperature).max(axis=(1, 2))
        return LoopResult(np.array(times), data, peak, self.watchdog, n_periods)

    def _check_run(
        self, duration: float, record: Sequence[str], record_every: int, supervisor_every: int
    ) -> int:
        """The number of periods of a run, after checking its arguments."""
        entries("record", record, RECORDABLE)
        positive("duration", duration, allow_zero=True)
        record_every = whole_number("record_every", record_every, unit="periods")
        whole_number("supervisor_every", supervisor_every, unit="periods")
        n_periods = round(duration / self.amm.drive.pwm_period)
        # Recorded values are kept in memory: refuse a run whose record would not fit, before it starts.
        recorded = (n_periods // record_every + 1) * max(len(record), 1) * int(np.prod(self.shape))
        if recorded > MAX_RECORDED_VALUES:
            raise ParameterError(
                f"invalid `duration`: {duration} s records {recorded:.3g} values (allowed: at most "
                f"{MAX_RECORDED_VALUES:.0e}; raise record_every, record fewer signals or split the run)",
                field="duration",
                value=duration,
                allowed=f"at most {MAX_RECORDED_VALUES:.0e} recorded values",
            )
        return int(n_periods)

    def _record(self, rows: dict[str, list[NDArray[np.float64]]], out: Period) -> None:
        bank = self.bank
        for name, lst in rows.items():
            if name == "duty":
                lst.append(out.duty.copy())
            elif name == "voltage":
                lst.append(out.measurement.voltage.copy())
            elif name == "true_voltage":
                lst.append(out.true_voltage.copy())
            elif name == "temperature":
                lst.append(self.channel_temperature())
            elif name == "martensite_fraction":
                lst.append(self.amm_view(bank.martensite_fraction).mean(axis=2))
            elif name == "resistance_ratio":
                r = np.asarray(bank.channel_resistance) + np.asarray(bank.lead_resistance)
                lst.append(r / self._cold_set)
            elif name == "displacement":
                lst.append(np.asarray(bank.displacement).copy())
            elif name == "force":
                lst.append(np.asarray(bank.force).copy())
