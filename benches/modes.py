"""amm's rate per mode: wire-steps/s of every way a bank can advance, same run, interleaved.

The paper's SDS (8 wires against a 500 N/m bias spring; the joint: the ankle's two chains of 8)
held at 1.2 A and a cycle-averaged duty of 0.3 after 0.05 s of heating at that drive, so that
the wires are transforming. Every mode runs in turn, repeatedly, at 1 and 2 threads (all under
the same load of a shared machine); the tables give medians with the spread (min-max).
Wire-steps/s counts the accepted steps of the call times the wires (the adaptive solver's own
steps; resolved PWM's steps end at the switch edges too); wire-s/s is simulated wire-seconds
per wall-second, the figure to compare across modes. The sheath's cost per shell is the least
squares slope of ns per wire-step against the shell count, in wall time and in CPU time (the
process's, over every thread: on a shared machine the steadier figure). The script measures whatever path
each mode takes in the build it runs on (lane kernel or one system at a time).

    python -m benches.modes [--systems 512] [--span 0.02] [--repeats 5] [--quick]
                            [--json benches/modes.json] [--md benches/RESULTS_modes.md]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import time
from collections.abc import Callable
from pathlib import Path

import amm
import numpy as np
from amm.machine import cpu_model
from amm.progress import Progress

N_WIRES = 8
DT = 1e-4
SHELLS = (2, 4, 8, 16)
HERE = Path(__file__).resolve().parent


def _joint() -> amm.Load:
    from amm.ankle.geometry import AnkleGeometry

    return AnkleGeometry().load()


def _prescribed() -> amm.Load:
    # The SDS pulled 0.5 mm and back over 1 s (a kink every 0.1 s).
    t = np.linspace(0.0, 1.0, 11)
    return amm.Load.prescribed(t, 0.5e-3 * np.sin(np.pi * t))


def modes() -> dict[str, tuple[dict, dict]]:
    """Every mode: (bank options, advance options)."""
    rk4 = {"method": "rk4", "dt": DT}
    spring = {"load": amm.Load.bias_spring(500.0)}
    out: dict[str, tuple[dict, dict]] = {
        "liang_rogers, RK4, averaged PWM": (spring, rk4),
        "liang_rogers, adaptive DP5 (rtol = atol = 1e-6)": (
            spring, {"method": "adaptive", "rtol": 1e-6, "atol": 1e-6}),
        "liang_rogers, RK4, resolved PWM (1 ms period)": (
            spring, {**rk4, "pwm": "resolved", "pwm_period": 1e-3}),
        "liang_rogers, RK4, joint (the ankle, 2 x 8 wires)": ({"load": _joint()}, rk4),
        "liang_rogers, RK4, prescribed displacement": ({"load": _prescribed()}, rk4),
        "brinson, RK4": ({**spring, "constitutive": "brinson"}, rk4),
        "brinson, RK4, sheath 8 shells": (
            {**spring, "constitutive": "brinson", "sheath": amm.Sheath.ecoflex_00_30(shells=8)}, rk4),
    }
    for s in SHELLS:
        out[f"liang_rogers, RK4, sheath {s} shells"] = (
            {**spring, "sheath": amm.Sheath.ecoflex_00_30(shells=s)}, rk4)
    out["liang_rogers, RK4, sheath (default shells)"] = (
        {**spring, "sheath": amm.Sheath.ecoflex_00_30()}, rk4)
    return out


def build(n: int, options: dict) -> amm.WireBank | str:
    """A warm bank, or why the mode cannot run in this build."""
    try:
        bank = amm.WireBank(amm.WireParams.table_a1(), n, channels_per_sds=N_WIRES, **options)
        bank.advance(0.05, current=1.2, duty=0.3, dt=DT)
    except (ValueError, amm.errors.ParameterError) as e:
        return str(e)
    return bank


def run(n: int, span: float, repeats: int, quick: bool) -> dict:
    configs = modes()
    if quick:
        configs = {k: v for k, v in configs.items() if "16 shells" not in k and "default" not in k}
    banks: dict[str, amm.WireBank] = {}
    skipped: dict[str, str] = {}
    for k, (bank_opts, _) in configs.items():
        b = build(n, bank_opts)
        if isinstance(b, str):
            skipped[k] = b
        else:
            banks[k] = b
    def call(bank: amm.WireBank, adv: dict, threads: int) -> Callable[[], object]:
        return lambda: bank.advance(span, current=1.2, duty=0.3, threads=threads, **adv)

    jobs = {f"{k}|{t}": call(b, configs[k][1], t) for t in (1, 2) for k, b in banks.items()}
    for fn in jobs.values():  # one untimed call each
        fn()
    walls: dict[str, list[float]] = {k: [] for k in jobs}
    cpus: dict[str, list[float]] = {k: [] for k in jobs}
    work: dict[str, list[float]] = {k: [] for k in jobs}
    with Progress(repeats * len(jobs), desc="modes", unit="calls") as bar:
        for _ in range(repeats):
            for k, fn in jobs.items():
                t0, c0 = time.perf_counter(), time.process_time()
                fn()
                walls[k].append(time.perf_counter() - t0)
                cpus[k].append(time.process_time() - c0)
                b = banks[k.split("|")[0]]
                work[k].append(float(np.sum(b.steps)) * b.temperature.shape[1])
                bar.update(1)
    rows: dict[str, dict] = {}
    for k in banks:
        b = banks[k]
        row: dict = {"wires": int(b.temperature.shape[1]),
                     "shells": int(b.sheath_temperature.shape[2]) if b.sheath_temperature.size else 0}
        for t in (1, 2):
            w = np.asarray(walls[f"{k}|{t}"])
            r = np.asarray(work[f"{k}|{t}"]) / w
            c = np.asarray(cpus[f"{k}|{t}"]) / np.asarray(work[f"{k}|{t}"])
            row[f"{t}T"] = {"median": float(np.median(r)), "min": float(r.min()), "max": float(r.max()),
                            "wire_s_per_s": n * row["wires"] * span / float(np.median(w)),
                            "cpu_ns_per_wire_step": 1e9 * float(np.median(c))}
        rows[k] = row
    out: dict = {"modes": rows, "skipped": skipped}
    sheathed = [s for s in SHELLS if f"liang_rogers, RK4, sheath {s} shells" in rows]
    if len(sheathed) >= 2:
        for t in (1, 2):
            cast = [rows[f"liang_rogers, RK4, sheath {s} shells"][f"{t}T"] for s in sheathed]
            ns = [1e9 / r["median"] for r in cast]
            slope, intercept = np.polyfit(sheathed, ns, 1)
            cpu = [r["cpu_ns_per_wire_step"] for r in cast]
            cpu_slope, cpu_intercept = np.polyfit(sheathed, cpu, 1)
            bare = rows["liang_rogers, RK4, averaged PWM"][f"{t}T"]
            out[f"sheath_{t}T"] = {"shells": sheathed, "ns_per_wire_step_per_shell": float(slope),
                                   "ns_per_wire_step_at_0_shells": float(intercept),
                                   "bare_ns_per_wire_step": 1e9 / bare["median"],
                                   "cpu_ns_per_wire_step_per_shell": float(cpu_slope),
                                   "cpu_ns_per_wire_step_at_0_shells": float(cpu_intercept),
                                   "bare_cpu_ns_per_wire_step": bare["cpu_ns_per_wire_step"]}
    return out


HEADLINE = ("liang_rogers, RK4, averaged PWM", "brinson, RK4", "brinson, RK4, sheath 8 shells",
            "liang_rogers, RK4, sheath 8 shells")


def headline(res: dict) -> list[str]:
    """The laws bare and with the paper's 8-shell cast, against bare liang_rogers in the same run."""
    rows = res["modes"]
    base = HEADLINE[0]
    if base not in rows:
        return []
    lines = ["| mode | wire-steps/s, 1 thread | x bare liang_rogers | 2 threads | x bare liang_rogers "
             "| CPU ns per wire-step, 1 thread |",
             "|---|---:|---:|---:|---:|---:|"]
    for k in HEADLINE:
        if k not in rows:
            continue
        r = rows[k]
        ratio = [r[f"{t}T"]["median"] / rows[base][f"{t}T"]["median"] for t in (1, 2)]
        lines.append(f"| {k} | {r['1T']['median']:.2e} | {ratio[0]:.3f} | {r['2T']['median']:.2e} | "
                     f"{ratio[1]:.3f} | {r['1T']['cpu_ns_per_wire_step']:.0f} |")
    return lines


