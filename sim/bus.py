"""The simulated bus: the wire between a host port and the servos, with time and faults.

Bytes the host writes are framed into instruction packets (Protocol 1.0 or
2.0, told apart by their header), handed to the servos that hear them (their
protocol, their baud rate), and their status packets are queued on the wire
with arrival times: each byte takes 10 bits at the host's baud rate, each reply
waits its servo's Return Delay Time (plus jitter, if faults say so).

Two clocks:
- "virtual" (default, deterministic): time moves only with bytes on the wire,
  return delays and `advance()`; a port that waits for a reply that will not
  come jumps straight to its timeout (sim.port). A gap of more than 1.5 ms
  inside a packet discards it, as on the servo.
- "real": time is time.monotonic(); servos move in wall-clock time. No gap
  rule: a busy host must not lose pty packets.
A callable returning seconds may stand in for either.
"""

from __future__ import annotations

import math
import random
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable
from contextlib import AbstractContextManager
from dataclasses import dataclass, field

from .errors import SimError
from .instructions import Reply, checksum_error1, crc_error2, dispatch1, dispatch2
from .protocol import HEADER2, ProtocolError, checksum1, crc16, decode1, decode2
from .servo import SimServo
from .sync_batch import SyncBatches

GAP_S = 0.0015
WAIT_EPSILON_S = 1e-6  # past a deadline, as a timed-out host is
MAX_LENGTH2 = 1024


def _unstuffed_header(buf: bytearray, total: int) -> int:
    """Where an FF FF FD that byte stuffing should have escaped starts inside the
    body of the Protocol 2.0 frame buf[:total], or -1."""
    at = buf.find(b"\xff\xff\xfd", 7, total - 2)
    while at >= 0:
        if buf[at + 3] != 0xFD:
            return at
        at = buf.find(b"\xff\xff\xfd", at + 4, total - 2)
    return -1


