"""The paper's claims (``docs/spec/paper-claims.md``) checked in numbers.

One function per claim id, each implementing the "measured as" column and the band of
the claims table on plain column data, so a claim reads the same from an in-memory
[`Run`][slipwalk.scenario.closed_loop.Run] and from the CSV files that ``slipwalk reproduce``
writes ([`RunData.from_run`][slipwalk.paper.claims.RunData.from_run],
[`RunData.from_dir`][slipwalk.paper.claims.RunData.from_dir]).

Windows are on the sample END time ``t``: ``start <= t < stop`` [s]
([`in_window`][slipwalk.scenario.metrics.in_window]). The RCoF of a sample is
``(rcof_x, rcof_y) = com_a / g`` at its end.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..output import read_csv
from ..params import FrictionCone
from ..scenario.closed_loop import Run
from ..scenario.metrics import in_window

STEADY = (6.0, 9.6)  # [s] scenario 1, steady walking at 1 m/s
BEFORE = (2.4, 4.2)  # [s] scenario 2, before the friction drop
AFTER = (6.0, 12.0)  # [s] scenario 2, after it
EDGE = 0.005  # [m] C1c: "within 5 mm of its box edge in x"
TOLERANCE = 1e-6  # C4a: RCoF above mu_ap by more than this is a violation

# Scenario names the claims read (the bundled paper scenarios).
BETA, GAMMA, S2 = "paper-s1-beta", "paper-s1-gamma", "paper-s2"
DELTAS: tuple[tuple[float, str], ...] = (
    (0.0, GAMMA),  # fig. 5's delta = 0 is fig. 4's run
    (1.0, "paper-s1-delta-1"),
    (10.0, "paper-s1-delta-10"),
    (50.0, "paper-s1-delta-50"),
    (100.0, "paper-s1-delta-100"),
    (200.0, "paper-s1-delta-200"),
)
SCENARIOS: tuple[str, ...] = (BETA, GAMMA, *(n for _, n in DELTAS[1:]), S2)


@dataclass(frozen=True)
class RunData:
    """What a claim needs from one run: its columns and two scenario constants.

    Attributes:
        samples: trajectory columns, each (K,) (``t, com_x, com_vx, zmp_x, rcof_x, mu_av,
            support_x, support_y, phase, ...``; the units of ``trajectory.csv``).
        footsteps: footstep columns, each (F,).
        foot_length: [m] size of the ZMP box along x.
        mu_ap_factor: [-] ``mu_ap / mu_av`` of the cone the run used (the pyramid's
            sqrt(2)/2).
        name: the scenario's name.
    """

    samples: Mapping[str, np.ndarray]
    footsteps: Mapping[str, np.ndarray]
    foot_length: float
    mu_ap_factor: float
    name: str = ""

    @classmethod
    def from_run(cls, run: Run) -> RunData:
        """The data of a run in memory."""
        p = run.scenario.params
        return cls(
            run.samples, run.footsteps, p.robot.foot_length, p.cone.inner_factor, run.scenario.name
        )

    @classmethod
    def from_dir(cls, path: str | Path) -> RunData:
        """A run as written by ``export.write_run``: trajectory.csv, footsteps.csv, summary.json."""
        path = Path(path)
        scenario = json.loads((path / "summary.json").read_text(encoding="utf-8"))["scenario"]
        cone = FrictionCone(scenario["friction"]["cone"], scenario["friction"]["facets"])
        return cls(
            read_csv(path / "trajectory.csv"),
            read_csv(path / "footsteps.csv"),
            float(scenario["robot"]["foot_length"]),
            cone.inner_factor,
            scenario["name"],
        )

    def __getitem__(self, column: str) -> np.ndarray:
        return np.asarray(self.samples[column])

    def window(self, span: tuple[float, float]) -> np.ndarray:
        """(K,) bool mask of the samples with ``span[0] <= t < span[1]``."""
        return in_window(self["t"], *span)

    @property
    def rcof(self) -> np.ndarray:
        """(K,) norm of the RCoF, ``sqrt(rcof_x² + rcof_y²)``."""
        return np.hypot(self["rcof_x"], self["rcof_y"])

    @property
    def single_support(self) -> np.ndarray:
        """(K,) bool: the single-support samples."""
        return self["phase"] == "SS"


@dataclass(frozen=True)
class ClaimResult:
    """One row of the claims table: what the paper says, what we measured, the verdict.

    Attributes:
        id: the claim's id (``C1a``).
        figure: the figure it reads (``fig. 3 (a)``).
        paper_says: the claims table's wording.
        quote: the paper's sentence.
        measured: our value(s), formatted with their units.
        band: the band, as text.
        passed: the measurement is inside the band.
        values: the numbers behind ``measured`` (SI units: m, m/s, s; RCoF and mu [-]).
    """

    id: str
    figure: str  # "fig. 3 (a)"
    paper_says: str  # the claims table's wording
    quote: str  # the paper's sentence
    measured: str  # our value(s), formatted
    band: str  # the band, as text
    passed: bool
    values: dict[str, float] = field(default_factory=dict)  # the numbers behind `measured`

    def row(self) -> dict[str, object]:
        """A flat record for JSON/CSV."""
        return {
            "id": self.id,
            "figure": self.figure,
            "paper_says": self.paper_says,
            "measured": self.measured,
            "band": self.band,
            "passed": self.passed,
            "values": self.values,
        }


@dataclass(frozen=True)
class Claim:
    """A claim id, what it cites, the scenarios it reads and the function that checks it.

    Attributes:
        id: the claim's id (``C1a``).
        figure: the figure it reads.
        paper_says: the claims table's wording.
        quote: the paper's sentence.
        band: the band, as text.
        scenarios: the names of the runs ``check`` reads, in its argument order.
        check: ``check(*runs) -> (measured text, values, passed)``.
    """

    id: str
    figure: str
    paper_says: str
    quote: str
    band: str
    scenarios: tuple[str, ...]
    check: Callable[..., tuple[str, dict[str, float], bool]]

    def evaluate(self, runs: Mapping[str, RunData]) -> ClaimResult:
        """The claim checked on ``runs`` (scenario name -> data); KeyError if one is missing."""
        missing = [s for s in self.scenarios if s not in runs]
        if missing:
            raise KeyError(f"claim {self.id} needs the runs {missing}")
        measured, values, passed = self.check(*(runs[s] for s in self.scenarios))
        return ClaimResult(
            self.id,
            self.figure,
            self.paper_says,
            self.quote,
            measured,
            self.band,
            bool(passed),
            {k: float(v) for k, v in values.items()},
        )


# -- measurements shared by several claims ------------------------------------------------


def mean_vx(run: RunData, span: tuple[float, float] = STEADY) -> float:
    """[m/s] mean forward CoM velocity over ``span`` [s]."""
    return float(run["com_vx"][run.window(span)].mean())


def max_rcof(run: RunData, span: tuple[float, float] = STEADY) -> float:
    """[-] largest RCoF (the norm, ``|c''|/g``) over ``span`` [s]."""
    return float(run.rcof[run.window(span)].max())


def com_zmp_distance(run: RunData, span: tuple[float, float] = STEADY) -> float:
    """Mean ``abs(com_x - zmp_x)`` [m] in the window."""
    w = run.window(span)
    return float(np.abs(run["com_x"][w] - run["zmp_x"][w]).mean())


def step_length(run: RunData, span: tuple[float, float]) -> float:
    """Mean forward length [m] of the steps landing in the window.

    A step's length is its foot's x minus the x of the foot before it; a step lands in
    the window when ``start <= t_land < stop``.
    """
    fs = run.footsteps
    lengths = np.diff(np.asarray(fs["x"], dtype=float))
    lands = in_window(np.asarray(fs["t_land"], dtype=float)[1:], *span)
    return float(lengths[lands].mean()) if lands.any() else float("nan")


def foot_groups(run: RunData) -> list[np.ndarray]:
    """Sample indices of each foot's stay: runs of consecutive equal support centres.

    ``support_x, support_y`` is the centre of the ZMP box each sample is constrained to,
    so in ``previous-foot`` mode a double-support sample falls in the group of the
    previous foot. Two consecutive feet never share a centre (they alternate sides).
    """
    sx, sy = run["support_x"], run["support_y"]
    change = (np.abs(np.diff(sx)) > 1e-9) | (np.abs(np.diff(sy)) > 1e-9)
    starts = np.concatenate([[0], np.flatnonzero(change) + 1])
    stops = np.concatenate([starts[1:], [len(sx)]])
    return [np.arange(a, b) for a, b in zip(starts, stops, strict=True)]


def zmp_travel(run: RunData, span: tuple[float, float]) -> tuple[float, int]:
    """Mean forward ZMP travel [m] over the feet whose stay lies in the window; foot count.

    Travel of one foot = ``zmp_x`` of the last sample assigned to it minus ``zmp_x`` of
    the first. A foot counts only when ALL its samples are inside the window (a foot cut
    by the window edge would report part of its travel).
    """
    w = run.window(span)
    zx = run["zmp_x"]
    travels = [zx[g[-1]] - zx[g[0]] for g in foot_groups(run) if w[g].all()]
    return (float(np.mean(travels)) if travels else float("nan")), len(travels)


# -- one function per claim id ------------------------------------------------------------


def c1a(beta: RunData) -> tuple[str, dict[str, float], bool]:
    """Mean ``com_vx`` in the steady window, band 0.95 to 1.05 m/s."""
    v = mean_vx(beta)
    return f"mean vx = {v:.3f} m/s", {"mean_vx": v}, 0.95 <= v <= 1.05


def c1b(beta: RunData) -> tuple[str, dict[str, float], bool]:
    """Max of ``sqrt(rcof_x² + rcof_y²)`` in the steady window, band 0.15 to 0.25."""
    r = max_rcof(beta)
    return f"max RCoF = {r:.3f}", {"max_rcof": r}, 0.15 <= r <= 0.25


def c1c(beta: RunData) -> tuple[str, dict[str, float], bool]:
    """Share of single-support samples in the steady window on the edge of their box in x.

    On the edge: ``abs(foot_length/2 - abs(zmp_x - support_x)) <= 5 mm`` (the absolute
    value also accepts a ZMP a hair outside the box, within solver tolerance). Band: > 0.5.
    """
    sel = beta.window(STEADY) & beta.single_support
    off = np.abs(beta["zmp_x"][sel] - beta["support_x"][sel])
    share = float(np.mean(np.abs(beta.foot_length / 2 - off) <= EDGE))
    return (
        f"{share:.0%} of {int(sel.sum())} SS samples on an x edge",
        {"share": share, "samples": float(sel.sum())},
        share > 0.5,
    )


def c2a(gamma: RunData, beta: RunData) -> tuple[str, dict[str, float], bool]:
    """Mean ``com_vx`` in 0.93 to 1.05 m/s, and its min-max spread in the window above C1's."""
    v = mean_vx(gamma)
    w_g, w_b = gamma.window(STEADY), beta.window(STEADY)
    spread = float(np.ptp(gamma["com_vx"][w_g]))
    spread_beta = float(np.ptp(beta["com_vx"][w_b]))
    return (
        f"mean vx = {v:.3f} m/s; spread {spread:.3f} vs {spread_beta:.3f} m/s (C1)",
        {"mean_vx": v, "spread": spread, "spread_c1": spread_beta},
        0.93 <= v <= 1.05 and spread > spread_beta,
    )


