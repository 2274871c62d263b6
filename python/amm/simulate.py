"""`simulate`: one wire, group or chain through a drive schedule, recorded as a `Trace`."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._core import Load, WireBank, WireParams
from ._extras import require
from .errors import ParameterError

#: Per-wire quantities recorded by `simulate`, as `WireBank` attributes.
WIRE_FIELDS = (
    "temperature",
    "martensite_fraction",
    "detwinned_fraction",
    "twinned_fraction",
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
                "initial_temperature", "convection", "emissivity", "sheath", "constitutive",
                "initial_martensite", "pre_strain", "install_stress", "modulus_rule")

#: Quantities of a sheathed bank only (`WireBank(sheath=...)`): recorded when the bank has shells.
SHEATH_FIELDS = ("sheath_temperature", "sheath_stored_heat")
#: The dimension of the silicone shells (from the wire outwards) of `sheath_temperature`, after `wire`.
SHELL_DIM = "shell"
#: Every quantity a `Trace` or `snapshot` may hold: (dimension besides time/system, unit, meaning);
#: `sheath_temperature` has the `SHELL_DIM` dimension after its `wire`.
#: Units follow the CF conventions (udunits spelling: "degC", "1" for a ratio), so pint-xarray
#: and netCDF tools read them; CSV headers and Parquet columns carry the same units.
QUANTITIES: dict[str, tuple[str | None, str, str]] = {
    "temperature": ("wire", "degC", "wire temperature"),
    "martensite_fraction": ("wire", "1", "martensite fraction xi"),
    "detwinned_fraction": ("wire", "1", "detwinned (stress-induced) martensite fraction xi_S"),
    "twinned_fraction": ("wire", "1", "twinned (temperature-induced) martensite fraction xi_T"),
    "strain": ("wire", "1", "strain (eps_r: stretched martensite, 0: recovered)"),
    "stress": ("wire", "Pa", "tensile stress"),
    "resistance": ("wire", "ohm", "electrical resistance of the strand"),
    "contraction": ("wire", "m", "contraction of the strand from its installed length"),
    "plastic_strain": ("wire", "1", "unrecoverable strain accumulated above the bearing capacity"),
    "energy_electrical": ("wire", "J", "electrical energy in since the start"),
    "energy_lost": ("wire", "J", "heat lost to the surroundings since the start"),
    "energy_latent": ("wire", "J", "latent heat absorbed by the transformation since the start"),
    "stored_heat": ("wire", "J", "heat stored in the wire, rho c V (T - T_start)"),
    "peak_temperature": ("wire", "degC", "highest temperature so far"),
    "sheath_temperature": ("wire", "degC", "temperature of the silicone shells around each wire, "
                           "from the wire outwards (a sheathed bank only)"),
    "sheath_stored_heat": ("wire", "J", "heat stored in the silicone around the wire since the start "
                           "(a sheathed bank only)"),
    "sds_contraction": ("sds", "m", "contraction of each SDS"),
    "displacement": ("chain", "m", "displacement of the chain (sum of its SDS contractions)"),
    "force": ("chain", "N", "tension of the chain"),
    "channel_resistance": ("channel", "ohm", "resistance of the channel's strands in series"),
    "channel_current": ("channel", "A", "current through the channel while its switch is closed "
                        "(0 where the sample's segment does not drive it)"),
    "duty": ("channel", "1", "PWM duty of the channel in the sample's segment (0 undriven)"),
    "angle": (None, "rad", "joint angle (positive: dorsiflexion)"),
    "angular_velocity": (None, "rad/s", "joint angular velocity"),
}


def unit_of(name: str) -> str:
    """The unit of a recorded quantity (CF spelling: "degC", "1" for a ratio)."""
    return QUANTITIES[name][1] if name in QUANTITIES else "1"


def _header_unit(unit: str) -> str:
    """A unit as a column-name suffix: `temperature_C`, `stress_Pa`, none for a ratio."""
    return {"degC": "_C", "1": "", "rad/s": "_rad_per_s"}.get(unit, f"_{unit}")


def _element_coords(topology: tuple[int, int, int, int]) -> dict[str, tuple[str, NDArray[np.int64]]]:
    """Where each wire and channel sits: wire `w = ((chain*m + sds)*n + channel)*k + strand`."""
    chains, m, n, k = topology
    w = np.arange(chains * m * n * k)
    c = np.arange(chains * m * n)
    return {
        "wire": ("wire", w),
        "wire_chain": ("wire", w // (m * n * k)),
        "wire_sds": ("wire", (w // (n * k)) % m),
        "wire_channel": ("wire", (w // k) % n),
        "wire_strand": ("wire", w % k),
        "channel": ("channel", c),
        "channel_sds": ("channel", (c // n) % m),
        "sds": ("sds", np.arange(chains * m)),
        "chain": ("chain", np.arange(chains)),
    }


@dataclass(repr=False)
class Trace:
    """Time series of one system, sampled every `record_every` seconds by `simulate`.

    Arrays are read as attributes (`trace.temperature`): per-wire quantities have shape
    `(samples, wires)`, per-SDS `(samples, sds)`, per-chain `(samples, chains)` and per-channel
    `(samples, channels)`; a joint's `angle` is `(samples,)`. SI units with temperatures in
    degC (see `QUANTITIES` or `trace.units`). Sample `i` is the state at `time[i]`;
    `channel_current` and `duty` are the drive applied over the interval that ends there.
    `to_xarray()` gives the same data with named dimensions and units; `to_dataframe()` a
    pandas frame indexed by time; `to_csv()` and `to_parquet()` files that carry the units.
    """

    time: NDArray[np.float64]
    data: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    #: Final status code of the system (0 ok; see `WireBank.status_names()`).
    status: int = 0
    #: Time the solver failed at (s; NaN when it did not): the trace stops there.
    fail_time: float = math.nan
    #: `(chains, sds_per_chain, channels_per_sds, strands_per_channel)` of the system.
    topology: tuple[int, int, int, int] = (1, 1, 1, 1)

    def __getattr__(self, name: str) -> NDArray[np.float64]:
        data = self.__dict__.get("data", {})
        if name in data:
            return data[name]
        raise AttributeError(f"Trace has no field {name!r}; fields: {', '.join(sorted(data))}")

    def fields(self) -> list[str]:
        """Names of the recorded quantities."""
        return sorted(self.data)

    @property
    def units(self) -> dict[str, str]:
        """Unit of each recorded quantity and of `time` (s)."""
        return {"time": "s", **{name: unit_of(name) for name in self.fields()}}

    @property
    def duration(self) -> float:
        """Simulated time covered by the trace (s)."""
        return float(self.time[-1] - self.time[0]) if len(self.time) else 0.0

    def __repr__(self) -> str:
        chains, m, n, k = self.topology
        status = WireBank.status_names()[self.status] if 0 <= self.status < 256 else str(self.status)
        failed = "" if math.isnan(self.fail_time) else f" at t = {self.fail_time:.6g} s"
        return (
            f"<Trace {self.duration:.6g} s, {len(self.time)} samples, 1 system of {chains * m * n * k} wires "
            f"(chains x SDS x channels x strands = {chains} x {m} x {n} x {k}), status {status}{failed}>\n"
            f"  fields: {', '.join(self.fields())}"
        )

    def _columns(self) -> list[tuple[str, str, int | None, NDArray[np.float64]]]:
        """`(column name with unit, quantity, element index or None, values)` for flat tables."""
        cols: list[tuple[str, str, int | None, NDArray[np.float64]]] = [("time_s", "time", None, self.time)]
        for name in self.fields():
            arr = self.data[name]
            base = name + _header_unit(unit_of(name))
            if arr.ndim == 1:
                cols.append((base, name, None, arr))
            elif arr.ndim == 3:  # per wire and shell: `sheath_temperature_C[wire,shell]`
                flat = arr.reshape(arr.shape[0], -1)
                cols.extend(
                    (f"{base}[{i // arr.shape[2]},{i % arr.shape[2]}]", name, i, flat[:, i])
                    for i in range(flat.shape[1])
                )
            elif arr.shape[1] == 1:
                cols.append((base, name, 0, arr[:, 0]))
            else:
                cols.extend((f"{base}[{i}]", name, i, arr[:, i]) for i in range(arr.shape[1]))
        return cols

    def to_xarray(self) -> Any:
        """An `xarray.Dataset`: one variable per quantity over `time` and its element dimension
        (`wire`, `sds`, `chain` or `channel`), units in each variable's `attrs["units"]`, the
        wires' places (`wire_chain`, `wire_sds`, `wire_channel`, `wire_strand`) as coordinates
        and the status in the dataset's attrs."""
        require("Trace.to_xarray()", "dataframe", "xarray")
        import xarray as xr

        coords: dict[str, Any] = {"time": ("time", self.time, {"units": "s", "long_name": "time"})}
        sizes: dict[str, int] = {}
        variables: dict[str, Any] = {}
        for name in self.fields():
            arr = self.data[name]
            dim, unit, meaning = QUANTITIES.get(name, (None, "1", name))
            dims: tuple[str, ...] = ("time",) if arr.ndim == 1 else ("time", dim or f"{name}_index")
            if arr.ndim >= 2:
                sizes[dims[1]] = arr.shape[1]
            if arr.ndim == 3:
                dims += (SHELL_DIM,)
            variables[name] = (dims, arr, {"units": unit, "long_name": meaning})
        for cname, (cdim, values) in _element_coords(self.topology).items():
            if sizes.get(cdim) == len(values):  # a hand-made Trace may not match its topology
                coords[cname] = (cdim, values)
        return xr.Dataset(variables, coords=coords, attrs=self._attrs())

    def _attrs(self) -> dict[str, Any]:
        chains, m, n, k = self.topology
        status = WireBank.status_names()[self.status] if 0 <= self.status < 256 else str(self.status)
        return {"chains": chains, "sds_per_chain": m, "channels_per_sds": n, "strands_per_channel": k,
                "status": self.status, "status_name": status, "fail_time_s": self.fail_time,
                "source": "amm.simulate"}

    def to_dataframe(self, *, long: bool = False) -> Any:
        """A pandas DataFrame indexed by `time` (s).

        Wide (default): columns are a MultiIndex `(quantity, element)` (`df["temperature"]` is
        a samples x wires frame; element 0 for per-system quantities); `df.attrs["units"]` maps
        each quantity to its unit. `long=True`: tidy rows `time, quantity, element, value, unit`.
        """
        require("Trace.to_dataframe()", "dataframe", "pandas")
        import pandas as pd

        cols = self._columns()[1:]
        index = pd.Index(self.time, name="time")
        if long:
            parts = [
                pd.DataFrame({"time": self.time, "quantity": q, "element": 0 if i is None else i,
                              "value": v, "unit": unit_of(q)})
                for _, q, i, v in cols
            ]
            frame = pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(
                columns=["time", "quantity", "element", "value", "unit"])
            frame = frame.astype({"quantity": "category", "unit": "category"})
        else:
            columns = pd.MultiIndex.from_tuples([(q, 0 if i is None else i) for _, q, i, _ in cols],
                                                names=["quantity", "element"])
            frame = pd.DataFrame(np.column_stack([v for *_, v in cols]) if cols else None,
                                 index=index, columns=columns)
        frame.attrs["units"] = self.units
        frame.attrs.update(self._attrs())
        return frame

    def to_csv(self, path: str | Path) -> Path:
        """Write the trace as CSV with the units in the header (`time_s`, `temperature_C[3]`,
        `displacement_m`, `channel_current_A`...); returns the path."""
        path = Path(path)
        cols = self._columns()
        np.savetxt(path, np.column_stack([v for *_, v in cols]), delimiter=",",
                   header=",".join(c for c, *_ in cols), comments="", fmt="%.10g")
        return path

    def to_parquet(self, path: str | Path) -> Path:
        """Write the trace as Parquet (needs pyarrow, the `montecarlo` extra): the CSV's column
        names; each field's metadata holds `unit`, `quantity` and `element`, and the schema
        metadata `amm.units` (JSON: column -> unit) and `amm.trace` (topology and status)."""
        require("Trace.to_parquet()", "montecarlo", "pyarrow")
        import pyarrow as pa
        import pyarrow.parquet as pq

        fields, arrays = [], []
        for col, quantity, element, values in self._columns():
            unit = "s" if quantity == "time" else unit_of(quantity)
            meta = {"unit": unit, "quantity": quantity, "element": "" if element is None else str(element)}
            fields.append(pa.field(col, pa.float64(), metadata=meta))
            arrays.append(pa.array(values, type=pa.float64()))
        units = {col: ("s" if q == "time" else unit_of(q)) for col, q, _, _ in self._columns()}
        schema = pa.schema(fields, metadata={"amm.units": json.dumps(units),
                                             "amm.trace": json.dumps(self._attrs(), allow_nan=True)})
        path = Path(path)
        pq.write_table(pa.Table.from_arrays(arrays, schema=schema), path)
        return path


