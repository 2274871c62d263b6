"""amm's rate per mode: wire-steps/s of every way a bank can advance, same run, interleaved.

The paper's SDS (8 wires against a 500 N/m bias spring; the joint: the ankle's two chains of 8)
held at 1.2 A and a cycle-averaged duty of 0.3 (`--duty`) from 0.05 s of heating at that drive
(`--warm`) on: with the defaults (5 repeats of 0.02 s calls at 1 and 2 threads after one untimed
call each) the bare wires heat from 43 C to A_s (71.5 C) over the first six calls and transform
in the later ones (martensite fraction 0.98 to 0.35; a sheathed wire heats slower, to about
50 C). Every mode runs in turn,
repeatedly, at 1 and 2 threads (all under the same load of a shared machine); the tables give
medians with the spread (min-max).
Wire-steps/s counts the accepted steps of the call times the wires (the adaptive solver's own
steps; resolved PWM's steps end at the switch edges too); wire-s/s is simulated wire-seconds
per wall-second, the figure to compare across modes. The sheath's cost per shell is the least
squares slope of ns per wire-step against the shell count, in wall time and in CPU time (the
process's, over every thread: on a shared machine the steadier figure). The script measures whatever path
each mode takes in the build it runs on (lane kernel or one system at a time).

The banks live in a worker process of this interpreter. With ``--lanes-off`` a second worker
runs the same banks with ``AMM_LANES=off`` (the scalar path: the switch is read once per process),
call for call after the first (the order alternating by repeat), so both paths advance the same
states under the same load; the tables add its wire-steps per CPU-second, the ratio of the paths
(per repeat, median and spread) and whether both ended on the same bits. The json keeps every
timed call (wall, CPU seconds, wire-steps) in the order run: the calls advance the same banks, so
the early repeats heat the wires towards A_s and the later ones find them transforming.

    python -m benches.modes [--systems 512] [--span 0.02] [--repeats 5] [--quick] [--lanes-off]
                            [--warm 0.05] [--duty 0.3] [--preload 0] [--only SUBSTRING ...]
                            [--json benches/modes.json]
                            [--md benches/RESULTS_modes.md]
"""

from __future__ import annotations

import argparse
import datetime
import hashlib
import json
import os
import shlex
import subprocess
import sys
import time
from pathlib import Path

import amm
import numpy as np
from amm.machine import cpu_model
from amm.progress import Progress

N_WIRES = 8
DT = 1e-4
SHELLS = (2, 4, 8, 16)
HERE = Path(__file__).resolve().parent
BARE = "liang_rogers, RK4, averaged PWM"


def _joint() -> amm.Load:
    from amm.ankle.geometry import AnkleGeometry

    return AnkleGeometry().load()


def _prescribed() -> amm.Load:
    # The SDS pulled 0.5 mm and back over 1 s (a kink every 0.1 s).
    t = np.linspace(0.0, 1.0, 11)
    return amm.Load.prescribed(t, 0.5e-3 * np.sin(np.pi * t))


