"""The package's layers import only downward (issue 9, item 10).

Every import inside ``src/slipwalk`` (at module level or deferred inside a function) is
resolved to its slipwalk module and checked against the layer table below: a module may
import its own subpackage and any lower layer, never a higher one or a sibling of the
same layer. ``slipwalk/__init__.py`` (the public API) is the one exception.
"""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "slipwalk"

# top-level module or subpackage -> layer (lower imports nothing higher)
LAYERS = {
    "_version": 0, "errors": 0, "params": 1, "output": 1, "progress": 1,
    "solvers": 2, "estimation": 2,
    "mpc": 3,
    "scenario": 4,
    "physics": 5, "export": 5,
    "plotting": 6,
    "paper": 7,
    "sweep": 8,
    "campaign": 9,
    "tools": 10, "tuning": 10,
    "cli": 11,
    "__main__": 12,
}  # fmt: skip


def _unit(module: str) -> str:
    """The top-level unit of ``slipwalk.a.b``: ``a``."""
    return module.split(".")[1] if module.count(".") else ""


def _imports(path: Path) -> list[tuple[str, int]]:
    """Every slipwalk module ``path`` imports, with the line."""
    rel = path.relative_to(SRC.parent).with_suffix("")
    package = list(rel.parts[:-1]) if rel.name != "__init__" else list(rel.parts[:-1])
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if not mod.startswith("slipwalk"):
                continue
            if mod.count(".") == 0:  # from slipwalk import x / from .. import x
                out += [(f"slipwalk.{a.name}", node.lineno) for a in node.names]
            else:
                out.append((mod, node.lineno))
        elif isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names if a.name.startswith("slipwalk.")]
    return out


MODULES = sorted(p for p in SRC.rglob("*.py") if p != SRC / "__init__.py")


def test_every_unit_has_a_layer():
    units = {p.relative_to(SRC).parts[0].removesuffix(".py") for p in MODULES}
    assert units <= set(LAYERS), units - set(LAYERS)


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(SRC)))
def test_imports_go_downward(path):
    own = path.relative_to(SRC).parts[0].removesuffix(".py")
    for module, line in _imports(path):
        unit = _unit(module)
        if unit == own or unit == "_version":
            continue
        assert unit in LAYERS, f"{path.name}:{line} imports unknown {module}"
        assert LAYERS[unit] < LAYERS[own], (
            f"{path.relative_to(SRC)}:{line} imports {module}: layer {unit} "
            f"({LAYERS[unit]}) is not below {own} ({LAYERS[own]})"
        )


def test_only_plotting_imports_matplotlib():
    for path in MODULES:
        if path.name == "plotting.py" or path.parent.name == "plotting":
            continue
        text = path.read_text(encoding="utf-8")
        assert "import matplotlib" not in text and "from matplotlib" not in text, path
