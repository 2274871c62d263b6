"""Cross-check the peers against the scalar reference and each other, then time them.

Run from the repository root:  ``python -m benches.peers.compare [--quick]``.
"""

from __future__ import annotations

import argparse
import itertools
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from . import jax_diffrax, numba_rk4, numpy_rk4, scipy_ivp
from ._common import N_WIRES, WORKLOADS

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests"))
from independent_model import simulate_group, stroke_times

TOL_X = 1e-6  # m
TOL_T = 1e-3  # K


def _reference(w: dict, overrides: dict | None = None) -> dict[str, np.ndarray]:
    ov = dict(overrides or {})
    kw = {
        "k": ov.pop("k", 500.0),
        "preload": ov.pop("F0", 0.0),
        "h": ov.pop("h0", 100.0),
        "current": ov.pop("current", w["current"]),
        "duty": ov.pop("duty", w["duty"]),
    }
    r = simulate_group(
        n_wires=N_WIRES,
        duration=w["duration"],
        cool_after=w["cool_after"],
        sample_dt=w["duration"] / 10,
        overrides=ov or None,
        **kw,
    )
    return {"T": r["T"][-1], "xi": r["xi"][-1], "x": r["x"][-1]}


def _drive(w: dict) -> dict:
    return {"current": w["current"], "duty": w["duty"], "cool_after": w["cool_after"]}


def _diff(a: dict, b: dict) -> tuple[float, float, float]:
    return tuple(float(np.max(np.abs(np.asarray(a[k]) - np.asarray(b[k])))) for k in ("x", "T", "xi"))


