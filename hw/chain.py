"""ServoChain: the joints of one bus, commanded and read back within their limits.

Safety, enforced here whatever the caller sends:
- a goal is clipped to [min_angle, max_angle] and to the servo's position
  limits (also written to its EEPROM, so a stray write elsewhere cannot exceed them);
- a step is at most velocity_limit · dt, dt from `clock` since the last command
  (the first command after connect, or after a servo comes back, starts from
  the measured position), and Profile Velocity caps the servo itself.

Coming back, a servo always starts from where it is measured, never from a goal
it had before:
- torque(True) measures first; a servo whose position cannot be read is left
  torque-off (and sent no goal) until a later read_angles measures it;
- a servo measured outside its limits (at power-up, or moved by hand while
  torque-off) comes back at its speed limit: its goals stay between where it is
  and its range, and its own position limits are widened to let it (they are
  narrowed again when torque next comes on with the servo inside them);
- joints whose goals restart from a measurement are listed by pop_restarts(),
  for a caller that integrates its own command.

Faults: a servo whose position read fails MISSING_AFTER times in a row (a lost
or corrupted packet is not a dropout) is left out of the group read and named in
`.missing`; every `probe_every` reads (default: every read) one missing servo is
pinged, and when it answers it is configured again and rejoins, torque as it
should be. A servo whose RAM items read back at their defaults (a power bounce
too short to count as missing) is configured again the same way, from the
telemetry (read_state) or before torque(True) turns it on. A group read so
waits for at most one (short: see hw.bus) timeout once a dropout is known.
"""

from __future__ import annotations

import atexit
import dataclasses
import logging
import math
import threading
import time
import weakref
from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np

from .bus import SET_REPLY_DELAY_MS, Bus, Status
from .configure import (
    ATTEMPTS,
    arm_watchdog,
    configure,
    desired_items,
    position_limit_items,
    ram_items,
    read_item,
    watchdog_units,
    who,
    write_item,
)
from .dropouts import GARBLED_IN_A_ROW, Dropouts
from .errors import BusError, ServoError, SpecError
from .mapping import ServoSpec, TickMap
from .models import model_name
from .state import STATUS1_ERRORS, ServoState, error_names

log = logging.getLogger("hw")
BOOT_WAIT_S = 1.0  # how long reboot() waits for a servo to answer again
MEASURE_ATTEMPTS = 3  # one-by-one reads of a position the group read lost, at torque-on
OFF_ROUNDS = 2  # torque(False)'s sync writes, each read back (then callers confirm)
STATE_RETRIES = 2  # servos a telemetry read lost that are read again on their own
# items the chain keeps itself, so that no goal leaves the limits: write_item refuses them
GUARDED = frozenset(
    {"goal_position", "goal_velocity", "goal_current", "goal_pwm", "torque_enable", "id",
     "baud_rate", "protocol_type", "bus_watchdog", "moving_speed", "torque_limit", "max_torque"}
)  # fmt: skip


