"""TOML scenarios for `amm simulate`: validated, with errors that name the key and the line.

A scenario is one of three kinds (`[scenario] kind`):

- `"amm"`: one artificial muscle matrix (`[amm]`: sds, channels, strands, resistors, silicone)
  against a load (`[load]`: `kind` = constant, bias_spring, linear_spring, blocked, tabulated);
- `"ankle"`: the bionic ankle (`[ankle]`: any `AnkleGeometry` field, `load_torque`,
  `load_torque_slope`, `blocked`);
- `"experiment"`: one of the paper's experiments by name (`[experiment] name`, e.g. "table1",
  "torque", "holding", or a figure of `amm.experiments.matrix`), other keys passed through.

For "amm" and "ankle", `[[drive]]` segments form the schedule (`duration` s, `voltage` V or
`current` A, `duty`, `n` sets and `m` SDSs driven, `direction` for the ankle), `[solver]` the
integrator (`method`, `dt`, `rtol`, `atol`) and `[output]` the record step (`record_every`).
`[wire]` overrides wire parameters (`preset` = "table_a1" or "flexinol_lt_006", then any
`WireParams` field). Shipped examples: `example_configs()`.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from ._core import WireParams, parameter_names
from .errors import ConfigError

KINDS = ("amm", "ankle", "experiment")
LOAD_KINDS = ("constant", "bias_spring", "linear_spring", "blocked", "tabulated")
TABLES: dict[str, tuple[str, ...]] = {
    "scenario": ("kind", "name", "description"),
    "wire": ("preset", *parameter_names()),
    "amm": ("sds", "channels", "strands", "sampling_resistance", "lead_resistance", "silicone_stiffness"),
    "load": ("kind", "force", "stiffness", "preload", "x", "f"),
    "ankle": (
        "moment_arm",
        "inertia",
        "damping",
        "tendon_stiffness",
        "tendon_preload",
        "gravity_torque",
        "line_stiffness",
        "sensor_stiffness",
        "sds",
        "channels",
        "strands",
        "sampling_resistance",
        "lead_resistance",
        "load_torque",
        "load_torque_slope",
        "blocked",
    ),
    "drive": ("duration", "voltage", "current", "duty", "n", "m", "direction", "pwm", "pwm_period"),
    "solver": ("method", "dt", "rtol", "atol"),
    "output": ("record_every",),
}
INT_KEYS = {"sds", "channels", "strands", "n", "m"}
STR_KEYS = {"kind", "name", "description", "preset", "direction", "method", "pwm"}
BOOL_KEYS = {"blocked"}
LIST_KEYS = {"x", "f"}


def _line_of(text: str, table: str, key: str | None, index: int = 0) -> int | None:
    """Line (1-based) of `key` in `[table]` (or the `index`-th `[[table]]`), else of the header."""
    lines = text.splitlines()
    header = re.compile(r"^\s*\[\[?\s*" + re.escape(table) + r"\s*\]\]?\s*(#.*)?$")
    any_header = re.compile(r"^\s*\[")
    seen = -1
    for i, line in enumerate(lines):
        if header.match(line):
            seen += 1
            if seen != index:
                continue
            if key is None:
                return i + 1
            keyre = re.compile(r"^\s*" + re.escape(key) + r"\s*=")
            for j in range(i + 1, len(lines)):
                if any_header.match(lines[j]):
                    break
                if keyre.match(lines[j]):
                    return j + 1
            return i + 1
    if key is not None and table == "":
        keyre = re.compile(r"^\s*" + re.escape(key) + r"\s*=")
        for i, line in enumerate(lines):
            if keyre.match(line):
                return i + 1
    return None


@dataclass
class Config:
    """A validated scenario. `data` is the parsed TOML; `path` where it came from."""

    kind: str
    data: dict[str, Any]
    path: Path | None = None
    text: str = ""
    drive: list[dict[str, Any]] = field(default_factory=list)

    @property
    def name(self) -> str:
        """The scenario's name (`[scenario] name`, else the file's stem)."""
        n = self.data.get("scenario", {}).get("name")
        return str(n) if n else (self.path.stem if self.path else "scenario")

    def section(self, table: str) -> dict[str, Any]:
        """A table of the scenario (empty when absent)."""
        v = self.data.get(table, {})
        return dict(v) if isinstance(v, dict) else {}


class _Checker:
    def __init__(self, text: str, where: str) -> None:
        self.text = text
        self.where = where

    def fail(self, table: str, key: str | None, msg: str, index: int = 0, array: bool = False) -> ConfigError:
        line = _line_of(self.text, table, key, index)
        if array:
            label = f"[[{table}]] #{index + 1}" + (f" `{key}`" if key else "")
        else:
            label = f"[{table}]" + (f" `{key}`" if key else "") if table else f"`{key}`"
        loc = f"{self.where}:{line}" if line else self.where
        return ConfigError(f"{loc}: {label}: {msg}")

    def table(self, data: dict[str, Any], table: str, index: int = 0, array: bool = False) -> None:
        allowed = TABLES[table]
        for key, value in data.items():
            if key not in allowed:
                raise self.fail(table, key, f"unknown key (allowed: {', '.join(allowed)})", index, array)
            self.value(table, key, value, index, array)

    def value(self, table: str, key: str, value: Any, index: int, array: bool) -> None:
        if key in BOOL_KEYS:
            if not isinstance(value, bool):
                raise self.fail(table, key, f"expected true or false, got {value!r}", index, array)
        elif key in STR_KEYS:
            if not isinstance(value, str):
                raise self.fail(table, key, f"expected a string, got {value!r}", index, array)
        elif key in LIST_KEYS:
            if not (isinstance(value, list) and value and all(_is_number(v) for v in value)):
                raise self.fail(
                    table, key, f"expected a non-empty list of numbers, got {value!r}", index, array
                )
        elif key in INT_KEYS:
            if not (isinstance(value, int) and not isinstance(value, bool) and value >= 0):
                raise self.fail(table, key, f"expected an integer >= 0, got {value!r}", index, array)
        else:
            if not _is_number(value):
                raise self.fail(table, key, f"expected a number, got {value!r}", index, array)
            if float(value) < 0 and key not in ("load_torque", "load_torque_slope"):
                raise self.fail(table, key, f"expected a number >= 0, got {value!r}", index, array)


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def parse_config(text: str, where: str = "<config>", path: Path | None = None) -> Config:
    """Parse and validate a scenario from TOML `text`; raises `ConfigError` naming key and line."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{where}: invalid TOML: {exc}") from exc
    ck = _Checker(text, where)
    known = (*TABLES, "experiment")
    for top, value in data.items():
        if top not in known:
            raise ck.fail("", top, f"unknown table or key (allowed tables: {', '.join(known)})")
        if top == "drive":
            if not isinstance(value, list):
                raise ck.fail("drive", None, "expected [[drive]] segments (an array of tables)")
        elif not isinstance(value, dict):
            raise ck.fail("", top, f"expected a table [{top}]")
    scen = data.get("scenario")
    if not isinstance(scen, dict) or "kind" not in scen:
        raise ck.fail(
            "scenario",
            "kind" if isinstance(scen, dict) else None,
            f"missing: give [scenario] kind = one of {', '.join(KINDS)}",
        )
    ck.table(scen, "scenario")
    kind = scen["kind"]
    if kind not in KINDS:
        raise ck.fail("scenario", "kind", f"{kind!r} is not a kind (allowed: {', '.join(KINDS)})")
    for t in ("wire", "amm", "load", "ankle", "solver", "output"):
        if t in data:
            ck.table(data[t], t)
    if "wire" in data:
        preset = data["wire"].get("preset", "table_a1")
        if preset not in ("table_a1", "flexinol_lt_006"):
            raise ck.fail("wire", "preset", f"{preset!r} (allowed: table_a1, flexinol_lt_006)")
    cfg = Config(kind, data, path, text)
    if kind == "experiment":
        exp = data.get("experiment")
        if not isinstance(exp, dict) or not isinstance(exp.get("name"), str):
            raise ck.fail(
                "experiment",
                "name" if isinstance(exp, dict) else None,
                'missing: give [experiment] name = "table1" (or torque, holding, a matrix figure)',
            )
        return cfg
    if "experiment" in data:
        raise ck.fail("experiment", None, f'[experiment] only goes with kind = "experiment", not {kind!r}')
    if kind == "amm" and "ankle" in data:
        raise ck.fail("ankle", None, '[ankle] only goes with kind = "ankle"')
    if kind == "ankle" and ("load" in data or "amm" in data):
        raise ck.fail(
            "load" if "load" in data else "amm",
            None,
            "an ankle scenario takes its mechanics from [ankle], not [load]/[amm]",
        )
    if kind == "amm":
        load = data.get("load", {"kind": "bias_spring", "stiffness": 500.0})
        lk = load.get("kind")
        if lk not in LOAD_KINDS:
            raise ck.fail("load", "kind", f"{lk!r} (allowed: {', '.join(LOAD_KINDS)})")
        need = {
            "constant": ("force",),
            "bias_spring": ("stiffness",),
            "linear_spring": ("stiffness",),
            "tabulated": ("x", "f"),
            "blocked": (),
        }[lk]
        for key in need:
            if key not in load:
                raise ck.fail("load", None, f"load kind {lk!r} needs `{key}`")
        if lk == "tabulated" and len(load["x"]) != len(load["f"]):
            raise ck.fail("load", "f", f"`x` and `f` differ in length ({len(load['x'])} vs {len(load['f'])})")
    segs = data.get("drive", [])
    if not segs:
        raise ck.fail("drive", None, "missing: give at least one [[drive]] segment with a duration")
    for i, seg in enumerate(segs):
        if not isinstance(seg, dict):
            raise ck.fail("drive", None, "expected a table", i, True)
        ck.table(seg, "drive", i, True)
        if "duration" not in seg:
            raise ck.fail("drive", None, "missing `duration` (s)", i, True)
        if "voltage" in seg and "current" in seg:
            raise ck.fail("drive", "current", "give `voltage` or `current`, not both", i, True)
        if "duty" in seg and not 0 <= float(seg["duty"]) <= 1:
            raise ck.fail("drive", "duty", f"expected 0..1, got {seg['duty']!r}", i, True)
        if "direction" in seg:
            if kind != "ankle":
                raise ck.fail("drive", "direction", "only ankle scenarios have a direction", i, True)
            if seg["direction"] not in ("dorsiflexion", "plantarflexion"):
                raise ck.fail(
                    "drive",
                    "direction",
                    f"{seg['direction']!r} (allowed: dorsiflexion, plantarflexion)",
                    i,
                    True,
                )
        if "pwm" in seg and seg["pwm"] not in ("averaged", "resolved"):
            raise ck.fail("drive", "pwm", f"{seg['pwm']!r} (allowed: averaged, resolved)", i, True)
    meth = data.get("solver", {}).get("method", "adaptive")
    if meth not in ("rk4", "adaptive"):
        raise ck.fail("solver", "method", f"{meth!r} (allowed: rk4, adaptive)")
    rec = data.get("output", {}).get("record_every", 1e-2)
    if not float(rec) > 0:
        raise ck.fail("output", "record_every", f"expected > 0 s, got {rec!r}")
    cfg.drive = [dict(s) for s in segs]
    return cfg


