"""The stress campaign: bounded, seeded, reproducible, honest counts, no unhandled exception."""

import dataclasses
import json

import numpy as np
import pytest

from slipwalk import cli
from slipwalk.errors import SolveError
from slipwalk.tools import stress

SMALL = stress.Campaign(seed=7, episodes=24)


class Small:
    """A finished small campaign and every result its sink received."""

    def __init__(self, **kw):
        self.results: list[stress.EpisodeResult] = []
        self.res = stress.run(SMALL, sink=self.results.append, **kw)
        assert self.res.results == self.results  # kept too: a small campaign

    def of(self, terminal):
        assert self.res.of(terminal) == [r for r in self.results if r.terminal == terminal]
        return self.res.of(terminal)


@pytest.fixture(scope="module")
def small():
    return Small()


def _without_wall_times(d):
    if isinstance(d, dict):
        return {
            k: _without_wall_times(v) for k, v in d.items() if k not in ("wall_time", "wall_time_s")
        }
    if isinstance(d, list):
        return [_without_wall_times(v) for v in d]
    return d


def test_no_unhandled_exception_and_consistent_counts(small):
    assert small.res.unhandled == []
    assert [(r.episode.index, r.terminal) for r in small.results] == [
        (i, t) for i in range(SMALL.episodes) for t in (False, True)
    ]
    for terminal in (False, True):
        c = small.res.counts(terminal)
        rs = small.of(terminal)
        assert c["episodes"] == SMALL.episodes == len(rs)
        assert c["unhandled_exceptions"] == 0 and c["solve_errors"] == 0
        assert c["qps_solved"] == SMALL.episodes * 60  # 6 s at 0.1 s
        assert c["infeasible_qps"] == (
            c["degraded_samples"] + c["recovered_samples"] + c["fallback_samples"]
        )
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
        assert r.push_bound > 0
        assert r.ground_exceeded == int(run["ground_exceeded"].sum())
        alone = stress.run_episode(r.episode, r.terminal)
        assert dataclasses.replace(alone, wall_time=0) == dataclasses.replace(r, wall_time=0)


def test_campaign_is_deterministic_whatever_the_number_of_workers(small):
    two = Small(workers=2)
    assert two.res.workers == 2
    assert two.res.table().splitlines()[1:] == small.res.table().splitlines()[1:]
    assert _without_wall_times(two.res.to_dict()) | {"workers": 1} == _without_wall_times(
        small.res.to_dict()
    )
    assert [dataclasses.replace(r, wall_time=0) for r in two.results] == [
        dataclasses.replace(r, wall_time=0) for r in small.results
    ]


def test_every_failed_or_degraded_run_names_its_replay(small):
    notable = small.res.notable
    assert notable == sorted(notable, key=lambda n: (n["episode"], n["terminal"]))
    expected = [(r.episode.index, r.terminal) for r in small.results if r.notable]
    assert [(n["episode"], n["terminal"]) for n in notable] == expected and expected
    n = notable[0]
    assert n["replay"] == f"slipwalk stress --seed 7 --episodes 24 --replay {n['episode']}"
    assert n["export"].startswith(
        f"slipwalk stress --seed 7 --episodes 24 --export {n['episode']} "
    )


def test_survived_pushes_stay_below_the_capture_bound_on_this_campaign(small):
    """Measured, not guaranteed: the MPC bounds the ZMP at the samples only, so in 10^5
    episodes 18 backward pushes at 1 m/s beat their bound by up to 10% (stress guide)."""
    for terminal in (False, True):
        for p in small.res.pushes(terminal).values():
            assert p["above_shortest_bound"] == 0
    for r in small.results:
        ep = r.episode
        # the push is its fraction of the fixed-timing bound of the state it met
        assert ep.impulse_size == pytest.approx(ep.push_fraction * r.push_bound, rel=1e-9)
        assert r.push_bound_shortest >= r.push_bound - 1e-9  # shorter steps reach further
        if r.survived and ep.friction_event != "unknown":
            assert ep.impulse_size <= r.push_bound * (1 + 1e-9)  # fixed timing: its bound


