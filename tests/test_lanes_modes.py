"""Every mode in the lanes gives the bits of the scalar path at every instruction set: the adaptive
solver (each lane its own system, time and step; lanes that finish are refilled), and fixed-step
RK4 with resolved PWM, a joint, a prescribed load and a prescribed temperature (each lane at its
own time); for
``constitutive="brinson"`` too, whose adaptive and resolved-PWM calls run in lanes of their own.
The scalar path is the environment variable ``AMM_LANES=off``; the level is ``AMM_SIMD`` (read
once per process, so every run is its own process)."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from pathlib import Path

import pytest

#: 13 systems of two SDSs of 4 wires (lanes of 8: one full group and one part-filled, refilled as
#: systems finish), scattered drives and load scales, heated, cooled and partly re-heated.
WORKLOAD = """
import hashlib, sys
import numpy as np
import amm
n = 13
mode = sys.argv[1]
loads = {
    "spring": amm.Load.bias_spring(500.0, preload=1.0),
    "joint": amm.Load.joint(moment_arm=0.01, inertia=2e-4, damping=5e-3, tendon_stiffness=2e4,
                            tendon_preload=2.0, gravity_torque=0.02, load_torque=0.01),
    "prescribed": amm.Load.prescribed([0.0, 0.2, 0.45, 0.7], [0.0, 1.5e-3, 2.5e-3, 0.5e-3]),
}
mode, held = mode.removesuffix("+held"), mode.endswith("+held")
law, load, method, pwm = mode.split("-") if mode.count("-") == 3 else ["liang_rogers", *mode.split("-")]
bank = amm.WireBank(amm.WireParams.table_a1(), n, sds_per_chain=2, channels_per_sds=4,
                    load=loads[load], load_scale=0.7 + 0.6 * ((np.arange(n) * 7) % n) / n,
                    constitutive=law)
channels = bank.channel_resistance.shape[1]
i = np.arange(n * channels).reshape(n, channels)
current = 0.7 + 0.5 * ((i * 5) % 11) / 11
duty = 0.5 + 0.5 * ((i * 3) % 7) / 7
solver = {"method": "adaptive"} if method == "adaptive" else {"dt": 1e-4}
drive = {"pwm": "resolved", "pwm_period": 2e-3} if pwm == "resolved" else {}
wires = bank.temperature.shape[1]
# Held (the chamber's ramps): targets scattered from 40 to 95 C, through the bands and back.
w = np.arange(n * wires).reshape(n, wires)
targets = [40.0 + 55.0 * ((w * k) % 13) / 12 for k in (5, 3, 7, 2)]
steps = 0
for k, (gain, seconds) in enumerate(((1.0, 0.3), (0.0, 0.25), (0.8, 0.2), (0.4, 0.15))):
    chamber = {"temperature": targets[k]} if held else {}
    bank.advance(seconds, current=gain * current, duty=duty, threads=1, **solver, **drive, **chamber)
    steps = steps + bank.steps
    if held:
        # A system that ran to the end stands at its targets, exactly.
        ok = bank.status == 0
        assert ok.any() and (bank.temperature[ok] == targets[k][ok]).all()
parts = [bank.temperature, bank.martensite_fraction, bank.strain, bank.stress, bank.energy_electrical,
         bank.energy_latent, bank.energy_lost, bank.peak_temperature, bank.displacement, bank.force,
         bank.angle, bank.time, steps.astype(float), bank.status.astype(float)]
digest = hashlib.sha256(b"".join(np.ascontiguousarray(p).tobytes() for p in parts)).hexdigest()
print(digest, float(bank.martensite_fraction.min()), int(steps.min()), int(steps.max()))
"""

MODES = ("spring-adaptive-averaged", "spring-adaptive-resolved", "joint-adaptive-averaged",
         "prescribed-adaptive-resolved", "spring-rk4-resolved", "joint-rk4-averaged",
         "joint-rk4-resolved", "prescribed-rk4-averaged", "brinson-spring-adaptive-resolved",
         "brinson-joint-adaptive-averaged", "brinson-joint-rk4-resolved",
         # A prescribed temperature (each system on its own ramps): lock-step-able RK4 too.
         "spring-rk4-averaged+held", "joint-adaptive-averaged+held", "prescribed-rk4-resolved+held",
         "brinson-spring-rk4-averaged+held", "brinson-joint-adaptive-averaged+held")

#: CPU flags (as /proc/cpuinfo names them) each level needs.
LEVELS = {
    "sse2": ("sse2",),
    "avx2": ("avx2", "fma"),
    "avx512": ("avx2", "fma", "avx512f", "avx512dq", "avx512vl", "avx512bw"),
}

pytestmark = pytest.mark.skipif(
    platform.machine() != "x86_64" or not Path("/proc/cpuinfo").exists(),
    reason="instruction-set levels are x86-64 (Linux /proc/cpuinfo)",
)


def _supported() -> list[str]:
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("flags"):
            flags = set(line.split(":", 1)[1].split())
            return [name for name, need in LEVELS.items() if all(f in flags for f in need)]
    return ["sse2"]


def _run(mode: str, level: str | None, lanes: bool) -> list[str]:
    env = {k: v for k, v in os.environ.items() if k not in ("AMM_SIMD", "AMM_LANES")}
    if level is not None:
        env["AMM_SIMD"] = level
    if not lanes:
        env["AMM_LANES"] = "off"
    done = subprocess.run([sys.executable, "-c", WORKLOAD, mode], env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout.split()


@pytest.mark.parametrize("mode", MODES)
def test_lanes_give_the_scalar_bits_at_every_level(mode: str) -> None:
    scalar = _run(mode, None, lanes=False)
    digest, xi_min, fewest, most = scalar
    assert float(xi_min) < 0.9, "the workload must transform the wires"
    if "adaptive" in mode:
        # Systems need different numbers of steps: lanes retire and are refilled at different passes.
        assert int(fewest) < int(most)
    for level in _supported():
        lanes = _run(mode, level, lanes=True)[0]
        assert lanes == digest, f"{mode}: lanes at {level} differ from the scalar path"
