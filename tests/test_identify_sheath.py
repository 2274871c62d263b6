"""Sheath parameters fitted like wire parameters: on a rig with an `amm.Sheath`, the names
`sheath.<field>` are identified from synthetic traces of known sheath values plus noise, with
honest intervals; a population is evaluated in one bank per distinct sheath (the result equal
to one bank per candidate), and what cannot work is refused with the name of what is wrong."""

from __future__ import annotations

import numpy as np
import pytest

pd = pytest.importorskip("pandas")
pytest.importorskip("scipy")

import amm  # noqa: E402
import amm.identify as ident  # noqa: E402
from amm.errors import ParameterError  # noqa: E402
from amm.identify.data import Experiment  # noqa: E402
from amm.identify.model import Replay, simulate_population  # noqa: E402

BASE = amm.WireParams.flexinol_lt_006()
PRESET = amm.Sheath.ecoflex_00_30()


def cast(conductivity: float = 0.2, outer_h: float = 10.0, contact: float = 2000.0) -> amm.Sheath:
    """The paper's cell (Ecoflex 00-30 around the 0.15 mm wire) with three values of choice."""
    return amm.Sheath(
        PRESET.cell_radius,
        conductivity,
        PRESET.density,
        PRESET.specific_heat,
        outer_h,
        PRESET.outer_area_ratio,
        contact_conductance=contact,
    )


TRUE = cast()
LOAD = {"load": {"kind": "constant", "force": 2.0}}
NOISE = {"displacement": 5e-6, "resistance": 3e-3}


def heat_and_cool(current: float, on: float, total: float = 24.0, dt: float = 0.2) -> pd.DataFrame:
    t = np.arange(0.0, total + dt / 2, dt)
    return pd.DataFrame({"time": t, "current": np.where(t < on, current, 0.0)})


def trace(params: amm.WireParams, current: float, on: float, seed: int, **kw) -> pd.DataFrame:
    return ident.synthesize(
        params,
        heat_and_cool(current, on, **kw),
        ["displacement", "resistance"],
        rig={**LOAD, "sheath": TRUE},
        noise=NOISE,
        seed=seed,
    )


def test_wire_and_sheath_fields_recovered_together_from_two_currents() -> None:
    """a_s of the wire with the cast's conductivity, outer coefficient and contact conductance,
    from a start 2 K, 50 %, 40 % and 50 % off: the global search and polish land within 3
    standard errors of the truth (the conductivity to 0.5 %, the outer coefficient to 35 %),
    the traces are matched to the noise, `res.sheath` carries the fitted values and `predict`
    uses it."""
    truth = BASE.replace(a_s=69.0)
    frames = [trace(truth, 0.45, 6.0, seed=1, total=16.0), trace(truth, 0.7, 2.0, seed=2, total=16.0)]
    names = ["a_s", "sheath.conductivity", "sheath.outer_h", "sheath.contact_conductance"]
    res = ident.fit(
        frames,
        params=BASE.replace(a_s=67.0),
        fit=names,
        rig={**LOAD, "sheath": cast(0.3, 6.0, 3000.0)},
        bounds={"sheath.outer_h": (2.0, 40.0)},  # 16 s of cooling see it weakly: room to be wrong
        popsize=4,
        maxiter=3,
        progress=False,
    )
    assert res.at_bound == []
    want = [69.0, 0.2, 10.0, 2000.0]
    for n, v in zip(names, want, strict=True):
        assert abs(res.values[n] - v) < 3 * res.stderr[n], (n, res.values[n], res.stderr[n])
    assert 0.8 < res.chi2 / res.dof < 1.25
    assert res.sheath is not None
    assert res.sheath.conductivity == pytest.approx(res.values["sheath.conductivity"])
    assert res.sheath.outer_h == pytest.approx(res.values["sheath.outer_h"])
    assert res.params.a_s == pytest.approx(res.values["a_s"])
    assert res.table().loc["sheath.conductivity", "unit"] == "W/(m K)"
    # the fit's own prediction of the data: residuals at the noise level
    pred = res.predict(frames[0])
    rms = float(np.sqrt(np.mean((pred["resistance"] - frames[0]["resistance"]) ** 2)))
    assert rms == pytest.approx(NOISE["resistance"], rel=0.2)


