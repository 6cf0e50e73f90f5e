"""One optuna study per friction bin: its trials, the best weights, the table and the
trials' Parquet file; resumable from the studies' SQLite files.

Every trial of bin ``b`` walks the bin's floors ([`tuning_floors`][slipwalk.tuning.trials.tuning_floors])
with every command. Its value is the mean tracked share; its constraints (optuna's
``constraints_func``, which the TPE sampler keeps apart from the value): no fall, every
walk's slip under ``slip_bound``, a humanoid's cone usage at most 1. A trial stops at its
first fall (infeasible whatever follows).

Determinism: trial ``n`` of a bin is asked with a TPE sampler seeded from ``(seed, b, n)``
over the bin's ``n`` finished trials, so the same seed gives the same trials, and a study
resumed after an interruption (its unfinished trial marked failed, which TPE ignores)
gives the same trials as one that ran through.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..errors import OutputError, ParameterError, SlipwalkError
from ..params import check_int
from ..scenario.weights import WeightBin, WeightTable
from .params import BUNDLED, PAPER, TuneParams
from .trials import Floor, tuning_floors, walk

STUDY = "slipwalk-tune-bin{b}"
DB = "study-bin{b}.db"


def _optuna() -> Any:
    try:
        import optuna
    except ImportError as exc:
        raise SlipwalkError("slipwalk tune needs optuna: pip install 'slipwalk[tune]'") from exc
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    return optuna


def bundled_weights(robot: str) -> tuple[float, float, float]:
    """(beta, gamma, delta) of the bundled scenario a robot's table is compared with."""
    from ..scenario import load

    w = load(BUNDLED[robot]).params.weights
    return (w.beta, w.gamma, w.delta)


def evaluate(
    p: TuneParams, floors: list[Floor], weights: tuple[float, float, float] | str,
    stop_at_fall: bool = True,
) -> tuple[float, list[float], list[dict[str, Any]]]:  # fmt: skip
    """Every floor walked with every command: (mean tracked share, constraints, walks)."""
    walks: list[dict[str, Any]] = []
    for i, floor in enumerate(floors):
        for command in p.commands:
            w = walk(p, floor, command, weights)
            w.update(floor=i, mu=floor.mu, misestimate=floor.misestimate,
                     push=math.hypot(*floor.push))  # fmt: skip
            walks.append(w)
            if w["fell"] and stop_at_fall:
                break
        if walks[-1]["fell"] and stop_at_fall:
            break
    value = float(np.mean([w["tracked"] for w in walks]))
    return value, constraints(p, walks), walks


def constraints(p: TuneParams, walks: list[dict[str, Any]]) -> list[float]:
    """optuna's constraints of a trial (feasible: all <= 0): falls, the worst slip over
    the bound [m], a humanoid's worst cone usage over 1."""
    falls = float(sum(w["fell"] for w in walks))
    slip = max(w["slip"] for w in walks) - p.slip_bound
    cone = max(w["max_cone_usage"] for w in walks) - 1.0 if p.humanoid else -1.0
    return [falls, slip, cone if math.isfinite(cone) else 0.0]


def _violation(c: list[float], p: TuneParams) -> float:
    return max(c[0], 0.0) + max(c[1], 0.0) / p.slip_bound + max(c[2], 0.0)


def _trial_seed(p: TuneParams, b: int, n: int) -> int:
    return int(np.random.SeedSequence([p.seed, b, n]).generate_state(1)[0])


def _storage(out: Path, b: int) -> str:
    return f"sqlite:///{out / DB.format(b=b)}"


def _space(trial: Any, p: TuneParams) -> tuple[float, float, float]:
    out = []
    for name in ("beta", "gamma", "delta"):
        lo, hi = getattr(p, name)
        out.append(lo if lo == hi else trial.suggest_float(name, lo, hi, log=True))
    return (out[0], out[1], out[2])


def _shown(options: dict, key: str) -> str:
    """A tune option as the resume message names it."""
    return repr(options[key]) if key in options else "the default"


def _study(p: TuneParams, out: Path, b: int, resume: bool) -> Any:
    optuna = _optuna()
    name, storage = STUDY.format(b=b), _storage(out, b)
    exists = (out / DB.format(b=b)).exists()
    if exists and not resume:
        raise OutputError(f"{out / DB.format(b=b)}: a study is there: pass --resume or --force")
    study = optuna.create_study(
        study_name=name, storage=storage, direction="maximize", load_if_exists=True
    )
    head = study.user_attrs.get("tune")
    if head is None:
        study.set_user_attr("tune", p.head())
        study.set_user_attr("bin", b)
    elif head != p.head():
        here = p.head()
        differ = ", ".join(
            f"{k} = {_shown(head, k)} there, {_shown(here, k)} here"
            for k in sorted(set(head) | set(here))
            if head.get(k) != here.get(k)
        )
        raise OutputError(
            f"{out / DB.format(b=b)}: holds another tune ({differ}): resume it with its own "
            "options, or pass --force to start again (its trials are removed)"
        )
    for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        study.tell(t.number, state=optuna.trial.TrialState.FAIL)  # an interrupted trial
    return study


