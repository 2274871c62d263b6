"""Benchmark: 100,000 wires through 100 of the paper's pulse cycles (14 V / 300 ms / 6 s), batched
and through the plain single-wire API, side by side.

The population is the example study's scattered 4 x 4 AMMs (32 wires each: 3125 AMMs for
100,000 wires), run through `amm.montecarlo.run_chunk_arrays` chunk by chunk, exactly as a study
runs (sensor readings, watchdog and every output included). `--measure-cycles` cycles are timed;
when that is fewer than `--cycles`, the figure for `--cycles` is extrapolated linearly (every
cycle costs about the same: fixed RK4 steps while heating, adaptive cooling from the same kind
of state) and the output says so.

Side by side, the same population through the plain API in a Python loop, on a subsample of
`--single` AMMs (extrapolated to the whole population and every cycle):

* one `WireBank(n_systems=1)` per AMM with that AMM's per-wire parameters, two `advance` calls
  per cycle (the pulse at RK4 dt = 1 ms, then adaptive cooling with the study's tolerances);
  its peak temperatures are checked against the batched run;
* one `WireBank` per wire (a single strand with its own parameters; the rest of its set as lead
  resistance, its share of the bias spring): the single-wire API, two calls per cycle;
* `amm.simulate` per wire (the same, recorded every 0.1 s), on a smaller subsample.

    python benches/bench_montecarlo.py --wires 100000 --cycles 100 --measure-cycles 5 --threads 2
"""

from __future__ import annotations

import argparse
import os
import time
from typing import Any

import amm
import numpy as np
from amm.montecarlo import Study
from amm.montecarlo.cli import example_studies
from amm.montecarlo.distributions import sample_inputs, wire_overrides
from amm.montecarlo.runner import run_chunk_arrays


def population(n_amms: int, cycles: int) -> Study:
    """The example study's population under the paper's open-loop pulse only."""
    d = Study.from_toml(example_studies()["paper_strategies_4x4"]).to_dict()
    d["study"].update(samples=n_amms, cycles=cycles)
    d["strategies"] = [s for s in d["strategies"] if s["name"] == "open_loop"]
    return Study.from_dict(d)


def per_amm_inputs(study: Study, n: int) -> tuple[dict[str, Any], Any, Any]:
    """Per-wire overrides `(n, wires)`, supply voltages `(n,)` and load scales `(n,)`."""
    w = study.amm.wires
    vals = sample_inputs(study.seed, np.arange(n), study.inputs, w)
    ov = wire_overrides(vals, study.wire_params(), n, w)
    s = study.strategies[0]
    supply = s.voltage * vals["supply_voltage"][:, 0] if "supply_voltage" in vals else np.full(n, s.voltage)
    scale = vals["load_scale"][:, 0] if "load_scale" in vals else np.ones(n)
    return ov, supply, scale


def single_system_loop(study: Study, n: int, cycles: int) -> tuple[float, Any]:
    """One `WireBank` per AMM, two advance calls per cycle; (seconds, peak temperature per AMM)."""
    a, sol, s = study.amm, study.solver, study.strategies[0]
    ov, supply, scale = per_amm_inputs(study, n)
    params = study.wire_params()
    peaks = np.zeros(n)
    t0 = time.perf_counter()
    for i in range(n):
        bank = amm.WireBank(params, 1, sds_per_chain=a.sds, channels_per_sds=a.channels,
                            strands_per_channel=a.strands, load=a.load.build(),
                            sampling_resistance=a.sampling_resistance, lead_resistance=a.lead_resistance,
                            overrides={k: v[i:i + 1] for k, v in ov.items()}, load_scale=scale[i:i + 1])
        for _ in range(cycles):
            bank.reset_peaks()
            bank.advance(s.heat_window, voltage=float(supply[i]), method="rk4", dt=s.dt, threads=1)
            bank.advance(s.cycle_time - s.heat_window, method="adaptive", rtol=sol.rtol, atol=sol.atol,
                         h_max=sol.h_max, threads=1)
            peaks[i] = max(peaks[i], float(np.asarray(bank.peak_temperature).max()))
    return time.perf_counter() - t0, peaks


def _wire_cases(study: Study, n: int) -> list[tuple[amm.WireParams, float, float, amm.Load]]:
    """Every wire of the first `n` AMMs as a lone strand: its parameters, the supply, the rest of
    its set as lead resistance, its share of the chain's bias spring."""
    a = study.amm
    ov, supply, scale = per_amm_inputs(study, n)
    base = study.wire_params()
    k_wire = a.load.stiffness * a.sds * a.strands / a.channels  # chain spring seen by one strand
    cases = []
    for i in range(n):
        for j in range(a.wires):
            p = base.replace(**{k: float(v[i, j]) for k, v in ov.items()})
            others = (a.strands - 1) * float(p.resistance_per_length * p.length)
            cases.append((p, float(supply[i]), a.lead_resistance + others,
                          amm.Load.bias_spring(k_wire * float(scale[i]))))
    return cases


def single_wire_loop(study: Study, n: int, cycles: int) -> tuple[float, int]:
    """One single-strand `WireBank` per wire, two advance calls per cycle."""
    sol, s = study.solver, study.strategies[0]
    cases = _wire_cases(study, n)
    t0 = time.perf_counter()
    for p, v, lead, load in cases:
        bank = amm.WireBank(p, 1, load=load, sampling_resistance=study.amm.sampling_resistance,
                            lead_resistance=lead)
        for _ in range(cycles):
            bank.advance(s.heat_window, voltage=v, method="rk4", dt=s.dt, threads=1)
            bank.advance(s.cycle_time - s.heat_window, method="adaptive", rtol=sol.rtol, atol=sol.atol,
                         h_max=sol.h_max, threads=1)
    return time.perf_counter() - t0, len(cases)


