"""The run functions of `amm reproduce`'s experiments (declared in `registry`).

`sds` and `bearing` are the Table A1 protocols behind two rows of the comparison (data only: the
figures of Fig. 2 and Fig. 4 are drawn once, by `amm.experiments.matrix` under `matrix`); the
ankle experiments wrap `amm.experiments.ankle`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from .. import paper
from .._core import Load, Sheath, WireBank, WireParams
from ..ankle.geometry import AnkleGeometry
from ..ankle.selection import (
    HoldSettings,
    direction_of,
    held_envelope,
    reaching_design,
    select_nm,
    tendon_force,
)
from ..design import DesignProblem, Space, Targets, bode_figure, paper_bandwidth
from ..design.report import (
    PAPER_CAST_DESIGN,
    PAPER_CYCLE_HZ,
    built_bandwidth,
    cast_sentence,
)
from ..errors import SelectionError
from ..experiments import ankle as ankle_ex
from ..experiments import matrix as matrix_ex
from ..experiments.results import figures_of, to_plain
from ..matrix import WireLaw
from . import cast as cast_sds
from .experiment import Context, Outcome
from .variants import ACTUATOR, BUILT, PAPER_MODEL, VARIANTS

#: Heating of the SDS stroke run: 1.2 A (Table A1) for this long, s (ours: the stroke is complete
#: by about 100 ms; Fig. 2 shows the same pulse).
SDS_HEAT_S = 0.15
#: Table A1's SDS model with the current held on: for this long, s, and the stroke counted complete at
#: this fraction of the wires' recoverable `eps_r L0` (ours).
SDS_HELD_S = 0.6
FULL_STROKE_FRACTION = 0.95
#: What `--quick` runs of the ankle as built (a sheathed `brinson` bank runs the core's scalar
#: path, many times slower than the bare lanes): Table 1's anchor row and Fig. 8's largest n.
CAST_QUICK_SDS = (paper.AMM_SDS,)
CAST_QUICK_N = (paper.TORQUE_N[-1],)
#: Their cooling under `--quick`, s: Table 1's peak comes about 0.1 s after the pulse and the
#: joint as built has latched within 1 s; a blocked wire's stress peaks when its heating ends.
#: The cast hold's cooling under `--quick` is `CAST_QUICK_COOL_S` too.
CAST_QUICK_COOL_S = 1.0
CAST_QUICK_TORQUE_COOL_S = 0.1
#: A constant-load cycle is recoverable while it leaves less unrecoverable strain than this (ours;
#: the criterion of the bearing capacity, for Fig. 4 and the comparison row).
RECOVERABLE_STRAIN = 5e-4
#: ADC noise of the repeated holds (V rms at the sampling resistor; not run under `--quick`).
HOLD_NOISE_V = matrix_ex.ADC_NOISE_V
#: The hold of Fig. 13 run as built (`built_holding`): the design variant that reaches the
#: unloaded set-points holds every unloaded case of the bare `holding` (+20 and -20 deg at 0 N m)
#: for the bare holds' length (the paper's `HOLD_S`, 2 s under `--quick`), and in the full run the
#: design that takes the paper's loads holds its `BUILT_LOADED_CASES` heaviest (all four: +20 deg
#: under 0.3, 0.15 and 0 N m, -20 deg at 0 N m) as long: the heating and settling before the hold
#: (the cast hold's `CAST_SETTLE_S`) and the cooling after it, s. Ours, from the measured cost (a
#: `brinson` ankle in the cast runs the core's scalar path, one call per 1 ms PWM period): the
#: heaviest 224-wire case alone 47 s of CPU with its settling and cooling; `amm reproduce --only
#: built_holding` (with the bare `holding` it needs) 204.8 s with all four (docs/experiments.md).
BUILT_LOADED_CASES = 4
BUILT_SETTLE_S = cast_sds.CAST_SETTLE_S
BUILT_COOL_S = 1.0


@dataclass(frozen=True)
class MatrixFigure:
    """One figure function of `amm.experiments.matrix` as the `matrix` experiment calls it:
    `function` (its name), `stem` (the figure's file), `conditions` (the keyword arguments it is
    called with, stated here once so that the report's prose cites what ran) and `quick` (what
    `--quick` changes)."""

    function: str
    stem: str
    conditions: Mapping[str, Any] = field(default_factory=dict)
    quick: Mapping[str, Any] = field(default_factory=dict)

    def kwargs(self, quick: bool) -> dict[str, Any]:
        """The keyword arguments of the call."""
        return {**self.conditions, **(self.quick if quick else {})}


#: The AMM figures, in the order they run.
MATRIX_FIGURES = (
    MatrixFigure("fig2_sds_contraction", "fig02_sds_contraction"),
    MatrixFigure("fig4_bearing_capacity", "fig04_bearing_capacity"),
    MatrixFigure("fig5_series_parallel", "fig05_series_parallel"),
    MatrixFigure(
        "fig9_self_sensing",
        "fig09_self_sensing",
        {
            "voltage": paper.SELF_SENSING_HEATING_V,
            "duration": paper.SELF_SENSING_HEATING_MS / 1e3,
            "noise": matrix_ex.ADC_NOISE_V,
        },
    ),
    MatrixFigure("fig10_envelope", "fig10_envelope"),
    MatrixFigure(
        "fig12_holding",
        "fig12_holding",
        {"eps_c": 0.5, "duration": paper.HOLD_S, "noise": matrix_ex.ADC_NOISE_V},
        quick={"duration": 2.0},
    ),
)
#: The matrix figures by function name.
MATRIX_BY_FUNCTION = {f.function: f for f in MATRIX_FIGURES}


def sds_model_bank(sheath: Sheath | None = None, law: WireLaw | None = None) -> WireBank:
    """Table A1's SDS model: 8 wires against the 500 N/m bias spring, bare or cast in `sheath`,
    following `law` (default the paper's `liang_rogers`)."""
    return WireBank(
        WireParams.table_a1(),
        1,
        sds_per_chain=1,
        channels_per_sds=paper.WIRES_IN_MODEL,
        strands_per_channel=1,
        load=Load.bias_spring(paper.BIAS_SPRING_N_PER_M),
        sheath=sheath,
        **(law or WireLaw()).bank_kwargs(),
    )


def _sds_solver(law: WireLaw | None, cooling: bool = False) -> dict[str, Any]:
    """The SDS model's solver: the adaptive one at `advance`'s default tolerances for
    `liang_rogers`, the law's own step for `brinson`."""
    return (law or WireLaw()).solver(rtol=1e-6, atol=1e-6, cooling=cooling)


def sds_stroke(sheath: Sheath | None, quick: bool, law: WireLaw | None = None) -> dict[str, Any]:
    """Table A1's SDS model (`sds_model_bank`): 1.2 A for `SDS_HEAT_S`, then cooling; the stroke."""
    bank = sds_model_bank(sheath, law)
    solver = _sds_solver(law)
    t, x = [0.0], [0.0]
    for _ in range(round(SDS_HEAT_S / 1e-3)):
        bank.advance(1e-3, current=paper.SUPPLY_CURRENT_A, **solver)
        t.append(t[-1] + 1e-3)
        x.append(float(np.asarray(bank.displacement)[0, 0]))
    cooling = _sds_solver(law, cooling=True)
    for _ in range(60 if quick else 240):
        bank.advance(2e-2, current=0.0, **cooling)
        t.append(t[-1] + 2e-2)
        x.append(float(np.asarray(bank.displacement)[0, 0]))
    return {
        "time_s": t,
        "contraction_mm": (np.asarray(x) * 1e3).tolist(),
        "stroke_mm": float(np.max(x) * 1e3),
        "heat_s": SDS_HEAT_S,
        "current_A": paper.SUPPLY_CURRENT_A,
    }


def sds_heating_held(sheath: Sheath | None, law: WireLaw | None = None) -> dict[str, Any]:
    """Table A1's SDS model with its 1.2 A held on for `SDS_HELD_S`: when the stroke reaches
    `FULL_STROKE_FRACTION` of the wires' recoverable `eps_r L0`, and how hot they are then."""
    bank = sds_model_bank(sheath, law)
    solver = _sds_solver(law)
    p = WireParams.table_a1()
    # The recoverable stroke: eps_r of L0 in the rate form; in the total form eps_L of the
    # austenite length L_A = L0 / (1 + eps_L) of a wire installed detwinned and unloaded.
    full = p.eps_r * p.length / (1.0 + p.eps_r if law is not None and law.detwins else 1.0)
    t, x, hot = [0.0], [0.0], [p.ambient_temperature]
    for _ in range(round(SDS_HELD_S / 1e-3)):
        bank.advance(1e-3, current=paper.SUPPLY_CURRENT_A, **solver)
        t.append(t[-1] + 1e-3)
        x.append(float(np.asarray(bank.displacement)[0, 0]))
        hot.append(float(np.asarray(bank.temperature).max()))
    xs = np.asarray(x)
    done = np.flatnonzero(xs >= FULL_STROKE_FRACTION * full)
    k = int(done[0]) if done.size else None
    return {
        "held_time_s": t,
        "held_contraction_mm": (xs * 1e3).tolist(),
        "full_stroke_mm": full * 1e3,
        "full_stroke_s": None if k is None else t[k],
        "full_stroke_wire_C": None if k is None else hot[k],
    }


def sds(ctx: Context) -> Outcome:
    """Table A1's SDS model: 8 wires against a 500 N/m bias spring, 1.2 A for 150 ms, then
    cooling; the stroke is the comparison's SDS contraction."""
    return Outcome(sds_stroke(None, ctx.quick))


def bearing(ctx: Context) -> Outcome:
    """Section 3.2: one wire under constant loads, one heating pulse and cooling; the bearing
    capacity is the largest load whose cycle stays recoverable (`RECOVERABLE_STRAIN`)."""
    loads = np.arange(2.0, 20.01, 2.0 if ctx.quick else 1.0)
    bank = WireBank(WireParams.table_a1(), loads.size, load=Load.constant(1.0), load_scale=loads)
    x0 = np.asarray(bank.displacement)[:, 0].copy()
    peak = x0.copy()
    for _ in range(60):
        bank.advance(5e-3, current=paper.SUPPLY_CURRENT_A, method="adaptive")
        peak = np.maximum(peak, np.asarray(bank.displacement)[:, 0])
    bank.advance(4.0, current=0.0, method="adaptive")
    plastic = np.asarray(bank.plastic_strain)[:, 0]
    ok = plastic < RECOVERABLE_STRAIN
    data = {
        "loads_N": loads.tolist(),
        "stroke_mm": ((peak - x0) * 1e3).tolist(),
        "plastic_strain": plastic.tolist(),
        "capacity_N": float(loads[ok].max()) if ok.any() else 0.0,
    }
    return Outcome(data)


def matrix(ctx: Context) -> Outcome:
    """Fig. 2, 4, 5, 9, 10, 12: the figure functions of `amm.experiments.matrix`. A figure that
    fails is reported under "Not run" and the others go on."""
    data: dict[str, Any] = {}
    figures: dict[str, Any] = {}
    skipped: dict[str, str] = {}
    for j, spec in enumerate(MATRIX_FIGURES):
        fn = getattr(matrix_ex, spec.function)
        try:
            result = fn(**spec.kwargs(ctx.quick))
        except Exception as exc:  # report and go on: one figure must not sink the report
            skipped[f"matrix.{spec.function}"] = f"{type(exc).__name__}: {exc}"
            continue
        data[spec.function] = to_plain(result.data)
        for k, fig in enumerate(figures_of(result)):
            figures[spec.stem + (f"_{k}" if k else "")] = fig
        ctx.progress((j + 1) / len(MATRIX_FIGURES))
    return Outcome(data, figures, skipped)


def table1(ctx: Context) -> Outcome:
    """Table 1 and Fig. 7."""
    r = ankle_ex.table1(ctx.geometry, quick=ctx.quick, progress=ctx.progress)
    return Outcome(r, {"fig07_angle": r.figure()})


def torque(ctx: Context) -> Outcome:
    """Fig. 8."""
    r = ankle_ex.torque(ctx.geometry, quick=ctx.quick, progress=ctx.progress)
    return Outcome(r, {"fig08_torque": r.figure()})


def holding(ctx: Context) -> Outcome:
    """Fig. 13 and Fig. 15; the holds are repeated with ADC noise (not under `--quick`)."""
    noise = 0.0 if ctx.quick else HOLD_NOISE_V
    r = ankle_ex.holding(ctx.geometry, quick=ctx.quick, progress=ctx.progress, noise_V=noise)
    return Outcome(r, {"fig13_holding": r.figure(), "fig15_temperature": r.temperature_figure()})


def table2(ctx: Context) -> Outcome:
    """Table 2 from Table 1, Fig. 8 and the holds."""
    res = ctx.results
    return Outcome(ankle_ex.table2(res["table1"], res["torque"], res.get("holding")))


def beyond(ctx: Context) -> Outcome:
    """Beyond the paper: the paper's ankle under its closed loop following sinusoidal references,
    bare and cast in its silicone sheet (`amm.design.paper_bandwidth`; `--quick` drops the
    sweep's lowest frequencies, and runs the cast at one h), and beside them the actuator as
    built (`amm.design.built_bandwidth`: `brinson` wires in the cast, the antagonist its real
    wires; fewer points, its law runs on the core's scalar path)."""
    problem = DesignProblem(Targets(), Space(), ankle=ctx.geometry)
    walking = problem.bandwidth.walking_hz
    bw, sentence = paper_bandwidth(problem, quick=ctx.quick, progress=lambda f: ctx.progress(0.05 * f))
    cast_bw, cast_words = paper_bandwidth(
        problem, quick=ctx.quick, cast=True, progress=lambda f: ctx.progress(0.05 + 0.45 * f)
    )
    built_bw, built_words = built_bandwidth(
        problem, quick=ctx.quick, progress=lambda f: ctx.progress(0.5 + 0.5 * f)
    )
    data = bw.to_dict()
    data.pop("wall_s")  # a timing, not a result (the report's wall-time table has it)
    data["paper_cycle_hz"] = PAPER_CYCLE_HZ
    data["followed_at_paper_cycle"] = [bool(x) for x in bw.followed(PAPER_CYCLE_HZ)]
    data["walking_hz"] = walking
    data["followed_at_walking"] = [bool(x) for x in bw.followed(walking)]
    cast_data = cast_bw.to_dict()
    cast_data.pop("wall_s")
    cast_data["followed_at_paper_cycle"] = [bool(x) for x in cast_bw.followed(PAPER_CYCLE_HZ)]
    cast_data["followed_at_walking"] = [bool(x) for x in cast_bw.followed(walking)]
    words = f"{cast_words} {cast_sentence(cast_bw, PAPER_CAST_DESIGN, problem.ankle)}"
    cast_data["sentence"] = words
    data["cast"] = cast_data
    built_data = built_bw.to_dict()
    built_data.pop("wall_s")
    built_data["constitutive"] = "brinson"
    built_data["moment_arm_m"] = AnkleGeometry.paper_actuator(wire=ctx.geometry.wire).moment_arm
    built_data["followed_at_paper_cycle"] = [bool(x) for x in built_bw.followed(PAPER_CYCLE_HZ)]
    built_data["followed_at_walking"] = [bool(x) for x in built_bw.followed(walking)]
    built_data["sentence"] = built_words
    data["built"] = built_data
    data["sentence"] = (
        f"{sentence} As built, cast in its {paper.SDS_HEIGHT_MM:g} mm silicone sheet, "
        f"{words[:1].lower()}{words[1:]} With the actuator's own law (brinson) and its antagonist's "
        f"real wires, {built_words[:1].lower()}{built_words[1:]}"
    )
    return Outcome(data, {"beyond_bandwidth": bode_figure([bw, cast_bw, built_bw])})


def cast(ctx: Context) -> Outcome:
    """The SDS-level protocols on every model variant (`variants.VARIANTS`: the paper's bare
    `liang_rogers` wire, the rate form in the cast, and the paper's actuator, `brinson` wires cast
    in Ecoflex 00-30): Table A1's SDS model (its 1.2 A pulse, and the current held on until the
    stroke is complete) and the paper's open-loop pulse on one of the ankle's SDSs (peak
    temperature, the thermocouple's reading, the state after the 6 s of cooling). The SDS-level
    wires are installed detwinned, as delivered. Not shortened by `--quick`: the state after the
    paper's 6 s is the result."""
    sheath = Sheath.ecoflex_00_30()
    stroke: dict[str, Any] = {}
    pulse: dict[str, Any] = {}
    shells = None
    for j, v in enumerate(VARIANTS):
        law = WireLaw(v.constitutive)
        if v is PAPER_MODEL:
            stroke[v.key] = {**ctx.results["sds"], **sds_heating_held(None)}
        else:
            stroke[v.key] = {**sds_stroke(v.sheath, ctx.quick, law), **sds_heating_held(v.sheath, law)}
        ctx.progress((j + 0.5) / len(VARIANTS))
        run = cast_sds.open_loop_pulse(ctx.geometry.replace(law=law), v.sheath)
        shells = run.shells if run.shells is not None else shells
        pulse[v.key] = run
        ctx.progress((j + 1.0) / len(VARIANTS))
    tc = cast_sds.Thermocouple()
    data = {
        "wire": ctx.geometry.wire.to_dict(),
        "strands_per_set": ctx.geometry.strands,
        "variants": {
            v.key: {"label": v.label, "constitutive": v.constitutive, "cast": v.cast} for v in VARIANTS
        },
        "sheath": {
            "preset": "ecoflex_00_30",
            "cell_radius_m": sheath.cell_radius,
            "conductivity_W_per_mK": sheath.conductivity,
            "density_kg_per_m3": sheath.density,
            "specific_heat_J_per_kgK": sheath.specific_heat,
            "outer_h_W_per_m2K": sheath.outer_h,
            "outer_area_ratio": sheath.outer_area_ratio,
            "shells": shells,
            "contact_conductance_W_per_m2K": sheath.contact_conductance,
        },
        "thermocouple": {
            "awg": paper.THERMOCOUPLE_AWG,
            "offset_m": tc.offset,
            "span_m": tc.span,
            "radius_m": tc.radii(ctx.geometry.wire.diameter)[0],
            "bead_diameter_m": tc.bead_diameter,
            "bead_heat_capacity_J_per_m3K": tc.bead_heat_capacity,
            "bead_tau_s": tc.time_constant(sheath.conductivity),
        },
        "sds_model": stroke,
        "pulse": pulse,
    }
    bare, built = pulse[PAPER_MODEL.key], pulse[ACTUATOR.key]
    figures = {
        "cast_fig02_sds": cast_sds.stroke_figure(stroke[PAPER_MODEL.key], stroke[ACTUATOR.key]),
        "cast_pulse": cast_sds.pulse_figure(bare, built),
        "cast_fig15_temperature": cast_sds.temperature_figure(bare, built, ctx.geometry.wire.a_f),
    }
    return Outcome(data, figures)


def _built_geometry(ctx: Context) -> AnkleGeometry:
    """The ankle as built: the run's ankle with the paper's actuator variant (`variants`)."""
    return BUILT.geometry(ctx.geometry)


def cast_table1(ctx: Context) -> Outcome:
    """Table 1 and Fig. 7 on the ankle as built (`variants.BUILT`: cast `brinson` wires, the
    antagonist its real wires, the moment arm solved on this ankle; `--quick`: the anchor row
    m = 4 only), beside the bare wire's `table1`."""
    sds = CAST_QUICK_SDS if ctx.quick else paper.TABLE1_SDS
    cool = CAST_QUICK_COOL_S if ctx.quick else paper.TABLE1_COOL_S
    g = _built_geometry(ctx)
    r = ankle_ex.table1(g, sds=sds, cool_s=cool, gravity_check=False, progress=ctx.progress)
    return Outcome(r, {"cast_fig07_angle": cast_sds.table1_figure(ctx.results["table1"], r)})


def cast_torque(ctx: Context) -> Outcome:
    """Fig. 8 on the ankle as built (`--quick`: the largest n only), beside the bare wire's
    `torque`; the line-stiffness sensitivity is the bare wire's only."""
    n = CAST_QUICK_N if ctx.quick else paper.TORQUE_N
    cool = CAST_QUICK_TORQUE_COOL_S if ctx.quick else 0.5
    r = ankle_ex.torque(
        _built_geometry(ctx), n=n, sensitivity=(), quick=ctx.quick, cool_s=cool, progress=ctx.progress
    )
    return Outcome(r, {"cast_fig08_torque": cast_sds.torque_figure(ctx.results["torque"], r)})


def _cast_geometry(ctx: Context) -> AnkleGeometry:
    """The run's ankle (the paper's model) with every wire cast in the paper's SDS silicone."""
    return ctx.geometry.replace(sheath=Sheath.ecoflex_00_30())


def built_holding(ctx: Context) -> Outcome:
    """Fig. 13 and Fig. 15 of the hold on the actuator as built (`brinson` in the cast, the
    antagonist its real wires). The matrix selection on the held envelope
    (`amm.ankle.selection.held_envelope`: the joint's static balance at the hold's thermal
    ceiling) says whether the paper's build (4 x 4 per side) takes the holds' 20 deg; the design
    search on it (`reaching_design`) gives the smallest AMM pair whose selection takes the
    unloaded set-points (+-20 deg) and, in the full run, the one that takes every load of the bare
    `holding`. The unloaded variant holds every unloaded case (`cast.cast_hold` with the selected
    `(n, m)`) as long as the bare holds; in the full run the loaded design holds its
    `BUILT_LOADED_CASES` heaviest loads as long; each beside the bare holds of the same cases."""
    bare = ctx.results["holding"].hold
    built = _built_geometry(ctx)
    s = HoldSettings()
    sp_all, ld_all = bare.setpoint_deg.tolist(), bare.load_Nm.tolist()
    unloaded = [i for i, x in enumerate(ld_all) if x == 0.0]
    loads = sorted(set(ld_all))
    full = {d: held_envelope(built, loads, d, s, cases=[(built.channels, built.sds)]) for d in (0, 1)}
    paper_build: dict[str, Any] = {
        "channels": built.channels,
        "sds": built.sds,
        "loads_Nm": loads,
        "held_deg": {
            "dorsiflexion": [full[0].angle(x, built.channels, built.sds) for x in loads],
            "plantarflexion": [full[1].angle(x, built.channels, built.sds) for x in loads],
        },
    }
    try:
        env = held_envelope(built, [ld_all[0]], 0, s)
        paper_build["nm"] = list(select_nm(built, sp_all[0], ld_all[0], env, stroke_margin=s.stroke_margin))
        paper_build["selection"] = "accepted"
    except SelectionError as exc:
        paper_build["nm"] = None
        paper_build["selection"] = str(exc)
    sp, ld = [sp_all[i] for i in unloaded], [ld_all[i] for i in unloaded]
    design = reaching_design(built, sp, ld, s)
    ctx.progress(0.02)
    share = 1.0 if ctx.quick else 0.15  # of the progress: the loaded hold costs the rest
    g = design.geometry
    r = cast_sds.cast_hold(
        g,
        sp,
        ld,
        hold_s=bare.hold_s,
        settle_s=BUILT_SETTLE_S,
        cool_s=BUILT_COOL_S,
        nm=design.nm,
        progress=lambda f: ctx.progress(0.02 + (share - 0.02) * f),
    )
    loaded = None
    figures_more: list[tuple[Any, Any, str]] = []
    if not ctx.quick:
        heavy = reaching_design(built, sp_all, ld_all, s)
        ctx.progress(0.2)
        hg = heavy.geometry
        rows = sorted(range(len(ld_all)), key=lambda i: -ld_all[i])[:BUILT_LOADED_CASES]
        lh = cast_sds.cast_hold(
            hg,
            [sp_all[i] for i in rows],
            [ld_all[i] for i in rows],
            hold_s=bare.hold_s,
            settle_s=BUILT_SETTLE_S,
            cool_s=BUILT_COOL_S,
            nm=[heavy.nm[i] for i in rows],
            progress=lambda f: ctx.progress(0.2 + 0.8 * f),
        )
        loaded = {
            **_design_data(heavy, sp_all, ld_all, s),
            "bare_cases": rows,
            "hold": lh,
        }
        figures_more.append((_hold_subset(bare, rows), lh, f"{hg.channels} x {hg.sds}"))
    data = {
        "paper_build": paper_build,
        "design": _design_data(design, sp, ld, s),
        "loaded_design": loaded,
        "bare_cases": unloaded,
        "hold": r,
    }
    twin = _hold_subset(bare, unloaded)
    a_f = ctx.geometry.wire.a_f
    plural = "s" if figures_more else ""
    title = f"Fig. 13 as built: the design variant{plural} {_variant(g, figures_more)}"
    figures = {
        "built_fig13_holding": cast_sds.hold_figure(
            twin,
            r,
            ankle_ex.HOLD_TOLERANCE_DEG,
            title=title,
            label=f"{g.channels} x {g.sds}",
            more=figures_more,
        ),
        "built_fig15_holding_temperature": cast_sds.hold_temperature_figure(
            twin,
            r,
            a_f,
            title=f"Fig. 15 of the hold as built: the design variant{plural} {_variant(g, figures_more)}",
            more=next(((c, f"{label}, cast") for _, c, label in figures_more), None),
        ),
    }
    return Outcome(data, figures)


def _design_data(design: Any, sp: list[float], ld: list[float], s: HoldSettings) -> dict[str, Any]:
    """A `reaching_design` result as results.json states it: its size, its `(n, m)` for the
    set-points `sp` under the loads `ld` and the angles its envelopes hold them at."""
    g = design.geometry
    return {
        "channels": g.channels,
        "sds": g.sds,
        "strands": g.strands,
        "wires_per_side": g.channels * g.sds * g.strands,
        "moment_arm_m": g.moment_arm,
        "setpoint_deg": sp,
        "load_Nm": ld,
        "nm": [list(x) for x in design.nm],
        "held_deg": [
            design.envelopes[direction_of(a)].angle(x, n, m)
            for a, x, (n, m) in zip(sp, ld, design.nm, strict=True)
        ],
        "force_N": [tendon_force(g, float(np.radians(a)), x) for a, x in zip(sp, ld, strict=True)],
        "rejected": len(design.rejected),
        "stroke_margin": s.stroke_margin,
        "ceiling_C": g.wire.a_f + s.ceiling_above_af,
    }


def _variant(g: AnkleGeometry, more: list[tuple[Any, Any, str]]) -> str:
    """The design variants' sizes for figure titles: `g`'s and each of `more`'s label."""
    sizes = " and ".join([f"{g.channels} x {g.sds}", *(label for _, _, label in more)])
    return f"({sizes} per side, brinson, cast), beside the bare"


def _hold_subset(hold: Any, rows: list[int]) -> Any:
    """The bare `HoldResult` restricted to the systems `rows` (for figures beside a subset)."""
    systems = hold.setpoint_deg.shape
    values = {f.name: getattr(hold, f.name) for f in fields(hold)}
    per_system = {
        k: v[rows] for k, v in values.items() if isinstance(v, np.ndarray) and v.shape[:1] == systems
    }
    return replace(hold, **per_system)


def cast_holding(ctx: Context) -> Outcome:
    """Fig. 13 and Fig. 15 on the cast ankle (`cast.cast_hold`: the bare `holding`'s set-points
    and loads, then the cooling), beside the bare hold; `--quick` holds 2 s, as the bare, and
    cools for `CAST_QUICK_COOL_S` instead of the paper's 6 s (the cooling is half of the quick
    run's simulated time; the full cooling is run in full and in tests/test_ankle_cast_hold.py)."""
    bare = ctx.results["holding"].hold
    r = cast_sds.cast_hold(
        _cast_geometry(ctx),
        bare.setpoint_deg.tolist(),
        bare.load_Nm.tolist(),
        hold_s=bare.hold_s,
        cool_s=CAST_QUICK_COOL_S if ctx.quick else cast_sds.HOLD_COOL_S,
        progress=ctx.progress,
    )
    a_f = ctx.geometry.wire.a_f
    figures = {
        "cast_fig13_holding": cast_sds.hold_figure(bare, r, ankle_ex.HOLD_TOLERANCE_DEG),
        "cast_fig15_holding_temperature": cast_sds.hold_temperature_figure(bare, r, a_f),
    }
    return Outcome(r, figures)
