# The documentation site: python -m pip install -e ".[docs]" && mkdocs build --strict
site_name: afstik
site_description: Closed-loop inverse kinematics with fuzzy self-tuned gains
docs_dir: docs
site_dir: site
strict: true
theme:
  name: mkdocs
hooks:
  - tools/docs_hooks.py
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Reports and animations: reports.md
  - The paper's experiments (report): reports/reproduce.html
  - URDF robots: robots.md
  - Dynamics (MuJoCo): dynamics.md
  - Supervisors as data: supervisors.md
  - Robustness: robustness.md
  - Tuning: tuning.md
  - Distributed studies: distributed.md
  - Performance: performance.md
  - API reference:
      - api/index.md
      - api/kinematics.md
      - api/controllers.md
      - api/constraints.md
      - api/fuzzy.md
      - api/simulation.md
      - api/plant.md
      - api/plants.md
      - api/paths.md
      - api/studies.md
      - api/tuning.md
      - api/distributed.md
      - api/report.md
      - api/support.md
      - api/cli.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            extensions:
              - tools/griffe_doctests.py:FenceDoctests
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_if_no_docstring: true
            members_order: source
            filters: ["!^_"]
            show_submodules: false