def modes(preload: float = 0.0) -> dict[str, tuple[dict, dict]]:
    """Every mode: (bank options, advance options); `preload` (N) on the bias spring."""
    rk4 = {"method": "rk4", "dt": DT}
    spring = {"load": amm.Load.bias_spring(500.0, preload=preload)}
    brinson = {"constitutive": "brinson"}
    out: dict[str, tuple[dict, dict]] = {
        BARE: (spring, rk4),
        "liang_rogers, adaptive DP5 (rtol = atol = 1e-6)": (
            spring, {"method": "adaptive", "rtol": 1e-6, "atol": 1e-6}),
        "liang_rogers, RK4, resolved PWM (1 ms period)": (
            spring, {**rk4, "pwm": "resolved", "pwm_period": 1e-3}),
        "liang_rogers, RK4, joint (the ankle, 2 x 8 wires)": ({"load": _joint()}, rk4),
        "liang_rogers, RK4, prescribed displacement": ({"load": _prescribed()}, rk4),
        # The spring engages after 1 mm of contraction: the chain is slack until then.
        "liang_rogers, RK4, slack chain (spring preload -0.5 N)": (
            {"load": amm.Load.bias_spring(500.0, preload=-0.5)}, rk4),
        "brinson, RK4": ({**spring, **brinson}, rk4),
        "brinson, RK4, sheath 8 shells": (
            {**spring, **brinson, "sheath": amm.Sheath.ecoflex_00_30(shells=8)}, rk4),
        "brinson, RK4, joint (the ankle, 2 x 8 wires)": ({"load": _joint(), **brinson}, rk4),
        # The chamber holds every wire on a ramp to 80 C (the heat balance bypassed).
        "liang_rogers, RK4, prescribed temperature (ramp to 80 C)": (spring, {**rk4, "temperature": 80.0}),
        "brinson, RK4, prescribed temperature (ramp to 80 C)": (
            {**spring, **brinson}, {**rk4, "temperature": 80.0}),
        # One side of the paper's matrix: 7 SDSs of 8 wires in series.
        "liang_rogers, RK4, 8 x 7 matrix (56 wires)": ({**spring, "sds_per_chain": 7}, rk4),
        "brinson, adaptive (rtol = atol = 1e-4)": (
            {**spring, **brinson}, {"method": "adaptive", "rtol": 1e-4, "atol": 1e-4}),
        "brinson, adaptive, resolved PWM (1 ms period)": (
            {**spring, **brinson},
            {"method": "adaptive", "rtol": 1e-4, "atol": 1e-4, "pwm": "resolved", "pwm_period": 1e-3}),
    }
    for s in SHELLS:
        out[f"liang_rogers, RK4, sheath {s} shells"] = (
            {**spring, "sheath": amm.Sheath.ecoflex_00_30(shells=s)}, rk4)
    out["liang_rogers, RK4, sheath (default shells)"] = (
        {**spring, "sheath": amm.Sheath.ecoflex_00_30()}, rk4)
    return out


def selected(quick: bool, only: list[str] | None) -> list[str]:
    """The modes to run: all, or (`quick`) without the costliest sheaths, or those whose name
    contains one of `only` (bare liang_rogers always, the ratios' reference)."""
    names = list(modes())
    if quick:
        names = [k for k in names if "16 shells" not in k and "default" not in k]
    if only:
        names = [k for k in names if k == BARE or any(s in k for s in only)]
    return names


def build(n: int, options: dict, warm: float, duty: float) -> amm.WireBank | str:
    """A bank after `warm` s at the drive, or why the mode cannot run in this build."""
    try:
        bank = amm.WireBank(amm.WireParams.table_a1(), n, channels_per_sds=N_WIRES, **options)
        bank.advance(warm, current=1.2, duty=duty, dt=DT)
    except (ValueError, amm.errors.ParameterError) as e:
        return str(e)
    return bank


def worker(n: int, span: float, names: list[str], warm: float, duty: float, preload: float) -> None:
    """Build the banks, say which (and why not), then answer each line of stdin: `[mode, threads]`
    with `[wall, cpu, wire-steps]` of one call, `"digest"` with a hash of every bank's state."""
    configs = modes(preload)
    banks: dict[str, amm.WireBank] = {}
    skipped: dict[str, str] = {}
    for k in names:
        b = build(n, configs[k][0], warm, duty)
        if isinstance(b, str):
            skipped[k] = b
        else:
            banks[k] = b
    shape = {k: {"wires": int(b.temperature.shape[1]),
                 "shells": int(b.sheath_temperature.shape[2]) if b.sheath_temperature.size else 0}
             for k, b in banks.items()}
    print(json.dumps({"banks": shape, "skipped": skipped}), flush=True)
    for line in sys.stdin:
        ask = json.loads(line)
        if ask == "digest":
            digest = {}
            for k, b in banks.items():
                h = hashlib.sha256()
                for q in (b.temperature, b.martensite_fraction, b.contraction):
                    h.update(np.ascontiguousarray(q).tobytes())
                digest[k] = h.hexdigest()
            print(json.dumps(digest), flush=True)
            continue
        k, threads = ask
        bank = banks[k]
        t0, c0 = time.perf_counter(), time.process_time()
        bank.advance(span, current=1.2, duty=duty, threads=threads, **configs[k][1])
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        print(json.dumps([wall, cpu, float(np.sum(bank.steps)) * bank.temperature.shape[1]]), flush=True)


