"""The stress campaign: bounded, seeded, reproducible, honest counts, no unhandled exception."""

import dataclasses
import json

import numpy as np
import pytest

from slipwalk import cli
from slipwalk.errors import SolveError
from slipwalk.tools import stress

SMALL = stress.Campaign(seed=7, episodes=24)


@pytest.fixture(scope="module")
def small():
    return stress.run(SMALL)


def _without_wall_times(d):
    if isinstance(d, dict):
        return {
            k: _without_wall_times(v) for k, v in d.items() if k not in ("wall_time", "wall_time_s")
        }
    if isinstance(d, list):
        return [_without_wall_times(v) for v in d]
    return d


def test_no_unhandled_exception_and_consistent_counts(small):
    assert small.unhandled == []
    for terminal in (False, True):
        c = small.counts(terminal)
        rs = small.of(terminal)
        assert c["episodes"] == SMALL.episodes == len(rs)
        assert c["unhandled_exceptions"] == 0 and c["solve_errors"] == 0
        assert c["qps_solved"] == SMALL.episodes * 60  # 6 s at 0.1 s
        assert c["infeasible_qps"] == c["degraded_samples"] + c["recovered_samples"]
        assert sum(c["infeasible_by_cause"].values()) == c["infeasible_qps"]
        assert sum(c["infeasible_by_mode"].values()) == c["infeasible_qps"]
        assert c["episodes_ground_exceeded"] >= c["episodes_ground_exceeded_unknown_drop"]
        for r in rs:
            assert sum(r.causes.values()) == r.infeasible
            assert r.survived is not None


def test_counts_match_the_runs_they_come_from(small):
    """Re-running an episode alone (fresh controller) gives the campaign's numbers."""
    from slipwalk.scenario.closed_loop import simulate

    for r in small.results[:6]:
        run = simulate(r.episode.scenario(r.terminal))
        status = run["qp_status"]
        assert r.degraded == int(np.sum(status == "degraded")) == run["degraded"].sum()
        assert r.infeasible == int(np.sum(status != "optimal"))
        assert r.ground_exceeded == int(run["ground_exceeded"].sum())
        alone = stress.run_episode(r.episode, r.terminal)
        assert dataclasses.replace(alone, wall_time=0) == dataclasses.replace(r, wall_time=0)


def test_campaign_is_deterministic(small):
    again = stress.run(SMALL)
    assert _without_wall_times(again.to_dict()) == _without_wall_times(small.to_dict())
    assert again.table().splitlines()[1:] == small.table().splitlines()[1:]


def test_episodes_follow_from_the_seed_and_cover_the_cases():
    c = stress.Campaign(seed=3, episodes=60)
    eps = [c.episode(i) for i in range(c.episodes)]
    assert eps == [c.episode(i, int(s)) for i, s in enumerate(c.seeds())]
    assert {e.double_support_zmp for e in eps} == {"previous-foot", "midpoint"}
    assert {e.friction_event for e in eps} == {"none", "known", "unknown"}
    assert {e.weights for e in eps} == set(stress.WEIGHTS)
    assert {e.push_direction for e in eps} == {"sagittal", "lateral"}
    for v in c.speeds:  # pushes grow with the rank at each speed
        sizes = [e.impulse_size for e in eps if e.vx == v]
        assert sizes == sorted(sizes) and sizes[-1] == pytest.approx(c.max_impulse)
    for e in eps:
        sc = e.scenario(terminal=True)
        assert sc.params.terminal_constraint and not e.scenario(False).params.terminal_constraint
        if e.friction_event == "unknown":  # the plan sees mu0, the ground drops
            assert sc.friction.mu == (e.mu0,) and sc.real_ground.at(e.drop_t + 0.1) == e.mu1
        if e.friction_event == "known":
            assert sc.ground is None and sc.friction.at(e.drop_t + 0.1) == e.mu1
        assert sc.pushes[0].dv == pytest.approx(np.array(e.impulse) / sc.params.robot.mass)
    assert stress.Campaign(seed=4, episodes=60).episode(0) != eps[0]


def test_terminal_constraint_lowers_infeasibility_on_matched_episodes(small):
    """Measured, not guaranteed: with the DCM terminal constraint fewer QPs fail."""
    off, on = small.counts(False), small.counts(True)
    assert on["infeasible_qps"] < off["infeasible_qps"]
    assert off["infeasible_by_cause"]["start-up"] == on["infeasible_by_cause"]["start-up"] == 0


def test_unhandled_exceptions_are_counted_not_raised(monkeypatch):
    calls = {"n": 0}
    real = stress.simulate

    def flaky(scenario, **kw):
        calls["n"] += 1
        if calls["n"] == 2:
            raise ZeroDivisionError("injected")
        if calls["n"] == 3:
            raise SolveError("softened QP failed too", "infeasible")
        return real(scenario, **kw)

    monkeypatch.setattr(stress, "simulate", flaky)
    res = stress.run(stress.Campaign(seed=1, episodes=3))
    assert [r.error_kind for r in res.results] == ["", "unhandled", "solve", "", "", ""]
    bad = res.unhandled[0]
    assert bad.error.startswith("ZeroDivisionError: injected") and bad.terminal is True
    d = res.to_dict()
    assert d["unhandled"] == [
        {"episode": 0, "seed": bad.episode.seed, "terminal": True, "error": bad.error}
    ]
    assert d["summary"]["terminal_on"]["unhandled_exceptions"] == 1
    assert d["summary"]["terminal_off"]["solve_errors"] == 1
    assert "unhandled exceptions" in res.table()


def test_results_are_strict_json_and_the_table_has_every_row(small):
    text = json.dumps(small.to_dict(), allow_nan=False)
    back = json.loads(text)
    assert len(back["episodes"]) == 2 * SMALL.episodes
    table = small.table()
    for row in (
        "episodes",
        "QPs solved",
        "infeasible QPs",
        "degraded samples",
        "RCoF > real ground mu",
        "unhandled exceptions",
        "push at 0 m/s",
        "push at 1 m/s",
        "terminal off",
        "terminal on",
    ):
        assert row in table, row


def test_cli_stress_writes_and_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "deep" / "s.json"
    args = ["stress", "--episodes", "3", "--seed", "5", "--out", str(out)]
    assert cli.main(args) == 0
    printed = capsys.readouterr().out
    assert "unhandled exceptions" in printed and str(out) in printed
    first = out.read_text()
    assert json.loads(first)["campaign"]["episodes"] == 3
    assert cli.main(args) == 5
    err = capsys.readouterr().err
    assert "--force" in err and len(err.strip().splitlines()) == 1
    assert out.read_text() == first
    assert cli.main([*args, "--force"]) == 0
    assert cli.main(["stress", "--episodes", "3", "--out", str(tmp_path)]) == 5


def test_cli_stress_default_file_never_overwrites(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "slipwalk-stress-seed2017-n3.json").write_text("mine")
    assert cli.main(["stress", "--episodes", "3"]) == 0
    assert (tmp_path / "slipwalk-stress-seed2017-n3.json").read_text() == "mine"
    assert json.loads((tmp_path / "slipwalk-stress-seed2017-n3-1.json").read_text())


def test_cli_stress_exit_status_1_on_unhandled(tmp_path, capsys, monkeypatch):
    def broken(scenario, **kw):
        raise KeyError("bug")

    monkeypatch.setattr(stress, "simulate", broken)
    assert cli.main(["stress", "--episodes", "1", "--out", str(tmp_path / "s.json")]) == 1
    err = capsys.readouterr().err
    assert "unhandled exception in episode 0" in err and "KeyError" in err
