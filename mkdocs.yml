# The documentation site: `pip install -e ".[docs]"` then `mkdocs build --strict` (CI) or
# `mkdocs serve`. The API reference is read from the installed package (mkdocstrings imports the
# compiled `amm._core` for its docstrings), so install amm first.
site_name: amm
site_description: Simulator and controller toolkit for shape-memory-alloy artificial muscle matrices
repo_name: amm
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  make_readme_figure.py

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

markdown_extensions:
  - admonition
  - attr_list
  - footnotes
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [python]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
            allow_inspection: true
            show_if_no_docstring: true

validation:
  nav:
    # a page left out of the nav fails the strict build: every page is reachable
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn

nav:
  - Home: index.md
  - Install: install.md
  - Quickstart: quickstart.md
  - The model: model.md
  - The paper's experiments: experiments.md
  - Monte Carlo studies: montecarlo.md
  - Identification: identify.md
  - Design and bandwidth: design.md
  - Actuator physics, second edition: physics.md
  - Outputs and units: outputs.md
  - Performance: performance.md
  - Reliability: reliability.md
  - Examples: examples.md
  - API reference:
      - Wires and banks: reference/core.md
      - Simulation traces: reference/simulate.md
      - The matrix: reference/matrix.md
      - Control: reference/control.md
      - The ankle: reference/ankle.md
      - Monte Carlo: reference/montecarlo.md
      - Configuration and CLI: reference/config.md
      - Errors: reference/errors.md
  - Developing: DEVELOPING.md
  - Changelog: changelog.md
  - License: license.md
