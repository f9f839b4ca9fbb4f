# The documentation site: `mkdocs build --strict` (run in .ci/run), `mkdocs serve` to browse.
site_name: myofiber
site_description: Reproducible simulation of the energetics of a single skeletal muscle fibre (Xu & Chen 2026)
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
  palette:
    - scheme: default
      primary: indigo

nav:
  - Home: index.md
  - Tutorial: tutorial.ipynb
  - Protocol files: protocols.md
  - Fitting: fitting.md
  - The model:
      - Overview: model/index.md
      - Excitation: model/excitation.md
      - Mechanics: model/mechanics.md
      - Myosin cycle: model/myosin-cycle.md
      - Engine: model/engine.md
      - Protocols: model/protocols.md
      - Observables: model/observables.md
      - The reference set: model/reference-set.md
      - Validation targets: model/targets.md
      - Parameters: model/parameters.md
      - Code map and choices: model.md
  - Results:
      - Validation: validation.md
      - Validation report: validation-report.md
      - Attribution: attribution.md
      - Global sensitivity: sensitivity.md
      - Calibration: calibration.md
      - Twitch study: twitch-study.md
      - Work loops: work-loop.md
  - Reliability: reliability.md
  - Python API: api.md
  - Contributing: contributing.md

hooks:
  - docs/hooks.py
exclude_docs: |
  hooks.py

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences:
      custom_fences:
        - name: mermaid
          class: mermaid
          format: !!python/name:pymdownx.superfences.fence_code_format

plugins:
  - search
  - mkdocs-jupyter:
      include: ["*.ipynb"]
      execute: false
      include_source: true
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
            separate_signature: true
            show_signature_annotations: true
