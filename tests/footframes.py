"""An independent check of a run's constraints in the feet's frames (issue 10).

Written from the definitions (docs/guide/turning.md) on the run's logged columns and
footsteps alone, not with slipwalk's layout, orientation or constraint code: which foot
each sample stands on follows from the landing times, the boxes and polygons from the
feet's yaws.
"""

import math

import numpy as np

TOL = 1e-6  # [m], [-]: the MPC's verification tolerance


def _rot(yaw, v):
    """``v`` (..., 2) expressed in a frame turned by ``yaw``."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([c * v[..., 0] + s * v[..., 1], -s * v[..., 0] + c * v[..., 1]], axis=-1)


def feet_of(run):
    """(x, y, yaw) of every foot the run stood on, the initial previous foot first."""
    fs = run.footsteps
    first = (*run.initial_previous, run.initial_previous_yaw)
    return [first] + list(zip(fs["x"], fs["y"], fs["yaw"], strict=True))


def supports(run, zmp=True):
    """For each sample: the feet (indices into :func:`feet_of`) its ZMP box is on, or
    (``zmp=False``) that stand on the floor: both in double support and at rest."""
    g = run.scenario.params.gait
    T, ds = g.sample_time, g.ds_samples
    lands = np.round(run.footsteps["t_land"] / T).astype(int)
    planned_end = bool(run.scenario.footsteps)
    out = []
    for k in range(run.n):
        j = int(np.searchsorted(lands, k, side="right")) - 1  # footstep j is the stance
        q = k - lands[j]
        f = j + 1  # index in feet_of
        rest = planned_end and j == len(lands) - 1 and j == len(run.scenario.footsteps)
        if rest:  # the plan's last foot has landed: at rest on the last two feet
            out.append((f - 1, f))
        elif q < ds:
            mode = g.double_support_zmp
            out.append((f - 1,) if zmp and mode == "previous-foot" else (f - 1, f))
        else:
            out.append((f,))
    return out


def box(feet, which):
    """(centre (2,), yaw) of the box of a support on ``which`` feet."""
    pts = np.array([feet[i][:2] for i in which])
    yaws = [feet[i][2] for i in which]
    return pts.mean(axis=0), float(np.mean(yaws))


def check(run):
    """Every violation (text) of the rules of docs/guide/turning.md in ``run``."""
    p = run.scenario.params
    g, r, cone = p.gait, p.robot, p.cone
    half = np.array([r.foot_length / 2, r.foot_width / 2])
    feet = feet_of(run)
    bad = []
    zmp = np.column_stack([run["zmp_x"], run["zmp_y"]])
    rcof = np.column_stack([run["rcof_x"], run["rcof_y"]])
    n = cone.facets
    on_floor = supports(run, zmp=False)
    for k, which in enumerate(supports(run)):
        centre, yaw = box(feet, which)
        local = _rot(yaw, zmp[k] - centre)
        if np.any(np.abs(local) > half + TOL):
            bad.append(f"sample {k}: ZMP {local} outside its box (feet {which})")
        if abs(run["support_yaw"][k] - yaw) > 1e-9:
            bad.append(f"sample {k}: support_yaw {run['support_yaw'][k]} != {yaw}")
        if p.friction_constraints:
            # the polygon of every foot on the floor (the stance foot; both in double
            # support), or the world's
            frames = [feet[i][2] for i in on_floor[k]] if cone.orientation == "stance" else [0.0]
            mu = run["mu_av"][k] * math.cos(math.pi / n)
            for frame in frames:
                for i in range(n):
                    a = frame + 2 * math.pi * i / n
                    if math.cos(a) * rcof[k, 0] + math.sin(a) * rcof[k, 1] > mu + TOL:
                        bad.append(f"sample {k}: friction facet {i} of yaw {frame} exceeded")
    for j in range(2, len(feet)):  # footstep j - 1 of the run placed from the foot before
        x0, y0, t0 = feet[j - 1]
        x1, y1, t1 = feet[j]
        d = _rot(t0, np.array([x1 - x0, y1 - y0]))
        left = run.footsteps["side"][j - 1] == "left"
        lateral = d[1] if left else -d[1]
        if abs(d[0]) > g.max_step_length + TOL:
            bad.append(f"footstep {j - 1}: step length {d[0]}")
        if not g.min_step_width - TOL <= lateral <= g.max_step_width + TOL:
            bad.append(f"footstep {j - 1}: step width {lateral}")
        if abs(t1 - t0) > g.max_step_yaw + 1e-9:
            bad.append(f"footstep {j - 1}: turns by {t1 - t0}")
    return bad