def c2b(gamma: RunData, beta: RunData) -> tuple[str, dict[str, float], bool]:
    """Max RCoF (as C1b) in 0.27 to 0.40, and above C1b's."""
    r, r_beta = max_rcof(gamma), max_rcof(beta)
    return (
        f"max RCoF = {r:.3f} (C1b {r_beta:.3f})",
        {"max_rcof": r, "max_rcof_c1": r_beta},
        0.27 <= r <= 0.40 and r > r_beta,
    )


def c2c(gamma: RunData) -> tuple[str, dict[str, float], bool]:
    """Mean ``abs(zmp_x - support_x)`` over single-support samples in the window, < 0.03 m."""
    sel = gamma.window(STEADY) & gamma.single_support
    d = float(np.abs(gamma["zmp_x"][sel] - gamma["support_x"][sel]).mean())
    return f"mean |ZMP x - centre| = {d * 1000:.1f} mm", {"mean_offset": d}, d < 0.03


def c3a(*sweep: RunData) -> tuple[str, dict[str, float], bool]:
    """Mean ``com_vx`` in the steady window strictly decreasing over delta 0, 1, 10, 50, 100, 200.

    The claims table names no window for C3a; like every scenario-1 claim it uses the
    steady window.
    """
    v = [mean_vx(r) for r in sweep]
    deltas = [d for d, _ in DELTAS]
    text = ", ".join(f"{x:.3f}" for x in v)
    return (
        f"mean vx [m/s] for delta {', '.join(f'{d:g}' for d in deltas)}: {text}",
        {f"mean_vx_delta_{d:g}": x for d, x in zip(deltas, v, strict=True)},
        all(b < a for a, b in zip(v[:-1], v[1:], strict=True)),
    )


