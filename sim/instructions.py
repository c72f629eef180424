"""What each instruction packet does on the bus, and which servos answer it.

`dispatch2` / `dispatch1` take one decoded instruction packet and the servos
that hear it (right protocol, right baud rate, powered) and return the status
packets, in the order they go on the wire. Replies follow the e-Manual:
broadcast (ID 0xFE) gets replies only to ping, sync read and bulk read (and
their fast forms); Status Return Level 0 answers only ping, 1 also reads.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

from . import sync_kernel as kernel
from .protocol import BROADCAST, HEADER2, STATUS, Packet, crc16, encode1, status2, stuff
from .refusals import Refusal
from .servo import SimServo
from .sync_batch import SyncBatch, SyncBatches, fast_read_parts, read_positions, write_goals

PING, READ, WRITE, REG_WRITE, ACTION, RESET, REBOOT, CLEAR = 1, 2, 3, 4, 5, 6, 8, 0x10
SYNC_READ, SYNC_WRITE, FAST_SYNC_READ = 0x82, 0x83, 0x8A
BULK_READ, BULK_WRITE, FAST_BULK_READ = 0x92, 0x93, 0x9A
READS = frozenset({READ, SYNC_READ, FAST_SYNC_READ, BULK_READ, FAST_BULK_READ})
CLEAR_MULTI_TURN = bytes([0x01, 0x44, 0x58, 0x4C, 0x22])


class Reply(NamedTuple):
    """One status packet (bytes on the wire) and the servo that sends it first."""

    servo: SimServo
    frame: bytes


Servos = dict[int, SimServo]


def _word(data: bytes, at: int) -> int:
    return data[at] | data[at + 1] << 8


def _answers(servo: SimServo, instruction: int) -> bool:
    level = servo.status_return_level
    return instruction == PING or level == 2 or (level == 1 and instruction in READS)


def _status2(
    servo: SimServo, refusal: Refusal | None, params: bytes = b"", id_: int | None = None
) -> bytes:
    """The servo's status packet, from its ID or from `id_` (the one it had when the
    instruction came: a write to the ID item answers from the old ID)."""
    return status2(servo.id if id_ is None else id_, servo.error_byte(refusal), params)


def _status1(
    servo: SimServo, refusal: Refusal | None, params: bytes = b"", id_: int | None = None
) -> bytes:
    sid = servo.id if id_ is None else id_
    return encode1(Packet(sid, STATUS, params, servo.error_byte(refusal)))


# ---- Protocol 2.0 ---------------------------------------------------------------------


def dispatch2(
    packet: Packet, servos: Servos, now: float, batches: SyncBatches | None = None
) -> list[Reply]:
    """Carry out one Protocol 2.0 instruction; the status packets it earns. Every
    servo that hears a broadcast restarts its Bus Watchdog; only those it acts on
    are brought up to `now` (the rest catch up when next observed). batches: the
    bus's sim.sync_batch, for sync packets of the compiled path (None: none)."""
    if packet.id == BROADCAST:
        handler = _BROADCAST2.get(packet.instruction)
        if handler in _HEAR_THEMSELVES:
            return handler(packet, servos, now, batches)
        for servo in servos.values():
            servo.heard(now)
        return handler(packet, servos, now) if handler else []
    servo = servos.get(packet.id)
    if servo is None:
        return []
    servo.touch(now)
    handler = _UNICAST2.get(packet.instruction)
    if handler is None:
        refusal, params, after = Refusal.INSTRUCTION, b"", None
    else:
        refusal, params, after = handler(servo, packet.params, now)
    replies = []
    if _answers(servo, packet.instruction):
        replies.append(Reply(servo, _status2(servo, refusal, params, packet.id)))
    if after is not None:
        after()
    return replies


Outcome = tuple[Refusal | None, bytes, Callable[[], None] | None]


def _ping2(servo: SimServo, params: bytes, now: float) -> Outcome:
    return None, servo.ping_params(), None


def _read2(servo: SimServo, params: bytes, now: float) -> Outcome:
    if len(params) != 4:
        return Refusal.DATA_LENGTH, b"", None
    refusal, data = servo.read_request(_word(params, 0), _word(params, 2))
    return refusal, data, None


