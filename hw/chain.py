"""ServoChain: the joints of one bus, commanded and read back within their limits.

Safety, enforced here whatever the caller sends:
- a goal is clipped to [min_angle, max_angle] and to the servo's position
  limits (also written to its EEPROM, so a stray write elsewhere cannot exceed them);
- a step is at most velocity_limit · dt, dt from `clock` since the last command
  (the first command after connect, or after a servo comes back, starts from
  the measured position), and Profile Velocity caps the servo itself.

Faults: a servo whose position read fails MISSING_AFTER times in a row (a lost
or corrupted packet is not a dropout) is left out of the group read and named in
`.missing`; every `probe_every` reads (default: every read) one missing servo is
pinged, and when it answers it is configured again and rejoins. A group read so
waits for at most one (short: see hw.bus) timeout once a dropout is known.
"""

from __future__ import annotations

import atexit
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
    read_item,
    watchdog_units,
    who,
    write_item,
)
from .errors import BusError, ServoError, SpecError
from .mapping import ServoSpec, TickMap
from .models import model_name
from .state import BLOCK1, BLOCK2, ServoState, decode1, decode2, error_names

log = logging.getLogger("hw")
BOOT_WAIT_S = 1.0  # how long reboot() waits for a servo to answer again
MISSING_AFTER = 3  # failed reads in a row before a servo counts as missing
GARBLED_IN_A_ROW = 3  # garbled probe answers before a collision is suspected (not noise)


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
        self._shape = (len(self.specs),)
        self._last_write = 0.0
        self._missing: dict[str, float] = {}
        self._failed: dict[str, int] = {}  # joint -> failed position reads in a row
        self._probe_turn = 0
        self._reads = 0
        self._torque: dict[str, bool] = dict.fromkeys(self.joints, False)
        self._released: set[str] = set()  # torque-off by name: no goals (see torque)
        self._fast = False
        self._load_max: dict[str, float] = {}
        self._rearm: set[str] = set()
        self._connected = self._closed = self._read_only = False
        self._connecting = threading.Lock()  # connect() runs once; the bus lock per servo
        self._halting = threading.Event()  # an emergency stop waits for the bus lock
        self._last_identify_error: ServoError | None = None
        self._wrong_model: dict[str, int] = {}
        self._garbled: dict[str, int] = {}  # joint -> garbled probe answers in a row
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
            if spec.servo.protocol != self.bus.protocol:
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
            self._fast = self.bus.protocol == 2.0 and all(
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

    def _setup(self, spec: ServoSpec) -> None:
        """Configure one servo, arm its watchdog, restore torque, measure its position."""
        changed = configure(self.bus, spec)
        if changed:
            log.info("%s: wrote %s", who(spec), ", ".join(changed))
        self._observe(spec)
        arm_watchdog(self.bus, spec, self.watchdog)
        if not self._torque[spec.joint]:
            return
        if spec.servo.protocol == 2.0 and read_item(self.bus, spec, "hardware_error_status"):
            # A shut-down servo refuses torque until rebooted: it is back, but in error
            # (read_state names the flags), not missing.
            log.warning("%s is in a hardware error: torque stays off until reboot()", who(spec))
            return
        write_item(self.bus, spec, "torque_enable", 1)

    def _observe(self, spec: ServoSpec) -> None:
        """Read what the chain needs to know of a servo: load scale, position."""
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
        holds a stale goal that torque-on would then jump to."""
        with self.bus.lock:
            self._require(writing=on)
            chosen = [self.spec(j) for j in joints] if joints is not None else self.specs
            if joints is not None and not on:
                self._released.update(spec.joint for spec in chosen)
            else:
                self._released.difference_update(spec.joint for spec in chosen)
            present = [spec for spec in chosen if spec.joint not in self._missing]
            if on:
                self._measure_into_sent(present)
                self._last_write = self.clock()  # the next step starts from here and now
            item = self.specs[0].servo.items["torque_enable"]
            self.bus.sync_write(item.address, item.size, {s.id: int(on) for s in present})
            for spec in chosen:
                self._torque[spec.joint] = on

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

    def _measure_into_sent(self, specs: list[ServoSpec]) -> None:
        got = self._group_read(specs, self._present.address, self._present.size)
        for spec in specs:
            if spec.id in got:
                self._set_sent(spec, got[spec.id].value(self._present.signed))

    def _set_sent(self, spec: ServoSpec, ticks: int) -> None:
        """Start the rate limit from a measured position (kept within the limits)."""
        low, high = spec.tick_limits
        self._sent[self._index[spec.joint]] = min(max(ticks, low), high)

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
            if self.bus.protocol == 2.0 and (dt > 0.8 * self.watchdog or self._rearm):
                self._rearm_watchdogs()
            goals = self._map.limit(targets, self._sent, dt)
            if self._missing or self._released:
                present = [j not in self._missing and j not in self._released for j in self.joints]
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
            # a thread switch or a stall before the bytes left (5 ms or more under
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
            if len(got) == len(self.specs) and not self._failed:  # all answered, as usual
                ticks = [int.from_bytes(got[i].data, "little", signed=signed) for i in self._ids]
                return self._finish_read(ticks)
            ticks = [math.nan] * len(self.specs)
            now = self.clock()
            for k, spec in enumerate(self.specs):
                status = got.get(spec.id)
                if status is not None:
                    ticks[k] = int.from_bytes(status.data, "little", signed=signed)
                    if self._failed:
                        self._failed.pop(spec.joint, None)
                elif spec.joint not in self._missing:
                    failed = self._failed.get(spec.joint, 0) + 1
                    self._failed[spec.joint] = failed
                    if failed >= MISSING_AFTER:
                        self._missing[spec.joint] = now
                        del self._failed[spec.joint]
                        log.warning("%s stopped answering on %s", who(spec), self.bus)
            return self._finish_read(ticks)

    def _finish_read(self, ticks: list[float]) -> np.ndarray:
        """Probe for missing servos when it is their turn; the ticks as angles (rad)."""
        self._reads += 1
        if self._missing and self._reads % self.probe_every == 0:
            self._probe()
        return self._map.to_angles(ticks)

    def _group_read(self, specs: list[ServoSpec], address: int, size: int) -> dict[int, Status]:
        """Fast sync read where every servo has it, else sync read; a failed fast read is
        tried once more (a lost packet is likelier than a dropout), then as a sync read
        (which keeps whoever answers), then whoever is still lacking is read one by one.
        Protocol 1.0: one by one, or one bulk read when every servo is an MX."""
        ids = self._ids if specs is self.specs else [spec.id for spec in specs]
        if not ids:
            return {}
        if self.bus.protocol == 1.0:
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
        return {
            j: self.spec(j).id
            for j, n in self._garbled.items()
            if n >= GARBLED_IN_A_ROW and j in self._missing
        }

    @property
    def wrong_models(self) -> dict[str, str]:
        """Missing joints at whose ID another model answers: joint -> that model's name."""
        return {j: model_name(n) for j, n in self._wrong_model.items() if j in self._missing}

    def _probe(self) -> None:
        """Ping one missing servo (in turn); if it answers, set it up again."""
        joints = sorted(self._missing, key=self.joints.index)
        joint = joints[self._probe_turn % len(joints)]
        self._probe_turn += 1
        spec = self.spec(joint)
        number = self.bus.ping(spec.id)
        self._garbled[joint] = self._garbled.get(joint, 0) + 1 if self.bus.garbled else 0
        if self._garbled[joint] == GARBLED_IN_A_ROW:
            log.warning(
                "%s: its answers are garbled; do two servos share ID %d?", who(spec), spec.id
            )
        if number is not None and number != spec.servo.number:
            if self._wrong_model.get(joint) != number:
                log.warning("%s: a %s answers there now", who(spec), model_name(number))
            self._wrong_model[joint] = number
        if number != spec.servo.number:
            return
        self._wrong_model.pop(joint, None)
        try:
            (self._observe if self._read_only else self._setup)(spec)  # looking only: no writes
        except BusError as error:
            log.warning("%s answers again but cannot be set up: %s", who(spec), error)
            return
        del self._missing[joint]
        log.warning("%s is back on %s", who(spec), self.bus)

    # ---- state, errors, reboot ---------------------------------------------------------

    def read_state(self, joints: Iterable[str] | None = None) -> dict[str, ServoState]:
        """ServoState of every answering servo, or of the joints named (missing ones
        are left out); a loop can spread the reads over ticks this way."""
        with self.bus.lock:
            self._require()
            chosen = self.specs if joints is None else [self.spec(j) for j in joints]
            present = [spec for spec in chosen if spec.joint not in self._missing]
            if self.bus.protocol == 1.0:
                got = self._group_read(present, *BLOCK1)
                return {s.joint: decode1(s, got[s.id]) for s in present if s.id in got}
            got = self.bus.sync_read(*BLOCK2, [spec.id for spec in present])
            states = {}
            for spec in present:
                if spec.id not in got:
                    continue
                state = decode2(spec, got[spec.id], self._load_max.get(spec.joint, 1.0))
                if state.watchdog_tripped:
                    self._rearm.add(spec.joint)
                states[spec.joint] = state
            return states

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
                if self.bus.protocol == 2.0:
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
        self.bus.write(spec.id, item.address, item.size, 1, attempts=ATTEMPTS)
        status = self.bus.read(spec.id, *BLOCK1, attempts=ATTEMPTS)
        errors = error_names(status.error, 1.0) if status else frozenset({"no answer"})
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
