"""Wire-steps per CPU-second of the race's workload in its two phases, one thread.

The race's SDS (8 wires, 500 N/m bias spring, 1.2 A at a cycle-averaged duty of 0.3, RK4
dt = 1e-4 s) starts cold and begins to transform between 0.12 and 0.18 s of the drive; the lane
kernel executes different instruction counts in the two phases (`instructions.py --extension
--warm 0` and `--warm 0.25`), so a rate set against the ceiling by operation count must be of one
phase. "before transforming" times 0 to 0.1 s of a fresh bank, "transforming" 0.2 to 0.3 s of
another (0.2 s untimed first); both in CPU time of this process, interleaved, fresh banks every
repeat. Prints the medians and the spread.

    python benches/tools/phase_rate.py [--systems 3000] [--repeats 7]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import amm
from amm.machine import cpu_model

DT = 1e-4


def bank(n: int) -> amm.WireBank:
    return amm.WireBank(amm.WireParams.table_a1(), n, channels_per_sds=8, load=amm.Load.bias_spring(500.0))


def timed(n: int, warm: float, span: float) -> float:
    """Wire-steps per CPU-second of `span` s of the drive after `warm` s (untimed)."""
    b = bank(n)
    if warm > 0:
        b.advance(warm, current=1.2, duty=0.3, dt=DT, threads=1)
    c0 = time.process_time()
    b.advance(span, current=1.2, duty=0.3, dt=DT, threads=1)
    return n * 8 * round(span / DT) / (time.process_time() - c0)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--systems", type=int, default=3000)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    phases = {"before transforming (0-0.1 s)": 0.0, "transforming (0.2-0.3 s)": 0.2}
    rates: dict[str, list[float]] = {k: [] for k in phases}
    load0 = os.getloadavg()[0]
    for _ in range(args.repeats):
        for k, warm in phases.items():
            rates[k].append(timed(args.systems, warm, 0.1))
    print(f"{cpu_model()}, AMM_SIMD={os.environ.get('AMM_SIMD', 'detected')}, load average {load0:.1f} "
          f"-> {os.getloadavg()[0]:.1f}; {args.systems} systems x 8 wires, {args.repeats} repeats, "
          "wire-steps per CPU-second, median (min-max):")
    for k, r in rates.items():
        print(f"  {k:32s} {statistics.median(r):.3e} ({min(r):.2e}-{max(r):.2e})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
