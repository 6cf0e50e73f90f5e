"""Seeded randomised campaigns of robot walks (``slipwalk stress --robot``).

``runner`` (what every campaign shares: the work on local processes or a Dask cluster,
gathered in order; the journal that lets an interrupted campaign resume), ``robot`` (the
humanoid episodes: what is drawn, how one is walked and what is kept of it), ``results``
(the counts by category, against the campaign's targets), ``driver`` (one campaign, from
its episodes to its results file).
"""

from ..scenario.ranges import RANGES
from .driver import journal_of, replay, run
from .results import Summary
from .robot import RobotCampaign, RobotEpisode, RobotRecord, walk_episode

__all__ = [
    "RANGES",
    "RobotCampaign",
    "RobotEpisode",
    "RobotRecord",
    "Summary",
    "journal_of",
    "replay",
    "run",
    "walk_episode",
]
