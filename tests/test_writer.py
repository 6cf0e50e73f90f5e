"""Scenario files written back load to the same scenario, value for value."""

import tomllib

import pytest

from slipwalk.scenario import bundled, load, parse
from slipwalk.scenario.writer import dumps
from slipwalk.tools.stress import Campaign


@pytest.mark.parametrize("name", sorted(bundled()))
def test_bundled_scenarios_round_trip(name):
    s = load(name)
    text = dumps(s, header=f"copy of {name}")
    assert text.startswith(f"# copy of {name}\n")
    assert parse(tomllib.loads(text)) == s
    assert parse(tomllib.loads(dumps(s, comments=False))) == s


def test_stress_episodes_round_trip_with_pushes_and_unknown_drops():
    c = Campaign(seed=3, episodes=12)
    events = set()
    for i in range(c.episodes):
        ep = c.episode(i)
        events.add(ep.friction_event)
        for terminal in (False, True):
            s = ep.sized(terminal).scenario(terminal)  # the push sized to its state
            back = parse(tomllib.loads(dumps(s)))
            assert back == s, (i, terminal)
            assert back.pushes and back.pushes[0].dv == s.pushes[0].dv
    assert events == {"none", "known", "unknown"}


def test_every_value_has_its_unit_comment():
    text = dumps(load("paper-s2"))
    assert "com_height = 0.8" in text and "# [m] constant CoM height" in text
    assert "sample_time = 0.1" in text and "# [s] T" in text
