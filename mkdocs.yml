site_name: MENTOR
site_description: Multi-criteria Evolution of Neural Topologies for Omniscient Robots
docs_dir: docs
# Built outside the repository: mkdocs build --strict --site-dir /tmp/site
site_dir: site
strict: true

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
  - pymdownx.superfences:
      custom_fences:
        - name: mermaid
          class: mermaid
          format: !!python/name:pymdownx.superfences.fence_code_format
  - pymdownx.highlight

nav:
  - Home: index.md
  - User guide:
      - The trainer: trainer.md
      - Navigation environments: navigation.md
      - The energy-autonomy task: solar.md
      - Baselines: baselines.md
      - Exported policies: export.md
      - Running on a cluster: cluster.md
  - Method: method.md
  - Architecture: architecture.md
  - Results: results.md
  - Speed: speed.md
  - API reference:
      - MENTOR: api/trainer.md
      - Configuration: api/config.md
      - Objectives and constraints: api/objectives.md
      - The method's functions: api/method.md
      - Environments: api/envs.md

# docs/results/ holds the raw outputs of the measured runs (summaries, CSV, figures) that
# results.md links to: built as pages and files, outside the navigation.
not_in_nav: |
  results/**

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            filters: ["!^_"]
            heading_level: 2
