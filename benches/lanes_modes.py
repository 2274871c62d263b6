"""Wire-steps per CPU-second of every bare-wire mode, through the lanes and on the scalar path
(``AMM_LANES=off``), interleaved in the same run (each run its own process: the switch is read
once), one thread.

Workload: the paper's SDS (8 wires against a 500 N/m bias spring, or two such chains on a joint,
or a prescribed contraction), 256 systems with scattered currents about 1.2 A and duties 0.4-0.9,
heated for 0.2 s then cooled for 0.1 s. A wire-step is one wire of one system advanced by one
accepted step (RK4: dt = 1e-4 s; adaptive: rtol = atol = 1e-6).

    python -m benches.lanes_modes [--repeats 5] [--systems 256]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys

from amm.machine import cpu_model

RUN = """
import sys, time
import numpy as np
import amm
mode, n = sys.argv[1], int(sys.argv[2])
load_name, method, pwm = mode.split("-")
loads = {
    "spring": amm.Load.bias_spring(500.0),
    "joint": amm.Load.joint(moment_arm=0.01, inertia=2e-4, damping=5e-3, tendon_stiffness=2e4,
                            tendon_preload=2.0, gravity_torque=0.02, load_torque=0.01),
    "prescribed": amm.Load.prescribed([0.0, 0.1, 0.3], [0.0, 2e-3, 1e-3]),
}
bank = amm.WireBank(amm.WireParams.table_a1(), n, channels_per_sds=8, load=loads[load_name])
channels = bank.channel_resistance.shape[1]
i = np.arange(n * channels).reshape(n, channels)
current = 1.2 * (0.9 + 0.2 * ((i * 5) % 11) / 11)
duty = 0.4 + 0.5 * ((i * 3) % 7) / 7
solver = {"method": "adaptive"} if method == "adaptive" else {"dt": 1e-4}
drive = {"pwm": "resolved", "pwm_period": 2e-3} if pwm == "resolved" else {}
wire_steps, cpu = 0, 0.0
for gain, seconds in ((1.0, 0.2), (0.0, 0.1)):
    t0 = time.process_time()
    bank.advance(seconds, current=gain * current, duty=duty, threads=1, **solver, **drive)
    cpu += time.process_time() - t0
    wire_steps += int(bank.steps.sum()) * bank.temperature.shape[1]
print(wire_steps / cpu)
"""

MODES = ("spring-rk4-averaged", "spring-rk4-resolved", "joint-rk4-averaged", "prescribed-rk4-averaged",
         "spring-adaptive-averaged", "spring-adaptive-resolved", "joint-adaptive-averaged",
         "prescribed-adaptive-averaged")


def rate(mode: str, systems: int, lanes: bool) -> float:
    env = {k: v for k, v in os.environ.items() if k != "AMM_LANES"}
    if not lanes:
        env["AMM_LANES"] = "off"
    done = subprocess.run([sys.executable, "-c", RUN, mode, str(systems)], env=env, capture_output=True,
                          text=True, check=True, timeout=1800)
    return float(done.stdout.split()[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--systems", type=int, default=256)
    ap.add_argument("--modes", nargs="*", default=list(MODES))
    args = ap.parse_args()
    rates: dict[tuple[str, bool], list[float]] = {(m, on): [] for m in args.modes for on in (True, False)}
    for _ in range(args.repeats):  # interleaved: every configuration sees the same load
        for m in args.modes:
            for on in (True, False):
                rates[(m, on)].append(rate(m, args.systems, on))
    level = os.environ.get("AMM_SIMD", "(widest)")
    print(f"CPU: {cpu_model()}; load average {os.getloadavg()[0]:.1f}; AMM_SIMD={level}")
    print("| mode | lanes, wire-steps/CPU-s | scalar path | lanes / scalar |\n|---|---:|---:|---:|")
    for m in args.modes:
        on, off = statistics.median(rates[(m, True)]), statistics.median(rates[(m, False)])
        print(f"| {m} | {on:.3g} | {off:.3g} | {on / off:.2f}x |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
