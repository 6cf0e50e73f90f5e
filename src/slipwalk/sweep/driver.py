"""A whole sweep: check every point, run the ones not done, write the folder.

The folder holds ``results.parquet`` (one row per point, see [`.columns`][slipwalk.sweep.columns]),
``sweep.json`` (the resolved spec, the package version, the state: ``running``,
``interrupted`` or ``complete``) and the figures the spec's ``[[plot]]`` tables ask for.
It is written in place, not staged: an interrupted sweep keeps every row it wrote, and
``resume=True`` runs only the points missing from it.
"""

from __future__ import annotations

import datetime
import functools
import itertools
import json
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import solvers
from .._version import __version__
from ..errors import OutputError, ParameterError
from ..output import json_safe, prepare_dir, write_json
from ..progress import note
from .executor import (
    ItemFailed,
    check_scheduler,
    default_workers,
    distributed_installed,
    map_unordered,
    require_distributed,
)
from .runner import cell, failed_row, run_point
from .spec import SweepSpec
from .store import ResultStore, require, status_counts

SPEC_FILE = "sweep.json"
PROBE = 2  # points run here first when workers=None, to time one
AUTO_SERIAL_S = 10.0  # [s] less serial work than this stays in this process (no cluster)


@dataclass
class SweepResult:
    """What a call of [`run`][slipwalk.sweep.driver.run] did.

    Attributes:
        out: the sweep's folder; results: its ``results.parquet``.
        points: points in the sweep; ran: points run by this call (the others were
            already written); failed, degraded: among all written rows.
        elapsed_s: [s] this call's running time (checks included); complete: every
            point is written.
        where: ``"this process"``, ``"N local workers"`` or the scheduler's address.
        figures: the figures drawn (paths).
    """

    out: Path
    results: Path
    points: int
    ran: int
    failed: int
    degraded: int
    elapsed_s: float
    complete: bool
    where: str
    figures: list[Path] = field(default_factory=list)

    @property
    def rate(self) -> float:
        """[points/s] of this call."""
        return self.ran / self.elapsed_s if self.elapsed_s > 0 else float("nan")


class _Pending:
    """The point ids not yet written, in order, without listing them all at once."""

    def __init__(self, total: int, done: set[int]) -> None:
        self.total, self.done = total, done
        self._len = total - sum(1 for p in done if 0 <= p < total)

    def __len__(self) -> int:
        return self._len

    def __iter__(self) -> Iterator[int]:
        return (p for p in range(self.total) if p not in self.done)


def run(
    spec: SweepSpec,
    out: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    force: bool = False,
    progress: bool | None = None,
    chunk: int = 1000,
    plots: bool = True,
) -> SweepResult:
    """Run every point of ``spec`` into the folder ``out``.

    Args:
        spec: the sweep ([`slipwalk.sweep.load`][slipwalk.sweep.load]).
        out: its folder: new or empty; a non-empty one needs ``resume`` or ``force``.
        workers: how many local processes run the points
            ([`executor.map_unordered`][slipwalk.sweep.executor.map_unordered]); None uses this
            machine's cores, or this process alone when the sweep would take less than
            `AUTO_SERIAL_S` seconds serially (timed on its first two points) and a cluster's
            start-up would not pay off.
        scheduler: address of a running Dask scheduler to send the points to.
        resume: skip the points already in ``out`` (the spec must resolve as before).
        force: start again in a folder that holds an earlier sweep (its results go).
        progress: bars for the checks and the points (done, failed, rate, ETA).
        chunk: rows per part file written while the sweep runs.
        plots: draw the figures of the spec's ``[[plot]]`` tables at the end.

    Returns:
        A [`SweepResult`][slipwalk.sweep.driver.SweepResult]. A point that fails is a row with
        status ``failed``; it does not stop the others.

    Raises:
        SweepError: a point's scenario is invalid (before anything runs).
        OutputError: ``out`` holds other work, or resume finds another sweep there.
        ExecutorError: ``scheduler`` cannot be reached or has no worker.
    """
    started = time.perf_counter()
    solvers.get(spec.solver)
    if resume and force:
        raise ParameterError("resume", True, "resume or force, not both")
    require()  # the results table's libraries: a missing extra leaves nothing behind
    if scheduler is not None or (workers or 1) > 1:
        require_distributed()
    elif workers is None and not distributed_installed():
        workers = 1  # the sweep runs here; a cluster is only a speed-up
    spec.check(progress)
    if scheduler is not None:
        check_scheduler(scheduler)  # before anything is written
    out = Path(out)
    resolved = json.loads(json.dumps(json_safe(spec.to_dict())))  # as sweep.json reads back
    if resume:
        _check_resume(out, resolved)
    else:
        _fresh(out, force)
    store = ResultStore(out, spec.axes, chunk=chunk)
    done = store.done() if resume else set()
    info: dict[str, Any] = {
        "slipwalk_version": __version__,
        "spec": resolved,
        "state": "running",
        "started": _now(),
    }
    write_json(out / SPEC_FILE, info)
    if resume:
        note(f"resuming: {len(done)} of {len(spec)} points already written")
    ran = 0
    where = scheduler or ""
    try:
        if workers is None and scheduler is None:
            workers, probed = _choose_workers(spec, _Pending(len(spec), done), store)
            done |= probed
            ran += len(probed)
        where = where or ("this process" if workers == 1 else f"{workers} local workers")
        pending = _Pending(len(spec), done)
        results = map_unordered(
            functools.partial(run_point, spec),
            pending,
            workers=workers,
            scheduler=scheduler,
            progress=progress,
            desc="sweep",
            on_error="yield",
            failed=lambda row: isinstance(row, ItemFailed) or row["status"] == "failed",
        )
        for index, row in results:
            if isinstance(row, ItemFailed):  # the point took its worker down
                row = _lost(spec, pending, index, row)
            store.add(row)
            ran += 1
    finally:
        path = store.finish()
        counts = status_counts(path)
        complete = counts["written"] == len(spec)  # also when stopped after the last row
        info.update(
            state="complete" if complete else "interrupted",
            where=where,
            finished=_now(),
            elapsed_s=time.perf_counter() - started,
            written=counts["written"],
            failed=counts["failed"],
            degraded=counts["degraded"],
        )
        write_json(out / SPEC_FILE, info)
    figures = _plots(spec, out, path) if plots and spec.plots else []
    return SweepResult(
        out=out,
        results=path,
        points=len(spec),
        ran=ran,
        failed=counts["failed"],
        degraded=counts["degraded"],
        elapsed_s=time.perf_counter() - started,
        complete=complete,
        where=where,
        figures=figures,
    )


