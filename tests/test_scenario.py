"""Scenario files: the contract keys, strict validation, bundled scenarios."""

import textwrap
import warnings

import pytest

from slipwalk.errors import ScenarioError
from slipwalk.scenario import bundled, load, parse

BASE = textwrap.dedent(
    """
    name = "t"
    duration = 1.2
    [gait]
    sample_time = 0.1
    """
)


def parse_text(tmp_path, text):
    p = tmp_path / "s.toml"
    p.write_text(text)
    return load(p)


@pytest.mark.parametrize(
    "extra,field,words",
    [
        ("[gait]\nhorizn = 12\n", "gait.horizn", "did you mean 'horizon'"),
        ("[robot]\ncom_height = 'high'\n", "robot.com_height", "a number"),
        ("[robot]\ncom_height = -0.8\n", "robot.com_height", "> 0"),
        ("[friction]\nschedule = [ { t = 0.0, mu = -0.3 } ]\n", "friction.schedule[0].mu", "> 0"),
        (
            "[friction]\nschedule = [ { t = 0.0, mu = 0.5 }, { t = 0.0, mu = 0.4 } ]\n",
            "friction.schedule[1].t",
            "increase",
        ),
        ("[gait]\nsingle_support = 0.55\n", "gait.single_support", "nearest valid value: 0.5"),
        ("[gait]\nhorizon = 4\n", "gait.horizon", "at least one step"),
        ("[gait]\nmin_step_width = 0.5\n", "gait.min_step_width", "max_step_width"),
        ("[weights]\ngamma = -1.0\n", "weights.gamma", ">= 0"),
        ("[gait]\ndouble_support_zmp = 'left'\n", "gait.double_support_zmp", "previous-foot"),
        ("[friction]\ncone = 'circle'\n", "friction.cone", "pyramid"),
        ("[gait]\ncolour = 'red'\n", "gait.colour", "unknown key"),
        ("[[command]]\nt = 0.0\nvz = 1.0\n", "command[0].vz", "one of the keys"),
    ],
)
def test_bad_files_name_the_key(tmp_path, extra, field, words):
    text = BASE.replace("[gait]\nsample_time = 0.1\n", "") + extra
    if not extra.startswith("[gait]"):
        text = BASE + extra
    with pytest.raises(ScenarioError) as err:
        parse_text(tmp_path, text)
    assert err.value.field == field
    assert field in str(err.value) and words in str(err.value)


def test_a_step_width_against_a_default_names_the_default_and_whose():
    """A fresh user's Talos with min_step_width = 0.35 and no max_step_width read
    "expected a value <= gait.max_step_width = 0.3", a key the file never wrote: the error
    says the 0.3 m is Talos' default, and which key to set."""
    talos = {"duration": 2.0, "robot": {"model": "talos"}}
    with pytest.raises(ScenarioError) as err:
        parse({**talos, "gait": {"min_step_width": 0.35}})
    assert (err.value.field, err.value.value) == ("gait.min_step_width", 0.35)
    assert err.value.allowed == "a value <= gait.max_step_width (Talos' default 0.3 m)"
    assert "a larger gait.max_step_width" in str(err.value)
    with pytest.raises(ScenarioError, match=r"gait.max_step_width = 0.15 .*>= gait.min_step_width "
                       r"\(G1's default 0.16 m\)"):  # fmt: skip
        parse({"duration": 2.0, "robot": {"model": "g1"}, "gait": {"max_step_width": 0.15}})
    with pytest.raises(ScenarioError, match=r"max_step_width \(the default 0.4 m\)"):
        parse({"duration": 2.0, "gait": {"min_step_width": 0.45}})  # the point-mass biped's
    # both given: both the user's, said as before
    with pytest.raises(ScenarioError, match=r"<= gait.max_step_width = 0.32$"):
        parse({**talos, "gait": {"min_step_width": 0.35, "max_step_width": 0.32}})
    assert parse({**talos, "gait": {"min_step_width": 0.3}}).params.gait.max_step_width == 0.3


def test_an_error_on_a_key_the_file_does_not_set_says_it_is_the_default():
    """A fresh user's G1 file with only sample_time = 0.05 read "gait.horizon = 12 is
    invalid", a key it never wrote: the error says 12 is the default and which key to set;
    on a key the file gives, nothing is added."""
    g1 = {"duration": 2.0, "robot": {"model": "g1"}}
    with pytest.raises(ScenarioError) as err:
        parse({**g1, "gait": {"sample_time": 0.05}})
    assert (err.value.field, err.value.value) == ("gait.horizon", 12)
    assert err.value.hint == "the default: the file does not set gait.horizon"
    with pytest.raises(ScenarioError) as err:
        parse({**g1, "gait": {"sample_time": 0.05, "horizon": 12}})
    assert (err.value.field, err.value.hint) == ("gait.horizon", "")
    # a default off the new sample grid: its nearest valid value, and whose default it is
    with pytest.raises(ScenarioError) as err:
        parse({**g1, "gait": {"sample_time": 0.3}})
    assert err.value.field == "gait.single_support"
    assert err.value.hint.endswith("; the default: the file does not set gait.single_support")
    assert err.value.hint.startswith("nearest valid value")


