# The documentation site: python -m pip install -e ".[docs]" && mkdocs build --strict
site_name: afstik
site_description: Closed-loop inverse kinematics with fuzzy self-tuned gains
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - navigation.footer
    - navigation.indexes
    - search.suggest
    - search.highlight
    - content.code.copy
  palette:
    - media: "(prefers-color-scheme: light)"
      scheme: default
      toggle:
        icon: material/brightness-7
        name: Dark mode
    - media: "(prefers-color-scheme: dark)"
      scheme: slate
      toggle:
        icon: material/brightness-4
        name: Light mode
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
  - pymdownx.highlight
  - pymdownx.superfences
hooks:
  - tools/docs_hooks.py
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - First steps:
      - Install and first run: getting-started.md
      - The methods: methods.md
      - The paper's experiments: paper.md
      - The paper's experiments (report): reports/reproduce.html
  - Your own arm:
      - URDF robots: robots.md
      - Supervisors as data: supervisors.md
      - ROS 2 bags: ros2.md
  - Dynamics and robustness:
      - Dynamics (MuJoCo): dynamics.md
      - Robustness: robustness.md
      - Obstacles (scene): scene.md
  - Tuning: tuning.md
  - Scale-out:
      - Batch runs (URDF, MuJoCo, qp): batch.md
      - Distributed studies: distributed.md
      - Performance: performance.md
  - Reports and animations: reports.md
  - Package layout: layout.md
  - API reference:
      - api/index.md
      - api/kinematics.md
      - api/controllers.md
      - api/constraints.md
      - api/scene.md
      - api/fuzzy.md
      - api/simulation.md
      - api/plant.md
      - api/plants.md
      - api/paths.md
      - api/studies.md
      - api/tuning.md
      - api/peers.md
      - api/distributed.md
      - api/report.md
      - api/ros2.md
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
            # what has no docstring is not shown: attributes appear only where a
            # docstring documents them (every public function and class has one,
            # tools/check_api_docs.py)
            show_if_no_docstring: false
            members_order: source
            filters: ["!^_"]
            show_submodules: false
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            merge_init_into_class: true
