"""One servo's part of a Sync Write of Goal Position, or of a Sync Read or Fast
Sync Read of Present Position, compiled: what SimServo.heard, update,
write_request and read_request do for a servo on the plain path, and its status
packet (or its part of the fast read's one packet), in one call per servo and
packet; and the same for every target of a packet in one call (write_goals,
read_positions, fast_read_parts: sim.sync_batch's), which reaches each servo's
arrays by their addresses.

The plain path is a Protocol 2.0 servo in a position mode, its profile
velocity-based or time-based (the limits then follow each goal's distance), no
injected fault, no external load and its supply within its voltage limits
(SimServo.kernel_write, kernel_read and kernel_fast_read decide, for
sim.instructions; a batch asks the same of each servo once). Along it the
Python path takes no branch but these, so the kernel gives the same state,
bytes and status packets; tests/sim/test_sync_kernel.py and test_sync_batch.py
check that it does. Where the packet would take the servo off it (its Bus
Watchdog running out, its temperature crossing its limit), the kernel changes
nothing and says so, and the Python path carries the servo through. A reply that
needs byte stuffing is left to Python to frame.

Arrays: drive, a Drive's state (sim.motion); clock, a SimServo's TIME,
TEMPERATURE, OVERLOAD and LAST_COMM; params, the P_* items (SimServo's, per
control-table version); table, the control table's bytes (SimServo.table_bytes,
a view of them); frame, room for a status packet.
"""

from __future__ import annotations

import math

import numpy as np
from numba import carray, njit, types
from numba.extending import intrinsic

from .motion import ACCEL, AMAX, TARGET, THETA, VELOCITY, VMAX, run_substeps

TIME, TEMPERATURE, OVERLOAD, LAST_COMM = range(4)  # a SimServo's clock state, by index
(
    P_TORQUE_ON, P_SIGN, P_OFFSET, P_TORQUE_LIMIT, P_INERTIA, P_TEMPERATURE_LIMIT,
    P_VMAX, P_AMAX, P_WATCHDOG, P_GOAL_LO, P_GOAL_HI, P_LIMIT_LO, P_LIMIT_HI,
    P_POSITION, P_ALERT, P_ID, P_AMBIENT, P_HEAT_RISE, P_HEAT_TAU,
    P_TIMED, P_TOTAL_MS, P_ACCEL_MS, P_VCAP, P_APHYS, P_FAST,
) = range(25)  # fmt: skip
PARAMS = 25
DONE, REFUSED, PYTHON = 0, 1, 2  # what a call did: all of it, all but the refused write, nothing


@njit(cache=True)
def _update(drive, clock, params, now):
    """SimServo.heard(now), then update(now), on the plain path; False (nothing
    changed) off it."""
    torque_on = params[P_TORQUE_ON] > 0.0
    watchdog = params[P_WATCHDOG]
    if watchdog > 0.0 and torque_on and clock[LAST_COMM] + watchdog * 0.02 < now:
        return False  # the watchdog trips on the way: the Python path stops the horn
    dt = now - clock[TIME]
    if dt <= 0.0:
        clock[LAST_COMM] = now
        return True
    theta, velocity, accel = drive[THETA], drive[VELOCITY], drive[ACCEL]
    load = 0.0
    moving = drive[THETA] != drive[TARGET] or drive[VELOCITY] != 0.0
    if torque_on and moving:
        limit = params[P_TORQUE_LIMIT]
        load = params[P_INERTIA] * drive[ACCEL]
        if not -limit <= load <= limit:
            load = max(-limit, min(limit, load))
        run_substeps(drive, dt)
    ambient = params[P_AMBIENT]
    temperature = clock[TEMPERATURE]
    if load != 0.0 or temperature != ambient:
        steady = ambient + params[P_HEAT_RISE] * load * load
        temperature = steady + (temperature - steady) * math.exp(-dt / params[P_HEAT_TAU])
        if abs(temperature - ambient) < 1e-3 and load == 0.0:
            temperature = ambient
    if temperature > params[P_TEMPERATURE_LIMIT]:
        # An overheating check, which the Python path makes (and may latch).
        drive[THETA], drive[VELOCITY], drive[ACCEL] = theta, velocity, accel
        return False
    clock[TEMPERATURE], clock[OVERLOAD], clock[TIME], clock[LAST_COMM] = temperature, 0.0, now, now
    return True