def _best_of(fn: Callable[[], object], repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _checks(dt: float, quick: bool, refs: dict[str, dict]) -> bool:
    ok = True
    print("== reference (tests/independent_model.py, DOP853 rtol 1e-12) ==")
    stroke = simulate_group(duration=0.15, sample_dt=1e-4)
    t1, t99 = stroke_times(stroke)
    print(
        f"8 wires, 1.2 A: contraction {stroke['x'][-1] * 1e3:.6f} mm, "
        f"t(1 %) {t1 * 1e3:.2f} ms, t(99 %) {t99 * 1e3:.2f} ms, "
        f"energy residual {np.abs(stroke['energy_residual']).max():.1e} J"
    )
    for name, r in refs.items():
        print(f"workload {name}: x {r['x'] * 1e3:.6f} mm, T {r['T'][0]:.6f} C, xi {r['xi'][0]:.3e}")

    print(f"\n== agreement at dt = {dt:g} (max |peer - reference| over groups and wires) ==")
    peers: dict[str, Callable[..., dict]] = {
        "numpy_rk4": lambda n, w: numpy_rk4.run(n, w["duration"], dt, **_drive(w)),
        "numba_rk4": lambda n, w: numba_rk4.run(n, w["duration"], dt, **_drive(w)),
        "scipy_ivp.run_adaptive(1e-10)": lambda n, w: scipy_ivp.run_adaptive(
            n, w["duration"], 1e-10, 1e-10, **_drive(w)
        ),
    }
    if not quick:
        peers["scipy_ivp.run (fixed)"] = lambda n, w: scipy_ivp.run(
            1, w["duration"], dt, w["current"], w["duty"], w["cool_after"]
        )
    if jax_diffrax.AVAILABLE:
        peers["jax_diffrax.run (RK4)"] = lambda n, w: jax_diffrax.run(
            n, w["duration"], dt, w["current"], w["duty"], w["cool_after"]
        )
        peers["jax_diffrax.run_scan"] = lambda n, w: jax_diffrax.run_scan(
            n, w["duration"], dt, w["current"], w["duty"], w["cool_after"]
        )
        peers["jax_diffrax.run_adaptive(1e-10)"] = lambda n, w: jax_diffrax.run_adaptive(
            n, w["duration"], 1e-10, 1e-12, **_drive(w)
        )
    else:
        print("(jax/diffrax not installed: skipped)")
    results: dict[str, dict[str, dict]] = {name: {} for name in WORKLOADS}
    print(f"{'peer':34s} {'wl':2s} {'|dx| m':>9s} {'|dT| K':>9s} {'|dxi|':>9s}")
    for peer, fn in peers.items():
        for name, w in WORKLOADS.items():
            r = fn(2, w)
            results[name][peer] = r
            dx, dT, dxi = _diff(r, refs[name])
            flag = "" if dx < TOL_X and dT < TOL_T else "  FAIL"
            ok &= not flag
            print(f"{peer:34s} {name:2s} {dx:9.2e} {dT:9.2e} {dxi:9.2e}{flag}")
    worst = {name: (0.0, 0.0, "") for name in WORKLOADS}
    for name in WORKLOADS:
        for a, b in itertools.combinations(results[name], 2):
            dx, dT, _ = _diff(results[name][a], results[name][b])
            if dx > worst[name][0] or dT > worst[name][1]:
                worst[name] = (max(dx, worst[name][0]), max(dT, worst[name][1]), f"{a} vs {b}")
        dx, dT, pair = worst[name]
        print(f"pairwise worst, workload {name}: |dx| {dx:.2e} m, |dT| {dT:.2e} K ({pair})")

    print("\n== per-group parameter arrays (3 groups, numba and numpy vs reference) ==")
    w = {"duration": 0.2, "current": 1.2, "duty": 1.0, "cool_after": 0.12}
    groups = [{"h0": 100.0, "k": 500.0}, {"h0": 150.0, "k": 300.0, "A_s": 70.0}, {"h0": 80.0, "F0": 1.0}]
    over = {key: np.array([g.get(key, np.nan) for g in groups]) for key in {k for g in groups for k in g}}
    defaults = {"h0": 100.0, "k": 500.0, "A_s": 71.5, "F0": 0.0}
    over = {k: np.where(np.isnan(v), defaults[k], v) for k, v in over.items()}
    nb = numba_rk4.run(3, w["duration"], dt, cool_after=w["cool_after"], overrides=over)
    npy = numpy_rk4.run(3, w["duration"], dt, cool_after=w["cool_after"], overrides=over)
    for g, grp in enumerate(groups):
        ref = _reference(w, grp)
        dnb = _diff({k: v[g] for k, v in nb.items()}, ref)
        dnp = _diff({k: v[g] for k, v in npy.items()}, ref)
        flag = "" if max(dnb[0], dnp[0]) < TOL_X and max(dnb[1], dnp[1]) < TOL_T else "  FAIL"
        ok &= not flag
        print(
            f"group {g} {grp}: x {ref['x'] * 1e3:.4f} mm; numba |dx| {dnb[0]:.1e} |dT| {dnb[1]:.1e}; "
            f"numpy |dx| {dnp[0]:.1e} |dT| {dnp[1]:.1e}{flag}"
        )

    return ok


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="smaller timing runs, skip slow checks")
    ap.add_argument("--timing-only", action="store_true", help="skip the agreement checks")
    ap.add_argument("--dt", type=float, default=1e-5)
    args = ap.parse_args()
    dt = args.dt
    ok = True

    refs = {name: _reference(w) for name, w in WORKLOADS.items()}
    if not args.timing_only:
        ok &= _checks(dt, args.quick, refs)

    print(f"\n== throughput, wire-steps/s at dt = {dt:g} (best of 3; {os.cpu_count()} CPUs) ==")
    B = WORKLOADS["B"]
    n_big = 64 if args.quick else 256
    span = 0.02 if args.quick else 0.1  # simulated seconds of workload B (cost per step is state-independent)
    n_steps = round(span / dt)
    rows = []

    def timed(label, n_groups, steps_, fn):
        wall = _best_of(fn, 3)
        rows.append((label, n_groups, steps_, wall, n_groups * N_WIRES * steps_ / wall))

    numba_rk4.warmup()
    for threads in (1, 2):
        timed(
            f"numba_rk4 ({threads} thread{'s' * (threads > 1)})",
            n_big,
            n_steps,
            lambda threads=threads: numba_rk4.run(n_big, span, dt, duty=B["duty"], threads=threads),
        )
    for n in (n_big, 4096):
        s = max(round(0.002 / dt), 1) if n > n_big else round(0.01 / dt)
        timed("numpy_rk4", n, s, lambda n=n, s=s: numpy_rk4.run(n, s * dt, dt, duty=B["duty"]))
    if jax_diffrax.AVAILABLE:
        for label, fn in (("jax lax.scan RK4", jax_diffrax.run_scan), ("jax diffrax RK4", jax_diffrax.run)):
            fn(n_big, span, dt, duty=B["duty"])  # compile
            timed(label, n_big, n_steps, lambda fn=fn: fn(n_big, span, dt, duty=B["duty"]))
    s = round(0.005 / dt)
    timed("scipy_ivp (fixed step)", 1, s, lambda: scipy_ivp.run(1, s * dt, dt, duty=B["duty"]))
    print(f"{'peer':26s} {'groups':>6s} {'steps':>7s} {'wall s':>8s} {'wire-steps/s':>13s}")
    for label, n, st, wall, rate in rows:
        print(f"{label:26s} {n:6d} {st:7d} {wall:8.3f} {rate:13.3e}")

    print("\n== adaptive, whole workloads (wall per group; steps per group) ==")
    for name, w in WORKLOADS.items():
        for rtol in (1e-6, 1e-8):
            n = 4
            t0 = time.perf_counter()
            r = scipy_ivp.run_adaptive(n, w["duration"], rtol, rtol, **_drive(w))
            wall = (time.perf_counter() - t0) / n
            dx, dT, _ = _diff(r, refs[name])
            line = f"wl {name} rtol {rtol:g}: scipy RK45 {wall * 1e3:7.1f} ms/group"
            line += f" (|dx| {dx:.1e}, |dT| {dT:.1e})"
            if jax_diffrax.AVAILABLE:
                args_ = (n_big, w["duration"], rtol, rtol * 1e-2)
                jax_diffrax.run_adaptive(*args_, **_drive(w))  # compile
                t0 = time.perf_counter()
                r = jax_diffrax.run_adaptive(*args_, **_drive(w))
                wall = (time.perf_counter() - t0) / n_big
                dx, dT, _ = _diff(r, refs[name])
                line += (
                    f"; diffrax Dopri5 {wall * 1e3:6.2f} ms/group, {int(r['steps'][0])} steps"
                    f" (|dx| {dx:.1e}, |dT| {dT:.1e})"
                )
            print(line)

    print("\nall checks passed" if ok else "\nSOME CHECKS FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