class Worker:
    """The banks in a process of their own; `lanes=False` sets `AMM_LANES=off` for it, `None`
    leaves the environment as it is."""

    def __init__(self, n: int, span: float, names: list[str], lanes: bool | None, warm: float,
                 duty: float, preload: float) -> None:
        env = dict(os.environ)
        if lanes is not None:
            env.pop("AMM_LANES", None)
            if not lanes:
                env["AMM_LANES"] = "off"
        cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", "--systems", str(n),
               "--span", repr(span), "--names", json.dumps(names), "--warm", repr(warm), "--duty", repr(duty),
               "--preload", repr(preload)]
        self.proc = subprocess.Popen(cmd, text=True, stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env)
        self.info = json.loads(self._read())

    def _read(self) -> str:
        assert self.proc.stdout is not None
        line = self.proc.stdout.readline()
        if not line:
            raise SystemExit(f"the modes worker stopped (exit {self.proc.wait()})")
        return line

    def ask(self, what: object) -> object:
        assert self.proc.stdin is not None
        self.proc.stdin.write(json.dumps(what) + "\n")
        self.proc.stdin.flush()
        return json.loads(self._read())

    def close(self) -> None:
        if self.proc.stdin is not None:
            self.proc.stdin.close()
        self.proc.wait(timeout=60)


def rows_of(times: dict[str, list[list[float]]], shape: dict, n: int, span: float) -> dict[str, dict]:
    """Per mode and thread count: wall rate median (min-max), wire-s/s, CPU ns per wire-step and
    wire-steps per CPU-second."""
    rows: dict[str, dict] = {}
    for k, s in shape.items():
        row: dict = dict(s)
        for t in (1, 2):
            wall, cpu, work = np.asarray(times[f"{k}|{t}"]).T
            r = work / wall
            row[f"{t}T"] = {"median": float(np.median(r)), "min": float(r.min()), "max": float(r.max()),
                            "wire_s_per_s": n * s["wires"] * span / float(np.median(wall)),
                            "cpu_ns_per_wire_step": 1e9 * float(np.median(cpu / work)),
                            "wire_steps_per_cpu_s": float(np.median(work / cpu))}
        rows[k] = row
    return rows


def sheath_cost(rows: dict[str, dict]) -> dict:
    """The sheath's cost per shell: least squares of ns per wire-step against the shell count."""
    out: dict = {}
    sheathed = [s for s in SHELLS if f"liang_rogers, RK4, sheath {s} shells" in rows]
    if len(sheathed) < 2 or BARE not in rows:
        return out
    for t in (1, 2):
        cast = [rows[f"liang_rogers, RK4, sheath {s} shells"][f"{t}T"] for s in sheathed]
        ns = [1e9 / r["median"] for r in cast]
        slope, intercept = np.polyfit(sheathed, ns, 1)
        cpu = [r["cpu_ns_per_wire_step"] for r in cast]
        cpu_slope, cpu_intercept = np.polyfit(sheathed, cpu, 1)
        bare = rows[BARE][f"{t}T"]
        out[f"sheath_{t}T"] = {"shells": sheathed, "ns_per_wire_step_per_shell": float(slope),
                               "ns_per_wire_step_at_0_shells": float(intercept),
                               "bare_ns_per_wire_step": 1e9 / bare["median"],
                               "cpu_ns_per_wire_step_per_shell": float(cpu_slope),
                               "cpu_ns_per_wire_step_at_0_shells": float(cpu_intercept),
                               "bare_cpu_ns_per_wire_step": bare["cpu_ns_per_wire_step"]}
    return out