@njit(cache=True)
def write_goal(drive, clock, params, table, body, at, address, now):
    """heard(now) and update(now), then a write of Goal Position's 4 bytes body[at:at + 4]
    at `address`, planned. Returns (DONE, goal), (REFUSED, goal) for a goal outside the range or
    the position limits (the servo still brought up to now), or (PYTHON, 0)
    having changed nothing."""
    if not _update(drive, clock, params, now):
        return PYTHON, 0
    goal = body[at] | body[at + 1] << 8 | body[at + 2] << 16 | body[at + 3] << 24
    if goal >= 1 << 31:
        goal -= 1 << 32
    if not (params[P_GOAL_LO] <= goal <= params[P_GOAL_HI]):
        return REFUSED, goal
    if not (params[P_LIMIT_LO] <= goal <= params[P_LIMIT_HI]):
        return REFUSED, goal
    for k in range(4):
        table[address + k] = body[at + k]
    if params[P_TORQUE_ON] > 0.0:
        target = params[P_SIGN] * (goal - params[P_OFFSET])
        if params[P_TIMED] > 0.0:
            vmax, amax = _timed_limits(params, abs(target - drive[THETA]))
        else:
            vmax, amax = params[P_VMAX], params[P_AMAX]
        drive[TARGET], drive[VMAX], drive[AMAX] = target, vmax, amax
    return DONE, goal


@njit(cache=True)
def _timed_limits(params, distance):
    """sim.telemetry.time_based_limits, in its order of operations: the velocity
    (ticks/s) and acceleration (ticks/s²) limits that cover `distance` (ticks) in
    Profile Velocity ms, ramping for Profile Acceleration ms (at most half of it)."""
    total_ms, accel_ms = params[P_TOTAL_MS], params[P_ACCEL_MS]
    v_cap, a_phys = params[P_VCAP], params[P_APHYS]
    if total_ms == 0.0 or distance == 0.0:
        return v_cap, a_phys
    total, ramp = total_ms / 1000.0, min(accel_ms, total_ms / 2) / 1000.0
    if ramp == 0.0:
        return min(v_cap, distance / total), a_phys
    v = distance / (total - ramp)
    return min(v_cap, v), min(a_phys, v / ramp)


def _crc_table() -> np.ndarray:
    """The Protocol 2.0 CRC's (polynomial 0x8005) of each byte value, a byte at a time."""
    table = np.zeros(256, np.int64)
    for byte in range(256):
        crc = byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x8005) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
        table[byte] = crc
    return table


_CRC_TABLE = _crc_table()  # (a global array: numba compiles it in as a constant)


@njit(cache=True)
def _crc_on(crc, frame, start, stop):
    """The Protocol 2.0 CRC carried on from `crc` over frame[start:stop]."""
    for k in range(start, stop):
        crc = ((crc << 8) & 0xFFFF) ^ _CRC_TABLE[((crc >> 8) ^ frame[k]) & 0xFF]
    return crc


@njit(cache=True)
def _has_header(frame, start, stop):
    """Whether an FF FF FD starts in frame[start:stop - 2]: the part needs byte stuffing."""
    for k in range(start, stop - 2):
        if frame[k] == 0xFF and frame[k + 1] == 0xFF and frame[k + 2] == 0xFD:
            return True
    return False


@njit(cache=True)
def _publish_position(drive, params, table):
    value = np.rint(params[P_SIGN] * drive[THETA] + params[P_OFFSET])
    value = max(-2147483648.0, min(2147483647.0, value))
    raw = int(value) & 0xFFFFFFFF
    at = int(params[P_POSITION])
    for k in range(4):
        table[at + k] = (raw >> (8 * k)) & 0xFF


@njit(cache=True)
def fast_read_part(drive, clock, params, table, address, length, now, frame, at, crc):
    """heard(now) and update(now), Present Position published, then this servo's part
    of a Fast Sync Read's one status packet: ERR ID DATA at frame[at:], and the CRC
    of the packet so far after it (`crc`: the CRC of frame[:at]). Returns (where
    the packet ends now, the CRC of frame[:that]); (-1, crc) having published the
    position but left the part to Python (it needs byte stuffing, or frame has no
    room); (-2, crc) having changed nothing (off the plain path, or a servo whose
    firmware has no fast read)."""
    if params[P_FAST] == 0.0 or not _update(drive, clock, params, now):
        return -2, crc
    _publish_position(drive, params, table)
    end = at + 2 + length
    if end + 2 > len(frame):
        return -1, crc
    frame[at], frame[at + 1] = int(params[P_ALERT]), int(params[P_ID])
    for k in range(length):
        frame[at + 2 + k] = table[address + k]
    if _has_header(frame, at, end):
        return -1, crc
    crc = _crc_on(crc, frame, at, end)
    frame[end], frame[end + 1] = crc & 0xFF, crc >> 8
    return end + 2, _crc_on(crc, frame, end, end + 2)


