"""puppet.app: what a user runs: the CLI (puppet.app.cli), the teleop session, calibration.

The only layer that names command-line flags; nothing below imports it.
"""