@dataclass
class Faults:
    """Bus-level fault injection, seeded and reproducible.

    loss: probability that an instruction packet or a status packet vanishes;
    corrupt: probability that one byte of a packet is flipped;
    delay_jitter: extra reply delay, uniform in [0, delay_jitter] s.
    """

    loss: float = 0.0
    corrupt: float = 0.0
    delay_jitter: float = 0.0
    seed: int | None = None
    rng: random.Random = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for name in ("loss", "corrupt"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise SimError(f"Faults.{name}={value!r} is not a probability in [0, 1]")
        if self.delay_jitter < 0.0:
            raise SimError(f"Faults.delay_jitter={self.delay_jitter!r} s is negative")
        self.rng = random.Random(self.seed)

    def lost(self) -> bool:
        return self.loss > 0.0 and self.rng.random() < self.loss

    def mangle(self, frame: bytes) -> bytes:
        if self.corrupt <= 0.0 or self.rng.random() >= self.corrupt:
            return frame
        at = self.rng.randrange(len(frame))
        flipped = bytearray(frame)
        flipped[at] ^= 1 << self.rng.randrange(8)
        return bytes(flipped)

    def jitter(self) -> float:
        return self.rng.uniform(0.0, self.delay_jitter) if self.delay_jitter else 0.0


class SimBus:
    """Servos on one simulated wire; see the module docstring for time and framing.
    compiled=False keeps every packet on the Python path (sim.sync_kernel's
    reference)."""

    def __init__(
        self,
        servos: Iterable[SimServo] = (),
        *,
        protocol: float = 2.0,
        baudrate: int = 1_000_000,
        clock: str | Callable[[], float] = "virtual",
        faults: Faults | None = None,
        compiled: bool = True,
    ) -> None:
        if protocol not in (1.0, 2.0):
            raise SimError(f"protocol {protocol!r} is not 1.0 or 2.0")
        if not isinstance(baudrate, int | float) or baudrate <= 0:
            raise SimError(f"baud rate {baudrate!r} is not a positive number")
        self.protocol, self.baudrate = float(protocol), baudrate
        self.faults = faults if faults is not None else Faults()
        self.compiled = compiled  # sync packets through sim.sync_kernel where it applies
        self.lock = threading.RLock()
        self._now = 0.0
        self._clock = self._make_clock(clock)
        self._servos: list[SimServo] = []
        self._layers: tuple | None = None  # (key, tuned-in servos, their layers)
        self._changes = [0]  # changes to the servos' tables, counted (ControlTable.changes)
        self._inbox = bytearray()
        self._last_byte = 0.0
        self._flight: deque[tuple[float, bytes]] = deque()
        self._arrived = bytearray()
        self._batches = SyncBatches(self._flight)  # sync packets' servos for sim.sync_kernel
        self.serving_stall = 0.0  # s: the longest pass of serve_pty's thread (sim.port)
        for servo in servos:
            self.add(servo)

    def _make_clock(self, clock: str | Callable[[], float]) -> Callable[[], float] | None:
        if clock == "virtual":
            return None
        if clock == "real":
            start = time.monotonic()
            return lambda: time.monotonic() - start
        if callable(clock):
            return clock
        raise SimError(f"clock {clock!r} is not 'virtual', 'real' or a callable")

    # ---- servos ---------------------------------------------------------------------

    @property
    def servos(self) -> tuple[SimServo, ...]:
        """The plugged-in servos, by ID."""
        with self.lock:
            return tuple(sorted(self._servos, key=lambda servo: servo.id))

    def servo(self, id: int) -> SimServo:
        """The servo with this ID; SimError if none has it, or more than one does."""
        with self.lock:
            found = [servo for servo in self._servos if servo.id == id]
        if len(found) > 1:
            raise SimError(f"{len(found)} servos on the bus have ID {id}")
        if not found:
            raise SimError(f"no servo with ID {id} on the bus")
        return found[0]

    def add(self, servo: SimServo) -> None:
        """Plug a servo in (a servo plugged in again powers up afresh). Its ID may be
        another's, as on a real bus (two servos fresh from the factory, both ID 1):
        where both hear a packet to it (the same protocol and baud rate) their
        status packets collide."""
        if not isinstance(servo, SimServo):
            raise SimError(f"{servo!r} is not a SimServo")
        with self.lock:
            if any(other is servo for other in self._servos):
                raise SimError(f"servo ID {servo.id} is plugged in already")
            self._configure(servo)
            servo.use_kernel = self.compiled
            servo.attach(self.lock, self.now)
            servo.table.changes = self._changes
            self._servos.append(servo)
            self._layers = None
            self._batches.clear()

    def _configure(self, servo: SimServo) -> None:
        """A servo whose Baud Rate (or Protocol Type) was not given follows the bus."""
        spec = servo.spec
        if not servo.baud_given:
            value = spec.baud_value(self.baudrate)
            if abs(spec.baud_rate(value) - self.baudrate) > 0.03 * self.baudrate:
                raise SimError(f"{spec.name} cannot run at {self.baudrate} bps")
            servo.table.set("baud_rate", value)
        if spec.protocol == 2.0 and "protocol_type" not in servo.initial:
            if self.protocol == 1.0 and spec.by_name["protocol_type"].lo != 1:
                raise SimError(f"{spec.name} does not speak Protocol 1.0")
            servo.table.set("protocol_type", int(self.protocol))

    def remove(self, which: int | SimServo) -> SimServo:
        """Unplug a servo (by ID, or itself where two share one) and return it."""
        with self.lock:
            servo = which if isinstance(which, SimServo) else self.servo(which)
            if not any(other is servo for other in self._servos):
                raise SimError(f"servo ID {servo.id} is not on the bus")
            self._servos.remove(servo)
            self._layers = None
            self._batches.clear()
            servo.detach()
            servo.table.changes = [0]
            return servo

    # ---- time -----------------------------------------------------------------------

    @property
    def virtual(self) -> bool:
        return self._clock is None

    def now(self) -> float:
        """Sim time, seconds."""
        return self._now if self._clock is None else self._clock()

    def advance(self, dt: float) -> None:
        """Let dt seconds pass on the virtual clock."""
        if self._clock is not None:
            raise SimError("advance() needs the virtual clock; this bus runs on another")
        if dt < 0:
            raise SimError(f"cannot advance by a negative time ({dt} s)")
        with self.lock:
            self._now += dt

    def jump_to(self, t: float) -> None:
        """Virtual clock: move forward to time t (s), never back."""
        with self.lock:
            if self._clock is None and t > self._now:
                self._now = t

    # ---- the host's end of the wire -------------------------------------------------

    def transmit(self, data: bytes, baudrate: float) -> None:
        """Bytes from the host at `baudrate` (bps); servos act on every whole packet."""
        with self.lock:
            byte_time = 10.0 / baudrate
            if self._inbox and self.now() - self._last_byte > GAP_S:
                self._inbox.clear()  # the servos' inter-byte timeout: a partial packet goes
            if self._clock is None:
                self._now += len(data) * byte_time
            self._last_byte = now = self.now()
            faults = self.faults
            self._inbox += faults.mangle(bytes(data)) if faults.corrupt else data
            drawn = faults.loss or faults.corrupt or faults.delay_jitter
            self._batches.byte_time = 0.0 if drawn else byte_time
            while self._inbox and (frame := self._take_frame()) is not None:
                if not faults.loss or not faults.lost():
                    self._schedule(self._handle(*frame, baudrate, now), byte_time, now)

    def _take_frame(self) -> tuple[float, bytes] | None:
        buf = self._inbox
        size = len(buf)
        # One whole Protocol 2.0 packet, as a host writes it: the loop's path, at once
        whole = 10 <= size <= 7 + MAX_LENGTH2 and buf.startswith(HEADER2)
        if whole and size == 7 + (buf[5] | buf[6] << 8) and _unstuffed_header(buf, size) < 0:
            frame = bytes(buf)
            buf.clear()
            return 2.0, frame
        while True:
            start = buf.find(b"\xff\xff")
            if start < 0:
                del buf[: max(0, len(buf) - 1)]
                return None
            del buf[:start]
            if len(buf) < 4:
                return None
            if buf[2] == 0xFD and buf[3] == 0x00:
                if len(buf) < 7:
                    return None
                length = buf[5] | buf[6] << 8
                protocol, total = 2.0, 7 + length
                if not 3 <= length <= MAX_LENGTH2:
                    del buf[0]
                    continue
            else:
                protocol, total = 1.0, buf[3] + 4
                if buf[2] == 0xFF or buf[3] < 2:
                    del buf[0]
                    continue
            if len(buf) < total:
                return None
            inner = _unstuffed_header(buf, total) if protocol == 2.0 else -1
            if inner > 0:
                del buf[:inner]  # a receiver takes an unstuffed FF FF FD for a new packet
                continue
            frame = bytes(buf[:total])
            del buf[:total]
            return protocol, frame

    def _listeners(self, protocol: float, baudrate: float, now: float) -> list[dict[int, SimServo]]:
        """The servos that hear this packet, by ID: one dict per layer, so that servos
        that share an ID (an ID item rewritten) each act on it."""
        tuned = self._tuned_in(protocol, baudrate)
        if now >= self._layers[3]:  # every one of them hears, until a table changes
            return self._layers[2]
        for servo in tuned:  # (a loop, not all() over a generator: every packet's)
            if not servo.hears(now):
                return _layered([servo for servo in tuned if servo.hears(now)])
        return self._layers[2]

    def _tuned_in(self, protocol: float, baudrate: float) -> list[SimServo]:
        """The servos set to this protocol and baud rate (3 % tolerance), cached until
        a servo's control table changes (ID, Baud Rate and Protocol Type are items),
        with when they all hear (SimServo.hears: booted, and no fault injected;
        injecting, recovering and rebooting change the table too), or inf."""
        key = (protocol, baudrate, self._changes[0])
        if self._layers is None or self._layers[0] != key:
            tuned = [
                servo
                for servo in self._servos
                if servo.settings.protocol == protocol
                and abs(servo.settings.baudrate - baudrate) <= 0.03 * servo.settings.baudrate
            ]
            quiet = not any(servo.faults for servo in tuned)
            heard_from = max((s.booting_until for s in tuned), default=-math.inf)
            self._layers = (key, tuned, _layered(tuned), heard_from if quiet else math.inf)
        return self._layers[1]

    def _handle(self, protocol: float, frame: bytes, baudrate: float, now: float) -> list[Reply]:
        layers = self._listeners(protocol, baudrate, now)
        if len(layers) == 1:
            # Batches while every tuned-in servo hears (the layers then stand, cached)
            batches = self._batches if self.compiled and layers is self._layers[2] else None
            return self._dispatch(protocol, frame, layers[0], now, batches)
        replies = [r for layer in layers for r in self._dispatch(protocol, frame, layer, now)]
        return _collide(replies) if len(layers) > 1 else replies

    @staticmethod
    def _dispatch(
        protocol: float,
        frame: bytes,
        listeners: dict,
        now: float,
        batches: SyncBatches | None = None,
    ) -> list[Reply]:
        if protocol == 2.0:
            if crc16(frame[:-2]) != (frame[-2] | frame[-1] << 8):
                return crc_error2(frame[4], listeners)
            try:
                return dispatch2(decode2(frame, verified=True), listeners, now, batches)
            except ProtocolError:
                return []
        if checksum1(frame[2:-1]) != frame[-1]:
            return checksum_error1(frame[2], listeners)
        return dispatch1(decode1(frame), listeners, now)

    def _schedule(self, replies: list[Reply], byte_time: float, now: float) -> None:
        t = now
        faults = self.faults
        if not (faults.loss or faults.corrupt or faults.delay_jitter):
            for reply in replies:  # the same arithmetic as below, without fault draws
                t = t + reply.servo.return_delay + len(reply.frame) * byte_time
                self._flight.append((t, reply.frame))
            return
        for reply in replies:
            start = t + reply.servo.return_delay + self.faults.jitter()
            t = start + len(reply.frame) * byte_time
            if not self.faults.lost():
                self._flight.append((t, self.faults.mangle(reply.frame)))

    def _land(self) -> None:
        now = self.now()
        while self._flight and self._flight[0][0] <= now:
            self._arrived += self._flight.popleft()[1]

    def receive_by(self, size: int, deadline: float) -> bytes:
        """Up to `size` bytes, as `receive`; on the virtual clock, a host that finds
        nothing waits (the clock jumps) for the next status packet if it lands by
        `deadline` (s)."""
        with self.lock:
            flight, arrived = self._flight, self._arrived
            # _land and now(), inline: the SDK reads each status packet in two calls. Bytes
            # landing later would go after those at hand: they can wait for a short read.
            if flight and len(arrived) < size:
                clock, first = self._clock, flight[0][0]
                now = self._now if clock is None else clock()
                if not arrived and clock is None and now < first <= deadline:
                    now = self._now = first
                while flight and flight[0][0] <= now:
                    arrived += flight.popleft()[1]
            if size >= len(arrived):  # the rest of a status packet, as the SDK reads it
                data = bytes(arrived)
                arrived.clear()
                return data
            data = bytes(arrived[:size])
            del arrived[:size]
            return data

    def wait_out(self, deadline: float) -> None:
        """Virtual clock: a host that finds nothing and expects nothing by `deadline`
        (s) has waited until just after it."""
        with self.lock:
            if self._clock is not None:
                return
            self._land()
            if self._arrived:
                return
            if not self._flight or self._flight[0][0] > deadline:
                self._now = max(self._now, deadline + WAIT_EPSILON_S)

    def receive(self, size: int) -> bytes:
        """Up to `size` bytes that have reached the host by now."""
        with self.lock:
            self._land()
            data = bytes(self._arrived[:size])
            del self._arrived[:size]
            return data

    @property
    def in_waiting(self) -> int:
        with self.lock:
            self._land()
            return len(self._arrived)

    def next_arrival(self) -> float | None:
        """When the next status packet still on the wire will have arrived (s)."""
        with self.lock:
            return self._flight[0][0] if self._flight else None

    def discard_input(self) -> None:
        """The host flushes its receive buffer (bytes still on the wire stay there)."""
        with self.lock:
            self._land()
            self._arrived.clear()

    # ---- seams ----------------------------------------------------------------------

    def port_handler(self, port_name: str = "sim"):  # -> dynamixel_sdk.PortHandler
        """A dynamixel_sdk PortHandler wired to this bus in-process (see sim.port)."""
        from .port import SimPortHandler

        return SimPortHandler(self, port_name)

    def serve_pty(self) -> AbstractContextManager[str]:
        """Serve the bus on a pseudo-terminal; the context yields its device path."""
        from .port import serve_pty

        return serve_pty(self)


def _layered(servos: list[SimServo]) -> list[dict[int, SimServo]]:
    """Servos by ID, one dict per layer: a second servo on an ID opens a new layer."""
    layers: list[dict[int, SimServo]] = []
    for servo in servos:
        sid = servo.id
        for layer in layers:
            if sid not in layer:
                layer[sid] = servo
                break
        else:
            layers.append({sid: servo})
    return layers


def _collide(replies: list[Reply]) -> list[Reply]:
    """Servos that share an ID answer in the same slot: their status packets overlap
    on the wire, and the host receives one garbled packet. Two servos' UART clocks
    never agree to the bit, so even identical packets do not line up: the second
    is ANDed in one bit late, as two drivers pulling one line low would leave it."""
    by_id: dict[int, Reply] = {}
    for reply in replies:
        first = by_id.get(reply.servo.id)
        if first is None:
            by_id[reply.servo.id] = reply
            continue
        size = max(len(first.frame), len(reply.frame))
        a, b = first.frame.ljust(size, b"\xff"), reply.frame.ljust(size, b"\xff")
        late = bytes(((y << 1) | 1) & 0xFF for y in b)
        by_id[reply.servo.id] = Reply(
            first.servo, bytes(x & y for x, y in zip(a, late, strict=True))
        )
    return list(by_id.values())
