"""Benchmark: 100,000 wires through 100 of the paper's pulse cycles (14 V / 300 ms / 6 s).

The population is the example study's scattered 4 x 4 AMMs (32 wires each: 3125 AMMs for
100,000 wires), run through `amm.montecarlo.run_chunk_arrays` chunk by chunk, exactly as a study
runs. A cycle costs the same whatever its index (fixed RK4 steps while heating, adaptive while
cooling), so `--measure-cycles` cycles are timed and the 100-cycle figure is extrapolated
linearly when fewer than `--cycles` are run; `--measure-cycles 100` measures it outright.
`--baseline N` also times N AMMs one `WireBank` each (the plain single-system API in a Python
loop) for the side-by-side figure.

    python benches/bench_montecarlo.py --wires 100000 --cycles 100 --measure-cycles 5 --threads 2
"""

from __future__ import annotations

import argparse
import os
import time

from amm.montecarlo import Study
from amm.montecarlo.cli import example_studies
from amm.montecarlo.runner import run_chunk_arrays


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wires", type=int, default=100_000)
    ap.add_argument("--cycles", type=int, default=100)
    ap.add_argument("--measure-cycles", type=int, default=5)
    ap.add_argument("--chunk", type=int, default=625, help="AMMs per chunk")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--baseline", type=int, default=0, help="AMMs to run one bank each")
    a = ap.parse_args()
    d = Study.from_toml(example_studies()["paper_strategies_4x4"]).to_dict()
    wires_per = d["amm"]["sds"] * d["amm"]["channels"] * d["amm"]["strands"]
    n = -(-a.wires // wires_per)
    d["study"].update(samples=n, cycles=a.measure_cycles)
    d["strategies"] = [s for s in d["strategies"] if s["name"] == "open_loop"]
    study = Study.from_dict(d)
    t0 = time.perf_counter()
    peaks = []
    for start in range(0, n, a.chunk):
        r = run_chunk_arrays(study, "open_loop", start, min(n, start + a.chunk), threads=a.threads)
        peaks.append(float(r["peak_temperature"].mean()))
    el = time.perf_counter() - t0
    per_cycle = el / a.measure_cycles
    wire_cycles = n * wires_per * a.measure_cycles
    print(f"machine: {os.cpu_count()} CPUs, threads={a.threads}")
    print(f"{n} AMMs x {wires_per} wires = {n * wires_per} wires, {a.measure_cycles} cycles: "
          f"{el:.1f} s "
          f"({per_cycle:.2f} s per cycle, {wire_cycles / el:,.0f} wire-cycles/s, "
          f"{n * a.measure_cycles / el:.1f} AMM-cycles/s, "
          f"{n / el:.2f} samples/s at {a.measure_cycles} cycles)")
    print(f"{a.cycles} cycles: {'measured' if a.measure_cycles >= a.cycles else 'extrapolated'} "
          f"{per_cycle * a.cycles / 60:.1f} min")
    if a.baseline:
        d1 = dict(d)
        d1["study"] = {**d["study"], "samples": a.baseline}
        s1 = Study.from_dict(d1)
        t0 = time.perf_counter()
        for i in range(a.baseline):
            run_chunk_arrays(s1, "open_loop", i, i + 1, threads=1)
        el1 = time.perf_counter() - t0
        t0 = time.perf_counter()
        run_chunk_arrays(s1, "open_loop", 0, a.baseline, threads=1)
        el2 = time.perf_counter() - t0
        print(f"side by side, {a.baseline} AMMs, 1 thread: one bank per AMM {el1:.2f} s, "
              f"one batched bank {el2:.2f} s ({el1 / el2:.1f}x)")


if __name__ == "__main__":
    main()
