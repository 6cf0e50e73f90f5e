"""The documentation site builds without a warning (MkDocs strict mode), API pages
included (issue 9, item 6)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The documentation site, built once in MkDocs strict mode."""
    pytest.importorskip("mkdocs")
    pytest.importorskip("mkdocstrings")
    out = tmp_path_factory.mktemp("docs") / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=600, env=env,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr
    return out


def test_docs_build_strict(site):
    api = (site / "reference" / "mpc" / "index.html").read_text(encoding="utf-8")
    assert "WalkingMPC" in api and "plan" in api  # generated from the docstrings


def test_cross_references_are_links(site):
    """No docstring's cross-reference reaches the site as literal text (issue 19, item 3):
    no Sphinx role (``:class:`` ...) and no unresolved ``[`Name`][path]``; they are links."""
    import re

    role = re.compile(r":(?:py:)?(?:class|func|meth|mod|attr|data|exc|obj|const):(?:`|<code>)")
    unresolved = re.compile(r"\[<code>[^<]*</code>\]\[[\w.]*\]|\]\[slipwalk\.")
    found, links = [], 0
    for page in sorted(site.rglob("*.html")):
        text = page.read_text(encoding="utf-8")
        found += [f"{page.relative_to(site)}: {m.group(0)}" for m in role.finditer(text)]
        if page.is_relative_to(site / "reference"):  # the guides may show the syntax
            found += [f"{page.relative_to(site)}: {m.group(0)}" for m in unresolved.finditer(text)]
        links += text.count('class="autorefs autorefs-internal"')
    assert not found, found[:20]
    api = (site / "reference" / "mpc" / "index.html").read_text(encoding="utf-8")
    assert 'href="#slipwalk.mpc.fallback.stop_in_place"><code>' in api  # a docstring's link
    assert links > 100


def test_multi_line_returns_is_one_row(site):
    """A ``Returns:`` over several lines is one value, not a row per line (issue 19, item 3)."""
    api = (site / "reference" / "mpc" / "index.html").read_text(encoding="utf-8")
    plan = api[api.index('id="slipwalk.mpc.controller.WalkingMPC.plan"') :]
    returns = plan[plan.index(">Returns:<") : plan.index(">Raises:<")]
    assert returns.count('class="doc-section-item"') == 1
    assert "returned for any finite input" in returns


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


def test_scenario_guide_gives_every_range():
    """The guide's range table is `slipwalk.params.RANGES`, key for key (issue 19, item 10)."""
    from slipwalk.params import RANGES

    text = SCENARIOS_GUIDE.read_text(encoding="utf-8")
    for key, r in RANGES.items():
        assert f"| `{key}` | {r.text()} |" in text, key


def test_toml_examples_in_the_docs_load():
    """A scenario shown in the docs is one slipwalk reads."""
    import re
    import tomllib

    from slipwalk.scenario import parse

    blocks = re.findall(r"```toml\n(.*?)```", SCENARIOS_GUIDE.read_text(encoding="utf-8"), re.S)
    assert blocks
    for block in blocks:
        parse(tomllib.loads(block))