def tune_bin(item: tuple[TuneParams, str, int, bool]) -> dict[str, Any]:
    """Run (or finish) the study of bin ``b`` (``item = (params, out dir, b, resume)``)
    and the reference weights on its floors; its summary (plain data)."""
    p, out_dir, b, resume = item
    optuna = _optuna()
    out = Path(out_dir)
    study = _study(p, out, b, resume)
    floors = tuning_floors(p, b)
    done = optuna.trial.TrialState.COMPLETE

    while True:
        n = len(study.get_trials(deepcopy=False, states=(done,)))
        if n >= p.trials:
            break
        study.sampler = optuna.samplers.TPESampler(
            seed=_trial_seed(p, b, n), n_startup_trials=min(10, max(1, p.trials // 4)),
        )  # fmt: skip
        trial = study.ask()
        weights = _space(trial, p)
        value, c, walks = evaluate(p, floors, weights)
        trial.set_user_attr("constraints", c)
        for key, v in zip(("falls", "slip", "cone"), c):
            trial.set_constraint(key, v)  # the TPE sampler keeps infeasible trials apart
        trial.set_user_attr("weights", list(weights))
        trial.set_user_attr("walks", walks)
        trial.set_user_attr("index", n)
        study.tell(trial, value)
    refs = study.user_attrs.get("references")
    if refs is None:
        refs = {}
        for kind, w in (("paper", PAPER), ("bundled", bundled_weights(p.robot))):
            value, c, walks = evaluate(p, floors, w, stop_at_fall=False)
            refs[kind] = {"weights": list(w), "value": value, "constraints": c, "walks": walks}
        study.set_user_attr("references", refs)
    return summarise(p, study, b)


def summarise(p: TuneParams, study: Any, b: int) -> dict[str, Any]:
    """A finished bin: its edges, best trial, references and every trial (plain data)."""
    optuna = _optuna()
    trials = sorted(
        study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,)),
        key=lambda t: t.user_attrs["index"],
    )[: p.trials]
    rows = [
        {"index": t.user_attrs["index"], "weights": t.user_attrs["weights"], "value": t.value,
         "constraints": t.user_attrs["constraints"], "walks": t.user_attrs["walks"]}
        for t in trials
    ]  # fmt: skip
    refs = study.user_attrs["references"]
    # the reference weights walked the same floors: the table is never worse than them
    named = [{"index": -1 - i, **refs[k]} for i, k in enumerate(("paper", "bundled"))]
    best = select(p, rows + named)
    e = p.edges()
    return {
        "bin": b, "lo": float(e[b]), "hi": float(e[b + 1]), "best": best,
        "references": refs, "trials": rows,
    }  # fmt: skip


def select(p: TuneParams, rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The best trial: the feasible one of the highest value (the first of equals); with
    none feasible, the least violating. A row of index < 0 is a reference's (paper -1,
    bundled -2)."""
    feasible = [r for r in rows if all(c <= 0 for c in r["constraints"])]
    if feasible:
        best = max(feasible, key=lambda r: (r["value"], -r["index"]))
    else:
        best = min(rows, key=lambda r: (_violation(r["constraints"], p), -r["value"], r["index"]))
    return {**best, "feasible": bool(feasible)}


def table(p: TuneParams, bins: list[dict[str, Any]]) -> WeightTable:
    """The weight table of a finished tune, with its provenance."""
    out = []
    for s in bins:
        best = s["best"]
        beta, gamma, delta = best["weights"]
        slip = max(w["slip"] for w in best["walks"])
        out.append(
            WeightBin(
                s["lo"],
                s["hi"],
                beta,
                gamma,
                delta,
                tracked=best["value"],
                slip=slip,
                feasible=best["feasible"],
            )  # fmt: skip
        )
    prov = (
        ("robot", p.robot), ("commands", p.commands), ("friction", p.friction),
        ("bins", p.bins), ("trials", p.trials), ("floors", p.floors), ("seed", p.seed),
        ("duration", p.duration), ("slip_bound", p.slip_bound),
        *((("velocity_tracking", p.velocity_tracking),) if p.velocity_tracking != "sample" else ()),
        ("slipwalk", __version__), ("command", p.command("--out DIR")),
    )  # fmt: skip
    return WeightTable(tuple(out), prov, "")


def rows(p: TuneParams, bins: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per walk of every trial and reference: the trials' Parquet table."""
    out = []
    for s in bins:
        entries = [("trial", r) for r in s["trials"]]
        entries += [(k, {"index": -1, **r}) for k, r in s["references"].items()]
        for kind, r in entries:
            feasible = all(c <= 0 for c in r["constraints"])
            for w in r["walks"]:
                out.append(
                    {
                        "robot": p.robot,
                        "bin": s["bin"],
                        "bin_lo": s["lo"],
                        "bin_hi": s["hi"],
                        "kind": kind,
                        "trial": r["index"],
                        "beta": r["weights"][0],
                        "gamma": r["weights"][1],
                        "delta": r["weights"][2],
                        "value": r["value"],
                        "feasible": feasible,
                        **w,
                    }  # fmt: skip
                )
    return out


def run(
    p: TuneParams, out: str | Path, *, workers: int | None = 1, scheduler: str | None = None,
    resume: bool = False,
) -> list[dict[str, Any]]:  # fmt: skip
    """Tune every bin (its study in ``out``, one SQLite file per bin), on local processes
    or a Dask cluster (``scheduler``; its workers must see ``out``); the bins' summaries.

    Raises:
        OutputError: a study is there without ``resume``, or is another tune's.
        ParameterError: a bad worker count.
    """
    from ..campaign.runner import ordered

    if not isinstance(p, TuneParams):
        raise ParameterError("params", p, "a tuning.TuneParams")
    if workers is not None:
        check_int("workers", workers, 1)
    _optuna()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    items = [(p, str(out), b, resume) for b in range(p.bins)]
    return [s for _, s in ordered(tune_bin, items, workers=workers, scheduler=scheduler)]


__all__ = [
    "bundled_weights",
    "constraints",
    "evaluate",
    "rows",
    "run",
    "select",
    "table",
    "tune_bin",
]