def load_config(path: str | Path) -> Config:
    """Read and validate a scenario file (a path, or the name of a shipped example)."""
    p = Path(path)
    if not p.exists():
        examples = example_configs()
        if str(path) in examples:
            p = examples[str(path)]
        else:
            raise ConfigError(f"{path}: no such file (shipped examples: {', '.join(sorted(examples))})")
    return parse_config(p.read_text(encoding="utf-8"), str(p), p)


def example_configs() -> dict[str, Path]:
    """The example scenarios shipped in `amm/configs`, by name."""
    root = resources.files("amm") / "configs"
    return {Path(str(p)).stem: Path(str(p)) for p in root.iterdir() if str(p).endswith(".toml")}


def wire_params(cfg: Config) -> WireParams:
    """The scenario's wire parameters: the preset with `[wire]` overrides."""
    w = cfg.section("wire")
    preset = w.pop("preset", "table_a1")
    base = WireParams.flexinol_lt_006() if preset == "flexinol_lt_006" else WireParams.table_a1()
    if not w:
        return base
    try:
        return base.replace(**{k: float(v) for k, v in w.items()})
    except ValueError as exc:
        key = next((k for k in w if k in str(exc)), None)
        raise ConfigError(
            f"{cfg.path or '<config>'}:{_line_of(cfg.text, 'wire', key) or '?'}: [wire]: {exc}"
        ) from exc


