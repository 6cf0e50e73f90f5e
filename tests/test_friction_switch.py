"""``friction_constraints = false``: the same MPC without friction rows (Herdt 2010)."""

import dataclasses

import pytest

from slipwalk.errors import ParameterError
from slipwalk.mpc import WalkingMPC
from slipwalk.mpc.gait import Side
from slipwalk.params import MPCParams
from slipwalk.scenario import load, parse
from slipwalk.scenario.closed_loop import simulate


def test_switch_removes_only_the_friction_rows():
    on = WalkingMPC(MPCParams()).parametric(0, Side.RIGHT)
    off = WalkingMPC(MPCParams(friction_constraints=False)).parametric(0, Side.RIGHT)
    names_on = [b.name for b in on.blocks]
    names_off = [b.name for b in off.blocks]
    assert "friction_x" in names_on and "friction_y" in names_on
    assert names_off == [n for n in names_on if not n.startswith("friction")]
    assert (on.H == off.H).all()
    assert off.A.shape[0] == on.A.shape[0] - 2 * MPCParams().gait.horizon


def test_scenario_key_round_trips():
    s = load("paper-s2")
    assert s.params.friction_constraints and s.to_dict()["mpc"]["friction_constraints"] is True
    data = s.to_dict()
    data["mpc"]["friction_constraints"] = False
    blind = parse(data)
    assert blind.params.friction_constraints is False
    assert blind.to_dict()["mpc"]["friction_constraints"] is False


def test_switch_is_validated():
    with pytest.raises(ParameterError, match="friction_constraints"):
        MPCParams(friction_constraints=1)
    data = load("paper-s2").to_dict()
    data["mpc"]["friction_constraints"] = "no"
    with pytest.raises(ParameterError, match="mpc.friction_constraints"):
        parse(data)


def test_blind_pattern_exceeds_the_slippery_floor():
    """Scenario 2 after the drop (mu_av 0.23): only the friction-aware MPC stays inside."""
    s = load("paper-s2")
    p = s.params
    blind = dataclasses.replace(
        s,
        params=dataclasses.replace(
            p, weights=dataclasses.replace(p.weights, delta=0.0), friction_constraints=False
        ),
    )
    for scen, aware in ((s, True), (blind, False)):
        r = simulate(scen)
        late = r["t"] > 4.2 + 1e-9
        peak = max(abs(r["rcof_x"][late]).max(), abs(r["rcof_y"][late]).max())
        assert (peak <= 0.23 * 2**0.5 / 2 + 1e-6) == aware
