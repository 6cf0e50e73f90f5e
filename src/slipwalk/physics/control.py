"""Control-rate references from an executed run: CoM, ZMP, feet, contact phase.

The CoM jerk is piecewise constant over each sample, so the CoM state between samples
is the exact cubic of [`lipm.integrate`][slipwalk.mpc.lipm.integrate] (not a fit): the value at
every sample time is the logged state itself. Swing feet follow a quintic in x, y and yaw from
lift-off to the landing pose that is re-planned at every MPC tick from the foot's current position,
yaw, their rates and accelerations towards that tick's target (continuous up to acceleration when
the target moves), and a sextic ``64 apex s³(1 - s)³`` in z. Both start and end at rest (zero
velocity and acceleration). With ``SwingParams.reach`` set, a target moved by a re-plan further
than the swing can reach in the time left is cut to what it can
([`reach`][slipwalk.physics.control.reach]): the landing is committed there. A target moved
further than ``SwingParams.relift`` in the swing's second half lifts the sole again
([`SwingLift.again`][slipwalk.physics.control.SwingLift.again]). A foot on the floor
keeps its pose; once a footstep plan has run out, no foot lifts. With adaptive step timing (docs/guide/step-timing.md) each sample's plan says
when the foot lands (``t_land``): the quintic aims at that time, and the sextic is that of the
newest swing duration plus a quintic blend, from the jump a changed duration makes to zero at
touch-down (continuous up to acceleration; none while the duration does not change, so fixed
timing is untouched).

Time grid: ``t_i = i / rate``, ``i = 0..K r`` with ``r = rate T`` control samples per MPC
sample (so both ends of the run are included, as in TSID's LIPM examples).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..mpc.lipm import integrate, zmp
from ..mpc.timing import QUINTIC_PEAK, quintic_reach
from ..params import GaitParams, check_nonnegative, check_positive
from ..scenario.closed_loop import Run

DEFAULT_RATE = 1000.0  # [Hz]
FEET = ("right", "left")
TSID_FOOT = {"right": "RF", "left": "LF"}


@dataclass(frozen=True)
class SwingParams:
    """Shape of the swing-foot trajectory.

    Attributes:
        apex: [m] sole height above the floor at mid-swing, in [0, `MAX_APEX`].
        reach: [m/s²] the most acceleration a re-plan's move of the target may add to the
            swing (the move's rest-to-rest quintic over the time left peaks at
            ``QUINTIC_PEAK move / D²``); a farther move is cut to this, its landing
            committed (None, the default: no cut, the target as planned). At 10 m/s² it
            mends two Talos walks pushed late in a swing and makes two others fall
            (docs/guide/humanoid.md, "A swing re-aimed late").
        relift: [m] a re-plan that moves the target further than this in the swing's
            second half lifts the sole again: a new sextic over the time left ``D``, of
            ``apex`` or what ``relift_acceleration`` allows in ``D`` if lower (the sole on
            its way down met the floor short of a target a push had moved); None: never.
        relift_acceleration: [m/s²] that sextic's peak acceleration, at most
            (``SEXTIC_PEAK apex / D²``): 10 lands softer than the full apex over 0.2 s
            (docs/guide/humanoid.md, "A swing lifted again").
    """

    apex: float = 0.05  # [m] sole height above the floor at mid-swing
    reach: float | None = None  # [m/s²] a re-aimed swing's extra acceleration, at most
    relift: float | None = 0.1  # [m] a late re-aim this far lifts the sole again
    relift_acceleration: float = 10.0  # [m/s²] the lifted sole's peak acceleration, at most

    def __post_init__(self) -> None:
        if check_nonnegative("swing.apex", self.apex) > MAX_APEX:
            raise ParameterError("swing.apex", self.apex, f"a height in [0, {MAX_APEX:g}] m")
        if self.reach is not None:
            check_positive("swing.reach", self.reach)
        if self.relift is not None:
            check_positive("swing.relift", self.relift)
        check_positive("swing.relift_acceleration", self.relift_acceleration)


def reach(aim: np.ndarray | None, target: np.ndarray, D: float, accel: float | None) -> np.ndarray:
    """The target (x, y, yaw) a swing re-aimed from ``aim`` (the target it aimed at up to
    now; None: the first) can take with ``D`` [s] left: the quintic from the reference's
    state is the old one plus a rest-to-rest quintic of the move, whose peak acceleration
    is ``QUINTIC_PEAK move / D²``; a move beyond ``accel`` is cut to it along its
    direction (the landing committed to where the foot can go). ``target`` itself when
    within reach (or ``accel`` None)."""
    if aim is None or accel is None:
        return target
    d = target[:2] - aim[:2]
    n = float(np.hypot(d[0], d[1]))
    most = quintic_reach(accel, D)
    if n <= most:
        return target
    out = np.array(target, dtype=float)
    out[:2] = aim[:2] + d * (most / n)
    return out


def lifts_again(
    aim: np.ndarray | None, target: np.ndarray, lifted: int, duration: int, relift: float | None
) -> bool:
    """Whether a swing re-aimed from ``aim`` to ``target`` (x, y, yaw) ``lifted`` samples
    into a swing of ``duration`` lifts the sole again (``SwingParams.relift``): in its second
    half, the target moved further than ``relift`` [m]."""
    if relift is None or aim is None or 2 * lifted < duration:
        return False
    return bool(np.hypot(*(target[:2] - aim[:2])) > relift)


SEXTIC_PEAK = 24.0  # [-] the sextic's peak acceleration is this apex / D²


MAX_APEX = 2.0  # [m] a swing apex higher than this is not a step (1e308 overflowed to NaN)
MAX_RATE = 1e5  # [Hz] control rates above this: a reference array per 10 µs is no controller's


def per_sample(rate: float, sample_time: float) -> int:
    """Control samples per MPC sample, ``rate T``; raise unless a whole number >= 1."""
    r = check_positive("rate", rate)
    if r > MAX_RATE:  # (1e12 asked for 4 TiB of references)
        raise ParameterError("rate", rate, f"a rate [Hz] of at most {MAX_RATE:g}")
    n = round(r * sample_time)
    if n < 1 or abs(n - r * sample_time) > 1e-9 * max(1.0, r * sample_time):
        raise ParameterError(
            "rate",
            rate,
            f"a rate [Hz] that is a whole multiple of 1/T = {1 / sample_time:g} Hz",
            f"e.g. {max(n, 1) / sample_time:g}",
        )
    return n


@dataclass(frozen=True)
class ControlTrajectory:
    """References at control rate; n = K r + 1 samples, row i at ``t[i]``.

    Phase and side at ``t[i]`` are those of the MPC sample that starts there (the last
    row takes the last sample's).

    Attributes:
        t: (n,) [s] the instants.
        com: (n, 3) [m] CoM position; z is the constant CoM height.
        dcom: (n, 3) [m/s] CoM velocity.
        ddcom: (n, 3) [m/s²] CoM acceleration.
        cop: (n, 2) [m] the ZMP ``c - (h/g) c''``.
        feet: side (``left``/``right``) -> (position [m], velocity [m/s], acceleration
            [m/s²]), each (n, 3), of the sole centre; z = 0 on the floor.
        phase: (n,) ``DS``/``SS``.
        side: (n,) stance side ``left``/``right`` (the support foot of single support,
            the foot that just landed in double support).
        rate: [Hz] the control rate.
        yaw: side -> (n,) [rad] the sole's yaw (counter-clockwise about z from the world
            x axis, not wrapped); the sole's orientation is the rotation by ``yaw`` about
            z (all zero for the paper's axis-aligned feet).
        yaw_rate: side -> (n,) [rad/s] its rate.
        yaw_acceleration: side -> (n,) [rad/s²] its acceleration.
        target: (n, 2) [m] where the tick's plan lands the foot that is not ``side``: the
            swing foot's target, or in double support the trailing foot's next footstep
            (NaN where no plan says: before the first, and at rest).
    """

    t: np.ndarray
    com: np.ndarray
    dcom: np.ndarray
    ddcom: np.ndarray
    cop: np.ndarray
    feet: dict[str, tuple[np.ndarray, ...]]
    phase: np.ndarray
    side: np.ndarray
    rate: float  # [Hz]
    yaw: dict[str, np.ndarray]
    yaw_rate: dict[str, np.ndarray]
    yaw_acceleration: dict[str, np.ndarray]
    target: np.ndarray

    @property
    def n(self) -> int:
        """Number of instants."""
        return len(self.t)

    def tsid_arrays(self) -> dict[str, np.ndarray]:
        """The fields of TSID's LIPM examples (``com`` (3, n), ``cop`` (2, n), ...,
        ``contact_phase`` (n,) stance side), plus ``t`` (n,), ``phase`` (n,) and each
        sole's yaw ``yaw_RF``, ``dyaw_RF``, ``ddyaw_RF`` (n,) (and ``_LF``)."""
        out = {
            "com": self.com.T,
            "dcom": self.dcom.T,
            "ddcom": self.ddcom.T,
        }
        for side in FEET:
            p, v, a = self.feet[side]
            f = TSID_FOOT[side]
            out[f"x_{f}"], out[f"dx_{f}"], out[f"ddx_{f}"] = p.T, v.T, a.T
            out[f"yaw_{f}"] = self.yaw[side]
            out[f"dyaw_{f}"] = self.yaw_rate[side]
            out[f"ddyaw_{f}"] = self.yaw_acceleration[side]
        out["contact_phase"] = self.side.astype(str)
        out["cop"] = self.cop.T
        out["t"] = self.t
        out["phase"] = self.phase.astype(str)
        return {k: np.ascontiguousarray(v) for k, v in out.items()}

    def columns(self) -> dict[str, np.ndarray]:
        """One column per scalar, for ``control.csv`` (names as the npz, ``_x/_y/_z``)."""
        cols: dict[str, np.ndarray] = {"t": self.t}
        for name, a in self.tsid_arrays().items():
            if name in ("t", "contact_phase", "phase"):
                continue
            if a.ndim == 1:  # the yaws: one column each
                cols[name] = a
                continue
            for k in range(a.shape[0]):
                cols[f"{name}_{'xyz'[k]}"] = a[k]
        cols["contact_phase"] = self.side
        cols["phase"] = self.phase
        return cols


