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
    "Unpin": "commands",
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
    "Jog": "state",
    "State": "state",
    "Timing": "state",
    "open_chain": "wiring",
    "sim_bus": "wiring",
}


_SUBMODULES = {
    "calibrate",
    "cli",
    "commands",
    "console",
    "controller",
    "description",
    "faults",
    "joints",
    "motion",
    "state",
    "teleop",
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
    "Command",
    "Controller",
    "DescriptionError",
    "Drag",
    "Fault",
    "FaultTracker",
    "Home",
    "Jog",
    "JointLayout",
    "Motion",
    "Pin",
    "Puppet",
    "Release",
    "Resume",
    "SetJoint",
    "SetPriority",
    "State",
    "Timing",
    "Unpin",
    "bundled",
    "load",
    "open_chain",
    "sim_bus",
]
