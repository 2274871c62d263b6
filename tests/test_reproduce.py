"""`amm reproduce --quick` writes every figure and a complete report (run in CI)."""

import json
import math

import numpy as np
import pytest
from amm import paper
from amm.ankle.geometry import AnkleGeometry
from amm.cli import build_parser, main
from amm.errors import ParameterError
from amm.reproduce import DEPENDS, EXPERIMENTS, REGISTRY, Context, select


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    assert main(["reproduce", "--quick", "--no-progress", "--out", str(out)]) == 0
    return out


#: Every figure of the paper that `amm reproduce` draws (Fig. 1, 3, 6, 11 and 14 are photographs
#: and diagrams of the set-up).
FIGURES = (
    "fig02_sds_contraction",
    "fig04_bearing_capacity",
    "fig05_series_parallel",
    "fig07_angle",
    "fig08_torque",
    "fig09_self_sensing",
    "fig10_envelope",
    "fig12_holding",
    "fig13_holding",
    "fig15_temperature",
)
#: Figures beyond the paper's.
BEYOND_FIGURES = ("beyond_bandwidth",)
#: The cast SDS beside the bare wire.
CAST_FIGURES = (
    "cast_fig02_sds",
    "cast_pulse",
    "cast_fig15_temperature",
    "cast_fig07_angle",
    "cast_fig08_torque",
    "cast_fig13_holding",
    "cast_fig15_holding_temperature",
    "built_fig13_holding",
    "built_fig15_holding_temperature",
)


def test_every_figure_written(report_dir):
    names = {p.stem for p in report_dir.glob("*.png")}
    assert set(FIGURES) | set(BEYOND_FIGURES) | set(CAST_FIGURES) <= names, sorted(set(FIGURES) - names)
    for p in report_dir.glob("*.png"):
        assert p.stat().st_size > 5000
    text = (report_dir / "report.md").read_text()
    assert "## Not run" not in text  # nothing was skipped


def test_report_md_has_the_side_by_side_table(report_dir):
    text = (report_dir / "report.md").read_text()
    assert "| key | quantity | paper | amm |" in text
    assert "## Assumptions" in text and "moment arm" in text
    assert "Explosive torque" in text or "explosive torque" in text
    for fig in report_dir.glob("*.png"):
        assert f"({fig.name})" in text


def test_every_paper_target_has_a_paper_and_an_amm_value(report_dir):
    data = json.loads((report_dir / "results.json").read_text())
    rows = {c["key"]: c for c in data["comparisons"]}
    for key, value in paper.flat_targets().items():
        keys = [f"{key}[{i}]" for i in range(len(value))] if isinstance(value, list) else [key]
        for k in keys:
            assert k in rows, f"{k} missing from the report table"
            row = rows[k]
            assert row["paper"] is not None and row["ours"] is not None
            if not isinstance(row["ours"], bool):
                assert math.isfinite(float(row["ours"])), k
    md = (report_dir / "report.md").read_text()
    for k in rows:
        assert f"`{k}`" in md


def test_results_json_numbers(report_dir):
    data = json.loads((report_dir / "results.json").read_text())
    assert data["meta"]["quick"] is True
    t1 = data["experiments"]["table1"]
    assert len(t1["dorsiflexion_deg"]) == 4
    assert all(e["rel_diff"] is not None for e in data["comparisons"])


def test_only_adds_dependencies():
    assert select(["table2"]) == ["table1", "torque", "holding", "table2"]
    assert select(None) == list(EXPERIMENTS)
    with pytest.raises(ParameterError) as err:
        select(["table1", "fig99"])
    assert err.value.field == "only" and "fig99" in str(err.value)


def test_registry_declares_each_experiment_once():
    names = [e.name for e in REGISTRY]
    assert len(names) == len(set(names)) and tuple(names) == EXPERIMENTS
    stems = [s for e in REGISTRY for s in e.figures]
    assert len(stems) == len(set(stems)), "a figure declared by two experiments"
    assert set(stems) == set(FIGURES) | set(BEYOND_FIGURES) | set(CAST_FIGURES)
    for i, e in enumerate(REGISTRY):  # run order: everything an experiment needs runs before it
        assert set(e.needs) <= set(names[:i]), e.name
    assert DEPENDS == {e.name: e.needs for e in REGISTRY if e.needs}


