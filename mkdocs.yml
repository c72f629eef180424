site_name: puppet
site_description: Pin-and-drag IK for Dynamixel servo puppets, with a byte-level simulated bus
docs_dir: docs
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - admonition
  - tables
  - pymdownx.superfences
  - pymdownx.arithmatex:
      generic: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_source: false
            members_order: source
            show_root_heading: true
            heading_level: 2
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Teleop: teleop.md
  - The puppet description: descriptions.md
  - From the box: from-the-box.md
  - Recording and playback: recording.md
  - Keyframes: keyframes.md
  - Styles: styles.md
  - Planning: planning.md
  - Shows: shows.md
  - How a step works: ik.md
  - The control loop: controller.md
  - hw: hw.md
  - The simulator: simulator.md
  - Architecture: architecture.md
  - Benchmarks: benchmarks.md
  - API reference:
      - ik: api/ik.md
      - hw: api/hw.md
      - sim: api/sim.md
      - puppet: api/puppet.md