def run(n: int, span: float, repeats: int, names: list[str], lanes_off: bool, warm: float = 0.05,
        duty: float = 0.3, preload: float = 0.0) -> dict:
    paths = {"lanes": Worker(n, span, names, True if lanes_off else None, warm, duty, preload)}
    if lanes_off:
        paths["scalar path"] = Worker(n, span, names, False, warm, duty, preload)
    shape = paths["lanes"].info["banks"]
    jobs = [(k, t) for t in (1, 2) for k in shape]
    for w in paths.values():  # one untimed call each
        for job in jobs:
            w.ask(job)
    times: dict[str, dict[str, list]] = {p: {f"{k}|{t}": [] for k, t in jobs} for p in paths}
    with Progress(repeats * len(jobs) * len(paths), desc="modes", unit="calls") as bar:
        for r in range(repeats):
            order = list(paths) if r % 2 == 0 else list(paths)[::-1]
            for k, t in jobs:
                for p in order:
                    times[p][f"{k}|{t}"].append(paths[p].ask([k, t]))
                    bar.update(1)
    digests = {p: w.ask("digest") for p, w in paths.items()}
    for w in paths.values():
        w.close()
    rows = rows_of(times["lanes"], shape, n, span)
    out: dict = {"modes": rows, "skipped": paths["lanes"].info["skipped"], **sheath_cost(rows),
                 "calls": times}
    if lanes_off:
        out["scalar_path"] = {"modes": rows_of(times["scalar path"], shape, n, span)}
        ratio = {}
        for k in shape:
            ratio[k] = {}
            for t in (1, 2):
                on, off = (np.asarray(times[p][f"{k}|{t}"]).T for p in ("lanes", "scalar path"))
                # the two paths do the same work call for call: the ratio of rates is off's time / on's
                for clock, i in (("cpu", 1), ("wall", 0)):
                    q = off[i] / on[i]
                    ratio[k][f"{t}T_{clock}"] = {"median": float(np.median(q)), "min": float(q.min()),
                                                 "max": float(q.max())}
        out["lanes_over_scalar"] = ratio
        out["same_bits"] = {k: digests["lanes"][k] == digests["scalar path"][k] for k in shape}
    return out


HEADLINE = (BARE, "brinson, RK4", "brinson, RK4, sheath 8 shells",
            "liang_rogers, RK4, sheath 8 shells", "liang_rogers, RK4, joint (the ankle, 2 x 8 wires)",
            "brinson, RK4, joint (the ankle, 2 x 8 wires)")


def headline(res: dict) -> list[str]:
    """The laws bare, with the paper's 8-shell cast and on the joint, against bare liang_rogers in
    the same run."""
    rows = res["modes"]
    if BARE not in rows:
        return []
    lines = ["| mode | wire-steps/s, 1 thread | x bare liang_rogers | 2 threads | x bare liang_rogers "
             "| CPU ns per wire-step, 1 thread |",
             "|---|---:|---:|---:|---:|---:|"]
    for k in HEADLINE:
        if k not in rows:
            continue
        r = rows[k]
        ratio = [r[f"{t}T"]["median"] / rows[BARE][f"{t}T"]["median"] for t in (1, 2)]
        lines.append(f"| {k} | {r['1T']['median']:.2e} | {ratio[0]:.3f} | {r['2T']['median']:.2e} | "
                     f"{ratio[1]:.3f} | {r['1T']['cpu_ns_per_wire_step']:.0f} |")
    return lines


def lanes_table(res: dict) -> list[str]:
    """Lanes against the scalar path, per mode: CPU and wall rates, their ratio."""
    on, off = res["modes"], res["scalar_path"]["modes"]
    ratio, same = res["lanes_over_scalar"], res["same_bits"]
    lines = ["| mode | wires | lanes, wire-steps/CPU-s (1 thread) | scalar path | lanes / scalar (min-max) "
             "| lanes x bare liang_rogers lanes | wall, 1 thread: lanes / scalar | 2 threads | same bits |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---|"]
    base = on[BARE]["1T"]["wire_steps_per_cpu_s"]
    for k, r in on.items():
        c = ratio[k]["1T_cpu"]
        cpu_on, cpu_off = r["1T"]["wire_steps_per_cpu_s"], off[k]["1T"]["wire_steps_per_cpu_s"]
        wall = [f"{r[t]['median']:.2e} / {off[k][t]['median']:.2e} ({ratio[k][t + '_wall']['median']:.2f}x)"
                for t in ("1T", "2T")]
        lines.append(f"| {k} | {r['wires']} | {cpu_on:.2e} | {cpu_off:.2e} | {c['median']:.2f}x "
                     f"({c['min']:.2f}-{c['max']:.2f}) | {cpu_on / base:.3f} | {wall[0]} | {wall[1]} | "
                     f"{'yes' if same[k] else '**no**'} |")
    return lines