def test_only_names_are_the_registry_names():
    parser = build_parser()
    assert parser.parse_args(["reproduce", "--only", *EXPERIMENTS]).only == list(EXPERIMENTS)
    with pytest.raises(SystemExit):
        parser.parse_args(["reproduce", "--only", "fig99"])


def test_report_figures_are_the_declared_ones(report_dir):
    data = json.loads((report_dir / "results.json").read_text())
    assert set(data["figures"]) == {s for e in REGISTRY for s in e.figures}


def test_a_cheap_experiment_draws_exactly_its_declared_figures():
    torque = next(e for e in REGISTRY if e.name == "torque")
    seen = []
    out = torque.run(Context(quick=True, geometry=AnkleGeometry(), results={}, progress=seen.append))
    assert set(out.figures) == set(torque.figures)
    assert all(fig.axes for fig in out.figures.values())
    assert seen and 0.0 <= min(seen) and max(seen) <= 1.0


def test_beyond_the_paper_section_states_the_runs_bandwidths(report_dir):
    """The "beyond the paper" experiment: the paper's ankle's sweep (--quick: from 0.1 Hz up), its
    figure, and prose whose numbers are the run's; faster cooling (larger h) never lowers the
    -3 dB bandwidth (the loop's speed is set by how fast the wires cool)."""
    from amm.design.report import QUICK_LOWEST_HZ
    from amm.design.targets import BandwidthSettings

    data = json.loads((report_dir / "results.json").read_text())
    bw = data["experiments"]["beyond"]
    assert bw["frequencies_hz"] == [f for f in BandwidthSettings().frequencies_hz if f >= QUICK_LOWEST_HZ]
    assert len(bw["bandwidth_hz"]) == len(bw["h_W_per_m2K"]) >= 2
    assert "wall_s" not in bw  # a timing is not a result
    # null: above the sweep (inf) or below it; the paper's ankle is inside the sweep at the lowest h
    assert bw["bandwidth_hz"][0] is not None
    minus3 = [math.inf if b is None else b for b in bw["bandwidth_hz"]]
    assert minus3 == sorted(minus3)
    text = (report_dir / "report.md").read_text()
    section = text.split("## Beyond the paper", 1)[1].split("\n## ", 1)[0]
    assert bw["sentence"] in section
    assert f"{bw['bandwidth_hz'][0]:.2f} Hz" in section
    assert "(beyond_bandwidth.png)" in text


def test_cast_sds_resets_where_the_bare_wire_does_not(report_dir):
    """The paper's open-loop pulse and its 6 s of cooling on the three variants. The cast wires
    peak far below the bare one and still transform, on the same electrical energy to a few %. The
    rate form in the cast is back in martensite and uncontracted; the bare one still holds a large
    part of its stroke. The actuator (brinson, cast) is back in martensite too, but twinned at its
    short length: the 500 N/m spring pulls far below the detwinning stress, so it stays contracted."""
    data = json.loads((report_dir / "results.json").read_text())
    cs = data["experiments"]["cast"]
    pulse = cs["pulse"]
    assert list(pulse) == list(cs["variants"]) == ["bare", "cast_liang_rogers", "cast"]
    assert cs["variants"]["cast"]["constitutive"] == "brinson" and cs["variants"]["cast"]["cast"]
    bare, rate, cast = pulse["bare"], pulse["cast_liang_rogers"], pulse["cast"]
    assert bare["cool_s"] == cast["cool_s"] == rate["cool_s"] == paper.TABLE1_COOL_S  # not shortened
    assert rate["reset"] and rate["end_martensite"] > 0.99
    assert rate["end_contraction_mm"] < 0.01 * rate["stroke_mm"]
    assert 0.0 < rate["reset_s"] < paper.TABLE1_COOL_S
    assert not bare["reset"] and bare["reset_s"] is None
    assert bare["end_contraction_mm"] > 0.2 * bare["stroke_mm"] and bare["end_martensite"] < 0.9
    assert bare["end_twinned"] == rate["end_twinned"] == 0.0  # the rate form has one martensite
    # The actuator: in martensite, nearly all twinned, and the stroke kept.
    assert cast["end_martensite"] > 0.99 and cast["end_twinned"] > 0.95 * cast["end_martensite"]
    assert not cast["reset"] and cast["end_contraction_mm"] > 0.95 * cast["stroke_mm"]
    wire = cs["wire"]
    area = np.pi * wire["diameter"] ** 2 / 4
    pull = paper.BIAS_SPRING_N_PER_M * cast["end_contraction_mm"] * 1e-3 + 0.5
    assert pull / (cast["sets"] * cs["strands_per_set"] * area) < wire["detwin_start_stress"]
    for run in (rate, cast):
        assert run["peak_wire_C"] < bare["peak_wire_C"] - 100.0
        assert run["least_martensite"] < 0.5 and run["stroke_mm"] > 0.5 * bare["stroke_mm"]
        assert run["energy_J"] == pytest.approx(bare["energy_J"], rel=0.1)
    # The law barely moves the temperatures: the cast does.
    assert cast["peak_wire_C"] == pytest.approx(rate["peak_wire_C"], abs=1.0)
    # The total form's stroke is eps_L of the austenite length L0 / (1 + eps_L), less elasticity.
    la_stroke_mm = wire["eps_r"] * wire["length"] / (1 + wire["eps_r"]) * 1e3
    assert 0.97 * la_stroke_mm < cast["stroke_mm"] < la_stroke_mm < rate["stroke_mm"]
    # Table A1's SDS model: the bare stroke is the `sds` experiment's; the cast ones are shorter in
    # the same 150 ms and complete later with the current held on.
    model = cs["sds_model"]
    assert model["bare"]["stroke_mm"] == data["experiments"]["sds"]["stroke_mm"]
    for key in ("cast_liang_rogers", "cast"):
        assert model[key]["stroke_mm"] < 0.5 * model["bare"]["stroke_mm"]
        assert model["bare"]["full_stroke_s"] < model[key]["full_stroke_s"]
    assert model["cast"]["full_stroke_mm"] == pytest.approx(la_stroke_mm)


