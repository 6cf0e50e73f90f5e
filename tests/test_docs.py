"""The documentation site builds without a warning (MkDocs strict mode), API pages
included (issue 9, item 6)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """The documentation site, built once in MkDocs strict mode, and its build's log."""
    pytest.importorskip("mkdocs")
    pytest.importorskip("mkdocstrings")
    out = tmp_path_factory.mktemp("docs") / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=600, env=env,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr
    return out, done.stdout + done.stderr


@pytest.fixture(scope="module")
def site(built):
    return built[0]


@pytest.fixture(scope="module")
def site_log(built):
    return built[1]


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


class _Visible:
    """The text of an HTML page a reader sees before any script runs (outside ``script``,
    ``style``, ``code`` and ``pre``), the formulas (``arithmatex`` elements) apart, and the
    scripts the page loads."""

    SKIP = {"script", "style", "code", "pre", "textarea"}
    VOID = {"br", "img", "hr", "meta", "link", "input", "source", "wbr", "col", "area"}

    def __init__(self, html: str) -> None:
        from html.parser import HTMLParser

        self.text, self.math, self.scripts = [], [], []
        stack: list[tuple[str, bool, bool]] = []  # tag, skipped, inside a formula

        outer = self

        class Parser(HTMLParser):
            def handle_starttag(self, tag, attrs):
                a = dict(attrs)
                if tag == "script" and a.get("src"):
                    outer.scripts.append(a["src"])
                if tag in _Visible.VOID:
                    return
                skip = (stack[-1][1] if stack else False) or tag in _Visible.SKIP
                math = (stack[-1][2] if stack else False) or "arithmatex" in (
                    a.get("class") or ""
                ).split()
                stack.append((tag, skip, math))

            def handle_endtag(self, tag):
                while stack:
                    if stack.pop()[0] == tag:
                        break

            def handle_data(self, data):
                if stack and stack[-1][1]:
                    return
                (outer.math if stack and stack[-1][2] else outer.text).append(data)

        Parser(convert_charrefs=True).feed(html)


def test_every_formula_is_typeset_by_a_local_mathjax(site):
    """Issue 27, item 2: no page shows raw LaTeX (``\\[`` or ``\\(``) in its text: every
    formula is an arithmatex element, and every page with one loads MathJax's configuration
    and MathJax itself from a file of the site (no network when the page is read)."""
    from urllib.parse import urljoin

    raw, pages_with_math = [], 0
    for page in sorted(site.rglob("*.html")):
        seen = _Visible(page.read_text(encoding="utf-8"))
        text = "".join(seen.text)
        for mark in ("\\[", "\\("):
            if mark in text:
                i = text.index(mark)
                raw.append(f"{page.relative_to(site)}: ...{text[max(0, i - 40) : i + 40]}...")
        if not seen.math:
            continue
        pages_with_math += 1
        rel = page.relative_to(site).as_posix()
        local = {urljoin(rel, s) for s in seen.scripts if "://" not in s}
        assert "javascripts/mathjax.js" in local, rel
        assert "javascripts/mathjax/tex-svg.js" in local, rel
        assert all("://" not in s for s in seen.scripts), (rel, seen.scripts)
        formulas = "".join(seen.math)
        assert formulas.count("\\[") == formulas.count("\\]"), rel
    assert not raw, raw[:10]
    assert pages_with_math >= 1  # the humanoid guide's DCM law and IK problem
    mathjax = (site / "javascripts" / "mathjax" / "tex-svg.js").read_text(encoding="utf-8")
    assert "MathJax" in mathjax and len(mathjax) > 1_000_000  # MathJax 3's own build
    config = (site / "javascripts" / "mathjax.js").read_text(encoding="utf-8")
    assert 'processHtmlClass: "arithmatex"' in config and '["\\\\(", "\\\\)"]' in config


def test_raw_latex_in_a_page_is_caught():
    """The check above fails where a formula is not typeset: outside an arithmatex span."""
    page = '<p>the law \\[\\xi = c\\] here</p><div class="arithmatex">\\[x\\]</div>'
    seen = _Visible(page)
    assert "\\[" in "".join(seen.text) and "".join(seen.math) == "\\[x\\]"
    assert "\\[" not in "".join(_Visible("<pre><code>\\[x\\]</code></pre>").text)


def test_the_docs_extra_formats_signatures():
    """The docs extra brings what mkdocstrings formats signatures with (ruff or black);
    without it the build logs 'Formatting signatures requires either Black or Ruff'."""
    import tomllib

    extra = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    docs = " ".join(extra["optional-dependencies"]["docs"])
    assert "ruff" in docs or "black" in docs
    assert "django-static-mathjax" in docs  # the site's MathJax (mkdocs_hooks.py)


def test_the_build_says_nothing_of_black_or_ruff(site_log):
    assert "Formatting signatures requires" not in site_log


def _documented(site) -> dict[int, list[str]]:
    """Every class and function of the API reference: id(object) -> the anchors that
    document it."""
    import importlib
    import inspect
    import re

    out: dict[int, list[str]] = {}
    for page in sorted((site / "reference").rglob("*.html")):
        text = page.read_text(encoding="utf-8")
        for anchor in re.findall(r'<h[2-6] id="(slipwalk(?:\.\w+)+)"', text):
            parts = anchor.split(".")
            obj = None
            for i in range(len(parts), 0, -1):  # the longest importable module
                try:
                    obj = importlib.import_module(".".join(parts[:i]))
                except ImportError:
                    continue
                for name in parts[i:]:
                    obj = getattr(obj, name, None)
                break
            if inspect.isclass(obj) or inspect.isfunction(obj):
                out.setdefault(id(obj), []).append(anchor)
    return out


def test_each_object_is_documented_once(site):
    """Issue 27, item 5: a class the package re-exports is documented where it is defined,
    not again under the package (`slipwalk.mpc.WalkingMPC` and
    `slipwalk.mpc.controller.WalkingMPC`)."""
    seen = _documented(site)
    twice = [anchors for anchors in seen.values() if len(anchors) > 1]
    assert not twice, twice[:10]
    assert len(seen) > 200


def test_the_api_reference_lists_every_module():
    """Each reference page lists its package's modules and own members (the packages'
    re-exports are left out, so nothing is documented twice): a new module is added here."""
    import ast
    import re

    src = ROOT / "src" / "slipwalk"
    listed: dict[str, set[str]] = {}
    for page in (ROOT / "docs" / "reference").glob("*.md"):
        text = page.read_text(encoding="utf-8")
        for name, options in re.findall(r"^::: (\S+)\n((?:    .*\n)*)", text, re.M):
            m = re.search(r"members: \[(.*)\]", options)
            listed[name] = set(m.group(1).split(", ")) if m else set()
    for init in sorted(src.rglob("__init__.py")):
        package = ".".join(init.parent.relative_to(src.parent).parts)
        if package == "slipwalk":
            continue
        tree = ast.parse(init.read_text(encoding="utf-8"))
        own = {
            getattr(t, "id", "")
            for node in tree.body
            if isinstance(node, (ast.Assign, ast.AnnAssign))
            for t in (node.targets if isinstance(node, ast.Assign) else [node.target])
        } | {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
        subs = {
            p.stem
            for p in init.parent.iterdir()
            if p.suffix == ".py" and not p.name.startswith("_")
        }
        expected = {n for n in own | subs if n and not n.startswith("_")}
        assert package in listed, f"{package}: no '::: {package}' in docs/reference"
        assert listed[package] == expected, (package, sorted(expected ^ listed[package]))