def com_states(run: Run, rate: float = DEFAULT_RATE) -> tuple[np.ndarray, np.ndarray]:
    """Exact CoM states at control rate: t (n,), states (n, 2, 3) (axis, (c, c', c'')).

    Row i in ``(t_k, t_k+1]`` comes from the state logged at the end of sample k and that
    sample's jerk, integrated back by ``t_i - t_k+1 <= 0``; at sample times it is the
    logged state (before any push applied at the start of the next sample).
    """
    T = run.scenario.params.gait.sample_time
    r = per_sample(rate, T)
    K = run.n
    i = np.arange(K * r + 1)
    k = np.maximum((i + r - 1) // r - 1, 0)  # sample whose interval (t_k, t_k+1] holds i
    end = np.stack(
        [np.column_stack([run[f"com_{a}"], run[f"com_v{a}"], run[f"com_a{a}"]]) for a in "xy"],
        axis=1,
    )  # (K, 2, 3)
    jerk = np.column_stack([run["jerk_x"], run["jerk_y"]])  # (K, 2)
    dt = ((i - (k + 1) * r) * (T / r))[:, None]  # (n, 1) [s], <= 0
    return i * (T / r), integrate(end[k], jerk[k], dt)


def quintic(p0, v0, a0, pf, D: float) -> np.ndarray:
    """(6, d) coefficients from (p0, v0, a0) at 0 to (pf, 0, 0) at D; inputs (d,)."""
    dp = pf - p0 - v0 * D - a0 * D * D / 2
    dv = -v0 - a0 * D
    da = -a0
    M = np.array(
        [[D**3, D**4, D**5], [3 * D**2, 4 * D**3, 5 * D**4], [6 * D, 12 * D**2, 20 * D**3]]
    )
    c345 = np.linalg.solve(M, np.vstack([dp, dv, da]))
    return np.vstack([p0, v0, a0 / 2, c345])


def poly(c: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity, acceleration (len(tau), d) of the polynomial c (6, d)."""
    P = np.vander(tau, 6, increasing=True)
    k = np.arange(6)
    V = np.zeros_like(P)
    V[:, 1:] = P[:, :-1] * k[1:]
    A = np.zeros_like(P)
    A[:, 2:] = P[:, :-2] * (k[2:] * (k[2:] - 1))
    return P @ c, V @ c, A @ c


def lift(s: np.ndarray, duration: float, apex: float):
    """Swing height ``64 apex s³(1-s)³`` and its time derivatives, s in [0, 1]."""
    z = 64 * apex * s**3 * (1 - s) ** 3
    dz = 64 * apex * (3 * s**2 * (1 - s) ** 3 - 3 * s**3 * (1 - s) ** 2) / duration
    ddz = (
        64
        * apex
        * (6 * s * (1 - s) ** 3 - 18 * s**2 * (1 - s) ** 2 + 6 * s**3 * (1 - s))
        / duration**2
    )
    return z, dz, ddz


def swing_time(gait: GaitParams, samples: int) -> float:
    """[s] a swing of ``samples`` MPC samples: ``gait.single_support`` itself when it is
    the gait's (so fixed timing reads the parameter, to the bit)."""
    return gait.single_support if samples == gait.ss_samples else samples * gait.sample_time


class SwingLift:
    """The height of one swing whose duration may change at MPC samples.

    `tick` gives the rows of one MPC sample: the sextic [`lift`][slipwalk.physics.control.lift] of the newest
    duration plus a blend, a quintic from the jump each change of duration made (height,
    rate and acceleration against the reference up to then) to rest at zero by
    touch-down. While the duration stays the same the blend is zero: the sextic alone.
    [`again`][slipwalk.physics.control.SwingLift.again] starts a new sextic at the next
    sample, over the time left; the blend takes the jump the same way.
    """

    def __init__(self, apex: float, r: int, T: float, relift_acceleration: float = 10.0) -> None:
        self.apex, self.r, self.T = apex, r, T
        self.relift_acceleration = relift_acceleration  # [m/s²] see SwingParams
        self._j = np.arange(r + 1)
        self._last: int | None = None  # the duration [samples] of the last sample
        self._end = np.zeros(3)  # (z, dz, ddz) of the reference at the end of it
        self._blend = np.zeros(3)  # the blend's state there
        self._from, self._apex = 0, apex  # the sextic: from this sample after lift-off, [m]
        self._again = False  # a new sextic starts at the next sample

    def again(self, lifted: int, duration: int) -> None:
        """Lift again: the sextic restarts ``lifted`` samples after lift-off, in a swing of
        ``duration`` samples, its apex what ``relift_acceleration`` allows if that is lower."""
        D = (duration - lifted) * self.T
        self._apex = min(self.apex, self.relift_acceleration * D * D / SEXTIC_PEAK)
        self._from, self._again = lifted, True

    def tick(self, lifted: int, duration: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(z, dz, ddz), each (r + 1,), of the sample ``lifted`` samples after lift-off in a
        swing of ``duration`` samples."""
        r, T, o = self.r, self.T, self._from
        u = ((lifted - o) * r + self._j) / ((duration - o) * r)
        z, dz, ddz = lift(u, (duration - o) * T, self._apex)
        if self._last is not None and (duration != self._last or self._again):
            self._blend += self._end - np.array([z[0], dz[0], ddz[0]])
        self._again = False
        if self._blend.any():
            D = (duration - lifted) * T
            c = quintic(self._blend[:1], self._blend[1:2], self._blend[2:], np.zeros(1), D)
            bz, bdz, bddz = poly(c, self._j * (T / r))
            z, dz, ddz = z + bz[:, 0], dz + bdz[:, 0], ddz + bddz[:, 0]
            self._blend = np.array([bz[-1, 0], bdz[-1, 0], bddz[-1, 0]])
        self._last, self._end = duration, np.array([z[-1], dz[-1], ddz[-1]])
        return z, dz, ddz


def foot_trajectories(
    run: Run, rate: float = DEFAULT_RATE, swing: SwingParams | None = None
) -> dict[str, tuple[np.ndarray, ...]]:
    """side -> (pos, vel, acc), each (n, 3), on the grid of
    [`com_states`][slipwalk.physics.control.com_states]."""
    return _soles(run, rate, swing)[0]


def foot_yaws(run: Run, rate: float = DEFAULT_RATE) -> dict[str, tuple[np.ndarray, ...]]:
    """side -> (yaw [rad], yaw rate [rad/s], yaw acceleration [rad/s²]), each (n,), on the
    grid of [`com_states`][slipwalk.physics.control.com_states]."""
    return _soles(run, rate, None)[1]


def _soles(run: Run, rate: float, swing: SwingParams | None):
    """(side -> (pos, vel, acc) (n, 3), side -> (yaw, rate, acc) (n,)) of both soles."""
    swing = swing if swing is not None else SwingParams()
    gait = run.scenario.params.gait
    T = gait.sample_time
    r = per_sample(rate, T)
    K = run.n
    n = K * r + 1
    fs = run.footsteps
    target = np.column_stack([run["target_x"], run["target_y"], run["target_yaw"]])
    # (x, y, yaw) of each sole and their derivatives; z apart
    planar = {s: tuple(np.zeros((n, 3)) for _ in range(3)) for s in FEET}
    height = {s: tuple(np.zeros(n) for _ in range(3)) for s in FEET}
    # Pose of each foot held since its last landing; swing segments overwrite it.
    first_side = str(fs["side"][0])
    other = "left" if first_side == "right" else "right"
    planar[first_side][0][:] = (fs["x"][0], fs["y"][0], fs["yaw"][0])
    planar[other][0][:] = (*run.initial_previous, run.initial_previous_yaw)
    single = np.asarray(run["phase"]) == "SS"
    lands = np.round(np.asarray(fs["t_land"]) / T).astype(int)
    # samples from each sample to its plan's touch-down (its own included)
    remaining = np.round(np.asarray(run["t_land"]) / T).astype(int) - np.arange(K)
    for j, k0 in enumerate(lands):  # step j: footstep j is the stance, the other foot swings
        stop = min(int(lands[j + 1]) if j + 1 < len(lands) else K, K)  # its samples walked
        lifted = np.flatnonzero(single[k0:stop])
        if k0 >= K or not lifted.size:
            continue  # no swing in this step (the run ends, or the robot is at rest)
        k_off = int(k0 + lifted[0])  # the swing foot's lift-off sample
        side = "left" if str(fs["side"][j]) == "right" else "right"  # the swing foot
        pos, vel, acc = planar[side]
        z, dz, ddz = height[side]
        rise = SwingLift(swing.apex, r, T, swing.relift_acceleration)
        off = k_off * r  # grid index of lift-off
        p = pos[min(off, n - 1)].copy()
        v = np.zeros(3)
        a = np.zeros(3)
        # the target aimed at last (as the loop's PlanningLoop._swing)
        aim: np.ndarray | None = None
        for k in range(k_off, stop):
            was, aim = aim, reach(aim, target[k], remaining[k] * T, swing.reach)
            if lifts_again(was, aim, k - k_off, k - k_off + int(remaining[k]), swing.relift):
                rise.again(k - k_off, k - k_off + int(remaining[k]))
            c = quintic(p, v, a, aim, remaining[k] * T)
            i = np.arange(k * r, min((k + 1) * r, n - 1) + 1)
            pp, vv, aa = poly(c, (i - k * r) * (T / r))
            pos[i], vel[i], acc[i] = pp, vv, aa
            p, v, a = pp[-1], vv[-1], aa[-1]
            h = rise.tick(k - k_off, k - k_off + int(remaining[k]))
            z[i], dz[i], ddz[i] = (x[: len(i)] for x in h)
        land = stop * r if j + 1 < len(lands) else n  # grid index of touch-down, if any
        if land <= n - 1:
            pos[land:] = pos[land]
            vel[land:] = 0.0
            acc[land:] = 0.0
    feet, yaws = {}, {}
    for s in FEET:
        feet[s] = tuple(
            np.column_stack([xy[:, :2], h]) for xy, h in zip(planar[s], height[s], strict=True)
        )
        yaws[s] = tuple(np.ascontiguousarray(xy[:, 2]) for xy in planar[s])
    return feet, yaws


def weight_shares(ref: ControlTrajectory, run: Run) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """On ref's grid, per foot (right, left): (n, 2) weight share, (n, 2) bool in swing,
    (n, 2) [s] time since lift-off (0 when not in swing)."""
    gait = run.scenario.params.gait
    T, S, ds = gait.sample_time, gait.step_samples, gait.ds_samples
    r = round(ref.rate * T)
    i = np.arange(ref.n)
    k = np.minimum(i // r, run.n - 1)  # MPC sample starting at t_i
    stance_left = ref.side == "left"
    if run.scenario.params.step_timing == "fixed":
        into = i - (k - k % S) * r  # control samples into the step
        lead = np.where(into < ds * r, into / max(ds * r, 1), 1.0)
        lifted = into >= ds * r
        since_lift = (into - ds * r) * (T / r)
    else:  # steps start at the landings, swings at the step's first single-support sample
        k0, k_off = _step_starts(run)
        single = np.asarray(run["phase"]) == "SS"
        into = i - k0[k] * r
        lifted = single[k]
        lead = np.where(lifted, 1.0, into / max(ds * r, 1))
        since_lift = (i - k_off[k] * r) * (T / r)
    share = np.where(
        stance_left[:, None], np.column_stack([1 - lead, lead]), np.column_stack([lead, 1 - lead])
    )
    swing = np.column_stack([stance_left, ~stance_left]) & lifted[:, None]
    since = np.where(swing, since_lift[:, None], 0.0)
    return share, swing, since


def _step_starts(run: Run) -> tuple[np.ndarray, np.ndarray]:
    """(K,) each sample's step start (the landing it follows) and its first
    single-support sample (the step's lift-off; K if it has none), [samples]."""
    T, K = run.scenario.params.gait.sample_time, run.n
    lands = np.round(np.asarray(run.footsteps["t_land"]) / T).astype(int)
    k0 = lands[np.searchsorted(lands, np.arange(K), side="right") - 1]
    single = np.asarray(run["phase"]) == "SS"
    k_off = np.full(K, K)
    for a, b in zip(lands, [*lands[1:], K], strict=True):
        s = np.flatnonzero(single[a:b])
        if s.size:
            k_off[a:b] = a + s[0]
    return k0, k_off


def swing_durations(ref: ControlTrajectory, run: Run) -> np.ndarray:
    """(n, 2) [s] on ref's grid, per foot (right, left): the duration, lift-off to
    touch-down, of its swing as planned at that tick (0 when not in swing), as
    [`PlanningLoop`][slipwalk.physics.loop.PlanningLoop] has it."""
    gait = run.scenario.params.gait
    T = gait.sample_time
    r = round(ref.rate * T)
    i = np.arange(ref.n)
    k = np.minimum(i // r, run.n - 1)
    _, k_off = _step_starts(run)
    remaining = np.round(np.asarray(run["t_land"]) / T).astype(int) - np.arange(run.n)
    samples = (k - k_off[k] + remaining[k]).astype(int)
    duration = np.array([swing_time(gait, int(q)) for q in samples])
    _, swing, _ = weight_shares(ref, run)
    return np.where(swing, duration[:, None], 0.0)


def control_trajectory(
    run: Run, rate: float = DEFAULT_RATE, swing: SwingParams | None = None
) -> ControlTrajectory:
    """All references of ``run`` at ``rate`` [Hz] (a whole multiple of 1/T)."""
    gait, robot = run.scenario.params.gait, run.scenario.params.robot
    r = per_sample(rate, gait.sample_time)
    t, s = com_states(run, rate)
    n = len(t)
    h = robot.com_height
    com = np.column_stack([s[:, 0, 0], s[:, 1, 0], np.full(n, h)])
    dcom = np.column_stack([s[:, 0, 1], s[:, 1, 1], np.zeros(n)])
    ddcom = np.column_stack([s[:, 0, 2], s[:, 1, 2], np.zeros(n)])
    cop = zmp(s, robot.pendulum_height)  # (n, 2)
    k = np.minimum(np.arange(n) // r, run.n - 1)
    feet, yaws = _soles(run, rate, swing)
    return ControlTrajectory(
        t=t,
        com=com,
        dcom=dcom,
        ddcom=ddcom,
        cop=cop,
        feet=feet,
        phase=np.asarray(run["phase"], dtype=object)[k],
        side=np.asarray(run["side"], dtype=object)[k],
        rate=float(rate),
        yaw={f: y[0] for f, y in yaws.items()},
        yaw_rate={f: y[1] for f, y in yaws.items()},
        yaw_acceleration={f: y[2] for f, y in yaws.items()},
        target=np.column_stack([run["target_x"], run["target_y"]])[k],
    )


__all__ = [
    "DEFAULT_RATE",
    "ControlTrajectory",
    "SwingParams",
    "com_states",
    "control_trajectory",
    "foot_trajectories",
    "foot_yaws",
    "lift",
    "per_sample",
    "poly",
    "quintic",
    "QUINTIC_PEAK",
    "reach",
    "SwingLift",
    "lifts_again",
    "swing_durations",
    "swing_time",
    "weight_shares",
]
