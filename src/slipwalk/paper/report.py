"""The reproduction report as Markdown and as self-contained HTML (figures embedded).

The HTML is the Markdown rendered by Python-Markdown, every PNG embedded as a data URI;
both come from the same data (the runs' resolved scenarios and the claim results), no
number is typed in here. A figure's title is drawn in its image; the report's heading
over it is the short label (``Fig. 3``), not the title again.
"""

from __future__ import annotations

import base64
import re
from collections.abc import Sequence
from pathlib import Path

import markdown as _markdown

from . import beyond
from .claims import AFTER, BEFORE, STEADY
from .experiment import said
from .figures import Figure
from .reproduction import Reproduction
from .tables import Table, table_md


def claims_table(rep: Reproduction) -> Table:
    """The claims table: id, figure, the paper's words, our measurement, band, result."""
    header = ["id", "figure", "the paper says", "measured (ours)", "band", "result"]
    rows = [
        [r.id, r.figure, r.paper_says, r.measured, r.band, "pass" if r.passed else "FAIL"]
        for r in rep.results
    ]
    return header, rows


def _schedule(times: Sequence[float], values: Sequence[str]) -> str:
    return ", ".join(f"{v} from {t:g} s" for t, v in zip(times, values, strict=True))


def common_parameters(rep: Reproduction) -> Table:
    """Table I and the settings every run shares (taken from the runs' scenarios)."""
    params = [r.scenario.params for r in rep.runs.values()]

    def same(get) -> str:
        values = {str(get(q)) for q in params}
        return values.pop() if len(values) == 1 else "differs per scenario"

    rows = [
        ["T", "sample time", same(lambda q: f"{q.gait.sample_time:g} s")],
        ["h", "CoM (LIPM) height", same(lambda q: f"{q.robot.com_height:g} m")],
        ["T_ss", "single support", same(lambda q: f"{q.gait.single_support:g} s")],
        ["T_ds", "double support", same(lambda q: f"{q.gait.double_support:g} s")],
        [
            "a x b",
            "foot length x width",
            same(lambda q: f"{q.robot.foot_length:g} x {q.robot.foot_width:g} m"),
        ],  # fmt: skip
        ["L_max", "maximum step length", same(lambda q: f"{q.gait.max_step_length:g} m")],
        [
            "W_min, W_max",
            "step width bounds",
            same(lambda q: f"{q.gait.min_step_width:g}, {q.gait.max_step_width:g} m"),
        ],  # fmt: skip
        [
            "N, m",
            "horizon samples, planned footsteps",
            same(lambda q: f"{q.gait.horizon}, {q.gait.footsteps}"),
        ],  # fmt: skip
        ["", "double-support ZMP", same(lambda q: q.gait.double_support_zmp)],
        [
            "",
            "friction cone",
            same(
                lambda q: (
                    f"{q.cone.kind} ({q.cone.facets} facets), "
                    f"mu_ap = {q.cone.inner_factor:.4f} mu_av"
                )
            ),
        ],  # fmt: skip
        ["alpha", "jerk regulariser", same(lambda q: f"{q.weights.alpha:g}")],
        ["", "footstep regulariser", same(lambda q: f"{q.weights.footstep:g}")],
        ["", "terminal DCM constraint", same(lambda q: str(q.terminal_constraint).lower())],
        ["", "solver", rep.solver],
    ]
    return ["symbol", "parameter", "value"], rows


def scenario_parameters(rep: Reproduction) -> Table:
    """One row per run: weights, friction, command [m/s], duration [s], steps, run time [s]."""
    header = ["scenario", "beta", "gamma", "delta", "mu_av (told the MPC)", "command vx",
              "duration", "steps", "run time"]  # fmt: skip
    rows = []
    for name, run in rep.runs.items():
        s, w = run.scenario, run.scenario.params.weights
        rows.append(
            [
                name,
                f"{w.beta:g}",
                f"{w.gamma:g}",
                f"{w.delta:g}",
                _schedule(s.friction.times, [f"{m:g}" for m in s.friction.mu]),
                _schedule(s.command.times, [f"{v:g} m/s" for v in s.command.vx]),
                f"{s.duration:g} s",
                str(len(run.footsteps["x"]) - 1),
                f"{run.wall_time:.2f} s",
            ]
        )
    return header, rows


