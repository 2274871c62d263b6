"""Cost of the heat-loss laws in the lane kernel and on the scalar path: wire-steps per second
of the paper's SDS (8 wires, 1.2 A at duty 0.3 against a 500 N/m spring, RK4 dt = 1e-4) with
the wires' constant `h0` (today's default), natural convection (Churchill-Chu) and natural
convection with radiation (emissivity 0.9). Runs are interleaved and repeated; the report is
each law's rate and its ratio to the constant `h0` measured in the same round (the absolute
rates move with the machine's load, the ratios much less). The scalar path is the same bank
with one system (fewer systems than lanes run alone).

    python benches/bench_convection.py [--systems 256] [--rounds 5]
"""

from __future__ import annotations

import argparse
import os
import time

import amm
import numpy as np
from amm import machine

LAWS = {
    "constant h0": {},
    "natural": {"convection": amm.Convection.natural()},
    "natural + radiation": {"convection": amm.Convection.natural(), "emissivity": 0.9},
}


def rate(n_systems: int, options: dict, duration: float) -> float:
    bank = amm.WireBank(amm.WireParams.table_a1(), n_systems, channels_per_sds=8,
                        load=amm.Load.bias_spring(500.0), **options)
    bank.advance(1e-3, current=1.2, duty=0.3, dt=1e-4, threads=1)  # warm-up
    t = time.perf_counter()
    bank.advance(duration, current=1.2, duty=0.3, dt=1e-4, threads=1)
    wall = time.perf_counter() - t
    return n_systems * 8 * round(duration / 1e-4) / wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--systems", type=int, default=256)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    simd = os.environ.get("AMM_SIMD", "detected")
    print(f"CPU: {machine.cpu_model()}, {os.cpu_count()} CPUs; SIMD: {simd}")
    for label, n, duration in (("lanes", args.systems, 0.05), ("scalar", 1, 2.0)):
        rates: dict[str, list[float]] = {k: [] for k in LAWS}
        for _ in range(args.rounds):
            for name, opts in LAWS.items():
                rates[name].append(rate(n, opts, duration))
        base = np.array(rates["constant h0"])
        for name, r in rates.items():
            r_ = np.array(r)
            ratio = r_ / base
            print(f"{label:6s} {name:20s} {np.median(r_):12.4g} wire-steps/s  ratio to constant h0 "
                  f"{np.median(ratio):.3f} (min {np.min(ratio):.3f}, max {np.max(ratio):.3f})")


if __name__ == "__main__":
    main()
