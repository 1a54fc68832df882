site_name: stiffness-pin
site_description: Joint and Cartesian stiffness mappings (CT, CCT, ECT) of URDF robots, on Pinocchio
repo_name: stiffness-pin
docs_dir: docs
site_dir: site
strict: true
# a link to a missing heading fails the strict build too (mkdocs reports it as info by default)
validation:
  anchors: warn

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
  - def_list
  - footnotes
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

extra_javascript:
  - javascripts/mathjax.js
  - https://unpkg.com/mathjax@3/es5/tex-mml-chtml.js

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: ["."]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 3
            separate_signature: true
            members_order: source
            filters: ["!^_"]

nav:
  - Getting started: index.md
  - Installation: installation.md
  - Conventions: conventions.md
  - Guides:
      - Robots and URDFs: guides/robots.md
      - Analyze one configuration: guides/analyze.md
      - Workspace maps: guides/maps.md
      - Maps on a cluster (Dask): guides/dask.md
      - Flexible links and sag: guides/flexible.md
      - Identification: guides/identification.md
      - Closed paths: guides/closed-paths.md
      - PROMPT: guides/prompt.md
      - Variable-stiffness control: guides/control.md
      - Tool poses and paths (machining): guides/tasks.md
      - 3D scenes (GLB): guides/scene.md
      - The 3-D view in the browser: guides/view.md
  - Theory:
      - The mappings (Table II): theory/mappings.md
      - The SE(3) skew structure: theory/skew.md
      - The virtual-joint model (Table III): theory/vjm.md
      - Equation map: theory/equation-map.md
  - Reproductions: reproductions.md
  - Reference:
      - Command line: reference/cli.md
      - Exit codes and files: reference/exit-codes.md
      - URDF files: reference/urdf.md
      - JSON output: reference/json.md
      - Python API: reference/api.md
  - Performance: performance.md
  - Development: development.md
  - Changelog: changelog.md
