"""amm.identify.fit on synthetic traces from known parameters: recovery, honest intervals
(coverage over noisy replicates), self-sensing (resistance only), several currents at once,
unidentifiable sets refused or held, bootstrap, Ctrl-C, and the outputs (predict, report, TOML)."""

from __future__ import annotations

import math

import numpy as np
import pytest

pd = pytest.importorskip("pandas")
pytest.importorskip("scipy")

import amm  # noqa: E402
import amm.identify as ident  # noqa: E402
from amm.errors import ParameterError  # noqa: E402

BASE = amm.WireParams.flexinol_lt_006()
TRUE = BASE.replace(a_s=71.0, a_f=80.5, h0=85.0)
RIG = {"load": {"kind": "constant", "force": 2.0}}
NOISE = {"displacement": 4e-6, "resistance": 4e-3}


def pulse(current: float, on: float = 1.0, total: float = 3.0, dt: float = 0.02) -> pd.DataFrame:
    t = np.arange(0.0, total + dt / 2, dt)
    return pd.DataFrame({"time": t, "current": np.where(t < on, current, 0.0)})


def traces(
    params: amm.WireParams,
    currents: list[float],
    seed: int,
    measured=("displacement", "resistance"),
    noise=NOISE,
    **kw,
) -> list[pd.DataFrame]:
    return [
        ident.synthesize(params, pulse(i, **kw), list(measured), rig=RIG, noise=noise, seed=seed * 100 + k)
        for k, i in enumerate(currents)
    ]


def test_global_search_recovers_three_parameters_from_several_currents() -> None:
    """Two currents fitted at once, from a start 6-8 K and 35 % off: the global search finds
    the true transformation temperatures and convection to within 3 standard errors, and the
    fitted traces match the noise level (reduced chi-square about 1)."""
    frames = traces(TRUE, [0.32, 0.42], seed=1)
    res = ident.fit(
        frames, params=BASE, fit=["a_s", "a_f", "h0"], rig=RIG, popsize=8, maxiter=15, progress=False
    )
    assert res.generations >= 1 and not res.interrupted
    for n in ("a_s", "a_f", "h0"):
        assert abs(res.values[n] - getattr(TRUE, n)) < 3 * res.stderr[n] + 1e-9, (
            n,
            res.values[n],
            res.stderr[n],
        )
        assert res.stderr[n] > 0
    assert res.params.a_s == pytest.approx(res.values["a_s"])
    assert 0.8 < res.chi2 / res.dof < 1.25
    for (exp, col), s in res.noise.items():  # estimated from the residuals, close to the truth
        assert res.noise_source[(exp, col)] == "residuals of the fit"
        assert s == pytest.approx(NOISE[col], rel=0.15)
    assert list(res.correlation.index) == ["a_s", "a_f", "h0"]
    assert np.allclose(np.diag(res.correlation.to_numpy()), 1.0)


def _coverage(start: dict[str, float], pulses: list[float], seeds: range) -> dict[str, int]:
    """How often each parameter of `start` has its TRUE value inside the 95 % interval, over fits
    of those parameters from `start` to replicates of `pulses` with their noise seeded by `seeds`."""
    covered = dict.fromkeys(start, 0)
    for seed in seeds:
        res = ident.fit(
            traces(TRUE, pulses, seed=seed),
            params=TRUE.replace(**start),
            fit=list(start),
            rig=RIG,
            global_search=False,
            progress=False,
        )
        for n in covered:
            lo, hi = res.interval[n]
            covered[n] += lo <= getattr(TRUE, n) <= hi
    return covered


def test_true_values_fall_inside_the_95_percent_intervals_in_most_replicates() -> None:
    """8 noisy replicates, noise estimated from the residuals: with honest 95 % intervals each
    parameter is covered 8 times in expectation 7.6, and P(at most 5 of 8) = 0.6 %; intervals
    half as wide as they should be (68 % coverage) would fail this half the time."""
    covered = _coverage({"a_s": 69.0, "h0": 95.0}, [0.4], seeds=range(10, 18))
    assert all(c >= 6 for c in covered.values()), covered


@pytest.mark.slow
def test_coverage_over_forty_replicates() -> None:
    """40 replicates: P(at most 33 of 40 | 95 %) = 1.4 %."""
    covered = _coverage({"a_s": 69.0, "a_f": 82.0, "h0": 95.0}, [0.34, 0.42], seeds=range(1000, 1040))
    assert all(c >= 34 for c in covered.values()), covered


