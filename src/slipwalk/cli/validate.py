"""``slipwalk validate``: plan a scenario, replay it in MuJoCo, measure slip.

Without a robot the pattern is replayed on the point-mass biped; with ``--robot NAME``
(or ``[robot] model`` in the file) a real humanoid walks it (``slipwalk[humanoid]``).
"""

from __future__ import annotations

import argparse
import math
import warnings
from pathlib import Path

from .. import solvers
from ..errors import SlipwalkWarning
from ..params import CONTROLLERS
from .common import add_out_dir, add_scenario, add_solver, option_errors, path, positive


def add(sub) -> None:
    """Register ``validate`` on the subparsers ``sub``."""
    s = sub.add_parser(
        "validate",
        help="plan a scenario, replay it in MuJoCo on a real floor (point-mass biped or a "
        "humanoid), measure slip",
        description="Plan a scenario in closed loop, replay it in MuJoCo on a floor of its "
        "own friction, and write the measurements. Exit status 0 when it ran: a fall or a "
        "large slip is a measurement (validation.json: summary.fell, total_slip), not an "
        "error.",
    )
    add_scenario(s)
    s.add_argument(
        "--ground-mu",
        type=positive,
        default=None,
        help="floor friction (> 0); default: the scenario's own ground",
    )
    s.add_argument(
        "--robot",
        default=None,
        help="walk it with this humanoid (e.g. talos): the plan is made for its mass, CoM "
        "height and soles; default: the scenario's [robot] model, else the point-mass biped",
    )
    s.add_argument(
        "--video",
        metavar="FILE.mp4",
        type=path,
        default=None,
        help="humanoid only: render the run to this MP4 (MuJoCo offscreen, MUJOCO_GL=egl)",
    )
    s.add_argument(
        "--controller",
        choices=CONTROLLERS,
        default=None,
        help="humanoid only: the whole-body controller, torque (inverse-dynamics QP, "
        "contact forces in the friction cones) or position (IK on servos); default: the "
        "scenario's [robot] controller (torque unless it says otherwise)",
    )
    s.add_argument(
        "--no-balance",
        action="store_true",
        help="humanoid only: no DCM feedback (torque control: the QP aims at the plan's ZMP; "
        "position control: the IK gets the plan's CoM as it is)",
    )
    add_out_dir(s)
    add_solver(s)
    s.add_argument("--no-figure", action="store_true", help="skip validation.png")
    s.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """The ``validate`` subcommand; its exit status."""
    from ..errors import ParameterError
    from ..output import prepare_file, staged_dir
    from ..params import ROBOT_MODELS
    from ..physics.replay import check_mu
    from ..scenario import load

    scenario = load(args.scenario)
    solvers.get(args.solver)
    if args.ground_mu is not None:
        with option_errors({"ground_mu": "--ground-mu"}):
            check_mu(args.ground_mu)
    if args.robot is not None:
        args.robot = args.robot.lower()  # as --solver: any case
    if args.robot is not None and args.robot not in ROBOT_MODELS:
        raise ParameterError("--robot", args.robot, f"one of {sorted(ROBOT_MODELS)}")
    robot = args.robot or scenario.params.robot.model
    for flag, value in (("--video", args.video), ("--no-balance", args.no_balance),
                        ("--controller", args.controller)):  # fmt: skip
        if value and not robot:
            raise ParameterError(
                flag, value, "a humanoid run: add --robot talos (or [robot] model in the scenario)"
            )
    params, recorder = None, None
    if robot:
        from ..physics.humanoid import BalanceParams, HumanoidParams
        from ..physics.humanoid.render import VideoRecorder, use_offscreen_gl
        from ..physics.humanoid.wbc import TorqueParams

        params = HumanoidParams(
            balance=BalanceParams(enabled=not args.no_balance),
            torque=TorqueParams(dcm_feedback=not args.no_balance),
        )
        if args.video:
            from ..physics.replay import floor_of

            prepare_file(args.video, args.force, "--video")
            use_offscreen_gl()  # before mujoco is first imported
            recorder = VideoRecorder(floor=floor_of(scenario, args.ground_mu))
    from ..physics.validation import after_walking, validate, worst_contact, write_validation

    with staged_dir(args.out, args.force) as work:
        rep = validate(
            scenario,
            args.ground_mu,
            args.solver,
            params,
            args.robot,
            recorder,
            None,
            args.controller,
        )
        paths = write_validation(rep, work)
        s = rep.summary()
        if not args.no_figure:
            from .. import plotting

            title = f"{rep.run.scenario.name}: slip and force ratio in MuJoCo"
            if robot:
                how = [f"{s['controller']} control"]
                how += [] if s["balance"] else ["no DCM feedback"]
                how += [] if rep.run.scenario.params.step_timing == "fixed" else ["adaptive timing"]
                title = f"{rep.run.scenario.name} walked by {robot} ({', '.join(how)})"
                fig = plotting.humanoid_run(rep, title)
            else:
                fig = plotting.validation([(scenario.name, rep)], title)
            paths += plotting.save(fig, work / "validation.png")
            if rep.estimate is not None:
                fig = plotting.estimate(
                    rep, f"{rep.run.scenario.name}: the friction estimate against the real floor"
                )
                paths += plotting.save(fig, work / "estimate.png")
    paths = [Path(args.out) / p.relative_to(work) for p in paths]
    for line in after_walking(rep, args.solver):  # the command's shortfall, mu reached
        warnings.warn(line, SlipwalkWarning, stacklevel=1)
    if recorder is not None:
        paths.append(recorder.write(args.video))
        recorder.close()
    w = worst_contact(rep)
    floor = f"mu {args.ground_mu:g}" if args.ground_mu is not None else "the scenario's floor"
    who = f" by {robot} ({s['controller']} control)" if robot else ""
    fell = f"fell at {s['fall_time']:.2f} s ({s['fall_reason']})" if s["fell"] else "fell: False"
    worst = (
        f"worst force ratio {w['ratio']:.3f} against mu {w['mu']:g} under that sole "
        f"({100 * w['usage']:.0f}%: contact {w['index']}, {w['side']} foot from "
        f"{w['t_on']:.3f} s, at {w['t']:.3f} s)"
        if w["index"] is not None
        else "no loaded contact"
    )
    tr = rep.worst_transient()
    if tr is not None and (w["index"] is None or tr["usage"] > w["usage"]):
        # position control gives its contacts no cone
        torque = s["controller"] == "torque"
        cone = f"{100 * tr['cone_usage']:.0f}% of the controller's cone: " if torque else ""
        worst += (
            f"; a {tr['kind']}'s skid, a transient not counted above: {tr['ratio']:.3f} "
            f"({100 * tr['usage']:.0f}% of mu, {cone}"
            f"{tr['side']} foot at {tr['t']:.3f} s on {100 * tr['load']:.0f}% of the weight)"
        )
    plans = s["plan_status"]
    off = {k: v for k, v in plans.items() if k != "optimal"}
    mpc = (
        ", MPC plans not optimal: "
        + ", ".join(f"{v} {k}" for k, v in off.items())
        + f" of {sum(plans.values())} samples"
        if off
        else ""
    )
    print(
        f"{rep.run.scenario.name}{who} on {floor}: total slip {1e3 * s['total_slip']:.3f} mm, "
        f"{worst}, max CoM error {1e3 * s['max_com_error']:.2f} mm, {fell}{mpc}"
    )
    if rep.estimate is not None:
        print(_estimate_line(rep))
    for p in paths:
        print(f"  wrote {p}")
    return 0


