"""The design report: search, Pareto front, chosen design, bandwidth and the walking check.

`design_report(problem, out)` runs everything a target file asks and writes into `out`:
`report.md`, `results.json`, `evaluations.jsonl` (the resumable cache), and the figures
`pareto.png`, `chosen_response.png`, `bode.png` (the paper's ankle and the chosen design) and
`walking.png`. Every number in the text comes from these runs. `beyond_the_paper(out)` is the
part a paper reproduction can call: the paper's ankle's bandwidth with its plain statement.
"""

from __future__ import annotations

import json
import platform
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import paper
from ..ankle import DERIVED_MOMENT_ARM, AnkleGeometry
from ..errors import ParameterError
from ..experiments.style import DEG_C
from ..machine import cpu_model
from .bandwidth import (
    FOLLOW_RMS_FRACTION,
    HALF_POWER,
    BandwidthResult,
    ankle_bandwidth,
    cast_heat_capacity,
    cast_resistance,
    design_wire,
    settling_time,
    thermal_corner,
    thermal_time_constant,
    with_outer_h,
)
from .figures import plot_bode, plot_pareto, plot_response, plot_walking
from .model import Design, design_sheath, resistance_per_length
from .search import METRICS, SearchResult, search, tracker_settings
from .targets import BandwidthSettings, DesignProblem
from .tracking import TrackerSettings

#: The paper's ankle as a design: 4 SDSs x 4 channels x 2 strands of 0.15 mm, 80 mm wire, the moment
#: arm derived from Table 1 (amm.ankle.DERIVED_MOMENT_ARM).
PAPER_DESIGN = Design(4, 4, 2, 0.15e-3, 0.08, DERIVED_MOMENT_ARM)
#: The same ankle with its SDSs cast as in the paper: the 2.4 mm Ecoflex 00-30 sheet (section 3.1).
PAPER_CAST_DESIGN = Design(4, 4, 2, 0.15e-3, 0.08, DERIVED_MOMENT_ARM, paper.SDS_HEIGHT_MM * 1e-3)
#: The paper's cycle: 0.3 s heating and 6 s cooling (section 4.2), as a cadence, Hz.
PAPER_CYCLE_HZ = 1.0 / (paper.TABLE1_HEAT_S + paper.TABLE1_COOL_S)
#: Lowest frequency of a `quick` sweep of the paper's ankle, Hz.
QUICK_LOWEST_HZ = 0.1
#: The one h of a `quick` sweep of the cast ankle, W/(m^2 K): over a quick sweep's 15 s the
#: cast's sheets barely warm (their time constant is 6 to 60 s over the sweep's h), and the full
#: sweep's gains differ by at most 0.2 across 30 to 1000 W/(m^2 K).
QUICK_CAST_H = 100.0
#: The sweep of the paper's actuator as built (`AnkleGeometry.paper_actuator()`: `brinson` wires
#: cast in Ecoflex 00-30, the antagonist its real wires on the line): the core steps that law on
#: its scalar path (12-18 ms of CPU per 64-wire ankle step while it transforms, at the tracker's
#: 1 ms), so it runs fewer points than the paper's model, at one h (`QUICK_CAST_H`), lasting
#: `BUILT_MIN_DURATION_S` (`--quick`: its one frequency, `BUILT_QUICK_DURATION_S`).
BUILT_FREQUENCIES_HZ = (0.5, 1.0)
BUILT_QUICK_FREQUENCIES_HZ = (1.0,)
BUILT_MIN_DURATION_S = 4.0
BUILT_QUICK_DURATION_S = 2.0


def _fmt_bw(x: float, fmax: float, fmin: float) -> str:
    if np.isinf(x):
        return f"> {fmax:g} Hz"
    if np.isnan(x):
        return f"< {fmin:g} Hz"
    return f"{x:.2f} Hz"


