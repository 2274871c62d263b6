"""The fault matrix: every sensor fault x every closed-loop controller, with the default
`Watchdog()` enforcing.

One ensemble per controller, one AMM per fault (`SensorFault(..., where=row)`), so a whole
column of the matrix is one vectorised run. For every fault the watchdog must record it
(a sensor-check record of `Watchdog.faults`, or a limit breach) within the case's detection
budget after the fault starts, cut every driven channel of that AMM, and keep the wire's peak
under `SAFE_TEMPERATURE`; the healthy AMM of the same ensemble must never trip. The default run
holds a small AMM for a few seconds; the `slow` run is the paper's 4 x 4 AMM over the paper's
10 s hold. `python tests/test_fault_matrix.py` prints the matrix of docs/reliability.md.
"""

from __future__ import annotations

import dataclasses
import sys
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import amm
import numpy as np
import pytest
from amm import paper
from amm.control import (
    KINDS,
    SAFE_TEMPERATURE,
    SENSOR_CHECKS,
    ClosedLoop,
    SamplingVoltageSensor,
    SensorFault,
    Watchdog,
    hold,
    self_sensing_heating,
)
from amm.matrix import AMM

FULL_SCALE = SamplingVoltageSensor().full_scale
STUDIES = Path(amm.__file__).parent / "montecarlo" / "studies"
#: name -> (fault from time t0, detection budget after t0 in s; None: an in-band error that may
#: go undetected as long as the wire stays safe, see docs/reliability.md, Limits).
FAULTS: dict[str, tuple[Callable[[float], SensorFault], float | None]] = {
    "nan": (lambda t0: SensorFault.nan(t0), 5e-3),
    "dropped 50 %": (lambda t0: SensorFault.dropped(0.5, t0, seed=3), 20e-3),
    "stuck at 0.3 V": (lambda t0: SensorFault.stuck_at(0.3, t0), 3e-3),
    "stuck at 0 V": (lambda t0: SensorFault.stuck_at(0.0, t0), 3e-3),
    "stuck at full scale": (lambda t0: SensorFault.stuck_at(FULL_SCALE, t0), 3e-3),
    "open circuit": (lambda t0: SensorFault.open_circuit(t0), 3e-3),
    "short": (lambda t0: SensorFault.short(t0), 3e-3),
    "offset -100 mV": (lambda t0: SensorFault.offset(-0.1, t0), None),
    "offset +100 mV": (lambda t0: SensorFault.offset(0.1, t0), None),
    "drift -50 mV/s": (lambda t0: SensorFault.drift(-0.05, t0), None),
    "noise 100 mV": (lambda t0: SensorFault.noise(0.1, t0, seed=4), 5e-3),
}
CASES = ("healthy", *FAULTS)


@dataclass(frozen=True)
class Outcome:
    """One cell of the matrix: first record after the fault's start (s; inf: none) and the
    checks that recorded then, peak wire temperature over the run (C), and whether every
    driven channel is cut."""

    detected_after: float
    check: str
    peak: float
    cut: bool


def ensemble_faults(t0: float) -> tuple[SensorFault, ...]:
    """One fault per AMM of an ensemble in `CASES` order (row 0 is healthy)."""
    out = []
    for row, (make, _budget) in enumerate(FAULTS.values(), start=1):
        f = make(t0)
        where = np.zeros((len(CASES), 1), dtype=bool)
        where[row] = True
        out.append(dataclasses.replace(f, where=where))
    return tuple(out)


def outcomes(wd: Watchdog, peak: np.ndarray, driven: np.ndarray, t0: float) -> dict[str, Outcome]:
    """The matrix column from the watchdog's records (`driven`: `(n_amms, channels)`)."""
    res = {}
    for i, name in enumerate(CASES):
        recs = [(wd.fault_first_time[i, k], SENSOR_CHECKS[k]) for k in range(len(SENSOR_CHECKS))]
        recs += [(wd.first_time[i, k], KINDS[k]) for k in range(len(KINDS))]
        recs = [(t - t0, kind) for t, kind in recs if np.isfinite(t)]
        first = min(t for t, _ in recs) if recs else np.inf
        checks = " + ".join(sorted(kind for t, kind in recs if t <= first + 1e-9)) or "-"
        cut = bool(np.all(wd.tripped[i] | ~driven[i]))
        res[name] = Outcome(float(first), checks, float(peak[i]), cut)
    return res


