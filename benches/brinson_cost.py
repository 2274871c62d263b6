"""CPU cost per step of the total-form law (`brinson`), bare and cast, on the paper's SDS while it
heats, holds and cools, against another build of amm in the same run, interleaved.

Workloads (each one bank of `--systems` systems, one thread, the law's own step unless `--dt`):

- `sds8`: the paper's SDS, 4 sets of 2 strands (8 wires of 80 mm) against its 500 N/m bias spring
  (0.5 N preload), every set at 14 V through 2.38 ohm of leads and the 1 ohm sampling resistor (the
  open-loop pulse of Table 1) at full duty until the driven wires are half transformed ("heating":
  before they transform and while they do), held there for 0.2 s by a proportional law on their
  martensite fraction, one call per 5 ms ("holding"), then 3 s without current ("cooling").
- `sds2`: the same with one set of 2 strands.
- `ankle`: the actuator as built (`AnkleGeometry.paper_actuator()`: 2 x 4 x 4 sets of 2 strands,
  64 wires in Ecoflex 00-30, the joint with real antagonist wires), its 4 x 4 dorsiflexing sets at
  14 V for 0.1 s.

each with `liang_rogers` bare (RK4, dt = 1e-4 s: the rate form's kernel, lanes where the build has
them), `brinson` bare and `brinson` cast in the 8-shell Ecoflex 00-30 sheath
(`Sheath.ecoflex_00_30(shells=8)`); `brinson` steps `amm.matrix.law.BRINSON_DT` (0.2 ms) while
driven and `BRINSON_COOLING_DT` (1 ms) while cooling, as the paper's protocols run it. Every call
(5 ms while driven, 0.1 s while cooling) is timed in CPU seconds of the worker process and classed by what
the driven wires do in it (their martensite fraction moving by more than 1e-4, or not).

Each build runs in its own process (`--against PYTHON`: another interpreter whose `amm` is the
other build); the builds alternate, round by round, in the same run. Reported: ms of CPU per
system-step and wire-steps per CPU-second per class (medians over the rounds of the per-round
sums), and the ratio of the builds.

    python -m benches.brinson_cost [--against /path/to/venv/bin/python] [--rounds 3]
        [--workloads sds8,sds2,ankle] [--systems 2] [--dt protocol] [--json F] [--md F]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
LAWS = ("liang_rogers", "brinson", "brinson+sheath8")
#: The hold: one call per `HOLD_CALL` s at a duty `HOLD_DUTY + HOLD_GAIN (xi - HOLD_XI)` on the
#: driven wires' mean martensite fraction `xi` (0.03: about what holds a wire inside its band).
HOLD_CALL = 5e-3
HOLD_XI = 0.5
HOLD_DUTY = 0.03
HOLD_GAIN = 0.3
CLASSES = ("heating, before transforming", "heating, transforming", "holding",
           "cooling, before transforming", "cooling, transforming")


def _bank(workload: str, law: str, n: int):  # type: ignore[no-untyped-def]
    import amm
    from amm.ankle.geometry import AnkleGeometry

    sheath = amm.Sheath.ecoflex_00_30(shells=8) if law.endswith("sheath8") else None
    constitutive = law.split("+")[0]
    if workload == "ankle":
        g = AnkleGeometry.paper_actuator()
        if constitutive == "liang_rogers":
            from amm.matrix import WireLaw

            g = g.replace(law=WireLaw(), sheath=None)
        elif sheath is None:
            g = g.replace(sheath=None)
        else:
            g = g.replace(sheath=sheath)
        bank = g.bank(n)
        drive = g.channel_mask(4, 4, 0)
        return bank, drive, g.wire_mask(4, 4, 0)
    sets = 4 if workload == "sds8" else 1
    import numpy as np

    bank = amm.WireBank(amm.WireParams.table_a1(), n, sds_per_chain=1, channels_per_sds=sets,
                        strands_per_channel=2, load=amm.Load.bias_spring(500.0, preload=0.5),
                        sampling_resistance=1.0, lead_resistance=2.38, sheath=sheath,
                        constitutive=constitutive)
    return bank, np.ones(sets), np.ones(2 * sets, dtype=bool)


def _timed(bank, mask, wires, acc: dict, seconds: float, volts: float, duty: float,  # type: ignore[no-untyped-def]
           solver: dict, name: str) -> float:
    """One timed call: its CPU seconds and steps into `acc` under the class of what the driven
    wires did in it; their mean martensite fraction after it."""
    import numpy as np

    n = bank.temperature.shape[0]
    xi0 = np.asarray(bank.martensite_fraction)[:, wires]
    v = np.broadcast_to(volts * mask, (n, mask.size))
    c0 = time.process_time()
    bank.advance(seconds, voltage=v, duty=duty, method="rk4", threads=1, **solver)
    cpu = time.process_time() - c0
    xi = np.asarray(bank.martensite_fraction)[:, wires]
    moved = float(np.max(np.abs(xi - xi0)))
    what = "transforming" if moved > 1e-4 else "before transforming"
    cls = name if name == "holding" else f"{name}, {what}"
    acc[cls][0] += cpu
    acc[cls][1] += int(np.sum(bank.steps))
    return float(np.mean(xi))


def worker(workloads: list[str], n: int, dt: str) -> dict:
    """Time every workload and law in this process's build: per class, CPU seconds and steps."""
    import amm
    import numpy as np

    out: dict = {"amm": str(Path(amm.__file__).resolve().parent), "results": {}}
    for workload in workloads:
        for law in LAWS:
            bank, mask, wires = _bank(workload, law, n)
            brinson = law.startswith("brinson")
            if dt == "protocol":
                hot, cold = ({"dt": 2e-4}, {"dt": 1e-3}) if brinson else ({"dt": 1e-4}, {"dt": 1e-4})
            else:
                hot = cold = {"dt": float(dt)}
            nw = bank.temperature.shape[1]
            acc = {c: [0.0, 0] for c in CLASSES}

            def call(seconds: float, volts: float, duty: float, solver: dict, name: str,
                     run: tuple = (bank, mask, wires, acc)) -> float:
                return _timed(*run, seconds, volts, duty, solver, name)

            if workload == "ankle":
                for _ in range(round(0.1 / HOLD_CALL)):
                    call(HOLD_CALL, 14.0, 1.0, hot, "heating")
            else:
                # Heat at full power until the driven wires are half transformed (at most 1 s).
                xi, t = 1.0, 0.0
                while xi > HOLD_XI and t < 1.0:
                    xi = call(HOLD_CALL, 14.0, 1.0, hot, "heating")
                    t += HOLD_CALL
                # Hold there: a proportional law on the mean fraction, one call per period.
                held = []
                for _ in range(round(0.2 / HOLD_CALL)):
                    duty = min(1.0, max(0.0, HOLD_DUTY + HOLD_GAIN * (xi - HOLD_XI)))
                    xi = call(HOLD_CALL, 14.0, duty, hot, "holding")
                    held.append(xi)
                acc["held_xi"] = [min(held), max(held)]
                for _ in range(30):
                    call(0.1, 0.0, 1.0, cold, "cooling")
            final = {"temperature": np.asarray(bank.temperature).tolist(),
                     "martensite_fraction": np.asarray(bank.martensite_fraction).tolist(),
                     "contraction": np.asarray(bank.contraction).tolist()}
            out["results"][f"{workload}|{law}"] = {"wires": nw, "classes": acc, "final": final}
    return out