def c3b(d200: RunData) -> tuple[str, dict[str, float], bool]:
    """delta = 200: max RCoF below 0.1 and mean ``com_vx`` in 0.3 to 0.5 m/s.

    Both in the steady window: the paper compares with the 0.35 of steady walking (C2b),
    and the claims table's scenario-1 header fixes that window. The choice matters: over
    the whole run the peak is just above 0.1 (at the stop after 9.6 s).
    """
    r, v = max_rcof(d200), mean_vx(d200)
    return (
        f"max RCoF = {r:.3f}; mean vx = {v:.3f} m/s",
        {"max_rcof": r, "mean_vx": v},
        r < 0.1 and 0.3 <= v <= 0.5,
    )


def c3c(d100: RunData, d0: RunData) -> tuple[str, dict[str, float], bool]:
    """delta = 100: mean ``abs(com_x - zmp_x)`` in the steady window below that of delta = 0."""
    d, d_zero = com_zmp_distance(d100), com_zmp_distance(d0)
    return (
        f"mean |CoM x - ZMP x| = {d * 1000:.1f} mm (delta 0: {d_zero * 1000:.1f} mm)",
        {"distance": d, "distance_delta_0": d_zero},
        d < d_zero,
    )


def c4a(s2: RunData) -> tuple[str, dict[str, float], bool]:
    """At every sample, ``abs(rcof_x)`` and ``abs(rcof_y)`` <= that sample's mu_ap + 1e-6.

    ``mu_ap = mu_av * mu_ap_factor`` with ``mu_av`` the friction logged for the sample
    (the pyramid: factor sqrt(2)/2, 0.163 on the slippery part).
    """
    limit = s2["mu_av"] * s2.mu_ap_factor
    per_axis = np.maximum(np.abs(s2["rcof_x"]), np.abs(s2["rcof_y"]))
    excess = float((per_axis - limit).max())
    slippery = limit < limit.max()
    peak_slip = float(per_axis[slippery].max()) if slippery.any() else float("nan")
    limit_slip = float(limit[slippery].min()) if slippery.any() else float("nan")
    return (
        f"max per-axis RCoF on the slippery part {peak_slip:.4f} vs mu_ap {limit_slip:.4f}; "
        f"largest excess over mu_ap {excess:.1e}",
        {"max_excess": excess, "peak_slippery": peak_slip, "mu_ap_slippery": limit_slip},
        excess <= TOLERANCE,
    )


