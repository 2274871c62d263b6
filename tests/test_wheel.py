"""Issue 7, item 8: the wheel as shipped. Build it with maturin, install it into a fresh virtual
environment with its dependencies, check `pip check` is clean and the installed package (not the
source tree) passes a smoke subset of the suite. Slow (a release build): `pytest -m slow`."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Test files run against the installed wheel: they use only the public API and numpy/hypothesis.
SMOKE_TESTS = ("test_reliability_panics.py", "test_reliability_objects.py", "test_solver_failures.py",
               "test_bad_input.py")


def _run(args: list[str | Path], cwd: Path, timeout: float = 1800, env: dict[str, str] | None = None) -> str:
    done = subprocess.run([str(a) for a in args], cwd=cwd, capture_output=True, text=True, timeout=timeout,
                          env=env)
    assert done.returncode == 0, f"{args}: {done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done.stdout


@pytest.mark.slow
def test_the_wheel_installs_into_a_fresh_venv_and_passes_a_smoke_suite(tmp_path: Path) -> None:
    maturin = shutil.which("maturin")
    if maturin is None:
        pytest.skip("maturin is not installed")
    dist = tmp_path / "dist"
    # A target directory of its own: `pip install -e .` runs by others must not swap files under it.
    env = {**os.environ, "CARGO_TARGET_DIR": str(ROOT / "target" / "wheel-test")}
    _run([maturin, "build", "--release", "-o", dist], cwd=ROOT, env=env)
    (wheel,) = dist.glob("amm-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    for required in ("amm/__init__.py", "amm/errors.py", "amm/simulate.py", "amm/py.typed"):
        assert required in names, f"{required} missing from {wheel.name}"
    assert any(n.startswith("amm/_core") and n.endswith((".so", ".pyd")) for n in names)
    assert not any(n.startswith("tests/") for n in names)

    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", venv], cwd=tmp_path)
    python = venv / "bin" / "python"
    _run([python, "-m", "pip", "install", "-q", wheel, "numpy"], cwd=tmp_path)
    assert "No broken requirements found" in _run([python, "-m", "pip", "check"], cwd=tmp_path)

    where = _run([python, "-c", "import amm, sys; print(amm.__file__); print(amm.__version__)"], cwd=tmp_path)
    location, version = where.split()
    assert Path(location).is_relative_to(venv), f"imported {location}, not the installed wheel"
    assert version == "0.1.0"

    _run([python, "-m", "pip", "install", "-q", "pytest", "hypothesis"], cwd=tmp_path)
    assert "No broken requirements found" in _run([python, "-m", "pip", "check"], cwd=tmp_path)
    tests = tmp_path / "smoke"
    tests.mkdir()
    for name in SMOKE_TESTS:
        shutil.copy(ROOT / "tests" / name, tests / name)
    report = _run([python, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-W", "error", tests],
                  cwd=tmp_path)
    assert " passed" in report and "failed" not in report
