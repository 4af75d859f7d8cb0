site_name: fastcable
site_description: Kinematics and statics of large cable-driven parallel robots with heavy elastic cables
strict: true
# Broken links and anchors fail the strict build.
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      toggle:
        icon: material/brightness-7
        name: Dark mode
    - scheme: slate
      toggle:
        icon: material/brightness-4
        name: Light mode

markdown_extensions:
  - admonition
  - attr_list
  - def_list
  - footnotes
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences

extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [python]
          options:
            extensions:
              - docs/griffe_sphinx_roles.py:SphinxRoles
            docstring_style: numpy
            docstring_section_style: table
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            show_symbol_type_heading: true
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            members_order: source
            filters: public
            heading_level: 2
            merge_init_into_class: true
            show_if_no_docstring: false

not_in_nav: |
  /javascripts/*

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Guide:
      - Model files and the schema: guide/models.md
      - Cable models: guide/cables.md
      - Inverse and forward kinematics: guide/kinematics.md
      - Redundancy and pulleys: guide/redundancy.md
      - Workspace and wrench feasibility: guide/workspace.md
      - Calibration: guide/calibration.md
      - Sensitivity: guide/sensitivity.md
      - "Dynamics: modes and motion": guide/dynamics.md
      - Errors and failure modes: guide/errors.md
      - Scale-out on Dask: guide/distributed.md
      - Command line: guide/cli.md
  - Theory:
      - The elastic catenary and the line: theory/cables.md
      - Platform statics and redundancy: theory/statics.md
      - Pulleys: theory/pulleys.md
      - Modeling error and compensation: theory/compensation.md
  - Specification: spec.md
  - The paper, reproduced: paper.md
  - Validation: validation.md
  - Performance: performance.md
  - API reference:
      - Overview: reference/index.md
      - Manipulator and results: reference/manipulator.md
      - Cables: reference/cable.md
      - Dynamics: reference/dynamics.md
      - Reach: reference/reach.md
      - Calibration: reference/calibration.md
      - Uncertainty: reference/uncertainty.md
      - Distributed: reference/distributed.md
      - Errors: reference/errors.md
      - The paper's study: reference/paper.md
  - Changelog: changelog.md
