"""Issue 7, item 1, the static half: clippy's `unwrap_used`, `expect_used`, `panic` and
`indexing_slicing` are denied in the binding crate (the dynamic half, a panic injected in a rayon
worker, is test_reliability_panics.py)."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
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
