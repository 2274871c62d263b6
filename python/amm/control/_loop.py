"""The closed-loop runner: one `WireBank.advance` per PWM period for every AMM of an ensemble.

Per period: the controller turns the last measurement into duties `(n_amms, channels)`, the
drive quantises them to the PWM timer, the watchdog gates latched channels, the core advances
all AMMs by one period, the sensor samples every channel's sampling voltage and the watchdog
checks. The number of Python calls per period does not depend on the number of AMMs.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._core import WireBank
from ..errors import ParameterError
from ..matrix import AMM
from ._controllers import Controller, Measurement
from ._sensor import SamplingVoltageSensor
from ._watchdog import Watchdog

#: Quantities `run_closed_loop` can record every `record_every` periods.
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
MAX_RECORDED_VALUES = 2e9  # 16 GB of float64
DEFAULT_RECORD = ("duty", "voltage", "true_voltage", "temperature", "martensite_fraction", "displacement")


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
    """An ensemble of AMMs with their sensor, drive and (optional) watchdog.

    `bank` is a `WireBank` built by `amm.build(n_amms, ...)`; `amm_ids` name the AMMs for the
    counter-based sensor noise (default `0..n_amms-1`; give `[k]` to rerun AMM `k` alone).
    """

    amm: AMM
    bank: WireBank
    sensor: SamplingVoltageSensor = field(default_factory=SamplingVoltageSensor)
    watchdog: Watchdog | None = None
    amm_ids: NDArray[np.int64] | None = None
    method: str = "rk4"
    dt: float = 1e-4
    sample_index: int = 0

    def __post_init__(self) -> None:
        n = int(self.bank.n_systems)
        self.amm_ids = (
            np.arange(n, dtype=np.int64) if self.amm_ids is None else np.asarray(self.amm_ids, np.int64)
        )
        if self.amm_ids.shape != (n,):
            raise ParameterError(f"invalid `amm_ids`: shape {self.amm_ids.shape} (allowed: ({n},))")
        self.shape = (n, int(self.bank.channels_per_system))
        self._cold_set = np.asarray(self.bank.channel_resistance) + np.asarray(self.bank.lead_resistance)
        if self.watchdog is not None:
            self.watchdog.reset(*self.shape)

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
        drive = self.amm.drive
        period = drive.pwm_period
        vs = drive.supply_voltage if supply_voltage is None else float(supply_voltage)
        for name in record:
            if name not in RECORDABLE:
                raise ParameterError(f"invalid `record` entry: {name!r} (allowed: {', '.join(RECORDABLE)})")
        if not (np.isfinite(duration) and duration >= 0):
            raise ParameterError(f"invalid `duration`: {duration} (allowed: finite and >= 0 s)")
        for name, every in (("record_every", record_every), ("supervisor_every", supervisor_every)):
            if isinstance(every, bool) or not isinstance(every, int | np.integer) or every < 1:
                raise ParameterError(f"invalid `{name}`: {every!r} (allowed: an integer >= 1 periods)")
        n_periods = round(duration / period)
        # Recorded values are kept in memory: refuse a run whose record would not fit, before it starts.
        recorded = (n_periods // record_every + 1) * max(len(record), 1) * int(np.prod(self.shape))
        if recorded > MAX_RECORDED_VALUES:
            raise ParameterError(
                f"invalid `duration`: {duration} s records {recorded:.3g} values (allowed: at most "
                f"{MAX_RECORDED_VALUES:.0e}; raise record_every, record fewer signals or split the run)"
            )
        bank, sensor, wd = self.bank, self.sensor, self.watchdog
        assert self.amm_ids is not None
        ids = self.amm_ids
        controller.reset(self.shape)
        rows: dict[str, list[NDArray[np.float64]]] = {name: [] for name in record}
        times: list[float] = []
        bank.reset_peaks()
        t = float(np.asarray(bank.time)[0])
        v_prev = np.asarray(bank.sampling_voltage(vs))
        meas: Measurement | None = None
        for k in range(n_periods):
            duty = drive.quantise(np.broadcast_to(controller.duty(t, meas), self.shape))
            if wd is not None:
                duty = wd.gate(duty)
            bank.advance(
                period,
                voltage=vs,
                duty=duty,
                pwm=drive.pwm,
                pwm_period=period,
                method=self.method,
                dt=self.dt,
            )
            t += period
            v_now = np.asarray(bank.sampling_voltage(vs))
            v_meas, valid = sensor.sample(v_prev, v_now, duty, period, ids, self.sample_index)
            self.sample_index += 1
            meas = Measurement(t, self.sample_index, v_meas, valid)
            if wd is not None:
                temp = self.channel_temperature() if wd.temperature_limit is not None else None
                wd.check(t, period, duty, v_meas, drive.sampling_resistance, vs, temp)
            v_prev = v_now
            if supervisor is not None and (k + 1) % supervisor_every == 0:
                supervisor(self, t, meas)
            if (k + 1) % record_every == 0:
                times.append(t)
                self._record(rows, duty, v_meas, v_now)
        data = {name: np.array(v) for name, v in rows.items()}
        peak = self.amm_view(bank.peak_temperature).max(axis=(1, 2))
        return LoopResult(np.array(times), data, peak, wd, n_periods)

    def _record(
        self,
        rows: dict[str, list[NDArray[np.float64]]],
        duty: NDArray[np.float64],
        v_meas: NDArray[np.float64],
        v_true: NDArray[np.float64],
    ) -> None:
        bank = self.bank
        for name, lst in rows.items():
            if name == "duty":
                lst.append(duty.copy())
            elif name == "voltage":
                lst.append(v_meas.copy())
            elif name == "true_voltage":
                lst.append(v_true.copy())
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
