"""The two seams by which dynamixel-sdk (or anything else) reaches a SimBus.

- In-process: `SimPortHandler` is a `dynamixel_sdk.PortHandler` whose serial
  port is a `SimSerial` on the bus and whose clock is the bus's. On the
  virtual clock, a read that finds nothing jumps the clock to the next status
  packet's arrival, or to the SDK's own timeout when none will arrive before
  it, so a missing servo costs no wall-clock time and runs are deterministic.
- A pseudo-terminal: `serve_pty(bus)` runs a thread that moves bytes between
  the pty's master end and the bus; `serial.Serial(path)` opens the slave end.
  The host's baud rate is read from the slave's termios settings.
"""

from __future__ import annotations

import contextlib
import gc
import logging
import os
import select
import signal
import sys
import termios
import threading
import time
import tty
from collections.abc import Iterator
from typing import TYPE_CHECKING

import dynamixel_sdk

if TYPE_CHECKING:
    from .bus import SimBus

SPIN_S = 0.0002  # a host's last wait for a status packet is polled, not slept (s)
_TERMIOS_BAUD = {
    getattr(termios, f"B{rate}"): rate
    for rate in (
        9600,
        19200,
        38400,
        57600,
        115200,
        230400,
        460800,
        500000,
        576000,
        921600,
        1000000,
        1152000,
        1500000,
        2000000,
        2500000,
        3000000,
        3500000,
        4000000,
    )
    if hasattr(termios, f"B{rate}")
}


log = logging.getLogger("sim")


class SimSerial:
    """The pyserial-shaped host end of a SimBus: write, non-blocking read, in_waiting."""

    def __init__(self, bus: SimBus, port: str = "sim", baudrate: int = 1_000_000) -> None:
        self.bus, self.port, self.baudrate = bus, port, baudrate
        self.is_open = True
        self.timeout = 0

    def write(self, data: bytes | bytearray | list[int]) -> int:
        payload = bytes(data)
        self.bus.transmit(payload, self.baudrate)
        return len(payload)

    def read(self, size: int = 1) -> bytes:
        return self.bus.receive(size)

    @property
    def in_waiting(self) -> int:
        return self.bus.in_waiting

    def reset_input_buffer(self) -> None:
        self.bus.discard_input()

    def reset_output_buffer(self) -> None:
        """Nothing is ever buffered on the way out."""

    def flush(self) -> None:
        """Writes reach the bus at once."""

    def close(self) -> None:
        self.is_open = False


class SimPortHandler(dynamixel_sdk.PortHandler):
    """A dynamixel_sdk.PortHandler on a SimBus, reporting the bus's clock to the SDK."""

    def __init__(self, bus: SimBus, port_name: str = "sim") -> None:
        super().__init__(port_name)
        self.bus = bus

    def setupPort(self, cflag_baud: int) -> bool:  # noqa: N802 (the SDK's name)
        if self.is_open:
            self.closePort()
        self.ser = SimSerial(self.bus, self.port_name, self.baudrate)
        self.is_open = True
        self.tx_time_per_byte = (1000.0 / self.baudrate) * 10.0
        return True

    def getCurrentTime(self) -> float:  # noqa: N802
        return self.bus.now() * 1000.0

    def readPort(self, length: int) -> bytes:  # noqa: N802
        """Up to `length` bytes. On the real clock, a host that finds nothing sleeps
        until just before the next status packet lands: the SDK polls in a loop, and
        on a shared core that spin took the CPU (and the GIL) from everything else
        for the whole wire time. The last SPIN_S is polled, as a sleep overshoots."""
        # The SDK's packet deadline (s), here and in isPacketTimeout: every read's.
        deadline = (self.packet_start_time + self.packet_timeout) / 1000.0
        data = self.bus.receive_by(length, deadline)
        if data or self.bus.virtual:
            return data
        arrival = self.bus.next_arrival()
        if arrival is None:
            return data
        wait = min(arrival, deadline) - self.bus.now() - SPIN_S
        if wait > 0:
            time.sleep(wait)
        return self.bus.receive_by(length, deadline)

    def isPacketTimeout(self) -> bool:  # noqa: N802
        self.bus.wait_out((self.packet_start_time + self.packet_timeout) / 1000.0)
        return super().isPacketTimeout()


def _slave_baud(slave: int, default: float) -> float:
    try:
        return float(_TERMIOS_BAUD.get(termios.tcgetattr(slave)[4], default))
    except termios.error:
        return default


def _pump(bus: SimBus, master: int, slave: int, stop: threading.Event) -> None:
    """Move bytes both ways until `stop`: host bytes in, status packets out on time;
    bus.serving_stall: the longest time (s) a pass took beyond the wait it asked."""
    while not stop.is_set():
        began = time.perf_counter()
        arrival = bus.next_arrival()
        wait = 0.05 if arrival is None else max(0.0, min(0.05, arrival - bus.now()))
        if bus.virtual and arrival is not None:
            bus.jump_to(arrival)
            wait = 0.0
        readable, _, _ = select.select([master], [], [], wait)
        if not readable:
            bus.serving_stall = max(bus.serving_stall, time.perf_counter() - began - wait)
        if readable:
            try:
                data = os.read(master, 4096)
            except OSError:
                time.sleep(0.01)  # no one has the slave end open
                continue
            try:
                bus.transmit(data, _slave_baud(slave, bus.baudrate))
            except Exception:  # one packet must never stop the serving thread
                log.exception("the simulated bus failed on %d bytes; serving on", len(data))
        out = bus.receive(1 << 16)
        if out:
            os.write(master, out)
        if readable:
            bus.serving_stall = max(bus.serving_stall, time.perf_counter() - began)


@contextlib.contextmanager
def serve_pty(bus: SimBus) -> Iterator[str]:
    """Serve `bus` on a new pseudo-terminal; yields the device path to open.

    Everything alive when it starts (the imports: numba's objects, a million or
    so) is first put out of the garbage collector's reach (gc.freeze): a full
    collection that scanned them all paused the serving thread for longer than a
    client's packet timeout, which a real servo never does. `bus.serving_stall`
    is the longest pass of the serving thread so far (s)."""
    master, slave = os.openpty()
    tty.setraw(slave)  # no echo, no line discipline: bytes pass untouched
    stop = threading.Event()
    gc.collect()
    gc.freeze()
    bus.serving_stall = 0.0
    thread = threading.Thread(
        target=_pump, args=(bus, master, slave, stop), name="sim-pty", daemon=True
    )
    thread.start()
    try:
        yield os.ttyname(slave)
    finally:
        stop.set()
        thread.join()
        os.close(master)
        os.close(slave)


def serve_until_signalled(bus: SimBus, banner: str) -> None:
    """Serve `bus` on a pty until SIGINT or SIGTERM (call from the main thread): the
    path goes to stdout as the first line, `banner` (with {path}) to stderr."""
    stop = threading.Event()
    previous = {s: signal.signal(s, lambda *_: stop.set()) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        with serve_pty(bus) as path:
            print(path, flush=True)
            print(banner.format(path=path), file=sys.stderr, flush=True)
            while not stop.wait(0.2):
                pass
        print(
            f"stopped; the serving thread's longest pass: {bus.serving_stall * 1e3:.1f} ms",
            file=sys.stderr, flush=True,
        )  # fmt: skip
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