def test_half_survival_is_the_isotonic_crossing():
    f = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    assert stress.half_survival(f, np.array([1, 1, 1, 0, 0, 0], bool)) == (0.35, "")
    # a violator pooled: (0.4, 0.5) -> 1/2 each, still >= 1/2: the crossing moves on
    assert stress.half_survival(f, np.array([1, 1, 1, 0, 1, 0], bool)) == (0.55, "")
    assert stress.half_survival(f, np.ones(6, bool)) == (0.6, ">=")
    assert stress.half_survival(f, np.zeros(6, bool)) == (0.1, "<")
    assert stress.half_survival(f[::-1], np.array([0, 0, 0, 1, 1, 1], bool)) == (0.35, "")
    value, q = stress.half_survival(np.array([]), np.array([], bool))
    assert np.isnan(value) and q == ""


def test_episodes_follow_from_the_seed_and_cover_the_cases():
    c = stress.Campaign(seed=3, episodes=60)
    eps = [c.episode(i) for i in range(c.episodes)]
    assert eps == [c.episode(i, int(s)) for i, s in enumerate(c.seeds())]
    assert {e.double_support_zmp for e in eps} == {"previous-foot", "midpoint"}
    assert {e.friction_event for e in eps} == {"none", "known", "unknown"}
    assert {e.weights for e in eps} == set(stress.WEIGHTS)
    assert {e.push_direction for e in eps} == {"sagittal", "lateral"}
    for v in c.speeds:  # pushes grow with the rank at each speed, up to max_push
        sizes = [e.push_fraction for e in eps if e.vx == v]
        assert sizes == sorted(sizes) and sizes[-1] == pytest.approx(c.max_push)
    for e in eps[:12]:
        assert e.impulse is None and e.scenario(True).pushes == ()  # sized by a run
        sized = e.sized(True)
        sc = sized.scenario(terminal=True)
        assert sc.params.terminal_constraint and not e.scenario(False).params.terminal_constraint
        if e.friction_event == "unknown":  # the plan sees mu0, the ground drops
            assert sc.friction.mu == (e.mu0,) and sc.real_ground.at(e.drop_t + 0.1) == e.mu1
        if e.friction_event == "known":
            assert sc.ground is None and sc.friction.at(e.drop_t + 0.1) == e.mu1
        assert sc.pushes[0].dv == pytest.approx(np.array(sized.impulse) / sc.params.robot.mass)
        assert (
            sized.impulse[1 - sized.axis] == 0.0
            and np.sign(sized.impulse[sized.axis]) == e.push_sign
        )
    assert stress.Campaign(seed=4, episodes=60).episode(0) != eps[0]
    adaptive = stress.Campaign(seed=3, episodes=60, step_timing="adaptive")
    assert adaptive.episode(5).scenario(False).params.step_timing == "adaptive"
    assert "--step-timing adaptive" in adaptive.command("--replay 5")


def test_terminal_constraint_lowers_infeasibility_on_matched_episodes(small):
    """Measured, not guaranteed: with the DCM terminal constraint fewer QPs fail."""
    off, on = small.res.counts(False), small.res.counts(True)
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
    results = []
    res = stress.run(stress.Campaign(seed=1, episodes=3), sink=results.append, keep=False)
    assert res.results == []
    assert [r.error_kind for r in results] == ["", "unhandled", "solve", "", "", ""]
    bad = res.unhandled[0]
    assert bad["error"].startswith("ZeroDivisionError: injected") and bad["terminal"] is True
    d = res.to_dict()
    assert [(u["episode"], u["terminal"]) for u in d["unhandled"]] == [(0, True)]
    assert d["unhandled"][0]["replay"].endswith("--replay 0")
    assert d["summary"]["terminal_on"]["unhandled_exceptions"] == 1
    assert d["summary"]["terminal_off"]["solve_errors"] == 1
    assert "unhandled exceptions" in res.table()


def test_results_are_strict_json_and_the_table_has_every_row(small):
    back = json.loads(json.dumps(small.res.to_dict(), allow_nan=False))
    assert back["summary"]["terminal_off"]["episodes"] == SMALL.episodes
    table = small.res.table()
    for row in (
        "episodes",
        "QPs solved",
        "infeasible QPs",
        "degraded samples",
        "RCoF > real ground mu",
        "unhandled exceptions",
        "fallback plans",
        "capture bound",
        "push at 0 m/s",
        "push at 1 m/s",
        "terminal off",
        "terminal on",
    ):
        assert row in table, row


