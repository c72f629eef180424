"""puppet: the application that wires ik, hw and sim into a controllable puppet.

Its sub-packages, each importing only those after it: puppet.app (the CLI, the
teleop session), puppet.ui (the web and keyboard UIs), puppet.performance
(recordings, playback, keyframes, re-solving, plots, planning, shows) and
puppet.control (the control loop, commands, joints, faults, wiring), over
puppet.description and puppet.files.

p = puppet.load("marionette")                 # or a path to a description TOML
chain, _ = puppet.open_chain(p, "sim")        # or "/dev/ttyUSB0"
controller = puppet.Controller(p, chain)
controller.start()
controller.drag("l_hand", [0.05, 0.06, 0.16])
"""

import importlib

# Names are imported on first use (PEP 562), so that `puppet` itself loads in
# milliseconds: the console script can then catch a Ctrl-C during the heavy
# imports (numpy, scipy, trimesh) instead of printing a traceback.
_WHERE = {
    "Command": "control.commands",
    "Drag": "control.commands",
    "Home": "control.commands",
    "Pin": "control.commands",
    "Release": "control.commands",
    "Resume": "control.commands",
    "SetJoint": "control.commands",
    "SetPriority": "control.commands",
    "SetStyle": "control.commands",
    "Unpin": "control.commands",
    "ByHand": "control.commands",
    "Hold": "control.commands",
    "Play": "control.commands",
    "Controller": "control.controller",
    "BusConfig": "description",
    "DescriptionError": "description",
    "Puppet": "description",
    "bundled": "description",
    "load": "description",
    "FaultTracker": "control.faults",
    "JointLayout": "control.joints",
    "Motion": "control.motion",
    "Fault": "control.state",
    "Guarded": "control.state",
    "Jog": "control.state",
    "Playback": "control.state",
    "State": "control.state",
    "Timing": "control.state",
    "Recording": "performance.recording",
    "RecordingError": "performance.recording",
    "read_recording": "performance.recording",
    "open_chain": "control.wiring",
    "sim_bus": "control.wiring",
}


_SUBMODULES = {"app", "control", "performance", "ui", "description", "files"}


def __getattr__(name: str):
    if name in _SUBMODULES:  # puppet.control and the like, as with eager imports
        return importlib.import_module(f".{name}", __name__)
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'puppet' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)


__all__ = [
    "BusConfig",
    "ByHand",
    "Command",
    "Controller",
    "DescriptionError",
    "Drag",
    "Fault",
    "FaultTracker",
    "Guarded",
    "Hold",
    "Home",
    "Jog",
    "JointLayout",
    "Motion",
    "Pin",
    "Play",
    "Playback",
    "Puppet",
    "Recording",
    "RecordingError",
    "Release",
    "Resume",
    "SetJoint",
    "SetPriority",
    "SetStyle",
    "State",
    "Timing",
    "Unpin",
    "bundled",
    "load",
    "open_chain",
    "read_recording",
    "sim_bus",
]
