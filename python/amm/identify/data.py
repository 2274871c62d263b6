"""Measured traces as fit targets: `Experiment` (a frame, its drive and measured columns, their
noise) and the checks that catch bad data before any simulation runs.

Columns (SI, temperatures in C): `time` (s); a drive, `current` (A) or `voltage` (V) with an
optional `duty` (0..1), or for material tests a prescribed `temperature` (C) with an optional
prescribed `strain` (isothermal stress-strain tests); measured columns `displacement` (m, the
chain's contraction), `resistance` (ohm, of one channel's wire), `sampling_voltage` (V, across the
sampling resistor), `temperature` (C, the wire's mean), `strain` (-, from the fully austenitic
length under the test's stress) and `stress` (Pa).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._checks import keys
from .._core import Load, Sheath, WireParams
from ..errors import ParameterError
from ._deps import require

#: Drive columns of electrical experiments.
DRIVES = ("current", "voltage")
#: Prescribed inputs of material tests (the wire's temperature, and the strain of a tensile test).
MATERIAL_INPUTS = ("temperature", "strain")
#: Columns the model can predict, with their unit.
MEASURABLE = {
    "displacement": "m",
    "resistance": "ohm",
    "sampling_voltage": "V",
    "temperature": "C",
    "strain": "-",
    "stress": "Pa",
}
#: `WireBank` keywords a rig may give (the topology, the load, the electrical circuit and the
#: silicone sheath).
RIG_KEYS = (
    "sds_per_chain",
    "channels_per_sds",
    "strands_per_channel",
    "load",
    "silicone_stiffness",
    "sampling_resistance",
    "lead_resistance",
    "sheath",
)
#: Most samples one experiment may have (each is one batched bank call per evaluation).
MAX_SAMPLES = 200_000


def _bad(column: str, value: Any, message: str, allowed: str) -> ParameterError:
    return ParameterError(
        f"column `{column}`: {message} (allowed: {allowed})", field=column, value=value, allowed=allowed
    )


#: Load kinds a rig may give as a table (as a scenario's `[load]`), with their keys.
LOAD_TABLES = {
    "constant": ("force",),
    "bias_spring": ("stiffness", "preload"),
    "linear_spring": ("stiffness", "preload"),
    "blocked": (),
}


def load_from_table(spec: Mapping[str, Any], where: str = "rig.load") -> Load:
    """An `amm.Load` from a scenario-style table, e.g. `{"kind": "bias_spring", "stiffness": 500}`."""
    kind = spec.get("kind")
    if kind not in LOAD_TABLES:
        raise ParameterError(
            f"invalid `{where}.kind`: {kind!r} (allowed: {', '.join(LOAD_TABLES)})",
            field=f"{where}.kind",
            value=kind,
            allowed=", ".join(LOAD_TABLES),
        )
    for k in spec:
        if k != "kind" and k not in LOAD_TABLES[kind]:
            raise ParameterError(
                f"invalid `{where}` key `{k}` for kind {kind!r} (allowed: "
                f"{', '.join(LOAD_TABLES[kind]) or 'none'})",
                field=f"{where}.{k}",
                value=spec[k],
                allowed=", ".join(LOAD_TABLES[kind]),
            )
    if kind == "constant":
        return Load.constant(float(spec["force"]))
    if kind == "bias_spring":
        return Load.bias_spring(float(spec["stiffness"]), preload=float(spec.get("preload", 0.0)))
    if kind == "linear_spring":
        return Load.linear_spring(float(spec["stiffness"]), force_at_zero=float(spec.get("preload", 0.0)))
    return Load.blocked()


def check_rig(rig: Mapping[str, Any] | None, where: str = "rig") -> dict[str, Any]:
    """A rig as `WireBank` keywords, with unknown keys refused; a `load` given as a table (see
    `load_from_table`) becomes an `amm.Load` (the table is kept as `load_table` for the TOML)."""
    out = dict(rig or {})
    table = out.pop("load_table", None)
    if isinstance(out.get("load"), Mapping):
        table = dict(out["load"])
        out["load"] = load_from_table(table, f"{where}.load")
    keys(where, out, RIG_KEYS)
    for key, kind in (("load", Load), ("sheath", Sheath)):
        if key in out and not isinstance(out[key], kind):
            raise ParameterError(
                f"invalid `{where}.{key}`: {out[key]!r} (allowed: an amm.{kind.__name__})",
                field=f"{where}.{key}",
                value=out[key],
                allowed=f"an amm.{kind.__name__}",
            )
    if table is not None:
        out["load_table"] = table
    return out


def bank_keywords(rig: Mapping[str, Any]) -> dict[str, Any]:
    """The `WireBank` keywords of a checked rig."""
    return {k: v for k, v in rig.items() if k != "load_table"}


def highpass_noise(y: NDArray[np.float64]) -> float:
    """Noise level of a sampled signal from its second differences (robust: the median absolute
    deviation, so transformation fronts do not count): for white noise of sd s, the second
    difference has sd s*sqrt(6)."""
    if y.size < 5:
        return 0.0
    d2 = np.diff(y, 2)
    mad = float(np.median(np.abs(d2 - np.median(d2))))
    return mad / 0.6744897501960817 / math.sqrt(6.0)


@dataclass
class Experiment:
    """One measured trace and how to replay it.

    `frame`: a pandas DataFrame (or a mapping of equal-length arrays) with `time` (s). `inputs`:
    the columns that drive the model (default: `current` or `voltage`, with `duty` when present).
    `measured`: the columns to fit (default: every predictable column that is not an input).
    `noise`: column -> standard deviation in the column's unit (a column left out is estimated:
    first from a high-pass of the data, then from the fit's residuals; `FitResult.noise_source`
    says which). `stress` (Pa): the constant stress of an isobaric material test (sets the load).
    `rig`: `WireBank` keywords for this experiment only (topology, load, resistors), over the
    fit's `rig`. `initial_temperature` (C): the wire's temperature at the first sample (default
    the ambient temperature). `time_scale` multiplies the time column (1e-3 for milliseconds).
    `check_units=False` skips the plausibility checks of the values' units."""

    frame: Any
    inputs: Sequence[str] | None = None
    measured: Sequence[str] | None = None
    noise: Mapping[str, float] | None = None
    stress: float | None = None
    rig: Mapping[str, Any] | None = None
    name: str | None = None
    initial_temperature: float | None = None
    time_scale: float = 1.0
    check_units: bool = True
    columns: dict[str, NDArray[np.float64]] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        pd = require("pandas")
        frame = self.frame if isinstance(self.frame, pd.DataFrame) else pd.DataFrame(dict(self.frame))
        self.frame = frame
        if "time" not in frame.columns:
            raise _bad(
                "time",
                None,
                f"missing (columns given: {', '.join(map(str, frame.columns))})",
                "a `time` column in s",
            )
        if not (
            isinstance(self.time_scale, int | float)
            and math.isfinite(self.time_scale)
            and self.time_scale > 0
        ):
            raise ParameterError(
                f"invalid `time_scale`: {self.time_scale!r} (allowed: a number > 0)",
                field="time_scale",
                value=self.time_scale,
                allowed="a number > 0",
            )
        self.inputs = list(self.inputs) if self.inputs is not None else self._default_inputs(frame)
        material = any(c in MATERIAL_INPUTS for c in self.inputs)
        for c in self.inputs:
            if c not in (*DRIVES, "duty", *MATERIAL_INPUTS):
                raise _bad(
                    c,
                    None,
                    "is not an input the model can be driven by",
                    "current, voltage, duty, temperature, strain",
                )
            if c not in frame.columns:
                raise _bad(c, None, "named as an input but missing from the data", "a column of the frame")
        if not material and not any(c in self.inputs for c in DRIVES):
            raise _bad("current", None, "no drive column", "a `current` (A) or `voltage` (V) column")
        if "current" in self.inputs and "voltage" in self.inputs:
            raise _bad("voltage", None, "both current and voltage given as drives", "one of them")
        if "duty" in self.inputs and "voltage" not in self.inputs and "current" not in self.inputs:
            raise _bad("duty", None, "a duty without a drive", "duty with a current or voltage")
        if self.measured is None:
            self.measured = [c for c in MEASURABLE if c in frame.columns and c not in self.inputs]
        else:
            self.measured = list(self.measured)
        if not self.measured:
            raise _bad(
                "displacement",
                None,
                "no measured column",
                f"at least one of {', '.join(MEASURABLE)} besides the inputs",
            )
        for c in self.measured:
            if c not in MEASURABLE:
                raise _bad(c, None, "is not a quantity the model predicts", ", ".join(MEASURABLE))
            if c not in frame.columns:
                raise _bad(c, None, "named as measured but missing from the data", "a column of the frame")
            if c in self.inputs:
                raise _bad(c, None, "is both an input and measured", "one role per column")
        if "sampling_voltage" in self.measured and "voltage" not in self.inputs:
            raise _bad("sampling_voltage", None, "needs a voltage drive", "a `voltage` input column")
        cols: dict[str, NDArray[np.float64]] = {}
        for c in ("time", *self.inputs, *self.measured):
            try:
                arr = np.asarray(frame[c], dtype=np.float64)
            except (TypeError, ValueError) as exc:
                raise _bad(c, None, f"not numeric ({exc})", "numbers") from exc
            bad = np.flatnonzero(~np.isfinite(arr))
            if bad.size:
                rows = ", ".join(map(str, bad[:5].tolist())) + (" ..." if bad.size > 5 else "")
                raise _bad(
                    c,
                    float(arr[bad[0]]),
                    f"{bad.size} NaN or infinite value(s) at row(s) {rows}",
                    "finite numbers (drop or fill those rows)",
                )
            cols[c] = arr
        t = cols["time"] * float(self.time_scale)
        cols["time"] = t
        if t.size < 3:
            raise _bad("time", t.size, f"{t.size} samples", "at least 3")
        if t.size > MAX_SAMPLES:
            raise _bad("time", t.size, f"{t.size} samples", f"at most {MAX_SAMPLES}; resample the trace")
        step = np.diff(t)
        if np.any(step == 0):
            i = int(np.flatnonzero(step == 0)[0]) + 1
            raise _bad(
                "time",
                float(t[i]),
                f"duplicate time {t[i]!r} s at rows {i - 1} and {i}",
                "strictly increasing times",
            )
        if np.any(step < 0):
            i = int(np.flatnonzero(step < 0)[0]) + 1
            raise _bad(
                "time",
                float(t[i]),
                f"not sorted: row {i} ({t[i]!r} s) comes after {t[i - 1]!r} s",
                "strictly increasing times (sort the frame by time)",
            )
        for c in ("current", "voltage"):
            if c in cols and np.any(cols[c] < 0):
                raise _bad(c, float(cols[c].min()), "negative values", "values >= 0")
        if "duty" in cols and (np.any(cols["duty"] < 0) or np.any(cols["duty"] > 1)):
            raise _bad("duty", float(cols["duty"].max()), "outside 0..1", "a duty in 0..1 (not percent)")
        noise = dict(self.noise or {})
        for c, s in noise.items():
            if c not in self.measured:
                raise ParameterError(
                    f"invalid `noise` key `{c}` (allowed: the measured columns {', '.join(self.measured)})",
                    field=f"noise.{c}",
                    value=s,
                    allowed=", ".join(self.measured),
                )
            if not (isinstance(s, int | float) and math.isfinite(s) and s > 0):
                raise ParameterError(
                    f"invalid `noise.{c}`: {s!r} (allowed: a standard deviation > 0)",
                    field=f"noise.{c}",
                    value=s,
                    allowed="a number > 0",
                )
        self.noise = noise
        if self.stress is not None and not (math.isfinite(self.stress) and self.stress >= 0):
            raise ParameterError(
                f"invalid `stress`: {self.stress!r} (allowed: a finite stress >= 0 Pa)",
                field="stress",
                value=self.stress,
                allowed=">= 0 Pa",
            )
        self.rig = check_rig(self.rig, "Experiment.rig")
        self.columns = cols
        if self.name is None:
            self.name = "experiment"

    @staticmethod
    def _default_inputs(frame: Any) -> list[str]:
        drives = [c for c in DRIVES if c in frame.columns]
        if not drives:
            raise _bad(
                "current",
                None,
                f"no drive column (columns given: {', '.join(map(str, frame.columns))})",
                "a `current` (A) or `voltage` (V) column, or inputs=['temperature'] for a material test",
            )
        if len(drives) == 2:  # a logged voltage beside a current drive: the current is the drive
            drives = ["current"]
        return drives + (["duty"] if "duty" in frame.columns and drives == ["voltage"] else [])

    @property
    def time(self) -> NDArray[np.float64]:
        """Sample times, s."""
        return self.columns["time"]

    @property
    def is_material_test(self) -> bool:
        """True when the temperature is prescribed (heat balance bypassed)."""
        return any(c in MATERIAL_INPUTS for c in self.inputs or ())

    def check_plausible(self, params: WireParams, rig: Mapping[str, Any]) -> None:
        """Units off by 1000 and other values the wire could never produce, named by column."""
        if not self.check_units:
            return
        cols = self.columns
        t = cols["time"]
        tau = params.density * params.specific_heat * params.diameter / (4.0 * max(params.h0, 1.0))
        step = float(np.median(np.diff(t)))
        if not self.is_material_test and t[-1] - t[0] > 500.0 * tau and step >= 0.5:
            raise _bad(
                "time",
                float(t[-1]),
                f"spans {t[-1] - t[0]:g} s in steps of {step:g} s, over 500 "
                f"thermal time constants of this wire ({tau:.2g} s): is it in ms? (give "
                "time_scale=1e-3, or check_units=False if it really is in s)",
                "seconds",
            )
        sds = int(rig.get("sds_per_chain", 1))
        if "displacement" in cols:
            most = 1.5 * params.eps_r * params.length * sds
            x = float(np.max(np.abs(cols["displacement"])))
            if x > most:
                hint = " (in mm? give metres)" if x / 1000.0 <= most else ""
                raise _bad(
                    "displacement",
                    x,
                    f"a contraction of {x:g} m, larger than the wire could ever make "
                    f"({sds} x eps_r x length = {most / 1.5:.3g} m){hint}",
                    "metres",
                )
        if "strain" in cols:
            e = float(np.max(np.abs(cols["strain"])))
            if e > 3.0 * params.eps_r + 0.02:
                hint = " (in percent? give a fraction)" if e / 100.0 <= 3 * params.eps_r + 0.02 else ""
                raise _bad(
                    "strain",
                    e,
                    f"a strain of {e:g}, beyond what the wire could ever make{hint}",
                    "a strain as a fraction",
                )
        if "resistance" in cols:
            strands = int(rig.get("strands_per_channel", 1))
            r_model = params.resistance * strands
            r = float(np.median(cols["resistance"]))
            ratio = r / r_model if r_model > 0 else math.inf
            if not 1.0 / 30.0 < ratio < 30.0:
                hint = (
                    " (in mohm or kohm? give ohm)" if 300 < ratio < 3000 or 1 / 3000 < ratio < 1 / 300 else ""
                )
                raise _bad(
                    "resistance",
                    r,
                    f"a median of {r:g} ohm, {ratio:.3g} x the wire's {r_model:.3g} ohm{hint}",
                    "ohm, within 30x of the wire's resistance",
                )
        if "temperature" in cols and self.measured and "temperature" in self.measured:
            lo = float(np.min(cols["temperature"]))
            if lo > params.ambient_temperature + 200.0:
                raise _bad(
                    "temperature",
                    lo,
                    f"never below {lo:g} C, 200 K above ambient (in kelvin? give C)",
                    "degrees C",
                )
        if "current" in cols:
            i = float(np.max(cols["current"]))
            rpl = params.resistance / params.length
            hot = i * i * rpl / (max(params.h0, 1.0) * math.pi * params.diameter)
            if hot > 1300.0:
                hint = " (in mA? give A)" if hot / 1e6 < 1300.0 else ""
                raise _bad(
                    "current",
                    i,
                    f"{i:g} A would heat the wire {hot:.3g} K above ambient, past melting{hint}",
                    "amperes",
                )
