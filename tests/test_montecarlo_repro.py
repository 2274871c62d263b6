"""Reproducibility: the same seed gives bit-identical results whatever the chunk size, the
thread count or the number of Dask workers; a study killed with SIGKILL resumes to the same bytes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from _mc_helpers import small_study_dict, small_study_toml
from amm.montecarlo import Study, run_chunk, run_study


def _bytes(run_dir: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted((run_dir / "results").glob("*.parquet"))}


@pytest.fixture(scope="module")
def study() -> Study:
    return Study.from_dict(small_study_dict(samples=10, cycles=2))


@pytest.fixture(scope="module")
def reference(study, tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("ref")
    run_study(study, d, progress=False, report=False, chunk_size=5)
    return d


def test_chunk_sizes_give_identical_results(study, reference, tmp_path):
    for cs in (1, 3, 10):
        d = tmp_path / f"cs{cs}"
        run_study(study, d, progress=False, report=False, chunk_size=cs)
        assert _bytes(d) == _bytes(reference), f"chunk size {cs}"
        assert len(json.loads((d / "manifest.json").read_text())["chunks"]) == 2 * -(-10 // cs)


def _table_bytes(t) -> bytes:
    import pyarrow as pa

    sink = pa.BufferOutputStream()
    pq.write_table(t, sink)
    return bytes(sink.getvalue().to_pybytes())


@pytest.mark.parametrize("strategy", ["open_loop", "self_sensing"])
def test_one_and_two_threads_identical(study, strategy):
    a = run_chunk(study, strategy, 2, 8, threads=1)
    b = run_chunk(study, strategy, 2, 8, threads=2)
    assert _table_bytes(a) == _table_bytes(b)  # bitwise, NaN included


def test_chunk_rows_are_the_samples(study, reference):
    t = pq.read_table(reference / "results" / "open_loop.parquet").to_pandas()
    np.testing.assert_array_equal(t["sample"], np.arange(10))
    one = run_chunk(study, "open_loop", 7, 8).to_pandas()
    row = t[t["sample"] == 7].reset_index(drop=True)
    for col in ("peak_temperature", "stroke_first", "damage", "in_diameter"):
        assert one[col][0] == row[col][0]


@pytest.mark.parametrize(("workers", "processes"), [(1, False), (2, True)])
def test_dask_local_cluster_matches_single_process(study, reference, tmp_path, workers, processes):
    """A LocalCluster on tcp loopback: one in-process worker, two worker processes."""
    pytest.importorskip("distributed")
    d = tmp_path / f"dask{workers}"
    run_study(study, d, scheduler="local", workers=workers, processes=processes, progress=False,
              report=False, chunk_size=3)
    assert _bytes(d) == _bytes(reference)
    m = json.loads((d / "manifest.json").read_text())
    assert sorted(c["start"] for c in m["chunks"].values()) == sorted(2 * [0, 3, 6, 9])


def test_kill_and_resume_is_byte_identical(reference, tmp_path):
    """The module's study written as TOML, in chunks of one sample, killed after 3 chunks and
    resumed: the bytes of the uninterrupted run (`reference`, chunks of 5; chunk sizes give the
    same bytes: test_chunk_sizes_give_identical_results)."""
    toml = tmp_path / "study.toml"
    toml.write_text(small_study_toml(samples=10, cycles=2, chunk_size=1))
    run = tmp_path / "run"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    killed_with = None
    for _attempt in range(3):
        proc = subprocess.Popen([sys.executable, "-m", "amm.montecarlo", str(toml), "--out", str(run),
                                 "--no-progress", "--no-report", "--threads", "1"], env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + 120
        manifest = run / "manifest.json"
        done = 0
        while time.monotonic() < deadline and proc.poll() is None:
            if manifest.exists():
                try:
                    done = len(json.loads(manifest.read_text())["chunks"])
                except (json.JSONDecodeError, KeyError):
                    done = 0
                if done >= 3:
                    break
            time.sleep(0.02)
        if proc.poll() is None:
            proc.send_signal(signal.SIGKILL)
            proc.wait()
            killed_with = done
            break
        proc.wait()
    assert killed_with is not None, "the study finished before it could be killed"
    assert not (run / "results" / "open_loop.parquet").exists()
    res = run_study(Study.from_toml(toml), run, progress=False, report=False)
    assert 0 < res.computed_chunks < 20
    assert _bytes(run) == _bytes(reference)
    m = json.loads((run / "manifest.json").read_text())
    assert sum(c["rows"] for c in m["chunks"].values()) == 20  # every sample exactly once
    assert not list(run.glob("**/.*.tmp*"))


def test_resume_refuses_a_different_study(study, tmp_path):
    run_study(study, tmp_path, progress=False, report=False, max_chunks=1)
    other = Study.from_dict(small_study_dict(samples=10, cycles=3))
    from amm.errors import ConfigError

    with pytest.raises(ConfigError, match="different study"):
        run_study(other, tmp_path, progress=False, report=False)


def test_partial_run_then_resume(study, reference, tmp_path):
    r1 = run_study(study, tmp_path, progress=False, report=False, max_chunks=2, chunk_size=2)
    assert r1.results == {} and r1.computed_chunks == 2
    r2 = run_study(study, tmp_path, progress=False, report=False, chunk_size=7)  # ignored on resume
    assert r2.computed_chunks == 8
    assert _bytes(tmp_path) == _bytes(reference)
