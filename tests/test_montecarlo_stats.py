"""Statistics on cases with known answers, and the strategies compared."""

from __future__ import annotations

import math

import amm
import numpy as np
import pytest
from _mc_helpers import small_study_dict
from amm.montecarlo import (
    Study,
    UserStrategy,
    clopper_pearson_interval,
    run_chunk_arrays,
    run_study,
    spearman,
    weibull_fit,
    wilson_interval,
)
from amm.montecarlo.study import LifeLaw
from amm.montecarlo.summary import mcnemar_exact, newcombe_difference_interval
from scipy import stats


def test_binomial_intervals_known_values():
    lo, hi = wilson_interval(5, 10)
    assert lo == pytest.approx(0.2366, abs=1e-4) and hi == pytest.approx(0.7634, abs=1e-4)
    lo, hi = clopper_pearson_interval(5, 10)
    assert lo == pytest.approx(0.1871, abs=1e-4) and hi == pytest.approx(0.8129, abs=1e-4)
    lo, hi = clopper_pearson_interval(0, 30)
    assert lo == 0.0 and hi == pytest.approx(1 - 0.025 ** (1 / 30), rel=1e-9)
    assert clopper_pearson_interval(30, 30)[1] == 1.0
    # Newcombe (1998), method 10, his example 56/70 - 48/80
    lo, hi = newcombe_difference_interval(56, 70, 48, 80)
    assert lo == pytest.approx(0.0524, abs=1e-4) and hi == pytest.approx(0.3339, abs=1e-4)
    assert mcnemar_exact(1, 9) == pytest.approx(22 / 1024) and mcnemar_exact(0, 0) == 1.0


def test_weibull_fit_recovers_parameters():
    x = stats.weibull_min.rvs(2.0, scale=1e6, size=3000, random_state=np.random.default_rng(3))
    f = weibull_fit(x)
    assert f["shape"] == pytest.approx(2.0, rel=0.06)
    assert f["scale"] == pytest.approx(1e6, rel=0.04)
    assert f["b10"] == pytest.approx(1e6 * (-math.log(0.9)) ** 0.5, rel=0.08)
    assert weibull_fit(np.full(5, 3.0))["shape"] == math.inf


def test_life_law_through_the_vendor_anchors():
    law = LifeLaw()
    n = law.cycles_to_failure(np.array([172e6, 100e6, 0.0]))
    assert n[0] == pytest.approx(1e6) and n[1] == pytest.approx(1e7) and n[2] == math.inf
    assert LifeLaw(endurance_limit=120e6).cycles_to_failure(np.array([110e6]))[0] == math.inf


def test_spearman_monotone_and_constant():
    x = np.linspace(0, 1, 20)
    r = spearman({"x": x, "c": np.ones(20)}, {"y": np.exp(-x)})
    assert r["y"]["x"] == pytest.approx(-1.0) and math.isnan(r["y"]["c"])


def test_deterministic_study_every_sample_equal(tmp_path):
    d = small_study_dict(samples=6, cycles=2)
    d["inputs"] = {}
    d["sensor"] = {"noise": 0.0}  # the ADC still quantises, identically for every sample
    res = run_study(Study.from_dict(d), tmp_path, progress=False, report=False, chunk_size=4)
    for name, df in res.tables().items():
        for col in ("peak_temperature", "stroke_first", "damage", "time_above_af"):
            assert df[col].nunique() == 1, (name, col)
        o = res.summary["strategies"][name]["overheat"]
        assert o["count"] in (0, 6)
        assert res.summary["strategies"][name]["life"]["shape"] == math.inf
    ol = res.summary["strategies"]["open_loop"]
    assert ol["overheat"]["probability"] == 1.0 and ol["longest_on_time_max"] == pytest.approx(0.3)
    # Miner: damage is the sum over cycles of 1/N(sigma_max)
    df = res.tables()["open_loop"]
    assert df["damage"][0] > 0 and df["cycles_to_failure"][0] == pytest.approx(2 / df["damage"][0])


def test_h_scatter_on_the_closed_form_steady_temperature():
    """Constant resistance (alpha = 0), below A_s: T = T0 + i^2 R / (h S), i = V / (R + R_samp)."""
    v = 0.875
    d = {
        "study": {"name": "steady", "seed": 4, "samples": 8, "cycles": 1},
        "amm": {"sds": 1, "channels": 1, "strands": 1, "lead_resistance": 0.0,
                "load": {"kind": "constant", "force": 0.0}},
        "wire": {"alpha_m": 0.0, "alpha_a": 0.0},
        "inputs": {"h0": {"rel_sd": 0.1, "level": "sample"}},
        "strategies": [{"kind": "pulse", "name": "dc", "voltage": v, "heat_time": 40.0, "cycle_time": 40.0,
                        "dt": 0.01}],
        "solver": {"record_interval": 40.0},
    }
    st = Study.from_dict(d)
    r = run_chunk_arrays(st, "dc", 0, 8)
    p = amm.WireParams.table_a1()
    rw = p.resistance_per_length * p.length
    i = v / (rw + 1.0)
    s = math.pi * p.diameter * p.length
    h = r["in_h0"]
    expected = p.ambient_temperature + i**2 * rw / (h * s)
    assert expected.max() < p.a_s  # stays martensite: the closed form holds
    np.testing.assert_allclose(r["peak_temperature"], expected, rtol=1e-6)
    assert stats.spearmanr(h, r["peak_temperature"]).statistic == pytest.approx(-1.0)
    assert np.all(r["time_above_ageing"] == 0.0) and not r["overheated"].any()


