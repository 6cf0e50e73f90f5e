"""Regression tests against the paper: one per claim of shared/spec/paper-claims.md.

Each test cites the figure and the sentence of Khadiv et al. 2017 (section IV) it
checks, and evaluates the claim's band from the closed-loop runs' own outputs (the
same functions ``slipwalk reproduce`` reports with). Windows are on the sample end
time t, ``start <= t < stop``.
"""

import numpy as np
import pytest

from slipwalk.paper import claims
from slipwalk.paper.claims import AFTER, BEFORE, STEADY, RunData


@pytest.fixture(scope="session")
def data(paper_runs):
    return {name: RunData.from_run(run) for name, run in paper_runs.items()}


def _steady(run, column):
    return run[column][run.window(STEADY)]


def test_c1a_speed_tracked(data):
    """Fig. 3 (a): "As it can be observed in Fig. 3 (a), the walking velocity is tracked well."

    Mean vx in the steady window (6.0 <= t < 9.6 s), beta = 1, gamma = delta = 0.
    """
    v = _steady(data[claims.BETA], "com_vx").mean()
    assert 0.95 <= v <= 1.05
    assert claims.BY_ID["C1a"].evaluate(data).passed


def test_c1b_max_rcof_about_0_2(data):
    """Fig. 3 (b): "the maximum RCoF during steady walking with v=1m/s is increased from
    about 0.2 to 0.35" (0.2 is the gamma = 0 run of fig. 3)."""
    r = data[claims.BETA]
    peak = np.hypot(_steady(r, "rcof_x"), _steady(r, "rcof_y")).max()
    assert 0.15 <= peak <= 0.25
    assert claims.BY_ID["C1b"].evaluate(data).passed


def test_c1c_zmp_on_the_edges(data):
    """Fig. 3 (c): "the ZMP moves most of the time on the boundaries of the support polygon".

    Share of single-support samples in the window whose ZMP is within 5 mm of its box
    edge in x: over one half.
    """
    r = data[claims.BETA]
    sel = r.window(STEADY) & (r["phase"] == "SS")
    margin = r.foot_length / 2 - np.abs(r["zmp_x"][sel] - r["support_x"][sel])
    assert sel.sum() == 30  # 36 samples in 3.6 s, five of each six are single support
    assert np.all(margin >= -1e-6)  # the ZMP box holds at the samples
    assert np.mean(margin <= 0.005) > 0.5
    assert claims.BY_ID["C1c"].evaluate(data).passed


def test_c2a_mean_speed_tracks_with_more_fluctuation(data):
    """Fig. 4 (a): "although the fluctuations on the actual velocity is increased compare to
    Fig. 3 (a), the mean walking velocity tracks the desired velocity well."

    gamma = 100: mean vx in 0.93 to 1.05 m/s and a min-max spread above fig. 3's.
    """
    g, b = _steady(data[claims.GAMMA], "com_vx"), _steady(data[claims.BETA], "com_vx")
    assert 0.93 <= g.mean() <= 1.05
    assert np.ptp(g) > np.ptp(b)
    assert claims.BY_ID["C2a"].evaluate(data).passed


def test_c2b_max_rcof_rises_to_0_35(data):
    """Fig. 4 (b): "the maximum RCoF during steady walking with v=1m/s is increased from
    about 0.2 to 0.35." Band 0.27 to 0.40 and above C1b."""
    peaks = {
        n: np.hypot(_steady(data[n], "rcof_x"), _steady(data[n], "rcof_y")).max()
        for n in (claims.BETA, claims.GAMMA)
    }
    assert 0.27 <= peaks[claims.GAMMA] <= 0.40
    assert peaks[claims.GAMMA] > peaks[claims.BETA]
    assert claims.BY_ID["C2b"].evaluate(data).passed


def test_c2c_zmp_near_the_foot_centre(data):
    """Fig. 4 (c): "enforcing the ZMP trajectory to be close to the center of the support
    polygon during walking (Fig. 4 (c))". Mean |zmp_x - centre x| over SS samples < 3 cm."""
    r = data[claims.GAMMA]
    sel = r.window(STEADY) & (r["phase"] == "SS")
    assert np.abs(r["zmp_x"][sel] - r["support_x"][sel]).mean() < 0.03
    assert claims.BY_ID["C2c"].evaluate(data).passed


def test_c3a_more_delta_slower_walking(data):
    """Fig. 5 (a): "by increasing the RCoF weight, the quality of walking velocity tracking
    is degraded considerably." Mean vx strictly decreasing over delta 0, 1, 10, 50, 100, 200."""
    speeds = [_steady(data[name], "com_vx").mean() for _, name in claims.DELTAS]
    assert [d for d, _ in claims.DELTAS] == [0, 1, 10, 50, 100, 200]
    assert np.all(np.diff(speeds) < 0)
    assert claims.BY_ID["C3a"].evaluate(data).passed


