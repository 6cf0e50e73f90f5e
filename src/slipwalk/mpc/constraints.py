"""Hard constraints, each a named block ``lo <= M u + e <= hi``.

ZMP inside the foot-sized box of each sample's support; footstep reach between
consecutive feet (sides alternate); friction polygon on the CoM acceleration per
sample (``|n . c''| <= g mu_av cos(pi/n)``, the paper's pyramid for n = 4); optionally
the DCM at the horizon end inside the box of the last planned foot.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from ..params import GRAVITY
from .terms import Affine, Context, Inputs


@dataclass(frozen=True)
class Block:
    """A named group of constraint rows; row r of the block is about ``labels[r]``."""

    name: str
    expr: Affine
    lo: np.ndarray
    hi: np.ndarray


def zmp_box(ctx: Context, x: Inputs) -> Iterator[Block]:
    lo, hi = ctx.params.robot.zmp_bounds
    for axis in (0, 1):
        expr = ctx.zmp_offset(x, axis)
        n = expr.e.shape[0]
        yield Block(f"zmp_{'xy'[axis]}", expr, np.full(n, lo[axis]), np.full(n, hi[axis]))


def _difference(m: int) -> np.ndarray:
    """(m, m) rows ``F_j - F_{j-1}`` with ``F_0`` (the stance foot) moved to ``e``."""
    return np.eye(m) - np.eye(m, k=-1)


def footstep_reach(ctx: Context, x: Inputs) -> Iterator[Block]:
    g, m = ctx.params.gait, ctx.idx.m
    D = _difference(m)
    first = np.zeros(m)
    first[0] = 1.0
    for axis in (0, 1):
        expr = Affine(ctx.on_foot(axis, D), np.multiply.outer(first, -x.stance[axis]))
        if axis == 0:
            lo, hi = np.full(m, -g.max_step_length), np.full(m, g.max_step_length)
        else:
            s = ctx.foot_sides()
            lo = np.where(s > 0, g.min_step_width, -g.max_step_width)
            hi = np.where(s > 0, g.max_step_width, -g.min_step_width)
        yield Block(f"step_{'xy'[axis]}", expr, lo, hi)


def friction(ctx: Context, x: Inputs) -> Iterator[Block]:
    cone = ctx.params.cone
    ax, ay = ctx.acceleration(x, 0), ctx.acceleration(x, 1)
    bound = GRAVITY * cone.inner_factor * ctx.params.planned_friction * x.mu
    for k, (cx, cy) in enumerate(cone.normals):
        expr = Affine(cx * ax.M + cy * ay.M, cx * ax.e + cy * ay.e)
        name = ("friction_x", "friction_y")[k] if cone.kind == "pyramid" else f"friction_{k}"
        yield Block(name, expr, -bound, bound)


def terminal(ctx: Context, x: Inputs) -> Iterator[Block]:
    """DCM ``c + c'/omega`` at the horizon end inside the box of that step's foot."""
    r = ctx.params.robot
    p = ctx.pred
    last_step = int(ctx.layout.step[-1])
    omega = r.omega
    lo, hi = r.zmp_bounds
    for axis in (0, 1):
        M = ctx.on_jerk(axis, (p.pu[-1:] + p.vu[-1:] / omega))
        e = np.array([(p.ps[-1] + p.vs[-1] / omega) @ x.com[axis]])
        if last_step == 0:
            e = e - x.stance[axis]
        else:
            sel = np.zeros((1, ctx.idx.m))
            sel[0, last_step - 1] = 1.0
            M = M - ctx.on_foot(axis, sel)
        yield Block(
            f"terminal_{'xy'[axis]}", Affine(M, e), lo[axis : axis + 1], hi[axis : axis + 1]
        )


def blocks(ctx: Context, x: Inputs) -> Iterator[Block]:
    """Every hard constraint block, in a fixed order."""
    yield from zmp_box(ctx, x)
    yield from footstep_reach(ctx, x)
    if ctx.params.friction_constraints:
        yield from friction(ctx, x)
    if ctx.params.terminal_constraint:
        yield from terminal(ctx, x)