def _verdict(rep: Reproduction) -> str:
    n = len(rep.results)
    ok = n - len(rep.failed)
    text = f"{ok} of {n} claims inside their bands"
    return text + (f"; outside: {', '.join(rep.failed)}" if rep.failed else "")


def _png(rep: Reproduction, name: str):
    return next(p for p in rep.figures[name] if p.suffix == ".png")


def _span(span: tuple[float, float]) -> str:
    return f"{span[0]:g}-{span[1]:g} s"


def _intro(rep: Reproduction) -> list[str]:
    loops = [r.wall_time for r in rep.runs.values()]
    took = f"{min(loops):.2f} to {max(loops):.2f} s each" if loops else "none"
    whole = (
        f"the whole `reproduce` {rep.cpu:.0f} s of CPU time, {rep.elapsed:.0f} s of wall time "
        "(see [Time](#time))"
        if rep.timings
        else f"the whole `reproduce` {rep.elapsed:.1f} s of wall time"
    )
    return [
        "Khadiv, Moosavian, Herzog, Righetti, *Pattern Generation for Walking on Slippery "
        "Terrains* (2017), section IV, redrawn from slipwalk's own closed-loop runs.",
        f"{rep.made_with}: {len(rep.runs)} paper runs (their closed loops {took}); {whole}. "
        f"**{_verdict(rep)}.**",
        "Windows are on the sample end time t (start <= t < stop): steady walking "
        f"{_span(STEADY)} in scenario 1; {_span(BEFORE)} (before) and {_span(AFTER)} (after) "
        "in scenario 2. "
        "Claims, bands and measurements: `docs/spec/paper-claims.md`; "
        "the code: `slipwalk.paper.claims`.",
    ]


def markdown(rep: Reproduction, figures: Sequence[Figure]) -> str:
    """``report.md``: parameters, the claims table, the figures, the MuJoCo table."""
    parts = ["# Reproduction of Khadiv et al. 2017", *_intro(rep)]
    parts += ["## Parameters", "Shared by every run (the paper's Table I and our settings):"]
    parts += [table_md(common_parameters(rep)), "Per scenario:", table_md(scenario_parameters(rep))]
    parts += ["## Claims", table_md(claims_table(rep))]
    parts += ["## Figures"]
    for f in figures:
        files = ", ".join(f"[{p.suffix[1:].upper()}]({p.name})" for p in rep.figures[f.name])
        text = rep.captions[f.name]
        parts += [f"### Fig. {f.number}", f"![{text}]({_png(rep, f.name).name})", files]
    if rep.beyond:
        parts += ["## Beyond the paper: turning, start pose, footstep plans", BEYOND_TEXT]
        for e in beyond.EXTRAS:
            files = ", ".join(f"[{p.suffix[1:].upper()}]({p.name})" for p in rep.figures[e.name])
            text = rep.captions[e.name]
            parts += [
                f"### {', '.join(e.scenarios)}",
                rep.notes[e.name],
                f"![{text}]({_png(rep, e.name).name})",
                files,
            ]
    exp = rep.experiment
    if exp is not None:
        parts += ["## Does it slip? Scenario 2 replayed in MuJoCo", EXPERIMENT_TEXT]
        parts += [table_md(exp.table()), f"{exp.verdict_line}."]
        png = _png(rep, "validation")
        parts += [f"![slip per contact and force ratio against mu]({png.name})"]
    parts += humanoid_markdown(rep)
    parts += unknown_markdown(rep)
    parts += time_markdown(rep)
    parts += [
        "## Files",
        "Each run's `trajectory.csv`, `footsteps.csv` and `summary.json` are in the folder "
        "named after its scenario (those beyond the paper too); `claims.json` holds the "
        "table above as data"
        + (
            "; `validation.csv` the MuJoCo table, `unknown-floor.csv` the unknown-floor one."
            if exp is not None
            else "."
        ),
    ]
    return "\n\n".join(parts) + "\n"