def test_resistance_only_self_sensing_rig() -> None:
    """A self-sensing rig with no displacement sensor: a voltage drive through a sampling
    resistor and leads, only the sampling voltage recorded. The transformation temperatures and
    the convection still come out (the resistance drop through the transformation)."""
    rig = {"load": {"kind": "constant", "force": 2.0}, "sampling_resistance": 1.0, "lead_resistance": 1.5}
    t = np.arange(0.0, 3.0 + 0.01, 0.02)
    frames = []
    for k, v in enumerate([2.6, 3.2]):
        drive = pd.DataFrame({"time": t, "voltage": np.where(t < 1.0, v, 0.05)})
        frames.append(
            ident.synthesize(
                TRUE, drive, ["sampling_voltage"], rig=rig, noise={"sampling_voltage": 2e-4}, seed=40 + k
            )
        )
    res = ident.fit(
        frames,
        params=TRUE.replace(a_s=68.0, a_f=83.0, h0=100.0),
        fit=["a_s", "a_f", "h0"],
        rig=rig,
        global_search=False,
        progress=False,
    )
    for n in ("a_s", "a_f", "h0"):
        assert abs(res.values[n] - getattr(TRUE, n)) < 4 * res.stderr[n], (n, res.values[n], res.stderr[n])
    assert res.stderr["a_s"] < 1.0 and res.stderr["h0"] < 5.0


def _cold_temperature_trace() -> list[pd.DataFrame]:
    """Heating that stays below A_s: the trace depends on density x specific heat only."""
    return [
        ident.synthesize(
            TRUE,
            pulse(i, on=1.0, total=2.0),
            ["temperature"],
            rig=RIG,
            noise={"temperature": 0.05},
            seed=7 + k,
        )
        for k, i in enumerate([0.15, 0.2])
    ]


def test_density_and_specific_heat_from_a_temperature_trace_are_refused() -> None:
    with pytest.raises(ParameterError) as info:
        ident.fit(
            _cold_temperature_trace(),
            params=TRUE,
            fit=["density", "specific_heat"],
            rig=RIG,
            global_search=False,
            progress=False,
        )
    assert info.value.field == "fit"
    assert set(info.value.value) == {"density", "specific_heat"}
    assert "density" in str(info.value) and "specific_heat" in str(info.value)


def test_hold_unidentifiable_keeps_one_of_the_pair_fixed() -> None:
    """With hold_unidentifiable=True one of the pair is held at its start and the other fitted:
    their product, what the trace determines, comes out right."""
    start = TRUE.replace(specific_heat=700.0)
    res = ident.fit(
        _cold_temperature_trace(),
        params=start,
        fit=["density", "specific_heat"],
        rig=RIG,
        global_search=False,
        hold_unidentifiable=True,
        progress=False,
    )
    assert len(res.held) == 1 and len(res.names) == 1
    product = res.params.density * res.params.specific_heat
    assert product == pytest.approx(TRUE.density * TRUE.specific_heat, rel=0.01)


def test_bootstrap_intervals_agree_with_the_jacobian_ones() -> None:
    frames = traces(TRUE, [0.4], seed=3)
    res = ident.fit(
        frames,
        params=TRUE,
        fit=["a_s", "h0"],
        rig=RIG,
        global_search=False,
        bootstrap=16,
        seed=5,
        progress=False,
    )
    boot = res.bootstrap
    assert boot is not None and boot["samples"].shape == (16, 2)
    for n in ("a_s", "h0"):
        ratio = boot["stderr"][n] / res.stderr[n]
        assert 0.6 < ratio < 1.6, (n, ratio)  # 16 replicates: the sd of an sd estimate is about 18 %


def test_ctrl_c_returns_the_best_so_far(monkeypatch: pytest.MonkeyPatch) -> None:
    """A KeyboardInterrupt during the search returns the best candidate seen, flagged."""
    import importlib

    fit_module = importlib.import_module("amm.identify.fit")
    real = fit_module.simulate_population
    calls = {"n": 0}

    def interrupting(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 4:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(fit_module, "simulate_population", interrupting)
    frames = traces(TRUE, [0.4], seed=4)
    res = ident.fit(frames, params=BASE, fit=["a_s", "h0"], rig=RIG, popsize=6, maxiter=10, progress=False)
    assert res.interrupted
    assert math.isfinite(res.chi2)
    assert BASE.replace(**res.values) == res.params


def test_predict_report_and_toml_for_amm_simulate(tmp_path) -> None:
    frames = traces(TRUE, [0.4], seed=5)
    res = ident.fit(frames, params=TRUE, fit=["a_s", "h0"], rig=RIG, global_search=False, progress=False)
    pred = res.predict(frames[0])
    assert list(pred.columns) == ["time", "displacement", "resistance"]
    resid = frames[0]["displacement"] - pred["displacement"]
    assert float(np.std(resid)) == pytest.approx(NOISE["displacement"], rel=0.2)
    assert np.allclose(res.residuals[0]["displacement"], resid)
    md = res.report(tmp_path / "rep")
    text = md.read_text()
    assert "a_s" in text and "95 %" in text and "fit_1.png" in text
    assert (tmp_path / "rep" / "fit_1.png").stat().st_size > 10_000
    from amm.config import load_config, run_config

    cfg = load_config(tmp_path / "rep" / "params.toml")
    assert ident.load_params(tmp_path / "rep" / "params.toml") == res.params
    out = run_config(cfg, tmp_path / "sim", plot=False)
    stroke = float(np.max(out.columns["displacement_mm"])) * 1e-3  # the same drive through `amm simulate`
    assert stroke == pytest.approx(float(pred["displacement"].max()), rel=0.03)
