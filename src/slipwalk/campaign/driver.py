"""Run a robot campaign: its episodes on any number of workers, a journal as they finish,
the results file at the end; an interrupted campaign resumes from its journal."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any

from .._version import __version__
from ..errors import OutputError, ParameterError
from ..output import streamed_json
from ..params import check_int
from ..progress import bar
from .results import Summary
from .robot import RobotCampaign, walk_episode
from .runner import Journal, ordered


def journal_of(out: str | Path) -> Path:
    """The journal beside a results file: ``FILE.json`` -> ``FILE.json.partial``."""
    p = Path(out)
    return p.with_name(p.name + ".partial")


def run(
    campaign: RobotCampaign,
    out: str | Path,
    *,
    workers: int | None = 1,
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool | None = None,
    each: Callable[[dict[str, Any]], None] | None = None,
) -> Summary:
    """Walk every episode of ``campaign`` and write ``out`` (JSON: the campaign, every
    episode's record in order, the summary).

    Each record is appended to the journal ([`journal_of`][slipwalk.campaign.driver.journal_of]) as it is made; the
    results file is written once every episode is done, and the journal removed. After an
    interruption the journal stays, and ``resume=True`` walks only the episodes missing
    from it (the table is the same as an uninterrupted run's).

    Args:
        campaign: what to walk.
        out: the results file (checked by the caller: new, or to be overwritten).
        workers: processes (1: here; None: every core); scheduler: a Dask scheduler.
        resume: continue the journal of an interrupted run of the same campaign.
        progress: a bar (None: on a terminal).
        each: called with every record in episode order (a console line, a test).

    Raises:
        OutputError: a journal is there without ``resume``, or is another campaign's.
        ParameterError: a bad campaign or worker count.
    """
    if not isinstance(campaign, RobotCampaign):
        raise ParameterError("campaign", campaign, "a campaign.RobotCampaign")
    if workers is not None:
        check_int("workers", workers, 1)
    head = {"campaign": asdict(campaign), "slipwalk": __version__}
    journal = Journal(journal_of(out), head)
    if journal.path.exists() and not resume:
        raise OutputError(
            f"{journal.path}: an interrupted run of a campaign is there: pass --resume to "
            "finish it, or remove the file to start again"
        )
    done = journal.read() if resume else {}
    todo = [i for i in range(campaign.episodes) if i not in done]
    summary = Summary(campaign)
    records: list[dict[str, Any]] = []
    journal.open(keep=resume)
    try:
        fresh = ordered(walk_episode, [(campaign, i) for i in todo], workers=workers,
                        scheduler=scheduler)  # fmt: skip
        with bar(campaign.episodes, f"stress {campaign.robot}", "episode", progress) as b:
            b.update(len(done))
            for i in range(campaign.episodes):
                if i in done:
                    r = done[i]
                else:
                    _, r = next(fresh)
                    journal.add(r)
                    b.update(1)
                summary.add(r)
                records.append(r)
                if each is not None:
                    each(r)
    except BaseException:
        journal.close(remove=not done and len(records) == 0)  # nothing walked: nothing kept
        raise
    journal.close()
    with streamed_json(out, head, "episodes") as (add, tail):
        for r in records:
            add(r)
        tail["summary"] = summary.to_dict()
        tail["cpu_time_s"] = summary.cpu_time
    journal.close(remove=True)
    return summary


def replay(campaign: RobotCampaign, index: int) -> dict[str, Any]:
    """Episode ``index`` walked again: its record (the same as in the campaign's results,
    but for the CPU times)."""
    campaign.episode(index)  # checks the index
    return walk_episode((campaign, index))


__all__ = ["journal_of", "replay", "run"]
