"""Results on disk: Parquet chunks written atomically, a manifest, resume, the final files.

Layout of a study directory::

    manifest.json                       study fingerprint, the writer (amm version, results
                                        format), chunk size, every finished chunk
    chunks/<strategy>-<start>.parquet    one per (strategy, chunk), written to a temporary name,
                                        fsynced and renamed into place
    results/<strategy>.parquet          all samples of a strategy in sample order (after the run)

A chunk counts as done only when it is in the manifest and its file has the recorded SHA-256;
the manifest itself is replaced atomically after every chunk. Resuming recomputes exactly the
missing chunks; since every chunk is deterministic, the final files are byte-identical to those of
an uninterrupted run. A study is resumed only by the amm version and results format that
started it: chunks of two versions would mix two versions' physics and columns in one file.
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..files import FolderLock, check_file_stem, remove_stale_temporaries, write_atomic

MANIFEST = "manifest.json"
#: Files a finished study writes into its folder beside `results/` and its report (which the
#: manifest lists under "outputs"); `--overwrite` removes them.
FINAL_FILES = ("summary.json",)
_CHUNK_FILE = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.\-]*-\d{9}\.parquet$")
#: Rows per row group of the final files (fixed, so the bytes do not depend on the chunk size).
ROW_GROUP = 65536


def to_table(cols: Mapping[str, Any]) -> Any:
    """A `pyarrow.Table` from the runner's columns, with fixed types and each field's unit as
    its metadata `unit` (`amm.montecarlo.runner.column_unit`)."""
    import pyarrow as pa

    from .runner import column_unit

    arrays: dict[str, Any] = {}
    for k, v in cols.items():
        if k in ("stroke_per_cycle", "residual_strain_per_cycle"):
            arrays[k] = pa.array([np.asarray(r, dtype=np.float64) for r in v], type=pa.list_(pa.float64()))
        elif k == "wire_status":
            arrays[k] = pa.array([np.asarray(r, dtype=np.uint8) for r in v], type=pa.list_(pa.uint8()))
        else:
            arrays[k] = pa.array(np.asarray(v))
    fields = [pa.field(k, a.type, metadata={"unit": column_unit(k)}) for k, a in arrays.items()]
    return pa.table(list(arrays.values()), schema=pa.schema(fields))


def writer() -> dict[str, str]:
    """Who writes a study's chunks: the amm version and a digest of the results format (every
    output column with its unit). Resume refuses a folder another writer started."""
    from .. import __version__
    from .runner import UNITS

    columns = json.dumps(sorted(UNITS.items())).encode()
    return {"amm": __version__, "results_format": hashlib.sha256(columns).hexdigest()}


def _table_bytes(table: Any) -> bytes:
    import pyarrow as pa
    import pyarrow.parquet as pq

    sink = pa.BufferOutputStream()
    pq.write_table(table, sink, row_group_size=ROW_GROUP, compression="zstd", write_statistics=True)
    return bytes(sink.getvalue().to_pybytes())


def sha256_file(path: Path) -> str:
    """SHA-256 of a file."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