def simulate_loop(study: Study, n_wires: int, cycles: int) -> tuple[float, int]:
    """`amm.simulate` per wire, recorded every 0.1 s."""
    sol, s = study.solver, study.strategies[0]
    cases = _wire_cases(study, -(-n_wires // study.amm.wires))[:n_wires]
    t0 = time.perf_counter()
    for p, v, lead, load in cases:
        sched = [(s.heat_window, {"voltage": v, "method": "rk4", "dt": s.dt}),
                 (s.cycle_time - s.heat_window, {"method": "adaptive", "rtol": sol.rtol, "atol": sol.atol,
                                                 "h_max": sol.h_max})] * cycles
        opts = {"lead_resistance": lead, "sampling_resistance": study.amm.sampling_resistance}
        amm.simulate(p, schedule=sched, load=load, record_every=0.1, bank_options=opts)
    return time.perf_counter() - t0, len(cases)


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--wires", type=int, default=100_000)
    ap.add_argument("--cycles", type=int, default=100)
    ap.add_argument("--measure-cycles", type=int, default=5)
    ap.add_argument("--chunk", type=int, default=625, help="AMMs per chunk")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--single", type=int, default=64, help="AMMs of the subsample for the plain-API loops")
    ap.add_argument("--single-cycles", type=int, default=2, help="cycles of the plain-API loops")
    ap.add_argument("--simulate-wires", type=int, default=32, help="wires of the amm.simulate loop")
    ap.add_argument("--repeat", type=int, default=3, help="interleaved repetitions of the side-by-side runs")
    a = ap.parse_args()
    wires_per = population(1, 1).amm.wires
    n = -(-a.wires // wires_per)
    study = population(n, a.measure_cycles)
    run_chunk_arrays(population(2, 1), "open_loop", 0, 2)  # imports (scipy, pyarrow) out of the timing
    print(f"machine: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f} at start; "
          f"threads={a.threads}; core {amm.__version__}")
    t0 = time.perf_counter()
    failed = 0
    peaks = []
    for start in range(0, n, a.chunk):
        r = run_chunk_arrays(study, "open_loop", start, min(n, start + a.chunk), threads=a.threads)
        failed += int((r["status"] != 0).sum())
        peaks.append(r["peak_temperature"])
        print(f"  chunk {start}: {time.perf_counter() - t0:.1f} s", flush=True)
    el = time.perf_counter() - t0
    per_cycle = el / a.measure_cycles
    batched_total = per_cycle * a.cycles
    how = "measured" if a.measure_cycles >= a.cycles else f"extrapolated from {a.measure_cycles}"
    print(f"batched: {n} AMMs x {wires_per} wires = {n * wires_per} wires, {a.measure_cycles} cycles in "
          f"{el:.1f} s ({per_cycle:.1f} s per cycle, {n * wires_per * a.measure_cycles / el:,.0f} "
          f"wire-cycles/s); systems with a solver failure: {failed}; load average "
          f"{os.getloadavg()[0]:.1f} at the end")
    print(f"batched, {a.cycles} cycles: {batched_total / 60:.1f} min ({how})")
    if a.single <= 0:
        return
    side_by_side(a, n, wires_per, batched_total)


def side_by_side(a: argparse.Namespace, n: int, wires_per: int, batched_total: float) -> None:
    """The subsample through the batched runner and the plain-API loops, interleaved `--repeat`
    times (the machine is shared: medians of interleaved runs see the same load)."""
    ns, nc = a.single, a.single_cycles
    sub = population(ns, nc)
    rows: dict[str, list[float]] = {"batched": [], "per_amm": [], "per_wire": [], "simulate": []}
    agree = 0.0
    nw = nsim = 0
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        ref = run_chunk_arrays(sub, "open_loop", 0, ns, threads=a.threads)["peak_temperature"]
        rows["batched"].append((time.perf_counter() - t0) / (ns * nc))
        t_sys, p_sys = single_system_loop(sub, ns, nc)
        agree = max(agree, float(np.abs(p_sys - ref).max()))
        rows["per_amm"].append(t_sys / (ns * nc))
        t_w, nw = single_wire_loop(sub, ns, nc)
        rows["per_wire"].append(t_w / (nw * nc) * wires_per)
        if a.simulate_wires > 0:
            t_s, nsim = simulate_loop(sub, a.simulate_wires, nc)
            rows["simulate"].append(t_s / (nsim * nc) * wires_per)
    med = {k: float(np.median(v)) for k, v in rows.items() if v}
    print(f"side by side ({a.repeat} interleaved runs, medians; {ns} AMMs = {ns * wires_per} wires x {nc} "
          f"cycles; load average {os.getloadavg()[0]:.1f}), per AMM-cycle:")
    labels = {"batched": f"batched runner (threads={a.threads})",
              "per_amm": "one WireBank per AMM, 2 advance calls per cycle",
              "per_wire": f"one WireBank per wire, 2 advance calls per cycle ({nw} wires)",
              "simulate": f"amm.simulate per wire, recorded every 0.1 s ({nsim} wires)"}
    for k, v in med.items():
        print(f"  {labels[k]}: {v * 1e3:.2f} ms, {v / med['batched']:.2f}x the batched runner; "
              f"{n} AMMs x {a.cycles} cycles: {v * n * a.cycles / 60:.1f} min")
    print(f"  peak temperatures of the per-AMM loop within {agree:.2g} C of the batched runner")
    print(f"  (the full batched run above: {batched_total / (n * a.cycles) * 1e3:.2f} ms per AMM-cycle)")


if __name__ == "__main__":
    main()
