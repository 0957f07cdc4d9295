site_name: ballbalancer
site_description: Rigid rotors with skew-mounted automatic ball balancers
strict: true
theme:
  name: material
  features:
    - content.code.copy
    - navigation.sections
hooks:
  - docs/hooks.py
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            extensions: [griffe_public_redundant_aliases]
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            filters: ["!^_"]
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            show_if_no_docstring: false
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
nav:
  - Home: index.md
  - Architecture: architecture.md
  - The geometric characteristic: geometric-characteristic.md
  - User guide:
      - Case files and parameters: guide/parameters.md
      - Modelling choices: guide/modelling.md
      - Command line: guide/commands.md
  - Tutorials:
      - Optical-disc drive: tutorials/optical-drive.md
      - Angle grinder: tutorials/grinder.md
      - Washer drum: tutorials/washer-drum.md
      - Two-plane rotor: tutorials/two-plane.md
  - API reference:
      - ballbalancer: api/index.md
      - ballbalancer.case: api/case.md
      - ballbalancer.analysis: api/analysis.md
      - ballbalancer.transient: api/transient.md
      - ballbalancer.plot: api/plot.md