def bandwidth_sentence(bw: BandwidthResult, cadence_hz: float | None = None) -> str:
    """Plain words on a sweep: per h, the frequency up to which the RMS error stays within
    `FOLLOW_RMS_FRACTION` of the reference's RMS (and the -3 dB bandwidth); whether `cadence_hz`
    is followed."""
    f = bw.frequencies
    parts = []
    for i, h in enumerate(bw.h_values):
        parts.append(
            f"{_fmt_bw(bw.tracking_bandwidth_hz[i], f[-1], f[0])} at h = {h:g} W/(m2 K) "
            f"(-3 dB: {_fmt_bw(bw.bandwidth_hz[i], f[-1], f[0])})"
        )
    s = (
        f"{bw.label[:1].upper() + bw.label[1:]} follows +-{bw.amplitude_deg:g} deg around "
        f"{bw.set_angle_deg:g} deg with an RMS error within {FOLLOW_RMS_FRACTION:.0%} of the "
        "reference's RMS up to " + ", ".join(parts)
    )
    if cadence_hz is not None:
        ok = bw.followed(cadence_hz)
        yes = [f"{h:g}" for h, o in zip(bw.h_values, ok, strict=True) if o]
        s += (
            f". At {cadence_hz:.2f} Hz it follows for h = {', '.join(yes)} W/(m2 K)"
            if yes
            else f". At {cadence_hz:.2f} Hz it follows at no h of the sweep"
        )
    return s + "."


@dataclass
class WalkingCheck:
    """Designs tracking `+-amplitude` at `frequency` for each h: `gain[design, h]`,
    `power[design, h]` W, `peak_temperature[design, h]` C, `rms[design, h]` deg."""

    frequency: float
    amplitude_deg: float
    h_values: np.ndarray
    designs: list[Design]
    gain: np.ndarray
    power: np.ndarray
    peak_temperature: np.ndarray
    rms: np.ndarray
    wall_s: float
    rms_fraction: float = FOLLOW_RMS_FRACTION

    def follows(self, i: int, j: int) -> bool:
        """Design `i` at h `j` follows: gain within -3 dB (>= 1/sqrt 2) AND an RMS error at most
        `rms_fraction` of the reference's own RMS (`amplitude / sqrt 2`), so an overshooting loop
        (gain above 1) with a large error does not count."""
        return bool(
            self.gain[i, j] >= HALF_POWER
            and self.rms[i, j] <= self.rms_fraction * self.amplitude_deg / np.sqrt(2)
        )

    def reaching(self) -> list[tuple[int, int]]:
        """(design, h) pairs that follow the walking frequency."""
        return [
            (i, j) for i in range(len(self.designs)) for j in range(self.h_values.size) if self.follows(i, j)
        ]


def walking_check(
    designs: Sequence[Design], problem: DesignProblem, settings: TrackerSettings
) -> WalkingCheck:
    """Every design of `designs` at the walking frequency for every h of the bandwidth settings
    (one bank per design: systems = h values; two cycles settle, one is measured). A cast design
    first runs for its warm-up at the sweep's lowest h (`settling_time`) and its last cycle is
    measured: a cold cast is a heat sink that a walker wearing it for minutes no longer has."""
    bws: BandwidthSettings = problem.bandwidth
    f = bws.walking_hz
    t0 = time.perf_counter()
    g, p, tp, rms = [], [], [], []
    for d in designs:
        settle = 2.0
        if d.cast:
            warm_up = max(settling_time(d, problem.ankle.wire, h) for h in bws.h)
            settle = max(settle, float(np.ceil(warm_up * f)))
        bw = ankle_bandwidth(
            d,
            problem.ankle,
            frequencies=[f],
            h_values=bws.h,
            amplitude_deg=bws.amplitude_deg,
            set_angle_deg=bws.set_angle_deg,
            settings=settings,
            settle_cycles=settle,
            min_duration=(settle + 1.0) / f,
        )
        g.append(bw.gain[:, 0])
        p.append(bw.mean_power[:, 0])
        tp.append(bw.peak_temperature[:, 0])
        rms.append(bw.rms_error_deg[:, 0])
    return WalkingCheck(
        f,
        bws.amplitude_deg,
        np.asarray(bws.h),
        list(designs),
        np.array(g),
        np.array(p),
        np.array(tp),
        np.array(rms),
        time.perf_counter() - t0,
    )