@njit(cache=True)
def read_position(drive, clock, params, table, address, length, now, frame):
    """heard(now) and update(now), Present Position published at params[P_POSITION], then the status
    packet of a read of `length` bytes at `address` into `frame`. Returns its
    length; -1 having published it but left the packet to Python (it needs byte
    stuffing); 0 having changed nothing."""
    return _read_into(drive, clock, params, table, address, length, now, frame, 0)


@njit(cache=True)
def _read_into(drive, clock, params, table, address, length, now, frame, at):
    """read_position, its status packet framed at frame[at:]; returns where it ends
    (-1, 0: read_position's)."""
    if not _update(drive, clock, params, now):
        return 0
    _publish_position(drive, params, table)
    size = length + 4
    frame[at], frame[at + 1], frame[at + 2], frame[at + 3] = 0xFF, 0xFF, 0xFD, 0x00
    frame[at + 4], frame[at + 5], frame[at + 6] = int(params[P_ID]), size & 0xFF, size >> 8
    frame[at + 7], frame[at + 8] = 0x55, int(params[P_ALERT])
    for k in range(length):
        frame[at + 9 + k] = table[address + k]
    n = at + 9 + length
    if _has_header(frame, at + 9, n):
        return -1
    crc = _crc_on(0, frame, at, n)
    frame[n], frame[n + 1] = crc & 0xFF, crc >> 8
    return n + 2


# ---- one call a packet: the targets' arrays, by their addresses --------------------------

TAKE, ABSENT, OFF_PATH = 0, -1, -2  # a target: the kernel's, no servo, a servo off its path
DRIVE_AT, CLOCK_AT, PARAMS_AT, TABLE_AT, TABLE_SIZE = range(5)  # a row of `addresses`


def _pointer_from_address(dtype) -> intrinsic:
    """A numba intrinsic that takes an address (an int) for a pointer to `dtype`s."""
    pointer = types.CPointer(dtype)

    @intrinsic
    def pointer_at(typingctx, address):
        def codegen(context, builder, signature, args):
            return builder.inttoptr(args[0], context.get_value_type(pointer))

        return pointer(types.intp), codegen

    return pointer_at


_float64s_at = _pointer_from_address(types.float64)
_bytes_at = _pointer_from_address(types.uint8)


@njit(cache=True)
def _arrays(addresses, k):
    """Target k's drive, clock, params and table, from row k of `addresses` (the
    arrays' data addresses and the table's size: sim.sync_batch keeps the arrays
    alive, and checks that they are still the servos' before every call)."""
    row = addresses[k]
    return (
        carray(_float64s_at(row[DRIVE_AT]), 6),
        carray(_float64s_at(row[CLOCK_AT]), 4),
        carray(_float64s_at(row[PARAMS_AT]), PARAMS),
        carray(_bytes_at(row[TABLE_AT]), row[TABLE_SIZE]),
    )


@njit(cache=True)
def write_goals(addresses, kinds, body, address, now, start, codes, goals):
    """write_goal for each target k >= start of a Sync Write of Goal Position (body:
    an ID and 4 bytes a target), on the arrays of row k of `addresses`; an ABSENT
    target is passed over. Stops at the first target the kernel does not take
    (OFF_PATH, or write_goal's PYTHON), having changed nothing of it. Returns (that
    target (len(kinds): none), how many goals it wrote); codes[k], goals[k]:
    write_goal's (DONE or REFUSED, goal) for each target it took, PYTHON for the
    others it passed."""
    done = 0
    for k in range(start, len(kinds)):
        codes[k] = PYTHON
        if kinds[k] == ABSENT:
            continue
        if kinds[k] == OFF_PATH:
            return k, done
        drive, clock, params, table = _arrays(addresses, k)
        code, goal = write_goal(drive, clock, params, table, body, 5 * k + 1, address, now)
        if code == PYTHON:
            return k, done
        codes[k], goals[k] = code, goal
        done += code == DONE
    return len(kinds), done


