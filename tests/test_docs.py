"""The documentation site builds without a warning (MkDocs strict mode), API pages
included (issue 9, item 6)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_docs_build_strict(tmp_path):
    pytest.importorskip("mkdocs")
    pytest.importorskip("mkdocstrings")
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-q", "-d", str(tmp_path / "site")],
        cwd=ROOT, capture_output=True, text=True, timeout=600, env=env,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr
    api = (tmp_path / "site" / "reference" / "mpc" / "index.html").read_text(encoding="utf-8")
    assert "WalkingMPC" in api and "plan" in api  # generated from the docstrings


SCENARIOS_GUIDE = ROOT / "docs" / "guide" / "scenarios.md"


def test_scenario_guide_documents_every_key():
    """Every key a scenario file accepts has its row (type, default, unit) in the guide."""
    import re

    from slipwalk.scenario.files import _SCHEMA

    lines = SCENARIOS_GUIDE.read_text(encoding="utf-8").splitlines()
    first_cells = [line.split("|")[1] for line in lines if line.startswith("| `")]
    documented = {k for cell in first_cells for k in re.findall(r"`([a-z_]+)`", cell)}
    keys = {k for table in _SCHEMA.values() for k in table}
    assert keys <= documented, sorted(keys - documented)


def test_toml_examples_in_the_docs_load():
    """A scenario shown in the docs is one slipwalk reads."""
    import re
    import tomllib

    from slipwalk.scenario import parse

    blocks = re.findall(r"```toml\n(.*?)```", SCENARIOS_GUIDE.read_text(encoding="utf-8"), re.S)
    assert blocks
    for block in blocks:
        parse(tomllib.loads(block))