def test_an_array_of_tables_written_as_one_table_says_how_to_write_it():
    """A fresh user's [command] (one table) read "expected an array": TOML's [[command]]."""
    with pytest.raises(ScenarioError) as err:
        parse({"duration": 2.0, "command": {"t": 0.0, "vx": 0.2}})
    assert (err.value.field, err.value.allowed) == ("command", "an array")
    assert err.value.hint == "in TOML, [[command]] for each entry"
    with pytest.raises(ScenarioError) as err:  # an array of numbers: no [[...]] to write
        parse({"duration": 2.0, "friction": {"patch": [{"x": {"a": 1.0}, "mu": 0.1}]}})
    assert (err.value.field, err.value.hint) == ("friction.patch[0].x", "")
    with pytest.raises(ScenarioError) as err:  # was "expected a value"
        parse({"duration": 2.0, "friction": {"ground_patch": [{"x": [0.5, 1.0]}]}})
    assert str(err.value) == (
        "friction.ground_patch[0].mu is missing: expected the patch's friction mu_av "
        "(the MPC is not told)"
    )


def test_estimator_keys_without_the_estimator_are_said_to_do_nothing(tmp_path):
    """A fresh user's [estimator] table (and adapt_delta) on a walk with
    ``estimate`` left "off" was accepted silently: the walk trusted friction.schedule."""
    from slipwalk.errors import SlipwalkWarning

    text = BASE + "[estimator]\ncorner = 0.002\n[friction]\nadapt_delta = 30.0\n"
    with pytest.warns(SlipwalkWarning) as got:
        parse_text(tmp_path, text)
    (w,) = got
    assert "estimator.corner, friction.adapt_delta" in str(w.message)
    assert 'friction.estimate = "online"' in str(w.message)
    online = text.replace("[friction]\n", '[friction]\nestimate = "online"\n')
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert parse_text(tmp_path, online).estimation.params.corner == 0.002
    # a dump of an online scenario (every key, at its default) turned "off": nothing to say
    dump = load("unknown-ice").to_dict()
    dump["friction"]["estimate"] = "off"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parse(dump)


def test_an_adaptive_timing_window_under_fixed_timing_is_said_to_do_nothing():
    """A fresh user's gait.min_single_support under the default fixed timing was accepted
    silently: every step took gait.single_support."""
    from slipwalk.errors import SlipwalkWarning

    gait = {"duration": 2.0, "gait": {"min_single_support": 0.3}}
    with pytest.warns(SlipwalkWarning) as got:
        parse(gait)
    (w,) = got
    assert str(w.message).startswith(
        'gait.min_single_support: read only with mpc.step_timing = "adaptive"'
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parse({**gait, "mpc": {"step_timing": "adaptive"}})
        parse(load("paper-s2").to_dict())  # a dump writes every key at its default


def test_duration_must_be_whole_samples(tmp_path):
    with pytest.raises(ScenarioError, match="duration"):
        parse_text(tmp_path, BASE.replace("1.2", "1.25"))


def test_bundled_scenarios_load_and_match_paper_claims():
    names = set(bundled())
    assert {"paper-s1-beta", "paper-s1-gamma", "paper-s2"} <= names
    assert {f"paper-s1-delta-{d}" for d in (1, 10, 50, 100, 200)} <= names
    s2 = load("paper-s2")
    assert s2.friction.at(4.1) == 0.56 and s2.friction.at(4.2) == 0.23
    assert s2.duration == 12.0 and load("paper-s1-beta").duration == 13.2
    assert load("paper-s1-beta").command.at(2.4) == (1.0, 0.0)
    assert load("paper-s1-beta").command.at(9.6) == (0.0, 0.0)


def test_defaults_are_resolved():
    s = parse({"duration": 1.2})
    d = s.to_dict()
    assert d["gait"]["horizon"] == 12 and d["weights"]["alpha"] == 1e-6
    assert d["friction"]["schedule"] == [{"t": 0.0, "mu": 0.7}]


def test_friction_change_point_takes_the_lower():
    s = parse(
        {"duration": 1.2, "friction": {"schedule": [{"t": 0.0, "mu": 0.3}, {"t": 0.5, "mu": 0.6}]}}
    )
    assert s.friction.at(0.5) == 0.3 and s.friction.at(0.50001) == 0.6