@njit(cache=True)
def read_positions(addresses, kinds, address, length, now, frames, ends, start, wire):
    """read_position for each target k >= start of a Sync Read of Present Position,
    the status packets framed one after another into `frames`: target k's ends at
    ends[k] (an ABSENT target's, and the one it stops at, are empty; it starts at
    ends[start - 1], or 0). Returns (the first target it did not frame,
    read_position's code for it: -1 brought up to now, the packet left to Python;
    0 or OFF_PATH, nothing changed), or (len(kinds), 0).

    wire: (the host's byte time (s), then for each target its Return Delay (s),
    then, from start = 0, each status packet's arrival time (s), as the bus
    schedules them one after another from `now`)."""
    at = ends[start - 1] if start > 0 else 0
    n, byte_time, t = len(kinds), wire[0], now
    for k in range(start, n):
        ends[k] = at  # (empty, unless framed here)
        if kinds[k] == OFF_PATH:
            return k, OFF_PATH
        if kinds[k] == TAKE:
            drive, clock, params, table = _arrays(addresses, k)
            end = _read_into(drive, clock, params, table, address, length, now, frames, at)
            if end <= 0:
                return k, end
            t = t + wire[1 + k] + (end - at) * byte_time  # (SimBus._schedule's sum)
            wire[1 + n + k] = t
            at = ends[k] = end
    return n, 0


@njit(cache=True)
def fast_read_parts(addresses, kinds, address, length, now, frame, at, crc, start):
    """fast_read_part for each target k >= start of a Fast Sync Read of Present
    Position, each part after the last in `frame` (from frame[at:], whose CRC so far
    is `crc`). Returns (the first target it did not take, where the packet ends, its
    CRC so far, why it stopped there: ABSENT, OFF_PATH, or fast_read_part's -1 or
    -2), or (len(kinds), end, crc, 0)."""
    for k in range(start, len(kinds)):
        if kinds[k] != TAKE:
            return k, at, crc, kinds[k]
        drive, clock, params, table = _arrays(addresses, k)
        end, next_crc = fast_read_part(
            drive, clock, params, table, address, length, now, frame, at, crc
        )
        if end < 0:
            return k, at, crc, end
        at, crc = end, next_crc
    return len(kinds), at, crc, 0


def _entry(function, *args):
    """The compiled entry point of `function` for the types of `args`: numba's
    dispatcher works out every argument's type on every call, and here they never
    change (sim.instructions passes these)."""
    function(*args)
    return function.overloads[tuple(function.typeof_pyval(a) for a in args)].entry_point


# At import (compiled, or loaded from numba's cache, cache=True): a servo on the real
# clock must answer the first packet that reaches the kernel within the host's timeout.
_DRIVE, _CLOCK, _PARAMS = np.zeros(6), np.zeros(4), np.zeros(PARAMS)
_TABLE = np.zeros(8, np.uint8)  # a control table's bytes, as SimServo.table_bytes
WRITE_GOAL = _entry(write_goal, _DRIVE, _CLOCK, _PARAMS, _TABLE, bytes(5), 1, 0, 0.0)
READ_POSITION = _entry(read_position, _DRIVE, _CLOCK, _PARAMS, _TABLE, 0, 4, 0.0, bytearray(15))
FAST_READ_PART = _entry(
    fast_read_part, _DRIVE, _CLOCK, _PARAMS, _TABLE, 0, 4, 0.0, bytearray(14), 8, 0
)
_NONE, _I64 = np.full(1, ABSENT), np.zeros(1, np.int64)
_ADDRESSES = np.zeros((1, 5), np.intp)  # (never read: the one target is ABSENT)
WRITE_GOALS = _entry(write_goals, _ADDRESSES, _NONE, bytes(5), 0, 0.0, 0, _I64, _I64)
READ_POSITIONS = _entry(
    read_positions, _ADDRESSES, _NONE, 0, 4, 0.0, bytearray(15), _I64, 0, np.zeros(3)
)
FAST_READ_PARTS = _entry(fast_read_parts, _ADDRESSES, _NONE, 0, 4, 0.0, bytearray(14), 8, 0, 0)
