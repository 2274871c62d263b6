"""A sheathed bank through the lane kernel gives the bits of each system in a bank of its own (never in
a lane group) at every instruction set and on 1 and 2 threads: with the cast's own ``outer_h`` and
with natural convection and radiation from its free surface (a coefficient per wire and coupling
interval, computed by each lane as by the system alone). A sheathed ``brinson`` bank (one system at
a time, in blocks spread over the threads) gives each system's bits alone on 1 and 2 threads. The level is
``AMM_SIMD`` (read once per process, so every run is its own process)."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from pathlib import Path

import pytest

#: 13 systems of the paper's SDS (8 wires, a 4-shell cast; lanes of 8: one full group and five
#: systems alone, lanes of 4: three groups and one alone), scattered wire diameters, drives and load
#: scales, heated, cooled and re-heated.
WORKLOAD = """
import hashlib, sys
import numpy as np
import amm
n = 13
cooling, law, threads = sys.argv[1], sys.argv[2], int(sys.argv[3])
surface = {"own": {}, "natural": {"convection": amm.Convection.natural("vertical"), "emissivity": 0.9}}
p = amm.WireParams.table_a1()

def run(which):
    which = np.asarray(which)
    wires = (which[:, None] * 8 + np.arange(8)).ravel()
    bank = amm.WireBank(p, len(which), channels_per_sds=8, load=amm.Load.bias_spring(500.0, preload=1.0),
                        load_scale=0.7 + 0.6 * ((which * 7) % n) / n,
                        overrides={"diameter": p.diameter * (1.0 + 0.01 * ((wires * 7) % 5))},
                        sheath=amm.Sheath.ecoflex_00_30(shells=4), constitutive=law, **surface[cooling])
    current = 1.1 + 0.4 * ((which[:, None] * 5) % 11) / 11
    duty = 0.6 + 0.4 * ((which[:, None] * 3) % 7) / 7
    steps = 0
    for gain, seconds in ((1.0, 0.08), (0.0, 0.05), (1.0, 0.1), (0.0, 0.2)):
        bank.advance(seconds, current=gain * current, duty=duty, dt=1e-4, threads=threads)
        steps = steps + bank.steps
    return [bank.temperature, bank.martensite_fraction, bank.strain, bank.stress, bank.energy_electrical,
            bank.energy_lost, bank.energy_latent, bank.peak_temperature, bank.sheath_temperature,
            bank.sheath_stored_heat, bank.displacement, bank.force, bank.time, steps.astype(float),
            bank.status.astype(float)]

if sys.argv[4] == "alone":  # every system in a bank of its own: never in a lane group
    each = [run([s]) for s in range(n)]
    parts = [np.concatenate([e[k] for e in each]) for k in range(len(each[0]))]
else:
    parts = run(np.arange(n))
digest = hashlib.sha256(b"".join(np.ascontiguousarray(x).tobytes() for x in parts)).hexdigest()
print(digest, float(parts[1].min()), float(parts[9].min()))
"""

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


def _run(cooling: str, law: str, threads: int, level: str | None) -> list[str]:
    """One bank of the 13 systems at `level`, or (None) each system alone."""
    env = {k: v for k, v in os.environ.items() if k != "AMM_SIMD"}
    if level is not None:
        env["AMM_SIMD"] = level
    how = "alone" if level is None else "bank"
    done = subprocess.run([sys.executable, "-c", WORKLOAD, cooling, law, str(threads), how], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout.split()


@pytest.mark.parametrize("cooling", ["own", "natural"])
def test_sheathed_lanes_give_the_bits_of_each_system_alone(cooling: str) -> None:
    digest, xi_min, cast_heat = _run(cooling, "liang_rogers", 1, None)
    assert float(xi_min) < 0.9, "the workload must transform the wires"
    assert float(cast_heat) > 0.0, "the cast must take heat"
    for level in _supported():
        for threads in (1, 2):
            lanes = _run(cooling, "liang_rogers", threads, level)[0]
            assert lanes == digest, f"{cooling}: {level}, {threads} threads differ from each system alone"


def test_the_convection_law_reaches_the_cast() -> None:
    assert _run("own", "liang_rogers", 1, None)[0] != _run("natural", "liang_rogers", 1, None)[0]


def test_sheathed_brinson_gives_the_bits_of_each_system_alone_on_any_thread_count() -> None:
    digest, xi_min, cast_heat = _run("natural", "brinson", 1, None)
    assert float(xi_min) < 0.9 and float(cast_heat) > 0.0
    for threads in (1, 2):
        assert _run("natural", "brinson", threads, _supported()[-1])[0] == digest, f"{threads} threads"
