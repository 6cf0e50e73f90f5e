"""Replay a walking pattern on a MuJoCo biped with real friction, and measure slip.

The model is built in code from the scenario's robot: a point-mass body with three
translation joints, and two legs whose feet are boxes of the robot's foot size, each on
three slide joints and a yaw hinge (about the vertical through the sole's centre)
relative to the body, driven by stiff servos (position and velocity reference plus a
force feed-forward; the yaw follows the sole's yaw reference). The body's reference is chosen so that the
whole robot's CoM (body and legs) follows the plan; the feed-forward splits the weight
and the planned horizontal force between the feet (all on the stance foot in single
support, moved linearly from the trailing to the leading foot in double support). The
floor has its own friction (elliptic cone, noslip post-processing so that a foot
loaded below ``mu`` does not creep); ground reaction forces come from the contact
solver, so a pattern that asks for more tangential force than the floor gives slides.

Only this module imports ``mujoco``, on first use.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ParameterError, SlipwalkError
from ..estimation import SoleReading
from ..mpc.friction import Terrain
from ..params import GRAVITY, RANGES, RobotParams, check_int, check_positive
from ..scenario.closed_loop import Run
from ..scenario.files import Scenario
from ..scenario.schedule import FrictionSchedule
from .control import SwingParams
from .estimate import OnlineEstimate
from .loop import Pattern

FEET = ("right", "left")
STEP_COLUMNS = (
    "index", "side", "t_on", "t_off", "mu", "slip", "impact_slip", "displacement", "max_ratio",
    "max_usage", "cop_margin", "impact_load", "impact_ratio",
)  # fmt: skip


class MujocoMissingError(SlipwalkError, ImportError):
    """The optional ``mujoco`` package is not installed (``pip install 'slipwalk[mujoco]'``)."""


def _mujoco():
    try:
        import mujoco
    except ImportError as exc:
        raise MujocoMissingError(
            "the MuJoCo replay needs the 'mujoco' package: pip install 'slipwalk[mujoco]'"
        ) from exc
    return mujoco


@dataclass(frozen=True)
class ReplayParams:
    """The simulated robot, its servos, the contact model and the measurement rules."""

    timestep: float = 5e-4  # [s] physics step, divides the control period
    rate: float = 1000.0  # [Hz] control and measurement rate, a multiple of 1/T
    leg_mass: float = 1.0  # [kg] each leg (its foot box); the body is mass - 2 leg_mass
    kp: float = 2e5  # [N/m] swing-foot servo stiffness per axis
    kv: float = 9e2  # [N s/m] swing-foot servo damping per axis
    yaw_kp: float = 200.0  # [N m/rad] foot yaw servo stiffness
    yaw_kv: float = 2.0  # [N m s/rad] foot yaw servo damping
    body_kp: float = 1e4  # [N/m] body-position gain of the feet on the floor (times share)
    body_kv: float = 1.5e3  # [N s/m] body-velocity gain of the feet on the floor (times share)
    foot_thickness: float = 0.02  # [m] height of the foot box
    swing: SwingParams = field(default_factory=SwingParams)
    settle: float = 0.3  # [s] held at the t = 0 references before the run starts
    contact_timeconst: float = 0.004  # [s] MuJoCo solref time constant of the floor
    noslip_iterations: int = 20  # [-] MuJoCo noslip post-processing
    impact_window: float = 0.02  # [s] after each touch-down: reported apart from the ratio
    min_load: float = 0.05  # [-] fraction of the weight below which no ratio is measured
    fall_error: float = 0.05  # [m] horizontal CoM error beyond which the robot has fallen
    push_duration: float = 0.01  # [s] a push's impulse is a constant force this long

    def __post_init__(self) -> None:
        for name in (
            "timestep", "rate", "leg_mass", "kp", "kv", "yaw_kp", "yaw_kv", "body_kp", "body_kv",
            "foot_thickness",
            "contact_timeconst",
            "impact_window", "min_load", "fall_error", "push_duration",
        ):  # fmt: skip
            check_positive(f"replay.{name}", getattr(self, name))
        if self.settle < 0:
            raise ParameterError("replay.settle", self.settle, "a duration >= 0 [s]")
        check_int("replay.noslip_iterations", self.noslip_iterations, 0)
        sub = round(1.0 / (self.rate * self.timestep))
        if sub < 1 or abs(sub * self.rate * self.timestep - 1.0) > 1e-9:
            raise ParameterError(
                "replay.timestep",
                self.timestep,
                f"1/rate = {1 / self.rate:g} s divided by an integer",
            )
        if self.contact_timeconst < 2 * self.timestep:
            raise ParameterError(
                "replay.contact_timeconst",
                self.contact_timeconst,
                f"at least 2 timesteps = {2 * self.timestep:g} s (MuJoCo's stability rule)",
            )

    @property
    def substeps(self) -> int:
        return round(1.0 / (self.rate * self.timestep))


def check_mu(mu: object) -> float:
    """A floor friction: a finite number > 0 in a scenario friction's range."""
    value = check_positive("ground_mu", mu)
    if not RANGES["friction.ground.mu"].holds(value):
        raise ParameterError("ground_mu", mu, RANGES["friction.ground.mu"].text())
    return value


