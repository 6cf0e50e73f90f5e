"""Cost terms of the paper's ``J_f`` (equation Opt_prop), each ``(weight, Affine)``.

Per axis: ``beta/2 ||C' - C'_ref||²`` (velocity), ``gamma/2 ||Z - Z_ref||²`` (ZMP to
support centre), ``delta/2 ||C - Z||²`` (required friction on the paper's scale, with
1/h² folded into delta as in its equation hess_grad_prop), and the two tiny
regularisers ``alpha/2 ||J||²`` and ``footstep/2 ||F - f_stance||²``.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from .terms import Affine, Context, Inputs


def velocity(ctx: Context, x: Inputs, axis: int) -> Affine:
    p = ctx.pred
    return Affine(ctx.on_jerk(axis, p.vu), p.vs @ x.com[axis] - x.vref[axis])


def zmp_centring(ctx: Context, x: Inputs, axis: int) -> Affine:
    return ctx.zmp_offset(x, axis)


def com_zmp_distance(ctx: Context, x: Inputs, axis: int) -> Affine:
    a = ctx.acceleration(x, axis)
    k = ctx.rcof_scale()
    return Affine(k * a.M, k * a.e)


def jerk(ctx: Context, x: Inputs, axis: int) -> Affine:
    N = ctx.idx.N
    return Affine(ctx.on_jerk(axis, np.eye(N)), np.zeros((N, *np.shape(x.vref[axis]))))


def footstep(ctx: Context, x: Inputs, axis: int) -> Affine:
    m = ctx.idx.m
    return Affine(ctx.on_foot(axis, np.eye(m)), np.multiply.outer(np.ones(m), -x.stance[axis]))


def terms(ctx: Context, x: Inputs) -> Iterator[tuple[float, Affine]]:
    """Every weighted term of the cost over both axes; zero weights are skipped."""
    w = ctx.params.weights
    for axis in (0, 1):
        for weight, term in (
            (w.beta, velocity),
            (w.gamma, zmp_centring),
            (w.delta, com_zmp_distance),
            (w.alpha, jerk),
            (w.footstep, footstep),
        ):
            if weight > 0.0:
                yield weight, term(ctx, x, axis)
