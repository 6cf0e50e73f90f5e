"""``slipwalk init``: a scenario copied to a file to edit, every default spelled out."""

from __future__ import annotations

import argparse
import sys

from .common import path


def add(sub) -> None:
    """Register ``init`` on the subparsers ``sub``."""
    s = sub.add_parser(
        "init",
        help="copy a bundled scenario to a file to edit, every default spelled out",
        description="Write NAME (a bundled scenario, or a scenario file) to FILE as commented "
        "TOML with every key and its value, defaults included (FILE '-': to standard "
        "output). FILE loads back to the same scenario. An existing FILE is kept unless "
        "--force.",
    )
    s.add_argument(
        "name", metavar="NAME", help="a bundled scenario's name (slipwalk scenarios), or a file"
    )
    s.add_argument(
        "file",
        metavar="FILE",
        type=path,
        help="the scenario file to write (.toml); '-': standard output",
    )
    s.add_argument("--force", action="store_true", help="overwrite an existing FILE")
    s.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write the copy; exit status 0."""
    from pathlib import Path

    from .._version import __version__
    from ..output import prepare_file, write_text
    from ..scenario import load
    from ..scenario.files import leading_comments
    from ..scenario.writer import dumps

    scenario = load(args.name)
    to_stdout = args.file == "-"
    if not to_stdout:
        folder = Path(args.file).parent
        new_folder = not folder.exists()
        path = prepare_file(args.file, args.force, "")
    file = "FILE" if to_stdout else args.file
    humanoid = bool(scenario.params.robot.model)
    header = leading_comments(args.name)
    header += [
        "",
        f"Written by `slipwalk init {args.name} {args.file}` (slipwalk {__version__}): every",
        "key with its value, defaults included. Edit it, then run it:",
        f"    slipwalk {'validate' if humanoid else 'run'} {file} --out DIR"
        + (" (its robot in MuJoCo; slipwalk run plans it)" if humanoid else ""),
        "Optional keys not used here: friction.ground = [ { t = 0.0, mu = 0.3 } ] (the real",
        "floor, when it differs from what the MPC is told), [[friction.patch]] (x, y [m], mu),",
        "[[push]] (t [s]; impulse_x, impulse_y [N s] or dvx, dvy [m/s]). Every key and its",
        "unit: docs/guide/scenarios.md.",
    ]
    # without its name: the copy is the user's, named after the file it is in (an edited
    # copy wrote its outputs as the bundled scenario's)
    text = dumps(scenario, header="\n".join(header), omit=("name",))
    if to_stdout:  # as '-' means everywhere else; nothing else on stdout
        sys.stdout.write(text)
        return 0
    write_text(path, text)
    made = f", in the new folder {folder}" if new_folder else ""
    walk = (
        f"slipwalk validate {path} --out DIR (its robot walks it in MuJoCo; slipwalk run plans it)"
        if humanoid
        else f"slipwalk run {path} --out DIR"
    )
    print(f"wrote {path} (scenario {path.stem}, a copy of {scenario.name}{made}); run it: {walk}")
    return 0