BEYOND_TEXT = (
    "Not in the paper: the same MPC with feet that turn (yaws decided first, every "
    "constraint in the frame of its foot, the friction pyramid turned with the stance "
    "foot), commands in the robot's heading frame, stride tracking and a footstep plan "
    "(docs/guide/turning.md). Every sample of these runs is inside its turned ZMP box and "
    "friction pyramid; each figure's numbers are measured from its runs."
)

EXPERIMENT_TEXT = (
    "The pattern of scenario 2 (friction-aware) and the same MPC with the friction terms "
    "off (delta = 0, no friction constraints: Herdt et al. 2010, friction-blind) replayed "
    "on a simulated biped whose ground reaction forces come from MuJoCo's contact solver, "
    "on the scenario's own floor. Slip is the distance a foot travels while on the floor."
)


def humanoid_text(exp) -> str:
    """What the Talos section says above its table: the plan's figures (the LIPM's, on the
    slippery floor, read from the friction-aware run) apart from the robot's (measured in
    MuJoCo, in the table)."""
    s = exp.aware.run.scenario
    ratio, speed = exp.plan_on_slippery(exp.aware)
    ground = s.real_ground
    floor = ", then ".join(
        f"{m:g}" + (f" from {t:g} s" if t else "")
        for t, m in zip(ground.times, ground.mu, strict=True)
    )
    mu = f"mu {exp.slippery_mu:g}"
    plan = (
        f"the friction-aware plan's largest force ratio on {mu} is {ratio:.3f}, "
        f"{100 * (1 - ratio / exp.slippery_mu):.0f} % below it, at {speed:.2f} m/s"
        if ratio == ratio
        else f"the run ends before the plan reaches {mu}"
    )
    return (
        "Talos (PAL Robotics, 90 kg, from example-robot-data) in MuJoCo walks the Talos version "
        f"of scenario 2 ({s.command.vx[0]:g} m/s asked; floor mu {floor}, known in advance) "
        f"with the friction-aware pattern (delta = {s.params.weights.delta:g}) and with the "
        "friction-blind one (delta = 0, no friction rows). The plan's figures are the LIPM's: "
        f"{plan}. The table's are the robot's, measured in MuJoCo (contact forces from its "
        f"solver), but for the plan's ratio beside them. {_control_text(exp.aware)} "
        "Slip: how far a sole slides at its contact points while it carries at least 5 % of "
        "the weight (a roll over an edge is not a slide); see docs/guide/humanoid.md."
    )


def _control_text(walk) -> str:
    """How a humanoid walk was controlled, read from its parameters."""
    p, s = walk.params, walk.run.scenario
    sim = p.simulation
    plan = (
        f"The MPC re-plans every {s.params.gait.sample_time:g} s from the measured CoM and the "
        "soles where they landed"
        if walk.in_loop
        else "The pattern was planned beforehand and is replayed"
    )
    physics = (
        f"{1e3 * sim.timestep:g} ms physics, {1e3 * sim.contact_timeconst:g} ms contact time "
        "constant"
    )
    if walk.controller == "torque":
        return (
            f"{plan}; the torque-level whole-body controller solves an inverse-dynamics QP at "
            f"{p.torque.rate:g} Hz, each sole's four corners in the told friction times "
            f"{p.torque.friction_margin:g} (the friction-blind robot's at the first floor's), "
            f"and drives MuJoCo's motors ({physics})."
        )
    return (
        f"{plan}; whole-body IK (mink) at {p.rate:g} Hz on position servos, DCM feedback "
        f"{'on' if p.balance.enabled else 'off'} ({physics})."
    )


CONTROLLERS_TEXT = (
    "Every humanoid scenario (Talos; G1 in g1-walk), friction-aware and friction-blind, "
    "with both whole-body "
    "controllers: torque (the default: inverse dynamics, contact forces in the friction "
    "cones) and position (whole-body IK on position servos, which cannot bound the contact "
    "forces). Where the friction-blind plan never asks more than the floor gives (talos-turn, "
    "on 0.56 throughout) nothing is expected of it: its column says n/a and how much of the "
    "floor's friction it asked; talos-turn-ice turns onto ice. The last column is the "
    "friction-aware walk's CPU time over MuJoCo's own stepping of it (bare `mj_step`s of the "
    "same robot, timed along the walk): what the walk costs per unit of physics, which the "
    "machine's load moves little (its CPU time over the walked time moves with the load)."
)