def model_xml(robot: RobotParams, params: ReplayParams, mu: float) -> str:
    """MJCF of the biped at rest on a floor of friction ``mu``; feet at (0, +-0.1) m."""
    h, ml = robot.com_height, params.leg_mass
    body = robot.mass - 2 * ml
    if body <= 0:
        raise ParameterError("replay.leg_mass", ml, f"less than half the robot's mass {robot.mass}")
    L, W, th = robot.foot_length / 2, robot.foot_width / 2, params.foot_thickness / 2
    legs, acts, yaws = [], [], []
    for side, y in (("right", -0.1), ("left", 0.1)):
        joints = (
            "".join(
                f'<joint name="{side}_{a}" type="slide" axis="{ax}"/>'
                for a, ax in zip("xyz", ("1 0 0", "0 1 0", "0 0 1"), strict=True)
            )
            + f'<joint name="{side}_yaw" type="hinge" axis="0 0 1"/>'
        )
        yaws.append(
            f'<general joint="{side}_yaw" gainprm="1" biastype="affine" '
            f'biasprm="0 {-params.yaw_kp} {-params.yaw_kv}"/>'
        )
        # contype 2 / conaffinity 1 against the floor's 1 / 2: feet touch the floor only.
        # Priority 2 over the floor's 1: a contact takes its foot's parameters (the floor's
        # condim and solref, and a friction the replay sets each step to the floor under
        # that foot: friction patches).
        legs.append(
            f'<body name="{side}" pos="0 {y} {-h}">{joints}'
            f'<geom name="{side}_foot" type="box" size="{L} {W} {th}" pos="0 0 {th}" '
            f'mass="{ml}" contype="2" conaffinity="1" priority="2" condim="3" '
            f'friction="{mu} 0.005 0.0001" solref="{params.contact_timeconst} 1"/></body>'
        )
        acts += [
            f'<general joint="{side}_{a}" gainprm="1" biastype="affine" '
            f'biasprm="0 {-params.kp} {-params.kv}"/>'
            for a in "xyz"
        ]
    # Euler keeps the servo damping explicit: implicit damping makes loaded feet creep
    # (the constraint solve and the implicit velocity update disagree).
    return f"""<mujoco model="slipwalk-biped">
<option timestep="{params.timestep}" integrator="Euler" cone="elliptic"
        noslip_iterations="{params.noslip_iterations}" gravity="0 0 {-GRAVITY}"/>
<worldbody>
<geom name="floor" type="plane" size="100 100 0.1" friction="{mu} 0.005 0.0001" priority="1"
      condim="3" solref="{params.contact_timeconst} 1" contype="1" conaffinity="2"/>
<body name="body" pos="0 0 {h}">
<joint name="body_x" type="slide" axis="1 0 0"/><joint name="body_y" type="slide" axis="0 1 0"/>
<joint name="body_z" type="slide" axis="0 0 1"/>
<geom name="body" type="sphere" size="0.05" mass="{body}" contype="2" conaffinity="1"/>
{"".join(legs)}
</body>
</worldbody>
<actuator>{"".join(acts)}{"".join(yaws)}</actuator>
</mujoco>"""


