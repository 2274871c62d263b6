"""Running a validated scenario: the bank it builds, the trace it records, the files it writes."""

from __future__ import annotations

import dataclasses
import io
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import AmmError, ParameterError
from ..files import write_atomic_text
from .scenario import Config, DriveSegment, ankle_geometry, experiment_error, experiment_specs, experiments
from .values import Located

#: Hottest wire temperature a run is trusted to (the wire model's temperature range), C: a run
#: above it (an absurd drive) is reported with a warning.
MODEL_TEMPERATURE_LIMIT = 400.0


@dataclass
class ScenarioResult:
    """What `run_config` produced: the recorded columns and the files written."""

    name: str
    columns: dict[str, Any]
    summary: dict[str, Any]
    files: dict[str, Path] = field(default_factory=dict)


MaskOf = Callable[[DriveSegment], Any]


def build_system(cfg: Config) -> tuple[Any, MaskOf, Any]:
    """(bank, channel mask of a drive segment, geometry or None) of an amm/ankle scenario."""
    from .._core import WireBank
    from .scenario import wire_params

    params = wire_params(cfg)
    doc = cfg.file
    emissivity = 0.0 if doc.convection is None else doc.convection.emissivity
    if cfg.kind == "ankle":
        a = doc.ankle
        geo = ankle_geometry(cfg.located, a, params, cfg.law).replace(sheath=cfg.sheath)
        load = (
            geo.blocked_load()
            if a.blocked
            else geo.load(load_torque=a.load_torque, load_torque_slope=a.load_torque_slope)
        )
        side = dataclasses.replace(geo.amm(), convection=cfg.convection, emissivity=emissivity)
        bank = side.build(1, load=load)

        def mask_ankle(seg: DriveSegment) -> Any:
            n = geo.channels if seg.n is None else seg.n
            m = geo.sds if seg.m is None else seg.m
            return geo.channel_mask(min(n, geo.channels), min(m, geo.sds), seg.direction)

        return bank, mask_ankle, geo
    a_ = doc.amm
    sds, ch = a_.sds, a_.channels
    bank = WireBank(
        params,
        1,
        sds_per_chain=sds,
        channels_per_sds=ch,
        strands_per_channel=a_.strands,
        load=doc.load.build(),
        sampling_resistance=a_.sampling_resistance,
        lead_resistance=a_.lead_resistance,
        silicone_stiffness=a_.silicone_stiffness,
        sheath=cfg.sheath,
        convection=cfg.convection,
        emissivity=emissivity,
        **cfg.law.bank_kwargs(),
    )

    def mask_matrix(seg: DriveSegment) -> Any:
        n = min(ch if seg.n is None else seg.n, ch)
        m = min(sds if seg.m is None else seg.m, sds)
        out = np.zeros(sds * ch)
        for s in range(m):
            out[s * ch : s * ch + n] = 1.0
        return out

    return bank, mask_matrix, None