def test_ambient_scatter_shifts_the_rest_temperature_one_to_one():
    d = small_study_dict(samples=5, cycles=1)
    d["inputs"] = {"ambient_temperature": {"sd": 5.0, "level": "sample"}}
    d["strategies"] = [{"kind": "pulse", "name": "off", "voltage": 1e-6, "heat_time": 0.01,
                        "cycle_time": 0.5}]
    r = run_chunk_arrays(Study.from_dict(d), "off", 0, 5)
    # the bank starts at ambient and stays there without drive
    np.testing.assert_allclose(r["peak_temperature"], r["in_ambient_temperature"], atol=1e-6)


def test_user_controller_matches_the_builtin_pulse():
    d = small_study_dict(samples=4, cycles=1)
    st = Study.from_dict(d)
    ref = run_chunk_arrays(st, "open_loop", 0, 4)

    def full_on(obs):
        return np.ones_like(obs.sampling_voltage)

    user = UserStrategy(name="mine", controller=full_on, voltage=7.0, heat_window=0.3, cycle_time=3.3,
                        period=0.3)
    user.validate()
    st.strategies.append(user)
    mine = run_chunk_arrays(st, "mine", 0, 4)
    np.testing.assert_allclose(mine["peak_temperature"], ref["peak_temperature"], rtol=1e-12)


def test_watchdog_records_and_enforces():
    d = small_study_dict(samples=4, cycles=2)
    r = run_chunk_arrays(Study.from_dict(d), "open_loop", 0, 4)
    assert np.all(r["breach_on_time"] == 2) and np.all(r["breach_on_time_first"] == 0)
    assert np.all(r["breach_on_time_peak"] >= 0.2)
    d["watchdog"] = {"max_on_time": 0.1, "enforce": True}
    r2 = run_chunk_arrays(Study.from_dict(d), "open_loop", 0, 4)
    # the watchdog acts at the record interval (10 ms): cut within one interval of the limit
    assert np.all(r2["longest_on_time"] <= 0.1 + 0.01 + 1e-9)
    assert np.all(r2["peak_temperature"] < r["peak_temperature"])


def test_self_sensing_overheats_less_than_open_loop(tmp_path):
    """The same scattered 4 x 4 population under the paper's pulse and under self-sensing cut-off."""
    d = {
        "study": {"name": "compare", "seed": 2024, "samples": 24, "cycles": 1, "chunk_size": 12},
        "inputs": {"diameter": {"rel_sd": 0.01}, "transformation_shift": {"sd": 1.0, "lot_sd": 5.0},
                   "h0": {"rel_sd": 0.1}, "supply_voltage": {"rel_sd": 0.02}},
        "strategies": [{"preset": "paper_pulse", "name": "open_loop"}, {"preset": "self_sensing"}],
    }
    res = run_study(Study.from_dict(d), tmp_path, progress=False)
    tables = res.tables()
    for col in [c for c in tables["open_loop"].columns if c.startswith("in_")] + ["sample"]:
        # the same population under both strategies
        np.testing.assert_array_equal(tables["open_loop"][col], tables["self_sensing"][col])
    s = res.summary["strategies"]
    p_ol, p_ss = s["open_loop"]["overheat"]["probability"], s["self_sensing"]["overheat"]["probability"]
    assert p_ss < p_ol
    # the intervals separate: the difference is not sampling noise
    ci_ss = s["self_sensing"]["overheat"]["clopper_pearson"]
    ci_ol = s["open_loop"]["overheat"]["clopper_pearson"]
    assert ci_ss[1] < ci_ol[0]
    comp = res.summary["comparison"][1]
    lo, hi = comp["difference_interval"]
    assert comp["strategy"] == "self_sensing" and lo <= p_ss - p_ol <= hi < 0
    assert comp["overheat_only_reference"] > 0 and comp["mcnemar_p"] < 0.01
    assert s["self_sensing"]["peak_temperature"]["p95"] < s["open_loop"]["peak_temperature"]["p50"]
    # both strategies reach the full stroke; cutting at B loses none of it
    assert s["self_sensing"]["stroke"]["first_mean"] == pytest.approx(s["open_loop"]["stroke"]["first_mean"],
                                                                     rel=0.05)
    report = (tmp_path / "report" / "report.md").read_text()
    assert "`self_sensing` overheats with probability" in report and "lower than `open_loop`" in report
    ci = f"(95 % CI [{100 * lo:+.1f}, {100 * hi:+.1f}]"
    assert f"{100 * (p_ss - p_ol):+.1f} percentage points {ci}" in report
    assert f"{comp['overheat_only_reference']} overheat only under `open_loop`" in report
    for png in ("hist_peak_temperature", "cdf_peak_temperature_life", "overheat_comparison", "hist_life",
                "stroke_degradation"):
        assert (tmp_path / "report" / f"{png}.png").stat().st_size > 1000


def test_the_report_flags_solver_failures():
    from amm.montecarlo.report import failure_text

    ok = {"strategies": {"a": {"failed_systems": 0}, "b": {"failed_systems": 0}}}
    assert failure_text(ok) == []
    bad = {"strategies": {"a": {"failed_systems": 0}, "b": {"failed_systems": 3}}}
    assert "3 under `b`" in failure_text(bad)[0] and "`a`" not in failure_text(bad)[0]
