import numpy as np
import pytest

from slipwalk import solvers
from slipwalk.scenario import bundled, load
from slipwalk.scenario.closed_loop import simulate

PAPER = sorted(bundled())


@pytest.fixture(scope="session")
def paper_runs():
    """Closed-loop runs of every bundled paper scenario (default solver), computed once."""
    return {name: simulate(load(name)) for name in PAPER}


def installed_solvers():
    return solvers.available()


@pytest.fixture
def rng():
    return np.random.default_rng(20171213)
