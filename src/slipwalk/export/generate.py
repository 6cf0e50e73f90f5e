"""Write the C library of one controller: the templates filled in, the tables as C data.

The C sources are data files of this package: slipwalk's own in ``templates/``, the
third-party solver as shipped in ``vendor/daqp/`` (with its licence and ``VERSION``); this
module only fills the templates' ``@NAME@`` fields, writes
[`Tables`][slipwalk.export.tables.Tables] as constant arrays (``sw_data.c``) and copies the
vendored sources unchanged.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from .._version import __version__
from ..errors import ExportError
from ..mpc.orientation import EXTRA_YAWS, YawWeights
from ..output import staged_dir, write_text
from ..params import MPCParams
from .tables import Key, Sparse, Tables

TEMPLATES = ("slipwalk_mpc.h", "sw_data.h", "slipwalk_mpc.c", "Makefile", "README.md")
CFLAGS = ("-std=c99", "-Wall", "-Werror", "-O3")
DAQP_CFLAGS = ("-O3", "-fassociative-math", "-fno-signed-zeros", "-fno-trapping-math")
DAQP = ("vendor", "daqp")  # the vendored DAQP, relative to this package
_FIELD = re.compile(r"@([A-Z_]+)@")


def package_file(*parts: str) -> resources.abc.Traversable:
    """A data file of this package (``templates/...``, ``vendor/daqp/...``)."""
    return resources.files(__package__).joinpath(*parts)


def daqp_file(*parts: str) -> resources.abc.Traversable:
    """A file of the vendored DAQP (``src/daqp.c``, ``LICENSE``, ``VERSION``, ...)."""
    return package_file(*DAQP, *parts)


DAQP_VERSION = daqp_file("VERSION").read_text(encoding="ascii").strip()  # the vendored release


def daqp_sources() -> list[str]:
    """Names of DAQP's C files (``api``, ``auxiliary``, ...), sorted."""
    src = daqp_file("src")
    return sorted(p.name.removesuffix(".c") for p in src.iterdir() if p.name.endswith(".c"))


def render(template: str, fields: dict[str, str]) -> str:
    """``template`` (a file of ``templates/``) with every ``@NAME@`` replaced."""
    text = package_file("templates", template).read_text(encoding="utf-8")
    missing = sorted(set(_FIELD.findall(text)) - set(fields))
    if missing:
        raise ExportError(f"template {template}: no value for {', '.join(missing)}")
    return _FIELD.sub(lambda m: fields[m.group(1)], text)


def c_double(x: float) -> str:
    """``x`` as a C literal that reads back to the same double (repr is round-trip)."""
    if math.isinf(x):
        return "INFINITY" if x > 0 else "-INFINITY"
    if math.isnan(x):
        raise ExportError("a NaN in the prepared QP data")
    return repr(float(x))