class ChunkStore:
    """A study directory: records chunks as they finish, knows which are missing.

    It holds the folder's lock from construction to `close()` (or the end of a `with` block), so
    two runs never write into one folder. It only ever deletes what it wrote: its own temporary
    files, and with `overwrite=True` the files the old manifest lists plus the final files of
    the old study's strategies."""

    def __init__(self, directory: str | Path, fingerprint: str, chunk_size: int, samples: int,
                 strategies: list[str], overwrite: bool = False):
        self.dir = Path(directory)
        for s in strategies:
            check_file_stem("strategy", s)
        self.dir.mkdir(parents=True, exist_ok=True)
        self._lock = FolderLock(self.dir, "montecarlo run").acquire()
        try:
            self._open(fingerprint, chunk_size, samples, strategies, overwrite)
        except BaseException:
            self.close()
            raise

    def _open(self, fingerprint: str, chunk_size: int, samples: int, strategies: list[str],
              overwrite: bool) -> None:
        (self.dir / "chunks").mkdir(exist_ok=True)
        (self.dir / "results").mkdir(exist_ok=True)
        for folder in (self.dir, self.dir / "chunks", self.dir / "results"):
            remove_stale_temporaries(folder)
        self.manifest: dict[str, Any] = {"fingerprint": fingerprint, "writer": writer(),
                                         "chunk_size": chunk_size, "samples": samples,
                                         "strategies": strategies, "chunks": {}}
        path = self.dir / MANIFEST
        if path.exists() and overwrite:
            try:
                old_or_none: dict[str, Any] | None = read_manifest(self.dir)
            except ConfigError:
                old_or_none = None  # damaged: remove what carries the store's own names
            self._remove_outputs(old_or_none)
        elif path.exists():
            old = read_manifest(self.dir)
            if old.get("fingerprint") != fingerprint or old.get("samples") != samples:
                raise ConfigError(f"{path}: a different study was run in this directory "
                                  "(use --overwrite or another --out)", file=str(path))
            self._check_writer(path, old.get("writer"))
            self.manifest["chunk_size"] = int(old["chunk_size"])  # resume keeps the original chunks
            if isinstance(old.get("outputs"), list):
                self.manifest["outputs"] = old["outputs"]
            for key, rec in old.get("chunks", {}).items():
                f = self.dir / rec["file"]
                if f.exists() and sha256_file(f) == rec["sha256"]:
                    self.manifest["chunks"][key] = rec
        self._save()

    def _check_writer(self, path: Path, old: object) -> None:
        new = self.manifest["writer"]
        if old == new:
            return
        if isinstance(old, dict):
            was = f"amm {old.get('amm')} (results format {str(old.get('results_format'))[:12]})"
        else:
            was = "an amm that did not record its version"
        raise ConfigError(
            f"{path}: this study was started by {was}; this is amm {new['amm']} (results format "
            f"{new['results_format'][:12]}), and resuming would mix the two versions' results in one "
            "file: finish it with the version that started it, or start again with --overwrite "
            "(or another --out)", file=str(path))

    def _remove_outputs(self, old: dict[str, Any] | None) -> None:
        """Delete the outputs of the study this folder held: the chunks its manifest lists, its
        strategies' final files, its summary and report; with a damaged manifest, the files that
        carry the store's own names. Nothing else in the folder is touched."""
        chunk_files: set[Path] = set()
        strategies: set[str] = set()
        if old is not None:
            for rec in old.get("chunks", {}).values():
                rel = Path(str(rec.get("file", "")))
                if rel.parent == Path("chunks") and _CHUNK_FILE.match(rel.name):
                    chunk_files.add(self.dir / rel)
            strategies = {s for s in old.get("strategies", []) if isinstance(s, str)}
            for rel_name in old.get("outputs", []):
                rel = Path(str(rel_name))
                if not rel.is_absolute() and ".." not in rel.parts:
                    chunk_files.add(self.dir / rel)
        else:
            chunk_files = {p for p in (self.dir / "chunks").glob("*.parquet") if _CHUNK_FILE.match(p.name)}
            strategies = {p.stem for p in (self.dir / "results").glob("*.parquet")}
        results = {self.dir / "results" / f"{s}.parquet" for s in strategies if _safe_stem(s)}
        for f in sorted(chunk_files | results) + [self.dir / name for name in FINAL_FILES]:
            if f.is_file() and not f.is_symlink():
                f.unlink()
        (self.dir / MANIFEST).unlink(missing_ok=True)

    def record_outputs(self, paths: list[Path]) -> None:
        """Remember further files this study wrote (its report), so `--overwrite` removes them."""
        rel = sorted({str(Path(p).resolve().relative_to(self.dir.resolve())) for p in paths})
        self.manifest["outputs"] = rel
        self._save()

    def close(self) -> None:
        """Release the folder's lock (idempotent)."""
        self._lock.release()

    def __enter__(self) -> ChunkStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def chunk_size(self) -> int:
        """Samples per chunk (the original one on resume)."""
        return int(self.manifest["chunk_size"])

    def chunks(self) -> list[tuple[str, int, int]]:
        """Every `(strategy, start, stop)` of the study."""
        n, c = int(self.manifest["samples"]), self.chunk_size
        return [(s, a, min(a + c, n)) for s in self.manifest["strategies"] for a in range(0, n, c)]

    @staticmethod
    def key(strategy: str, start: int) -> str:
        """Manifest key of a chunk."""
        return f"{strategy}/{start:09d}"

    def missing(self) -> list[tuple[str, int, int]]:
        """Chunks not yet done."""
        return [c for c in self.chunks() if self.key(c[0], c[1]) not in self.manifest["chunks"]]

    def write_chunk(self, strategy: str, start: int, stop: int, table: Any) -> None:
        """Write one chunk atomically and record it."""
        if table.num_rows != stop - start:
            raise RuntimeError(f"chunk {strategy}/{start}: {table.num_rows} rows, expected {stop - start}")
        rel = f"chunks/{strategy}-{start:09d}.parquet"
        data = _table_bytes(table)
        write_atomic(self.dir / rel, data)
        self.manifest["chunks"][self.key(strategy, start)] = {
            "file": rel, "start": start, "stop": stop, "rows": stop - start,
            "sha256": hashlib.sha256(data).hexdigest()}
        self._save()

    def _save(self) -> None:
        m = dict(self.manifest)
        m["chunks"] = dict(sorted(m["chunks"].items()))
        write_atomic(self.dir / MANIFEST, (json.dumps(m, indent=1, sort_keys=True) + "\n").encode())

    def finalize(self) -> dict[str, Path]:
        """Concatenate every strategy's chunks in sample order into `results/<strategy>.parquet`,
        checking that every sample appears exactly once."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        if self.missing():
            raise RuntimeError(f"study incomplete: {len(self.missing())} chunks missing")
        out: dict[str, Path] = {}
        n = int(self.manifest["samples"])
        for s in self.manifest["strategies"]:
            recs = sorted((r for k, r in self.manifest["chunks"].items() if k.split("/")[0] == s),
                          key=lambda r: r["start"])
            table = pa.concat_tables([pq.read_table(self.dir / r["file"]) for r in recs]).combine_chunks()
            idx = table.column("sample").to_numpy()
            if len(idx) != n or not np.array_equal(idx, np.arange(n)):
                raise RuntimeError(f"strategy {s}: samples not accounted for exactly once")
            path = self.dir / "results" / f"{s}.parquet"
            data = _table_bytes(table)
            write_atomic(path, data)
            out[s] = path
            self.manifest.setdefault("results", {})[s] = hashlib.sha256(data).hexdigest()
        self._save()
        return out


def _safe_stem(name: str) -> bool:
    try:
        check_file_stem("strategy", name)
    except ConfigError:
        return False
    return True


def read_manifest(directory: str | Path) -> dict[str, Any]:
    """The manifest of a study directory. A damaged one is a `ConfigError` that says what to do."""
    path = Path(directory) / MANIFEST
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if not isinstance(data, dict) or not isinstance(data.get("chunks", {}), dict):
            raise ValueError("not a manifest object")
    except (ValueError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: the study manifest is damaged ({exc}); the study cannot be "
                          "resumed from it: run again with --overwrite to start it anew",
                          file=str(path)) from None
    return data


def load_results(directory: str | Path) -> dict[str, Any]:
    """The final per-strategy tables of a finished study, as pandas DataFrames, in study order.

    Refuses a study that has not finished (or whose result files are not the ones its run
    wrote), so stale files of an earlier study are never returned as this one's."""
    import pyarrow.parquet as pq

    d = Path(directory)
    m = read_manifest(d)
    written = m.get("results", {})
    out = {}
    for s in m["strategies"]:
        path = d / "results" / f"{s}.parquet"
        if s not in written or not path.is_file() or sha256_file(path) != written[s]:
            raise ConfigError(f"{d}: the study has not finished (no verified results for strategy "
                              f"{s!r}); run it again to complete it", file=str(d / MANIFEST))
        out[s] = pq.read_table(path).to_pandas()
    return out