def _write2(servo: SimServo, params: bytes, now: float) -> Outcome:
    if len(params) < 3:
        return Refusal.DATA_LENGTH, b"", None
    return servo.write_request(_word(params, 0), params[2:], now), b"", None


def _reg_write2(servo: SimServo, params: bytes, now: float) -> Outcome:
    if len(params) < 3:
        return Refusal.DATA_LENGTH, b"", None
    return servo.reg_write(_word(params, 0), params[2:]), b"", None


def _action2(servo: SimServo, params: bytes, now: float) -> Outcome:
    return servo.action(now), b"", None


def _reset2(servo: SimServo, params: bytes, now: float) -> Outcome:
    option = params[0] if params else 0xFF
    if option not in (0x01, 0x02, 0xFF):
        return Refusal.DATA_RANGE, b"", None
    return None, b"", lambda: servo.factory_reset(option, now)


def _reboot2(servo: SimServo, params: bytes, now: float) -> Outcome:
    return None, b"", lambda: servo.reboot(now)


def _clear2(servo: SimServo, params: bytes, now: float) -> Outcome:
    if params != CLEAR_MULTI_TURN:
        return Refusal.DATA_RANGE, b"", None
    return servo.clear_multi_turn(), b"", None


_UNICAST2 = {
    PING: _ping2,
    READ: _read2,
    WRITE: _write2,
    REG_WRITE: _reg_write2,
    ACTION: _action2,
    RESET: _reset2,
    REBOOT: _reboot2,
    CLEAR: _clear2,
}


def _broadcast_ping(packet: Packet, servos: Servos, now: float) -> list[Reply]:
    for servo in servos.values():
        servo.update(now)
    return [Reply(s, _status2(s, None, s.ping_params())) for _, s in sorted(servos.items())]


def _broadcast_each(packet: Packet, servos: Servos, now: float) -> list[Reply]:
    """Write, reg write, action, reboot, factory reset to everyone; nobody answers."""
    for servo in servos.values():
        servo.update(now)
        handler = _UNICAST2[packet.instruction]
        _, _, after = handler(servo, packet.params, now)
        if after is not None:
            after()
    return []


def _sync_targets(params: bytes) -> tuple[int, int, bytes]:
    return _word(params, 0), _word(params, 2), params[4:]


def _read_each(
    targets: list[tuple[int, int, int]], servos: Servos, inst: int, now: float
) -> list[Reply]:
    """Sync and bulk read: each listed servo answers in turn with its own status packet."""
    replies = []
    for id_, address, length in targets:
        servo = servos.get(id_)
        if servo is None:
            continue
        framed = servo.kernel_read(address, length, now)
        if framed > 0:  # (tuple.__new__: a NamedTuple's own is a Python call, per servo)
            replies.append(tuple.__new__(Reply, (servo, bytes(servo.kernel_frame))))
            continue
        if framed < 0:  # brought up to now, Present Position published: framed here
            refusal, data = servo.read_request(address, length)
            replies.append(Reply(servo, status2(id_, servo.error_byte(refusal), data)))
            continue
        # A sync read leaves hearing to each servo; a bulk read's servos have all heard
        # it already, and hearing it twice changes nothing.
        servo.heard(now)
        level = servo.update(now).status_return_level
        if level == 2 or level == 1:  # (the reads' rule in _answers)
            refusal, data = servo.read_request(address, length)
            replies.append(Reply(servo, status2(id_, servo.error_byte(refusal), data)))
    return replies


def _hear_the_rest(servos: Servos, heard: bytes, now: float) -> None:
    """Every listener not named in `heard` (IDs) hears the broadcast (dispatch2's loop,
    which sync read and write leave to themselves: sim.sync_kernel hears the
    servos it takes)."""
    if not servos.keys() <= set(heard):
        for id_, servo in servos.items():
            if id_ not in heard:
                servo.heard(now)


def _sync_read(
    packet: Packet, servos: Servos, now: float, batches: SyncBatches | None
) -> list[Reply]:
    if len(packet.params) < 5:
        _hear_the_rest(servos, b"", now)
        return []
    address, length, ids = _sync_targets(packet.params)
    batch = batches.get(servos, ids, address, length, False) if batches else None
    if batch is None:
        replies = _read_each([(id_, address, length) for id_ in ids], servos, SYNC_READ, now)
    else:
        replies = _read_batch(batches, batch, ids, servos, now)
    if batch is None or not batch.names_all:
        _hear_the_rest(servos, ids, now)
    return replies


