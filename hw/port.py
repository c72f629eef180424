"""WaitingPortHandler: dynamixel-sdk's PortHandler, waiting for status packets.

The SDK opens its serial port with timeout 0 and reads it in a loop until a
status packet is whole or the packet timeout runs out, so the host spins for
the whole wire time and every servo's Return Delay Time. A control loop then
burns its CPU, and the GIL its UIs need, on an empty port: at 200 Hz over a
pty, 4.5 ms of each 5 ms tick. Here a read that finds nothing waits in
select() for the port's next byte, at most until the packet's deadline. The
SDK still decides what is a timeout: it sees the same bytes, just fewer empty
reads.

A device path is opened for this process alone (an exclusive flock, on POSIX):
two programs on one bus interleave their packets and each takes the other's
status packets for its own. A second program gets PortInUse, naming the
processes that hold the device where the OS tells (/proc). Several handlers of
one process may share it (a scan opens one per protocol).
"""

from __future__ import annotations

import errno
import os
import select
from pathlib import Path

import dynamixel_sdk as dxl

try:
    import fcntl
except ImportError:  # Windows: a COM port is opened for one program only anyway
    fcntl = None

_LOCKED: dict[str, WaitingPortHandler] = {}  # device -> the handler of ours that locks it


class PortInUse(OSError):
    """Another program has the serial port open for itself."""

    def __init__(self, device: str, holders: list[str]) -> None:
        who = f" ({'; '.join(holders)})" if holders else ""
        super().__init__(errno.EBUSY, f"{device} is in use by another program{who}")


def holders(device: str) -> list[str]:
    """The other processes with `device` open, as "pid N: command", where /proc tells."""
    target, found = os.path.realpath(device), []
    for proc in Path("/proc").glob("[0-9]*"):
        if proc.name == str(os.getpid()):
            continue
        try:
            if any(os.path.realpath(fd) == target for fd in (proc / "fd").iterdir()):
                words = (proc / "cmdline").read_bytes().split(b"\0")
                command = " ".join(w.decode(errors="replace") for w in words if w)
                found.append(f"pid {proc.name}: {command}")
        except OSError:  # gone, or not ours to look at
            continue
    return found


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
        self._lock()  # setupPort (re)opens the device: at each baud rate change too
        return ok

    def closePort(self) -> None:  # noqa: N802
        super().closePort()
        key = os.path.realpath(self.port_name)
        if _LOCKED.get(key) is self:
            del _LOCKED[key]

    def _lock(self) -> None:
        """Hold the device for this process (module docstring); PortInUse if another does."""
        if fcntl is None or self._fd is None:
            return
        key = os.path.realpath(self.port_name)
        owner = _LOCKED.get(key)
        if owner is not None and owner is not self and owner.is_open:
            return  # this process holds it already, through another handler
        try:
            fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self.ser.close()
            self.is_open = False
            raise PortInUse(self.port_name, holders(self.port_name)) from None
        except OSError:  # a device that takes no lock: nothing to say who else has it
            return
        _LOCKED[key] = self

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
