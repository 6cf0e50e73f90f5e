"""``slipwalk tune``: the weights (beta, gamma, delta) that track a robot's commands best on
each friction bin, as a weight table a scenario names (docs/guide/tuning.md)."""

from __future__ import annotations

import argparse
import io
import json
import sys
from pathlib import Path

from ..errors import OutputError, ParameterError
from .common import OptionError, int_at_least, option_errors, path, positive

OUTPUTS = ("weights.toml", "trials.parquet", "tune.json", "tune.png", "heldout.parquet",
           "heldout.md")  # fmt: skip
OPTIONS = {
    "tune.robot": "--robot", "tune.commands": "--commands", "tune.friction": "--friction",
    "tune.bins": "--bins", "tune.trials": "--trials", "tune.seed": "--seed",
    "tune.floors": "--floors", "tune.duration": "--duration", "tune.slip_bound": "--slip-bound",
    "workers": "--workers", "scheduler": "--scheduler",
}  # fmt: skip


def add(sub) -> None:
    """Register ``tune`` on the subparsers ``sub``."""
    from ..tuning.params import COMMAND_NAMES, ROBOTS, TRACKING, TuneParams

    d = TuneParams()  # the defaults, as the library has them
    s = sub.add_parser(
        "tune",
        help="tune beta, gamma, delta per friction bin; writes a weight table",
        description="One optuna study (TPE, seeded) per friction bin: each trial walks the "
        "bin's drawn floors (unknown drops, pushes) with every command; the best feasible "
        "weights (no fall, slip under the bound, a humanoid's cone usage <= 1) go in "
        "DIR/weights.toml, every walk in DIR/trials.parquet, the figure in DIR/tune.png. "
        "An interrupted tune resumes with --resume.",
    )
    s.add_argument(
        "--robot", choices=ROBOTS, default=d.robot, help=f"default: {d.robot} (the point mass)"
    )
    s.add_argument("--commands", nargs="+", choices=COMMAND_NAMES, default=list(d.commands),
                   help="default: all three")  # fmt: skip
    s.add_argument("--friction", nargs=2, type=positive, metavar=("LO", "HI"),
                   default=list(d.friction),
                   help=f"the told friction range (default {d.friction[0]:g} "
                   f"{d.friction[1]:g})")  # fmt: skip
    s.add_argument("--bins", type=int_at_least(1), default=d.bins,
                   help=f"friction bins (default {d.bins})")  # fmt: skip
    s.add_argument("--trials", type=int_at_least(1), default=d.trials,
                   help=f"per bin (default {d.trials})")  # fmt: skip
    s.add_argument("--seed", type=int_at_least(0), default=d.seed, help=f"default {d.seed}")
    s.add_argument("--floors", type=int_at_least(1), default=d.floors,
                   help=f"floors per bin (default {d.floors})")  # fmt: skip
    s.add_argument("--duration", type=positive, default=d.duration,
                   help=f"[s] per walk (default {d.duration:g})")  # fmt: skip
    s.add_argument("--slip-bound", type=positive, default=d.slip_bound,
                   help=f"[m] (default {d.slip_bound:g})")  # fmt: skip
    s.add_argument(
        "--velocity-tracking",
        choices=TRACKING,
        default=d.velocity_tracking,
        help="every walk's mpc.velocity_tracking (default: sample, the base "
        "scenarios'; stride walks a sideways command)",
    )
    s.add_argument("--workers", type=int_at_least(1), default=None,
                   help="worker processes, one bin each (default: every core)")  # fmt: skip
    s.add_argument("--scheduler", help="Dask scheduler address (its workers must see --out)")
    s.add_argument("--heldout", type=int_at_least(0), default=0, metavar="N",
                   help="then walk N held-out floors: table vs the paper's vs the bundled "
                   "weights (DIR/heldout.md)")  # fmt: skip
    s.add_argument("--heldout-seed", type=int_at_least(0), default=None,
                   help="the held-out floors' seed (default: --seed + 1)")  # fmt: skip
    s.add_argument("--out", required=True, type=path, help="the tune's folder")
    s.add_argument("--resume", action="store_true", help="finish an interrupted tune in --out")
    s.add_argument("--force", action="store_true", help="start again, removing the tune in --out")
    s.set_defaults(func=run)


def _params(args: argparse.Namespace):
    from ..tuning import TuneParams

    with option_errors(OPTIONS):
        return TuneParams(
            robot=args.robot, commands=tuple(args.commands), friction=tuple(args.friction),
            bins=args.bins, trials=args.trials, seed=args.seed, floors=args.floors,
            duration=args.duration, slip_bound=args.slip_bound,
            velocity_tracking=args.velocity_tracking,
        )  # fmt: skip


def _out(args: argparse.Namespace) -> Path:
    """The tune's folder: new or empty; with --resume one holding a tune; with --force its
    tune removed (other files left alone)."""
    from ..tuning.study import DB

    out = Path(args.out)
    if args.resume and args.force:
        raise OptionError("--resume", ParameterError("resume", True, "either --resume or --force"))
    if out.exists() and not out.is_dir():
        raise OutputError(f"--out {out}: exists and is not a directory")
    ours = [f for f in out.glob("*")] if out.is_dir() else []
    tune = [f for f in ours if f.name in OUTPUTS or f.match(DB.format(b="*"))]
    if args.resume:
        if not any(f.match(DB.format(b="*")) for f in tune):
            raise OutputError(
                f"--out {out}: no tune's studies (study-bin*.db) there: nothing to resume"
            )
        return out
    if tune and not args.force:
        raise OutputError(
            f"--out {out}: holds a tune ({', '.join(sorted(f.name for f in tune))}); pass "
            "--resume to finish it or --force to start again"
        )
    for f in tune:
        f.unlink()
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"--out {out}: cannot create it ({exc.strerror})") from exc
    return out