def _rate(r: dict) -> str:
    return f"{r['median']:.2e} ({r['min']:.1e}-{r['max']:.1e})"


def markdown(res: dict) -> str:
    m = res["meta"]
    lines = [
        "# amm per mode",
        "",
        f"`{('python -m benches.modes ' + m['args']).strip()}` ({m['date']} UTC) on **{m['cpu']}** "
        f"({m['cpus']} CPUs; "
        f"lane level {m['simd_level']}), load average {m['load_average_start'][0]:.1f} at the start and "
        f"{m['load_average_end'][0]:.1f} at the end. {m['systems']} systems (the spring's preload "
        f"{m.get('preload_n', 0.0):g} N) at 1.2 A and a duty of "
        f"{m['duty']:g} from {m['warm_s']:g} s at that drive on, {m['span_s']} s per call "
        f"(RK4 dt = {DT:g} s), {m['repeats']} interleaved repeats; wire-steps/s median (min-max), and "
        "simulated wire-seconds per wall-second at the median. On a shared machine only same-run "
        "ratios count; the kernel gives every process group a fair share, so 2 threads are faster "
        "than 1 only when a core is free.",
        "",
        "The issue's three (and the Liang-Rogers law in the same cast, both laws on the joint), medians:",
        "",
        *headline(res),
    ]
    if "scalar_path" in res:
        lines += [
            "",
            "Through the lanes and on the scalar path (`AMM_LANES=off`, a worker process of its own, "
            "its calls interleaved with the lanes' on the same states), medians over the repeats; "
            "lanes / scalar is the per-repeat ratio of the two paths' CPU (or wall) time for the same "
            "call; same bits: every bank's temperatures, martensite fractions and contractions "
            "identical at the end:",
            "",
            *lanes_table(res),
        ]
    lines += [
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
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--names", default="[]", help=argparse.SUPPRESS)
    ap.add_argument("--systems", type=int, default=512)
    ap.add_argument("--span", type=float, default=0.02, help="seconds per call")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--warm", type=float, default=0.05, help="seconds at the drive before the calls")
    ap.add_argument("--duty", type=float, default=0.3, help="the drive's cycle-averaged duty at 1.2 A")
    ap.add_argument("--preload", type=float, default=0.0, help="the bias spring's preload, N")
    ap.add_argument("--quick", action="store_true", help="fewer shell counts, for a smoke run")
    ap.add_argument("--lanes-off", action="store_true",
                    help="also run every mode on the scalar path (AMM_LANES=off), interleaved")
    ap.add_argument("--only", nargs="*", default=None, metavar="SUBSTRING",
                    help="only the modes whose name contains one of these (and bare liang_rogers)")
    ap.add_argument("--json", type=Path, default=HERE / "modes.json")
    ap.add_argument("--md", type=Path, default=HERE / "RESULTS_modes.md")
    args = ap.parse_args()
    if args.worker:
        worker(args.systems, args.span, json.loads(args.names), args.warm, args.duty, args.preload)
        return 0
    load0 = os.getloadavg()
    names = selected(args.quick, args.only)
    res = run(args.systems, args.span, args.repeats, names, args.lanes_off, args.warm, args.duty,
              args.preload)
    res["meta"] = {"cpu": cpu_model(), "cpus": os.cpu_count(),
                   "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M"),
                   "simd_level": os.environ.get("AMM_SIMD", "detected"), "systems": args.systems,
                   "span_s": args.span, "repeats": args.repeats, "warm_s": args.warm, "duty": args.duty,
                   "preload_n": args.preload,
                   "load_average_start": load0,
                   "load_average_end": os.getloadavg(),
                   "args": shlex.join(sys.argv[1:])}
    text = markdown(res)
    print(text)
    args.json.write_text(json.dumps(res, indent=1))
    args.md.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
