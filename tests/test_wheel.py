"""Issue 7, item 8: the wheel as shipped. Build it with maturin, install it into a fresh virtual
environment with its dependencies, check `pip check` is clean, then install its `test` extras and
run the whole default suite (every test file but this one, with the project's pytest settings)
against the installed package, not the source tree. Slow (a release build): `pytest -m slow`."""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Test files that need the source tree (this one builds the wheel) and are not run against it.
SOURCE_ONLY = ("test_wheel.py",)

def _run(args: list[str | Path], cwd: Path, timeout: float = 1800, env: dict[str, str] | None = None) -> str:
    done = subprocess.run([str(a) for a in args], cwd=cwd, capture_output=True, text=True, timeout=timeout,
                          env=env)
    assert done.returncode == 0, f"{args}: {done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done.stdout


@pytest.mark.slow
def test_the_wheel_installs_into_a_fresh_venv_and_passes_the_suite(tmp_path: Path) -> None:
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

    _run([python, "-m", "pip", "install", "-q", f"{wheel}[test]"], cwd=tmp_path)
    assert "No broken requirements found" in _run([python, "-m", "pip", "check"], cwd=tmp_path)
    suite = tmp_path / "suite"
    (suite / "tests").mkdir(parents=True)
    copied = [t for t in sorted((ROOT / "tests").glob("*.py")) if t.name not in SOURCE_ONLY]
    for test in copied:
        shutil.copy(test, suite / "tests" / test.name)
    (suite / "tests" / "test_installed.py").write_text(INSTALLED, encoding="utf-8")
    (suite / "pytest.ini").write_text(_pytest_ini(), encoding="utf-8")
    env = {**os.environ, "AMM_WHEEL_VENV": str(venv.resolve())}
    report = _run([python, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests"], cwd=suite, timeout=3600,
                  env=env)
    summary = report.strip().splitlines()[-1]
    assert " passed" in summary and "failed" not in summary and "error" not in summary, report[-3000:]


#: Run inside the copied suite: the session imports amm from the venv, not the source tree.
INSTALLED = """
import os
from pathlib import Path

import amm


def test_the_session_imports_the_installed_wheel():
    assert Path(amm.__file__).resolve().is_relative_to(os.environ["AMM_WHEEL_VENV"]), amm.__file__
"""


def _pytest_ini() -> str:
    """The project's `[tool.pytest.ini_options]` (markers, warnings as errors, `-m "not slow"`) as
    a pytest.ini, without the source tree's `testpaths`."""
    import tomllib

    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    options = project["tool"]["pytest"]["ini_options"]
    lines = ["[pytest]"]
    for key, value in options.items():
        if key == "testpaths":
            continue
        if key == "addopts":  # one shell-quoted line ("-m" "not slow")
            lines.append(f"addopts = {shlex.join(value)}")
        elif isinstance(value, list):
            lines.append(f"{key} =")
            lines += [f"    {v}" for v in value]
        else:
            lines.append(f"{key} = {str(value).lower() if isinstance(value, bool) else value}")
    return "\n".join(lines) + "\n"