def _parquet(path: Path, rows: list[dict]) -> None:
    import pandas as pd

    from ..output import write_bytes

    buf = io.BytesIO()
    pd.DataFrame(rows).to_parquet(buf, index=False)
    write_bytes(path, buf.getvalue())


def run(args: argparse.Namespace) -> int:
    """The ``tune`` subcommand; its exit status (1: a bin found no feasible weights)."""
    from ..output import json_safe, write_text
    from ..scenario.weights import dumps_table
    from ..tuning import study

    p = _params(args)
    out = _out(args)
    try:
        with option_errors(OPTIONS):
            bins = study.run(p, out, workers=args.workers, scheduler=args.scheduler,
                             resume=args.resume)  # fmt: skip
    except KeyboardInterrupt:
        print(
            f"slipwalk: interrupted; the trials finished so far are kept in {out}: "
            f"{p.command(f'--out {out} --resume')} finishes the tune",
            file=sys.stderr,
        )
        return 130
    table = study.table(p, bins)
    write_text(
        out / "weights.toml",
        dumps_table(table, f"weight table made by: {p.command(f'--out {out}')}"),
    )
    _parquet(out / "trials.parquet", study.rows(p, bins))
    summary = {
        "tune": p.head() | {"trials": p.trials}, "command": p.command(f"--out {out}"),
        "bins": [{k: v for k, v in s.items() if k != "trials"} for s in bins],
    }  # fmt: skip
    write_text(out / "tune.json", json.dumps(json_safe(summary), indent=1))
    _figure(p, bins, out, None)
    print(_lines(p, bins))
    if args.heldout:
        _heldout(p, args, out, bins)
    print(f"  wrote {out / 'weights.toml'}, {out / 'trials.parquet'}, {out / 'tune.png'}")
    return 0 if all(s["best"]["feasible"] for s in bins) else 1


def _heldout(p, args: argparse.Namespace, out: Path, bins: list) -> None:
    from ..output import write_text
    from ..tuning import heldout

    seed = p.seed + 1 if args.heldout_seed is None else args.heldout_seed
    if seed == p.seed:
        raise OptionError(
            "--heldout-seed",
            ParameterError("heldout_seed", seed, f"a seed other than --seed {p.seed}"),
        )
    rows = heldout.measure(p, (out / "weights.toml").resolve(), args.heldout, seed,
                           workers=args.workers, scheduler=args.scheduler)  # fmt: skip
    _parquet(out / "heldout.parquet", rows)
    text = heldout.text(heldout.summary(rows))
    head = (f"held out: {args.heldout} floors (seed {seed}) x {len(p.commands)} commands, "
            f"{p.robot}, friction {p.friction[0]:g} to {p.friction[1]:g}")  # fmt: skip
    write_text(out / "heldout.md", f"{head}\n\n{text}\n")
    print(head)
    print(text)
    _figure(p, bins, out, rows)


def _figure(p, bins: list, out: Path, held: list | None) -> None:
    from ..plotting import save
    from ..plotting.tuning import tuned_speed

    mu = [(s["lo"] + s["hi"]) / 2 for s in bins]
    lines = {"tuned": [s["best"]["value"] for s in bins]}
    ok = {"tuned": [s["best"]["feasible"] for s in bins]}
    for kind in ("paper", "bundled"):
        refs = [s["references"][kind] for s in bins]
        label = f"{kind} ({' '.join(f'{w:g}' for w in refs[0]['weights'])})"
        lines[label] = [r["value"] for r in refs]
        ok[label] = [all(c <= 0 for c in r["constraints"]) for r in refs]
    panel = None
    if held:
        panel = {}
        for kind in dict.fromkeys(r["kind"] for r in held):
            rs = [r for r in held if r["kind"] == kind]
            panel[kind] = ([r["mu"] for r in rs], [r["tracked"] for r in rs])
    title = f"slipwalk tune: {p.robot}, {', '.join(p.commands)}; {p.trials} trials per bin, seed {p.seed}"
    save(tuned_speed(mu, lines, ok, title, panel), out / "tune.png")


def _lines(p, bins: list) -> str:
    out = [f"{'mu':>13}  {'beta':>6} {'gamma':>8} {'delta':>8}  tracked  paper  bundled  feasible"]
    for s in bins:
        b, r = s["best"], s["references"]
        out.append(
            f"{s['lo']:.3f}-{s['hi']:.3f}  {b['weights'][0]:6.3g} {b['weights'][1]:8.3g} "
            f"{b['weights'][2]:8.3g}  {b['value']:7.3f}  {r['paper']['value']:5.3f}  "
            f"{r['bundled']['value']:7.3f}  {'yes' if b['feasible'] else 'NO'}"
        )
    return "\n".join(out)