def _read_batch(
    batches: SyncBatches, batch: SyncBatch, ids: bytes, servos: Servos, now: float
) -> list[Reply]:
    """_read_each, the kernel's targets in one call: the rest (the kernel stops at
    each, having changed nothing or only brought the servo up to now, which
    _read_each's second kernel call leaves as it is) by _read_each. Where the
    kernel frames them all, and no faults are drawn, their status packets go
    straight on the wire (batches.flight), as SimBus._schedule would put them."""
    stop, _ = read_positions(batch, now, 0, batches.byte_time)
    n = len(ids)
    if stop == n and batches.byte_time and batch.complete:  # each target framed
        blob, ends = bytes(batch.frames), batch.ends.tolist()
        starts = [0, *ends[:-1]]
        times = batch.wire[1 + n :].tolist()
        batches.flight.extend([(t, blob[a:b]) for t, a, b in zip(times, starts, ends, strict=True)])
        return []
    replies: list[Reply] = []
    start, view = 0, batch.view
    while True:
        ends = batch.ends.tolist()
        at = ends[start - 1] if start else 0
        for servo, end in zip(batch.servos[start:stop], ends[start:stop], strict=True):
            if end > at:  # (tuple.__new__: a NamedTuple's own is a Python call, per servo)
                replies.append(tuple.__new__(Reply, (servo, bytes(view[at:end]))))
                at = end
        if stop >= n:
            return replies
        target = (ids[stop], batch.address, batch.length)
        replies += _read_each([target], servos, SYNC_READ, now)
        start = stop + 1
        stop, _ = read_positions(batch, now, start, 0.0)


def _sync_write(
    packet: Packet, servos: Servos, now: float, batches: SyncBatches | None
) -> list[Reply]:
    if len(packet.params) < 4:
        _hear_the_rest(servos, b"", now)
        return []
    address, length, body = _sync_targets(packet.params)
    stride = length + 1
    if length == 0 or len(body) % stride:
        _hear_the_rest(servos, b"", now)
        return []  # data length error; a broadcast has no one to tell
    ids = body[::stride]
    # (the kernel's goals are 4 bytes, a target every 5: _write_batch's stride)
    batch = batches.get(servos, ids, address, length, True) if batches and length == 4 else None
    if batch is None:
        for at in range(0, len(body), stride):
            _write_one(servos.get(body[at]), address, length, body, at + 1, now)
    else:
        _write_batch(batch, body, now)
    if batch is None or not batch.names_all:
        _hear_the_rest(servos, ids, now)
    return []


def _write_one(
    servo: SimServo | None, address: int, length: int, body: bytes, at: int, now: float
) -> None:
    """One servo's part of a sync write, body[at:at + length]."""
    if servo is not None and not servo.kernel_write(address, length, body, at, now):
        servo.heard(now)
        servo.update(now)
        servo.write_request(address, body[at : at + length], now)


def _write_batch(batch: SyncBatch, body: bytes, now: float) -> None:
    """_write_one of each target, the kernel's in one call: the rest (where the
    kernel stops, having changed nothing) by _write_one."""
    n = len(batch.servos)
    stop, done = write_goals(batch, body, now, 0)
    if stop == n and done == n and batch.complete:  # every goal, in one call
        for log, goal in zip(batch.logs, batch.goals.tolist(), strict=True):
            log((now, goal))
        return
    while stop < n:
        _write_one(batch.servos[stop], batch.address, 4, body, 5 * stop + 1, now)
        stop, _ = write_goals(batch, body, now, stop + 1)
    codes, goals = batch.codes.tolist(), batch.goals.tolist()
    for servo, code, goal in zip(batch.servos, codes, goals, strict=True):
        if code == kernel.DONE:
            servo.received.append((now, goal))


def _bulk_targets(params: bytes) -> list[tuple[int, int, int]]:
    return [
        (params[at], _word(params, at + 1), _word(params, at + 3))
        for at in range(0, len(params) - 4, 5)
    ]


