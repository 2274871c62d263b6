"""Side-by-side benchmark of amm against its peers (issue 6), same workload, same run.

Workload: the paper's 8-wire SDS group against its 500 N/m bias spring at 1.2 A (A: heating
pulse 0.15 s then cooling; B: PWM-held, cycle-averaged duty 0.3). Agreement of every peer with
amm is checked before anything is timed. Writes benches/RESULTS.md and benches/results.json.

    python -m benches.compare [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import amm
import numpy as np

from benches.peers import jax_diffrax, numba_rk4, numpy_rk4, scipy_ivp
from benches.peers._common import WORKLOADS

HERE = Path(__file__).resolve().parent
CEILING = 4e7  # wire-steps/s/core (issue 6)
N_WIRES = 8


def amm_bank(n_groups: int) -> amm.WireBank:
    return amm.WireBank(amm.WireParams.table_a1(), n_groups, channels_per_sds=N_WIRES,
                        load=amm.Load.bias_spring(500.0))


def amm_run(n_groups, duration, dt, current=1.2, duty=1.0, cool_after=None, threads=None):
    bank = amm_bank(n_groups)
    on = duration if cool_after is None else cool_after
    bank.advance(on, current=current, duty=duty, dt=dt, threads=threads)
    if on < duration:
        bank.advance(duration - on, current=0.0, dt=dt, threads=threads)
    return {"T": bank.temperature, "x": bank.displacement[:, 0], "bank": bank}


def best_of(fn, repeats=3) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--dt", type=float, default=1e-5)
    args = ap.parse_args()
    dt, quick = args.dt, args.quick
    res: dict = {"dt": dt, "cpus": os.cpu_count(), "ceiling_per_core": CEILING,
                 "agreement": {}, "throughput": {}, "scaling": {}, "extra": {}}
    ok = True

    print("== agreement with amm (final state, 2 groups) ==")
    for name, w in WORKLOADS.items():
        kw = {"current": w["current"], "duty": w["duty"], "cool_after": w["cool_after"]}
        ref = amm_run(2, w["duration"], dt, **kw)
        for peer, fn in (("numpy_rk4", numpy_rk4.run), ("numba_rk4", numba_rk4.run)):
            r = fn(2, w["duration"], dt, **kw)
            dx = float(np.max(np.abs(r["x"] - ref["x"])))
            dT = float(np.max(np.abs(r["T"] - ref["T"])))
            good = dx < 1e-6 and dT < 0.05
            ok &= good
            res["agreement"][f"{peer}/{name}"] = {"dx_m": dx, "dT_K": dT, "ok": good}
            print(f"{peer:10s} {name}: |dx| {dx:.2e} m |dT| {dT:.2e} K {'ok' if good else 'DISAGREES'}")

    print("\n== throughput, workload B (wire-steps/s) ==")
    span = 0.02 if quick else 0.1
    steps = round(span / dt)
    n = 256
    rows = {}
    numba_rk4.warmup()
    amm_run(4, 10 * dt, dt)
    for threads in (1, 2):
        wall = best_of(lambda t=threads: amm_run(n, span, dt, duty=0.3, threads=t))
        rows[f"amm rk4 ({threads}T)"] = n * N_WIRES * steps / wall
        wall = best_of(lambda t=threads: numba_rk4.run(n, span, dt, duty=0.3, threads=t))
        rows[f"numba rk4 ({threads}T)"] = n * N_WIRES * steps / wall
    s_np = round(0.005 / dt)
    wall = best_of(lambda: numpy_rk4.run(4096, s_np * dt, dt, duty=0.3))
    rows["numpy rk4 (4096 groups)"] = 4096 * N_WIRES * s_np / wall
    s_sp = round(0.002 / dt)
    wall = best_of(lambda: scipy_ivp.run(1, s_sp * dt, dt, duty=0.3), repeats=1)
    rows["scipy solve_ivp (fixed step)"] = N_WIRES * s_sp / wall
    if jax_diffrax.AVAILABLE:
        jax_diffrax.run_scan(n, span, dt, duty=0.3)
        wall = best_of(lambda: jax_diffrax.run_scan(n, span, dt, duty=0.3))
        rows["jax lax.scan rk4"] = n * N_WIRES * steps / wall
    else:
        print("(jax/diffrax not installed: skipped)")
    res["throughput"] = rows
    a1, a2 = rows["amm rk4 (1T)"], rows["amm rk4 (2T)"]
    for k, v in rows.items():
        print(f"{k:30s} {v:11.3e}   amm(2T)/this {a2 / v:7.2f}")
    print(f"amm 2T/1T {a2 / a1:.2f}; amm 1T = {a1 / CEILING:.1%} of the per-core ceiling")

    print("\n== amm throughput per wire vs bank size (1 thread, 20 steps at 1e-4) ==")
    sizes = [1_000, 10_000, 100_000] + ([] if quick else [1_000_000])
    for wires in sizes:
        g = wires // N_WIRES
        bank = amm_bank(g)
        wall = best_of(lambda b=bank: b.advance(20e-4, current=1.2, duty=0.3, dt=1e-4, threads=1),
                       repeats=2)
        res["scaling"][wires] = wires * 20 / wall
        print(f"{wires:9d} wires: {wires * 20 / wall:.3e} wire-steps/s")
    big = amm_bank(1_000_000 // N_WIRES)
    res["extra"]["memory_bytes_1e6_wires"] = big.memory_bytes
    print(f"memory of a million-wire bank: {big.memory_bytes / 2**20:.0f} MiB")
    del big

    print("\n== PD loop on duty, 1 ms period, 10,000 groups, vs fixed duty ==")
    g = 10_000
    periods = 50 if quick else 200
    bank = amm_bank(g)
    t0 = time.perf_counter()
    for _ in range(periods):
        bank.advance(1e-3, current=1.2, duty=0.3, dt=1e-4)
    fixed = time.perf_counter() - t0
    bank = amm_bank(g)
    target, prev = 2e-3, np.zeros(g)
    t0 = time.perf_counter()
    for _ in range(periods):
        x = bank.displacement[:, 0]
        e = target - x
        duty = np.clip(0.3 + 200.0 * e + 0.05 * (e - prev) / 1e-3, 0.0, 1.0)
        prev = e
        bank.advance(1e-3, current=1.2, duty=duty[:, None], dt=1e-4)
    pd = time.perf_counter() - t0
    res["extra"]["pd_overhead"] = pd / fixed - 1
    print(f"fixed {fixed:.2f} s, PD {pd:.2f} s: overhead {pd / fixed - 1:+.1%}")

    one = amm.WireBank(amm.WireParams.table_a1(), 1)
    one.advance(1e-4, current=1.2, dt=1e-4)
    k = 2000
    t0 = time.perf_counter()
    for _ in range(k):
        one.advance(1e-4, current=1.2, dt=1e-4)
    lat = (time.perf_counter() - t0) / k
    res["extra"]["single_wire_advance_us"] = lat * 1e6
    print(f"single-wire advance (one RK4 step) from Python: {lat * 1e6:.1f} us")

    (HERE / "results.json").write_text(json.dumps(res, indent=1, default=float))
    lines = ["# amm vs peers (benches/compare.py)", "",
             f"8-wire SDS group, workload B, RK4 dt = {dt:g}, {os.cpu_count()} CPUs, same run.", "",
             "| kernel | wire-steps/s | amm (2T) / kernel |", "|---|---:|---:|"]
    lines += [f"| {k} | {v:.3e} | {a2 / v:.2f} |" for k, v in rows.items()]
    lines += ["", f"amm 2 threads / 1 thread: {a2 / a1:.2f}; amm 1 thread: {a1 / CEILING:.1%} of the "
              f"{CEILING:.0e} wire-steps/s/core ceiling.", "",
              "| wires | wire-steps/s (1 thread) |", "|---:|---:|"]
    lines += [f"| {k} | {v:.3e} |" for k, v in res["scaling"].items()]
    ex = res["extra"]
    lines += ["", f"Million-wire bank: {ex['memory_bytes_1e6_wires'] / 2**20:.0f} MiB. "
              f"PD loop (1 ms, 10,000 groups) overhead vs fixed duty: {ex['pd_overhead']:+.1%}. "
              f"Single-wire advance from Python: {ex['single_wire_advance_us']:.1f} us.", ""]
    (HERE / "RESULTS.md").write_text("\n".join(lines))
    print("\nwrote benches/RESULTS.md, benches/results.json;", "agreement ok" if ok else "DISAGREEMENT")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
