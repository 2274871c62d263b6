"""amm against the numba block peer (and the scalar numba peer), same workload, same run.

The paper's SDS (8 wires against a 500 N/m bias spring, 1.2 A at a cycle-averaged duty of 0.3),
RK4 at dt = 1e-4 s. Every kernel runs in turn (interleaved, so that all see the same load of a
shared machine), repeated; medians with the spread (min-max) of the repeats, at 1 and 2
threads. The block peer is checked against amm first (heating pulse and cooling: at most
1e-11 K apart). ``--scaling`` adds 1e3 to 1e6 wires, ``--modes`` amm's rate per mode (bare
RK4, adaptive DP5, resolved PWM, the silicone sheath and its cost per shell). ``--against
PYTHON`` adds the same amm workload on the build of another interpreter (another worktree's
venv), run in a worker process of that interpreter and interleaved with the rest, so that two
builds of amm are compared in one run. ``--cpu`` times the head-to-head at 1 thread in CPU
time of the process (each build's and the peer's), the rate to set against the machine's
ceiling by operation count; wall times are recorded beside it. Prints wire-steps/s, the ratios
and the CPU; ``--json`` writes them.

    python -m benches.race [--systems 12000] [--steps 200] [--repeats 7] [--scalar] [--cpu]
                           [--against PYTHON ...] [--scaling] [--modes] [--json out.json]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import amm
import numpy as np
from amm.machine import cpu_model

# The race times the peer's fastest build (FMA); its agreement check with amm runs first.
os.environ.setdefault("AMM_PEER_BITWISE", "0")
from benches.peers import numba_blocks, numba_rk4

N_WIRES = 8
DT = 1e-4
AGREE_K = 1e-11


def amm_bank(n: int, **options: object) -> amm.WireBank:
    return amm.WireBank(amm.WireParams.table_a1(), n, channels_per_sds=N_WIRES,
                        load=amm.Load.bias_spring(500.0), **options)


def check_agreement(n: int = 64) -> float:
    """The block peer and amm through a heating pulse and cooling: max |dT| (K)."""
    bank = amm_bank(n)
    bank.advance(0.15, current=1.2, duty=1.0, dt=DT)
    bank.advance(0.15, current=0.0, dt=DT)
    peer = numba_blocks.run(n, 0.3, DT, cool_after=0.15)
    d_t = float(np.abs(bank.temperature - peer["T"]).max())
    if not d_t <= AGREE_K:
        raise SystemExit(f"the block peer is {d_t:.2e} K from amm (allowed {AGREE_K:g}): not timing it")
    return d_t


#: a worker in another interpreter: builds the race's bank on that interpreter's amm, then
#: answers each line "span threads" with the wall and the process's CPU time of `advance` (a line
#: "where" with the path of its amm)
WORKER = """
import sys, time
import amm
bank = amm.WireBank(amm.WireParams.table_a1(), int(sys.argv[1]), channels_per_sds=int(sys.argv[2]),
                    load=amm.Load.bias_spring(500.0))
for line in sys.stdin:
    if line.strip() == "where":
        print(amm.__file__, flush=True)
        continue
    span, threads = line.split()
    t0, c0 = time.perf_counter(), time.process_time()
    bank.advance(float(span), current=1.2, duty=0.3, dt=float(sys.argv[3]), threads=int(threads))
    print(time.perf_counter() - t0, time.process_time() - c0, flush=True)
"""


class OtherBuild:
    """The race's amm bank in a worker process of another interpreter."""

    def __init__(self, python: str, n: int) -> None:
        # its own amm: not this process's PYTHONPATH (a wrapper script may set its own)
        env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
        self.proc = subprocess.Popen([python, "-c", WORKER, str(n), str(N_WIRES), str(DT)], text=True,
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, cwd="/", env=env)
        self.where = self._ask("where")

    def _ask(self, line: str) -> str:
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()
        answer = self.proc.stdout.readline().strip()
        if not answer:
            raise SystemExit(f"the worker of {self.proc.args[0]} stopped")
        return answer

    def advance(self, span: float, threads: int) -> tuple[float, float]:
        """Wall and CPU time (s) of one call, measured in the worker."""
        wall, cpu = self._ask(f"{span!r} {threads}").split()
        return float(wall), float(cpu)

    def close(self) -> None:
        if self.proc.stdin is not None:
            self.proc.stdin.close()
        self.proc.wait(timeout=60)


