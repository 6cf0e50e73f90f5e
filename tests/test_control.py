"""Control-rate references: exact CoM between samples, swing feet at rest on the plan."""

import numpy as np
import pytest

from slipwalk.errors import ParameterError
from slipwalk.params import GRAVITY
from slipwalk.physics.control import SwingParams, control_trajectory, per_sample


@pytest.fixture(scope="module")
def paper_runs_s2():
    from slipwalk import load, simulate

    return simulate(load("paper-s2"))


@pytest.fixture(scope="module")
def ref(paper_runs_s2):
    return control_trajectory(paper_runs_s2, 1000.0, SwingParams(apex=0.06))


def test_com_matches_the_samples_exactly(paper_runs_s2, ref):
    run = paper_runs_s2
    at = slice(100, None, 100)  # the end of each 0.1 s sample
    assert ref.n == 100 * run.n + 1
    assert np.allclose(ref.t[at], run["t"], atol=1e-12)
    for k, a in enumerate("xy"):
        assert np.array_equal(ref.com[at, k], run[f"com_{a}"])
        assert np.array_equal(ref.dcom[at, k], run[f"com_v{a}"])
        assert np.array_equal(ref.ddcom[at, k], run[f"com_a{a}"])
        assert np.array_equal(ref.cop[at, k], run[f"zmp_{a}"])
    assert np.abs(ref.com[0, :2]).max() < 1e-12 and np.all(ref.com[:, 2] == 0.8)


def test_com_derivatives_are_consistent(paper_runs_s2, ref):
    dt = 1e-3
    # Trapezoid on a cubic/quadratic: exact up to the jerk term, O(dt^3 j).
    dv = np.diff(ref.com[:, :2], axis=0) / dt - (ref.dcom[1:, :2] + ref.dcom[:-1, :2]) / 2
    da = np.diff(ref.dcom[:, :2], axis=0) / dt - (ref.ddcom[1:, :2] + ref.ddcom[:-1, :2]) / 2
    jerk = np.abs(np.column_stack([paper_runs_s2["jerk_x"], paper_runs_s2["jerk_y"]])).max()
    assert np.abs(dv).max() < jerk * dt**2 and np.abs(da).max() < 1e-9
    # the jerk between samples is the logged one
    j = np.diff(ref.ddcom[:, 0], axis=0) / dt
    assert np.allclose(j[50::100], paper_runs_s2["jerk_x"], atol=1e-6)
    assert np.allclose(ref.cop, ref.com[:, :2] - 0.8 / GRAVITY * ref.ddcom[:, :2])


def test_swing_starts_and_ends_at_rest_on_the_plan(paper_runs_s2, ref):
    run = paper_runs_s2
    fs = run.footsteps
    for j in range(1, len(fs["x"])):
        side = str(fs["side"][j])
        p, v, a = ref.feet[side]
        land = round(fs["t_land"][j] * 1000)
        lift = land - 500
        start = (fs["x"][j - 2], fs["y"][j - 2]) if j >= 2 else tuple(run.initial_previous)
        assert np.allclose(p[lift, :2], start, atol=1e-12)
        assert np.allclose(p[land], (fs["x"][j], fs["y"][j], 0.0), atol=1e-12)
        for i in (lift, land):
            assert np.abs(v[i]).max() < 1e-9 and np.abs(a[i]).max() < 1e-9
        assert p[lift + 250, 2] == pytest.approx(0.06)
        # on the floor and still from touch-down to the next lift-off
        assert np.all(p[land : min(land + 700, ref.n), 2] == 0.0)


def test_swing_is_smooth_when_the_target_moves(paper_runs_s2, ref):
    t = np.column_stack([paper_runs_s2["target_x"], paper_runs_s2["target_y"]])
    assert np.abs(np.diff(t.reshape(-1, 6, 2)[:, 1:], axis=1)).max() > 1e-3  # it does move
    dt = 1e-3
    for side in ("left", "right"):
        p, v, a = ref.feet[side]
        assert np.abs(np.diff(p, axis=0)).max() < 0.01  # no jump in position
        # velocity and acceleration continuous: steps bounded by a finite jerk
        assert np.abs(np.diff(v, axis=0)).max() < 0.05
        assert np.abs(np.diff(a, axis=0)).max() < 1.0
        dv = np.diff(p, axis=0) / dt - (v[1:] + v[:-1]) / 2
        assert np.abs(dv).max() < 1e-4