def test_cast_thermocouple_reads_between_the_wire_and_ambient(report_dir):
    data = json.loads((report_dir / "results.json").read_text())
    cs = data["experiments"]["cast"]
    cast = cs["pulse"]["cast"]
    wire = np.asarray(cast["wire_C"])
    reading = np.asarray(cast["reading_C"])
    ambient = cs["wire"]["ambient_temperature"]
    assert reading.shape == wire.shape and np.all(np.isfinite(reading))
    assert np.all(reading <= wire + 1e-9) and np.all(reading >= ambient - 1e-9)
    assert cast["peak_reading_C"] < cast["peak_wire_C"]  # it lags the wire while heating
    lo, hi = cast["peak_reading_band_C"]
    assert lo <= cast["peak_reading_C"] <= hi == pytest.approx(cast["peak_wire_C"], abs=2.0)
    assert "reading_C" not in cs["pulse"]["bare"]  # no cast to read
    assert cs["thermocouple"]["offset_m"] == pytest.approx(0.127e-3 / 2)
    text = (report_dir / "report.md").read_text()
    section = text.split("## The SDS cast in", 1)[1].split("\n## ", 1)[0]
    assert f"{cast['peak_reading_C']:.1f} C" in section and f"{cast['peak_wire_C']:.1f}" in section
    assert f"{cs['pulse']['bare']['peak_wire_C']:.1f}" in section


def test_cast_thermocouple_bead_lags_the_silicone_it_sits_in(report_dir):
    """The reading proper is the bead's lagged temperature: below the silicone at it while that
    rises, above it while it falls, peaking later and lower; it is the first-order lag of the
    recorded trace with the bead's time constant (about 23 ms), and the report states its peak."""
    from amm.reproduce.cast import first_order_lag

    data = json.loads((report_dir / "results.json").read_text())
    cs = data["experiments"]["cast"]
    cast = cs["pulse"]["cast"]
    t = np.asarray(cast["time_s"])
    local, bead = np.asarray(cast["reading_C"]), np.asarray(cast["bead_C"])
    tau = cs["thermocouple"]["bead_tau_s"]
    assert tau == cast["bead_tau_s"] == pytest.approx(0.0231, abs=2e-4)
    assert np.array_equal(bead, first_order_lag(t, local, tau))
    # a weighted mean of the past signal: within its range; below it until the bead's own peak
    # (the bead rises only while the silicone is warmer), above it just after
    assert local.min() - 1e-12 <= bead.min() and bead.max() <= local.max() + 1e-12
    j = int(np.argmax(bead))
    assert np.all(bead[:j] <= local[:j] + 1e-12)
    after = np.flatnonzero((t > t[j]) & (t <= t[j] + 5 * tau))
    assert after.size and np.all(bead[after] >= local[after] - 1e-12)
    assert cast["peak_reading_s"] < cast["peak_bead_s"] < cast["peak_reading_s"] + 5 * tau
    assert 0.0 < cast["reading_minus_bead_at_peak_K"] < cast["wire_minus_bead_at_peak_K"]
    assert "bead_C" not in cs["pulse"]["bare"]
    text = (report_dir / "report.md").read_text()
    section = text.split("## The SDS cast in", 1)[1].split("\n## ", 1)[0]
    assert f"{cast['peak_bead_C']:.1f} C" in section and f"{tau * 1e3:.1f} ms" in section