def _choose_workers(spec: SweepSpec, pending: _Pending, store: ResultStore) -> tuple[int, set[int]]:
    """Workers for ``workers=None``: this machine's cores, unless the sweep is too short
    for a cluster to pay off. The first `PROBE` points run here to tell (their
    rows are kept); a cluster starts if the rest would take over `AUTO_SERIAL_S`."""
    cores = default_workers()
    if cores == 1 or len(pending) <= PROBE:
        return 1, set()
    probed, times = set(), []
    for point in itertools.islice(pending, PROBE):
        row = run_point(spec, point)
        store.add(row)
        probed.add(point)
        times.append(row["point_time_s"])
    rest = len(pending) - len(probed)
    if min(times) * rest < AUTO_SERIAL_S:
        return 1, probed
    return min(cores, rest), probed


def _lost(spec: SweepSpec, pending: _Pending, index: int, failure: ItemFailed) -> dict[str, Any]:
    """The row of the ``index``-th pending point, lost with its worker."""
    point = next(p for i, p in enumerate(pending) if i == index)
    row = {"point": point, **{k: cell(v) for k, v in spec.values(point).items()}}
    row.update(failed_row(failure.error))
    return row


def _now() -> str:
    return datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")


def _fresh(out: Path, force: bool) -> None:
    """``out`` ready for a new sweep: new, empty, or (force) an earlier sweep's files gone."""
    if out.is_dir() and (out / SPEC_FILE).is_file() and not force:
        raise OutputError(
            f"--out {out}: holds a sweep already; pass --resume to finish it or --force "
            "to start again (its results are replaced)"
        )
    prepare_dir(out, force)
    ResultStore(out, ()).clear()


def _check_resume(out: Path, resolved: dict[str, Any]) -> None:
    path = out / SPEC_FILE
    if not path.is_file():
        raise OutputError(f"--out {out}: no {SPEC_FILE} there: nothing to resume")
    try:
        before = json.loads(path.read_text(encoding="utf-8"))["spec"]
    except (OSError, ValueError, KeyError) as exc:
        raise OutputError(f"{path}: not a sweep's {SPEC_FILE} ({exc})") from exc
    # where the file is and its description do not change the points
    changed = sorted(
        k
        for k in set(before) | set(resolved)
        if k not in ("source", "description") and before.get(k) != resolved.get(k)
    )
    if changed:
        raise OutputError(
            f"--out {out}: the sweep there was made from another spec (differs in "
            f"{', '.join(changed)}); resume needs the same spec, or pass --force to start again"
        )


def _plots(spec: SweepSpec, out: Path, results: Path) -> list[Path]:
    from .figures import draw

    return [p for plot in spec.plots for p in draw(results, plot, out / plot.name)]


__all__ = ["SPEC_FILE", "SweepResult", "run"]