def walking_candidates(res: SearchResult, at_least: int = 4) -> list[Design]:
    """The front's designs, topped up (when the front has fewer than `at_least`) with the lowest-RMS
    designs that meet every target but the RMS error (a cycle time the search could not meet at the
    target's h may still be met at another)."""
    chosen = [res.evaluations[i].design for i in res.front]
    if len(chosen) < at_least:
        rest = [
            e
            for e in res.evaluations
            if e.design not in chosen
            and all(v <= 0 for k, v in e.constraints.items() if k != "rms_error_deg")
        ]
        rest.sort(key=lambda e: e.metrics["rms_error_deg"])
        chosen += [e.design for e in rest[: at_least - len(chosen)]]
    return chosen


@dataclass
class DesignReport:
    out: Path
    report_md: Path
    results_json: Path
    figures: dict[str, Path] = field(default_factory=dict)
    result: SearchResult | None = None
    paper_bandwidth: BandwidthResult | None = None
    chosen_bandwidth: BandwidthResult | None = None
    paper_cast_bandwidth: BandwidthResult | None = None
    walking: WalkingCheck | None = None


def _sweep_settings(problem: DesignProblem) -> TrackerSettings:
    return tracker_settings(problem)


def paper_bandwidth(
    problem: DesignProblem | None = None,
    *,
    quick: bool = False,
    progress: Callable[[float], None] | None = None,
    cast: bool = False,
) -> tuple[BandwidthResult, str]:
    """The paper's ankle's closed-loop bandwidth (one bank) and its plain sentence; with `cast`,
    the same ankle with its SDSs in their 2.4 mm silicone sheet (`PAPER_CAST_DESIGN`, one bank
    per h: the sheet's faces lose heat with h).

    `quick` keeps only the sweep's frequencies from `QUICK_LOWEST_HZ` up: the run lasts 1.5 cycles
    of the lowest frequency, so dropping 0.02 and 0.05 Hz shortens it five-fold (the -3 dB and
    tracking bandwidths, about 1 Hz and above, are still inside the sweep); a quick cast sweep
    also runs at `QUICK_CAST_H` only (a cast bank is about 30 times slower than a bare one)."""
    from .targets import Space, Targets

    problem = problem or DesignProblem(Targets(), Space())
    bws = problem.bandwidth
    frequencies = [f for f in bws.frequencies_hz if not quick or f >= QUICK_LOWEST_HZ]
    h_values = (QUICK_CAST_H,) if quick and cast else bws.h
    bw = ankle_bandwidth(
        PAPER_CAST_DESIGN if cast else PAPER_DESIGN,
        problem.ankle,
        frequencies=frequencies,
        h_values=h_values,
        amplitude_deg=bws.amplitude_deg,
        set_angle_deg=bws.set_angle_deg,
        settings=_sweep_settings(problem),
        label="the paper's cast ankle" if cast else "the paper's ankle",
        progress=progress,
    )
    return bw, bandwidth_sentence(bw, PAPER_CYCLE_HZ)


def built_design(ankle: AnkleGeometry) -> Design:
    """The paper's cast ankle as a design on `ankle`'s moment arm (the actuator as built: its
    rigid lever on the installed stroke, `AnkleGeometry.paper_actuator()`)."""
    d = PAPER_CAST_DESIGN
    return Design(d.sds, d.channels, d.strands, d.diameter, d.length, ankle.moment_arm, d.sheath_thickness)


def built_bandwidth(
    problem: DesignProblem | None = None,
    *,
    quick: bool = False,
    progress: Callable[[float], None] | None = None,
) -> tuple[BandwidthResult, str]:
    """The closed-loop bandwidth of the paper's actuator as built (`AnkleGeometry.paper_actuator()`
    with the problem's wire: `brinson` wires cast in the 2.4 mm sheet, the antagonist the other
    AMM's real wires, which the agonist must detwin, on the 1e4 N/m line, the rigid-lever moment
    arm) under the same closed loop and reference as `paper_bandwidth`, at `BUILT_FREQUENCIES_HZ`
    and one h (`QUICK_CAST_H`), and its plain sentence; `quick`: `BUILT_QUICK_FREQUENCIES_HZ` over
    `BUILT_QUICK_DURATION_S`."""
    from .targets import Space, Targets

    problem = problem or DesignProblem(Targets(), Space())
    bws = problem.bandwidth
    ankle = AnkleGeometry.paper_actuator(wire=problem.ankle.wire)
    bw = ankle_bandwidth(
        built_design(ankle),
        ankle,
        frequencies=BUILT_QUICK_FREQUENCIES_HZ if quick else BUILT_FREQUENCIES_HZ,
        h_values=(QUICK_CAST_H,),
        amplitude_deg=bws.amplitude_deg,
        set_angle_deg=bws.set_angle_deg,
        min_duration=BUILT_QUICK_DURATION_S if quick else BUILT_MIN_DURATION_S,
        settings=_sweep_settings(problem),
        label="the paper's actuator as built",
        progress=progress,
    )
    return bw, bandwidth_sentence(bw, PAPER_CYCLE_HZ)