def interleaved(jobs: dict[str, Callable[[], object]],
                repeats: int) -> tuple[dict[str, list[float]], dict[str, list[float]]]:
    """Wall and CPU times (of the process running it) of every job, run in turn `repeats` times
    (after one untimed warm run each)."""
    for fn in jobs.values():
        fn()
    walls: dict[str, list[float]] = {k: [] for k in jobs}
    cpus: dict[str, list[float]] = {k: [] for k in jobs}
    for _ in range(repeats):
        for k, fn in jobs.items():
            t0, c0 = time.perf_counter(), time.process_time()
            inner = fn()
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            # a job in a worker process reports its own times (no pipe round trip in them)
            if isinstance(inner, tuple):
                wall, cpu = inner
            walls[k].append(wall)
            cpus[k].append(cpu)
    return walls, cpus


def rates(walls: dict[str, list[float]], work: dict[str, float] | float) -> dict[str, dict[str, float]]:
    """Median and spread (min, max) of work / wall."""
    out = {}
    for k, w in walls.items():
        units = work[k] if isinstance(work, dict) else work
        r = units / np.asarray(w)
        out[k] = {"median": float(np.median(r)), "min": float(r.min()), "max": float(r.max())}
    return out


def paired_ratio(walls: dict[str, list[float]], slow: str, fast: str) -> dict[str, float]:
    """Rate of `fast` / rate of `slow`, per repeat (the two ran back to back, under about the same
    load): median and spread."""
    r = np.asarray(walls[slow]) / np.asarray(walls[fast])
    return {"median": float(np.median(r)), "min": float(r.min()), "max": float(r.max())}


def paired(walls: dict[str, list[float]], threads: tuple[int, ...] = (1, 2)) -> dict[int, dict[str, float]]:
    """amm / peer per repeat."""
    return {t: paired_ratio(walls, f"numba blocks ({t}T)", f"amm ({t}T)") for t in threads}


def head_to_head(n: int, steps: int, repeats: int, scalar: bool, against: list[str],
                 cpu: bool = False) -> dict:
    """The race at 1 and 2 threads in wall time, or (`cpu`) at 1 thread in CPU time."""
    span = steps * DT
    threads = (1,) if cpu else (1, 2)
    params = amm.WireParams.table_a1()
    bank = amm_bank(n)
    peer = numba_blocks.Bank(n, params.to_dict())
    others = [OtherBuild(python, n) for python in against]
    jobs: dict[str, Callable[[], object]] = {}
    for t in threads:
        jobs[f"amm ({t}T)"] = lambda t=t: bank.advance(span, current=1.2, duty=0.3, dt=DT, threads=t)
        jobs[f"numba blocks ({t}T)"] = lambda t=t: peer.advance(span, 1.2, 0.3, DT, threads=t)
        for i, other in enumerate(others):
            jobs[f"amm build {i + 1} ({t}T)"] = lambda t=t, o=other: o.advance(span, t)
        if scalar:
            jobs[f"numba scalar ({t}T)"] = lambda t=t: numba_rk4.run(n, span, DT, duty=0.3, threads=t)
    walls, cpus = interleaved(jobs, repeats)
    for other in others:
        other.close()
    times = cpus if cpu else walls
    r = rates(times, n * N_WIRES * steps)
    ratio = {t: r[f"amm ({t}T)"]["median"] / r[f"numba blocks ({t}T)"]["median"] for t in threads}
    out: dict = {"systems": n, "steps": steps, "repeats": repeats, "clock": "cpu" if cpu else "wall",
                 "wire_steps_per_s": r, "ratio": ratio, "paired_ratio": paired(times, threads)}
    if cpu:
        # the wall rates of the same calls: CPU near wall means no thread of the process spun
        out["wire_steps_per_wall_s"] = rates(walls, n * N_WIRES * steps)
    if others:
        out["builds"] = {"amm": amm.__file__, **{f"amm build {i + 1}": o.where for i, o in enumerate(others)}}
        out["ratio_to_builds"] = {
            f"amm build {i + 1}": {t: paired_ratio(times, f"amm build {i + 1} ({t}T)", f"amm ({t}T)")
                                   for t in threads} for i in range(len(others))}
    return out