def _git(path: str) -> str:
    try:
        return subprocess.run(["git", "-C", path, "log", "-1", "--format=%h %s"], capture_output=True,
                              text=True, check=True).stdout.strip()[:72]
    except (OSError, subprocess.CalledProcessError):
        return "?"


def run_worker(python: str, args: argparse.Namespace) -> dict:
    cmd = [python, str(Path(__file__).resolve()), "--worker", "--workloads", args.workloads,
           "--systems", str(args.systems), "--dt", args.dt]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{python}: {done.stderr[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def summarise(rounds: list[dict]) -> dict:
    """Per workload, law and class: medians over rounds of ms per system-step and wire-steps/s."""
    out: dict = {}
    for key in rounds[0]["results"]:
        wires = rounds[0]["results"][key]["wires"]
        row = {}
        for c in CLASSES:
            ms, rate = [], []
            for r in rounds:
                cpu, steps = r["results"][key]["classes"][c]
                if steps > 0 and cpu > 0:
                    ms.append(1e3 * cpu / steps)
                    rate.append(steps * wires / cpu)
            if ms:
                row[c] = {"ms_per_step": statistics.median(ms), "wire_steps_per_s": statistics.median(rate),
                          "spread_ms": [min(ms), max(ms)]}
        out[key] = {"wires": wires, "classes": row,
                    "held_xi": rounds[0]["results"][key]["classes"].get("held_xi")}
    return out


def markdown(res: dict) -> str:
    m = res["meta"]
    builds = list(res["builds"])
    lines = [
        "# brinson's cost per step",
        "",
        f"`python -m benches.brinson_cost` ({m['date']} UTC) on **{m['cpu']}** ({m['cpus']} CPUs), load "
        f"average {m['load_average_start'][0]:.1f} at the start and {m['load_average_end'][0]:.1f} at the "
        f"end; {m['rounds']} interleaved rounds, {m['systems']} systems per bank, one thread, steps "
        f"{m['dt']}. ms of CPU per system-step (median over rounds, min-max) and wire-steps per CPU-second.",
        "",
    ]
    for b in builds:
        lines.append(f"- **{b}**: {res['builds'][b]['amm']} (source tree at {res['builds'][b]['commit']}; "
                     "its extension as last built)")
    lines += ["", "| workload, law | phase | " + " | ".join(f"{b}: ms/step | wire-steps/s" for b in builds)
              + (" | speed-up |" if len(builds) == 2 else " |"),
              "|---|---|" + "---:|---:|" * len(builds) + ("---:|" if len(builds) == 2 else "")]
    first = res["builds"][builds[0]]["summary"]
    for key in first:
        for c in CLASSES:
            cells = []
            vals = []
            for b in builds:
                r = res["builds"][b]["summary"].get(key, {}).get("classes", {}).get(c)
                if r is None:
                    cells.append("- | -")
                    vals.append(None)
                else:
                    lo, hi = r["spread_ms"]
                    cells.append(f"{r['ms_per_step']:.3g} ({lo:.3g}-{hi:.3g}) | {r['wire_steps_per_s']:.3g}")
                    vals.append(r["ms_per_step"])
            if all(v is None for v in vals):
                continue
            ratio = ""
            if len(builds) == 2:
                ratio = f" {vals[1] / vals[0]:.2f}x |" if None not in vals else " - |"
            lines.append(f"| {key.replace('|', ', ')} | {c} | " + " | ".join(cells) + " |" + ratio)
    if len(builds) == 2:
        lines += ["", f"speed-up: the second build's ms per step over the first's ({builds[0]} against "
                  f"{builds[1]}).", "", "The states at the end of each workload, largest difference between "
                  "the builds (first round):", "",
                  "| workload, law | temperature, K | martensite fraction | contraction, m |",
                  "|---|---:|---:|---:|"]
        for key, d in res["agreement"].items():
            lines.append(f"| {key.replace('|', ', ')} | {d['temperature']:.2g} | "
                         f"{d['martensite_fraction']:.2g} | {d['contraction']:.2g} |")
    return "\n".join(lines) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--against", default=None, help="another build's Python interpreter")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--workloads", default="sds8,sds2,ankle")
    ap.add_argument("--systems", type=int, default=2)
    ap.add_argument("--dt", default="protocol", help="'protocol' (the law's own steps) or seconds")
    ap.add_argument("--json", type=Path, default=HERE / "brinson_cost.json")
    ap.add_argument("--md", type=Path, default=HERE / "RESULTS_brinson.md")
    args = ap.parse_args()
    workloads = args.workloads.split(",")
    if args.worker:
        print(json.dumps(worker(workloads, args.systems, args.dt)))
        return 0
    pythons = {"this build": sys.executable}
    if args.against:
        pythons["against"] = args.against
    load0 = os.getloadavg()
    rounds: dict[str, list[dict]] = {k: [] for k in pythons}
    order = list(pythons)
    for r in range(args.rounds):
        for k in order if r % 2 == 0 else order[::-1]:
            rounds[k].append(run_worker(pythons[k], args))
            print(f"round {r + 1}/{args.rounds}: {k} done", file=sys.stderr)
    res: dict = {"builds": {}}
    for k, rs in rounds.items():
        where = rs[0]["amm"]
        res["builds"][k] = {"amm": where, "commit": _git(where), "summary": summarise(rs), "raw": rs}
    if len(rounds) == 2:
        import numpy as np

        a, b = (rounds[k][0]["results"] for k in pythons)
        def gap(key: str, q: str) -> float:
            return float(np.max(np.abs(np.subtract(a[key]["final"][q], b[key]["final"][q]))))

        res["agreement"] = {key: {q: gap(key, q) for q in a[key]["final"]} for key in a if key in b}
    from amm.machine import cpu_model

    res["meta"] = {"cpu": cpu_model(), "cpus": os.cpu_count(), "rounds": args.rounds,
                   "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M"),
                   "systems": args.systems, "dt": args.dt if args.dt != "protocol" else
                   "liang_rogers RK4 1e-4 s; brinson 2e-4 s driven, 1e-3 s cooling",
                   "load_average_start": load0, "load_average_end": os.getloadavg()}
    text = markdown(res)
    print(text)
    args.json.write_text(json.dumps(res, indent=1))
    args.md.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
