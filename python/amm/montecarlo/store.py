"""Results on disk: Parquet chunks written atomically, a manifest, resume, the final files.

Layout of a study directory::

    manifest.json                       study fingerprint, chunk size, every finished chunk
    chunks/<strategy>-<start>.parquet    one per (strategy, chunk), written to a temporary name,
                                        fsynced and renamed into place
    results/<strategy>.parquet          all samples of a strategy in sample order (after the run)

A chunk counts as done only when it is in the manifest and its file has the recorded SHA-256;
the manifest itself is replaced atomically after every chunk. Resuming recomputes exactly the
missing chunks; since every chunk is deterministic, the final files are byte-identical to those of
an uninterrupted run.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigError

MANIFEST = "manifest.json"
#: Rows per row group of the final files (fixed, so the bytes do not depend on the chunk size).
ROW_GROUP = 65536


def to_table(cols: Mapping[str, Any]) -> Any:
    """A `pyarrow.Table` from the runner's columns, with fixed types."""
    import pyarrow as pa

    arrays: dict[str, Any] = {}
    for k, v in cols.items():
        if k in ("stroke_per_cycle", "residual_strain_per_cycle"):
            arrays[k] = pa.array([np.asarray(r, dtype=np.float64) for r in v], type=pa.list_(pa.float64()))
        elif k == "wire_status":
            arrays[k] = pa.array([np.asarray(r, dtype=np.uint8) for r in v], type=pa.list_(pa.uint8()))
        else:
            arrays[k] = pa.array(np.asarray(v))
    return pa.table(arrays)


def _write_atomic_bytes(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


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
    """A study directory: records chunks as they finish, knows which are missing."""

    def __init__(self, directory: str | Path, fingerprint: str, chunk_size: int, samples: int,
                 strategies: list[str], overwrite: bool = False):
        self.dir = Path(directory)
        (self.dir / "chunks").mkdir(parents=True, exist_ok=True)
        (self.dir / "results").mkdir(exist_ok=True)
        for stale in self.dir.glob("**/.*.tmp*"):
            stale.unlink()
        self.manifest: dict[str, Any] = {"fingerprint": fingerprint, "chunk_size": chunk_size,
                                         "samples": samples, "strategies": strategies, "chunks": {}}
        path = self.dir / MANIFEST
        if path.exists() and not overwrite:
            old = json.loads(path.read_text())
            if old.get("fingerprint") != fingerprint or old.get("samples") != samples:
                raise ConfigError(f"{path}: a different study was run in this directory "
                                  "(use --overwrite or another --out)")
            self.manifest["chunk_size"] = int(old["chunk_size"])  # resume keeps the original chunks
            for key, rec in old.get("chunks", {}).items():
                f = self.dir / rec["file"]
                if f.exists() and sha256_file(f) == rec["sha256"]:
                    self.manifest["chunks"][key] = rec
        elif overwrite:
            for f in (self.dir / "chunks").glob("*.parquet"):
                f.unlink()
        self._save()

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
        _write_atomic_bytes(self.dir / rel, data)
        self.manifest["chunks"][self.key(strategy, start)] = {
            "file": rel, "start": start, "stop": stop, "rows": stop - start,
            "sha256": hashlib.sha256(data).hexdigest()}
        self._save()

    def _save(self) -> None:
        m = dict(self.manifest)
        m["chunks"] = dict(sorted(m["chunks"].items()))
        _write_atomic_bytes(self.dir / MANIFEST, (json.dumps(m, indent=1, sort_keys=True) + "\n").encode())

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
            _write_atomic_bytes(path, _table_bytes(table))
            out[s] = path
        return out


def load_results(directory: str | Path) -> dict[str, Any]:
    """The final per-strategy tables of a finished study, as pandas DataFrames, in study order."""
    import pyarrow.parquet as pq

    d = Path(directory)
    m = json.loads((d / MANIFEST).read_text())
    return {s: pq.read_table(d / "results" / f"{s}.parquet").to_pandas() for s in m["strategies"]}