class ServoChain:
    """Servos on one Bus driving named joints (see the module docstring)."""

    def __init__(
        self,
        bus: Bus,
        specs: Sequence[ServoSpec],
        *,
        clock: Callable[[], float] = time.monotonic,
        watchdog: float = 0.5,
        probe_every: int = 1,
    ) -> None:
        self.bus, self.specs, self.clock = bus, list(specs), clock
        self.watchdog, self.probe_every = watchdog, max(1, probe_every)
        self._check_specs()
        self.joints = [spec.joint for spec in self.specs]
        servo = self.specs[0].servo
        self._goal = servo.items["goal_position"]
        self._present = servo.items["present_position"]
        self._map = TickMap(self.specs)
        self._index = {joint: k for k, joint in enumerate(self.joints)}
        self._sent = [0] * len(self.specs)  # last goals (or measured), ticks
        self._everyone = [True] * len(self.specs)
        self._ids = [spec.id for spec in self.specs]
        bus.models.update((spec.id, spec.servo) for spec in self.specs)  # items by name
        self._shape = (len(self.specs),)
        self._last_write = 0.0
        self._dropouts = Dropouts(self.joints)
        self._missing = self._dropouts.missing  # joint -> since when (the record's own dict)
        self._reads = 0
        self._torque: dict[str, bool] = dict.fromkeys(self.joints, False)
        self._released: set[str] = set()  # torque-off by name: no goals (see torque)
        self._fast = False
        # a Bus Watchdog to re-arm as goals are written (X-series tables have one)
        self._watchdogs = watchdog > 0 and all("bus_watchdog" in s.servo.items for s in self.specs)
        self._load_max: dict[str, float] = {}
        self._rearm: set[str] = set()
        self._connected = self._closed = self._read_only = False
        self._connecting = threading.Lock()  # connect() runs once; the bus lock per servo
        self._halting = threading.Event()  # an emergency stop waits for the bus lock
        self._last_identify_error: ServoError | None = None
        self._waiting: set[str] = set()  # torque wanted, position not read yet: off
        self._limits: dict[str, tuple[int, int]] = {}  # the servo's own goal bounds, ticks
        self._restarts: dict[str, float] = {}  # joint -> measured angle goals restart from
        self._measured_at: dict[int, float] = {}  # joint index -> when its torque came on
        self._ram = {spec.joint: ram_items(spec) for spec in self.specs}
        self._state_turn = 0
        _close_at_exit(self)

    def _check_specs(self) -> None:
        if not self.specs:
            raise SpecError("a ServoChain needs at least one ServoSpec")
        for kind, values in (
            ("joint", [s.joint for s in self.specs]),
            ("servo ID", [s.id for s in self.specs]),
        ):
            repeated = sorted({v for v in values if values.count(v) > 1}, key=str)
            if repeated:
                raise SpecError(f"{kind} {repeated[0]!r} appears twice in the chain")
        first = self.specs[0].servo
        for spec in self.specs:
            if spec.servo.protocol != self.bus.protocol.version:
                raise SpecError(
                    f"joint {spec.joint!r}: the {spec.model} speaks Protocol "
                    f"{spec.servo.protocol}, the bus {self.bus.protocol}"
                )
            for name in ("goal_position", "present_position"):
                if spec.servo.items[name] != first.items[name]:
                    raise SpecError(
                        f"joint {spec.joint!r}: the {spec.model}'s {name} is not "
                        f"where the {first.name}'s is; one chain, one layout"
                    )

    def spec(self, joint: str) -> ServoSpec:
        for spec in self.specs:
            if spec.joint == joint:
                return spec
        raise SpecError(f"no joint {joint!r} in the chain (joints: {', '.join(self.joints)})")

    # ---- connect ----------------------------------------------------------------------

    def connect(self, configure: bool = True, *, allow_missing: bool = False) -> None:
        """Ping, check models, configure, arm the watchdog, measure (idempotent).

        configure=False only looks: no writes, no watchdog, and afterwards only reads
        and torque off are allowed (for `puppet pose` and calibration).
        allow_missing (with configure=False): a servo that does not answer is listed in
        `missing` instead of failing the connect, so the others can still be looked at.
        The bus lock is taken servo by servo, so that emergency_stop() from another
        thread waits for one servo's transactions, not for the whole chain."""
        with self._connecting:
            if self._connected:
                return
            if self._closed:
                raise BusError(f"the chain on {self.bus} was closed")
            with self.bus.lock:
                self.bus.open()
            tolerant = allow_missing and not configure
            firmware = {}
            for spec in self.specs:
                self._let_halt_in()
                with self.bus.lock:
                    try:
                        firmware[spec.joint] = self._identify(spec)
                    except BusError:
                        if not tolerant or isinstance(self._last_identify_error, ServoError):
                            raise
                        self._missing[spec.joint] = self.clock()
            self._fast = self.bus.protocol.fast_sync_read and all(
                firmware[spec.joint] >= spec.servo.fast_read_firmware
                for spec in self.specs
                if spec.joint in firmware
            )
            for spec in self.specs:
                if spec.joint in self._missing:
                    continue
                self._let_halt_in()
                with self.bus.lock:
                    (self._setup if configure else self._observe)(spec)
            with self.bus.lock:
                self._read_only = not configure
                self._connected = True
                self._last_write = self.clock()
                if configure and not self._missing:  # every Return Delay Time is 0 now
                    self.bus.reply_delay_ms = SET_REPLY_DELAY_MS

    def _let_halt_in(self) -> None:
        """Between two servos of a connect: an emergency stop waiting for the bus goes
        first (a lock alone would let this thread take it straight back)."""
        while self._halting.is_set():
            time.sleep(0.0005)

    def _identify(self, spec: ServoSpec) -> int:
        """Ping and check the model; the firmware version."""
        number = self.bus.ping(spec.id, attempts=ATTEMPTS)
        self._last_identify_error = None
        if number is None:
            raise BusError(
                f"no servo answers at {who(spec)} on {self.bus}: check power, "
                "wiring, ID, baud rate and protocol (puppet scan finds them)"
            )
        if number != spec.servo.number:
            self._last_identify_error = ServoError(
                f"{who(spec)} on {self.bus} is a {model_name(number)}, "
                f"not the {spec.model} it should be",
                id=spec.id,
                joint=spec.joint,
            )
            raise self._last_identify_error
        return read_item(self.bus, spec, "firmware_version")

    def _setup(self, spec: ServoSpec, rejoin: bool = False) -> None:
        """Configure one servo, measure its position, arm its watchdog, restore torque.

        rejoin: the servo comes back (from missing, a reboot or a bounce): torque is
        made what the chain wants, off too (it may have missed a torque-off)."""
        changed = configure(self.bus, spec)
        if changed:
            log.info("%s: wrote %s", who(spec), ", ".join(changed))
        self._limits[spec.joint] = spec.tick_limits
        self._observe(spec)
        self._cover(spec, self._sent[self._index[spec.joint]])
        arm_watchdog(self.bus, spec, self.watchdog)
        joint = spec.joint
        if not self._torque[joint] and joint not in self._waiting:
            if rejoin and read_item(self.bus, spec, "torque_enable"):
                write_item(self.bus, spec, "torque_enable", 0)
            return
        if "hardware_error_status" in spec.servo.items and read_item(
            self.bus, spec, "hardware_error_status"
        ):
            # A shut-down servo refuses torque until rebooted: it is back, but in error
            # (read_state names the flags), not missing.
            log.warning("%s is in a hardware error: torque stays off until reboot()", who(spec))
            self._waiting.discard(joint)
            self._torque[joint] = True  # wanted: reboot() turns it on
            return
        write_item(self.bus, spec, "torque_enable", 1)
        self._torque[joint] = True
        self._waiting.discard(joint)
        self._measured_at[self._index[joint]] = self.clock()

    def _cover(self, spec: ServoSpec, ticks: int) -> None:
        """Make the servo's own position limits the spec's, widened to take in `ticks`
        (where it is): a servo outside its limits then takes the goals that bring it
        back at its speed, where the spec's limits alone would refuse every one of them
        but the limit itself. EEPROM: torque goes off first, if a write is needed."""
        items = position_limit_items(spec)
        if items is None:
            return
        low, high = spec.tick_limits
        wanted = (min(low, ticks), max(high, ticks))
        if self._limits.get(spec.joint) == wanted:
            return
        if self.bus.protocol.torque_locks_eeprom:
            write_item(self.bus, spec, "torque_enable", 0)
        for name, value in zip(items, wanted, strict=True):
            write_item(self.bus, spec, name, value)
        self._limits[spec.joint] = wanted

    def _observe(self, spec: ServoSpec) -> None:
        """Read what the chain needs to know of a servo: load scale, position (the
        goals' new start)."""
        if "current_limit" in spec.servo.items:
            self._load_max[spec.joint] = float(read_item(self.bus, spec, "current_limit") or 1)
        self._set_sent(spec, read_item(self.bus, spec, "present_position"))

    def _require(self, writing: bool = False) -> None:
        if not self._connected or self._closed:
            raise BusError(f"the chain on {self.bus} is not connected (call connect())")
        if writing and self._read_only:
            raise BusError(
                f"the chain on {self.bus} was connected with configure=False: it only reads"
            )

    # ---- torque -----------------------------------------------------------------------

    def torque(self, on: bool, joints: Iterable[str] | None = None) -> None:
        """Torque on or off, for all joints or some; on starts from the measured pose.

        Servos turned off by name are *released*: write_angles sends them no goal
        until torque(True) names them again, so that a servo moved by hand never
        holds a stale goal that torque-on would then jump to. On: a servo found back
        at its RAM defaults is configured first, and one whose position cannot be read
        stays off until read_angles reads it (module docstring). Off is sent to the
        missing servos too, and not read back here (read_torque does)."""
        with self.bus.lock:
            self._require(writing=on)
            chosen = [self.spec(j) for j in joints] if joints is not None else self.specs
            if joints is not None and not on:
                self._released.update(spec.joint for spec in chosen)
            else:
                self._released.difference_update(spec.joint for spec in chosen)
            if not on:
                self._send_torque(chosen, 0, OFF_ROUNDS)
                for spec in chosen:
                    self._torque[spec.joint] = False
                    self._waiting.discard(spec.joint)
                return
            present = [spec for spec in chosen if spec.joint not in self._missing]
            self._set_up_bounced(present)
            read = self._measure_into_sent(present)
            ready = [spec for spec in present if spec.joint in read]
            for spec in ready:
                if not self._torque[spec.joint]:
                    self._cover(spec, self._sent[self._index[spec.joint]])
            self._send_torque(ready, 1, ATTEMPTS)
            now = self.clock()  # the next step of these starts from here and now
            for spec in ready:
                self._measured_at[self._index[spec.joint]] = now
            for spec in chosen:
                joint = spec.joint
                on_now = joint in self._missing or joint in read  # a missing one: when back
                self._torque[joint] = on_now
                (self._waiting.discard if on_now else self._waiting.add)(joint)
            if self._waiting:
                log.warning("%s: position not read, torque stays off until it is",
                            ", ".join(sorted(self._waiting)))  # fmt: skip

    def _send_torque(self, specs: list[ServoSpec], value: int, rounds: int) -> None:
        """Torque Enable `value` to the servos, sent again (a sync write has no status
        packet: a lost one is only seen by reading back) to those that do not confirm
        it, up to `rounds` times; the missing ones are sent it, not asked. One plain
        group read a round: a silent servo costs one timeout, not a chain of retries."""
        item = self.specs[0].servo.items["torque_enable"]
        for _ in range(rounds):
            if not specs:
                return
            self.bus.sync_write(item.address, item.size, {s.id: value for s in specs})
            asked = [spec for spec in specs if spec.joint not in self._missing]
            got = self.bus.sync_read(item.address, item.size, [spec.id for spec in asked])
            specs = [s for s in asked if s.id not in got or got[s.id].value() != value]

    def _set_up_bounced(self, specs: list[ServoSpec]) -> None:
        """Configure again the servos whose RAM items read back at their defaults."""
        items = self.specs[0].servo.items
        if "bus_watchdog" in items:  # an X-series table: the RAM set up, in one read
            first, last = items["bus_watchdog"], items["profile_velocity"]
            block = (first.address, last.address + last.size - first.address)
        else:
            block = self.bus.protocol.state_block
        got = self._group_read(specs, *block)
        for spec in specs:
            if spec.id in got and self._bounced(spec, got[spec.id], block[0]):
                self._set_up_again(spec)

    def _bounced(self, spec: ServoSpec, status: Status, base: int) -> bool:
        """Whether a read of the servo's table from `base` shows RAM at its defaults
        where the chain set it (a power cycle): an unarmed Bus Watchdog, or a RAM item
        of desired_items' back at another value."""
        end = base + len(status.data)
        items = spec.servo.items
        if "bus_watchdog" in items and self.watchdog > 0:
            dog = items["bus_watchdog"]
            if base <= dog.address < end and status.value(False, dog.address - base, 1) == 0:
                return True
        for name, value in self._ram[spec.joint]:
            item = items[name]
            inside = base <= item.address and item.address + item.size <= end
            if inside and status.value(item.signed, item.address - base, item.size) != value:
                return True
        return False

    def _set_up_again(self, spec: ServoSpec) -> None:
        log.warning("%s was reset (a power bounce?): setting it up again", who(spec))
        self._setup(spec, rejoin=True)

    def emergency_stop(self) -> None:
        """Torque Enable 0 to every servo of the chain at once, whatever the chain is
        doing: before connect, between the servos of a connect, while closed-loop
        writes run in another thread. Later setups leave torque off until torque(True)."""
        self._halting.set()
        try:
            self._halt()
        finally:
            self._halting.clear()

    def _halt(self) -> None:
        with self.bus.lock:
            for joint in self.joints:
                self._torque[joint] = False
            self._waiting.clear()
            if self._closed:
                return
            self.bus.open()
            item = self.specs[0].servo.items["torque_enable"]
            self.bus.sync_write(item.address, item.size, {s.id: 0 for s in self.specs})

    def read_torque(self, joints: Iterable[str] | None = None) -> dict[str, bool]:
        """Torque Enable as each answering servo reports it (missing ones left out)."""
        with self.bus.lock:
            self._require()
            chosen = self.specs if joints is None else [self.spec(j) for j in joints]
            present = [spec for spec in chosen if spec.joint not in self._missing]
            item = self.specs[0].servo.items["torque_enable"]
            got = self._group_read(present, item.address, item.size)
            return {s.joint: bool(got[s.id].value()) for s in present if s.id in got}

    def _measure_into_sent(self, specs: list[ServoSpec]) -> set[str]:
        """Measure the servos' positions into the goals' start; the joints read (a lost
        position is read again on its own: it decides whether torque may come on)."""
        address, size = self._present.address, self._present.size
        got = self._group_read(specs, address, size)
        for spec in specs:
            if spec.id not in got:
                status = self.bus.read_at(spec.id, address, size, attempts=MEASURE_ATTEMPTS)
                if status is not None:
                    got[spec.id] = status
        for spec in specs:
            if spec.id in got:
                self._set_sent(spec, got[spec.id].value(self._present.signed))
        return {spec.joint for spec in specs if spec.id in got}

    def _set_sent(self, spec: ServoSpec, ticks: int) -> None:
        """Start the rate limit from a measured position, as it is: one outside the
        limits comes back from there (TickMap.limit)."""
        self._sent[self._index[spec.joint]] = ticks
        self._restarts[spec.joint] = spec.to_angle(ticks)

    def pop_restarts(self) -> dict[str, float]:
        """The joints whose goals restart from a measured position since the last call
        (torque on, a servo back, a position read at last): joint -> angle (rad). A
        caller integrating its own command sets it to these, so that it does not pull
        the servo back toward where it was before."""
        restarts, self._restarts = self._restarts, {}
        return restarts

    # ---- write ------------------------------------------------------------------------

    def write_angles(self, q: Sequence[float] | Mapping[str, float]) -> np.ndarray:
        """Send goals (rad, in joint order, or a {joint: angle} mapping; NaN or absent
        holds): clipped, rate-limited, ONE sync write. The angles sent (NaN: missing,
        or released by torque(False, joints))."""
        with self.bus.lock:
            self._require(writing=True)
            targets = self._targets(q)
            now = self.clock()
            dt = max(0.0, now - self._last_write)
            if self._watchdogs and (dt > 0.8 * self.watchdog or self._rearm):
                self._rearm_watchdogs()
            since = None
            if self._measured_at:  # torque came on since the last goals: count from then
                since = {k: now - t for k, t in self._measured_at.items()}
                self._measured_at.clear()
            goals = self._map.limit(targets, self._sent, dt, since)
            if self._missing or self._released or self._waiting:
                off = self._missing.keys() | self._released | self._waiting
                present = [j not in off for j in self.joints]
                values = {}
                for k, (spec, here) in enumerate(zip(self.specs, present, strict=True)):
                    if here:
                        values[spec.id] = self._sent[k] = goals[k]
                sent = [g if here else math.nan for g, here in zip(goals, present, strict=True)]
            else:  # every servo gets its goal: no loop over the joints here
                values = dict(zip(self._ids, goals, strict=True))
                self._sent[:] = sent = goals
            self.bus.sync_write(self._goal.address, self._goal.size, values)
            # The next dt counts from when these goals can have arrived at the latest:
            # the end of the send, less the packet's own wire time. From `now` instead,
            # a thread switch or a stall before the bytes left (milliseconds under
            # load) would delay this goal's arrival and let the next one come early.
            wire = self.bus.sync_write_time(self._goal.size, len(values))
            self._last_write = self.clock() - wire
            return self._map.to_angles(sent)

    def _targets(self, q: Sequence[float] | Mapping[str, float]) -> list[float]:
        if type(q) is np.ndarray and q.dtype == np.float64 and q.shape == self._shape:
            return q.tolist()  # the controller's case, every cycle: nothing to convert
        if isinstance(q, Mapping):
            unknown = set(q) - set(self.joints)
            if unknown:
                raise SpecError(f"no joint {sorted(unknown)[0]!r} in the chain")
            return [float(q.get(joint, math.nan)) for joint in self.joints]
        targets = np.asarray(q, dtype=float).reshape(-1)
        if targets.shape != (len(self.specs),):
            raise SpecError(
                f"write_angles got {targets.size} angles for "
                f"{len(self.specs)} joints ({', '.join(self.joints)})"
            )
        return targets.tolist()

    def _rearm_watchdogs(self) -> None:
        item = self.specs[0].servo.items["bus_watchdog"]
        units = watchdog_units(self.watchdog)
        present = [s.id for s in self.specs if s.joint not in self._missing]
        self.bus.sync_write(item.address, item.size, dict.fromkeys(present, 0))
        self.bus.sync_write(item.address, item.size, dict.fromkeys(present, units))
        self._rearm.clear()

    # ---- read -------------------------------------------------------------------------

    def read_angles(self) -> np.ndarray:
        """Present positions (rad, joint order); NaN for a servo that did not answer."""
        with self.bus.lock:
            self._require()
            present = self.specs  # (no copy of the chain every cycle when nobody is missing)
            if self._missing:
                present = [spec for spec in self.specs if spec.joint not in self._missing]
            got = self._group_read(present, self._present.address, self._present.size)
            signed = self._present.signed
            if len(got) == len(self.specs) and not self._dropouts.failed:  # all answered
                ticks = [int.from_bytes(got[i].data, "little", signed=signed) for i in self._ids]
                return self._finish_read(ticks)
            ticks = [math.nan] * len(self.specs)
            now = self.clock()
            for k, spec in enumerate(self.specs):
                status = got.get(spec.id)
                if status is not None:
                    ticks[k] = int.from_bytes(status.data, "little", signed=signed)
                if self._dropouts.read(spec.joint, status is not None, now):
                    log.warning("%s stopped answering on %s", who(spec), self.bus)
            return self._finish_read(ticks)

    def _finish_read(self, ticks: list[float]) -> np.ndarray:
        """Probe for missing servos when it is their turn, turn on those waiting for a
        position that was read now; the ticks as angles (rad)."""
        self._reads += 1
        if self._missing and self._reads % self.probe_every == 0:
            self._probe()
        if self._waiting:
            self._turn_on_measured(ticks)
        return self._map.to_angles(ticks)

    def _turn_on_measured(self, ticks: list[float]) -> None:
        for k, spec in enumerate(self.specs):
            if spec.joint not in self._waiting or not math.isfinite(ticks[k]):
                continue
            self._set_sent(spec, int(ticks[k]))
            try:
                self._cover(spec, int(ticks[k]))
                write_item(self.bus, spec, "torque_enable", 1)
            except ServoError as error:  # refused (a shut-down servo): off until reboot()
                log.warning("%s: torque stays off: %s", who(spec), error)
                self._waiting.discard(spec.joint)
                self._torque[spec.joint] = True  # wanted: reboot() turns it on
                continue
            except BusError as error:  # a lost packet: still waiting, tried at the next read
                log.warning("%s: torque on failed: %s", who(spec), error)
                continue
            self._waiting.discard(spec.joint)
            self._torque[spec.joint] = True
            self._measured_at[k] = self.clock()

    def _group_read(self, specs: list[ServoSpec], address: int, size: int) -> dict[int, Status]:
        """Fast sync read where every servo has it, else sync read; a failed fast read is
        tried once more (a lost packet is likelier than a dropout), then as a sync read
        (which keeps whoever answers), then whoever is still lacking is read one by one.
        Protocol 1.0: one by one, or one bulk read when every servo is an MX."""
        ids = self._ids if specs is self.specs else [spec.id for spec in specs]
        if not ids:
            return {}
        if not self.bus.protocol.sync_read:
            if all(spec.model == "MX-28" for spec in specs):
                got = self.bus.bulk_read1([(i, address, size) for i in ids])
                lacking = [(i, address, size) for i in ids if i not in got]
                return got | self.bus.read_many(lacking)
            return self.bus.read_many([(i, address, size) for i in ids])
        fast = self._fast and len(ids) > 1
        got = self.bus.sync_read(address, size, ids, fast=fast)
        if len(got) < len(ids) and fast:  # one lost packet is likelier than a dropout
            got = self.bus.sync_read(address, size, ids, fast=True)
        if len(got) < len(ids) and self._fast:
            got = self.bus.sync_read(address, size, ids)
        if len(got) < len(ids):  # one by one: a lost packet should not cost a servo its place
            got |= self.bus.read_many([(i, address, size) for i in ids if i not in got])
        return got

    @property
    def missing(self) -> dict[str, float]:
        """Joints whose servos are not answering now, with since when (clock time)."""
        return dict(self._missing)

    @property
    def garbled(self) -> dict[str, int]:
        """Missing joints whose ID answers, but garbled, GARBLED_IN_A_ROW probes in a row
        (two servos answering to one ID collide): joint -> ID."""
        return {j: self.spec(j).id for j in self._dropouts.garbled if self._dropouts.collided(j)}

    @property
    def wrong_models(self) -> dict[str, str]:
        """Missing joints at whose ID another model answers: joint -> that model's name."""
        wrong = self._dropouts.wrong_model
        return {j: model_name(n) for j, n in wrong.items() if j in self._missing}

    def _probe(self) -> None:
        """Ping one missing servo (in turn); if it answers, set it up again."""
        joint = self._dropouts.next_probe()
        spec = self.spec(joint)
        number = self.bus.ping(spec.id)
        was = self._dropouts.wrong_model.get(joint)
        itself = self._dropouts.probed(joint, number, self.bus.garbled, spec.servo.number)
        if self._dropouts.garbled[joint] == GARBLED_IN_A_ROW:
            log.warning(
                "%s: its answers are garbled; do two servos share ID %d?", who(spec), spec.id
            )
        if number is not None and not itself and was != number:
            log.warning("%s: a %s answers there now", who(spec), model_name(number))
        if not itself:
            return
        try:
            if self._read_only:  # looking only: no writes
                self._observe(spec)
            else:
                self._setup(spec, rejoin=True)
        except BusError as error:
            log.warning("%s answers again but cannot be set up: %s", who(spec), error)
            return
        self._dropouts.back(joint)
        log.warning("%s is back on %s", who(spec), self.bus)

    # ---- state, errors, reboot ---------------------------------------------------------

    def read_state(self, joints: Iterable[str] | None = None) -> dict[str, ServoState]:
        """ServoState of every answering servo, or of the joints named (missing ones
        are left out); a loop can spread the reads over ticks this way."""
        with self.bus.lock:
            self._require()
            chosen = self.specs if joints is None else [self.spec(j) for j in joints]
            present = [spec for spec in chosen if spec.joint not in self._missing]
            if not present:
                return {}
            block = self.bus.protocol.state_block
            got = self._read_block(present, block)
            states = {}
            for spec in present:
                status = got.get(spec.id)
                if status is None:
                    continue
                load_max = self._load_max.get(spec.joint, 1.0)
                state = self.bus.protocol.decode_state(spec, status, load_max)
                if state.watchdog_tripped:
                    self._rearm.add(spec.joint)
                if not self._read_only and self._bounced(spec, status, block[0]):
                    try:
                        self._set_up_again(spec)
                    except BusError as error:
                        log.warning("%s cannot be set up again: %s", who(spec), error)
                    state = dataclasses.replace(state, torque=self._torque[spec.joint])
                states[spec.joint] = state
            return states

    def _read_block(self, specs: list[ServoSpec], block: tuple[int, int]) -> dict[int, Status]:
        """A telemetry block of each servo. The group's order turns at each call, and up
        to STATE_RETRIES servos it lost are read on their own: on a slow or jittery bus
        the last servos of a group would otherwise time out every time."""
        turn = self._state_turn % len(specs)
        self._state_turn += 1
        order = specs[turn:] + specs[:turn]
        if not self.bus.protocol.sync_read:
            return self._group_read(order, *block)
        got = self.bus.sync_read(*block, [spec.id for spec in order])
        lacking = [(spec.id, *block) for spec in order if spec.id not in got]
        return got | self.bus.read_many(lacking[:STATE_RETRIES])

    def read_item(self, joint: str, name: str) -> int | None:
        """One control-table item of a joint's servo by its e-Manual name (raw); None
        if the servo does not answer."""
        with self.bus.lock:
            self._require()
            return read_item(self.bus, self.spec(joint), name)

    def write_item(self, item: str, values: Mapping[str, int]) -> None:
        """Write control-table item `item` (e-Manual name, raw units) of the joints in
        `values` ({joint: value}): one Write for one joint (its refusal raises), one
        Sync Write for several. Refused with BusError, nothing sent: an unknown joint
        or item, a read-only item, a value out of the item's range, an EEPROM item
        while a named joint's torque is on, and the items through which the chain
        keeps goals within the limits (goals, torque, limits, modes and the rest of
        what connect() sets from the spec: use write_angles, torque() and the spec's
        settings). A RAM item goes back to its default if the servo loses power."""
        with self.bus.lock:
            self._require()
            specs = {joint: self.spec(joint) for joint in values}
            for joint, spec in specs.items():
                if (
                    item in GUARDED
                    or item in {name for name, _ in ram_items(spec)}
                    or any(name == item for name, _ in desired_items(spec))
                ):
                    raise BusError(
                        f"joint {joint!r}: {item} is set by the chain itself (from the "
                        "spec, write_angles and torque()), not by write_item"
                    )
                eeprom = item in spec.servo.items and spec.servo.is_eeprom(item)
                if eeprom and self._torque[joint]:
                    raise BusError(
                        f"joint {joint!r}: {item} is an EEPROM item, written with torque off"
                    )
            self.bus.write(item, {specs[j].id: value for j, value in values.items()})

    def reboot(self, joints: Iterable[str] | None = None) -> list[str]:
        """Reboot servos in error (or the joints named) and set them up again; returns the
        joints recovered. Protocol 1.0 has no reboot: torque is re-enabled once the
        error has cleared (and the log says so)."""
        with self.bus.lock:
            self._require(writing=True)
            if joints is None:
                joints = [j for j, s in self.read_state().items() if s.errors]
            chosen = [self.spec(joint) for joint in joints]
            for spec in chosen:
                if self.bus.protocol.reboot:
                    self._reboot_one(spec)
                else:
                    self._reenable(spec)
            return [spec.joint for spec in chosen]

    def _reboot_one(self, spec: ServoSpec) -> None:
        """Reboot until the hardware error is gone (a lost status packet does not tell
        whether the reboot happened: the error register does), then set it up again."""
        for _ in range(ATTEMPTS):
            self.bus.reboot(spec.id)
            self._wait_for(spec)
            if not read_item(self.bus, spec, "hardware_error_status"):
                break
        else:
            raise ServoError(
                f"{who(spec)} still reports a hardware error after {ATTEMPTS} reboots",
                id=spec.id,
                joint=spec.joint,
            )
        self._setup(spec)
        self._missing.pop(spec.joint, None)

    def _wait_for(self, spec: ServoSpec) -> None:
        """Ping until the servo answers again (it does not while it boots)."""
        deadline = self.clock() + BOOT_WAIT_S
        while self.bus.ping(spec.id) is None:
            if self.clock() > deadline:
                raise BusError(f"{who(spec)} did not come back within {BOOT_WAIT_S} s of a reboot")
            time.sleep(0.005)

    def _reenable(self, spec: ServoSpec) -> None:
        """Protocol 1.0: torque on again; if the servo still reports the error, say so."""
        item = spec.servo.items["torque_enable"]
        self.bus.write_at(spec.id, item.address, item.size, 1, attempts=ATTEMPTS)
        status = self.bus.read_at(spec.id, *self.bus.protocol.state_block, attempts=ATTEMPTS)
        errors = error_names(status.error, STATUS1_ERRORS) if status else frozenset({"no answer"})
        if errors:
            raise ServoError(
                f"{who(spec)}: Protocol 1.0 has no reboot, and the servo still "
                f"reports {', '.join(sorted(errors))}; let it clear, then retry",
                id=spec.id,
                flags=errors,
                joint=spec.joint,
            )
        log.warning(
            "%s: Protocol 1.0 has no reboot; torque re-enabled now that the error has cleared",
            who(spec),
        )
        self._setup(spec)

    # ---- close ------------------------------------------------------------------------

    def close(self, torque_off: bool = True) -> None:
        """Torque off (unless `torque_off` is False: the servos hold their last goal)
        and close the port; safe from any thread and more than once, and when the port
        has already gone (the failure is logged)."""
        with self.bus.lock:
            if self._closed:
                return
            self._closed = True
            try:
                if torque_off and self._connected and self.bus.is_open:
                    item = self.specs[0].servo.items["torque_enable"]
                    self.bus.sync_write(item.address, item.size, {s.id: 0 for s in self.specs})
            except BusError as error:
                log.error("could not turn torque off on %s: %s", self.bus, error)
            finally:
                self.bus.close()

    def __enter__(self) -> ServoChain:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _close_at_exit(chain: ServoChain) -> None:
    ref = weakref.ref(chain)

    def close() -> None:
        alive = ref()
        if alive is not None:
            alive.close()

    atexit.register(close)
