"""Run one function over many items, here or on a Dask cluster, results as they complete.

[`map_unordered`][slipwalk.sweep.executor.map_unordered] is the one entry point (sweeps and the
stress campaign use it):

* ``workers=1`` and no ``scheduler``: a plain loop in this process; Dask is not imported.
* ``workers=N > 1``: a local Dask distributed cluster of ``N`` worker processes with one
  thread each, started for the call and closed after it.
* ``scheduler="tcp://host:8786"``: the items go to a running Dask distributed cluster
  (started by ``dask scheduler`` / ``dask worker``, dask-jobqueue, the Dask Kubernetes
  operator, ...); the cluster is left running.

Where the items run changes nothing in what ``fn`` returns, provided ``fn`` depends on its
item only (no state carried between calls, every random draw seeded from the item).
"""

from __future__ import annotations

import contextlib
import itertools
import logging
import os
import pickle
import shlex
import shutil
import signal
import sys
import tempfile
import threading
import time
import uuid
from collections.abc import Callable, Iterable, Iterator, Sized
from dataclasses import dataclass
from typing import Any, TypeVar

from ..errors import ParameterError, SlipwalkError
from ..progress import bar

T = TypeVar("T")
R = TypeVar("R")

MIN_TASKS = 8  # tasks in flight on a cluster, at least; else 2 per worker thread
TASK_SECONDS = 0.25  # [s] aim of one task's work: items are grouped to amortise Dask's cost
MAX_CHUNK = 256  # items in one task, at most
CLOSE_TIMEOUT = 10.0  # [s] to shut a local cluster down before giving up on it


class ExecutorError(SlipwalkError):
    """The cluster could not be started or reached, or lost an item (a dead worker)."""


@dataclass(frozen=True)
class ItemFailed:
    """What ``on_error="yield"`` yields in place of the result of an item that failed.

    Attributes:
        error: ``"TypeName: message"`` of the exception ``fn`` raised, or of the cluster's
            ``KilledWorker`` when the item took its worker process down.
        worker_died: True when the item was lost with its worker, not raised by ``fn``.
    """

    error: str
    worker_died: bool = False