def _bulk_read(packet: Packet, servos: Servos, now: float) -> list[Reply]:
    return _read_each(_bulk_targets(packet.params), servos, BULK_READ, now)


def _bulk_write(packet: Packet, servos: Servos, now: float) -> list[Reply]:
    params, at = packet.params, 0
    while at + 5 <= len(params):
        id_, address, length = params[at], _word(params, at + 1), _word(params, at + 3)
        data = params[at + 5 : at + 5 + length]
        servo = servos.get(id_)
        if servo is not None and len(data) == length:
            servo.update(now)
            servo.write_request(address, data, now)
        at += 5 + length
    return []


def _fast_chain(
    targets: list[tuple[int, int, int]],
    servos: Servos,
    now: float,
    batch: SyncBatch | None = None,
) -> tuple[list[Reply], int]:
    """One status packet from the whole chain: ERR ID DATA CRC per servo, each CRC
    over the packet so far. The first servo declares the length for all; the chain
    stops at the first servo that does not answer, so the packet then comes up short.
    Each servo's part is sim.sync_kernel's where it applies (a batch's in one call, up
    to a servo it stops at, which a second kernel call finds as the batch left it),
    else framed here. The reply, and how many targets the chain reached (each of
    them has heard it)."""
    declared = 1 + sum(length + 4 for _, _, length in targets)
    if declared > 0xFFFF:  # a reply no length field can declare: a broadcast stays silent
        for reached, (id_, address, length) in enumerate(targets):
            if (servo := servos.get(id_)) is None or not _fast_capable(servo, now):
                return [], reached
            servo.read_request(address, length)
        return [], len(targets)
    frame = bytearray(HEADER2 + bytes([BROADCAST, declared & 0xFF, declared >> 8, STATUS]))
    frame += bytes(declared + declared // 2)  # room for the parts, stuffed or not
    at, crc, first, reached = 8, crc16(bytes(frame[:8])), None, 0
    k, n = 0, len(targets)
    while k < n:
        if batch is not None:
            stop, at, crc, _ = fast_read_parts(batch, now, frame, at, crc, k)
            if stop > k:
                first, reached = first or batch.servos[k], reached + stop - k
            if stop == n:
                break
            k = stop
        id_, address, length = targets[k]
        servo = servos.get(id_)
        if servo is None:
            break
        end, crc = servo.kernel_fast_read(address, length, now, frame, at, crc)
        if end == -2 and not _fast_capable(servo, now):
            reached += 1
            break
        if end < 0:
            refusal, data = servo.read_request(address, length)
            part = stuff(bytes([servo.error_byte(refusal), servo.id]) + data)
            crc = crc16(part, crc)
            part += bytes([crc & 0xFF, crc >> 8])
            frame[at : at + len(part)] = part
            end, crc = at + len(part), crc16(part[-2:], crc)
        at, first, reached = end, first or servo, reached + 1
        k += 1
    return ([] if first is None else [Reply(first, bytes(frame[:at]))]), reached


def _fast_capable(servo: SimServo, now: float) -> bool:
    """Heard and brought up to `now`: whether the servo takes part in a fast read."""
    servo.heard(now)
    if servo.table.value("firmware_version") < servo.spec.fast_read_firmware:
        return False
    servo.update(now)
    return _answers(servo, FAST_SYNC_READ)


def _fast_sync_read(
    packet: Packet, servos: Servos, now: float, batches: SyncBatches | None
) -> list[Reply]:
    if len(packet.params) < 5:
        _hear_the_rest(servos, b"", now)
        return []
    address, length, ids = _sync_targets(packet.params)
    targets = [(id_, address, length) for id_ in ids]
    batch = batches.get(servos, ids, address, length, False) if batches else None
    replies, reached = _fast_chain(targets, servos, now, batch)
    if batch is None or not batch.names_all or reached < len(ids):
        _hear_the_rest(servos, ids[:reached], now)
    return replies


def _fast_bulk_read(packet: Packet, servos: Servos, now: float) -> list[Reply]:
    return _fast_chain(_bulk_targets(packet.params), servos, now)[0]


_BROADCAST2: dict[int, Callable[..., list[Reply]]] = {  # (_HEAR_THEMSELVES take batches)
    PING: _broadcast_ping,
    WRITE: _broadcast_each,
    REG_WRITE: _broadcast_each,
    ACTION: _broadcast_each,
    RESET: _broadcast_each,
    REBOOT: _broadcast_each,
    SYNC_READ: _sync_read,
    SYNC_WRITE: _sync_write,
    FAST_SYNC_READ: _fast_sync_read,
    BULK_READ: _bulk_read,
    BULK_WRITE: _bulk_write,
    FAST_BULK_READ: _fast_bulk_read,
}
_HEAR_THEMSELVES = frozenset({_sync_read, _sync_write, _fast_sync_read})


def crc_error2(packet_id: int, servos: Servos) -> list[Reply]:
    """A unicast packet with a bad CRC: the addressed servo says so (if it answers all)."""
    servo = servos.get(packet_id)
    if servo is None or servo.status_return_level < 2:
        return []
    return [Reply(servo, _status2(servo, Refusal.CRC))]


# ---- Protocol 1.0 ---------------------------------------------------------------------


def dispatch1(packet: Packet, servos: Servos, now: float) -> list[Reply]:
    """Carry out one Protocol 1.0 instruction; the status packets it earns."""
    for servo in servos.values() if packet.id == BROADCAST else [servos.get(packet.id)]:
        if servo is not None:
            servo.touch(now)
    inst, params = packet.instruction, packet.params
    if packet.id == BROADCAST:
        if inst == SYNC_WRITE and len(params) >= 2:
            _sync_write1(params, servos, now)
        elif inst == BULK_READ:
            return _bulk_read1(params, servos)
        elif inst in (WRITE, REG_WRITE, ACTION, RESET):
            for servo in servos.values():
                _unicast1(servo, inst, params, now)
        return []
    servo = servos.get(packet.id)
    if servo is None:
        return []
    refusal, data, after = _unicast1(servo, inst, params, now)
    replies = []
    if _answers(servo, inst):
        replies.append(Reply(servo, _status1(servo, refusal, data, packet.id)))
    if after is not None:
        after()
    return replies


def _unicast1(servo: SimServo, inst: int, params: bytes, now: float) -> Outcome:
    if inst == PING:
        return None, b"", None
    if inst == READ:
        if len(params) != 2:
            return Refusal.DATA_LENGTH, b"", None
        refusal, data = servo.read_request(params[0], params[1])
        return refusal, data, None
    if inst in (WRITE, REG_WRITE) and len(params) < 2:
        return Refusal.DATA_LENGTH, b"", None
    if inst == WRITE:
        return servo.write_request(params[0], params[1:], now), b"", None
    if inst == REG_WRITE:
        return servo.reg_write(params[0], params[1:]), b"", None
    if inst == ACTION:
        return servo.action(now), b"", None
    if inst == RESET:
        return None, b"", lambda: servo.factory_reset(0xFF, now)
    return Refusal.INSTRUCTION, b"", None


def _sync_write1(params: bytes, servos: Servos, now: float) -> None:
    address, length, body = params[0], params[1], params[2:]
    stride = length + 1
    if length == 0 or len(body) % stride:
        return
    for at in range(0, len(body), stride):
        servo = servos.get(body[at])
        if servo is not None:
            servo.write_request(address, body[at + 1 : at + stride], now)


def _bulk_read1(params: bytes, servos: Servos) -> list[Reply]:
    """MX bulk read: 0x00, then LEN ID ADDR per servo; an AX does not know it."""
    replies = []
    for at in range(1, len(params) - 2, 3):
        length, id_, address = params[at], params[at + 1], params[at + 2]
        servo = servos.get(id_)
        if servo is None or servo.model.startswith("AX") or not _answers(servo, BULK_READ):
            break  # the next servo waits for this one's status packet, which never comes
        refusal, data = servo.read_request(address, length)
        replies.append(Reply(servo, _status1(servo, refusal, data)))
    return replies


def checksum_error1(packet_id: int, servos: Servos) -> list[Reply]:
    """A Protocol 1.0 packet with a bad checksum: the addressed servo reports it."""
    servo = servos.get(packet_id)
    if servo is None or servo.status_return_level < 2:
        return []
    return [Reply(servo, _status1(servo, Refusal.CRC))]
