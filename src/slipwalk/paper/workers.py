"""``reproduce``'s worker processes: one call per item, in forked processes, in order.

The figures and the humanoid walks are independent of each other, and each is
deterministic, so a forked process returns what this one would: the results are those of
the serial loop, item for item.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any, TypeVar

T = TypeVar("T")
R = TypeVar("R")


def available_cores() -> int:
    """The cores this process may run on."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return os.cpu_count() or 1


def fork_map(
    fn: Callable[[T], R],
    items: Iterable[T],
    jobs: int,
    done: Callable[[int], Any] | None = None,
) -> list[R]:
    """``[fn(x) for x in items]``, with ``jobs`` > 1 (on Linux) in that many forked processes.

    ``fn`` must be a module-level function and its results picklable. ``done(i)`` is called
    in this process as item ``i`` is finished. An error of any item is raised here once the
    workers are ended; so is Ctrl-C or SIGTERM, which the workers leave to this process:
    it cancels what has not started and ends the workers itself, so that no worker prints
    a traceback and none is left waiting on a pipe.
    """
    todo = list(items)
    tick = done or (lambda _i: None)
    if jobs <= 1 or len(todo) <= 1 or sys.platform != "linux":
        out = []
        for i, x in enumerate(todo):
            out.append(fn(x))
            tick(i)
        return out
    ctx = multiprocessing.get_context("fork")
    pool = ProcessPoolExecutor(
        max_workers=min(jobs, len(todo)), mp_context=ctx, initializer=_quiet_worker
    )
    results: dict[int, R] = {}
    try:
        futures = {pool.submit(fn, x): i for i, x in enumerate(todo)}
        for fut in as_completed(futures):
            results[futures[fut]] = fut.result()
            tick(futures[fut])
    except BaseException:
        workers = list(getattr(pool, "_processes", {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for w in workers:
            w.kill()
        for w in workers:
            w.join(timeout=5)
        raise
    pool.shutdown()
    return [results[i] for i in range(len(todo))]


def _quiet_worker() -> None:
    """In a worker: ignore the signals the parent process handles."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


__all__ = ["available_cores", "fork_map"]