def test_thermocouple_reading_is_exact_on_a_steady_radial_profile():
    """Steady radial conduction is `T = a + b ln r`: sampled at the shells' log-centres, the reading
    and its band must give it back at their radii (the interpolation is linear in ln r)."""
    from amm.reproduce.cast import Thermocouple

    r_w, r_c, shells = 0.075e-3, 1.547e-3, 16
    q = (r_c / r_w) ** (1 / shells)
    centres = r_w * q ** (np.arange(shells) + 0.5)

    def profile(r):
        return 60.0 - 7.5 * np.log(np.asarray(r) / r_w)

    tc = Thermocouple()
    wire = np.array([[profile(r_w)]])
    got = tc.read(wire, profile(centres)[None, None, :], 2 * r_w, r_c)
    for value, r in zip(got, tc.radii(2 * r_w), strict=True):
        assert value.shape == (1, 1)
        assert value[0, 0] == pytest.approx(profile(r), abs=1e-9)


def test_thermocouple_refuses_what_it_cannot_be():
    from amm.reproduce.cast import Thermocouple, awg_diameter

    assert awg_diameter(36) == pytest.approx(0.127e-3, rel=1e-12)
    assert awg_diameter(0) == pytest.approx(0.3249 * 0.0254, rel=1e-3)  # the gauge's definition
    with pytest.raises(ParameterError) as err:
        Thermocouple(offset=-1e-5)
    assert err.value.field == "offset"
    with pytest.raises(ParameterError) as err:
        Thermocouple(offset=1e-4, span=5e-5)
    assert err.value.field == "span"
    far = Thermocouple(offset=1e-3, span=2e-3)
    with pytest.raises(ParameterError) as err:
        far.read(np.array([50.0]), np.full((1, 16), 40.0), 0.15e-3, 1.547e-3)
    assert err.value.field == "span" and "1.547" in str(err.value)


def test_cast_ankle_beside_the_bare(report_dir):
    """Table 1 and Fig. 8 on the ankle as built (--quick: m = 4, n = 4): brinson wires in the cast,
    the antagonist real wires on the line, the moment arm the rigid lever of the installed stroke.
    The angle falls far short of the bare model's (the antagonist must be detwinned, the lines
    stretch, the cast wire does not finish its band under that stress), the wire is much cooler,
    and after the cooling the joint stays near where the pulse left it (it latches)."""
    from amm.ankle.geometry import AnkleGeometry
    from amm.reproduce.runs import CAST_QUICK_N, CAST_QUICK_SDS

    ex = json.loads((report_dir / "results.json").read_text())["experiments"]
    t1b, t1c = ex["table1"], ex["cast_table1"]
    built = AnkleGeometry.paper_actuator()
    assert t1c["sds"] == list(CAST_QUICK_SDS)
    assert t1c["moment_arm_m"] == built.moment_arm != t1b["moment_arm_m"]
    kc = len(t1c["sds"])
    for j, m in enumerate(t1c["sds"]):
        i = t1b["sds"].index(m)
        bare_deg = t1b["dorsiflexion_deg"][i]
        assert 0.05 * bare_deg < t1c["dorsiflexion_deg"][j] < 0.6 * bare_deg
        assert t1c["plantarflexion_deg"][j] < 0.6 * t1b["plantarflexion_deg"][i]
        assert t1c["peak_temperature_C"][j] < t1b["peak_temperature_C"][i] - 50.0
        assert t1c["peak_temperature_C"][j] > paper.A_S_C  # it did transform
        # Latching: most of the excursion stays after the cooling.
        assert t1c["end_angle_deg"][j] > 0.5 * t1c["dorsiflexion_deg"][j]
        assert -t1c["end_angle_deg"][kc + j] > 0.5 * t1c["plantarflexion_deg"][j]
    tqb, tqc = ex["torque"], ex["cast_torque"]
    assert tqc["n"] == list(CAST_QUICK_N) and tqc["sensitivity"] == {}
    for j, n in enumerate(tqc["n"]):
        i = tqb["n"].index(n)
        assert tqc["peak_temperature_non_explosive_C"][j] < tqb["peak_temperature_non_explosive_C"][i] - 50.0
        assert 0.0 < tqc["non_explosive_Nm"][j] < tqb["non_explosive_Nm"][i]
        assert tqc["explosive_Nm"][j] > 0.0
    text = (report_dir / "report.md").read_text()
    section = text.split("## The SDS cast in", 1)[1].split("\n## ", 1)[0]
    assert "**Table 1 and Fig. 7 on the ankle as built**" in section
    assert "**Fig. 8 on the ankle as built**" in section
    assert f"{t1c['dorsiflexion_deg'][0]:.1f} / {t1c['plantarflexion_deg'][0]:.1f}" in section