def pd_hold_column(matrix: AMM, hold_s: float, fault_after: float = 1.0) -> dict[str, Outcome]:
    """`amm.control.hold` (calibrate, 4 s cool-down, PD hold) with the fault `fault_after` s
    into the hold."""
    t0 = 0.3 + 4.0 + fault_after
    wd = Watchdog()
    sensor = SamplingVoltageSensor(noise=2e-3, seed=1, fault=ensemble_faults(t0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a cut AMM has no settled samples to average
        r = hold(matrix, n_amms=len(CASES), sensor=sensor, watchdog=wd, duration=hold_s)
    return outcomes(wd, r.peak_temperature, np.broadcast_to(r.controller.mask, wd.tripped.shape), t0)


def heater_column(matrix: AMM, duration: float, t0: float = 0.05) -> dict[str, Outcome]:
    """The self-sensing heater (full power until point B) with the fault from `t0`."""
    wd = Watchdog()
    bank = matrix.build(len(CASES), load=amm.Load.constant(4.0))
    loop = ClosedLoop(matrix, bank, SamplingVoltageSensor(noise=2e-3, seed=1, fault=ensemble_faults(t0)), wd)
    mask = matrix.selection_mask(matrix.n, matrix.m)
    _det, res = self_sensing_heating(loop, mask, duration)
    # the heater's own cut at B counts as cut too
    off = (res.duty[-1] == 0) | wd.tripped
    out = outcomes(wd, res.peak_temperature, np.broadcast_to(mask, wd.tripped.shape), t0)
    return {k: dataclasses.replace(v, cut=bool(np.all(off[i]))) for i, (k, v) in enumerate(out.items())}


def check_column(column: dict[str, Outcome], healthy_peak_max: float) -> None:
    """The assertions of the module docstring for one controller."""
    healthy = column["healthy"]
    assert healthy.detected_after == np.inf, f"healthy AMM recorded {healthy.check}"
    assert healthy.peak < healthy_peak_max
    for name, (_make, budget) in FAULTS.items():
        o = column[name]
        assert o.peak < SAFE_TEMPERATURE, f"{name}: peak {o.peak:.1f} C"
        if budget is not None:
            assert -1e-9 <= o.detected_after <= budget, f"{name}: detected after {o.detected_after} s"
            assert o.cut, f"{name}: drive not cut"
        elif np.isfinite(o.detected_after):
            assert o.cut, f"{name}: detected ({o.check}) but not cut"


def ankle_column(
    hold_s: float,
    fault_after: float = 2.0,
    geometry: object = None,
    healthy: object = None,
    settle_s: float = 1.5,
    watchdog: Watchdog | None = None,
) -> dict[str, Outcome]:
    """The ankle's hold (`amm.ankle`: 20 deg under 0.1 N m, calibrated with a healthy sensor,
    then `hold_calibrated` with the faulty one and the default watchdog), the fault
    `fault_after` s into the hold's clock (after the `settle_s` settle); `geometry` and the
    `healthy` settings default to the bare ankle's, the `watchdog` to `Watchdog()`."""
    from amm.ankle import AnkleGeometry, HoldSettings, calibrate_holds, hold_calibrated, select_holds

    geometry = geometry or AnkleGeometry()
    healthy = healthy or HoldSettings()
    plan = select_holds(geometry, [20.0] * len(CASES), [0.1] * len(CASES), healthy)
    cal = calibrate_holds(geometry, plan, healthy)
    wd = watchdog or Watchdog()
    faulty = dataclasses.replace(
        healthy, sensor=dataclasses.replace(healthy.sensor, fault=ensemble_faults(fault_after)), watchdog=wd
    )
    r = hold_calibrated(geometry, plan, cal, hold_s=hold_s, settle_s=settle_s, settings=faulty)
    assert {(f.amm, f.kind) for f in r.faults} == {(f.amm, f.kind) for f in wd.faults()}
    return outcomes(wd, r.peak_temperature, plan.masks, fault_after)


def montecarlo_column(strategy: str, fault_at: float) -> dict[str, Outcome]:
    """One cycle of a strategy of the paper's Monte Carlo study (`[watchdog]` enforcing), the
    fault from `fault_at` s of the cycle. The outputs count the faults per cycle; their times are
    read from the chunk's watchdog after the cycle."""
    from amm.montecarlo import ChunkRun
    from amm.montecarlo.strategies import Hardware
    from amm.montecarlo.study import Study

    faults = ensemble_faults(fault_at)

    class FaultyStudy(Study):
        def hardware(self, strategy: object) -> Hardware:  # type: ignore[override]
            hw = super().hardware(strategy)  # type: ignore[arg-type]
            return Hardware(dataclasses.replace(hw.sensor, fault=faults), hw.amm)

    base = Study.from_toml(STUDIES / "paper_strategies_4x4.toml")
    study = FaultyStudy(**{f.name: getattr(base, f.name) for f in dataclasses.fields(base)})
    study = dataclasses.replace(study, cycles=1, watchdog=dataclasses.replace(study.watchdog, enforce=True))
    run = ChunkRun(study, study.strategy(strategy), 0, len(CASES), None)
    run.run_cycle(0)
    assert run.watchdog is not None
    # cut: latched by the watchdog, or off at the end of the heating (a heater's own cut at B)
    last = run.loop.measurement
    still_on = np.ones(run.watchdog.tripped.shape, dtype=bool) if last is None else last.valid
    return outcomes(run.watchdog, run.peak, still_on, fault_at)


#: Monte Carlo strategies with the time of the fault in their first cycle (the PD hold's starts
#: after its 0.3 s calibration and 4 s cool-down).
MC_FAULT_AT = {"open_loop": 0.05, "explosive": 0.01, "self_sensing": 0.05, "pd_hold": 5.3}


def check_sensor_column(column: dict[str, Outcome]) -> None:
    """For the open-loop drives, whose healthy pulse breaches its own limits: the healthy AMM
    records no sensor fault, every fault is recorded within its budget and cuts the drive."""
    for name, (_make, budget) in FAULTS.items():
        o = column[name]
        assert o.peak < SAFE_TEMPERATURE, f"{name}: peak {o.peak:.1f} C"
        if budget is not None:
            assert -1e-9 <= o.detected_after <= budget and o.cut, (name, o)


SMALL = AMM(n=2, m=1)


def test_pd_hold_fails_safe_under_every_sensor_fault() -> None:
    check_column(pd_hold_column(SMALL, hold_s=2.0), healthy_peak_max=SMALL.params.a_f + 10.0)


def test_self_sensing_heater_fails_safe_under_every_sensor_fault() -> None:
    check_column(heater_column(SMALL, 0.3), healthy_peak_max=SMALL.params.a_f + 15.0)


def test_montecarlo_self_sensing_fails_safe_under_every_sensor_fault() -> None:
    check_column(montecarlo_column("self_sensing", MC_FAULT_AT["self_sensing"]), healthy_peak_max=110.0)


@pytest.mark.slow
@pytest.mark.parametrize("strategy", ["pd_hold", "open_loop", "explosive"])
def test_montecarlo_strategies_fail_safe_under_every_sensor_fault(strategy: str) -> None:
    column = montecarlo_column(strategy, MC_FAULT_AT[strategy])
    if strategy == "pd_hold":
        check_column(column, healthy_peak_max=110.0)
    else:
        # a healthy open-loop pulse may breach its own limits, never a sensor check
        assert set(column["healthy"].check.split(" + ")) <= {*KINDS, "-"}
        check_sensor_column(column)


@pytest.mark.slow
def test_ankle_hold_fails_safe_under_every_sensor_fault() -> None:
    check_column(ankle_column(hold_s=paper.HOLD_S), healthy_peak_max=AMM().params.a_f + 13.0)


@pytest.mark.slow
def test_cast_ankle_hold_fails_safe_under_every_sensor_fault() -> None:
    """The same on the ankle cast in silicone, with its observer's feed-forward
    (`amm.reproduce.cast`): the watchdog's gate comes after it, so every fault still cuts. The
    on-time check runs on the strand's heat model in the cast (`Watchdog.with_heat_model`, the cast
    hold's `cast_watchdog`): the default leaky duty integral (0.4 s of full power within ~2 s) is
    the bare wire's heuristic and tripped the healthy cast hold, which needs half its power for
    seconds."""
    from amm.ankle import AnkleGeometry, HoldSettings
    from amm.reproduce.cast import CAST_APPROACH_DUTY, CAST_K_ANGLE, CAST_SETTLE_S, cast_watchdog

    cast = AnkleGeometry(sheath=amm.Sheath.ecoflex_00_30())
    settings = HoldSettings(heat_duty=CAST_APPROACH_DUTY, k_angle=CAST_K_ANGLE)
    column = ankle_column(2.0, 1.0, cast, settings, CAST_SETTLE_S, cast_watchdog())
    check_column(column, healthy_peak_max=AMM().params.a_f + 13.0)


@pytest.mark.slow
def test_paper_hold_fails_safe_under_every_sensor_fault() -> None:
    check_column(pd_hold_column(AMM(), hold_s=paper.HOLD_S), healthy_peak_max=AMM().params.a_f + 10.0)


@pytest.mark.slow
def test_paper_heater_fails_safe_under_every_sensor_fault() -> None:
    check_column(heater_column(AMM(), 1.0), healthy_peak_max=AMM().params.a_f + 15.0)


# ----- the fault model itself --------------------------------------------------------------------
IDS = np.arange(3, dtype=np.int64)
TRUE_V = np.full((3, 2), 1.12)


def _read(fault: SensorFault, t: float, index: int = 5, noise: float = 0.0) -> np.ndarray:
    sensor = SamplingVoltageSensor(noise=noise, seed=1, fault=fault)
    return sensor.sample(TRUE_V, TRUE_V, 0.5, 1e-3, IDS, index, t)[0]


def test_each_fault_reads_as_specified_from_its_start_on_its_channels_only() -> None:
    s = SamplingVoltageSensor()
    healthy = _read(SensorFault.nan(9.0), 1.0)
    assert np.allclose(healthy, TRUE_V, atol=s.lsb)
    where = np.array([[True, False], [False, False], [True, True]])
    expect = [
        (SensorFault.nan(1.0, where), np.nan),
        (SensorFault.stuck_at(0.3, 1.0, where), 0.3),
        (SensorFault.stuck_at(0.0, 1.0, where), 0.0),
        (SensorFault.open_circuit(1.0, where), 0.0),
        (SensorFault.short(1.0, where), s.full_scale),
        (SensorFault.offset(-0.1, 1.0, where), 1.02),
        (SensorFault.drift(0.05, 1.0, where), 1.12 + 0.05 * (2.5 - 1.0)),
    ]
    for fault, value in expect:
        before, after = _read(fault, 0.99), _read(fault, 2.5)
        assert np.array_equal(before, healthy), fault.kind
        assert np.array_equal(after[~where], healthy[~where]), fault.kind
        if np.isnan(value):
            assert np.isnan(after[where]).all()
        else:
            assert np.allclose(after[where], value, atol=s.lsb), (fault.kind, after[where])


def test_random_faults_are_deterministic_in_their_seed_and_have_their_statistics() -> None:
    s = SamplingVoltageSensor(fault=SensorFault.noise(0.1, 0.0, seed=4))
    ids = np.arange(400, dtype=np.int64)
    v = np.stack(
        [
            s.sample(np.full((400, 4), 1.2), np.full((400, 4), 1.2), 0.5, 1e-3, ids, k, 0.0)[0]
            for k in range(25)
        ]
    )
    again = s.sample(np.full((400, 4), 1.2), np.full((400, 4), 1.2), 0.5, 1e-3, ids, 3, 0.0)[0]
    assert np.array_equal(again, v[3])
    # 40 000 deviates: the rms is 0.1 V within 2 %, the mean 1.2 V within 3 mV
    assert np.std(v) == pytest.approx(0.1, rel=0.02) and np.mean(v) == pytest.approx(1.2, abs=3e-3)
    other = dataclasses.replace(s, fault=SensorFault.noise(0.1, 0.0, seed=5))
    assert not np.array_equal(
        other.sample(np.full((400, 4), 1.2), np.full((400, 4), 1.2), 0.5, 1e-3, ids, 3, 0.0)[0], v[3]
    )
    drop = SamplingVoltageSensor(fault=SensorFault.dropped(0.3, 0.0, seed=2))
    lost = np.stack(
        [
            np.isnan(drop.sample(np.full((400, 4), 1.2), np.full((400, 4), 1.2), 0.5, 1e-3, ids, k, 0.0)[0])
            for k in range(25)
        ]
    )
    assert lost.mean() == pytest.approx(0.3, abs=0.015)  # 5 sigma of 40 000 Bernoulli(0.3)
    # a lost sample was still expected: `valid` keeps saying the switch was on
    assert drop.sample(TRUE_V, TRUE_V, 0.5, 1e-3, IDS, 0, 0.0)[1].all()


def test_bad_faults_are_refused_naming_the_parameter() -> None:
    from amm.errors import ParameterError

    for make, field in (
        (lambda: SensorFault("melted"), "kind"),
        (lambda: SensorFault.dropped(1.5), "probability"),
        (lambda: SensorFault.noise(-1.0), "rms"),
        (lambda: SensorFault.offset(float("nan")), "value"),
        (lambda: SensorFault.nan(start=float("inf")), "start"),
        (lambda: SensorFault.nan(where=np.array([1, 0])), "where"),
        (lambda: SamplingVoltageSensor(fault="nan"), "fault"),  # type: ignore[arg-type]
    ):
        with pytest.raises(ParameterError) as err:
            make()
        assert err.value.field == field
    bad_shape = SamplingVoltageSensor(fault=SensorFault.nan(0.0, np.ones((2, 5), dtype=bool)))
    with pytest.raises(ParameterError) as err:
        bad_shape.sample(TRUE_V, TRUE_V, 0.5, 1e-3, IDS, 0, 1.0)
    assert err.value.field == "where"


def _print_column(title: str, column: dict[str, Outcome]) -> None:
    print(f"\n{title}")
    for name, o in column.items():
        at = "-" if not np.isfinite(o.detected_after) else f"{o.detected_after * 1e3:.0f} ms"
        print(f"| {name} | {at} | {o.check} | {o.peak:.1f} | {'yes' if o.cut else 'no'} |")


if __name__ == "__main__":  # the matrix of docs/reliability.md
    which = sys.argv[1:] or ["pd", "heater", "ankle", *MC_FAULT_AT]
    if "pd" in which:
        _print_column("PD hold, paper AMM, 10 s", pd_hold_column(AMM(), paper.HOLD_S))
    if "heater" in which:
        _print_column("self-sensing heater, paper AMM", heater_column(AMM(), 1.0))
    if "ankle" in which:
        _print_column("ankle hold, 10 s", ankle_column(paper.HOLD_S))
    for strategy, at in MC_FAULT_AT.items():
        if strategy in which:
            _print_column(f"Monte Carlo {strategy}", montecarlo_column(strategy, at))
