// MathJax 3 for pymdownx.arithmatex (generic): typeset only its \( \) and \[ \] spans.
// The MathJax component itself (tex-svg.js) is copied into the site from the
// django-static-mathjax package by mkdocs_hooks.py: no network when a page is read.
window.MathJax = {
  tex: {
    inlineMath: [["\\(", "\\)"]],
    displayMath: [["\\[", "\\]"]],
    processEscapes: true,
    processEnvironments: true,
  },
  options: {
    ignoreHtmlClass: ".*|",
    processHtmlClass: "arithmatex",
  },
};

if (typeof document$ !== "undefined") {
  // mkdocs-material swaps pages in place: typeset each page as it arrives
  document$.subscribe(() => {
    if (window.MathJax && MathJax.typesetPromise) {
      MathJax.startup.output.clearCache();
      MathJax.typesetClear();
      MathJax.texReset();
      MathJax.typesetPromise();
    }
  });
}
