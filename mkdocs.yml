site_name: tdsim
site_description: Exact, event-driven simulator of target-defense games
repo_name: tdsim
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  _hooks/

theme:
  name: material
  font: false   # system fonts: the site works offline
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: indigo

extra_css:
  - stylesheets/extra.css

hooks:
  - docs/_hooks/generated_pages.py

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.details
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
  - pymdownx.arithmatex:
      generic: true

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            extensions:
              - docs/_hooks/docstring_fields.py:DocstringFields
            docstring_style: sphinx   # the docstrings are prose; "name: text" lines are not sections
            show_source: false
            show_root_heading: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Guides:
      - Scenarios and sweeps: guides/scenarios.md
      - Reading results: guides/analysis.md
      - Using tdsim from Python: guides/python.md
      - Teams of defenders: guides/teams.md
      - Worst-case arrivals: guides/worst-case.md
      - Sequential arrivals: guides/sequential.md
      - Warning time: guides/warning-time.md
      - Learning environments: guides/learning.md
      - Replay and animation: guides/replay.md
      - Studies: guides/studies.md
      - Extending tdsim: guides/extending.md
      - Reliability of results: guides/reliability.md
      - Performance: guides/performance.md
      - Architecture: guides/architecture.md
  - The papers:
      - Errata and modelling choices: papers/errata.md
      - Reproducing the paper: papers/reproducing.md
      - The defender study: papers/study.md
  - Reference:
      - Scenario keys: reference/scenario.md
      - Result tables: reference/tables.md
      - Command line: reference/cli.md
      - Python API:
          - Overview: api/index.md
          - Model: api/model.md
          - Engine: api/engine.md
          - Strategies: api/strategies.md
          - Scenarios and runs: api/io.md
          - Analysis: api/analysis.md
          - Learning environments: api/envs.md
          - Figures: api/viz.md
          - Studies: api/studies.md
  - Changelog: changelog.md