def scaling(repeats: int) -> dict:
    """amm and the block peer from 1e3 to 1e6 wires, 1 and 2 threads (fewer steps per call
    for the big banks: about 2e7 wire-steps per call from 1e5 wires on)."""
    params = amm.WireParams.table_a1()
    out = {}
    for wires in (1_000, 10_000, 100_000, 1_000_000):
        n = wires // N_WIRES
        steps = 200 if wires <= 10_000 else max(20, 20_000_000 // wires)
        span = steps * DT
        bank = amm_bank(n)
        peer = numba_blocks.Bank(n, params.to_dict())
        jobs: dict[str, Callable[[], object]] = {}
        for t in (1, 2):
            jobs[f"amm ({t}T)"] = lambda t=t, b=bank, s=span: b.advance(s, current=1.2, duty=0.3, dt=DT,
                                                                          threads=t)
            jobs[f"numba blocks ({t}T)"] = lambda t=t, p=peer, s=span: p.advance(s, 1.2, 0.3, DT, threads=t)
        walls, _ = interleaved(jobs, repeats)
        r = rates(walls, wires * steps)
        out[wires] = {"steps": steps, "wire_steps_per_s": r, "paired_ratio": paired(walls),
                      "ratio": {t: r[f"amm ({t}T)"]["median"] / r[f"numba blocks ({t}T)"]["median"]
                                for t in (1, 2)}}
        print(f"  {wires:8d} wires, {steps} steps: " + ", ".join(
            f"{k} {v['median']:.3e}" for k, v in r.items()), flush=True)
    return out


def modes(n: int, repeats: int) -> dict:
    """amm's wire-steps/s (accepted steps x wires / wall) per mode, 1 and 2 threads, the paper's
    SDS held at duty 0.3 from a warm start (0.05 s of heating first, so that the wires are
    transforming); and the sheath's cost per shell."""
    span = 0.02

    def warm(bank: amm.WireBank) -> amm.WireBank:
        bank.advance(0.05, current=1.2, duty=0.3, dt=DT)
        return bank

    configs: dict[str, tuple[dict, dict]] = {
        "rk4, averaged PWM": ({}, {"method": "rk4", "dt": DT}),
        "adaptive DP5 (rtol = atol = 1e-6), averaged PWM": (
            {}, {"method": "adaptive", "rtol": 1e-6, "atol": 1e-6}),
        "rk4, resolved PWM (1 ms period)": (
            {}, {"method": "rk4", "dt": DT, "pwm": "resolved", "pwm_period": 1e-3}),
    }
    shells = (2, 4, 8, 16)
    for s in shells:
        sheath = amm.Sheath.ecoflex_00_30(shells=s)
        configs[f"rk4, averaged PWM, sheath {s} shells"] = ({"sheath": sheath}, {"method": "rk4", "dt": DT})
    configs["rk4, averaged PWM, sheath (default shells)"] = (
        {"sheath": amm.Sheath.ecoflex_00_30()}, {"method": "rk4", "dt": DT})
    banks = {k: warm(amm_bank(n, **bo)) for k, (bo, _) in configs.items()}
    jobs: dict[str, Callable[[], object]] = {}
    work: dict[str, float] = {}
    for t in (1, 2):
        for k, (_, adv) in configs.items():
            jobs[f"{k} ({t}T)"] = lambda b=banks[k], a=adv, t=t: b.advance(span, current=1.2, duty=0.3,
                                                                           threads=t, **a)
    walls, _ = interleaved(jobs, repeats)
    for t in (1, 2):
        for k in configs:
            # accepted steps of the last call (the adaptive solver's vary per system)
            work[f"{k} ({t}T)"] = float(np.sum(banks[k].steps)) * N_WIRES
    r = rates(walls, work)
    ws = {k: n * N_WIRES * span / float(np.median(w)) for k, w in walls.items()}
    out: dict = {"systems": n, "span_s": span, "wire_steps_per_s": r, "wire_seconds_per_s": ws}
    # cost per shell: least squares of ns per wire-step against the shell count (1 thread)
    ns = [1e9 / r[f"rk4, averaged PWM, sheath {s} shells (1T)"]["median"] for s in shells]
    slope, intercept = np.polyfit(shells, ns, 1)
    bare = 1e9 / r["rk4, averaged PWM (1T)"]["median"]
    out["sheath_ns_per_wire_step_per_shell"] = float(slope)
    out["sheath_ns_per_wire_step_at_0_shells"] = float(intercept)
    out["bare_ns_per_wire_step"] = float(bare)
    default = banks["rk4, averaged PWM, sheath (default shells)"]
    out["default_shells"] = int(default.sheath_temperature.shape[2])
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--systems", type=int, default=12_000)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--scalar", action="store_true", help="also time the scalar numba peer")
    ap.add_argument("--against", nargs="+", default=[], metavar="PYTHON",
                    help="also time the amm build of these interpreters (in the head-to-head)")
    ap.add_argument("--cpu", action="store_true",
                    help="the head-to-head at 1 thread in CPU time of the process (wall beside it)")
    ap.add_argument("--scaling", action="store_true", help="1e3 to 1e6 wires")
    ap.add_argument("--modes", action="store_true", help="amm per mode and the sheath's cost per shell")
    ap.add_argument("--skip-race", action="store_true", help="only --scaling / --modes")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    numba_blocks.warmup()
    if args.scalar:
        numba_rk4.warmup()
    load0 = os.getloadavg()
    out: dict = {"cpu": cpu_model(), "cpus": os.cpu_count(), "date": datetime.date.today().isoformat(),
                 "simd_level": os.environ.get("AMM_SIMD", "detected"), "numba_fastmath": sorted(
                     numba_blocks._JIT["fastmath"]), "block": numba_blocks.BLOCK,
                 "agreement_K": check_agreement(), "load_average_start": load0}
    print(f"{out['cpu']}, {out['cpus']} CPUs, load {load0[0]:.1f}; peer agrees with amm to "
          f"{out['agreement_K']:.1e} K", flush=True)
    if not args.skip_race:
        h = out["race"] = head_to_head(args.systems, args.steps, args.repeats, args.scalar, args.against,
                                       args.cpu)
        unit = "CPU-s" if args.cpu else "s"
        print(f"{h['systems']} systems x {N_WIRES} wires, {h['steps']} RK4 steps, {h['repeats']} interleaved "
              f"repeats: median (min-max) wire-steps/{unit}")
        for k, v in h["wire_steps_per_s"].items():
            wall = h["wire_steps_per_wall_s"][k]["median"] if args.cpu else None
            print(f"  {k:22s} {v['median']:10.3e} ({v['min']:.2e}-{v['max']:.2e})"
                  + (f"  wall {wall:.3e}" if wall is not None else ""))
        for t in h["ratio"]:
            p = h["paired_ratio"][t]
            print(f"  amm / numba blocks at {t} thread(s): {h['ratio'][t]:.2f} (per repeat: median "
                  f"{p['median']:.2f}, {p['min']:.2f}-{p['max']:.2f})", flush=True)
        for name, where in h.get("builds", {}).items():
            print(f"  {name}: {where}")
        for name, by_t in h.get("ratio_to_builds", {}).items():
            for t, p in by_t.items():
                print(f"  amm / {name} at {t} thread(s), per repeat: median {p['median']:.2f} "
                      f"({p['min']:.2f}-{p['max']:.2f})")
    if args.scaling:
        print("scaling (median of 3 interleaved repeats):", flush=True)
        out["scaling"] = scaling(3)
    if args.modes:
        m = out["modes"] = modes(1_000, max(3, args.repeats // 2))
        print(f"amm per mode, {m['systems']} systems, {m['span_s']} s per call: wire-steps/s, median "
              "(min-max)")
        for k, v in m["wire_steps_per_s"].items():
            print(f"  {k:58s} {v['median']:10.3e} ({v['min']:.2e}-{v['max']:.2e})  "
                  f"{m['wire_seconds_per_s'][k]:.3e} wire-s/s")
        print(f"  sheath: {m['sheath_ns_per_wire_step_per_shell']:.1f} ns per wire-step per shell "
              f"(bare wire {m['bare_ns_per_wire_step']:.1f} ns per wire-step)")
    out["load_average_end"] = os.getloadavg()
    if args.json:
        args.json.write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