def c4b(s2: RunData) -> tuple[str, dict[str, float], bool]:
    """Mean ``com_vx`` after (6 <= t < 12) at most 0.85 x before (2.4 <= t < 4.2)."""
    before, after = mean_vx(s2, BEFORE), mean_vx(s2, AFTER)
    ratio = after / before
    return (
        f"mean vx {after:.3f} after vs {before:.3f} m/s before (ratio {ratio:.2f})",
        {"mean_vx_after": after, "mean_vx_before": before, "ratio": ratio},
        ratio <= 0.85,
    )


def c4c(s2: RunData) -> tuple[str, dict[str, float], bool]:
    """Mean length of the steps landing after shorter than of those landing before."""
    before, after = step_length(s2, BEFORE), step_length(s2, AFTER)
    return (
        f"mean step {after:.3f} m after vs {before:.3f} m before",
        {"step_after": after, "step_before": before},
        after < before,
    )


def c4d(s2: RunData) -> tuple[str, dict[str, float], bool]:
    """Mean ZMP x travel per foot ([`zmp_travel`][slipwalk.paper.claims.zmp_travel]): >= 0.05 m
    after and >= 3 x before.

    The double-support sample that ends a foot's stay counts (previous-foot mode assigns
    it to that foot); the ZMP still moves forward on it, so leaving it out roughly halves
    the travel after the drop and would put it below 0.05 m.
    """
    (before, n_b), (after, n_a) = zmp_travel(s2, BEFORE), zmp_travel(s2, AFTER)
    return (
        f"ZMP travel per foot {after * 1000:.1f} mm after ({n_a} feet) vs "
        f"{before * 1000:.1f} mm before ({n_b} feet)",
        {"travel_after": after, "travel_before": before, "feet_after": n_a, "feet_before": n_b},
        after >= 0.05 and after >= 3 * before,
    )