def test_sheath_intervals_cover_the_truth_in_most_replicates() -> None:
    """8 noisy replicates (noise estimated from the residuals): each true value inside its
    95 % interval at least 6 times (P(at most 5 of 8 | 95 %) = 0.6 %)."""
    covered = {"sheath.conductivity": 0, "sheath.outer_h": 0}
    for rep in range(8):
        res = ident.fit(
            [trace(BASE, 0.55, 4.0, seed=10 + rep)],
            params=BASE,
            fit=list(covered),
            rig={**LOAD, "sheath": cast(0.26, 7.0)},
            global_search=False,
            progress=False,
        )
        for n in covered:
            lo, hi = res.interval[n]
            covered[n] += lo <= getattr(TRUE, n.removeprefix("sheath.")) <= hi
    assert all(c >= 6 for c in covered.values()), covered


def test_one_bank_per_distinct_sheath_and_the_same_numbers_as_one_bank_per_candidate(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Five candidates with three distinct sheath values are three banks, and each candidate's
    prediction is bit-identical to its own one-system bank."""
    exp = Experiment(trace(BASE, 0.55, 2.0, seed=3, total=4.0))
    replay = Replay(exp, ident.data.check_rig({**LOAD, "sheath": cast()}))
    names = ["h0", "a_s", "sheath.conductivity"]
    x = np.array(
        [
            [100.0, 68.0, 0.2],
            [100.0, 69.0, 0.2],
            [100.0, 68.0, 0.3],
            [100.0, 70.0, 0.25],
            [100.0, 68.5, 0.3],
        ]
    )
    built = []
    bank = Replay.bank

    def counting(self, *args, **kw):
        b = bank(self, *args, **kw)
        built.append(b.n_systems)
        return b

    monkeypatch.setattr(Replay, "bank", counting)
    preds, ok = simulate_population([replay], BASE, names, x, threads=2)
    assert sorted(built) == [1, 2, 2] and ok.all()
    built.clear()
    for i, row in enumerate(x):
        one, ok1 = simulate_population([replay], BASE, names, row[None, :], threads=1)
        assert ok1.all()
        for c in ("displacement", "resistance"):
            assert np.array_equal(one[0][c][0], preds[0][c][i])


def test_sheath_candidates_the_core_refuses_are_penalised_not_fatal() -> None:
    """A cell thinner than the wire is not a sheath: that candidate is reported not ok, the
    others are simulated."""
    exp = Experiment(trace(BASE, 0.55, 2.0, seed=4, total=2.0))
    replay = Replay(exp, ident.data.check_rig({**LOAD, "sheath": cast()}))
    x = np.array([[PRESET.cell_radius], [0.5 * BASE.diameter / 2]])
    _, ok = simulate_population([replay], BASE, ["sheath.cell_radius"], x)
    assert ok.tolist() == [True, False]


def test_wire_convection_under_a_sheath_is_refused_as_unidentifiable() -> None:
    """With a sheath the wire's own convection h0 is replaced by conduction into the cast
    (docs/physics.md): the data cannot see it, and the fit says so."""
    frames = [trace(BASE, 0.55, 2.0, seed=5, total=6.0)]
    with pytest.raises(ParameterError) as info:
        ident.fit(
            frames,
            params=BASE,
            fit=["h0", "sheath.conductivity"],
            rig={**LOAD, "sheath": TRUE},
            global_search=False,
            progress=False,
        )
    assert info.value.field == "fit" and "h0" in info.value.value


def test_a_preset_on_its_own_wire_is_fitted_as_its_explicit_equivalent() -> None:
    """`Sheath.ecoflex_00_30()` on the paper's 0.15 mm wire: the fit starts from the same
    numbers (one polish from the truth stays at the truth within its error)."""
    truth = amm.Sheath(
        PRESET.cell_radius,
        PRESET.conductivity,
        PRESET.density,
        PRESET.specific_heat,
        PRESET.outer_h,
        PRESET.outer_area_ratio,
    )
    frames = [
        ident.synthesize(
            BASE, heat_and_cool(0.55, 2.0, total=6.0), ["resistance"], rig={**LOAD, "sheath": truth}, seed=6
        )
    ]
    res = ident.fit(
        frames,
        params=BASE,
        fit=["sheath.conductivity"],
        rig={**LOAD, "sheath": PRESET},
        global_search=False,
        progress=False,
        bounds={"sheath.conductivity": (0.1, 0.4)},
    )
    assert res.values["sheath.conductivity"] == pytest.approx(0.2, rel=1e-6)


def test_what_cannot_be_fitted_is_named() -> None:
    frames = [trace(BASE, 0.55, 2.0, seed=7, total=2.0)]
    with pytest.raises(ParameterError) as info:  # no sheath on the rig
        ident.fit(frames, params=BASE, fit=["sheath.outer_h"], rig=LOAD, progress=False)
    assert info.value.field == "rig.sheath"
    with pytest.raises(ParameterError) as info:  # perfect contact has no finite start
        ident.fit(
            frames,
            params=BASE,
            fit=["sheath.contact_conductance"],
            rig={**LOAD, "sheath": cast(contact=float("inf"))},
            progress=False,
        )
    assert info.value.field == "sheath.contact_conductance"
    with pytest.raises(ParameterError) as info:  # not a sheath field
        ident.fit(frames, params=BASE, fit=["sheath.colour"], rig={**LOAD, "sheath": TRUE}, progress=False)
    assert info.value.field == "fit"
    with pytest.raises(ParameterError) as info:  # the preset's cell follows the wire's diameter
        ident.fit(
            frames,
            params=BASE.replace(diameter=0.25e-3),
            fit=["sheath.outer_h"],
            rig={**LOAD, "sheath": PRESET},
            progress=False,
        )
    assert info.value.field == "rig.sheath"
    with pytest.raises(ParameterError) as info:
        ident.data.check_rig({"sheath": "ecoflex"})
    assert info.value.field == "rig.sheath"


def test_the_fitted_sheath_is_written_into_the_scenario(tmp_path) -> None:
    res = ident.fit(
        [trace(BASE, 0.55, 4.0, seed=8)],
        params=BASE,
        fit=["sheath.conductivity"],
        rig={**LOAD, "sheath": cast(0.25)},
        global_search=False,
        progress=False,
    )
    text = res.to_toml(tmp_path / "wire.toml").read_text()
    assert f"#   conductivity = {res.sheath.conductivity!r}, fitted: +-" in text
    assert "#   outer_h = 10.0" in text
    ident.load_params(tmp_path / "wire.toml")  # still a valid scenario
    report = res.report(tmp_path / "report").read_text()
    assert "| sheath.conductivity |" in report and "W/(m K)" in report
    # the noise was estimated: the reduced chi-square is 1 by construction, not because given
    assert "(from the residuals)" in report


def test_ctrl_c_in_one_sheath_group_stops_them_all(monkeypatch: pytest.MonkeyPatch) -> None:
    """A KeyboardInterrupt in one group's replay reaches the caller, and the other groups stop
    at their next sample: no worker thread is left running."""
    import threading

    exp = Experiment(trace(BASE, 0.55, 2.0, seed=9, total=20.0))
    replay = Replay(exp, ident.data.check_rig({**LOAD, "sheath": cast()}))
    bank = Replay.bank
    stopped_by_cancel = []
    interrupted = threading.Event()

    class Interrupting:
        def __init__(self, inner, first: bool) -> None:
            self.inner, self.first, self.calls = inner, first, 0

        def __getattr__(self, name):
            return getattr(self.inner, name)

        def advance(self, *args, **kw):
            self.calls += 1
            if self.first and self.calls == 3:
                interrupted.set()
                raise KeyboardInterrupt
            if not self.first and self.calls == 2:
                # However the threads are scheduled (a loaded machine can hold the interrupting
                # one back), the others cannot run to the end before the interrupt.
                assert interrupted.wait(timeout=120), "the interrupting group never got to its call"
            stopped_by_cancel.append(self.calls)
            return self.inner.advance(*args, **kw)

    def wrapped(self, base, x_full, n, sheath=None):
        return Interrupting(bank(self, base, x_full, n, sheath), sheath.conductivity == 0.2)

    monkeypatch.setattr(Replay, "bank", wrapped)
    before = threading.active_count()
    x = np.array([[0.2], [0.3], [0.4]])
    with pytest.raises(KeyboardInterrupt):
        simulate_population([replay], BASE, ["sheath.conductivity"], x, threads=2)
    assert threading.active_count() == before
    # The other group that was running stopped at its next sample, far from its end.
    assert len(stopped_by_cancel) < exp.time.size - 1, stopped_by_cancel
