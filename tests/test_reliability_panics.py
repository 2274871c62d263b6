"""Issue 7, item 1: no panic reaches Python as a crash or as pyo3's `PanicException` (a
`BaseException`): a fault injected inside a rayon worker arrives as `amm.errors.AmmError`, and the
same interpreter then runs a normal simulation."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import amm
import numpy as np
import pytest
from amm import _core

P = amm.WireParams.table_a1()


def test_panic_in_a_rayon_worker_is_an_amm_error_and_the_interpreter_carries_on() -> None:
    with pytest.raises(amm.AmmError, match=r"internal error.*injected fault") as info:
        _core._panic_in_worker_for_tests()
    assert isinstance(info.value, Exception)  # catchable by `except Exception`, unlike PanicException
    assert not isinstance(info.value, amm.ParameterError)
    # The rayon pool survives the panic: a parallel bank integrates and agrees with a serial one.
    parallel = amm.WireBank(P, 64, channels_per_sds=2)
    serial = parallel.copy()
    parallel.advance(0.05, current=0.3, dt=1e-4)
    serial.advance(0.05, current=0.3, dt=1e-4, threads=1)
    np.testing.assert_array_equal(parallel.temperature, serial.temperature)
    trace = amm.simulate(P, duration=0.02, current=0.3, record_every=5e-3)
    assert trace.status == 0
    assert trace.temperature[-1, 0] > P.ambient_temperature


def test_repeated_panics_do_not_poison_anything() -> None:
    for _ in range(5):
        with pytest.raises(amm.AmmError):
            _core._panic_in_worker_for_tests()
    bank = amm.WireBank(P, 8)
    bank.advance(0.01, current=0.2, threads=2)
    assert (bank.status == 0).all()


def test_a_fresh_interpreter_survives_the_panic_and_exits_cleanly() -> None:
    """In a subprocess, so that an abort (the failure this guards against) cannot take pytest down."""
    script = textwrap.dedent(
        """
        import amm
        from amm import _core
        try:
            _core._panic_in_worker_for_tests()
        except amm.AmmError as e:
            print("caught", type(e).__name__)
        t = amm.simulate(amm.WireParams.table_a1(), duration=0.01, current=0.2, record_every=5e-3)
        print("status", t.status)
        """
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["caught", "AmmError", "status", "0"]


ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
DENIED = ("unwrap_used", "expect_used", "panic", "indexing_slicing")


def test_the_binding_crate_denies_the_panicking_constructs() -> None:
    """Clippy's `unwrap_used`, `expect_used`, `panic` and `indexing_slicing` are denied in the
    binding crate, and no source file of it lifts them, except the one documented test hook."""
    import re
    import tomllib

    manifest = ROOT / "crates" / "sma_py" / "Cargo.toml"
    if not manifest.exists():
        pytest.skip("not a source checkout")
    lints = tomllib.loads(manifest.read_text(encoding="utf-8"))["lints"]["clippy"]
    for lint in DENIED:
        assert lints.get(lint) in ("deny", "forbid", {"level": "deny"}, {"level": "forbid"}), lint
    lifted = re.compile(r"#!?\[\s*(allow|expect|warn)\s*\(([^)]*)\)")
    exceptions = []
    for source in sorted((ROOT / "crates" / "sma_py" / "src").rglob("*.rs")):
        lines = source.read_text(encoding="utf-8").splitlines()
        for i, line in enumerate(lines):
            for match in lifted.finditer(line):
                names = {n.strip().removeprefix("clippy::") for n in match.group(2).split(",")}
                for lint in names & set(DENIED):
                    following = "\n".join(lines[i : i + 3])
                    exceptions.append((source.name, lint, "_panic_in_worker_for_tests" in following))
    assert exceptions == [("bank.rs", "panic", True)], exceptions


@pytest.mark.slow
def test_clippy_passes_on_the_binding_crate() -> None:
    """The lints above actually hold: `cargo clippy` on the binding crate (in a target directory
    of its own, so that no build of the installed module is disturbed)."""
    import os
    import shutil

    cargo = shutil.which("cargo")
    if cargo is None or not (ROOT / "crates" / "sma_py").exists():
        pytest.skip("cargo or the sources are not available")
    env = {**os.environ, "CARGO_TARGET_DIR": str(ROOT / "target" / "clippy-test")}
    done = subprocess.run([cargo, "clippy", "-p", "sma_py", "--all-targets", "--offline"], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=3600)
    assert done.returncode == 0, done.stderr[-4000:]
    for lint in DENIED:
        assert f"clippy::{lint}" not in done.stderr, done.stderr[-4000:]
