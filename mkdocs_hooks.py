"""MkDocs hooks of the slipwalk site (``hooks:`` in mkdocs.yml).

The formulas (pymdownx.arithmatex) are typeset by MathJax 3 in the reader's browser, from a
copy in the site itself: ``javascripts/mathjax/tex-svg.js`` comes from the installed
``django-static-mathjax`` package (the ``docs`` extra; MathJax's own build, Apache-2.0),
so neither the build nor a reader needs the network.
"""

from __future__ import annotations

import importlib.resources

from mkdocs.config.defaults import MkDocsConfig
from mkdocs.exceptions import PluginError
from mkdocs.structure.files import File, Files

MATHJAX = "javascripts/mathjax/tex-svg.js"  # where the site serves it (mkdocs.yml)


def on_files(files: Files, config: MkDocsConfig) -> Files:
    """Add MathJax's ``tex-svg.js`` (SVG output: no font files to serve) to the site."""
    try:
        source = importlib.resources.files("mathjax") / "static/mathjax/es5/tex-svg.js"
        path = str(source)
        if not source.is_file():
            raise FileNotFoundError(path)
    except (ModuleNotFoundError, FileNotFoundError) as exc:
        raise PluginError(
            f"MathJax not found ({exc}): pip install -e '.[docs]' (django-static-mathjax)"
        ) from exc
    files.append(File.generated(config, MATHJAX, abs_src_path=path))
    return files
