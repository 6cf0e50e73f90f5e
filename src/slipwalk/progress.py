"""Progress bars for long work (tqdm), shown on a terminal only.

Every long-running function of slipwalk takes ``progress: bool | None``: ``None`` shows a
bar when standard error is a terminal and stays quiet in a pipe, a file or a CI log;
``True`` or ``False`` force it. The environment variable ``SLIPWALK_PROGRESS=0`` (or
``1``) overrides the automatic choice everywhere.
"""

from __future__ import annotations

import os
import sys
from typing import Any

from tqdm import tqdm

ENV = "SLIPWALK_PROGRESS"


def enabled(progress: bool | None = None) -> bool:
    """Whether a bar is drawn: ``progress`` if given, else the environment, else a tty."""
    if progress is not None:
        return bool(progress)
    forced = os.environ.get(ENV, "").strip().lower()
    if forced in ("0", "false", "no", "off"):
        return False
    if forced in ("1", "true", "yes", "on"):
        return True
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):  # closed or replaced stderr
        return False


def bar(
    total: int | None, desc: str, unit: str = "run", progress: bool | None = None, **kw: Any
) -> tqdm:
    """A tqdm bar on stderr counting ``total`` units (disabled per
    [`enabled`][slipwalk.progress.enabled]).

    Use it as a context manager (``with bar(...) as b: ... b.update()``) so that it is
    closed, and its line cleared, also when the work is interrupted.
    """
    return tqdm(
        total=total,
        desc=desc,
        unit=unit,
        disable=not enabled(progress),
        file=sys.stderr,
        dynamic_ncols=True,
        leave=False,
        **kw,
    )


def note(text: str, progress: bool | None = None) -> None:
    """One status line on stderr, above any bar, only where bars are shown."""
    if enabled(progress):
        tqdm.write(text, file=sys.stderr)


__all__ = ["ENV", "bar", "enabled", "note"]