def snapshot(bank: WireBank) -> Any:
    """The present state of every system of `bank` as an `xarray.Dataset` over `system` and the
    element dimensions (`wire`, `sds`, `chain`, `channel`), units in each variable's attrs."""
    require("snapshot()", "dataframe", "xarray")
    import xarray as xr

    names = [*WIRE_FIELDS, "sds_contraction", *CHAIN_FIELDS, "channel_resistance"]
    if bank.load.kind == "joint":
        names += ["angle", "angular_velocity"]
    if _sheathed(bank):
        names += SHEATH_FIELDS
    variables: dict[str, Any] = {}
    for name in names:
        dim, unit, meaning = QUANTITIES[name]
        arr = np.array(getattr(bank, name), dtype=np.float64)
        dims: tuple[str, ...] = ("system",) if dim is None else ("system", dim)
        if arr.ndim == 3:
            dims += (SHELL_DIM,)
        variables[name] = (dims, arr, {"units": unit, "long_name": meaning})
    variables["status"] = (("system",), np.asarray(bank.status), {"long_name": "status code",
                                                                 "flag_meanings": " ".join(
                                                                     s.replace(" ", "_")
                                                                     for s in WireBank.status_names())})
    coords: dict[str, Any] = {"system": np.arange(bank.n_systems),
                              "time": ("system", np.asarray(bank.time), {"units": "s"})}
    coords.update(_element_coords(bank.topology))
    return xr.Dataset(variables, coords=coords, attrs={"source": "amm.snapshot"})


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