class _Arrays:
    """The ``static const`` arrays of sw_data.c, each distinct content written once."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self._names: dict[bytes, str] = {}

    def add(self, values: np.ndarray, kind: str) -> str:
        ints = kind == "int"
        a = np.ascontiguousarray(values, dtype=np.int64 if ints else float).ravel()
        key = kind.encode() + a.tobytes()
        name = self._names.get(key)
        if name is None:
            name = self._names[key] = f"sw_{kind[0]}{len(self._names)}"
            items = [str(int(v)) for v in a] if ints else [c_double(v) for v in a]
            body = ",\n    ".join(", ".join(items[i : i + 6]) for i in range(0, len(items), 6))
            ctype = "int" if ints else "double"
            self.lines.append(
                f"static const {ctype} {name}[{max(1, len(a))}] = {{\n    {body or '0'}}};"
            )
        return name

    def csr(self, s: Sparse) -> str:
        ptr, col, val = self.add(s.ptr, "int"), self.add(s.col, "int"), self.add(s.val, "double")
        return f"{{{s.shape[0]}, {s.shape[1]}, {ptr}, {col}, {val}}}"


def _ints(values) -> str:
    return ", ".join(str(int(v)) for v in np.ravel(values))


def _yaws(arrays: _Arrays, yaw: YawWeights | None, cache: dict) -> str:
    """A key's yaw weights as a ``static const sw_yaws`` (written once per content); its
    address, or NULL (zero yaws)."""
    if yaw is None:
        return "NULL"
    fields = [
        arrays.add(yaw.a0, "double"), arrays.add(yaw.a1, "double"), arrays.add(yaw.h0, "double"),
        arrays.add(yaw.h1, "double"), arrays.csr(Sparse.of(yaw.angles)),
        arrays.csr(Sparse.of(yaw.spread)), str(int(yaw.two_feet)),
    ]  # fmt: skip
    body = "{" + ", ".join(fields) + "}"
    if body not in cache:
        cache[body] = f"sw_yaws{len(cache)}"
        arrays.lines.append(f"static const sw_yaws {cache[body]} = {body};")
    return "&" + cache[body]


def _s_parts(k: Key) -> tuple[np.ndarray, np.ndarray]:
    """A key's S split into its rows other than e_Q's and e_Q's (the others zero in each),
    for the C core's S theta by columns (written transposed): one pass over the
    parameters, the same sums in the same order as by rows; e_Q's only when some row
    turns. A fixed plan's footsteps are theta's plan part (S's columns there are zero):
    their columns Hf, Pf and Qf join those of g, e_P and e_Q (lb = sc lo - (c (e_P + Pf f) +
    s (e_Q + Qf f)), ub alike)."""
    S = np.array(k.S, dtype=float)
    if k.fixed:
        assert k.Hf is not None and k.Pf is not None and k.Qf is not None
        at = S.shape[1] - k.Hf.shape[1]
        if np.any(S[:, at:]):
            raise ExportError(f"{k.label}: S has footstep columns beside Hf, Pf and Qf")
        S[: k.n, at:] = k.Hf
        S[k.n : k.n + k.k, at:] = k.Pf
        S[k.n + k.k : k.n + 2 * k.k, at:] = k.Qf
    q = np.zeros(S.shape[0], dtype=bool)
    q[k.n + k.k : k.n + 2 * k.k] = True
    return np.where(q[:, None], 0.0, S), np.where(q[:, None], S, 0.0)


def soft_shapes(tables: Tables) -> list[tuple[int, int, int]]:
    """The distinct (n, k, softened rows) of the keys: one softened workspace each."""
    return sorted({(k.n, k.k, int(k.soft.sum())) for k in tables.keys})


def data_source(tables: Tables, header: str) -> str:
    """sw_data.c: every key's tables, the key maps and the model constants."""
    arrays = _Arrays()
    yaws: dict[str, str] = {}
    shapes = soft_shapes(tables)
    keys = []
    none = "{0, 0, NULL, NULL, NULL}"
    for k in tables.keys:
        csr = lambda a: none if a is None else arrays.csr(Sparse.of(a))  # noqa: E731
        c = k.constant
        fields = [
            str(k.n), str(k.k), str(k.remaining), str(shapes.index((k.n, k.k, int(k.soft.sum())))),
            csr(k.H), csr(k.P), csr(k.Q), *(csr(part.T) for part in _s_parts(k)),
            arrays.add(k.s0, "double"),
            arrays.add(k.angle, "int"), arrays.add(k.soft, "int"), _yaws(arrays, k.yaw, yaws),
            arrays.add(k.Hinv, "double"), str(int(k.fixed)),
            "NULL" if k.jerks is None else arrays.add(k.jerks, "int"), str(int(k.F is not None)),
            csr(k.F), "NULL" if k.f0 is None else arrays.add(k.f0, "double"),
            str(int(c is not None)), "NULL" if c is None else arrays.add(c.Q, "double"),
            "NULL" if c is None else arrays.add(c.q, "double"), c_double(0.0 if c is None else c.c),
        ]  # fmt: skip
        keys.append(f"    {{ /* {k.label} */\n        " + ",\n        ".join(fields) + "}")
    A, B = tables.lipm
    rows = ", ".join("{" + ", ".join(c_double(v) for v in row) + "}" for row in A)
    feet = ", ".join("{" + _ints(row) + "}" for row in tables.foot_index)
    out = [
        header, "#include <math.h>\n", "#include <stddef.h>\n", '#include "sw_data.h"\n',
        *arrays.lines, "",
        "const sw_key sw_keys[SW_KEYS] = {\n" + ",\n".join(keys) + "};",
        "const int sw_command_key[SW_STEP_SAMPLES][2] = {"
        + ", ".join("{" + _ints(r) + "}" for r in tables.command) + "};",
        "const int sw_soft_shape[SW_SOFT_SHAPES][3] = {"
        + ", ".join("{" + _ints(s) + "}" for s in shapes) + "};",
        f"const double sw_lipm_A[3][3] = {{{rows}}};",
        f"const double sw_lipm_B[3] = {{{', '.join(c_double(v) for v in B)}}};",
        f"const int sw_jerk_index[2] = {{{_ints(tables.jerk_index)}}};",
        f"const int sw_foot_index[SW_M][2] = {{{feet}}};",
    ]  # fmt: skip
    if tables.plan is not None:
        out.append(
            "const int sw_plan_key[SW_STEP_SAMPLES][2][SW_M + 3] = {"
            + ", ".join(
                "{" + ", ".join("{" + _ints(r) + "}" for r in ph) + "}" for ph in tables.plan
            )
            + "};"
        )
    if tables.clock is not None:
        clk = tables.clock
        timings = ", ".join("{" + _ints(t) + "}" for t in clk.timings)
        assert tables.timed is not None
        out += [
            f"const int sw_timing[SW_TIMINGS][4] = {{{timings}}};",
            "const int sw_timed_key[SW_TIMINGS][2] = {"
            + ", ".join("{" + _ints(r) + "}" for r in tables.timed)
            + "};",
            f"const int sw_clock_start[SW_STEP_SAMPLES] = {{{_ints(clk.start)}}};",
            f"const int sw_clock_first[SW_STATES + 1] = {{{_ints(clk.first)}}};",
            f"const int sw_clock_candidate[SW_CANDIDATES] = {{{_ints(clk.candidate)}}};",
            f"const int sw_clock_next[SW_CANDIDATES] = {{{_ints(clk.next)}}};",
            f"const int sw_clock_lands[SW_CANDIDATES] = {{{_ints(clk.lands)}}};",
        ]
    return "\n".join([*out, ""])


def settings_summary(params: MPCParams) -> str:
    """The baked-in settings on one line (header comment and README)."""
    r, g, w, c = params.robot, params.gait, params.weights, params.cone
    return (
        f"com_height {r.com_height:g} m, foot {r.foot_length:g} x {r.foot_width:g} m; "
        f"T {g.sample_time:g} s, single support {g.single_support:g} s, double support "
        f"{g.double_support:g} s ({g.double_support_zmp}), N {g.horizon}, m {g.footsteps}, "
        f"step length <= {g.max_step_length:g} m, width {g.min_step_width:g} to "
        f"{g.max_step_width:g} m; beta {w.beta:g}, gamma {w.gamma:g}, delta {w.delta:g}, "
        f"alpha {w.alpha:g}, footstep {w.footstep:g}; cone {c.kind} ({c.facets} facets); "
        f"friction constraints {'on' if params.friction_constraints else 'off'}, terminal "
        f"constraint {'on' if params.terminal_constraint else 'off'}; velocity tracking "
        f"{params.velocity_tracking}, {params.step_timing} step timing, friction polygons in "
        f"the {c.orientation} frame, footstep plans {params.footstep_plan.mode}; solver DAQP"
    )


@dataclass(frozen=True)
class CExport:
    """A written export.

    Attributes:
        directory: where it is.
        files: every file written, relative to ``directory``.
        params: what it was generated from.
        source: the scenario name (or ``"MPCParams"``) it names in its files.
    """

    directory: Path
    files: tuple[str, ...]
    params: MPCParams
    source: str
    plans: bool = False  # with the keys of footstep plans (sw_mpc_follow)
    notes: tuple[str, ...] = ()  # what the C leaves to its caller, one line each

    @property
    def horizon(self) -> int:
        """``SW_N``: the horizon [samples]."""
        return self.params.gait.horizon

    @property
    def footsteps(self) -> int:
        """``SW_M``: the footsteps planned."""
        return self.params.gait.footsteps

    @property
    def step_samples(self) -> int:
        """The phases of a step [samples]: the prepared QPs per side."""
        return self.params.gait.step_samples


def write(
    params: MPCParams,
    out: str | Path,
    force: bool = False,
    source: str = "",
    plans: bool = False,
    notes: tuple[str, ...] = (),
) -> CExport:
    """Generate the library of ``params`` into ``out`` (created, or empty unless ``force``;
    written atomically: nothing is left half-written); ``plans``: with the keys of footstep
    plans (``sw_mpc_follow``); ``notes``: what the C leaves to its caller (README)."""
    tables = Tables.of(params, plans)
    g = params.gait
    shapes = soft_shapes(tables)
    source = source or "MPCParams"
    clock = tables.clock
    flag = lambda b: "1" if b else "0"  # noqa: E731
    constants = {f"C_{k}": c_double(v) for k, v in tables.constants().items()}
    fields = {
        "VERSION": __version__, "SOURCE": source, "SETTINGS": settings_summary(params),
        "N": str(g.horizon), "M": str(g.footsteps), "STEP_SAMPLES": str(g.step_samples),
        "DS_SAMPLES": str(g.ds_samples), "SAMPLE_TIME": c_double(g.sample_time),
        "NV": str(tables.n), "NP": str(tables.theta_size), "K": str(tables.angles),
        "W": str(g.footsteps + 2 + EXTRA_YAWS), "KEYS": str(len(tables.keys)),
        "NMAX": str(max(k.n for k in tables.keys)), "KMAX": str(max(k.k for k in tables.keys)),
        "NSV": str(max(n + s for n, _, s in shapes)), "NSC": str(max(k + 2 * s for _, k, s in shapes)),
        "SOFT_SHAPES": str(len(shapes)), "PLANS": flag(tables.plan is not None),
        "PLAN_FIXED": flag(params.footstep_plan.mode == "fixed"),
        "ADAPTIVE": flag(clock is not None), "STRIDE": flag(params.velocity_tracking == "stride"),
        "WORLD": flag(params.cone.orientation == "world"),
        "STOP": flag(params.velocity_tracking == "sample" and params.step_timing == "fixed"),
        "TIMINGS": str(len(clock.timings) if clock else 0),
        "STATES": str(len(clock.first) - 1 if clock else 0),
        "CANDIDATES": str(len(clock.candidate) if clock else 0),
        "PENALTY": c_double(tables.penalties[0]), "PENALTY_TENTH": c_double(tables.penalties[1]),
        "VERIFY_TOL": c_double(tables.verify_tol),
        "PRIMAL_TOL": c_double(tables.primal_tol), "HALF_WIDTH": c_double(g.min_step_width / 2),
        "CFLAGS": " ".join(CFLAGS), "DAQP_CFLAGS": " ".join(DAQP_CFLAGS),
        "DAQP_SOURCES": " ".join(daqp_sources()), "DAQP_VERSION": DAQP_VERSION, **constants,
        "NOTES": "".join(f"\n\nLeft to the caller: {n}." for n in notes),
    }  # fmt: skip
    texts = {name: render(name, fields) for name in TEMPLATES}
    header = f"/* sw_data.c: generated by slipwalk {__version__} from {source}; do not edit. */"
    texts["sw_data.c"] = data_source(tables, header)
    daqp = daqp_file()
    for name in ("LICENSE", "VERSION"):
        texts[f"daqp/{name}"] = daqp.joinpath(name).read_text(encoding="utf-8")
    for folder, suffix in (("src", ".c"), ("include", ".h")):
        for f in sorted(daqp.joinpath(folder).iterdir(), key=lambda p: p.name):
            if f.name.endswith(suffix):
                texts[f"daqp/{folder}/{f.name}"] = f.read_text(encoding="utf-8")
    target = Path(out)
    with staged_dir(target, force) as work:
        for name, text in texts.items():
            (work / name).parent.mkdir(parents=True, exist_ok=True)
            write_text(work / name, text)
    return CExport(target, tuple(sorted(texts)), params, source, plans, notes)
