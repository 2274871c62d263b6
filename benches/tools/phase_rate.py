"""Wire-steps per CPU-second of the race's workload in its two phases, one thread, amm and the
numba block peer side by side.

The race's SDS (8 wires, 500 N/m bias spring, 1.2 A at a cycle-averaged duty of 0.3, RK4
dt = 1e-4 s) starts cold and begins to transform between 0.18 and 0.2 s of the drive, and
stops again at about 0.37 s. The lane kernel executes different instruction counts in the two
phases (`instructions.py --extension --warm 0` and `--warm 0.25`), so a rate set against the
ceiling by operation count must be of one phase; and the race (`python -m benches.race`), whose
banks go on from call to call, mixes the phases in a proportion set by its repeat count (7
repeats: 0.04 s of the drive per repeat, the last three or four of them transforming), so its median
ratio says little about either phase. "before transforming" times 0 to 0.1 s of a fresh bank,
"transforming" 0.2 to 0.3 s of another (0.2 s untimed first); in CPU time of this process,
interleaved (amm, then the peer, on the same phase), fresh banks every repeat; the ratio is
amm / peer per repeat. Prints the medians and the spread; ``--json`` writes them.

    python benches/tools/phase_rate.py [--systems 3000] [--repeats 7] [--no-peer] [--json out.json]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import statistics
import sys
import time
from pathlib import Path

import amm
from amm.machine import cpu_model

DT = 1e-4
PHASES = {"before transforming (0-0.1 s)": 0.0, "transforming (0.2-0.3 s)": 0.2}


def amm_bank(n: int) -> object:
    return amm.WireBank(amm.WireParams.table_a1(), n, channels_per_sds=8, load=amm.Load.bias_spring(500.0))


def timed(make, advance, n: int, warm: float, span: float) -> float:
    """Wire-steps per CPU-second of `span` s of the drive after `warm` s (untimed)."""
    b = make(n)
    if warm > 0:
        advance(b, warm)
    c0 = time.process_time()
    advance(b, span)
    return n * 8 * round(span / DT) / (time.process_time() - c0)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--systems", type=int, default=3000)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--no-peer", action="store_true", help="amm alone (no numba needed)")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    kernels = {"amm": (amm_bank, lambda b, s: b.advance(s, current=1.2, duty=0.3, dt=DT, threads=1))}
    if not args.no_peer:
        # the peer's fastest build (FMA), as the race times it
        os.environ.setdefault("AMM_PEER_BITWISE", "0")
        sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
        from benches.peers import numba_blocks

        params = amm.WireParams.table_a1().to_dict()
        kernels["numba blocks"] = (lambda n: numba_blocks.Bank(n, params),
                                   lambda b, s: b.advance(s, 1.2, 0.3, DT, threads=1))
        timed(*kernels["numba blocks"], 8, 0.0, 0.001)  # compile outside the timing
    rates: dict[tuple[str, str], list[float]] = {(k, p): [] for k in kernels for p in PHASES}
    load0 = os.getloadavg()[0]
    for _ in range(args.repeats):
        for p, warm in PHASES.items():
            for k, (make, advance) in kernels.items():
                rates[k, p].append(timed(make, advance, args.systems, warm, 0.1))
    load1 = os.getloadavg()[0]
    print(f"{cpu_model()}, AMM_SIMD={os.environ.get('AMM_SIMD', 'detected')}, load average {load0:.1f} "
          f"-> {load1:.1f}; {args.systems} systems x 8 wires, {args.repeats} repeats, "
          "wire-steps per CPU-second, median (min-max):")
    out: dict = {"cpu": cpu_model(), "date": datetime.datetime.now(datetime.UTC).isoformat(),
                 "systems": args.systems, "repeats": args.repeats, "load": [load0, load1], "phases": {}}
    for p in PHASES:
        row: dict = {}
        for k in kernels:
            r = rates[k, p]
            row[k] = {"median": statistics.median(r), "min": min(r), "max": max(r)}
            print(f"  {p:32s} {k:13s} {row[k]['median']:.3e} ({min(r):.2e}-{max(r):.2e})")
        if "numba blocks" in kernels:
            per = [a / b for a, b in zip(rates["amm", p], rates["numba blocks", p], strict=True)]
            row["amm / numba blocks"] = {"median": statistics.median(per), "min": min(per), "max": max(per)}
            print(f"  {p:32s} amm / peer    {statistics.median(per):.2f} ({min(per):.2f}-{max(per):.2f})")
        out["phases"][p] = row
    if args.json:
        args.json.write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