@dataclass
class Replay:
    """A replayed run; n control samples at ``t`` (the state after each control tick).

    com, com_ref: (n, 3) [m] the whole robot's CoM, measured and planned.
    feet: side -> (n, 3) [m] sole centre. yaw: side -> (n,) [rad] sole yaw (measured).
    force: side -> (n, 3) [N] floor on foot, world.
    cop: side -> (n, 2) [m] centre of pressure under that foot, NaN without contact.
    mu: (n,) floor friction, the lower under the two feet. mu_feet: side -> (n,) the
    floor friction under that foot. steps: column -> (F,) one row per foot contact (``index``
    -1 is the initial left foot), see ``STEP_COLUMNS``; slip and displacement [m].
    dcom: (n, 3) [m/s] the CoM's velocity, measured. push: (n, 2) [N] the pushes' force
    on the robot. in_loop: whether the MPC planned in the loop from the measurements
    (else ``run`` was replayed as planned beforehand). estimate: the friction estimator
    of the walk and its log (``[friction] estimate = "online"``), else None.
    """

    run: Run
    params: ReplayParams
    t: np.ndarray
    com: np.ndarray
    com_ref: np.ndarray
    feet: dict[str, np.ndarray]
    force: dict[str, np.ndarray]
    cop: dict[str, np.ndarray]
    mu: np.ndarray
    steps: dict[str, np.ndarray]
    fell: bool
    fall_time: float  # [s] NaN unless fell
    fall_reason: str = ""
    mu_feet: dict[str, np.ndarray] = field(default_factory=dict)
    yaw: dict[str, np.ndarray] = field(default_factory=dict)
    dcom: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    push: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    in_loop: bool = False
    estimate: OnlineEstimate | None = None

    @property
    def weight(self) -> float:
        return self.run.scenario.params.robot.mass * GRAVITY

    def ratio(self, side: str) -> np.ndarray:
        """(n,) ``|f_t| / f_n`` of a foot; NaN when it carries less than min_load."""
        f = self.force[side]
        loaded = f[:, 2] > self.params.min_load * self.weight
        out = np.full(len(f), np.nan)
        out[loaded] = np.hypot(f[loaded, 0], f[loaded, 1]) / f[loaded, 2]
        return out

    def slid(self, side: str) -> np.ndarray:
        """(n - 1,) [m] how far the foot of ``side`` slid into each tick: its path (a point
        foot; a humanoid's sole slides at its contact points)."""
        return np.hypot(*np.diff(self.feet[side][:, :2], axis=0).T)

    def slip_per_tick(self) -> np.ndarray:
        """(n,) [m] how far the feet on the floor slid into each tick, counted as `steps`
        counts slip (a foot's path inside its contact window): sums to ``total_slip``."""
        from .estimate import tick_slip

        return tick_slip(self.t, {s: self.slid(s) for s in self.feet}, contacts(self.run))

    def transients(self) -> np.ndarray:
        """(n,) bool: ticks whose force ratio is a contact's transient, beyond the
        ``impact_window`` after each touch-down that a contact window leaves out itself;
        the point mass has none (a humanoid: its lift-offs and both soles' touch-downs)."""
        return np.zeros(len(self.t), dtype=bool)

    def worst_transient(self) -> dict[str, Any] | None:
        """The transient tick whose force ratio came closest to the floor's friction (see
        [`HumanoidReplay.worst_transient`][slipwalk.physics.humanoid.measure.HumanoidReplay.worst_transient]);
        None: the point mass has none."""
        return None

    def steady_ratio(self) -> np.ndarray:
        """(n, 2) ratio of (right, left) while that foot is on the floor, outside the
        touch-down impact windows; NaN elsewhere (what ``max_ratio`` is taken over)."""
        out = np.full((len(self.t), 2), np.nan)
        eps = 1e-9
        for index, side, t_on, t_off in contacts(self.run):
            k = FEET.index(side)
            start = t_on + (self.params.impact_window if index > 0 else 0.0)
            m = (self.t >= start - eps) & (self.t <= t_off + eps)
            out[m, k] = self.ratio(side)[m]
        return out

    @property
    def com_error(self) -> np.ndarray:
        """(n,) [m] horizontal distance between measured and planned CoM."""
        return np.hypot(*(self.com - self.com_ref)[:, :2].T)

    def summary(self) -> dict[str, Any]:
        s = self.steps
        return {
            "total_slip": float(np.sum(s["slip"])),  # [m]
            "max_step_slip": float(np.max(s["slip"])),  # [m]
            "impact_slip": float(np.sum(s["impact_slip"])),  # [m] part of total_slip
            "max_ratio": float(np.nanmax(s["max_ratio"])),
            "max_usage": float(np.nanmax(s["max_usage"])),  # ratio / floor mu
            "min_mu": float(np.min(self.mu)),
            "min_cop_margin": float(np.nanmin(s["cop_margin"])),  # [m]
            "max_impact_load": float(np.nanmax(s["impact_load"])),  # [weights]
            "max_impact_ratio": float(np.nanmax(s["impact_ratio"])),
            "max_com_error": float(np.max(self.com_error)),  # [m]
            "fell": self.fell,
            "fall_time": self.fall_time,
            "fall_reason": self.fall_reason,
            "contacts": len(s["index"]),
            "plan_status": self.plan_status(),
        }

    def plan_status(self) -> dict[str, int]:
        """How many of the MPC's samples walked (up to the end or the fall) had each
        ``Plan.status`` (``optimal``, ``recovered``, ``degraded``, ``fallback``)."""
        status = self._sample_status()
        names, counts = np.unique(status, return_counts=True)
        return {str(k): int(c) for k, c in zip(names, counts, strict=True)}

    def _sample_status(self) -> np.ndarray:
        """(samples walked,) the MPC's status of each sample up to the last tick."""
        run = self.run
        T = run.scenario.params.gait.sample_time
        k = min(int(np.floor(float(self.t[-1]) / T + 1e-9)) + 1, run.n)
        return np.asarray(run["qp_status"][:k]).astype(str)

    def sample_columns(self) -> dict[str, np.ndarray]:
        """Per control sample, for ``replay.csv``."""
        cols: dict[str, np.ndarray] = {"t": self.t, "mu": self.mu}
        T = self.run.scenario.params.gait.sample_time
        status = self._sample_status()
        cols["plan_status"] = status[np.minimum((self.t / T + 1e-9).astype(int), len(status) - 1)]
        for k, a in enumerate("xyz"):
            cols[f"com_{a}"] = self.com[:, k]
            cols[f"com_ref_{a}"] = self.com_ref[:, k]
        for k, a in enumerate("xy"):
            cols[f"com_v{a}"] = self.dcom[:, k]
            cols[f"push_{a}"] = self.push[:, k]
        for side in FEET:
            f = side[0]
            for k, a in enumerate("xyz"):
                cols[f"{f}foot_{a}"] = self.feet[side][:, k]
            cols[f"{f}foot_yaw"] = self.yaw[side]
            for k, a in enumerate("xyz"):
                cols[f"{f}force_{a}"] = self.force[side][:, k]
            cols[f"{f}ratio"] = self.ratio(side)
            cols[f"{f}cop_x"], cols[f"{f}cop_y"] = self.cop[side].T
        if self.estimate is not None:
            cols.update(self.estimate.columns(self.run, self.t, stance_sides(self.run, self.t)))
        return cols