def test_phase_and_side_per_sample(paper_runs_s2, ref):
    assert list(ref.phase[[0, 99, 100, 599, 600]]) == ["DS", "DS", "SS", "SS", "DS"]
    assert list(ref.side[[0, 599, 600]]) == ["right", "right", "left"]
    arrays = ref.tsid_arrays()
    for name in ("com", "dcom", "ddcom", "x_RF", "dx_RF", "ddx_RF", "x_LF", "dx_LF", "ddx_LF"):
        assert arrays[name].shape == (3, ref.n)
    assert arrays["cop"].shape == (2, ref.n) and arrays["contact_phase"].shape == (ref.n,)


@pytest.mark.parametrize("rate", [0.0, -5.0, float("nan"), 333.0, 5.0])
def test_rate_is_validated(rate):
    with pytest.raises(ParameterError, match="rate"):
        per_sample(rate, 0.1)


def test_cli_writes_control_files(tmp_path):
    from slipwalk.cli import main
    from slipwalk.output import read_csv

    out = tmp_path / "o"
    assert main(["run", "paper-s2", "--out", str(out), "--no-figure", "--rate", "200"]) == 0
    data = np.load(out / "control.npz")
    assert data["com"].shape == (3, 2401) and data["contact_phase"][0] == "right"
    csv = read_csv(out / "control.csv")
    assert np.allclose(csv["com_x"], data["com"][0], atol=1e-9)
    assert np.allclose(csv["x_LF_z"], data["x_LF"][2], atol=1e-9)
    # a bad option value is a usage error, on every subcommand (cli/common.py)
    assert main(["run", "paper-s2", "--out", str(tmp_path / "p"), "--rate", "333"]) == 2


# stress-talos-3 (campaign seed 20261231): pushed back 50 ms before the right foot's
# touch-down, the plan moved that footstep 118 mm back; the swing's quintic asked it in
# those 50 ms (4.4 m/s, 270 m/s² at 0.3 mm off the floor): the joints saturated, the foot
# rose 34 mm and landed 80 ms late at 6.3 kN and slid 2.68 mm.
TALOS_3 = {
    "name": "talos-3",
    "duration": 3.6,
    "robot": {"model": "talos", "com_height": 0.88, "foot_length": 0.21, "foot_width": 0.13},
    "gait": {
        "sample_time": 0.05, "single_support": 0.5, "double_support": 0.3, "horizon": 40,
        "footsteps": 3, "max_step_length": 0.335, "min_step_width": 0.177,
        "max_step_width": 0.327, "double_support_zmp": "previous-foot",
    },
    "weights": {"beta": 1.0, "gamma": 71.455, "delta": 88.158},
    "friction": {"cone": "pyramid", "schedule": [{"t": 0.0, "mu": 0.8759}]},
    "command": [{"t": 0.0, "vx": 0.1427}],
}  # fmt: skip


def _pushed_swing(swing, k_push=63, dv=-0.204):
    """The right swing's references of talos-3's pushed sample ``k_push`` (its last before
    touch-down), the loop fed the LIPM's own state: (MPC target, the previous sample's,
    reference rows of that sample (pos, acc))."""
    from slipwalk.physics.control import FEET
    from slipwalk.physics.loop import PlanningLoop
    from slipwalk.scenario import parse

    loop = PlanningLoop(parse(TALOS_3), 1000.0, swing)
    com = np.zeros(6)
    targets = []
    while loop.k + 1 <= k_push:
        i = (loop.k + 1) * loop.r
        feet = {s: np.array([*loop.ref.feet[s][0][i, :2], loop.ref.yaw[s][i]]) for s in FEET}
        if loop.k + 1 == k_push:
            com[1] += dv
        plan = loop.sample(com[[0, 3]], com[[1, 4]], feet)
        targets.append(loop.walker.target())
        com = loop.walker.predict(com)
    assert plan.remaining == 1 and loop.swing[k_push * loop.r, 0]  # the right foot lands next
    rows = slice(k_push * loop.r, (k_push + 1) * loop.r + 1)
    p, _, a = loop.ref.feet["right"]
    return targets[-1], targets[-2], p[rows], a[rows]


