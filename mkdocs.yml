site_name: sdfast
site_description: Standby positions for UAV formation reconfiguration, from Python, with a Rust core
docs_dir: docs
strict: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.arithmatex:
      generic: true
extra_javascript:
  - js/mathjax-config.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js
hooks:
  - docs/hooks.py
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [python]
          options:
            docstring_style: numpy
            show_root_heading: true
            show_root_full_path: false
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            show_source: false
            heading_level: 2
nav:
  - Home: index.md
  - Tutorial: tutorial.md
  - Guides:
      - Missions and the command line: guides/missions.md
      - Standby objectives: guides/standby.md
      - Slot assignment: guides/assignment.md
      - Turns and the aircraft model: guides/aircraft.md
      - Flown by a 6-DOF aircraft (JSBSim): guides/sixdof.md
      - Slot densities: guides/densities.md
      - Collisions and avoidance: guides/avoidance.md
      - Idle time, energy and Markov commands: guides/realism.md
      - Dask, sweeps and checkpoints: guides/distributed.md
      - The Rust crate: guides/rust.md
  - The model: model.md
  - Performance: performance.md
  - API reference:
      - reference/index.md
      - reference/standby.md
      - reference/missions.md
      - reference/scenarios.md
      - reference/flight.md
      - reference/sixdof.md
      - reference/safety.md
      - reference/realism.md
      - reference/densities.md
      - reference/errors.md
      - reference/dask.md
  - Development: development.md
  - Changelog: changelog.md
exclude_docs: |
  hooks.py
  figures.py
