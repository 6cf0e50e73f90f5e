"""The results table on disk: rows written in chunks as they come, one file at the end.

While a sweep runs, every ``chunk`` rows (or every ``flush_seconds``) go to a new file
``results.parts/part-NNNNNN.parquet``, written atomically;
[`ResultStore.finish`][slipwalk.sweep.store.ResultStore.finish] merges what ``results.parquet``
already held with every part into a new ``results.parquet``, sorted by point, and removes the parts.
So a sweep that is interrupted, even killed, loses at most the rows not yet flushed, and memory
holds one chunk of rows, not the sweep.
"""

from __future__ import annotations

import io
import shutil
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..errors import OutputError, ParameterError, SlipwalkError
from ..output import write_bytes
from .columns import METRICS, POINT_COLUMNS, STATUS_COLUMNS, STEADY, TIMING

RESULTS = "results.parquet"
PARTS = "results.parts"


def _arrow():
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError as exc:
        raise SlipwalkError(
            "sweep results are Parquet files: pip install 'slipwalk[sweep]' (pyarrow)"
        ) from exc
    return pa, pq


class ResultStore:
    """Rows of one sweep folder: appended in chunks, merged into ``results.parquet``.

    Args:
        out: the sweep's folder (exists).
        axes: the swept columns, in order (they follow ``point``).
        chunk: rows per part file.
        flush_seconds: [s] a part is also written when its oldest row is this old.
    """

    def __init__(
        self, out: Path, axes: Sequence[str], chunk: int = 1000, flush_seconds: float = 60.0
    ) -> None:
        self.out = Path(out)
        self.axes = tuple(axes)
        self.chunk = chunk
        self.flush_seconds = flush_seconds
        self._rows: list[dict[str, Any]] = []
        self._since = time.monotonic()
        self._parts = self.out / PARTS
        self._next = 1 + max(
            (int(f.stem.removeprefix("part-")) for f in self._files() if f.parent == self._parts),
            default=-1,
        )

    @property
    def path(self) -> Path:
        return self.out / RESULTS

    def done(self) -> set[int]:
        """The points already written (in ``results.parquet`` or a part)."""
        _, pq = _arrow()
        done: set[int] = set()
        for f in self._files():
            done.update(pq.read_table(f, columns=["point"]).column("point").to_pylist())
        return done

    def add(self, row: dict[str, Any]) -> None:
        """Keep ``row``; write a part when the chunk is full or old."""
        if not self._rows:
            self._since = time.monotonic()
        self._rows.append(row)
        if len(self._rows) >= self.chunk or time.monotonic() - self._since > self.flush_seconds:
            self.flush()

    def flush(self) -> None:
        """Write the rows kept so far as a new part file."""
        if not self._rows:
            return
        self._parts.mkdir(exist_ok=True)
        self._write(self._parts / f"part-{self._next:06d}.parquet", self._table(self._rows))
        self._next += 1
        self._rows = []

    def finish(self) -> Path:
        """Flush, then merge ``results.parquet`` and the parts into ``results.parquet``
        (sorted by point) and remove the parts."""
        pa, pq = _arrow()
        self.flush()
        files = self._files()
        if not files:
            self._write(self.path, self._table([]))
            return self.path
        tables = [pq.read_table(f) for f in files]
        merged = pa.concat_tables(tables, promote_options="default").sort_by("point")
        self._write(self.path, merged.select(self._order(merged.column_names)))
        shutil.rmtree(self._parts, ignore_errors=True)
        return self.path

    def clear(self) -> None:
        """Remove this store's files (a new sweep over an old folder, ``--force``)."""
        self.path.unlink(missing_ok=True)
        shutil.rmtree(self._parts, ignore_errors=True)
        self._next = 0

    def _files(self) -> list[Path]:
        parts = sorted(self._parts.glob("part-[0-9]*.parquet")) if self._parts.is_dir() else []
        return ([self.path] if self.path.is_file() else []) + parts

    def _order(self, names: Sequence[str]) -> list[str]:
        known = [c.name for c in (*POINT_COLUMNS,)] + list(self.axes)
        known += [c.name for c in (*STATUS_COLUMNS, *METRICS, *STEADY)]
        tail = [c.name for c in TIMING]
        extra = [n for n in names if n not in known and n not in tail]
        return [n for n in known if n in names] + extra + [n for n in tail if n in names]

    def _table(self, rows: list[dict[str, Any]]):
        """Rows as an Arrow table with the documented types (counts int64, null on a
        failed point; other metrics float64), swept columns typed from their values."""
        pa, _ = _arrow()
        names = self._order(list(dict.fromkeys(k for r in rows for k in r)) or self._defaults())
        ints = {c.name for c in (*POINT_COLUMNS, *METRICS) if c.integer}
        floats = {c.name for c in (*METRICS, *STEADY, *TIMING) if not c.integer}
        strings = {c.name for c in STATUS_COLUMNS}
        arrays = []
        for n in names:
            col = [r.get(n) for r in rows]
            kind = (
                pa.int64()
                if n in ints
                else pa.float64()
                if n in floats
                else pa.string()
                if n in strings
                else None
            )
            try:
                arrays.append(pa.array(col, type=kind))
            except (pa.ArrowInvalid, pa.ArrowTypeError):  # mixed values in a swept column
                arrays.append(pa.array([None if v is None else str(v) for v in col]))
        return pa.table(arrays, names=names)

    def _defaults(self) -> list[str]:
        return [c.name for c in (*POINT_COLUMNS, *STATUS_COLUMNS)] + list(self.axes)

    def _write(self, path: Path, table) -> None:
        _, pq = _arrow()
        buf = io.BytesIO()
        pq.write_table(table, buf)
        try:
            write_bytes(path, buf.getvalue())
        except OSError as exc:
            raise OutputError(f"{path}: cannot write it ({exc.strerror})") from exc


def status_counts(path: str | Path) -> dict[str, int]:
    """Rows written, failed and degraded in a results file."""
    _, pq = _arrow()
    status = pq.read_table(path, columns=["status"]).column("status").to_pylist()
    return {
        "written": len(status),
        "failed": status.count("failed"),
        "degraded": status.count("degraded"),
    }


def require() -> None:
    """Raise the error that names the ``sweep`` extra if pyarrow or pandas (the results
    table) is missing: called before a sweep writes anything."""
    _arrow()
    _pandas()


def _pandas():
    try:
        import pandas as pd
    except ImportError as exc:
        raise SlipwalkError(
            "reading sweep results needs pandas: pip install 'slipwalk[sweep]'"
        ) from exc
    return pd


def read(path: str | Path):
    """A sweep's results as a pandas DataFrame: ``results.parquet``, or its folder."""
    pd = _pandas()
    p = Path(path)
    if p.is_dir():
        p = p / RESULTS
    if not p.is_file():
        raise ParameterError(
            "results",
            str(path),
            f"a {RESULTS} or a sweep's folder holding one (a sweep writes DIR/{RESULTS})",
        )
    _arrow()
    return pd.read_parquet(p)


__all__ = ["PARTS", "RESULTS", "ResultStore", "read", "require", "status_counts"]
