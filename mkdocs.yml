site_name: iavoid
site_description: >-
  Collision avoidance for multi-agent robotics: VO, RVO, HRVO, ORCA, Vector Sharing and
  Interval Avoidance in 2D and 3D, with a Rust core.
docs_dir: docs
site_dir: target/site
strict: true
exclude_docs: |
  hooks/

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: indigo
      toggle:
        icon: material/weather-night
        name: dark mode
    - scheme: slate
      primary: indigo
      toggle:
        icon: material/weather-sunny
        name: light mode

hooks:
  - docs/hooks/generate.py

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [python]
          options:
            docstring_style: google
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
            extensions:
              - docs/hooks/griffe_docstrings.py

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.details

validation:
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - "Tutorial: methods under sensor noise": tutorial.md
  - Methods:
      - methods/index.md
      - Velocity Obstacle (VO): methods/vo.md
      - Reciprocal VO (RVO): methods/rvo.md
      - Hybrid RVO (HRVO): methods/hrvo.md
      - ORCA: methods/orca.md
      - Vector Sharing (VS): methods/vs.md
      - Interval Avoidance (IA): methods/ia.md
      - IA options: ia-options.md
  - Sensing models: sensing.md
  - Scenarios and the TOML format: scenarios.md
  - Static obstacles: obstacles.md
  - Monte-Carlo and reproduction: reproduction.md
  - "Drop-in: pyrvo, Python-RVO2, Gymnasium": compat.md
  - Performance: performance.md
  - Architecture: architecture.md
  - API reference:
      - api/index.md
      - Solvers and observations: api/solvers.md
      - Intervals: api/interval.md
      - Simulation: api/simulation.md
      - Scenarios: api/scenarios.md
      - Monte-Carlo and reproduction: api/harness.md
      - Figures and compatibility: api/faces.md