UNKNOWN_TEXT = (
    "Scenario 2's drop to mu 0.23 at 4.2 s, but unannounced (`unknown-ice`: the MPC is told "
    "0.56 throughout), walked by the point-mass biped, and talos-s2's gait on a floor dropping to "
    "0.05 at 4.8 s, below the 0.054 its plan asks, unannounced (`talos-unknown-ice`: the MPC "
    "and the torque controller's cones are told 0.56), walked by Talos, each in MuJoCo three ways: the friction known in advance (the "
    "oracle), unknown, and unknown but estimated on line from what the "
    "robot measures (contact forces and moments, the soles' velocities: "
    '`[friction] estimate = "online"`, docs/guide/estimation.md). Slip detection is the '
    "estimator's rule (a loaded sole's contact above 10 mm/s for 3 ms, or creeping 0.05 mm "
    "below that); the first slip is the simulator's truth (a loaded sole moving above "
    "1 mm/s for more than 0.1 mm)."
)


def _unknown_verdict(exp) -> str:
    return said(exp.verdict)


def unknown_markdown(rep: Reproduction) -> list[str]:
    """The unknown-floor experiment's section, or nothing when it did not run."""
    exp = rep.unknown_floor
    if exp is None:
        return []
    return [
        "## Unknown floor: the friction estimated on line",
        UNKNOWN_TEXT,
        table_md(exp.table()),
        f"{_unknown_verdict(exp)}.",
        f"![the estimate against the real floor; slip and speed of the three walks]"
        f"({_png(rep, 'unknown-floor').name})",
    ]


def humanoid_markdown(rep: Reproduction) -> list[str]:
    """The Talos experiment's section, or nothing when it did not run."""
    exp = rep.humanoid
    if exp is None:
        return []
    parts = ["## Does a humanoid slip, or fall? Talos in MuJoCo", humanoid_text(exp)]
    parts += [table_md(exp.table()), f"{exp.verdict_line}."]
    parts += [f"![Talos: slip, force ratio, CoP margin, DCM error]({_png(rep, 'humanoid').name})"]
    if "humanoid-frames" in rep.figures:
        parts += [f"![frames of both walks]({_png(rep, 'humanoid-frames').name})"]
    return parts + controllers_markdown(rep)


def controllers_markdown(rep: Reproduction) -> list[str]:
    """The two controllers' table, or nothing when it did not run."""
    cmp = rep.controllers
    if cmp is None:
        return []
    return [
        "### Torque and position control, every humanoid scenario",
        CONTROLLERS_TEXT,
        table_md(cmp.table()),
        f"{cmp.verdict_line}.",
    ]


TIME_TEXT = (
    "CPU time is the work done, by this process and its worker processes (`--jobs`); the "
    "wall time is that work over the cores it got, and grows with whatever else the machine "
    "runs."
)


def timing_table(rep: Reproduction) -> Table:
    """One row per stage of ``reproduce``: CPU and wall time [s], and the total."""
    rows = [[t.stage, f"{t.cpu:.1f}", f"{t.wall:.1f}"] for t in rep.timings]
    rows.append(["in all", f"{rep.cpu:.1f}", f"{rep.elapsed:.1f}"])
    return ["stage", "CPU time [s]", "wall time [s]"], rows


def time_markdown(rep: Reproduction) -> list[str]:
    """The Time section: each stage's CPU and wall time."""
    if not rep.timings:
        return []
    return ["## Time", TIME_TEXT, table_md(timing_table(rep))]


def humanoid_cpu(rep: Reproduction) -> float:
    """[s] the CPU time of the humanoid walks (the stages ``--no-humanoid`` skips)."""
    return sum(t.cpu for t in rep.timings if t.humanoid)


def times_sentence(rep: Reproduction) -> str:
    """What the README's quick start says of the time ``reproduce`` takes, measured by
    ``rep`` (CPU time: it grows little with the machine's load, the wall time does)."""
    walks = humanoid_cpu(rep)
    rest = rep.cpu - walks
    text = (
        f"Measured by the `reproduce` that wrote the tables below: {rest:.0f} s of CPU time "
        "without the Talos and G1 walks (`--no-humanoid`)"
    )
    if walks > 0:
        text += f"; the walks add {walks:.0f} s of CPU time ({walks / 60:.0f} min)"
    return text + (
        f". In wall time it took {rep.elapsed:.0f} s here: the CPU time over the cores it "
        "gets (`--jobs N`, default one process per core), more on a loaded machine."
    )