def _sheath_sentence(problem: DesignProblem) -> str:
    th = problem.space.sheath_thickness
    if not any(t > 0 for t in th):
        return (
            "Sheath thickness: 0 only (bare SDSs in air at the target's h); give values above 0 in "
            "`sheath_thickness_mm` to search SDSs cast in silicone."
        )
    return (
        f"Sheath thickness: {', '.join(f'{t * 1e3:g}' for t in th)} mm (0: bare). A cast SDS is the "
        "paper's Ecoflex 00-30 sheet made that thick at its wire pitch (docs/design.md); its faces "
        f"lose heat with the target's h = {problem.targets.h0:g} W/(m2 K) instead of the wire's own "
        "convection, and each thickness and diameter is a bank of its own."
    )


def settled_wire_temperature(design: Design, ankle: AnkleGeometry, h: float, supply_power: float) -> float:
    """Mean temperature (over time and over its wires) of a cast design run for long at
    `supply_power` W with its faces at `h`, C: `T0 + R P_w / N`, `R` the cell's `cast_resistance`,
    `N` the wires, `P_w` the wires' share of the supply power at their cold resistance (the rest
    heats the leads and the sampling resistor). Exact for the time mean of a linear cell in a
    periodic state, where the latent heat nets to zero over whole cycles."""
    wire = design_wire(ankle.wire, design)
    cell = design_sheath(design.sheath_thickness, design.diameter, h)
    if cell is None:
        raise ParameterError(
            f"invalid `design`: {design.label()} is bare", field="sheath_thickness", value=0.0, allowed="> 0"
        )
    strands = design.strands * float(resistance_per_length(ankle.wire, design.diameter)) * design.length
    share = strands / (strands + ankle.lead_resistance + ankle.sampling_resistance)
    return wire.ambient_temperature + cast_resistance(wire, cell) * supply_power * share / design.wires


def cast_sentence(bw: BandwidthResult, design: Design, ankle: AnkleGeometry) -> str:
    """Plain words on what a cast sweep from a cold cast does not show: the warm-up
    (`settling_time`) and the wires' settled mean temperature at the sweep's largest power
    (`settled_wire_temperature`) against the martensite start `M_s`."""
    wire = ankle.wire
    parts = []
    for j, h in enumerate(bw.h_values):
        p = float(np.nanmax(bw.mean_power[j]))
        parts.append(
            f"h = {h:g}: {settled_wire_temperature(design, ankle, float(h), p):.0f} {DEG_C} at {p:.0f} W "
            f"(warm-up {settling_time(design, wire, float(h)):.0f} s)"
        )
    return (
        f"This sweep starts from a cold cast and lasts {bw.duration_s:.0f} s: the silicone next to "
        "each wire is still a heat sink. Run for long at the sweep's largest mean power, the wires' "
        "mean temperature settles at "
        + "; ".join(parts)
        + f" (warm-up: three dominant time constants of the cell). Where that is above M_s = "
        f"{wire.m_s:g} {DEG_C}, the wires cannot cool into martensite and the worn cast ankle locks, "
        "whatever this sweep shows (`amm design`'s walking check runs cast designs past their warm-up)."
    )