def test_a_swing_re_aimed_beyond_its_reach_in_its_last_sample_lands_where_it_was_going():
    """A re-aim the swing cannot reach (its extra acceleration, ``QUINTIC_PEAK move / D²``
    over the ``D`` left, beyond ``SwingParams.reach``) is cut to what it can: the landing
    is committed where the foot was going, as the capture bound takes it."""
    from slipwalk.physics.control import QUINTIC_PEAK, reach

    target, before, p, a = _pushed_swing(SwingParams(reach=10.0))  # [m/s²] as measured
    assert np.hypot(*(target - before)[:2]) > 0.1  # the plan moved the footstep 118 mm
    most = 10.0 * 0.05**2 / QUINTIC_PEAK  # [m] 4.3 mm: what 10 m/s² more gives in 50 ms
    assert np.hypot(*(p[-1, :2] - before[:2])) <= most + 1e-9
    assert np.abs(a[:, 0]).max() < 12.0  # [m/s²] (it asked 270)
    # unbounded, the reference is today's quintic to the moved footstep
    free_target, _, free_p, free_a = _pushed_swing(SwingParams())
    np.testing.assert_allclose(free_p[-1, :2], free_target[:2], atol=1e-12)
    assert np.abs(free_a[:, 0]).max() > 200.0
    # a re-aim within reach is the plan's own target, the very array
    t = np.array([0.10, 0.0, 0.0])
    assert reach(np.array([0.1001, 0.0, 0.0]), t, 0.05, 10.0) is t
    assert reach(None, t, 0.05, 10.0) is t and reach(np.zeros(3), t, 0.05, None) is t


def test_swing_reach_is_validated_and_off_by_default():
    for bad in (0.0, -1.0, float("inf"), float("nan")):
        with pytest.raises(ParameterError, match="swing.reach"):
            SwingParams(reach=bad)
    # no cut by default: at 10 m/s² it mended talos-3 and talos-78 but made talos-123 and
    # talos-223 fall (docs/guide/humanoid.md)
    assert SwingParams().reach is None


def test_a_swing_re_aimed_late_lifts_the_sole_again_and_still_lands_at_rest():
    """Campaign seed 20270101, Talos 136: a push re-aimed the swing 0.26 m in its last
    0.2 s; on its way down the sole scuffed the floor and was taken as landed 0.19 m short,
    and the robot fell. A re-aim beyond ``SwingParams.relift`` in the swing's second half
    starts a new sextic over the time left, continuous up to acceleration, at rest on the
    floor at touch-down, its peak acceleration within ``SwingParams.relift_acceleration``."""
    from slipwalk.physics.control import SEXTIC_PEAK, SwingLift, lifts_again

    target, before, p, _ = _pushed_swing(SwingParams())  # talos-3: 118 mm in its last 50 ms
    _, _, q, _ = _pushed_swing(SwingParams(relift=None))
    z, z_off = p[:, 2], q[:, 2]
    assert z[0] == z_off[0] and z[-1] == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.diff(z_off) <= 1e-12)  # without: straight down to the floor
    most = (
        SwingParams().relift_acceleration * 0.05**2 / SEXTIC_PEAK
    )  # [m] the apex 10 m/s² allows in 50 ms: 1 mm
    up = z - z_off  # with: higher on the way down, by at most that apex
    assert up.min() > -1e-12 and 0.5 * most < up.max() < 1.01 * most
    # the rule: the second half of the swing, a move beyond relift
    aim, moved = np.zeros(3), np.array([0.12, 0.0, 0.0])
    assert lifts_again(aim, moved, 6, 12, 0.1) and lifts_again(aim, moved, 11, 12, 0.1)
    assert not lifts_again(aim, moved, 5, 12, 0.1)  # still rising: its apex is ahead
    assert not lifts_again(aim, moved / 2, 8, 12, 0.1) and not lifts_again(None, moved, 8, 12, 0.1)
    assert not lifts_again(aim, moved, 8, 12, None)
    # the height: continuous up to acceleration where it restarts, at rest at touch-down
    r, T = 50, 0.05
    lift = SwingLift(0.05, r, T)
    rows = [lift.tick(k, 12) for k in range(8)]
    lift.again(8, 12)
    rows += [lift.tick(k, 12) for k in range(8, 12)]
    for a, b in zip(rows[:-1], rows[1:], strict=True):
        for q_a, q_b in zip(a, b, strict=True):
            assert q_b[0] == pytest.approx(q_a[-1], abs=1e-9)
    z, dz, ddz = rows[-1]
    assert (z[-1], dz[-1], ddz[-1]) == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)
    plain = SwingLift(0.05, r, T)
    down = np.concatenate([plain.tick(k, 12)[0] for k in range(12)])
    up = np.concatenate([x[0] for x in rows]) - down
    most = (
        SwingParams().relift_acceleration * 0.2**2 / SEXTIC_PEAK
    )  # [m] the apex 10 m/s² allows in 0.2 s: 17 mm
    assert up.min() > -1e-12 and 0.5 * most < up.max() < 1.01 * most
    with pytest.raises(ParameterError, match="swing.relift"):
        SwingParams(relift=0.0)
    with pytest.raises(ParameterError, match="swing.relift_acceleration"):
        SwingParams(relift_acceleration=-1.0)