def test_the_table_sets_the_actuator_as_built_beside_the_paper_model(report_dir):
    """The comparison keeps the paper's model in `ours` and adds the actuator as built where it ran:
    the SDS stroke is the actuator's Table A1 SDS model, Table 1 and Fig. 8 rows are the cast
    ankle's for the m and n it ran, each with its own relative difference."""
    data = json.loads((report_dir / "results.json").read_text())
    ex = data["experiments"]
    rows = {c["key"]: c for c in data["comparisons"]}
    sds = rows["sds.contraction_mm"]
    assert sds["ours"] == ex["sds"]["stroke_mm"]
    assert sds["built"] == ex["cast"]["sds_model"]["cast"]["stroke_mm"]
    assert sds["built_rel_diff"] == pytest.approx((sds["built"] - sds["paper"]) / sds["paper"])
    t1c = ex["cast_table1"]
    for i, m in enumerate(paper.TABLE1_SDS):
        row = rows[f"ankle.table1.dorsiflexion_deg[{i}]"]
        if m in t1c["sds"]:
            assert row["built"] == t1c["dorsiflexion_deg"][t1c["sds"].index(m)]
        else:
            assert "built" not in row  # --quick: the actuator ran m = 4 only
    tqc = ex["cast_torque"]
    row = rows[f"ankle.torque.non_explosive_Nm[{paper.TORQUE_N.index(tqc['n'][0])}]"]
    assert row["built"] == tqc["non_explosive_Nm"][0]
    assert "built" not in rows["ankle.encoder_pulses_per_rev"]
    text = (report_dir / "report.md").read_text()
    header = "| key | quantity | paper | amm | amm, as built | unit | rel. diff. | as built: rel. diff. |"
    assert header in text


def test_cast_hold_runs_with_the_watchdog_armed(report_dir):
    """The cast holds run with the watchdog enforcing, its on-time check on the strand's heat
    model in the cast: a healthy hold records nothing, and the model (the set's most power, no
    latent heat) stays above the wires and under its limit."""
    from amm.control import SAFE_TEMPERATURE

    data = json.loads((report_dir / "results.json").read_text())
    ch = data["experiments"]["cast_holding"]
    assert ch["watchdog_breaches"] == 0 and ch["watchdog_faults"] == 0
    assert ch["watchdog_limit_C"] == SAFE_TEMPERATURE
    model, wire = np.asarray(ch["watchdog_peak_C"]), np.asarray(ch["peak_temperature_C"])
    assert np.all((wire < model) & (model < SAFE_TEMPERATURE)), (wire, model)
    text = (report_dir / "report.md").read_text()
    assert "**The watchdog in the cast hold** is armed" in text
    assert ", ".join(f"{x:.1f}" for x in model) in text


def test_beyond_runs_the_actuator_as_built_beside_the_paper_model(report_dir):
    """The bandwidth sweep also runs the actuator as built (brinson wires in the cast, the
    antagonist its real wires, the rigid-lever arm) at its own, smaller set of points, under the
    same loop and reference; it stays within the tracker's thermal ceiling and its words are the
    report's."""
    from amm.design.report import BUILT_QUICK_DURATION_S, BUILT_QUICK_FREQUENCIES_HZ, QUICK_CAST_H

    data = json.loads((report_dir / "results.json").read_text())
    bw = data["experiments"]["beyond"]
    built = bw["built"]
    assert built["constitutive"] == "brinson"
    assert built["frequencies_hz"] == list(BUILT_QUICK_FREQUENCIES_HZ)
    assert built["h_W_per_m2K"] == [QUICK_CAST_H]
    assert built["duration_s"] == pytest.approx(BUILT_QUICK_DURATION_S)
    assert built["moment_arm_m"] == AnkleGeometry.paper_actuator().moment_arm
    assert built["amplitude_deg"] == bw["amplitude_deg"] and built["set_angle_deg"] == bw["set_angle_deg"]
    gain = np.asarray(built["gain"], dtype=float)
    assert gain.shape == (1, len(BUILT_QUICK_FREQUENCIES_HZ)) and np.all(np.isfinite(gain) & (gain >= 0))
    from amm.design.tracking import TrackerSettings

    assert np.all(np.asarray(built["peak_temperature_C"], dtype=float) <= TrackerSettings().temperature_limit)
    words = built["sentence"][1:]  # set in the sweep's sentence after a comma
    assert words in bw["sentence"]
    text = (report_dir / "report.md").read_text()
    assert words in text.split("## Beyond the paper", 1)[1]


