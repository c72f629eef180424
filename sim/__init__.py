"""sim: byte-level simulated Dynamixel servos and bus, Protocol 1.0 and 2.0.

    bus = sim.SimBus([sim.SimServo(i) for i in range(1, 13)])
    port = bus.port_handler()          # a dynamixel_sdk.PortHandler, in-process
    with bus.serve_pty() as path: ...  # or a pty any serial program can open

Never imports hw: the two speak the protocol from opposite ends.
"""

from .bus import Faults, SimBus
from .control_table import MODELS, ControlTable, ItemValue, ModelSpec
from .errors import SimError
from .refusals import Refusal
from .servo import FAULTS, SimServo

__all__ = [
    "FAULTS",
    "MODELS",
    "ControlTable",
    "Faults",
    "ItemValue",
    "ModelSpec",
    "Refusal",
    "SimBus",
    "SimError",
    "SimServo",
]