def test_c3b_rcof_below_0_1_at_about_0_4_m_s(data):
    """Fig. 5 (b): "for decreasing the RCoF from 0.35 to less than 0.1, we need to decrease
    the walking velocity from 1 m/s to around 0.4 m/s." delta = 200, steady window."""
    r = data["paper-s1-delta-200"]
    assert np.hypot(_steady(r, "rcof_x"), _steady(r, "rcof_y")).max() < 0.1
    assert 0.3 <= _steady(r, "com_vx").mean() <= 0.5
    assert claims.BY_ID["C3b"].evaluate(data).passed


def test_c3c_zmp_approaches_the_com(data):
    """Fig. 6: "the ZMP needs also to approach the CoM to decrease the RCoF (see Fig. 6)."

    Mean |com_x - zmp_x| in the steady window at delta = 100 below that at delta = 0.
    """

    def gap(r):
        return np.abs(_steady(r, "com_x") - _steady(r, "zmp_x")).mean()

    assert gap(data["paper-s1-delta-100"]) < gap(data[claims.GAMMA])
    assert claims.BY_ID["C3c"].evaluate(data).passed


def test_c4a_rcof_brought_below_0_16(data):
    """Fig. 7 (b): "the actual walking velocity is reduced (Fig 7 (a)) to bring the RCoF
    below 0.16 (Fig 7 (b))." At every sample, |rcof_x| and |rcof_y| <= mu_av sqrt(2)/2."""
    r = data[claims.S2]
    limit = r["mu_av"] * np.sqrt(2) / 2
    assert r.mu_ap_factor == pytest.approx(np.sqrt(2) / 2)  # the paper's square pyramid
    assert limit.min() == pytest.approx(0.163, abs=5e-4)  # the slippery part
    assert np.all(np.abs(r["rcof_x"]) <= limit + 1e-6)
    assert np.all(np.abs(r["rcof_y"]) <= limit + 1e-6)
    assert claims.BY_ID["C4a"].evaluate(data).passed


def test_c4b_walking_speed_reduced(data):
    """Fig. 7 (a): "once the robot enters the slippery terrain, the actual walking velocity
    is reduced". Mean vx after (6 <= t < 12 s) at most 0.85 x before (2.4 <= t < 4.2 s)."""
    r = data[claims.S2]
    before = r["com_vx"][r.window(BEFORE)].mean()
    after = r["com_vx"][r.window(AFTER)].mean()
    assert after <= 0.85 * before
    assert claims.BY_ID["C4b"].evaluate(data).passed


def test_c4c_step_length_reduced(data):
    """Fig. 7 (c): "This is achieved by decreasing the step length ..."

    Mean length of the steps landing after, against those landing before.
    """
    fs = data[claims.S2].footsteps
    length, t_land = np.diff(fs["x"]), fs["t_land"][1:]
    before = length[(t_land >= BEFORE[0]) & (t_land < BEFORE[1])]
    after = length[(t_land >= AFTER[0]) & (t_land < AFTER[1])]
    assert before.size == 3 and after.size == 10  # 0.6 s steps: 2.4, 3.0, 3.6; 6.0 .. 11.4
    assert after.mean() < before.mean()
    assert claims.BY_ID["C4c"].evaluate(data).passed


def test_c4d_zmp_moves_heel_to_toe(data):
    """Fig. 7 (c): "... and letting the ZMP move from heel to toe such that the distance
    between the ZMP and CoM is reduced (Fig 7 (c))."

    Per foot whose assigned samples all lie in the window (previous-foot mode: a DS sample
    belongs to the previous foot), travel = zmp_x(last) - zmp_x(first); mean per window:
    at least 5 cm after and at least three times the travel before.
    """
    r = data[claims.S2]
    groups = claims.foot_groups(r)
    # every stay on a foot is one DS sample of the next step plus five SS samples before it
    assert all(len(g) == 6 for g in groups[1:-1])
    assert all(r["phase"][g[-1]] == "DS" for g in groups[1:-1])
    travel = {}
    for name, span in (("before", BEFORE), ("after", AFTER)):
        w = r.window(span)
        travel[name] = np.mean([r["zmp_x"][g[-1]] - r["zmp_x"][g[0]] for g in groups if w[g].all()])
    assert travel["after"] >= 0.05
    assert travel["after"] >= 3 * travel["before"]
    assert claims.BY_ID["C4d"].evaluate(data).passed


def test_every_claim_of_the_spec_has_a_check():
    ids = [c.id for c in claims.CLAIMS]
    want = "C1a C1b C1c C2a C2b C2c C3a C3b C3c C4a C4b C4c C4d".split()
    assert ids == want
    assert all(c.quote and c.figure.startswith("fig.") for c in claims.CLAIMS)


def test_a_failing_claim_is_reported(data):
    """A claim outside its band reads as failed, not as an error (C1a on the delta-200 run)."""
    slow = dict(data)
    slow[claims.BETA] = data["paper-s1-delta-200"]
    result = claims.BY_ID["C1a"].evaluate(slow)
    assert not result.passed and "0.37" in result.measured