def beyond_the_paper(
    out: str | Path, problem: DesignProblem | None = None, *, progress: bool = False, quick: bool = False
) -> tuple[BandwidthResult, Path, str]:
    """The paper's ankle's closed-loop bandwidth (one bank) with its figure `out/bode_paper.png`
    and plain sentence (`paper_bandwidth`)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    bw, sentence = paper_bandwidth(problem, quick=quick, progress=_bar("bandwidth: paper's ankle", progress))
    return bw, plot_bode([bw], out / "bode_paper.png"), sentence


def _bar(desc: str, enabled: bool) -> Any:
    if not enabled:
        return None
    from tqdm.auto import tqdm

    bar = tqdm(total=1000, desc=desc, unit="‰")

    def update(frac: float) -> None:
        bar.n = int(1000 * frac)
        bar.refresh()
        if frac >= 1:
            bar.close()

    return update


def design_report(
    problem: DesignProblem,
    out: str | Path,
    *,
    progress: bool = False,
    bandwidth: bool = True,
    walking: bool = True,
    argv: Sequence[str] | None = None,
) -> DesignReport:
    """Search, plot and write the report (see the module docstring)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t_all = time.perf_counter()
    rep = DesignReport(out, out / "report.md", out / "results.json")
    res = search(problem, cache_path=out / "evaluations.jsonl", progress=progress)
    rep.result = res
    rep.figures["pareto"] = plot_pareto(res, out / "pareto.png")
    settings = _sweep_settings(problem)
    chosen = res.evaluations[res.chosen].design if res.chosen is not None else None
    if chosen is not None:
        rep.figures["chosen_response"] = plot_response(problem, chosen, out / "chosen_response.png")
    times: dict[str, float] = {"search_s": res.wall_s}
    if bandwidth:
        bws = problem.bandwidth
        rep.paper_bandwidth, _ = paper_bandwidth(problem, progress=_bar("bandwidth: paper's ankle", progress))
        times["paper_bandwidth_s"] = rep.paper_bandwidth.wall_s
        rep.paper_cast_bandwidth, _ = paper_bandwidth(
            problem, cast=True, progress=_bar("bandwidth: paper's cast ankle", progress)
        )
        times["paper_cast_bandwidth_s"] = rep.paper_cast_bandwidth.wall_s
        rep.figures["bode_paper"] = plot_bode(
            [rep.paper_bandwidth, rep.paper_cast_bandwidth], out / "bode_paper.png"
        )
        sweeps = [rep.paper_bandwidth, rep.paper_cast_bandwidth]
        if chosen is not None:
            rep.chosen_bandwidth = ankle_bandwidth(
                chosen,
                problem.ankle,
                frequencies=bws.frequencies_hz,
                h_values=bws.h,
                amplitude_deg=bws.amplitude_deg,
                set_angle_deg=bws.set_angle_deg,
                settings=settings,
                label="the chosen design",
                progress=_bar("bandwidth: chosen design", progress),
            )
            times["chosen_bandwidth_s"] = rep.chosen_bandwidth.wall_s
            sweeps.append(rep.chosen_bandwidth)
        rep.figures["bode"] = plot_bode(sweeps, out / "bode.png")
    if walking:
        rep.walking = walking_check(
            [PAPER_DESIGN, PAPER_CAST_DESIGN, *walking_candidates(res)], problem, settings
        )
        times["walking_s"] = rep.walking.wall_s
        rep.figures["walking"] = plot_walking(rep.walking, out / "walking.png")
    times["total_s"] = time.perf_counter() - t_all
    _write(rep, problem, times, argv)
    return rep


# --- text ------------------------------------------------------------------------------------------


def _references(w: WalkingCheck) -> int:
    """How many of the walking check's first designs are the paper's ankle (bare, cast)."""
    return sum(1 for d in w.designs[:2] if d in (PAPER_DESIGN, PAPER_CAST_DESIGN))


def _walking_name(w: WalkingCheck, i: int) -> str:
    if i < _references(w):
        return "paper's cast ankle: " if w.designs[i].cast else "paper's ankle: "
    return ""


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return lines