def run_config(cfg: Config, out: str | Path | None = None, *, plot: bool = True) -> ScenarioResult:
    """Run a scenario; with `out`, write `trace.csv`, `summary.json` and (with `plot`) `trace.png`
    there (experiments write their figure and `result.json`)."""
    outp = Path(out) if out is not None else None
    if outp is not None:
        outp.mkdir(parents=True, exist_ok=True)
    if cfg.kind == "experiment":
        return _run_experiment(cfg, outp, plot)
    bank, mask_of, geo = build_system(cfg)
    skw = cfg.file.solver.advance_keywords()
    rec = cfg.file.output.record_every
    cols: dict[str, list[float]] = {"time_s": [], "temperature_max_C": [], "force_N": [], "current_A": []}
    blocked = geo is not None and cfg.file.ankle.blocked
    if geo is not None:
        cols["angle_deg"] = []
        if blocked:
            cols["torque_Nm"] = []
    else:
        cols["displacement_mm"] = []
    t = 0.0

    def record(volts: Any, amps: Any, driven: Any) -> None:
        """One row; the current is that of the most driven channel (A; 0 with no drive)."""
        cols["time_s"].append(t)
        temp = np.asarray(bank.temperature)[0]
        cols["temperature_max_C"].append(float(temp.max()))
        cols["force_N"].append(float(np.asarray(bank.force)[0, 0]))
        if volts is not None:
            cur = np.asarray(bank.channel_current(volts))[0]
        elif amps is not None:
            cur = np.asarray(amps, dtype=float)
        else:
            cur = None
        cols["current_A"].append(0.0 if cur is None else float(np.max(np.where(driven > 0, cur, 0.0))))
        if geo is not None:
            theta = float(np.asarray(bank.angle)[0])
            cols["angle_deg"].append(float(np.degrees(theta)))
            if blocked:
                cols["torque_Nm"].append(geo.sensor_stiffness * theta)
        else:
            cols["displacement_mm"].append(float(np.asarray(bank.displacement)[0, 0] * 1e3))

    record(None, None, None)
    for seg in cfg.drive:
        dur = seg.duration
        mask = mask_of(seg)
        kw: dict[str, Any] = dict(skw)
        volts = amps = None
        if seg.voltage is not None:
            volts = seg.voltage * mask
            kw["voltage"] = volts[None, :]
        elif seg.current is not None:
            amps = seg.current * mask
            kw["current"] = amps[None, :]
        kw.update(seg.advance_keywords())
        steps = max(1, int(np.ceil(dur / rec - 1e-9)))
        for _ in range(steps):
            bank.advance(dur / steps, **kw)
            if int(np.asarray(bank.status)[0]) != 0:  # failed: the state stays where it failed
                t = float(np.asarray(bank.time)[0])
                record(volts, amps, mask)
                break
            t += dur / steps
            record(volts, amps, mask)
        else:
            continue
        break  # the run stops at a solver failure; the summary says why and when
    arr = {k: np.asarray(v) for k, v in cols.items()}
    summary = _summary(cfg, bank, arr, t)
    res = ScenarioResult(cfg.name, dict(arr), summary)
    if outp is not None:
        # summary.json says the run finished: a stale one goes first and the new one comes last,
        # so a run that dies in between (a full disk) never leaves an old summary beside a new
        # trace; each file is written whole or not at all
        (outp / "summary.json").unlink(missing_ok=True)
        names = list(arr)
        buf = io.StringIO()
        np.savetxt(buf, np.column_stack([arr[n] for n in names]), delimiter=",", header=",".join(names),
                   comments="")
        write_atomic_text(outp / "trace.csv", buf.getvalue())
        res.files = {"trace.csv": outp / "trace.csv"}
        if plot:
            res.files["trace.png"] = _plot(arr, cfg, outp / "trace.png")
        write_atomic_text(outp / "summary.json", json.dumps(summary, indent=1))
        res.files["summary.json"] = outp / "summary.json"
    return res


def _summary(cfg: Config, bank: Any, arr: dict[str, Any], t: float) -> dict[str, Any]:
    status = int(np.asarray(bank.status)[0])
    peak = float(np.asarray(bank.peak_temperature).max())
    summary: dict[str, Any] = {
        "name": cfg.name,
        "kind": cfg.kind,
        "duration_s": t,
        "peak_temperature_C": peak,
        "status": status,
        "status_name": type(bank).status_names()[status],
    }
    warnings: list[str] = []
    if status != 0:
        summary["fail_time_s"] = float(np.asarray(bank.fail_time)[0])
        warnings.append(
            f"the solver failed ({summary['status_name']}) at t = {summary['fail_time_s']:.6g} s of "
            f"{sum(s.duration for s in cfg.drive):g} s; the trace stops there"
        )
    if not peak <= MODEL_TEMPERATURE_LIMIT:
        warnings.append(
            f"peak temperature {peak:.4g} C is beyond the model's range (up to "
            f"{MODEL_TEMPERATURE_LIMIT:g} C; a real wire is damaged long before): lower or shorten the drive"
        )
    summary["warnings"] = warnings
    if "angle_deg" in arr:
        summary["peak_angle_deg"] = float(arr["angle_deg"].max())
        summary["min_angle_deg"] = float(arr["angle_deg"].min())
        summary["final_angle_deg"] = float(arr["angle_deg"][-1])
        if "torque_Nm" in arr:
            summary["peak_torque_Nm"] = float(arr["torque_Nm"].max())
    else:
        summary["peak_displacement_mm"] = float(arr["displacement_mm"].max())
        summary["final_displacement_mm"] = float(arr["displacement_mm"][-1])
    summary["peak_force_N"] = float(arr["force_N"].max())
    return summary