def _rate(r: dict) -> str:
    return f"{r['median']:.2e} ({r['min']:.1e}-{r['max']:.1e})"


def markdown(res: dict) -> str:
    m = res["meta"]
    lines = [
        "# amm per mode",
        "",
        f"`python -m benches.modes` ({m['date']} UTC) on **{m['cpu']}** ({m['cpus']} CPUs; lane level "
        f"{m['simd_level']}), load average {m['load_average_start'][0]:.1f} at the start and "
        f"{m['load_average_end'][0]:.1f} at the end. {m['systems']} systems, {m['span_s']} s per call "
        f"(RK4 dt = {DT:g} s), {m['repeats']} interleaved repeats; wire-steps/s median (min-max), and "
        "simulated wire-seconds per wall-second at the median. On a shared machine only same-run "
        "ratios count; the kernel gives every process group a fair share, so 2 threads are faster "
        "than 1 only when a core is free.",
        "",
        "The issue's three (and the Liang-Rogers law in the same cast), medians:",
        "",
        *headline(res),
        "",
        "Every mode:",
        "",
        "| mode | wires | wire-steps/s, 1 thread | 2 threads | wire-s/s 1T | 2T |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for k, r in res["modes"].items():
        lines.append(f"| {k} | {r['wires']} | {_rate(r['1T'])} | {_rate(r['2T'])} | "
                     f"{r['1T']['wire_s_per_s']:.0f} | {r['2T']['wire_s_per_s']:.0f} |")
    for k, why in res["skipped"].items():
        lines.append(f"| {k} | - | not in this build: {why} | | | |")
    for t in (1, 2):
        s = res.get(f"sheath_{t}T")
        if s:
            over = ", ".join(map(str, s["shells"]))
            lines += ["", f"Sheath at {t} thread(s), least squares over {over} shells: "
                      f"**{s['ns_per_wire_step_per_shell']:.0f} ns per wire-step per shell** on top of "
                      f"{s['ns_per_wire_step_at_0_shells']:.0f} ns per wire-step, against "
                      f"{s['bare_ns_per_wire_step']:.0f} ns for the bare wire (wall); in CPU time "
                      f"{s['cpu_ns_per_wire_step_per_shell']:.0f} ns per shell on top of "
                      f"{s['cpu_ns_per_wire_step_at_0_shells']:.0f} ns, against "
                      f"{s['bare_cpu_ns_per_wire_step']:.0f} ns bare."]
    return "\n".join(lines) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--systems", type=int, default=512)
    ap.add_argument("--span", type=float, default=0.02, help="seconds per call")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="fewer shell counts, for a smoke run")
    ap.add_argument("--json", type=Path, default=HERE / "modes.json")
    ap.add_argument("--md", type=Path, default=HERE / "RESULTS_modes.md")
    args = ap.parse_args()
    load0 = os.getloadavg()
    res = run(args.systems, args.span, args.repeats, args.quick)
    res["meta"] = {"cpu": cpu_model(), "cpus": os.cpu_count(),
                   "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M"),
                   "simd_level": os.environ.get("AMM_SIMD", "detected"), "systems": args.systems,
                   "span_s": args.span, "repeats": args.repeats, "load_average_start": load0,
                   "load_average_end": os.getloadavg()}
    text = markdown(res)
    print(text)
    args.json.write_text(json.dumps(res, indent=1))
    args.md.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
