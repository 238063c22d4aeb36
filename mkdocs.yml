# The documentation site: `mkdocs serve` (live preview), `mkdocs build --strict` (CI).
site_name: dhp
site_description: Design variable-speed digital hydraulic pumps
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

hooks:
  - tools/docs/gallery.py  # runs examples/*.py: their output and figures on the gallery pages
  - tools/docs/schema.py  # the summary's and the trace's tables, from the core's definitions

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [python]
          options:
            docstring_style: google
            extensions:
              - tools/docs/griffe_rest.py:ReSTToMarkdown
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            merge_init_into_class: true
            heading_level: 2

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guides:
      - Your own pump data: guides/pump-data.md
      - Your own cycle: guides/own-cycle.md
      - "Duty cycles with pressure (reference)": cycles.md
      - The study: guides/study.md
      - Sweeps and the Pareto front: guides/sweeps.md
      - Switching: switching.md
      - Electric drives: drives.md
      - Exports: guides/exports.md
  - Example gallery:
      - gallery/index.md
      - The best point: gallery/best-point.md
      - Your own pump data: gallery/own-pump-data.md
      - Your own cycle: gallery/own-cycle.md
      - A sweep's Pareto front: gallery/pareto-sweep.md
      - The controller as a table: gallery/controller-table.md
  - API reference:
      - reference/index.md
      - dhp: reference/dhp.md
      - dhp.pump: reference/pump.md
      - dhp.units: reference/units.md
      - dhp.catalog: reference/catalog.md
      - dhp.drives: reference/drives.md
      - dhp.maps: reference/maps.md
      - dhp.cycles: reference/cycles.md
      - dhp.plant: reference/plant.md
      - dhp.plant.simulation: reference/simulation.md
      - dhp.plant.score: reference/scoring.md
      - dhp.plant.summary: reference/summary.md
      - dhp.control: reference/control.md
      - dhp.control.schedule: reference/scheduling.md
      - dhp.control.switching: reference/switching.md
      - dhp.study: reference/study.md
      - dhp.sweep: reference/sweep.md
      - dhp.export: reference/export.md
      - dhp.plot: reference/plot.md
      - dhp.synth: reference/synth.md
  - Development:
      - Reliability: reliability.md
      - Fuzzing: fuzzing.md