_CSS = """
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em;
       color: #222; line-height: 1.4; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.3em 0.6em; text-align: left; vertical-align: top; }
th { background: #eee; }
td.pass { color: #1a7f37; font-weight: bold; } td.fail { color: #c62828; font-weight: bold; }
img { max-width: 100%; border: 1px solid #ddd; }
"""


def html(rep: Reproduction, figures: Sequence[Figure]) -> str:
    """The report as one HTML file: ``report.md`` rendered (Python-Markdown, tables), every
    PNG it shows embedded as a base64 data URI."""
    body = _markdown.markdown(markdown(rep, figures), extensions=["tables"], output_format="html")
    for word, cls in (("<td>pass</td>", "pass"), ("<td>FAIL</td>", "fail")):
        body = body.replace(word, f'<td class="{cls}">{word[4:-5]}</td>')
    pngs = {p.name: p for paths in rep.figures.values() for p in paths if p.suffix == ".png"}

    def embed(m: re.Match[str]) -> str:
        data = base64.b64encode(Path(pngs[m.group(2)]).read_bytes()).decode("ascii")
        return f'{m.group(1)}"data:image/png;base64,{data}"'

    body = re.sub(r'(<img [^>]*src=)"([^"]+\.png)"', embed, body)
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>slipwalk: reproduction of Khadiv et al. 2017</title><style>{_CSS}</style>"
        "</head><body>\n" + body + "\n</body></html>\n"
    )


def readme_block(
    rep: Reproduction, figure: Figure, image: str, command: str, validation_image: str | None = None
) -> str:
    """What the README shows between its reproduce markers: a figure, the claims table,
    and the MuJoCo experiment's table and figure when it ran."""
    parts = [
        f"![{rep.captions[figure.name]}]({image})",
        f"*{rep.captions[figure.name]}, redrawn by `slipwalk reproduce`.*",
        table_md(claims_table(rep)),
    ]
    if rep.experiment is not None and validation_image is not None:
        parts += [
            "**Does it slip?** " + EXPERIMENT_TEXT,
            table_md(rep.experiment.table()),
            f"{rep.experiment.verdict_line}.",
            f"![slip per contact and force ratio against mu]({validation_image})",
        ]
    if rep.humanoid is not None and "humanoid" in rep.figures:
        parts += [
            "**Does a humanoid slip, or fall?** " + humanoid_text(rep.humanoid),
            table_md(rep.humanoid.table()),
            f"{rep.humanoid.verdict_line}.",
            "![Talos: slip, force ratio, CoP margin, DCM error](docs/figures/humanoid.png)",
        ]
        if "humanoid-frames" in rep.figures:
            parts.append("![frames of both walks](docs/figures/humanoid-frames.png)")
        if rep.controllers is not None:
            parts += [
                "**Torque and position control, every humanoid scenario.** " + CONTROLLERS_TEXT,
                table_md(rep.controllers.table()),
                f"{rep.controllers.verdict_line}.",
            ]
    if rep.unknown_floor is not None and "unknown-floor" in rep.figures:
        parts += [
            "**Unknown floor?** " + UNKNOWN_TEXT,
            table_md(rep.unknown_floor.table()),
            f"{_unknown_verdict(rep.unknown_floor)}.",
            "![the estimate against the real floor; slip and speed of the three walks]"
            "(docs/figures/unknown-floor.png)",
        ]
    parts.append(
        f"Generated by `{command}` ({rep.made_with}): {_verdict(rep)}. Another MuJoCo or "
        "DAQP moves the MuJoCo figures (by a few mm of slip)."
    )
    if rep.timings:
        parts.append(
            f"It took {rep.cpu:.0f} s of CPU time ("
            + ", ".join(f"{t.stage} {t.cpu:.0f} s" for t in rep.timings)
            + f"), {rep.elapsed:.0f} s of wall time on a machine that had other work."
        )
    return "\n\n".join(parts)
