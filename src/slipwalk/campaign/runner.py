"""What every seeded campaign shares: its work on any number of workers, gathered in order,
and a journal that lets an interrupted campaign resume.

A campaign is a list of independent items (episodes, or blocks of them). [`ordered`][slipwalk.campaign.runner.ordered]
runs a top-level function on each, here, on local processes or on a Dask cluster, and
yields the results in item order whatever order the workers finish in, so a table
gathered from them is the same on one worker or many. [`Journal`][slipwalk.campaign.runner.Journal]
appends each finished record to a JSON-lines file as it comes; a campaign that was
interrupted reads it back and runs only what is missing.
"""

from __future__ import annotations

import importlib.util
import json
import os
import traceback
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any, TypeVar, cast

from ..errors import OutputError, SolveError
from ..output import json_safe

T = TypeVar("T")
R = TypeVar("R")


def ordered(
    fn: Callable[[T], R],
    items: Iterable[T],
    *,
    workers: int | None = 1,
    scheduler: str | None = None,
) -> Iterator[tuple[int, R]]:
    """``(index, fn(item))`` for every item, in item order.

    Args:
        fn: a picklable top-level function of one item; it should not raise (a campaign
            records an episode's exception in its result): an exception stops the run.
        items: the work, read once.
        workers: processes; 1 runs here, None every core this process may use (its
            CPU affinity, as the sweep executor counts them).
        scheduler: the address of a Dask scheduler (its workers do the work).
    """
    items = list(items)
    if workers == 1 and scheduler is None:
        out: Iterator[tuple[int, Any]] = ((i, fn(it)) for i, it in enumerate(items))
    elif scheduler is None and importlib.util.find_spec("distributed") is None:
        out = _local(fn, items, workers)  # without the sweep extra (Dask): local processes
    else:
        from ..sweep.executor import map_unordered

        out = map_unordered(fn, items, workers=workers, scheduler=scheduler, progress=False)
    pending: dict[int, Any] = {}
    nxt = 0
    for i, r in out:
        pending[i] = r
        while nxt in pending:  # in item order, whatever order the workers finish
            yield nxt, cast(R, pending.pop(nxt))
            nxt += 1


def _local(fn: Callable, items: list, workers: int | None) -> Iterator[tuple[int, Any]]:
    """``(index, fn(item))`` from a pool of local processes, at most a few tasks ahead of
    the consumer (memory flat)."""
    import concurrent.futures as cf
    import multiprocessing

    from ..sweep.executor import default_workers

    n = workers or default_workers()
    ctx = multiprocessing.get_context("spawn")  # no fork of a threaded parent
    pool = cf.ProcessPoolExecutor(n, mp_context=ctx)
    try:
        todo = iter(enumerate(items))
        running: dict[cf.Future, int] = {}
        for i, item in todo:
            running[pool.submit(fn, item)] = i
            if len(running) >= 4 * n:
                break
        while running:
            done, _ = cf.wait(running, return_when=cf.FIRST_COMPLETED)
            for f in done:
                yield running.pop(f), f.result()
                nxt = next(todo, None)
                if nxt is not None:
                    running[pool.submit(fn, nxt[1])] = nxt[0]
    finally:  # also on Ctrl-C or an abandoned generator: nothing left queued
        pool.shutdown(wait=True, cancel_futures=True)


def recorded(exc: Exception) -> tuple[str, str]:
    """How a campaign records an episode's exception: ``(error, kind)``, kind ``"solve"``
    for a [`SolveError`][slipwalk.errors.SolveError] (no plan), else ``"unhandled"`` with
    the file and line it was raised at; the message on one line."""
    text = " ".join(str(exc).split())
    if isinstance(exc, SolveError):
        return f"SolveError: {text}", "solve"
    tb = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
    where = f" at {tb.filename.rsplit('/', 1)[-1]}:{tb.lineno}" if tb else ""
    return f"{type(exc).__name__}: {text}{where}", "unhandled"


class Journal:
    """A campaign's finished records, one JSON line each, beside its results file.

    The first line is the campaign's description (``head``); every later line one record
    with an integer ``"index"``. A line cut short by an interruption is ignored when the
    journal is read back.

    Args:
        path: the journal file.
        head: what the campaign is (plain data): resuming needs the same.
    """

    def __init__(self, path: str | Path, head: dict[str, Any]) -> None:
        self.path = Path(path)
        self.head = json_safe(head)
        self._file: Any = None

    def read(self) -> dict[int, dict[str, Any]]:
        """The records kept so far, by index; refuses a journal of another campaign."""
        if not self.path.exists():
            return {}
        lines = self.path.read_text(encoding="utf-8").splitlines()
        try:
            head = json.loads(lines[0]) if lines else None
        except json.JSONDecodeError:
            head = None
        if head != self.head:
            raise OutputError(
                f"{self.path}: holds another campaign (its first line differs from this one's "
                "options); pass --force to start again"
            )
        out: dict[int, dict[str, Any]] = {}
        for line in lines[1:]:
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                continue  # the last line, cut short by the interruption
            out[int(record["index"])] = record
        return out

    def open(self, keep: bool) -> None:
        """Start appending (``keep``: after the records already there; else anew)."""
        fresh = not keep or not self.path.exists()
        cut = False  # the last line was cut short: the next record starts on a new line
        if not fresh and self.path.stat().st_size > 0:
            with open(self.path, "rb") as f:
                f.seek(-1, os.SEEK_END)
                cut = f.read(1) != b"\n"
        self._file = open(self.path, "w" if fresh else "a", encoding="utf-8")  # noqa: SIM115
        if fresh:
            self._write(self.head)
        elif cut:
            self._file.write("\n")

    def add(self, record: dict[str, Any]) -> None:
        """Append one record (flushed: an interruption loses at most the one in progress)."""
        self._write(record)

    def _write(self, obj: Any) -> None:
        self._file.write(json.dumps(json_safe(obj), allow_nan=False) + "\n")
        self._file.flush()

    def close(self, remove: bool = False) -> None:
        """Stop appending; ``remove``: the journal is done with (its records are in the
        results file)."""
        if self._file is not None:
            self._file.close()
            self._file = None
        if remove:
            self.path.unlink(missing_ok=True)


__all__ = ["Journal", "ordered", "recorded"]
