"""Figures a reader understands without the code (issue 9, item 8): every mark in a
legend, colours told apart, the RCoF against the limit of the same quantity, windows
labelled in words, both axes of every panel readable."""

import importlib.util
import re

import matplotlib.colors as mcolors
import numpy as np
import pytest

from slipwalk import load, plotting, simulate
from slipwalk.paper.claims import DELTAS, STEADY


@pytest.fixture(scope="module")
def s2():
    return simulate(load("paper-s2"))


def _legend_texts(fig) -> list[str]:
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    return [t.get_text() for leg in legends for t in leg.get_texts()]


def test_initial_foot_outline_is_in_the_legend(s2):
    fig = plotting.three_panels(s2, "title")
    assert "left foot at t = 0" in _legend_texts(fig)
    dashed = [p for ax in fig.axes for p in ax.patches if p.get_linestyle() == "--"]
    assert dashed and {p.get_xy() for p in dashed} == {dashed[0].get_xy()}  # one foot (per row)
    assert not any(p.get_fill() for p in dashed)  # an outline, as the entry says


def test_shaded_windows_are_labelled_in_words(s2):
    fig = plotting.three_panels(s2, "title", [(STEADY, "steady walking")])
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert "steady walking" in texts
    from slipwalk.paper.figures import WINDOWS

    labels = [label for windows in WINDOWS.values() for _, label in windows]
    assert len(labels) == 3 and not any(re.search(r"C\d", label) for label in labels)


def test_fig5_colours_apart_and_rcof_per_axis_against_the_per_axis_limit(paper_runs):
    runs = [(d, paper_runs[n]) for d, n in DELTAS]
    fig = plotting.delta_sweep(runs, "title")
    ax_v, ax_x, ax_y = fig.axes
    lines = [ln for ln in ax_v.lines if ln.get_label().startswith("$\\delta$")]
    colours = [mcolors.to_rgb(ln.get_color()) for ln in lines]
    assert len(lines) == len(DELTAS)
    for i in range(len(colours)):  # each pair differs clearly (not two shades of purple)
        for j in range(i):
            assert np.abs(np.subtract(colours[i], colours[j])).sum() > 0.3, (i, j)
    mu_ap = paper_runs[DELTAS[0][1]]["mu_av"][0] * np.sqrt(0.5)
    for ax, column in ((ax_x, "rcof_x"), (ax_y, "rcof_y")):
        drawn = [ln for ln in ax.lines if ln.get_label().startswith("$\\delta$")]
        for (_, run), ln in zip(runs, drawn, strict=True):
            np.testing.assert_allclose(ln.get_ydata(), np.abs(run[column]))  # per axis, no norm
        limit = next(ln for ln in ax.lines if "per axis" in ln.get_label())
        np.testing.assert_allclose(limit.get_ydata(), mu_ap)


def test_overview_y_label_names_both_velocities_when_both_are_plotted(s2):
    import dataclasses

    from slipwalk.scenario.schedule import CommandSchedule, FrictionSchedule

    sideways = dataclasses.replace(
        s2.scenario, duration=2.4, command=CommandSchedule((0.0,), (0.5,), (0.1,)),
        friction=FrictionSchedule.constant(0.56),
    )  # fmt: skip
    ax = plotting.overview(simulate(sideways)).axes[0]
    assert "c_y" in ax.get_ylabel() and "c_x" in ax.get_ylabel()
    assert "c_y" not in plotting.overview(s2).axes[0].get_ylabel()


@pytest.mark.skipif(importlib.util.find_spec("mujoco") is None, reason="mujoco extra")
def test_validation_panels_have_time_ticks_and_the_floor_line_on_top():
    import dataclasses

    from slipwalk.physics.validation import friction_blind, validate
    from slipwalk.scenario.schedule import FrictionSchedule

    short = dataclasses.replace(
        load("paper-s2"), duration=2.4, friction=FrictionSchedule.constant(0.3)
    )
    reps = [("aware", validate(short)), ("blind", validate(friction_blind(short)))]
    fig = plotting.validation(reps, "title")
    fig.canvas.draw()
    for ax in fig.axes:
        labels = [t.get_text() for t in ax.get_xticklabels() if t.get_visible()]
        assert any(labels) and "time" in ax.get_xlabel()
    ax_ratio = fig.axes[1]
    floor = next(ln for ln in ax_ratio.lines if "floor" in ln.get_label())
    points = [ln for ln in ax_ratio.lines if ln is not floor]
    assert all(floor.get_zorder() > ln.get_zorder() for ln in points)
    assert points[1].get_markerfacecolor() == "none"  # hollow: the line shows through