def floor_contacts(
    mj: Any, model: Any, data: Any, floor: int, f6: np.ndarray
) -> Iterator[tuple[int, np.ndarray, np.ndarray]]:
    """Every contact of the floor geom ``floor`` now, as (the other geom's id, the contact
    point (3,) [m], the floor's force on that geom (3,) [N], world frame); ``f6`` (6,) is
    scratch for ``mj_contactForce``."""
    for c in range(data.ncon):
        con = data.contact[c]
        g1, g2 = int(con.geom1), int(con.geom2)
        if floor not in (g1, g2):
            continue
        mj.mj_contactForce(model, data, c, f6)
        fw = con.frame.reshape(3, 3).T @ f6[:3]  # on geom2, from geom1, world frame
        yield (g2, con.pos, fw) if g1 == floor else (g1, con.pos, -fw)


def floor_contact_arrays(
    mj: Any, model: Any, data: Any, floor: int, elliptic: bool | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every contact of the floor geom ``floor`` now, as arrays (the same contacts and
    order as [`floor_contacts`][slipwalk.physics.replay.floor_contacts]): the other geom's
    ids (k,), the contact points (k, 3) [m] and the floor's forces on those geoms (k, 3)
    [N], world frame. Elliptic cones of 3 or more dimensions are read from ``efc_force``
    in one pass (what ``mj_contactForce`` returns for them); others contact by contact.
    ``elliptic``: whether the model's cones are (None: read ``model.opt.cone``)."""
    if elliptic is None:
        elliptic = model.opt.cone == mj.mjtCone.mjCONE_ELLIPTIC
    con = data.contact
    geom = con.geom  # (ncon, 2): geom1, geom2
    first = geom[:, 0] == floor
    if first.all():  # the usual case: every contact is the floor's, the floor first
        k: Any = slice(None)
        other = geom[:, 1].copy()
    else:
        k = np.flatnonzero(first | (geom[:, 1] == floor))
        first = first[k]
        other = np.where(first, geom[k, 1], geom[k, 0])
    adr = con.efc_address[k]
    if len(adr) and elliptic and adr.min() >= 0 and con.dim[k].min() >= 3:
        # efc_force[efc_address :] is the normal, then the tangents
        f = data.efc_force[adr[:, None] + _AXES]
    else:
        f = np.zeros((len(adr), 3))
        f6 = np.zeros(6)
        for j, c in enumerate(np.arange(data.ncon)[k]):
            mj.mj_contactForce(model, data, int(c), f6)
            f[j] = f6[:3]
    # on geom2 from geom1 in the contact frame (rows: normal, tangents) -> world frame
    # (contiguous, as numpy's matmul takes the same path for every contact set)
    frame = np.ascontiguousarray(con.frame[k]).reshape(-1, 3, 3)
    fw = np.matmul(f[:, None, :], frame)[:, 0]
    if not first.all():
        fw[~first] *= -1.0
    return other, np.array(con.pos[k]), fw  # a copy of MuJoCo's buffer


_AXES = np.arange(3)


def stance_sides(run: Run, t: np.ndarray) -> np.ndarray:
    """(n,) the stance side ("right", "left") of the MPC sample each time ``t`` [s] is in."""
    T = run.scenario.params.gait.sample_time
    k = np.minimum(np.floor(t / T + 1e-9).astype(int), run.n - 1)
    return np.asarray(run["side"], dtype=object)[k]


def contacts(run: Run) -> list[tuple[int, str, float, float]]:
    """(footstep index, side, t_on, t_off) of every foot contact; -1 the initial left foot.
    A contact ends when its foot lifts: the first single-support sample of the next step
    (adaptive timing: of the step as walked, its double support maybe shorter, or none)."""
    gait = run.scenario.params.gait
    T, S, ds = gait.sample_time, gait.step_samples, gait.ds_samples
    end = run.n * T
    fs = run.footsteps
    other = "left" if str(fs["side"][0]) == "right" else "right"
    F = len(fs["x"])
    if run.scenario.params.step_timing == "fixed":
        offs = [min((j * S + ds) * T, end) for j in range(F + 1)]
    else:
        K = run.n
        lands = [*np.round(np.asarray(fs["t_land"], dtype=float) / T).astype(int).tolist(), K]
        single = np.asarray(run["phase"]) == "SS"
        offs = []
        for j in range(F + 1):  # step j: footstep j stands, the foot of j - 1 lifts
            lifted = np.flatnonzero(single[lands[j] : lands[j + 1]] if j < F else [])
            offs.append(min((lands[j] + int(lifted[0])) * T, end) if len(lifted) else end)
    out = [(-1, other, 0.0, offs[0])]
    for i in range(F):
        out.append((i, str(fs["side"][i]), float(fs["t_land"][i]), offs[i + 1]))
    return out


def floor_of(
    scenario: Scenario, ground_mu: float | FrictionSchedule | None
) -> tuple[FrictionSchedule, Terrain]:
    """The floor a replay walks on: the friction over time and the patches. None: the
    scenario's real ground with its patches (told and not told: ``ground_patch``); a
    number or a schedule replaces both."""
    if ground_mu is None:
        return scenario.real_ground, scenario.real_terrain
    if isinstance(ground_mu, FrictionSchedule):
        return ground_mu, Terrain()
    return FrictionSchedule.constant(check_mu(ground_mu)), Terrain()


def replay(
    source: Scenario | Run,
    ground_mu: float | FrictionSchedule | None = None,
    params: ReplayParams | None = None,
    solver: str = "daqp",
) -> Replay:
    """Walk ``source`` on the point-mass biped on a floor of friction ``ground_mu`` (a
    number, a schedule over time, or None for the scenario's real ground, friction
    patches included) and measure it.

    A [`Scenario`][slipwalk.physics.replay.Scenario] is planned in the loop: at every MPC
    sample the MPC (``solver``) re-plans from the measured CoM and the feet where they landed
    ([`PlanningLoop`][slipwalk.physics.loop.PlanningLoop]). A
    [`Run`][slipwalk.physics.replay.Run], a pattern planned beforehand, is replayed as it is.
    Pushes are forces on the body ([`Pattern.push`][slipwalk.physics.loop.Pattern]).

    With ``[friction] estimate = "online"`` every tick's soles (the contact force, the
    velocity, the position, whether the sole is meant to stand) go to the friction
    estimator ([`Pattern.observe`][slipwalk.physics.loop.Pattern.observe]) before the MPC
    plans, and each standing foot's servo force is kept inside the estimated cone
    ([`Pattern.cone`][slipwalk.physics.loop.Pattern.cone]): its horizontal part at most ``mu``
    times its push on the floor.
    """
    mj = _mujoco()
    params = params if params is not None else ReplayParams()
    robot = (source.scenario if isinstance(source, Run) else source).params.robot
    pattern = Pattern.of(
        source, params.rate, params.swing, robot.mass, params.push_duration, solver
    )
    scenario, ref = pattern.scenario, pattern.ref
    ground, terrain = floor_of(scenario, ground_mu)
    share, swing, swing_time = pattern.share, pattern.swing, pattern.since
    mu = ground.sampled(ref.t)

    model = mj.MjModel.from_xml_string(model_xml(robot, params, float(mu[0])))
    data = mj.MjData(model)
    floor = model.geom("floor").id
    body_geom = model.geom("body").id
    body = model.body("body").id
    bid = {s: model.body(s).id for s in FEET}
    foot_geom = {model.geom(f"{s}_foot").id: s for s in FEET}
    foot_gid = {s: g for g, s in foot_geom.items()}
    half = robot.half_foot
    mu_feet = {s: mu.copy() for s in FEET}
    default = {
        s: np.array([0.0, y, -robot.com_height]) for s, y in (("right", -0.1), ("left", 0.1))
    }
    M, ml = robot.mass, params.leg_mass
    Mb = M - 2 * ml
    lift = np.array([0.0, 0.0, params.foot_thickness / 2])  # sole -> centre of a foot box
    G = np.array([0.0, 0.0, GRAVITY])

    dof = {s: model.jnt_dofadr[model.joint(f"{s}_x").id] for s in FEET}
    hinge = {s: model.jnt_qposadr[model.joint(f"{s}_yaw").id] for s in FEET}
    yaw_dof = {s: model.jnt_dofadr[model.joint(f"{s}_yaw").id] for s in FEET}
    slides = {s: model.jnt_qposadr[model.joint(f"{s}_x").id] for s in FEET}
    qpos = {s: slice(slides[s], slides[s] + 3) for s in FEET}  # a foot's x, y, z slides
    offset = {s: np.zeros(3) for s in FEET}  # where a lifting foot is off its plan [m]
    durations = pattern.swing_duration  # [s] each swing's planned duration, per tick
    estimating = pattern.estimate is not None

    def command(i: int) -> None:
        p = {s: ref.feet[s][0][i].copy() for s in FEET}
        v = {s: ref.feet[s][1][i].copy() for s in FEET}
        a = {s: ref.feet[s][2][i].copy() for s in FEET}
        # The body moves so that body and legs together follow the planned CoM.
        pb = (M * ref.com[i] - ml * (p["right"] + p["left"] + 2 * lift)) / Mb
        vb = (M * ref.dcom[i] - ml * (v["right"] + v["left"])) / Mb
        ab = (M * ref.ddcom[i] - ml * (a["right"] + a["left"])) / Mb
        kp, kv = np.full(6, params.kp), np.full(6, params.kv)
        for k, s in enumerate(FEET):
            sl = slice(3 * k, 3 * k + 3)
            if not swing[i, k]:
                # A foot on the floor is held where it is, and its servo acts on the body's
                # error alone with a soft gain scaled by its share of the weight: two feet
                # on the floor never fight over their distance, a foot being unloaded is
                # not asked for a force it cannot hold, and small tracking errors do not
                # turn into large tangential forces. The feed-forward carries the plan.
                p[s] = data.xpos[bid[s]].copy()
                v[s] = data.qvel[0:3] + data.qvel[dof[s] : dof[s] + 3]
                offset[s] = np.append(p[s][:2] - ref.feet[s][0][i][:2], 0.0)
                kp[sl], kv[sl] = params.body_kp * share[i, k], params.body_kv * share[i, k]
            else:
                # A foot that lifted off away from its plan (it slipped) rejoins the plan
                # smoothly by touch-down: offset times 1 - smoothstep, at rest at both ends.
                T_swing = durations[i, k]
                u = min(swing_time[i, k] / T_swing, 1.0)
                w = 1 - (10 * u**3 - 15 * u**4 + 6 * u**5)
                dw = -(30 * u**2 - 60 * u**3 + 30 * u**4) / T_swing
                ddw = -(60 * u - 180 * u**2 + 120 * u**3) / T_swing**2
                p[s] = p[s] + w * offset[s]
                v[s] = v[s] + dw * offset[s]
                a[s] = a[s] + ddw * offset[s]
        ff_swing = {s: ml * (a[s] + G) for k, s in enumerate(FEET) if swing[i, k]}
        carried = Mb * (ab + G) + sum(ff_swing.values(), np.zeros(3))
        model.actuator_biasprm[:6, 1] = -kp
        model.actuator_biasprm[:6, 2] = -kv
        for k, s in enumerate(FEET):
            ff = ff_swing[s] if swing[i, k] else -share[i, k] * carried
            q = p[s] - pb - default[s]
            sl = slice(3 * k, 3 * k + 3)
            data.ctrl[sl] = kp[sl] * q + kv[sl] * (v[s] - vb) + ff
            if estimating and not swing[i, k]:  # the standing foot's force in the cone
                # the servo's force: ctrl - kp q - kv q' (the affine bias of its joints)
                f = (
                    data.ctrl[sl]
                    - kp[sl] * data.qpos[qpos[s]]
                    - kv[sl] * data.qvel[dof[s] : dof[s] + 3]
                )
                limit = pattern.cone(data.xpos[bid[s]][:2], i) * max(-f[2], 0.0)
                tangential = np.hypot(f[0], f[1])
                if tangential > limit:
                    data.ctrl[3 * k : 3 * k + 2] -= f[:2] * (1.0 - limit / tangential)
            # yaw servo (actuators 6, 7): the feet's slide joints do not turn with it
            data.ctrl[6 + k] = params.yaw_kp * ref.yaw[s][i] + params.yaw_kv * ref.yaw_rate[s][i]

    def com_state() -> tuple[np.ndarray, np.ndarray]:
        """The whole robot's CoM (3,) [m] and velocity (3,) [m/s], measured."""
        pos = {s: data.xpos[bid[s]] for s in FEET}
        vel = {s: data.qvel[0:3] + data.qvel[dof[s] : dof[s] + 3] for s in FEET}
        c = (Mb * data.xpos[body] + ml * (pos["right"] + pos["left"] + 2 * lift)) / M
        v = (Mb * data.qvel[0:3] + ml * (vel["right"] + vel["left"])) / M
        return c, v

    def soles() -> dict[str, np.ndarray]:
        return {s: np.array([*data.xpos[bid[s]][:2], data.qpos[hinge[s]]]) for s in FEET}

    # Start at the t = 0 references (the start pose: the body and soles placed there, the
    # soles turned), feet on the floor, and let the contacts settle.
    if pattern.replans(0):  # the first sample, from the start at rest
        pattern.plan(np.array([scenario.start.x, scenario.start.y]), np.zeros(2), None)
    data.qpos[:] = 0.0
    start = (
        M * ref.com[0] - ml * (ref.feet["right"][0][0] + ref.feet["left"][0][0] + 2 * lift)
    ) / Mb
    data.qpos[0:2] = start[:2]
    for s in FEET:
        qa = model.jnt_qposadr[model.joint(f"{s}_x").id]
        data.qpos[qa : qa + 2] = ref.feet[s][0][0][:2] - start[:2] - default[s][:2]
        data.qpos[hinge[s]] = ref.yaw[s][0]
    mj.mj_forward(model, data)
    for _ in range(round(params.settle / params.timestep)):
        command(0)
        mj.mj_step(model, data)

    n = ref.n
    com = np.full((n, 3), np.nan)
    dcom = np.full((n, 3), np.nan)
    feet = {s: np.full((n, 3), np.nan) for s in FEET}
    yaw = {s: np.full(n, np.nan) for s in FEET}
    force = {s: np.zeros((n, 3)) for s in FEET}
    cop = {s: np.full((n, 2), np.nan) for s in FEET}
    f6 = np.zeros(6)
    fell, fall_time, reason = False, float("nan"), ""
    last = n - 1
    for i in range(n):
        if i > 0:
            data.xfrc_applied[body, :2] = pattern.push[i - 1]
            command(i - 1)
            for s in FEET:  # the friction under each sole for the coming step
                m = terrain.foot(data.xpos[bid[s]][:2], half, mu[i - 1]) if terrain else mu[i - 1]
                model.geom_friction[foot_gid[s], 0] = mu_feet[s][i] = m
            for _ in range(params.substeps):
                mj.mj_step(model, data)
        com[i], dcom[i] = com_state()
        moment = {s: np.zeros(2) for s in FEET}
        hits: dict[str, list] = {s: [] for s in FEET}  # (point (2,), force (3,)) per contact
        for g, pos, fw in floor_contacts(mj, model, data, floor, f6):
            if g == body_geom:  # the body collides with nothing else
                fell, reason = True, "body touched the floor"
            side = foot_geom.get(g)
            if side is None:
                continue
            force[side][i] += fw
            moment[side] += fw[2] * pos[:2]
            if estimating:
                hits[side].append((pos[:2].copy(), fw))
        for s in FEET:
            feet[s][i] = data.xpos[bid[s]]
            yaw[s][i] = data.qpos[hinge[s]]
            if force[s][i, 2] > 0:
                cop[s][i] = moment[s] / force[s][i, 2]
        if estimating:
            pattern.observe(
                i,
                {
                    s: SoleReading(
                        force[s][i],
                        (data.qvel[0:2] + data.qvel[dof[s] : dof[s] + 2]).copy(),
                        feet[s][i][:2].copy(),
                        bool(not swing[i, k] and force[s][i, 2] > 0),
                        spin=float(data.qvel[yaw_dof[s]]),
                        cop=cop[s][i].copy() if force[s][i, 2] > 0 else None,
                        moment=_twist(hits[s], cop[s][i]) if force[s][i, 2] > 0 else 0.0,
                        yaw=float(yaw[s][i]),
                    )  # fmt: skip
                    for k, s in enumerate(FEET)
                },
            )
        if i > 0 and pattern.replans(i):
            pattern.plan(com[i, :2], dcom[i, :2], soles())
        if not fell and np.hypot(*(com[i, :2] - ref.com[i, :2])) > params.fall_error:
            fell, reason = True, f"CoM error above {params.fall_error:g} m"
        if fell:
            fall_time, last = float(ref.t[i]), i
            break
    keep = slice(0, last + 1)
    out = Replay(
        run=pattern.run(),
        params=params,
        t=ref.t[keep],
        com=com[keep],
        com_ref=ref.com[keep],
        feet={s: feet[s][keep] for s in FEET},
        force={s: force[s][keep] for s in FEET},
        cop={s: cop[s][keep] for s in FEET},
        mu=np.minimum(mu_feet["right"], mu_feet["left"])[keep],
        steps={},
        fell=fell,
        fall_time=fall_time,
        fall_reason=reason,
        mu_feet={s: mu_feet[s][keep] for s in FEET},
        yaw={s: yaw[s][keep] for s in FEET},
        dcom=dcom[keep],
        push=pattern.push[keep],
        in_loop=pattern.loop is not None,
        estimate=pattern.estimate,
    )
    out.steps = _step_table(out)
    return out


def _twist(hits: list[tuple[np.ndarray, np.ndarray]], cop: np.ndarray) -> float:
    """[N m] the floor's moment about the vertical through ``cop`` (2,) [m] of the forces
    ``(point (2,), force (3,))`` at its contact points."""
    return float(sum((p[0] - cop[0]) * f[1] - (p[1] - cop[1]) * f[0] for p, f in hits))


def _step_table(rep: Replay) -> dict[str, np.ndarray]:
    robot = rep.run.scenario.params.robot
    half = robot.half_foot
    rows: list[tuple] = []
    t = rep.t
    eps = 1e-9
    for index, side, t_on, t_off in contacts(rep.run):
        if t_on > t[-1] + eps:
            break
        inside = (t >= t_on - eps) & (t <= t_off + eps)
        p = rep.feet[side][inside, :2]
        slip = float(np.sum(np.hypot(*np.diff(p, axis=0).T))) if len(p) > 1 else 0.0
        disp = float(np.hypot(*(p[-1] - p[0]))) if len(p) else 0.0
        impact = (
            inside & (t < t_on + rep.params.impact_window) if index > 0 else np.zeros_like(inside)
        )
        steady = inside & ~impact
        ratio = rep.ratio(side)
        f = rep.force[side]
        margin = half - np.abs(in_sole(rep.cop[side] - rep.feet[side][:, :2], rep.yaw[side]))
        loaded = steady & ~np.isnan(ratio)
        q = rep.feet[side][impact, :2]
        impact_slip = float(np.sum(np.hypot(*np.diff(q, axis=0).T))) if len(q) > 1 else 0.0
        rows.append(
            (
                index,
                side,
                t_on,
                t_off,
                float(np.min(rep.mu_feet[side][inside])) if inside.any() else float("nan"),
                slip,
                impact_slip,
                disp,
                float(np.nanmax(ratio[loaded])) if loaded.any() else float("nan"),
                float(np.nanmax(ratio[loaded] / rep.mu_feet[side][loaded]))
                if loaded.any()
                else float("nan"),
                float(np.min(margin[loaded])) if loaded.any() else float("nan"),
                float(np.max(f[impact, 2]) / rep.weight) if impact.any() else float("nan"),
                float(np.nanmax(ratio[impact]))
                if (impact & ~np.isnan(ratio)).any()
                else float("nan"),
            )
        )
    return step_columns(rows)


def step_columns(rows: list[tuple]) -> dict[str, np.ndarray]:
    """Rows of `STEP_COLUMNS` values (one per contact) as named columns."""
    cols = list(zip(*rows, strict=True))
    return {
        name: np.array(col, dtype=object if name == "side" else (int if name == "index" else float))
        for name, col in zip(STEP_COLUMNS, cols, strict=True)
    }


def in_sole(v: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """(n, 2) world offsets ``v`` in the frames of a sole turned by ``yaw`` (n,) [rad]."""
    if not np.any(yaw):
        return v
    c, s = np.cos(yaw), np.sin(yaw)
    return np.column_stack([c * v[:, 0] + s * v[:, 1], -s * v[:, 0] + c * v[:, 1]])


def calibrate_friction(
    mu: float,
    load_ratios: tuple[float, ...] = (0.5, 0.9, 0.98, 1.02, 1.1),
    load: float = 60.0 * GRAVITY,
    duration: float = 1.0,
    params: ReplayParams | None = None,
    robot: RobotParams | None = None,
) -> dict[float, float]:
    """Slide [m] of one loaded foot box over ``duration`` under a horizontal force of
    ``ratio * mu * load`` [N], for each ratio; the floor and solver as in
    [`replay`][slipwalk.physics.replay.replay]."""
    mj = _mujoco()
    params = params if params is not None else ReplayParams()
    robot = robot if robot is not None else RobotParams()
    check_mu(mu)
    check_positive("load", load)
    L, W, th = robot.foot_length / 2, robot.foot_width / 2, params.foot_thickness / 2
    xml = f"""<mujoco><option timestep="{params.timestep}" integrator="Euler" cone="elliptic"
 noslip_iterations="{params.noslip_iterations}" gravity="0 0 {-GRAVITY}"/><worldbody>
<geom name="floor" type="plane" size="100 100 0.1" friction="{mu} 0.005 0.0001" priority="1"
 condim="3" solref="{params.contact_timeconst} 1"/>
<body name="foot" pos="0 0 {th}"><joint type="slide" axis="1 0 0"/>
<joint type="slide" axis="0 1 0"/><joint type="slide" axis="0 0 1"/>
<geom type="box" size="{L} {W} {th}" mass="{load / GRAVITY}"/>
</body></worldbody></mujoco>"""
    out = {}
    for ratio in load_ratios:
        model = mj.MjModel.from_xml_string(xml)
        data = mj.MjData(model)
        for _ in range(round(params.settle / params.timestep)):
            mj.mj_step(model, data)
        x0 = data.qpos[:2].copy()
        data.xfrc_applied[model.body("foot").id, 0] = ratio * mu * load
        for _ in range(round(duration / params.timestep)):
            mj.mj_step(model, data)
        out[float(ratio)] = float(np.hypot(*(data.qpos[:2] - x0)))
    return out
