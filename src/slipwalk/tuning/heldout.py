"""A weight table measured on floors it was not tuned on, against the paper's weights and
a bundled scenario's own, on the same walks.

The floors come from a stream the tune never draws from
([`held_out_floors`][slipwalk.tuning.trials.held_out_floors]), with a seed of their own,
over the whole friction range, a third of them with a known friction change (the table
switches bins on line). The table is walked as a scenario names it
(``[weights] table = FILE``).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from .params import PAPER, TuneParams
from .study import bundled_weights
from .trials import Floor, held_out_floors, walk


def _walk(item: tuple[TuneParams, Floor, str, Any]) -> dict[str, Any]:
    p, floor, command, weights = item
    return walk(p, floor, command, weights)


def measure(
    p: TuneParams, table: str | Path, floors: int, seed: int, *, workers: int | None = 1,
    scheduler: str | None = None,
) -> list[dict[str, Any]]:  # fmt: skip
    """Every held-out floor walked with every command by ``table`` (a file or a bundled
    name), the paper's weights and the bundled scenario's: one row per walk."""
    from ..campaign.runner import ordered

    sets: dict[str, Any] = {
        "tuned": str(table), "paper": PAPER, "bundled": bundled_weights(p.robot),
    }  # fmt: skip
    todo = []
    for i, floor in enumerate(held_out_floors(p, floors, seed)):
        for command in p.commands:
            for kind, w in sets.items():
                todo.append(((i, floor, kind, w), (p, floor, command, w)))
    out = []
    results = ordered(_walk, [t[1] for t in todo], workers=workers, scheduler=scheduler)
    for (_, r), ((i, floor, kind, w), _) in zip(results, todo):
        out.append({
            "kind": kind, "weights": w if isinstance(w, str) else " ".join(f"{x:g}" for x in w),
            "floor": i, "mu": floor.mu, "mu_later": floor.mu_later,
            "misestimate": floor.misestimate, "push": math.hypot(*floor.push), **r,
        })  # fmt: skip
    return out


def summary(rows: list[dict[str, Any]]) -> dict[str, dict[str, float]]:
    """Per weight set: walks, mean tracked share, mean and worst slip [m], falls."""
    out = {}
    for kind in dict.fromkeys(r["kind"] for r in rows):
        rs = [r for r in rows if r["kind"] == kind]
        out[kind] = {
            "weights": rs[0]["weights"], "walks": len(rs),
            "tracked": float(np.mean([r["tracked"] for r in rs])),
            "slip_mean": float(np.mean([r["slip"] for r in rs])),
            "slip_max": float(np.max([r["slip"] for r in rs])),
            "falls": int(sum(r["fell"] for r in rs)),
        }  # fmt: skip
        for command in dict.fromkeys(r["command"] for r in rs):
            out[kind][f"tracked_{command}"] = float(
                np.mean([r["tracked"] for r in rs if r["command"] == command])
            )
    return out


def text(s: dict[str, dict[str, float]]) -> str:
    """The summary as a Markdown table."""
    commands = [
        k.removeprefix("tracked_") for k in next(iter(s.values())) if k.startswith("tracked_")
    ]
    head = ["weights", "walks", "tracked", *commands, "slip mean [mm]", "slip max [mm]", "falls"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for kind, v in s.items():
        cells = [f"{kind} ({v['weights'] if kind != 'tuned' else 'table'})", str(v["walks"]),
                 f"{v['tracked']:.3f}", *(f"{v[f'tracked_{c}']:.3f}" for c in commands),
                 f"{v['slip_mean'] * 1e3:.3f}", f"{v['slip_max'] * 1e3:.3f}", str(v["falls"])]  # fmt: skip
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


__all__ = ["measure", "summary", "text"]
