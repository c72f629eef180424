"""WaitingPortHandler: dynamixel-sdk's PortHandler, waiting for status packets.

The SDK opens its serial port with timeout 0 and reads it in a loop until a
status packet is whole or the packet timeout runs out, so the host spins for
the whole wire time and every servo's Return Delay Time. A control loop then
burns its CPU, and the GIL its UIs need, on an empty port: at 200 Hz over a
pty, 4.5 ms of each 5 ms tick. Here a read that finds nothing waits in
select() for the port's next byte, at most until the packet's deadline. The
SDK still decides what is a timeout: it sees the same bytes, just fewer empty
reads.
"""

from __future__ import annotations

import select

import dynamixel_sdk as dxl


class WaitingPortHandler(dxl.PortHandler):
    """A dynamixel_sdk.PortHandler on a device path whose reads wait for bytes."""

    def __init__(self, port_name: str) -> None:
        super().__init__(port_name)
        self._fd: int | None = None

    def setupPort(self, cflag_baud: int) -> bool:  # noqa: N802 (the SDK's name)
        ok = super().setupPort(cflag_baud)
        try:
            self._fd = self.ser.fileno()
        except (AttributeError, OSError, ValueError):  # a port with no descriptor spins
            self._fd = None
        return ok

    def readPort(self, length: int) -> bytes:  # noqa: N802
        """Up to `length` bytes; when none have come, waits for one until the packet
        deadline (SDK time, ms: packet_start_time + packet_timeout)."""
        data = self.ser.read(length)
        if data or self._fd is None:
            return data
        remaining_ms = self.packet_start_time + self.packet_timeout - self.getCurrentTime()
        if remaining_ms > 0:
            select.select([self._fd], [], [], remaining_ms / 1000.0)
            data = self.ser.read(length)
        return data
