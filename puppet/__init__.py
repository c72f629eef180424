"""puppet: the application that wires ik, hw and sim into a controllable puppet.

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
    "Command": "commands",
    "Drag": "commands",
    "Home": "commands",
    "Pin": "commands",
    "Release": "commands",
    "Resume": "commands",
    "SetJoint": "commands",
    "SetPriority": "commands",
    "SetStyle": "commands",
    "Unpin": "commands",
    "ByHand": "commands",
    "Hold": "commands",
    "Play": "commands",
    "Controller": "controller",
    "BusConfig": "description",
    "DescriptionError": "description",
    "Puppet": "description",
    "bundled": "description",
    "load": "description",
    "FaultTracker": "faults",
    "JointLayout": "joints",
    "Motion": "motion",
    "Fault": "state",
    "Guarded": "state",
    "Jog": "state",
    "Playback": "state",
    "State": "state",
    "Timing": "state",
    "Recording": "recording",
    "RecordingError": "recording",
    "read_recording": "recording",
    "open_chain": "wiring",
    "sim_bus": "wiring",
}


_SUBMODULES = {
    "by_hand",
    "calibrate",
    "cli",
    "commands",
    "console",
    "controller",
    "description",
    "faults",
    "follow",
    "joints",
    "keyframes",
    "motion",
    "perform",
    "playback",
    "plot",
    "recorder",
    "recording",
    "resolve",
    "state",
    "studio",
    "teleop",
    "trajectory",
    "ui",
    "wiring",
}


def __getattr__(name: str):
    if name in _SUBMODULES:  # puppet.wiring and the like, as with eager imports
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
