"""`simulate`: one wire, group or chain through a drive schedule, recorded as a `Trace`."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._core import Load, WireBank, WireParams
from .errors import ParameterError

#: Per-wire quantities recorded by `simulate`, as `WireBank` attributes.
WIRE_FIELDS = (
    "temperature",
    "martensite_fraction",
    "strain",
    "stress",
    "resistance",
    "contraction",
    "plastic_strain",
    "energy_electrical",
    "energy_lost",
    "energy_latent",
    "stored_heat",
    "peak_temperature",
)
#: Most samples `simulate` records in one run (about 100 MB per wire and quantity at most).
MAX_SAMPLES = 2_000_000
#: Per-chain quantities recorded by `simulate`.
CHAIN_FIELDS = ("displacement", "force")
#: Drive keywords a segment may give (those of `WireBank.advance` but `duration`).
DRIVE_KEYWORDS = ("current", "voltage", "duty", "pwm", "pwm_period", "method", "dt", "rtol", "atol",
                  "max_steps", "h_min", "h_max", "strict", "threads")
#: `WireBank` options `bank_options` may give (`simulate` sets the topology and the load itself).
BANK_OPTIONS = ("silicone_stiffness", "sampling_resistance", "lead_resistance", "overrides", "load_scale",
                "initial_temperature")


@dataclass
class Trace:
    """Time series of one system. Per-wire arrays have shape `(n_samples, wires)`, per-chain
    arrays `(n_samples, chains)`, `channel_current` `(n_samples, channels)` (A, switch closed)."""

    time: NDArray[np.float64]
    data: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    #: Final status code of the system (0 ok; see `WireBank.status_names()`).
    status: int = 0
    #: Time the solver failed at (s; NaN when it did not): the trace stops there.
    fail_time: float = math.nan

    def __getattr__(self, name: str) -> NDArray[np.float64]:
        data = self.__dict__.get("data", {})
        if name in data:
            return data[name]
        raise AttributeError(f"Trace has no field {name!r}; fields: {', '.join(sorted(data))}")

    def fields(self) -> list[str]:
        """Names of the recorded quantities."""
        return sorted(self.data)

    def to_dataframe(self) -> Any:
        """A pandas DataFrame with one row per sample: `time`, then `name` for single columns
        and `name[i]` for per-wire, per-chain or per-channel columns."""
        import pandas as pd

        cols: dict[str, NDArray[np.float64]] = {"time": self.time}
        for name in sorted(self.data):
            arr = self.data[name]
            if arr.ndim == 1:
                cols[name] = arr
            elif arr.shape[1] == 1:
                cols[name] = arr[:, 0]
            else:
                for i in range(arr.shape[1]):
                    cols[f"{name}[{i}]"] = arr[:, i]
        return pd.DataFrame(cols)


def _positive_number(name: str, value: object, *, allow_zero: bool = False) -> float:
    """`value` as a float that is finite and > 0 (>= 0 with `allow_zero`), or a ParameterError."""
    ok_type = isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool)
    number = float(value) if ok_type else math.nan  # type: ignore[arg-type]
    if not (ok_type and math.isfinite(number) and (number >= 0 if allow_zero else number > 0)):
        bound = ">= 0" if allow_zero else "> 0"
        raise ParameterError(f"invalid `{name}`: {value!r} (allowed: a finite number {bound} s)")
    return number


def _check_schedule(
    duration: float | None,
    schedule: Sequence[tuple[float, Mapping[str, Any]]] | None,
    drive: Mapping[str, Any],
) -> list[tuple[float, Mapping[str, Any]]]:
    """The run as validated `(duration, drive keywords)` segments."""
    if schedule is None:
        if duration is None:
            raise ParameterError("invalid `duration`: None (give duration= and drive keywords, or schedule=)")
        segments = [(_positive_number("duration", duration, allow_zero=True), drive)]
        _check_drive_keywords(segments, "")
        return segments
    if duration is not None or drive:
        raise ParameterError("invalid `schedule`: give either schedule= or duration= with drive keywords")
    if isinstance(schedule, str | bytes) or not isinstance(schedule, Sequence):
        raise ParameterError(f"invalid `schedule`: {schedule!r} (allowed: a list of (duration, dict) pairs)")
    segments = []
    for i, segment in enumerate(schedule):
        if not (isinstance(segment, Sequence) and len(segment) == 2 and isinstance(segment[1], Mapping)):
            raise ParameterError(f"invalid `schedule[{i}]`: {segment!r} (allowed: a (duration, dict) pair)")
        seconds = _positive_number(f"schedule[{i}] duration", segment[0], allow_zero=True)
        segments.append((seconds, segment[1]))
    _check_drive_keywords(segments, "schedule")
    return segments


def _check_drive_keywords(segments: list[tuple[float, Mapping[str, Any]]], where: str) -> None:
    """Every segment's keywords are `WireBank.advance`'s: a typo fails before anything runs."""
    for i, (_, seg_drive) in enumerate(segments):
        for key in seg_drive:
            if key not in DRIVE_KEYWORDS:
                label = f"`{where}[{i}]` drive keyword" if where else "drive keyword"
                raise ParameterError(f"invalid {label} `{key}` (allowed: {', '.join(DRIVE_KEYWORDS)})")


def _record(bank: WireBank, voltage: float | None) -> dict[str, NDArray[np.float64]]:
    row = {name: np.asarray(getattr(bank, name))[0].copy() for name in WIRE_FIELDS + CHAIN_FIELDS}
    if bank.load.kind == "joint":  # only a joint has an angle
        row["angle"] = np.asarray(bank.angle)
    row["channel_resistance"] = np.asarray(bank.channel_resistance)[0].copy()
    if voltage is not None:
        row["channel_current"] = np.asarray(bank.channel_current(voltage))[0].copy()
    return row


def simulate(
    params: WireParams | None = None,
    *,
    duration: float | None = None,
    schedule: Sequence[tuple[float, Mapping[str, Any]]] | None = None,
    wires: int = 1,
    sds: int = 1,
    strands: int = 1,
    load: Load | None = None,
    record_every: float = 1e-3,
    bank_options: Mapping[str, Any] | None = None,
    **drive: Any,
) -> Trace:
    """Simulate one system and record it every `record_every` seconds.

    Either `duration` with drive keywords (`current=` or `voltage=`, `duty=`, `pwm=`,
    `pwm_period=`, `method=`, `dt=`, `rtol=`, `atol=`: those of `WireBank.advance`), or a
    `schedule` of `(duration, drive keywords)` segments, e.g. a pulse then cooling:
    `schedule=[(0.3, {"voltage": 14.0}), (6.0, {})]`. `wires` channels in parallel per SDS,
    `sds` SDSs in series, `strands` strands per channel.
    """
    segments = _check_schedule(duration, schedule, drive)
    record_every = _positive_number("record_every", record_every)
    for name, count in (("wires", wires), ("sds", sds), ("strands", strands)):
        if isinstance(count, bool) or not isinstance(count, int | np.integer) or count < 1:
            raise ParameterError(f"invalid `{name}`: {count!r} (allowed: an integer >= 1)")
    total = sum(max(1.0, math.ceil(min(d / record_every - 1e-9, 1e300))) for d, _ in segments)
    if total > MAX_SAMPLES:
        raise ParameterError(
            f"invalid `record_every`: {record_every} s gives {total:.4g} samples "
            f"(allowed: at most {MAX_SAMPLES}; record less often or split the run)"
        )
    for key in bank_options or {}:
        if key not in BANK_OPTIONS:
            raise ParameterError(
                f"invalid `bank_options` key `{key}` (allowed: {', '.join(BANK_OPTIONS)}; wires, sds, "
                "strands and load are simulate's own arguments)"
            )
    bank = WireBank(
        params,
        1,
        sds_per_chain=sds,
        channels_per_sds=wires,
        strands_per_channel=strands,
        load=load,
        **dict(bank_options or {}),
    )
    first_voltage = next((seg[1]["voltage"] for seg in segments if "voltage" in seg[1]), None)
    times = [0.0]
    rows = [_record(bank, first_voltage)]
    t = 0.0
    failed = False
    for seg_duration, seg_drive in segments:
        n = max(1, math.ceil(seg_duration / record_every - 1e-9))
        h = seg_duration / n
        for _ in range(n):
            bank.advance(h, **seg_drive)
            failed = int(bank.status[0]) != 0
            t = float(bank.time[0]) if failed else t + h  # a failed system stays where it failed
            times.append(t)
            rows.append(_record(bank, first_voltage))
            if failed:
                break
        if failed:
            break
    data = {name: np.array([r[name] for r in rows]) for name in rows[0]}
    return Trace(time=np.array(times), data=data, status=int(bank.status[0]),
                 fail_time=float(bank.fail_time[0]))
