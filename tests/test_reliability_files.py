"""Files that are not ours stay untouched; our own outputs are whole, locked and verifiable.

The study store is driven directly with small tables (no simulation), so these run in well under
a second each."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from amm.errors import ConfigError, ParameterError
from amm.files import FolderLock, check_file_stem, read_input_text, remove_stale_temporaries, write_atomic
from amm.montecarlo.store import ChunkStore, load_results

pa = pytest.importorskip("pyarrow")


def _table(start: int, stop: int) -> object:
    return pa.table({"sample": np.arange(start, stop), "peak_temperature": np.linspace(50, 90, stop - start)})


def _finished(directory: Path, fingerprint: str, strategies: list[str], samples: int = 4) -> None:
    with ChunkStore(directory, fingerprint, 2, samples, strategies) as store:
        for s, a, b in store.missing():
            store.write_chunk(s, a, b, _table(a, b))
        store.finalize()
        (directory / "summary.json").write_text("{}\n")


def test_only_our_own_temporaries_are_removed(tmp_path: Path) -> None:
    users = [
        tmp_path / ".notes.tmp1",
        tmp_path / "chunks" / ".draft.tmp99",
        tmp_path / "mine" / ".x.1.amm-tmp",
    ]
    ours = [tmp_path / ".manifest.json.4242.amm-tmp", tmp_path / "chunks" / ".a-000000000.parquet.7.amm-tmp"]
    for p in users + ours:
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text("keep" if p in users else "stale")
    ChunkStore(tmp_path, "f", 2, 4, ["a"]).close()
    assert all(p.read_text() == "keep" for p in users), "a file of the user's was deleted"
    assert not any(p.exists() for p in ours), "a stale temporary of amm's survived"


def test_remove_stale_temporaries_is_not_recursive(tmp_path: Path) -> None:
    nested = tmp_path / "sub" / ".a.1.amm-tmp"
    nested.parent.mkdir()
    nested.write_text("x")
    assert remove_stale_temporaries(tmp_path) == []
    assert nested.exists()


def test_overwrite_with_another_study_removes_the_old_outputs_only(tmp_path: Path) -> None:
    _finished(tmp_path, "old", ["open_loop", "old_only"])
    assert set(load_results(tmp_path)) == {"open_loop", "old_only"}
    user_file = tmp_path / "results" / "my_notes.txt"
    user_file.write_text("mine")
    with ChunkStore(tmp_path, "new", 2, 4, ["open_loop"], overwrite=True):
        pass
    assert not (tmp_path / "results" / "old_only.parquet").exists()
    assert not (tmp_path / "results" / "open_loop.parquet").exists()
    assert not (tmp_path / "summary.json").exists()
    assert not list((tmp_path / "chunks").glob("*.parquet"))
    assert user_file.read_text() == "mine"
    with pytest.raises(ConfigError, match="has not finished"):
        load_results(tmp_path)  # never the old study's files as the new one's


def test_results_replaced_behind_the_store_are_refused(tmp_path: Path) -> None:
    _finished(tmp_path, "f", ["a"])
    path = tmp_path / "results" / "a.parquet"
    path.write_bytes(path.read_bytes() + b"\0")
    with pytest.raises(ConfigError, match="no verified results"):
        load_results(tmp_path)


def test_resume_refuses_a_different_study(tmp_path: Path) -> None:
    _finished(tmp_path, "old", ["a"])
    with pytest.raises(ConfigError, match="different study"):
        ChunkStore(tmp_path, "new", 2, 4, ["a"])


@pytest.mark.parametrize("name", ["../../x", "a/b", ".hidden", "", "..", "x" * 200])
def test_names_that_become_paths_are_validated(tmp_path: Path, name: str) -> None:
    with pytest.raises(ConfigError, match="strategy name") as info:
        ChunkStore(tmp_path / "s", "f", 2, 4, [name])
    assert info.value.key == "strategy" and info.value.value == name
    assert not (tmp_path.parent / "x").exists()
    assert check_file_stem("strategy", "pd_hold-2.v1") == "pd_hold-2.v1"


@pytest.mark.parametrize("damage", [b"", b'{"fingerprint": "f", "chu', b"[1, 2]", b"\xff\xfe"])
def test_a_damaged_manifest_is_a_clear_error_and_overwrite_recovers(tmp_path: Path, damage: bytes) -> None:
    _finished(tmp_path, "f", ["a"])
    (tmp_path / "manifest.json").write_bytes(damage)
    with pytest.raises(ConfigError, match=r"damaged.*--overwrite"):
        ChunkStore(tmp_path, "f", 2, 4, ["a"])
    with ChunkStore(tmp_path, "f", 2, 4, ["a"], overwrite=True) as store:
        assert len(store.missing()) == 2
    assert not (tmp_path / "results" / "a.parquet").exists()


def test_a_second_run_on_the_same_folder_is_refused_while_the_first_holds_it(tmp_path: Path) -> None:
    with ChunkStore(tmp_path, "f", 2, 4, ["a"]):
        with pytest.raises(ConfigError, match=rf"in use by another amm montecarlo run \(pid {os.getpid()}\)"):
            ChunkStore(tmp_path, "f", 2, 4, ["a"])
    ChunkStore(tmp_path, "f", 2, 4, ["a"]).close()  # released: usable again


def test_a_killed_holder_releases_the_lock(tmp_path: Path) -> None:
    code = (
        "import sys, time; from amm.files import FolderLock; FolderLock(sys.argv[1]).acquire(); "
        "print('locked', flush=True); time.sleep(60)"
    )
    with subprocess.Popen(
        [sys.executable, "-c", code, str(tmp_path)], stdout=subprocess.PIPE, text=True
    ) as proc:
        try:
            assert proc.stdout is not None and proc.stdout.readline().strip() == "locked"
            with pytest.raises(ConfigError, match="in use"):
                FolderLock(tmp_path).acquire()
        finally:
            proc.kill()
    FolderLock(tmp_path).acquire().release()


def test_write_atomic_leaves_the_old_file_when_writing_fails(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "summary.json"
    target.write_text("old")

    def broken_fsync(fd: int) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", broken_fsync)
    with pytest.raises(OSError, match="No space"):
        write_atomic(target, b"new")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]  # no temporary left behind


def test_inputs_that_are_not_regular_files_or_too_large_are_refused(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    for path in (fifo, Path("/dev/zero"), tmp_path):
        with pytest.raises(ConfigError, match="not a regular file") as info:
            read_input_text(path)
        assert info.value.file == str(path)
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * 2000)
    with pytest.raises(ConfigError, match="at most 1000"):
        read_input_text(big, max_bytes=1000)
    with pytest.raises(ConfigError, match="no such file"):
        read_input_text(tmp_path / "missing.toml")
    (tmp_path / "bin.toml").write_bytes(b"a = 1\n\xff")
    with pytest.raises(ConfigError, match="not UTF-8"):
        read_input_text(tmp_path / "bin.toml")
    (tmp_path / "ok.toml").write_text("a = 1\n")
    assert read_input_text(tmp_path / "ok.toml") == "a = 1\n"


@pytest.mark.parametrize("loader", ["scenario", "study"])
@pytest.mark.parametrize("kind", ["fifo", "device", "huge"])
def test_the_loaders_refuse_inputs_that_would_never_end(tmp_path: Path, loader: str, kind: str) -> None:
    from amm.config import load_config
    from amm.montecarlo.study import Study

    if kind == "fifo":
        path = tmp_path / "in.toml"
        os.mkfifo(path)
    elif kind == "device":
        path = Path("/dev/zero")
    else:
        path = tmp_path / "in.toml"
        with open(path, "wb") as f:
            f.truncate(2**30)  # sparse: 1 GiB of zeros without the disk space
    load = load_config if loader == "scenario" else Study.from_toml
    with pytest.raises(ConfigError, match=r"not a regular file|bytes") as info:
        load(path)
    assert info.value.file == str(path)


@pytest.mark.parametrize(
    "flag,value",
    [
        ("--samples", "0"),
        ("--chunk-size", "0"),
        ("--workers", "0"),
        ("--max-chunks", "-1"),
        ("--cycles", "0"),
        ("--threads", "0"),
        ("--samples", "ten"),
    ],
)
def test_montecarlo_cli_numbers_are_validated(
    flag: str, value: str, capsys: pytest.CaptureFixture[str]
) -> None:
    from amm.montecarlo.cli import main

    with pytest.raises(SystemExit) as info:
        main(["quick_pulse_vs_self_sensing", flag, value])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert flag in err and value in err


def test_run_study_validates_its_counts(tmp_path: Path) -> None:
    from amm.montecarlo.cli import example_studies
    from amm.montecarlo.run import run_study
    from amm.montecarlo.study import Study

    study = Study.from_toml(example_studies()["quick_pulse_vs_self_sensing"])
    for kwargs in (
        {"chunk_size": 0},
        {"max_chunks": -1},
        {"workers": 0},
        {"threads": 0},
        {"chunk_size": 2.5},
    ):
        with pytest.raises(ParameterError) as info:
            run_study(study, tmp_path, progress=False, **kwargs)  # type: ignore[arg-type]
        assert info.value.field == next(iter(kwargs))
    assert not any(tmp_path.iterdir()), "a refused run must not create files"


def test_manifest_records_the_results_it_wrote(tmp_path: Path) -> None:
    _finished(tmp_path, "f", ["a", "b"])
    m = json.loads((tmp_path / "manifest.json").read_text())
    assert set(m["results"]) == {"a", "b"} and all(len(h) == 64 for h in m["results"].values())


def test_a_simulate_run_that_dies_writing_leaves_no_stale_summary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from amm.config import load_config, run_config

    cfg = load_config("fig04_bearing_12N")
    run_config(cfg, tmp_path, plot=False)
    old_trace = (tmp_path / "trace.csv").read_bytes()
    assert (tmp_path / "summary.json").exists()

    def full_disk(fd: int) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", full_disk)
    with pytest.raises(OSError, match="No space"):
        run_config(cfg, tmp_path, plot=False)
    assert not (tmp_path / "summary.json").exists(), "an old summary beside a new run's files"
    assert (tmp_path / "trace.csv").read_bytes() == old_trace  # whole, never truncated
    assert sorted(p.name for p in tmp_path.iterdir()) == ["trace.csv"]


@pytest.mark.parametrize("old_writer", [{"amm": "0.0.9", "results_format": "0" * 64}, None])
def test_a_study_started_by_another_version_is_not_resumed(tmp_path: Path, old_writer: object) -> None:
    from amm.montecarlo.store import writer

    with ChunkStore(tmp_path, "f", 2, 4, ["a"]) as store:
        store.write_chunk("a", 0, 2, _table(0, 2))  # half done, then "upgraded"
    path = tmp_path / "manifest.json"
    m = json.loads(path.read_text())
    assert m["writer"] == writer() and len(m["writer"]["results_format"]) == 64
    if old_writer is None:
        del m["writer"]
    else:
        m["writer"] = old_writer
    path.write_text(json.dumps(m))
    with pytest.raises(ConfigError, match="mix the two versions") as info:
        ChunkStore(tmp_path, "f", 2, 4, ["a"])
    assert ("0.0.9" in str(info.value)) == (old_writer is not None)
    unchanged = json.loads(path.read_text()).get("writer") == m.get("writer")
    assert unchanged, "a refused resume leaves the folder as it was"
    with ChunkStore(tmp_path, "f", 2, 4, ["a"], overwrite=True) as store:
        assert store.missing() == [("a", 0, 2), ("a", 2, 4)]


def test_the_results_format_follows_the_columns(monkeypatch: pytest.MonkeyPatch) -> None:
    from amm.montecarlo import runner
    from amm.montecarlo.store import writer

    before = writer()["results_format"]
    monkeypatch.setitem(runner.UNITS, "a_new_column", "1")
    assert writer()["results_format"] != before