def _channel_drive(bank: WireBank, drive: Mapping[str, Any] | None) -> tuple[
        NDArray[np.float64], NDArray[np.float64]]:
    """`(current with the switch closed, duty)` of each channel under `drive` (A, 1), at the
    bank's present resistance for a voltage drive; zeros for no drive."""
    channels = bank.channels_per_system
    zeros = np.zeros(channels)
    if drive is None or ("current" not in drive and "voltage" not in drive):
        return zeros, zeros
    if "current" in drive:
        closed = np.broadcast_to(np.asarray(drive["current"], dtype=np.float64), (1, channels))[0].copy()
    else:
        closed = np.asarray(bank.channel_current(drive["voltage"]), dtype=np.float64)[0].copy()
    duty = np.broadcast_to(np.asarray(drive.get("duty", 1.0), dtype=np.float64), (1, channels))[0].copy()
    driven = closed != 0.0
    return closed, np.where(driven, duty, 0.0)


def _sheathed(bank: WireBank) -> bool:
    """Whether the bank's wires are cast in a sheath (it has silicone shells)."""
    return int(np.shape(bank.sheath_temperature)[-1]) > 0


def _record(bank: WireBank, drive: Mapping[str, Any] | None) -> dict[str, NDArray[np.float64]]:
    """One sample: the state now, and the drive of the interval that ends now."""
    names: tuple[str, ...] = (*WIRE_FIELDS, "sds_contraction", *CHAIN_FIELDS, "channel_resistance")
    if _sheathed(bank):
        names += SHEATH_FIELDS
    row = {name: np.array(getattr(bank, name), dtype=np.float64)[0] for name in names}
    if bank.load.kind == "joint":  # only a joint has an angle
        row["angle"] = np.array(bank.angle, dtype=np.float64)[0]
        row["angular_velocity"] = np.array(bank.angular_velocity, dtype=np.float64)[0]
    row["channel_current"], row["duty"] = _channel_drive(bank, drive)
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
    `sds` SDSs in series, `strands` strands per channel; `load` (default: none, the wires
    pull nothing); `bank_options`: further `WireBank` options (`lead_resistance`, `sheath`,
    `constitutive` and the installed state, ...).
    Returns a `Trace` with one sample at t = 0 and one every `record_every` seconds (a segment
    shorter than that is one sample); the drive of each sample's interval is recorded as
    `channel_current` (A, switch closed) and `duty`. Every trace holds `detwinned_fraction` and
    `twinned_fraction` beside `martensite_fraction` (for `liang_rogers` the first is the martensite
    fraction, the second 0); a sheathed bank's also `sheath_temperature` (samples, wires, shells)
    and `sheath_stored_heat`.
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
    times = [0.0]
    rows = [_record(bank, None)]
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
            rows.append(_record(bank, seg_drive))
            if failed:
                break
        if failed:
            break
    data = {name: np.array([r[name] for r in rows]) for name in rows[0]}
    return Trace(time=np.array(times), data=data, status=int(bank.status[0]),
                 fail_time=float(bank.fail_time[0]), topology=bank.topology)