def _write(
    rep: DesignReport, problem: DesignProblem, times: dict[str, float], argv: Sequence[str] | None
) -> None:
    res = rep.result
    assert res is not None
    t = problem.targets
    L: list[str] = ["# amm design report", ""]
    if argv:
        L += [f"Command: `amm {' '.join(argv)}`", ""]
    L += [
        f"Target file: `{problem.source}`. CPU: {cpu_model()} ({platform.machine()}). "
        f"Run time {times['total_s']:.0f} s ("
        + ", ".join(f"{k[:-2]} {v:.0f} s" for k, v in times.items() if k != "total_s")
        + ").",
        "",
    ]
    L += ["## Targets", ""]
    L += _table(
        ["target", "value"],
        [
            ["range of motion", f"{t.range_of_motion_deg[0]:g} to {t.range_of_motion_deg[1]:g} deg"],
            [
                "torque",
                f"{t.torque_Nm:g} N m towards {t.torque_angle_deg:g} deg, "
                f"hold error <= {t.hold_error_deg:g} deg",
            ],
            ["cycle time", f"{t.cycle_time_s:g} s, RMS tracking error <= {t.rms_tolerance_deg:.3g} deg"],
            ["peak temperature", f"<= {t.max_temperature_C:g} {DEG_C}"],
            ["mean electrical power", f"<= {t.max_power_W:g} W"],
            ["wire stress", f"<= {t.max_stress_MPa:g} MPa (vendor guidance 172-190 MPa)"],
            ["convection, supply", f"h = {t.h0:g} W/(m2 K), {t.supply_voltage:g} V"],
        ],
    )
    L += ["", "## Design search", ""]
    n_feas = int(res.feasible_mask().sum()) if res.evaluations else 0
    L += [
        f"{res.method} over a space of {problem.space.size} designs: {len(res.evaluations)} evaluated "
        f"(two tests each, one bank per topology and sheath), {n_feas} feasible, in {res.wall_s:.0f} s. "
        f"Objectives: {', '.join(problem.search.objectives)} (minimised). "
        "Each design is tested by tracking the target range of motion as a sine of the cycle time "
        "(unloaded, second cycle measured) and by a ramp-and-hold to the torque angle under the "
        "torque; see docs/design.md.",
        "",
    ]
    L += [_sheath_sentence(problem), ""]
    L += ["![Pareto front](pareto.png)", "", "### Pareto front", ""]
    rows = []
    for i in res.front:
        e = res.evaluations[i]
        m = e.metrics
        rows.append(
            [
                e.design.label() + (" **(chosen)**" if i == res.chosen else ""),
                f"{m['power_W']:.2f}",
                f"{m['rms_error_deg']:.2f}",
                f"{m['rom_min_deg']:.1f} / {m['rom_max_deg']:.1f}",
                f"{m['hold_error_deg']:.2f}",
                f"{m['peak_temperature_C']:.1f}",
                f"{m['max_stress_MPa']:.0f}",
                f"{m['mass_g']:.2f}",
            ]
        )
    L += (
        _table(
            [
                "design (m x n x k)",
                "power W",
                "RMS deg",
                "angle min/max deg",
                "hold err deg",
                f"peak {DEG_C}",
                "stress MPa",
                "NiTi g",
            ],
            rows,
        )
        if rows
        else [
            "No design of the space meets every target. The closest (lowest sum of normalised violations):",
            "",
        ]
    )
    if not rows and res.evaluations:
        viol = [sum(max(v, 0) for v in e.constraints.values()) for e in res.evaluations]
        e = res.evaluations[int(np.argmin(viol))]
        L += [
            f"{e.design.label()}: " + ", ".join(f"{k} {v:.3g}" for k, v in e.metrics.items()),
            "",
            "Violations (relative to the target): "
            + ", ".join(f"{k} by {v:.0%}" for k, v in e.constraints.items() if v > 0),
        ]
    if res.chosen is not None:
        L += [
            "",
            f"Chosen: the front's lowest {problem.search.objectives[0]}: "
            f"{res.evaluations[res.chosen].design.label()}.",
            "",
            "![chosen design](chosen_response.png)",
        ]
    L += ["", "## Bandwidth", ""]
    bw_rows = []
    for bw in (rep.paper_bandwidth, rep.paper_cast_bandwidth, rep.chosen_bandwidth):
        if bw is None:
            continue
        f = bw.frequencies
        for j, h in enumerate(bw.h_values):
            bw_rows.append(
                [
                    bw.label,
                    f"{h:g}",
                    _fmt_bw(bw.tracking_bandwidth_hz[j], f[-1], f[0]),
                    _fmt_bw(bw.bandwidth_hz[j], f[-1], f[0]),
                    f"{bw.peak_temperature[j].max():.1f}",
                    f"{bw.mean_power[j].max():.1f}",
                ]
            )
    if bw_rows:
        pb = rep.paper_bandwidth
        assert pb is not None
        L += [
            f"The ankle under its closed loop (docs/design.md, tracking controller) follows "
            f"+-{pb.amplitude_deg:g} deg around {pb.set_angle_deg:g} deg at "
            f"{', '.join(f'{x:g}' for x in pb.frequencies)} Hz; all frequencies and h of a bare sweep are "
            f"one bank ({pb.frequencies.size * pb.h_values.size} ankles, {pb.duration_s:.0f} s simulated, "
            f"{pb.wall_s:.0f} s wall), a cast sweep takes one bank per h (its sheets' faces lose heat "
            "with h; the core takes one sheath per bank). Gain and phase are those of the angle's "
            "fundamental.",
            "",
        ]
        L += _table(
            [
                "ankle",
                "h W/(m2 K)",
                f"RMS <= {FOLLOW_RMS_FRACTION:.0%} up to",
                "-3 dB bandwidth",
                f"peak {DEG_C} (sweep)",
                "max mean power W",
            ],
            bw_rows,
        )
        wire = problem.ankle.wire
        cast = design_sheath(PAPER_CAST_DESIGN.sheath_thickness, wire.diameter, 10.0)
        assert cast is not None
        c_wire = wire.density * wire.specific_heat * np.pi * wire.diameter**2 / 4 * wire.length
        L += [
            "",
            "For reference, the 0.15 mm wire's own thermal corner (the frequency at which its "
            "temperature's response to power falls to -3 dB): bare, `1 / (2 pi tau)` with "
            '`tau = rho c d / (4 h)` (docs/model.md, "Heat balance"); cast in the paper\'s 2.4 mm '
            "sheet, the root of the exact transfer of the wire and its silicone cell (Bessel "
            "functions, `amm.design.cast_wire_transfer`), with the lumped `C_cell R` of wire and cell "
            "beside it. Both are checked against the simulated heat balance in "
            "tests/test_design_bandwidth.py. The cast's corner is lower (its heat capacity is about "
            f"{cast_heat_capacity(wire, cast) / c_wire:.0f} "
            "times the wire's), but at high frequency its impedance is lower too: the silicone next to "
            "the wire takes heat faster than air does.",
            "",
        ]
        L += _table(
            ["h W/(m2 K)", "bare tau s", "bare corner Hz", "cast corner Hz", "cast lumped C R s"],
            [
                [
                    f"{h:g}",
                    f"{thermal_time_constant(wire, h):.3f}",
                    f"{thermal_corner(wire, h):.3f}",
                    f"{thermal_corner(wire, h, cast):.4f}",
                    f"{cast_heat_capacity(wire, cast) * cast_resistance(wire, with_outer_h(cast, h)):.1f}",
                ]
                for h in pb.h_values
            ],
        )
        L += [
            "",
            "![Bode](bode.png)",
            "",
            "**Which cadence the paper's ankle can follow.** "
            + bandwidth_sentence(pb, PAPER_CYCLE_HZ)
            + f" (The paper's own cycle, 0.3 s heating and 6 s cooling, is {PAPER_CYCLE_HZ:.2f} Hz.)",
            "",
        ]
        if rep.paper_cast_bandwidth is not None:
            cb = rep.paper_cast_bandwidth
            L += [
                "**Cast in its silicone, as built.** "
                + bandwidth_sentence(cb, PAPER_CYCLE_HZ)
                + " "
                + cast_sentence(cb, PAPER_CAST_DESIGN, problem.ankle),
                "",
            ]
        if rep.chosen_bandwidth is not None:
            L += [bandwidth_sentence(rep.chosen_bandwidth, problem.bandwidth.walking_hz), ""]
    w = rep.walking
    if w is not None:
        L += [f"## Walking: +-{w.amplitude_deg:g} deg at {w.frequency:g} Hz", ""]
        rows = []
        for i, d in enumerate(w.designs):
            for j, h in enumerate(w.h_values):
                rows.append(
                    [
                        _walking_name(w, i) + d.label(),
                        f"{h:g}",
                        f"{w.gain[i, j]:.2f}",
                        "yes" if w.follows(i, j) else "no",
                        f"{w.power[i, j]:.1f}",
                        f"{w.peak_temperature[i, j]:.1f}",
                        f"{w.rms[i, j]:.2f}",
                    ]
                )
        L += [
            "Designs checked: the paper's ankle, the Pareto front and, when the front has fewer than "
            "four, the lowest-RMS designs that meet every other target. "
            f"A design follows when its gain is within -3 dB and its RMS error is at most "
            f"{w.rms_fraction:.0%} of the reference's RMS "
            f"({w.rms_fraction * w.amplitude_deg / np.sqrt(2):.2f} deg).",
            "",
        ]
        L += _table(
            ["design", "h W/(m2 K)", "gain", "follows", "mean power W", f"peak {DEG_C}", "RMS deg"], rows
        )
        n_ref = _references(w)
        reach = [(i, j) for i, j in w.reaching() if i >= n_ref]
        L += [""]
        if reach:
            best = min(reach, key=lambda ij: w.power[ij])
            i, j = best
            L += [
                f"**{len({i for i, _ in reach})} of the {len(w.designs) - n_ref} designs checked reach "
                f"{w.frequency:g} Hz** at some h of the sweep; the least power: {w.designs[i].label()} at "
                f"h = {w.h_values[j]:g} W/(m2 K), {w.power[i, j]:.1f} W mean, "
                f"peak {w.peak_temperature[i, j]:.1f} "
                f"{DEG_C}, gain {w.gain[i, j]:.2f}. Lowest h at which any does: "
                f"{min(w.h_values[j] for _, j in reach):g} W/(m2 K)."
            ]
        else:
            L += [f"**No design checked reaches {w.frequency:g} Hz** at any h of the sweep."]
        L += [""]
        for i in range(n_ref):
            ok = [w.h_values[j] for j in range(w.h_values.size) if w.follows(i, j)]
            L += [
                f"{_walking_name(w, i)[:-2].capitalize()} at {w.frequency:g} Hz: "
                + (
                    f"follows at h = {', '.join(f'{h:g}' for h in ok)} W/(m2 K)."
                    if ok
                    else "does not follow at any h of the sweep."
                ),
            ]
        L += [
            "",
            "![walking](walking.png)",
            "",
        ]
    L += [
        "## What this does not model",
        "",
        "- The cast: radial conduction in each wire's own cell of the sheet, the sheet's edges and "
        "the silicone beyond the plates neglected, one `h` on its faces (docs/physics.md, "
        '"Silicone sheath"); the closed loop of a cast bank runs RK4 at 1 ms (docs/design.md).',
        "- Idealised feedback: the controller reads the true angle and strand temperatures; the PWM is "
        "cycle-averaged.",
        "- Liang-Rogers wire with the antagonist's give lumped into a tendon spring (docs/model.md, "
        '"Constitutive law"); no fatigue over the cycles.',
        "",
    ]
    rep.report_md.write_text("\n".join(L), encoding="utf-8")
    results: dict[str, Any] = {
        "source": problem.source,
        "cpu": cpu_model(),
        "times_s": times,
        "method": res.method,
        "space_size": problem.space.size,
        "evaluated": len(res.evaluations),
        "feasible": n_feas,
        "metrics": list(METRICS),
        "front": [
            {"design": res.evaluations[i].design.to_dict(), **res.evaluations[i].metrics} for i in res.front
        ],
        "chosen": None if res.chosen is None else res.evaluations[res.chosen].design.to_dict(),
        "paper_bandwidth": rep.paper_bandwidth.to_dict() if rep.paper_bandwidth else None,
        "chosen_bandwidth": rep.chosen_bandwidth.to_dict() if rep.chosen_bandwidth else None,
        "paper_cast_bandwidth": rep.paper_cast_bandwidth.to_dict() if rep.paper_cast_bandwidth else None,
    }
    if w is not None:
        results["walking"] = {
            "frequency_hz": w.frequency,
            "h": w.h_values.tolist(),
            "designs": [d.to_dict() for d in w.designs],
            "gain": w.gain.tolist(),
            "power_W": w.power.tolist(),
            "rms_error_deg": w.rms.tolist(),
            "follows": [[w.follows(i, j) for j in range(w.h_values.size)] for i in range(len(w.designs))],
            "peak_temperature_C": w.peak_temperature.tolist(),
        }
    rep.results_json.write_text(json.dumps(results, indent=1), encoding="utf-8")
