site_name: slipwalk
site_description: Walking patterns for biped robots that do not slip (Khadiv et al. 2017 MPC)
repo_name: slipwalk
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
hooks:
  - mkdocs_hooks.py  # MathJax from the installed package into the site
extra_javascript:
  - javascripts/mathjax.js
  - javascripts/mathjax/tex-svg.js
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: [docs, .]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            docstring_options:
              # a Returns: section is one value; its lines continue one description
              returns_multiple_items: false
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
            show_signature_annotations: true
            separate_signature: true
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - The formulation: formulation.md
  - The paper's claims: claims.md
  # one page per capability; add yours here
  - Guides:
      - The MPC from Python: guide/mpc.md
      - Scenario files: guide/scenarios.md
      - Turning and footstep plans: guide/turning.md
      - Closed-loop runs: guide/run.md
      - Reproducing the paper: guide/reproduce.md
      - Validation in MuJoCo: guide/validate.md
      - A humanoid walks it (Talos): guide/humanoid.md
      - "Unknown floors: friction estimated on line": guide/estimation.md
      - Step timing: guide/step-timing.md
      - Failure handling: guide/failures.md
      - Stress campaign: guide/stress.md
      - Sweeps and the friction-speed envelope: guide/sweeps.md
      - "Weights that fit the floor (tune)": guide/tuning.md
      - Solvers: guide/solvers.md
      - Benchmark: guide/bench.md
      - The MPC in C (export-c): guide/export.md
  - Figures: figures.md
  - Examples: examples.md
  - Known limits: limits.md
  - API reference:
      - slipwalk: reference/slipwalk.md
      - slipwalk.params: reference/params.md
      - slipwalk.mpc: reference/mpc.md
      - slipwalk.scenario: reference/scenario.md
      - slipwalk.estimation: reference/estimation.md
      - slipwalk.physics: reference/physics.md
      - slipwalk.paper: reference/paper.md
      - slipwalk.sweep: reference/sweep.md
      - slipwalk.campaign: reference/campaign.md
      - slipwalk.tools: reference/tools.md
      - slipwalk.tuning: reference/tuning.md
      - slipwalk.export: reference/export.md
      - slipwalk.solvers: reference/solvers.md
      - slipwalk.plotting: reference/plotting.md
      - slipwalk.cli: reference/cli.md
      - errors, output, progress: reference/core.md
  - Contributing: contributing.md
  - Changelog: changelog.md
exclude_docs: |
  spec/