def default_workers() -> int:
    """The cores this process may use (its CPU affinity), at least 1."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # not on Linux
        return max(os.cpu_count() or 1, 1)


def map_unordered(
    fn: Callable[[T], R],
    items: Iterable[T],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool | None = None,
    desc: str = "",
    unit: str = "point",
    on_error: str = "raise",
    failed: Callable[[Any], bool] | None = None,
) -> Iterator[tuple[int, R | ItemFailed]]:
    """Yield ``(index, fn(item))`` for every item, in the order the items complete.

    Args:
        fn: a picklable top-level function (or a ``functools.partial`` of one) of one item.
        items: any iterable, read lazily: on a cluster, items go out in tasks of a few
            (grouped so that a task takes about `TASK_SECONDS`, which amortises
            Dask's per-task cost) and at most 2 tasks per worker thread are in flight, so
            10^5 items never sit in memory at once. Its ``len()``, if it has one, is the
            progress bar's total.
        workers: processes to use; ``None`` is
            [`default_workers`][slipwalk.sweep.executor.default_workers]. ``1`` runs in this process
            without Dask; ``> 1`` starts a local Dask cluster (processes, one thread each) for this
            call. Ignored with ``scheduler``.
        scheduler: address of a running Dask distributed scheduler to send the items to.
        progress: draw a bar (done, failed, rate, ETA) per
            [`slipwalk.progress.enabled`][slipwalk.progress.enabled].
        desc: the bar's label.
        unit: the bar's unit.
        on_error: what happens when ``fn`` raises or the item's worker dies:
            ``"raise"`` (default) stops, cancels the items not yet done and re-raises
            ``fn``'s exception (a dead worker raises
            [`ExecutorError`][slipwalk.sweep.executor.ExecutorError]); ``"yield"`` yields an
            [`ItemFailed`][slipwalk.sweep.executor.ItemFailed] for that item and goes on.
        failed: which results the bar counts as failed (default: the ItemFailed ones).

    Returns:
        An iterator of ``(index, result)``, ``index`` the item's position in ``items``.

    Raises:
        ExecutorError: the cluster cannot be started or reached, or (``on_error="raise"``)
            a worker died. A worker process that dies is replaced by the cluster, and the
            items it held are retried elsewhere; an item that kills
            ``distributed.scheduler.allowed-failures + 1`` workers (default 4) is lost.
        SlipwalkError: ``dask.distributed`` is not installed and ``workers > 1`` or
            ``scheduler`` was asked for.

    Stopping the iteration early (``break``, an exception, Ctrl-C) cancels every pending
    item and shuts a local cluster down, in about a second (at most about
    `CLOSE_TIMEOUT` seconds). A local cluster's worker processes ignore Ctrl-C,
    which this process handles; a Ctrl-C pressed while the cluster starts takes effect
    as soon as it is up.
    """
    if on_error not in ("raise", "yield"):
        raise ParameterError("on_error", on_error, "'raise' or 'yield'")
    if workers is None:
        workers = default_workers()
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError("workers", workers, "an integer >= 1")
    if scheduler is None and workers == 1:
        results = _serial(fn, items, on_error)
    else:
        results = _dask(_distributed(), fn, items, workers, scheduler, on_error)
    total = len(items) if isinstance(items, Sized) else None
    return _counted(results, bar(total, desc, unit=unit, progress=progress), failed)


def check_scheduler(address: str) -> int:
    """Connect to the Dask scheduler at ``address`` and count its worker threads.

    Raises:
        ExecutorError: it cannot be reached (10 s), or has no worker.
    """
    distributed = _distributed()
    try:
        with distributed.Client(address, set_as_default=False, timeout="10s") as client:
            threads = sum(client.nthreads().values())
    except (OSError, TimeoutError) as exc:
        raise ExecutorError(
            f"cannot reach the Dask scheduler at {address}: {_describe(exc)}"
        ) from exc
    if not threads:
        raise ExecutorError(f"the Dask scheduler at {address} has no worker yet")
    return threads


def _counted(results, b, failed) -> Iterator[tuple[int, Any]]:
    """``results`` passed through, counted on the bar ``b`` (closed at the end)."""
    is_failed = failed if failed is not None else (lambda r: isinstance(r, ItemFailed))
    with b:
        n_failed = 0
        for index, result in results:
            if is_failed(result):
                n_failed += 1
                b.set_postfix(failed=n_failed, refresh=False)
            b.update()
            yield index, result


def _serial(fn, items, on_error) -> Iterator[tuple[int, Any]]:
    for index, item in enumerate(items):
        try:
            result = fn(item)
        except Exception as exc:
            if on_error == "raise":
                raise
            result = ItemFailed(_describe(exc))
        yield index, result


def _describe(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {' '.join(str(exc).split())}"


def distributed_installed() -> bool:
    """Whether dask.distributed can be imported."""
    try:
        _distributed()
    except SlipwalkError:
        return False
    return True


def require_distributed() -> None:
    """Raise the error that names the ``sweep`` extra if dask.distributed is missing."""
    _distributed()


def _distributed():
    try:
        import distributed
    except ImportError as exc:
        raise SlipwalkError(
            "running on more than one worker needs dask.distributed: "
            "pip install 'slipwalk[sweep]' (or pass workers=1)"
        ) from exc
    return distributed


def _local_cluster(distributed, workers: int):
    """A local cluster of ``workers`` processes, one thread each.

    A Ctrl-C while it starts (a second or more) is held until it is up, then it is shut
    down and KeyboardInterrupt raised: interrupted half-way, Dask would leave a cluster
    that it cannot close cleanly.
    """
    import dask

    pressed: list[int] = []
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, lambda *_: pressed.append(1)) if main_thread else None
    try:
        # the workers' statistical profiler samples every 10 ms: a cost on short CPU tasks
        with dask.config.set({"distributed.worker.profile.enabled": False}):
            cluster = distributed.LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",  # any free port: never a clash with another cluster
                silence_logs=logging.CRITICAL,  # failures come back with the results
            )
    finally:
        if main_thread:
            signal.signal(signal.SIGINT, previous)
    if pressed:
        cluster.close(timeout=CLOSE_TIMEOUT)
        raise KeyboardInterrupt
    return cluster


@contextlib.contextmanager
def _spawned_ignore_ctrl_c() -> Iterator[None]:
    """Python processes spawned in this block (Dask's workers, also replacements) start
    with SIGINT ignored, and keep it so.

    The terminal sends Ctrl-C to the whole process group; the workers must leave it to
    this process, which shuts them down. A disposition set to "ignore" survives exec (a
    handler does not), so the spawn start method runs this Python through a two-line
    shell wrapper that ignores SIGINT first. This process keeps its own Ctrl-C handling,
    also while the cluster starts. Elsewhere than POSIX: nothing is changed.
    """
    import multiprocessing.spawn as spawn

    if os.name != "posix" or not os.path.exists("/bin/sh"):
        yield
        return
    python = os.fsdecode(spawn.get_executable() or sys.executable)
    folder = tempfile.mkdtemp(prefix="slipwalk-worker-")
    wrapper = os.path.join(folder, "python")
    with open(wrapper, "w", encoding="utf-8") as f:
        f.write(f"#!/bin/sh\ntrap '' INT\nexec {shlex.quote(python)} \"$@\"\n")
    os.chmod(wrapper, 0o755)
    spawn.set_executable(wrapper)
    try:
        yield
    finally:
        spawn.set_executable(python)
        shutil.rmtree(folder, ignore_errors=True)


def _chunk(fn: Callable[[Any], Any], items: list[Any]) -> tuple[list[Any], float]:
    """Run on a worker: ``fn`` over a few items (one task), each failure caught alone.

    Returns the results (a raised exception as `_Raised`) and the seconds taken.
    """
    started = time.perf_counter()
    out: list[Any] = []
    for item in items:
        try:
            out.append(fn(item))
        except Exception as exc:
            out.append(_Raised(_picklable(exc), _describe(exc)))
    return out, time.perf_counter() - started


@dataclass(frozen=True)
class _Raised:
    """An exception ``fn`` raised on a worker, carried back with the results."""

    exc: BaseException | None  # None when it could not be pickled
    text: str


def _picklable(exc: BaseException) -> BaseException | None:
    try:
        pickle.loads(pickle.dumps(exc))
    except Exception:
        return None
    return exc


def _dask(distributed, fn, items, workers, scheduler, on_error) -> Iterator[tuple[int, Any]]:
    with _spawned_ignore_ctrl_c() if scheduler is None else contextlib.nullcontext():
        yield from _on_cluster(distributed, fn, items, workers, scheduler, on_error)


def _on_cluster(distributed, fn, items, workers, scheduler, on_error) -> Iterator[tuple[int, Any]]:
    cluster = None
    try:
        if scheduler is None:
            cluster = _local_cluster(distributed, workers)
            client = distributed.Client(cluster, set_as_default=False)
        else:
            client = distributed.Client(scheduler, set_as_default=False, timeout="10s")
    except (OSError, TimeoutError) as exc:
        if cluster is not None:
            cluster.close(timeout=CLOSE_TIMEOUT)
        where = f"the Dask scheduler at {scheduler}" if scheduler else "a local Dask cluster"
        raise ExecutorError(f"cannot start or reach {where}: {_describe(exc)}") from exc
    pending: dict[str, tuple[list[tuple[int, Any]], Any]] = {}  # key -> (items, future)
    try:
        threads = max(sum(client.nthreads().values()), 1)
        window = max(MIN_TASKS, 2 * threads)  # tasks in flight
        prefix = f"slipwalk-{uuid.uuid4().hex[:8]}"
        source = enumerate(items)
        retry: list[tuple[int, Any]] = []  # items of a chunk whose worker died, one by one
        done = distributed.as_completed(loop=client.loop)
        per_item: float | None = None  # [s] running estimate of fn's time per item
        counter = itertools.count()

        def submit(chunk: list[tuple[int, Any]]) -> None:
            key = f"{prefix}-{next(counter)}"
            future = client.submit(_chunk, fn, [x for _, x in chunk], key=key, pure=False)
            pending[key] = (chunk, future)
            done.add(future)

        def top_up() -> None:
            size = 1 if per_item is None else min(max(round(TASK_SECONDS / per_item), 1), MAX_CHUNK)
            while len(pending) < window:
                if retry:
                    submit([retry.pop()])
                    continue
                chunk = list(itertools.islice(source, size))
                if not chunk:
                    return
                submit(chunk)

        top_up()
        for future in done:
            chunk, _ = pending.pop(future.key)
            if future.status == "error":
                error = future.exception()
                if type(error).__name__ != "KilledWorker":
                    raise error  # _chunk catches fn's errors: this is the cluster's own
                if len(chunk) > 1:  # find which item kills its worker: retry each alone
                    retry += chunk
                elif on_error == "raise":
                    raise ExecutorError(f"item {chunk[0][0]} was lost with its worker: {error}")
                else:
                    yield chunk[0][0], ItemFailed(_describe(error), worker_died=True)
            else:
                results, seconds = future.result()
                per = seconds / len(results)
                per_item = per if per_item is None else 0.8 * per_item + 0.2 * per
                for (index, _), result in zip(chunk, results):
                    if isinstance(result, _Raised):
                        if on_error == "raise":
                            if result.exc is not None:
                                raise result.exc
                            raise ExecutorError(f"item {index} raised {result.text}")
                        result = ItemFailed(result.text)
                    yield index, result
            future.release()
            top_up()
    finally:
        if pending:
            client.cancel([f for _, f in pending.values()], force=True)
        client.close(timeout=CLOSE_TIMEOUT)
        if cluster is not None:
            cluster.close(timeout=CLOSE_TIMEOUT)


__all__ = [
    "ExecutorError",
    "ItemFailed",
    "check_scheduler",
    "default_workers",
    "distributed_installed",
    "map_unordered",
    "require_distributed",
]
