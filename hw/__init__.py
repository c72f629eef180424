"""hw: the Dynamixel hardware layer, over dynamixel-sdk 4.1 and pyserial.

    bus = hw.Bus("/dev/ttyUSB0")                      # or a dynamixel_sdk.PortHandler
    with hw.ServoChain(bus, [hw.ServoSpec("elbow", 3, "XL330-M288")]) as chain:
        chain.connect()
        chain.torque(True)
        chain.write_angles([0.3])                     # rad; clipped and rate-limited
        print(chain.read_angles(), chain.read_state())

Knows nothing of IK and never imports sim.
"""

from .bus import Bus, Status
from .chain import ServoChain
from .errors import BusError, ServoError, SpecError
from .mapping import ServoSpec
from .models import MODELS, ServoModel
from .port import WaitingPortHandler
from .scan import FoundServo, scan
from .state import ServoState

__all__ = [
    "MODELS",
    "Bus",
    "BusError",
    "FoundServo",
    "ServoChain",
    "ServoError",
    "ServoModel",
    "ServoSpec",
    "ServoState",
    "SpecError",
    "Status",
    "WaitingPortHandler",
    "scan",
]