def test_quick_cast_hold_cools_for_the_quick_cooling(report_dir):
    """`--quick` cools the cast hold for `CAST_QUICK_COOL_S` (the paper's 6 s run in the full
    report and in tests/test_ankle_cast_hold.py); the holds are the bare run's."""
    from amm.reproduce.runs import CAST_QUICK_COOL_S

    ex = json.loads((report_dir / "results.json").read_text())["experiments"]
    ch = ex["cast_holding"]
    assert ch["cool_s"] == CAST_QUICK_COOL_S < paper.TABLE1_COOL_S


def test_built_hold_the_papers_build_short_the_variant_holds(report_dir):
    """Fig. 13 as built: the selection refuses the paper's 4 x 4 for 20 deg (its held full drive
    short of the stroke margin), the design search returns a smaller-or-other AMM whose selected
    (n, m) clear the margin, and the variant's closed loop holds every unloaded set-point of the
    bare holds (+-20 deg) as long as they do, within half the report's tolerance (measured 0.36
    and 0.09 deg), its wires under the hold's ceiling and the watchdog's limit, the
    thermocouple's bead within a fraction of a kelvin of the silicone at it (the lag is
    negligible over seconds). The loaded design is the full run's (tests/test_reproduce_built_hold.py)."""
    from amm.ankle.selection import HoldSettings
    from amm.experiments.ankle import HOLD_TOLERANCE_DEG

    data = json.loads((report_dir / "results.json").read_text())
    bh = data["experiments"]["built_holding"]
    bare = data["experiments"]["holding"]
    pb, d, h = bh["paper_build"], bh["design"], bh["hold"]
    s = HoldSettings()
    margin = s.stroke_margin
    assert (pb["channels"], pb["sds"]) == (paper.AMM_CHANNELS, paper.AMM_SDS)
    assert pb["nm"] is None and "angle beyond the ankle" in pb["selection"]
    assert pb["held_deg"]["dorsiflexion"][0] < 20.0 * (1 + margin)
    assert (d["channels"], d["sds"]) != (pb["channels"], pb["sds"])
    assert all(x >= abs(a) * (1 + margin) for x, a in zip(d["held_deg"], d["setpoint_deg"], strict=True))
    unloaded = [i for i, x in enumerate(bare["load_Nm"]) if x == 0.0]
    assert bh["bare_cases"] == unloaded and len(unloaded) == 2
    assert h["setpoint_deg"] == [bare["setpoint_deg"][i] for i in unloaded] == [20.0, -20.0]
    assert h["load_Nm"] == [0.0, 0.0] and h["hold_s"] == bare["hold_s"]
    assert [list(x) for x in zip(h["n"], h["m"], strict=True)] == d["nm"]
    ceiling = d["ceiling_C"]
    for i, a in enumerate(h["setpoint_deg"]):
        assert h["hold_error_deg"][i] <= 0.5 * HOLD_TOLERANCE_DEG
        assert abs(h["mean_angle_deg"][i] - a) <= s.deadband_deg
        assert h["peak_temperature_C"][i] < ceiling
        assert h["watchdog_peak_C"][i] < h["watchdog_limit_C"]
        assert abs(h["hold_bead_C"][i] - h["hold_reading_C"][i]) < 0.5
        assert h["hold_reading_C"][i] < h["hold_temperature_C"][i]
    assert h["watchdog_breaches"] == 0 and h["watchdog_faults"] == 0
    assert bh["loaded_design"] is None  # the loaded design is searched and held in the full run
    text = (report_dir / "report.md").read_text()
    assert "A design variant, not the paper's build" in text