def _estimate_line(rep) -> str:
    """One line on what the friction estimator did, its numbers adding up to the walk's
    (the slip before and after the detection sum to the total slip)."""
    from ..physics.estimate import TRUE_SLIP_DISTANCE, TRUE_SLIP_SPEED, summary
    from ..physics.replay import contacts

    e = summary(rep.estimate, rep, contacts(rep.run))
    t = e["first_slip"]
    truth = (
        f"a loaded sole above {1e3 * TRUE_SLIP_SPEED:g} mm/s for more than "
        f"{1e3 * TRUE_SLIP_DISTANCE:g} mm"
    )
    last = f"last mu_estimate {e['final_mu_estimate']:.3g} (validation.json: estimation)"
    if not e["slips_detected"]:
        seen = (
            f"though the simulator measured one from {t:.3f} s ({truth})"
            if not math.isnan(t)
            else f"none measured either ({truth})"
        )
        return f"  estimate: no slip detected, {seen}; {last}"
    n, creeps = e["slips_detected"], e["creeps_detected"]
    crept = f" ({creeps} creeping below a slide's speed)" if creeps else ""
    if math.isnan(t):
        first = (
            f"a slip detected at {e['detected']:.3f} s where no slide met the simulator's "
            f"rule ({truth})"
        )
    elif e["detected"] < t - 1e-9:  # a slide shorter than the simulator's rule, caught
        first = (
            f"a slip detected at {e['detected']:.3f} s, before the simulator's first ({truth}) "
            f"at {t:.3f} s: a shorter slide, caught"
        )
    else:
        first = f"first slip at {t:.3f} s ({truth}), detected at {e['detected']:.3f} s"
    return (
        f"  estimate: {first}; of the total slip {1e3 * rep.summary()['total_slip']:.3f} mm, "
        f"{1e3 * e['slip_before_detection']:.3f} mm before the detection and "
        f"{1e3 * e['slip_after_detection']:.3f} mm after; {n} slip{'s' if n != 1 else ''} "
        f"detected in all{crept}; {last}"
    )