@dataclass
class ScenarioResult:
    """What `run_config` produced: the recorded columns and the files written."""

    name: str
    columns: dict[str, Any]
    summary: dict[str, Any]
    files: dict[str, Path] = field(default_factory=dict)


def _build(cfg: Config) -> tuple[Any, Any, Any]:
    """(bank, channel mask function, geometry or None) of an amm/ankle scenario."""
    import numpy as np

    from . import Load, WireBank
    from .ankle.geometry import AnkleGeometry

    params = wire_params(cfg)
    if cfg.kind == "ankle":
        a = cfg.section("ankle")
        lt = float(a.pop("load_torque", 0.0))
        slope = float(a.pop("load_torque_slope", 0.0))
        blocked = bool(a.pop("blocked", False))
        try:
            geo = AnkleGeometry(wire=params, **a)
        except (TypeError, ValueError) as exc:
            found = re.search(r"`(\w+)`", str(exc))
            line = _line_of(cfg.text, "ankle", found.group(1) if found else None)
            raise ConfigError(f"{cfg.path or '<config>'}:{line or '?'}: [ankle]: {exc}") from exc
        load = geo.blocked_load() if blocked else geo.load(load_torque=lt, load_torque_slope=slope)
        bank = geo.bank(1, load=load)

        def mask_a(seg: dict[str, Any]) -> Any:
            n = int(seg.get("n", geo.channels))
            m = int(seg.get("m", geo.sds))
            return geo.channel_mask(
                min(n, geo.channels), min(m, geo.sds), seg.get("direction", "dorsiflexion")
            )

        return bank, mask_a, geo
    a = cfg.section("amm")
    sds, ch, st = int(a.get("sds", 1)), int(a.get("channels", 1)), int(a.get("strands", 1))
    ld = cfg.section("load") or {"kind": "bias_spring", "stiffness": 500.0}
    k = ld["kind"]
    if k == "constant":
        load = Load.constant(float(ld["force"]))
    elif k == "bias_spring":
        load = Load.bias_spring(float(ld["stiffness"]), preload=float(ld.get("preload", 0.0)))
    elif k == "linear_spring":
        load = Load.linear_spring(float(ld["stiffness"]), force_at_zero=float(ld.get("preload", 0.0)))
    elif k == "blocked":
        load = Load.blocked()
    else:
        load = Load.tabulated(np.asarray(ld["x"], float), np.asarray(ld["f"], float))
    bank = WireBank(
        params,
        1,
        sds_per_chain=sds,
        channels_per_sds=ch,
        strands_per_channel=st,
        load=load,
        sampling_resistance=float(a.get("sampling_resistance", 1.0)),
        lead_resistance=float(a.get("lead_resistance", 0.0)),
        silicone_stiffness=float(a.get("silicone_stiffness", 0.0)),
    )

    def mask_m(seg: dict[str, Any]) -> Any:
        n = min(int(seg.get("n", ch)), ch)
        m = min(int(seg.get("m", sds)), sds)
        out = np.zeros(sds * ch)
        for s in range(m):
            out[s * ch : s * ch + n] = 1.0
        return out

    return bank, mask_m, None