CLAIMS: tuple[Claim, ...] = (
    Claim(
        "C1a",
        "fig. 3 (a)",
        "speed tracked well",
        "As it can be observed in Fig. 3 (a), the walking velocity is tracked well.",
        "0.95 to 1.05 m/s",
        (BETA,),
        c1a,
    ),
    Claim(
        "C1b",
        "fig. 3 (b)",
        "max RCoF in steady walking about 0.2",
        "the maximum RCoF during steady walking with v=1m/s is increased from about 0.2 to 0.35.",
        "0.15 to 0.25",
        (BETA,),
        c1b,
    ),
    Claim(
        "C1c",
        "fig. 3 (c)",
        "ZMP on the boundaries of the support most of the time",
        "as it can be seen in Fig. 3 (c), the ZMP moves most of the time on the boundaries "
        "of the support polygon",
        "share over 0.5",
        (BETA,),
        c1c,
    ),
    Claim(
        "C2a",
        "fig. 4 (a)",
        "mean speed tracks, with more fluctuation than C1",
        "although the fluctuations on the actual velocity is increased compare to Fig. 3 (a), "
        "the mean walking velocity tracks the desired velocity well.",
        "0.93 to 1.05 m/s; spread above C1's",
        (GAMMA, BETA),
        c2a,
    ),
    Claim(
        "C2b",
        "fig. 4 (b)",
        "max RCoF in steady walking rises from about 0.2 to 0.35",
        "the maximum RCoF during steady walking with v=1m/s is increased from about 0.2 to 0.35.",
        "0.27 to 0.40, and above C1b",
        (GAMMA, BETA),
        c2b,
    ),
    Claim(
        "C2c",
        "fig. 4 (c)",
        "ZMP kept near the foot centre",
        "enforcing the ZMP trajectory to be close to the center of the support polygon "
        "during walking (Fig. 4 (c))",
        "below 0.03 m",
        (GAMMA,),
        c2c,
    ),
    Claim(
        "C3a",
        "fig. 5 (a)",
        "more delta, slower walking",
        "We can see in Fig. 5 (a) that by increasing the RCoF weight, the quality of walking "
        "velocity tracking is degraded considerably.",
        "strictly decreasing in delta",
        tuple(n for _, n in DELTAS),
        c3a,
    ),
    Claim(
        "C3b",
        "fig. 5 (b)",
        "RCoF from 0.35 to below 0.1 needs speed from 1 to about 0.4 m/s",
        "for decreasing the RCoF from 0.35 to less than 0.1, we need to decrease the walking "
        "velocity from 1 m/s to around 0.4 m/s.",
        "max RCoF below 0.1; mean vx 0.3 to 0.5 m/s",
        ("paper-s1-delta-200",),
        c3b,
    ),
    Claim(
        "C3c",
        "fig. 6",
        "the ZMP approaches the CoM",
        "not only the velocity tracking is degraded, but the ZMP needs also to approach the "
        "CoM to decrease the RCoF (see Fig. 6).",
        "smaller than at delta 0",
        ("paper-s1-delta-100", GAMMA),
        c3c,
    ),
    Claim(
        "C4a",
        "fig. 7 (b)",
        "the RCoF is brought below 0.16",
        "the actual walking velocity is reduced (Fig 7 (a)) to bring the RCoF below 0.16 "
        "(Fig 7 (b)).",
        "never above mu_ap (1e-6 tolerance)",
        (S2,),
        c4a,
    ),
    Claim(
        "C4b",
        "fig. 7 (a)",
        "walking speed is reduced",
        "once the robot enters the slippery terrain, the actual walking velocity is reduced "
        "(Fig 7 (a))",
        "after at most 0.85 x before",
        (S2,),
        c4b,
    ),
    Claim(
        "C4c",
        "fig. 7 (c)",
        "step length is reduced",
        "This is achieved by decreasing the step length and letting the ZMP move from heel "
        "to toe such that the distance between the ZMP and CoM is reduced (Fig 7 (c)).",
        "shorter after",
        (S2,),
        c4c,
    ),
    Claim(
        "C4d",
        "fig. 7 (c)",
        "the ZMP moves from heel to toe",
        "This is achieved by decreasing the step length and letting the ZMP move from heel "
        "to toe such that the distance between the ZMP and CoM is reduced (Fig 7 (c)).",
        "at least 0.05 m after, and at least 3 x before",
        (S2,),
        c4d,
    ),
)
BY_ID: dict[str, Claim] = {c.id: c for c in CLAIMS}


def evaluate(runs: Mapping[str, RunData | Run]) -> list[ClaimResult]:
    """Every claim, in table order, from runs keyed by scenario name."""
    data = {k: v if isinstance(v, RunData) else RunData.from_run(v) for k, v in runs.items()}
    return [c.evaluate(data) for c in CLAIMS]


def from_dir(path: str | Path, names: Sequence[str] = SCENARIOS) -> dict[str, RunData]:
    """The runs written by ``slipwalk reproduce`` into ``path/<scenario>/``."""
    return {n: RunData.from_dir(Path(path) / n) for n in names}


def failed(results: Sequence[ClaimResult]) -> list[str]:
    """The ids of the claims outside their bands."""
    return [r.id for r in results if not r.passed]