def test_cli_stress_writes_and_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "deep" / "s.json"
    args = ["stress", "--episodes", "3", "--seed", "5", "--workers", "1", "--out", str(out)]
    assert cli.main(args) == 0
    printed = capsys.readouterr().out
    assert "unhandled exceptions" in printed and str(out) in printed
    first = out.read_text()
    back = json.loads(first)
    assert back["campaign"]["episodes"] == 3 and len(back["episodes"]) == 6
    assert back["summary"]["terminal_on"]["episodes"] == 3
    assert cli.main(args) == 5
    err = capsys.readouterr().err
    assert "--force" in err and len(err.strip().splitlines()) == 1
    assert out.read_text() == first
    assert cli.main([*args, "--force"]) == 0
    assert cli.main(["stress", "--episodes", "3", "--out", str(tmp_path)]) == 5


def test_cli_stress_default_file_never_overwrites(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "slipwalk-stress-seed2017-n3.json").write_text("mine")
    assert cli.main(["stress", "--episodes", "3", "--workers", "1"]) == 0
    assert (tmp_path / "slipwalk-stress-seed2017-n3.json").read_text() == "mine"
    assert json.loads((tmp_path / "slipwalk-stress-seed2017-n3-1.json").read_text())


def test_cli_stress_exit_status_1_on_unhandled(tmp_path, capsys, monkeypatch):
    def broken(scenario, **kw):
        raise KeyError("bug")

    monkeypatch.setattr(stress, "simulate", broken)
    args = ["stress", "--episodes", "1", "--workers", "1", "--out", str(tmp_path / "s.json")]
    assert cli.main(args) == 1  # (in this process: the patch does not reach other ones)
    err = capsys.readouterr().err
    assert "unhandled exception in episode 0" in err and "KeyError" in err


@pytest.mark.parametrize(
    "args, option",
    [
        (["--episodes", "0"], "--episodes"),
        (["--episodes", "2000000"], "--episodes"),
        (["--duration", "-1"], "--duration"),
        (["--duration", "3"], "--duration"),
        (["--duration", "nan"], "--duration"),
        (["--seed", "-2"], "--seed"),
        (["--workers", "0"], "--workers"),
        (["--episodes", "5", "--replay", "5"], "--replay"),
        (["--episodes", "5", "--export", "x", "f.toml"], "--export"),
    ],
)
def test_cli_stress_bad_values_are_usage_errors_naming_the_option(args, option, capsys, tmp_path):
    """The one rule of cli/common.py: exit status 2, one line naming the option."""
    try:
        status = cli.main(["stress", *args, "--out", str(tmp_path / "s.json")])
    except SystemExit as exc:  # argparse's own checks exit while parsing
        status = exc.code
    assert status == 2
    err = capsys.readouterr().err
    assert err.startswith(f"slipwalk: error: argument {option}: ") and len(err.splitlines()) == 1
    assert not (tmp_path / "s.json").exists()