def run_config(cfg: Config, out: str | Path | None = None, *, plot: bool = True) -> ScenarioResult:
    """Run a scenario; with `out`, write `trace.csv`, `summary.json` and (with `plot`) `trace.png`
    there (experiments write their figure and `result.json`)."""
    import json

    import numpy as np

    outp = Path(out) if out is not None else None
    if outp is not None:
        outp.mkdir(parents=True, exist_ok=True)
    if cfg.kind == "experiment":
        return _run_experiment(cfg, outp, plot)
    bank, mask_of, geo = _build(cfg)
    solver = cfg.section("solver")
    method = solver.get("method", "adaptive")
    skw: dict[str, Any] = {"method": method}
    if method == "rk4":
        skw["dt"] = float(solver.get("dt", 1e-4))
    else:
        skw["rtol"] = float(solver.get("rtol", 1e-6))
        skw["atol"] = float(solver.get("atol", 1e-8))
    rec = float(cfg.section("output").get("record_every", 1e-2))
    cols: dict[str, list[float]] = {"time_s": [], "temperature_max_C": [], "force_N": [], "current_A": []}
    blocked = geo is not None and bool(cfg.section("ankle").get("blocked", False))
    if geo is not None:
        cols["angle_deg"] = []
        if blocked:
            cols["torque_Nm"] = []
    else:
        cols["displacement_mm"] = []
    t = 0.0

    def record(volts: Any, driven: Any) -> None:
        cols["time_s"].append(t)
        temp = np.asarray(bank.temperature)[0]
        cols["temperature_max_C"].append(float(temp.max()))
        cols["force_N"].append(float(np.asarray(bank.force)[0, 0]))
        cur = np.asarray(bank.channel_current(volts))[0] if volts is not None else np.zeros(1)
        cols["current_A"].append(float(np.max(np.where(driven > 0, cur, 0.0))) if volts is not None else 0.0)
        if geo is not None:
            theta = float(np.asarray(bank.angle)[0])
            cols["angle_deg"].append(float(np.degrees(theta)))
            if blocked:
                cols["torque_Nm"].append(geo.sensor_stiffness * theta)
        else:
            cols["displacement_mm"].append(float(np.asarray(bank.displacement)[0, 0] * 1e3))

    record(None, None)
    for seg in cfg.drive:
        dur = float(seg["duration"])
        mask = mask_of(seg)
        kw: dict[str, Any] = dict(skw)
        volts = None
        if "voltage" in seg:
            volts = float(seg["voltage"]) * mask
            kw["voltage"] = volts[None, :]
        elif "current" in seg:
            kw["current"] = (float(seg["current"]) * mask)[None, :]
        if "duty" in seg:
            kw["duty"] = float(seg["duty"])
        if "pwm" in seg:
            kw["pwm"] = seg["pwm"]
        if "pwm_period" in seg:
            kw["pwm_period"] = float(seg["pwm_period"])
        steps = max(1, int(np.ceil(dur / rec - 1e-9)))
        for _ in range(steps):
            bank.advance(dur / steps, **kw)
            t += dur / steps
            record(volts, mask)
    arr = {k: np.asarray(v) for k, v in cols.items()}
    summary: dict[str, Any] = {
        "name": cfg.name,
        "kind": cfg.kind,
        "duration_s": t,
        "peak_temperature_C": float(np.asarray(bank.peak_temperature).max()),
        "status": int(np.asarray(bank.status)[0]),
    }
    if geo is not None:
        summary["peak_angle_deg"] = float(arr["angle_deg"].max())
        summary["min_angle_deg"] = float(arr["angle_deg"].min())
        summary["final_angle_deg"] = float(arr["angle_deg"][-1])
        if blocked:
            summary["peak_torque_Nm"] = float(arr["torque_Nm"].max())
    else:
        summary["peak_displacement_mm"] = float(arr["displacement_mm"].max())
        summary["final_displacement_mm"] = float(arr["displacement_mm"][-1])
    summary["peak_force_N"] = float(arr["force_N"].max())
    res = ScenarioResult(cfg.name, dict(arr), summary)
    if outp is not None:
        names = list(arr)
        np.savetxt(
            outp / "trace.csv",
            np.column_stack([arr[n] for n in names]),
            delimiter=",",
            header=",".join(names),
            comments="",
        )
        (outp / "summary.json").write_text(json.dumps(summary, indent=1), encoding="utf-8")
        res.files = {"trace.csv": outp / "trace.csv", "summary.json": outp / "summary.json"}
        if plot:
            res.files["trace.png"] = _plot(arr, cfg, outp / "trace.png")
    return res


