"""puppet: the application that wires ik, hw and sim into a controllable puppet.

p = puppet.load("marionette")                 # or a path to a description TOML
chain, _ = puppet.open_chain(p, "sim")        # or "/dev/ttyUSB0"
controller = puppet.Controller(p, chain)
controller.start()
controller.drag("l_hand", [0.05, 0.06, 0.16])
"""

from .commands import Command, Drag, Home, Pin, Release, Resume, SetJoint, SetPriority, Unpin
from .controller import Controller
from .description import BusConfig, DescriptionError, Puppet, bundled, load
from .faults import FaultTracker
from .joints import JointLayout
from .motion import Motion
from .state import Fault, Jog, State, Timing
from .wiring import open_chain, sim_bus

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