def test_cli_replay_prints_every_tick(capsys):
    assert cli.main(["stress", "--seed", "7", "--episodes", "24", "--replay", "3"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("episode 3 of seed 7")
    ticks = [line for line in out if line[:6].strip().replace(".", "").isdigit()]
    assert len(ticks) == 60 and ticks[0].split()[:2] == ["0.0", "DS"]
    off, on = stress.replay(SMALL, 3)
    assert [t.split()[2] for t in ticks] == list(off["qp_status"])
    assert out[-1].startswith("terminal on: ")


EPISODE_9095 = stress.Campaign(seed=7, episodes=10000)


def test_episode_9095_exported_reproduces_bit_for_bit_and_has_a_plan(tmp_path, capsys):
    """Issue 14: the episode whose softened QP failed (beta-only, previous-foot, 1 m/s,
    known drop to mu 0.29 at 2.7 s, lateral push of 54.6 N s at 2.9 s)."""
    from slipwalk.output import read_csv
    from slipwalk.scenario import load
    from slipwalk.scenario.closed_loop import COLUMNS, simulate
    from slipwalk.scenario.export import write_run

    path = tmp_path / "e.toml"
    args = ["stress", "--seed", "7", "--episodes", "10000", "--export", "9095", str(path)]
    assert cli.main(args) == 0
    assert cli.main(args) == 5  # never overwritten without --force
    capsys.readouterr()
    ep = EPISODE_9095.episode(9095)
    assert (ep.weights, ep.double_support_zmp, ep.push_direction) == (
        "beta",
        "previous-foot",
        "lateral",
    )
    # since issue 20 the campaign sizes its pushes against the capture bound; the issue-14
    # episode had the push of its rank, 60 N s (rank + 1) / per_speed (54.6 N s)
    size = 60.0 * (9095 // 3 + 1) / EPISODE_9095.per_speed
    assert size == pytest.approx(54.6, abs=0.05)
    old = dataclasses.replace(ep, impulse=(0.0, ep.push_sign * size))
    direct = simulate(old.scenario(False))
    status = direct["qp_status"]
    assert "fallback" not in set(status)  # the softened QP solves (root-cause fix)
    after = direct["t"] > ep.push_t
    assert set(status[~after]) == {"optimal"} and direct["degraded"][after].sum() > 0
    assert np.array_equal(direct["degraded"], np.isin(status, ["degraded", "fallback"]))
    # the exported episode (its push sized by the campaign) is run bit for bit
    sized = ep.sized(False)
    direct = simulate(sized.scenario(False))
    again = simulate(load(str(path)))
    for c in COLUMNS:  # every column but the solver's wall time, to the bit
        assert c == "solve_us" or np.array_equal(again[c], direct[c]), c
    status = direct["qp_status"]
    # and through the command line, file for file
    (tmp_path / "direct").mkdir()
    write_run(direct, tmp_path / "direct")
    assert cli.main(["run", str(path), "--out", str(tmp_path / "cli"), "--no-figure"]) == 1
    f = "footsteps.csv"
    assert (tmp_path / "cli" / f).read_bytes() == (tmp_path / "direct" / f).read_bytes()
    cli_run, ours = (read_csv(tmp_path / d / "trajectory.csv") for d in ("cli", "direct"))
    assert cli_run.keys() == ours.keys()
    for c in cli_run:
        assert c == "solve_us" or np.array_equal(cli_run[c], ours[c]), c
    assert list(cli_run["qp_status"]) == list(status)


def test_exported_episodes_with_unknown_drops_reproduce(tmp_path, capsys):
    from slipwalk.scenario import load
    from slipwalk.scenario.closed_loop import simulate

    index = next(i for i in range(SMALL.episodes) if SMALL.episode(i).friction_event == "unknown")
    path = tmp_path / "u.toml"
    base = ["stress", "--seed", "7", "--episodes", "24", "--export", str(index), str(path)]
    assert cli.main([*base, "--terminal", "on"]) == 0
    sc = load(str(path))
    sized = SMALL.episode(index).sized(True)
    assert sc == sized.scenario(True) and sc.ground is not None and sc.pushes
    a, b = simulate(sc), simulate(sized.scenario(True))
    assert all(c == "solve_us" or np.array_equal(a[c], b[c]) for c in a.samples)


def test_push_rows_say_what_their_two_numbers_are(small):
    """Issue 19, item 8: a push row reads "survived / failed", and a survived push larger
    than the smallest failed one is marked and explained under the table."""
    table = small.res.table()
    lines = table.splitlines()
    heads = [i for i, line in enumerate(lines) if line.startswith(("push at ", "push on "))]
    # issue 20: each push row (its half-survival point) has its survived / failed line
    rows = [lines[i + 2] for i in heads]
    assert rows and all(r.startswith("  survived / failed [N s]") for r in rows)
    counts = [small.res.counts(t)["pushes"] for t in (False, True)]
    overlap = False
    for row, key in zip(rows, counts[0], strict=True):
        cells = row.split("[N s]")[1].split()  # "a / b [*]" twice
        marks = [c == "*" for c in cells]
        crossed = [
            bool(c[key]["episodes"]) and c[key]["largest_survived"] > c[key]["smallest_failed"]
            for c in counts
        ]
        assert sum(marks) == sum(crossed), row
        assert row.rstrip().endswith("*") == crossed[1], row
        overlap |= any(crossed)
    assert ("* a larger push was survived than the smallest that failed" in table) == overlap
    # the mark itself, on the counts of a campaign where sizes overlap (seed 2017, 40 runs)
    crossed = {"episodes": 7, "largest_survived": 47.0, "smallest_failed": 21.0}
    assert stress._push(crossed) == "47 / 21 *"
    assert stress._push({**crossed, "largest_survived": 13.0}) == "13 / 21"
    assert stress._push({**crossed, "smallest_failed": float("nan")}) == "47 / -"