def _plot(arr: dict[str, Any], cfg: Config, path: Path) -> Path:
    """The trace figure in the house style (a `Figure` without pyplot: no backend is chosen)."""
    import matplotlib
    from matplotlib.figure import Figure

    from ..experiments.style import DEG_C, M_COLOURS, OURS, paper_style

    with matplotlib.rc_context(paper_style()):
        fig = Figure(figsize=(4.6, 4.4))
        ax1, ax2 = fig.subplots(2, 1, sharex=True)
        key = "angle_deg" if "angle_deg" in arr else "displacement_mm"
        ax1.plot(arr["time_s"], arr[key], color=OURS)
        ax1.set_ylabel("angle (deg)" if key == "angle_deg" else "displacement (mm)")
        ax1.set_title(cfg.name)
        ax2.plot(arr["time_s"], arr["temperature_max_C"], color=M_COLOURS[0])
        ax2.set_ylabel(f"hottest wire ({DEG_C})")
        ax2.set_xlabel("time (s)")
        fig.tight_layout()
        fig.savefig(path, dpi=150)
    return path


def _run_experiment(cfg: Config, outp: Path | None, plot: bool) -> ScenarioResult:
    from ..experiments.results import figures_of, to_plain

    call = cfg.experiment
    assert call is not None
    fns = experiments()
    fn = fns.get(call.name)
    if fn is None:
        raise cfg.located.error(
            ("experiment", "name"),
            f"unknown experiment {call.name!r} (allowed: {', '.join(fns)})",
            value=call.name,
            allowed=", ".join(fns),
        )
    unknown = set(call.arguments) - set(experiment_specs(fn))
    if unknown:
        raise experiment_error(cfg, f"{call.name}: unknown parameters {sorted(unknown)}")
    try:
        result = fn(**call.arguments)
    except ParameterError as exc:
        key = exc.field if exc.field in call.arguments else None
        raise cfg.located.error(
            ("experiment", key) if key else ("experiment",),
            f"{call.name}: {exc}",
            value=exc.value,
            allowed=exc.allowed,
        ) from exc
    except AmmError:
        raise
    except (TypeError, ValueError) as exc:
        raise experiment_error(cfg, f"{call.name}: {exc}") from exc
    data = to_plain(result)
    summary = {"name": cfg.name, "kind": "experiment", "experiment": call.name}
    res = ScenarioResult(cfg.name, {}, summary)
    if outp is not None:
        write_atomic_text(outp / "result.json", json.dumps(data, indent=1, default=str))
        res.files["result.json"] = outp / "result.json"
        if plot:
            import matplotlib.pyplot as plt

            figs = figures_of(result)
            if call.name == "holding":
                figs.append(result.temperature_figure())
            for i, fig in enumerate(figs):
                p = outp / (f"{call.name}.png" if i == 0 else f"{call.name}_{i}.png")
                fig.savefig(p, dpi=150)
                plt.close(fig)
                res.files[p.name] = p
    return res


__all__ = ["MODEL_TEMPERATURE_LIMIT", "Located", "ScenarioResult", "build_system", "run_config"]
