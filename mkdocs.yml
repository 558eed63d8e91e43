# Documentation site of ris-torchrl: `mkdocs serve` to preview, `mkdocs build --strict` to check.
# See docs/README.md for why MkDocs and how the pages are organised.
site_name: ris-torchrl
site_description: TorchRL library for RIS-assisted UAV data collection with wireless power transfer (AO-IPDQN)
docs_dir: docs
site_dir: site
strict: true

exclude_docs: |
  README.md
  /results/**/*.md
  /assets/**/*.md

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - System model: system-model.md
  - Agents: agents.md
  - Tutorials:
      - Train AO-IPDQN from the CLI: tutorials/train-cli.md
      - A custom scenario by configuration: tutorials/custom-scenario.md
      - P-DQN on your own gymnasium env: tutorials/pdqn-custom-env.md
      - The GA collector in your own pipeline: tutorials/compose-pipeline.md
      - Deploy on your own layout: tutorials/deploy-layout.md
      - Add your own method: tutorials/own-method.md
      - Reproducing the paper's figures: tutorials/reproduce.md
  - Results: results.md
  - Contributing: contributing.md
  - API reference:
      - Overview: api/index.md
      - Environment: api/envs.md
      - Policies: api/policies.md
      - Modules: api/modules.md
      - Objectives: api/objectives.md
      - Replay: api/replay.md
      - Collectors: api/collectors.md
      - Training and evaluation: api/train.md
      - Reports: api/report.md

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

extra_css:
  - stylesheets/extra.css
  - assets/katex/katex.min.css

extra_javascript:  # KaTeX served by the site itself: the maths renders offline
  - assets/katex/katex.min.js
  - assets/katex/contrib/auto-render.min.js
  - assets/katex-init.js

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences:
      custom_fences:  # ```mermaid blocks drawn as diagrams (as GitHub draws them)
        - name: mermaid
          class: mermaid
          format: !!python/name:pymdownx.superfences.fence_code_format
  - pymdownx.inlinehilite
  - pymdownx.details
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.snippets:
      # Tutorial pages include their scripts with --8<--; a missing file fails the build.
      base_path: !relative $config_dir
      check_paths: true

hooks:
  - tools/mkdocs_config_table.py  # SystemConfig's fields as one table on the API page

plugins:
  - search
  - autorefs
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            docstring_section_style: list
            show_root_heading: true
            show_root_full_path: false
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
            show_if_no_docstring: false
