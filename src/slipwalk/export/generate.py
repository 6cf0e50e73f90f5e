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
from ..output import staged_dir, write_text
from ..params import MPCParams
from .tables import Sparse, Tables

TEMPLATES = ("slipwalk_mpc.h", "sw_data.h", "slipwalk_mpc.c", "Makefile", "README.md")
CFLAGS = ("-std=c99", "-Wall", "-Werror", "-O2")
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


def data_source(tables: Tables, header: str) -> str:
    """sw_data.c: every (phase, side)'s tables and the model constants."""
    arrays = _Arrays()
    phases = []
    for pair in tables.keys:
        sides = []
        for kt in pair:
            q, s = kt.qp, kt.soft
            fields = [
                arrays.csr(Sparse.of(q.H)), arrays.csr(Sparse.of(q.A)), arrays.csr(Sparse.of(q.S)),
                arrays.add(q.s0, "double"), arrays.csr(Sparse.of(s.H)), arrays.csr(Sparse.of(s.A)),
                arrays.add(s.source, "int"),
                "{" + ", ".join(arrays.add(v, "double") for v in s.value) + "}",
                arrays.csr(Sparse.of(kt.F)), arrays.add(kt.f0, "double"),
            ]  # fmt: skip
            label = f"phase {kt.phase}, {kt.side.label}"
            sides.append(f"    {{ /* {label} */\n        " + ",\n        ".join(fields) + "}")
        phases.append("  {\n" + ",\n".join(sides) + "}")
    A, B = tables.lipm
    rows = ", ".join("{" + ", ".join(c_double(v) for v in row) + "}" for row in A)
    feet = ", ".join("{" + ", ".join(str(int(v)) for v in row) + "}" for row in tables.foot_index)
    return "\n".join(
        [
            header,
            "#include <math.h>\n",
            '#include "sw_data.h"\n',
            *arrays.lines,
            "",
            "const sw_key sw_keys[SW_STEP_SAMPLES][2] = {\n" + ",\n".join(phases) + "};",
            f"const double sw_lipm_A[3][3] = {{{rows}}};",
            f"const double sw_lipm_B[3] = {{{', '.join(c_double(v) for v in B)}}};",
            f"const int sw_jerk_index[2] = {{{', '.join(str(int(v)) for v in tables.jerk_index)}}};",
            f"const int sw_foot_index[SW_M][2] = {{{feet}}};",
            "",
        ]
    )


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
        f"constraint {'on' if params.terminal_constraint else 'off'}; fixed step timing; "
        "solver DAQP"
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


def write(params: MPCParams, out: str | Path, force: bool = False, source: str = "") -> CExport:
    """Generate the library of ``params`` into ``out`` (created, or empty unless ``force``;
    written atomically: nothing is left half-written)."""
    tables = Tables.of(params)
    g = params.gait
    ns, ks = tables.soft_size
    source = source or "MPCParams"
    fields = {
        "VERSION": __version__, "SOURCE": source, "SETTINGS": settings_summary(params),
        "N": str(g.horizon), "M": str(g.footsteps), "STEP_SAMPLES": str(g.step_samples),
        "DS_SAMPLES": str(g.ds_samples), "SAMPLE_TIME": c_double(g.sample_time),
        "NV": str(tables.n), "NC": str(tables.k), "NP": str(12 + g.horizon),
        "NSV": str(ns), "NSC": str(ks), "VERIFY_TOL": c_double(tables.verify_tol),
        "PRIMAL_TOL": c_double(tables.primal_tol), "HALF_WIDTH": c_double(g.min_step_width / 2),
        "CFLAGS": " ".join(CFLAGS), "DAQP_CFLAGS": " ".join(DAQP_CFLAGS),
        "DAQP_SOURCES": " ".join(daqp_sources()), "DAQP_VERSION": DAQP_VERSION,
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
    return CExport(target, tuple(sorted(texts)), params, source)
