"""A sync packet's servos, their sim.sync_kernel arrays side by side: one kernel call
a packet where there was one a servo.

sim.instructions asks SyncBatches for the batch of a Sync Write of Goal Position,
or of a Sync Read or Fast Sync Read of Present Position. The kernel takes the
targets in the packet's order and stops at the first it does not take (a servo
off its plain path, or one the packet would take off it); sim.instructions
carries that one through servo by servo, and the kernel goes on after it.

A batch holds each servo's kernel arguments (SimServo.kernel_now) as it found
them, and the kernel reaches their arrays by their addresses: the batch keeps
the arrays alive, and it stands only while the bus's listeners are the dict it
was made for. The bus makes that dict afresh whenever a control table's version
moves, and a servo's kernel arguments change only with its version (an item
other than Goal Position, an injected fault, a load, a supply voltage, a
reboot). The packet that makes a batch goes servo by servo; the addresses are
taken on the next, so that a packet shape seen once costs nothing more.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from . import sync_kernel as kernel
from .servo import SimServo

MAX_BATCHES = 8  # batches kept per bus (one per packet shape a host sends)


class SyncBatch:
    """The servos of one packet shape (IDs, address, length, a write or a read),
    with the kernel arguments each had when the batch was made."""

    def __init__(self, listeners: dict[int, SimServo], ids: bytes, address: int, length: int,
                 goal: bool) -> None:  # fmt: skip
        self.listeners, self.address, self.length, self.goal = listeners, address, length, goal
        self.servos = [listeners.get(id_) for id_ in ids]
        self.kernels = [servo.kernel_now() for servo in self.servos if servo is not None]
        self.complete = None not in self.servos  # every target is a servo on the bus
        # Each target's log of goals (SimServo.received), where the batch is complete
        self.logs = [s.received.append for s in self.servos] if self.complete else None
        self.names_all = listeners.keys() <= set(ids)  # every listener is a target
        self.addresses: np.ndarray | None = None  # (target, sync_kernel.DRIVE_AT...)
        n = len(ids)
        self.kinds = np.full(n, kernel.ABSENT)
        self.codes, self.goals = np.zeros(n, np.int64), np.zeros(n, np.int64)
        self.ends = np.zeros(n, np.int64)
        self.wire = np.zeros(1 + 2 * n)  # (sync_kernel.read_positions's)
        self.frames = bytearray(n * (11 + length))  # status packets, one after another
        self.view = memoryview(self.frames)

    def stands(self, listeners: dict[int, SimServo]) -> bool:
        """Whether the batch still holds for a packet heard by `listeners`: the bus
        makes its listeners' dicts afresh whenever a control table's version moves,
        and a servo's kernel arguments change only with its version."""
        return listeners is self.listeners

    def build(self) -> None:
        """The kernel's table of the targets' array addresses, and which target each
        row is (the arrays stay alive in self.kernels)."""
        addresses = np.zeros((len(self.servos), 5), np.intp)
        kernels = iter(self.kernels)
        for k, servo in enumerate(self.servos):
            if servo is None:
                continue
            _, read_args, write_args = next(kernels)
            args = write_args if self.goal else read_args
            if args is None or _kernel_item(servo, self.goal) != (self.address, self.length):
                self.kinds[k] = kernel.OFF_PATH
                continue
            self.kinds[k] = kernel.TAKE
            self.wire[1 + k] = servo.return_delay
            drive, clock, params, table = args
            addresses[k] = (
                drive.ctypes.data, clock.ctypes.data, params.ctypes.data,
                table.ctypes.data, table.size,
            )  # fmt: skip
        self.addresses = addresses


class SyncBatches:
    """A bus's batches by packet shape, and the wire their status packets go on:
    `flight`, the bus's (arrival time (s), bytes) queue; `byte_time`, the host's
    (s) for the packet at hand, or 0.0 while faults are injected (the bus's own
    schedule then draws them, status packet by status packet)."""

    def __init__(self, flight: deque[tuple[float, bytes]]) -> None:
        self._by_shape: dict[tuple, SyncBatch] = {}
        self.flight = flight
        self.byte_time = 0.0

    def clear(self) -> None:
        self._by_shape.clear()

    def get(
        self, listeners: dict[int, SimServo], ids: bytes, address: int, length: int, goal: bool
    ) -> SyncBatch | None:
        """The standing batch of this packet, or None (the Python path, this once)."""
        shape = (ids, address, length, goal)
        batch = self._by_shape.get(shape)
        if batch is not None and batch.stands(listeners):
            if batch.addresses is None:
                batch.build()
            return batch
        if len(set(ids)) != len(ids):
            return None  # a servo twice in one packet: its second part must see its first
        servos = [servo for servo in map(listeners.get, ids) if servo is not None]
        if not any(_kernel_item(servo, goal) == (address, length) for servo in servos):
            return None  # not the kernel's item (a state read): nothing to batch
        if len(self._by_shape) >= MAX_BATCHES:  # the oldest shape goes
            del self._by_shape[next(iter(self._by_shape))]
        self._by_shape[shape] = SyncBatch(listeners, ids, address, length, goal)
        return None


def _kernel_item(servo: SimServo, goal: bool) -> tuple[int, int]:
    """(address, size) of the item sim.sync_kernel writes (Goal Position) or reads
    (Present Position) on this servo."""
    item = servo.goal_item if goal else servo.position_item
    return item.address, item.size


def write_goals(batch: SyncBatch, body: bytes, now: float, start: int) -> tuple[int, int]:
    """sim.sync_kernel.write_goals from target `start`: the target it stopped at, and
    how many goals it wrote."""
    return kernel.WRITE_GOALS(
        batch.addresses, batch.kinds, body, batch.address, now, start, batch.codes, batch.goals
    )


def read_positions(batch: SyncBatch, now: float, start: int, byte_time: float) -> tuple[int, int]:
    """sim.sync_kernel.read_positions from target `start`, into batch.frames, the arrival
    times into batch.wire (`byte_time`: the host's, s)."""
    batch.wire[0] = byte_time
    return kernel.READ_POSITIONS(
        batch.addresses, batch.kinds, batch.address, batch.length, now, batch.frames, batch.ends,
        start, batch.wire,
    )  # fmt: skip


def fast_read_parts(
    batch: SyncBatch, now: float, frame: bytearray, at: int, crc: int, start: int
) -> tuple[int, int, int, int]:
    """sim.sync_kernel.fast_read_parts from target `start`, into `frame` at `at`."""
    return kernel.FAST_READ_PARTS(
        batch.addresses, batch.kinds, batch.address, batch.length, now, frame, at, crc, start
    )