def _plot(arr: dict[str, Any], cfg: Config, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .experiments.ankle import paper_style

    with plt.rc_context(paper_style()):
        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(4.6, 4.4), sharex=True)
        key = "angle_deg" if "angle_deg" in arr else "displacement_mm"
        ax1.plot(arr["time_s"], arr[key], color="#1565c0")
        ax1.set_ylabel("angle (deg)" if key == "angle_deg" else "displacement (mm)")
        ax1.set_title(cfg.name)
        ax2.plot(arr["time_s"], arr["temperature_max_C"], color="#c2185b")
        ax2.set_ylabel("hottest wire (C)")
        ax2.set_xlabel("time (s)")
        fig.tight_layout()
        fig.savefig(path, dpi=150)
        plt.close(fig)
    return path


def _run_experiment(cfg: Config, outp: Path | None, plot: bool) -> ScenarioResult:
    import json

    from .experiments import ankle as ex
    from .reproduce import _figures_of, _plain

    exp = cfg.section("experiment")
    name = exp.pop("name")
    def table2(quick: bool = False) -> Any:
        """Table 2 from Table 1, Fig. 8 and the holds."""
        return ex.table2(ex.table1(quick=quick), ex.torque(quick=quick), ex.holding(quick=quick))

    fns: dict[str, Any] = {"table1": ex.table1, "torque": ex.torque, "holding": ex.holding, "table2": table2}
    fn = fns.get(name)
    if fn is None:
        try:
            from .experiments import matrix as mx

            fn = getattr(mx, name, None)
        except ImportError:
            fn = None
    if fn is None or not callable(fn):
        raise ConfigError(
            f"{cfg.path or '<config>'}:{_line_of(cfg.text, 'experiment', 'name') or '?'}: "
            f"[experiment] `name`: unknown experiment {name!r} (allowed: {', '.join(fns)} "
            "and the figures of amm.experiments.matrix)"
        )
    try:
        result = fn(**exp)
    except TypeError as exc:
        raise ConfigError(f"{cfg.path or '<config>'}: [experiment]: {exc}") from exc
    data = _plain(result)
    summary = {"name": cfg.name, "kind": "experiment", "experiment": name}
    res = ScenarioResult(cfg.name, {}, summary)
    if outp is not None:
        (outp / "result.json").write_text(json.dumps(data, indent=1, default=str), encoding="utf-8")
        res.files["result.json"] = outp / "result.json"
        if plot:
            import matplotlib.pyplot as plt

            figs = _figures_of(result)
            if name == "holding":
                figs.append(result.temperature_figure())
            for i, fig in enumerate(figs):
                p = outp / (f"{name}.png" if i == 0 else f"{name}_{i}.png")
                fig.savefig(p, dpi=150)
                plt.close(fig)
                res.files[p.name] = p
    return res
