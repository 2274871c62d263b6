"""Side-by-side benchmark of amm against its peers, same workload, same run.

The reference peer is `peers/numba_blocks.py` (numba across systems in flat blocks, the same
state, physics and step logic as amm, within 1e-11 K of it); `peers/numba_rk4.py` is labelled
"scalar" (its loops run over the 8 wires of one group and do not vectorise).

Workload: the paper's 8-wire SDS group against its 500 N/m bias spring at 1.2 A (A: heating
pulse 0.15 s then cooling; B: PWM-held, cycle-averaged duty 0.3). Agreement of every peer with
amm is checked before anything is timed. At equal accuracy (0.05 K and 1 um at 8 sample times of
workload A's pulse with the cooling extended to 3 s, against amm RK4 at dt = 9.2e-6 s):
the numba block peer at its largest passing fixed step against amm's adaptive solver at its
loosest passing tolerance, in simulated wire-seconds per wall-second. Writes benches/RESULTS_peers.md and
benches/results.json (benches/RESULTS.md is the curated summary of this and `benches.race`).

    python -m benches.compare [--quick] [--only-accuracy [--json out.json]]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path
from typing import Any

import amm
import numpy as np

from benches.peers import jax_diffrax, numba_blocks, numba_rk4, numpy_rk4, scipy_ivp
from benches.peers._common import WORKLOADS
from benches.race import cpu_model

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


#: Equal-accuracy comparison (issue 6): workload A's 1.2 A pulse of 0.15 s, cooling to 3 s; the
#: errors are taken at these sample times (s; multiples of every dt of the halving search).
ACC_HEAT, ACC_SAMPLES = 0.15, (0.075, 0.15, 0.3, 0.6, 1.2, 1.8, 2.4, 3.0)
ACC_DT, ACC_X = 0.05, 1e-6  # K, m
ACC_REF_DT = ACC_HEAT / 2**14


def amm_samples(n_groups, threads=None, **solver):
    """amm through the pulse and cooling, one `advance` call per sample interval; the state
    (T per wire, x per group) at every sample time."""
    bank, t, out = amm_bank(n_groups), 0.0, []
    for s in ACC_SAMPLES:
        if t < ACC_HEAT:
            seg = min(s, ACC_HEAT) - t
            bank.advance(seg, current=1.2, threads=threads, **solver)
            t += seg
        if s > t:
            bank.advance(s - t, current=0.0, threads=threads, **solver)
            t = s
        out.append((bank.temperature.copy(), bank.displacement[:, 0].copy()))
    return out


def numba_samples(n_groups, dt, threads=None):
    """The numba block peer at fixed `dt`, one `advance` call per sample interval (every sample
    time is a multiple of every dt searched, so the steps are those of one run); the state at
    every sample time."""
    bank, t, out = numba_blocks.Bank(n_groups, amm.WireParams.table_a1().to_dict()), 0.0, []
    for s in ACC_SAMPLES:
        if t < ACC_HEAT:
            seg = min(s, ACC_HEAT) - t
            bank.advance(seg, 1.2, 1.0, dt, threads)
            t += seg
        if s > t:
            bank.advance(s - t, 0.0, 0.0, dt, threads)
            t = s
        out.append((bank.temperature.copy(), bank.displacement.copy()))
    return out


def sample_errors(a, b) -> tuple[float, float]:
    """Max |dT| (K) and max |dx| (m) over all sample times, wires and groups."""
    return (max(float(np.abs(u[0] - v[0]).max()) for u, v in zip(a, b, strict=True)),
            max(float(np.abs(u[1] - v[1]).max()) for u, v in zip(a, b, strict=True)))


def equal_accuracy(quick: bool) -> dict:
    """Simulated wire-seconds per wall-second at equal accuracy: numba at its largest fixed step
    (halving search) and amm's adaptive solver at its loosest rtol = atol (halving search), each
    within ACC_DT and ACC_X of a tight reference at every sample time."""
    g_chk = 2
    ref = amm_samples(g_chk, method="rk4", dt=ACC_REF_DT)
    out: dict = {"criterion": f"max |dT| <= {ACC_DT} K and max |dx| <= {ACC_X * 1e6:g} um at t = "
                 f"{', '.join(f'{s:g}' for s in ACC_SAMPLES)} s (1.2 A for {ACC_HEAT} s, then cooling)",
                 "reference": f"amm rk4 dt = {ACC_REF_DT:.3e} s",
                 "reference_checks": {
                     "amm adaptive rtol=atol=1e-10": sample_errors(
                         ref, amm_samples(g_chk, method="adaptive", rtol=1e-10, atol=1e-10)),
                     f"numba rk4 dt = {ACC_REF_DT:.3e}": sample_errors(
                         ref, numba_samples(g_chk, ACC_REF_DT))},
                 "numba_search": [], "adaptive_search": []}
    # The two solvers' converged answers must agree far inside the criterion, or the searches
    # measure the gap between them rather than each one's error (the adaptive solver once
    # passed a band entry and ended 0.99 um from RK4 at every tolerance).
    gap = out["reference_checks"]["amm adaptive rtol=atol=1e-10"]
    out["references_agree"] = gap[0] <= 0.01 * ACC_DT and gap[1] <= 0.01 * ACC_X
    if not out["references_agree"]:
        print(f"equal accuracy: amm adaptive at 1e-10 is {gap[0]:.2e} K, {gap[1]:.2e} m from the "
              f"reference, beyond 1 % of the criterion: no comparison")
        return out

    def ok(e):
        return e[0] <= ACC_DT and e[1] <= ACC_X

    for k in range(2, 13):  # dt = 0.0375 s ... 3.7e-5 s
        dt = ACC_HEAT / 2**k
        e = sample_errors(ref, numba_samples(g_chk, dt))
        out["numba_search"].append({"dt": dt, "dT_K": e[0], "dx_m": e[1], "ok": ok(e)})
    for k in range(0, 15):  # rtol = 1e-3 ... 6e-8
        tol = 1e-3 / 2**k
        e = sample_errors(ref, amm_samples(g_chk, method="adaptive", rtol=tol, atol=tol))
        out["adaptive_search"].append({"rtol": tol, "dT_K": e[0], "dx_m": e[1], "ok": ok(e)})

    def pick(rows, key):
        """The largest passing value, and the largest from which every smaller one passes."""
        passing = [r[key] for r in rows if r["ok"]]
        robust = None
        for r in reversed(rows):  # from the finest
            if not r["ok"]:
                break
            robust = r[key]
        return (max(passing) if passing else None), robust

    dt_max, dt_rob = pick(out["numba_search"], "dt")
    tol_max, tol_rob = pick(out["adaptive_search"], "rtol")
    out.update(numba_dt=dt_max, numba_dt_robust=dt_rob, adaptive_rtol=tol_max, adaptive_rtol_robust=tol_rob)
    if dt_max is None or tol_max is None:
        print("equal accuracy: no passing setting found", out)
        return out

    n = 64 if quick else 256
    wire_s = n * N_WIRES * ACC_SAMPLES[-1]
    configs = {f"amm adaptive rtol=atol={tol:.3g}": ("amm", tol) for tol in dict.fromkeys((tol_max, tol_rob))}
    configs |= {f"numba blocks rk4 dt={dt:.3g}": ("numba", dt) for dt in dict.fromkeys((dt_max, dt_rob))}

    def job(kind, v, threads):
        if kind == "amm":
            return lambda: amm_samples(n, threads=threads, method="adaptive", rtol=v, atol=v)
        return lambda: numba_samples(n, v, threads=threads)

    amm_samples(4, method="adaptive", rtol=tol_max, atol=tol_max)
    numba_samples(4, dt_max)
    walls: dict = {f"{label} ({t}T)": [] for t in (1, 2) for label in configs}
    for _ in range(5):  # interleaved: on a shared machine every configuration sees the same load
        for threads in (1, 2):
            for label, (kind, v) in configs.items():
                t0 = time.perf_counter()
                job(kind, v, threads)()
                walls[f"{label} ({threads}T)"].append(time.perf_counter() - t0)
    rates = {k: wire_s / float(np.median(w)) for k, w in walls.items()}
    out["wire_seconds_per_s"] = rates
    out["n_wires"] = n * N_WIRES
    out["simulated_s"] = ACC_SAMPLES[-1]
    for threads in (1, 2):
        out[f"ratio_{threads}T"] = (rates[f"amm adaptive rtol=atol={tol_max:.3g} ({threads}T)"]
                                    / rates[f"numba blocks rk4 dt={dt_max:.3g} ({threads}T)"])
        out[f"ratio_robust_{threads}T"] = (rates[f"amm adaptive rtol=atol={tol_rob:.3g} ({threads}T)"]
                                           / rates[f"numba blocks rk4 dt={dt_rob:.3g} ({threads}T)"])
    print(f"criterion: {out['criterion']}; reference {out['reference']}; checks {out['reference_checks']}")
    for r in out["numba_search"]:
        print(f"  numba dt {r['dt']:.3e}: |dT| {r['dT_K']:.2e} K |dx| {r['dx_m']:.2e} m "
              f"{'ok' if r['ok'] else '-'}")
    for r in out["adaptive_search"]:
        print(f"  adaptive rtol {r['rtol']:.3e}: |dT| {r['dT_K']:.2e} K |dx| {r['dx_m']:.2e} m "
              f"{'ok' if r['ok'] else '-'}")
    print(f"largest passing numba dt {dt_max:.3e} (every finer one passes from {dt_rob:.3e}); loosest "
          f"passing adaptive rtol {tol_max:.3e} (every tighter one passes from {tol_rob:.3e})")
    for k, v in rates.items():
        print(f"{k:45s} {v:11.3e} wire-s/s")
    print(f"amm adaptive / numba at equal accuracy: 1T {out['ratio_1T']:.2f}, 2T {out['ratio_2T']:.2f} "
          f"(target 5); robust settings: 1T {out['ratio_robust_1T']:.2f}, 2T {out['ratio_robust_2T']:.2f}")
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--dt", type=float, default=1e-5)
    ap.add_argument("--only-accuracy", action="store_true",
                    help="run only the equal-accuracy comparison (writes only --json)")
    ap.add_argument("--json", type=Path, help="with --only-accuracy: write its results here")
    args = ap.parse_args()
    if args.only_accuracy:
        numba_blocks.warmup()
        acc = equal_accuracy(args.quick)
        acc.update(cpu=cpu_model(), load_average_end=os.getloadavg())
        if args.json:
            args.json.write_text(json.dumps(acc, indent=1, default=float))
        return 0
    dt, quick = args.dt, args.quick
    load0 = os.getloadavg()[0]
    res: dict = {"dt": dt, "cpus": os.cpu_count(), "ceiling_per_core": CEILING,
                 "agreement": {}, "throughput": {}, "scaling": {}, "extra": {}}
    ok = True

    print("== agreement with amm (final state, 2 groups) ==")
    for name, w in WORKLOADS.items():
        kw = {"current": w["current"], "duty": w["duty"], "cool_after": w["cool_after"]}
        ref = amm_run(2, w["duration"], dt, **kw)
        blocks = numba_blocks.run(2, w["duration"], dt, **kw)
        d_t = float(np.abs(blocks["T"] - ref["T"]).max())
        same = d_t <= 1e-11
        ok &= same
        res["agreement"][f"numba_blocks/{name}"] = {"dT_K": d_t, "ok": same}
        print(f"numba_blocks {name}: |dT| {d_t:.1e} K {'ok' if same else 'DIFFERS'}")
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
    numba_blocks.warmup()
    amm_run(4, 10 * dt, dt)
    timed = {
        "amm rk4": lambda t: amm_run(n, span, dt, duty=0.3, threads=t),
        "numba blocks rk4 (reference)": lambda t: numba_blocks.run(n, span, dt, duty=0.3, threads=t),
        "numba rk4 (scalar)": lambda t: numba_rk4.run(n, span, dt, duty=0.3, threads=t),
    }
    walls: dict[str, list[float]] = {f"{k} ({t}T)": [] for t in (1, 2) for k in timed}
    for _ in range(5):  # interleaved: on a shared machine every kernel sees the same load
        for threads in (1, 2):
            for label, fn in timed.items():
                t0 = time.perf_counter()
                fn(threads)
                walls[f"{label} ({threads}T)"].append(time.perf_counter() - t0)
    for k, w in walls.items():
        rows[k] = n * N_WIRES * steps / float(np.median(w))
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
    ref1, ref2 = rows["numba blocks rk4 (reference) (1T)"], rows["numba blocks rk4 (reference) (2T)"]
    res["ratio_to_reference"] = {"1T": a1 / ref1, "2T": a2 / ref2}
    print(f"amm 2T/1T {a2 / a1:.2f}; amm 1T = {a1 / CEILING:.1%} of the per-core ceiling; amm / reference "
          f"peer: 1T {a1 / ref1:.2f}, 2T {a2 / ref2:.2f}")

    print("\n== equal accuracy: simulated wire-seconds per wall-second, workload A to 3 s ==")
    res["equal_accuracy"] = acc = equal_accuracy(quick)

    # Per wire and step, 200 steps per call (the kernel's throughput); 20 steps per call adds the
    # fixed cost of a call on a 1-thread pool (about 0.4 ms: the hand-off to the pool's thread),
    # which a small bank cannot amortise.
    print("\n== amm throughput per wire vs bank size (1 thread, 200 and 20 steps at 1e-4 per call) ==")
    sizes = [1_000, 10_000, 100_000] + ([] if quick else [1_000_000])
    res["scaling_20_steps"] = {}
    for wires in sizes:
        g = wires // N_WIRES
        bank = amm_bank(g)
        per_call = {}
        for steps in (200, 20):
            def call(b: Any = bank, n: int = steps) -> None:
                b.advance(n * 1e-4, current=1.2, duty=0.3, dt=1e-4, threads=1)

            wall = best_of(call, repeats=3)
            per_call[steps] = wires * steps / wall
        res["scaling"][wires] = per_call[200]
        res["scaling_20_steps"][wires] = per_call[20]
        print(f"{wires:9d} wires: {per_call[200]:.3e} wire-steps/s ({per_call[20]:.3e} at 20 steps per call)")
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

    res["load_average"] = [load0, os.getloadavg()[0]]
    (HERE / "results.json").write_text(json.dumps(res, indent=1, default=float))
    lines = ["# amm vs peers (benches/compare.py)", "",
             f"8-wire SDS group, workload B, RK4 dt = {dt:g}, {os.cpu_count()} CPUs, same run; load "
             f"average {load0:.1f} at the start, {os.getloadavg()[0]:.1f} at the end.", "",
             "| kernel | wire-steps/s | amm (2T) / kernel |", "|---|---:|---:|"]
    lines += [f"| {k} | {v:.3e} | {a2 / v:.2f} |" for k, v in rows.items()]
    lines += ["", f"amm 2 threads / 1 thread: {a2 / a1:.2f}; amm 1 thread: {a1 / CEILING:.1%} of the "
              f"{CEILING:.0e} wire-steps/s/core ceiling. amm / the reference peer (numba blocks, "
              f"within 1e-11 K of amm), interleaved medians of 5: 1 thread {a1 / ref1:.2f}, 2 threads "
              f"{a2 / ref2:.2f}.", ""]
    if "ratio_1T" in acc:
        lines += [
            "## Equal accuracy: adaptive vs numba's largest fixed step", "",
            f"Workload A to 3 s (8-wire group, 1.2 A for {ACC_HEAT} s, then cooling). Criterion: "
            f"{acc['criterion']}, every wire, against {acc['reference']} (amm adaptive at "
            "rtol = atol = 1e-10 and numba at the same dt agree with it to "
            f"{max(e[0] for e in acc['reference_checks'].values()):.1e} K). Halving searches on 2 groups: "
            f"numba dt = 0.15 s / 2^k, amm `method=\"adaptive\"` rtol = atol = 1e-3 / 2^k (one `advance` "
            "call per sample interval, as timed).", "",
            "| numba dt (s) | max dT (K) | max dx (um) | ok |", "|---:|---:|---:|---|"]
        lines += [f"| {r['dt']:.3e} | {r['dT_K']:.2e} | {r['dx_m'] * 1e6:.3f} | "
                  f"{'yes' if r['ok'] else 'no'} |"
                  for r in acc["numba_search"]]
        lines += ["", "| amm adaptive rtol = atol | max dT (K) | max dx (um) | ok |", "|---:|---:|---:|---|"]
        lines += [f"| {r['rtol']:.3e} | {r['dT_K']:.2e} | {r['dx_m'] * 1e6:.3f} | "
                  f"{'yes' if r['ok'] else 'no'} |"
                  for r in acc["adaptive_search"]]
        lines += ["", f"Largest passing numba dt: {acc['numba_dt']:.3e} s (the errors are not monotone in "
                  f"dt: every finer step passes only from {acc['numba_dt_robust']:.3e} s). Loosest passing "
                  "adaptive "
                  f"tolerance: {acc['adaptive_rtol']:.3e} (every tighter one passes from "
                  f"{acc['adaptive_rtol_robust']:.3e}). Timed on {acc['n_wires']} wires x "
                  f"{acc['simulated_s']:g} s, median of 5 interleaved runs:", "",
                  "| solver | simulated wire-s per wall-s |", "|---|---:|"]
        lines += [f"| {k} | {v:.3e} |" for k, v in acc["wire_seconds_per_s"].items()]
        lines += ["", f"**amm adaptive / numba at equal accuracy (largest passing settings): "
                  f"{acc['ratio_1T']:.1f}x on 1 thread vs 1, {acc['ratio_2T']:.1f}x on 2 threads vs numba's "
                  f"2-thread `prange` kernel** (target 5x). With the settings from which every finer one "
                  f"passes: {acc['ratio_robust_1T']:.1f}x and {acc['ratio_robust_2T']:.1f}x.", ""]
    lines += ["| wires | wire-steps/s (1 thread, 200 steps per call) | 20 steps per call |",
              "|---:|---:|---:|"]
    lines += [f"| {k} | {v:.3e} | {res['scaling_20_steps'][k]:.3e} |" for k, v in res["scaling"].items()]
    ex = res["extra"]
    lines += ["", f"Million-wire bank: {ex['memory_bytes_1e6_wires'] / 2**20:.0f} MiB. "
              f"PD loop (1 ms, 10,000 groups) overhead vs fixed duty: {ex['pd_overhead']:+.1%}. "
              f"Single-wire advance from Python: {ex['single_wire_advance_us']:.1f} us.", ""]
    (HERE / "RESULTS_peers.md").write_text("\n".join(lines))
    print("\nwrote benches/RESULTS_peers.md, benches/results.json;", "agreement ok" if ok else "DISAGREEMENT")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
