site_name: famsec
site_description: "Factorized Machine Self-Confidence: a decision-making agent's report of its own competence"
docs_dir: docs
site_dir: site
# Pages are files (getting-started.html), so the built site also works opened from disk.
use_directory_urls: false
strict: true

theme:
  name: material
  # No web fonts: the site must load without a network (the system's fonts are used).
  font: false
  features:
    - navigation.sections
    - navigation.indexes
    - navigation.top
    - content.code.copy
    - search.highlight

# Every page must be in the nav below: a page left out fails the build with a message from
# the reference hook naming it (docs/docs-site.md says where to add a page).
nav:
  - Home: index.md
  - Getting started:
      - getting-started.md
  - Concepts:
      - Architecture: architecture.md
      - Simulation engine and result store: engine.md
      - Shared statistics: stats.md
      - "Solver quality x_Q": solver-quality.md
      - "Outcome assessment x_O": outcome-assessment.md
      - "Model validity x_M": model-validity.md
      - "Past performance x_P": past-performance.md
      - "Interpretation x_I": interpretation.md
      - Beliefs under partial observability: beliefs.md
  - How-to guides:
      - Assessments: assessments.md
      - The five-factor mission report: mission.md
      - Surrogates of the trusted solver: surrogates.md
      - Reproducing the paper: reproduce.md
      - Writing a plugin: plugin-guide.md
      - Visual traces with rerun: rerun.md
      - Gymnasium environments: gymnasium.md
      - Reliability and failures: reliability.md
      - Input file formats: file-formats.md
      - Running on a cluster: distributed.md
      - The documentation site: docs-site.md
  - Built-in components:
      - VIP escort: vip-escort.md
      - "VIP escort with sensors, QMDP, clairvoyant": pomdp.md
      - Value iteration: value-iteration.md
      - Monte-Carlo tree search: mcts.md
      - POMCP: pomcp.md
      - Tiger: tiger.md
  - Reference:
      - reference/index.md
      - Command line: cli.md
      # The hook (docs_hooks/reference.py) adds the generated pages here: components by
      # kind, the core's modules, the plugins' packages and the pytest plugin.

extra:
  # The offline plugin's Web Worker shim, shipped in docs/ rather than loaded from a CDN.
  polyfills:
    - javascripts/iframe-worker-shim.js

hooks:
  - docs_hooks/reference.py

# What `mkdocs serve` (python3 dev.py docs --serve) watches besides docs/ and this file.
watch:
  - famsec_core
  - famsec_pytest
  - plugins
  - docs_hooks

plugins:
  - search
  # Search and navigation work from the file system (file://), without a server.
  - offline
  - autorefs
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          options:
            docstring_style: sphinx
            # Names in a module's __all__ (listed by the hook); no private or dunder member.
            filters: ["!^_"]
            show_labels: false
            show_root_heading: true
            show_root_full_path: true
            show_source: false
            show_if_no_docstring: true
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            members_order: source
            merge_init_into_class: true
            heading_level: 2
            extensions:
              - docs_hooks/griffe_famsec.py:FamsecDocstrings

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.inlinehilite

validation:
  # A page missing from the nav is reported by the reference hook, with what to do.
  nav:
    omitted_files: info
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
