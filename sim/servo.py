"""One simulated servo: its control table, what it refuses, how it moves and heats.

The bus hands each servo the instructions addressed to it (sim.instructions);
the servo answers in protocol-neutral terms (a Refusal or None, bytes read),
and the bus frames the status packet. Time is the bus's clock (seconds); a
servo off the bus stands still in time.

Frames: the horn position θ (ticks) is the encoder's; the control table's
positions are Present Position = s·θ + Homing Offset, s = −1 when Drive Mode's
reverse bit is set (Protocol 1.0 models: s = 1, no offset).
Load is a fraction of stall torque, signed in the Present Position direction.
"""

from __future__ import annotations

import math
import threading
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from . import sync_kernel as kernel
from .control_table import ControlTable, ModelSpec, model_spec
from .errors import SimError
from .motion import Drive
from .physics import ServoPhysics
from .refusals import Refusal, check_write, value_refusal, write_rule
from .telemetry import (
    TimedProfile,
    profile_limits,
    publish,
    time_based_limits,
    timed_profile,
)

AMBIENT_C = 25.0
HEAT_RISE_C = 60.0  # steady-state rise at stall torque, scaling with load²
HEAT_TAU_S = 60.0
OVERLOAD_S = 1.0  # how long the motor may sit at its torque limit before an overload
BOOT_S = 0.05  # a rebooting servo does not answer for this long
RECEIVED_LEN = 10_000

HARDWARE_BITS = {  # Hardware Error Status (2.0) bits; 1.0 error bits differ
    "voltage": 0x01,
    "overheating": 0x04,
    "encoder": 0x08,
    "electrical_shock": 0x10,
    "overload": 0x20,
}
STATUS1_BITS = {"voltage": 0x01, "overheating": 0x04, "overload": 0x20}
FAULTS = (*HARDWARE_BITS, "silent")
CONDITION_ITEMS = frozenset(
    {  # items whose change may start or end a hardware error
        "torque_enable",
        "shutdown",
        "temperature_limit",
        "min_voltage_limit",
        "max_voltage_limit",
        "current_limit",
        "torque_limit",
        "pwm_limit",
    }
)


_NO_KERNEL = (-1, None, None)


def _kernel_input(name: str, doc: str) -> property:
    """An attribute whose every change drops the servo's sim.sync_kernel params."""

    def get(servo: SimServo):
        return getattr(servo, name)

    def put(servo: SimServo, value) -> None:
        setattr(servo, name, value)
        servo._drop_kernel()

    return property(get, put, doc=doc)


def _clock_item(index: int, doc: str) -> property:
    """A float of SimServo.clock_state, as an attribute."""

    def get(servo: SimServo) -> float:
        return float(servo.clock_state[index])

    def put(servo: SimServo, value: float) -> None:
        servo.clock_state[index] = value

    return property(get, put, doc=doc)


@dataclass(frozen=True, slots=True)
class Settings:
    """Control-table values the bus and the physics consult on every packet, cached
    until an item other than Goal Position changes."""

    protocol: float | None
    baudrate: float
    return_delay: float
    status_return_level: int
    torque_on: bool
    sign: int
    offset: int
    watchdog: int
    temperature_limit: int
    volt_limits: tuple[float, float]
    torque_limit: float  # fraction of stall torque the motor may use (see _torque_of)
    torque_hardware: float  # the same, by the Current Limit alone
    inertia_per_accel: float  # load per tick/s² of horn acceleration
    positioning: bool  # a position mode: the horn follows Goal Position
    profile: tuple[float, float] | None  # velocity, acceleration limits (None: time-based)
    timed: TimedProfile | None  # the time-based profile's items (None: velocity-based)
    alert: int  # 0x80 while Hardware Error Status is not 0 (Protocol 2.0), else 0


class SimServo:
    """A simulated Dynamixel: `SimServo(3, "XM430-W350", return_delay_time=0)`.

    `initial` sets control-table items by snake_case name (raw values); Baud Rate
    not given means the bus's baud rate. Present and Goal Position start at the
    centre of the range. Tests may set `external_load` (fraction of stall torque)
    and `supply_voltage` (V), move the horn by hand (`move_by_hand`) and
    `inject` faults.
    """

    _time = _clock_item(kernel.TIME, "Sim time (s) the servo's state is at.")
    _temperature = _clock_item(kernel.TEMPERATURE, "Motor temperature (°C).")
    _overload_s = _clock_item(kernel.OVERLOAD, "How long (s) the motor has been saturated.")
    _last_comm = _clock_item(kernel.LAST_COMM, "Sim time (s) of the last packet heard.")

    def __init__(self, id: int, model: str = "XL330-M288", **initial: int) -> None:
        self.spec: ModelSpec = model_spec(model)
        # TIME, TEMPERATURE, OVERLOAD, LAST_COMM: arrays, as sim.sync_kernel moves them
        self.clock_state = np.zeros(4)
        self.table = ControlTable(self.spec)
        self.table_bytes = np.frombuffer(self.table.data, np.uint8)  # sim.sync_kernel's view
        top = 252 if self.spec.protocol == 2.0 else 253
        if not isinstance(id, int) or not 0 <= id <= top:
            raise SimError(f"servo ID {id!r} out of range 0-{top} for {model}")
        for name, value in initial.items():
            self.table.item(name)  # raises on an unknown item
            if not isinstance(value, int):
                raise SimError(f"initial {name}={value!r} is not an int")
        self._lock: threading.RLock = threading.RLock()
        self._clock: Callable[[], float] = lambda: 0.0
        self._initial = {"id": id, **initial}
        self._plugged_before = False
        self._settings: Settings | None = None
        self._settings_version = -1
        self.write_rules: dict = {}  # (address, size) -> refusals.WholeItemRule
        self.baud_given = "baud_rate" in initial
        self.received: deque[tuple[float, int]] = deque(maxlen=RECEIVED_LEN)
        # Torque Enable as it changed: (time, on, Goal Position then, ticks). Torque on
        # sets the goal to where the horn is, so a judge of the goals starts there.
        self.torque_changes: deque[tuple[float, bool, int]] = deque(maxlen=RECEIVED_LEN)
        self._kernel: tuple = _NO_KERNEL  # (table version, read args, write args)
        self._external_load = 0.0
        self._supply_voltage = self.spec.voltage
        self._use_kernel = True
        spec = self.spec
        self.physics = ServoPhysics(spec.ticks_per_rev, spec.no_load_rpm, spec.velocity_unit_rpm)
        self.goal_item = self.spec.by_name["goal_position"]
        self.position_item = self.spec.by_name["present_position"]
        # sim.sync_kernel's status packet of a Present Position read (11 bytes and the item's)
        self.kernel_frame = bytearray(11 + self.position_item.size)
        self._power_on(self._initial)

    # Settable by tests and the bus; each takes the servo off sim.sync_kernel's path
    # or back onto it, so each drops the kernel's params.
    external_load = _kernel_input("_external_load", "Load on the horn, fraction of stall torque.")
    supply_voltage = _kernel_input("_supply_voltage", "The supply's voltage (V).")
    use_kernel = _kernel_input("_use_kernel", "sim.sync_kernel where it applies (the bus says).")

    def _power_on(self, items: dict[str, int]) -> None:
        for name, value in items.items():
            self.table.set(name, value)
        self._time = self._clock()
        theta = self.theta_of(self.table.value("present_position"))
        self.drive = Drive(theta, self.physics.speed, self.physics.acceleration)
        self._temperature = AMBIENT_C
        self._overload_s = 0.0
        self._injected: dict[str, float] = {}  # fault -> sim time it ends (inf: until recover)
        self._last_comm = self._time
        self._boot_until = -math.inf
        self._registered: tuple[int, bytes] | None = None
        self._p1_latched = 0
        self._publish()

    # ---- identity, as the bus sees it -------------------------------------------------

    @property
    def id(self) -> int:
        return self.table.value("id")

    @property
    def model(self) -> str:
        return self.spec.name

    @property
    def settings(self) -> Settings:
        if self._settings is None or self._settings_version != self.table.version:
            self._settings = self._read_settings()
            self._settings_version = self.table.version
        return self._settings

    def _read_settings(self) -> Settings:
        table, spec = self.table, self.spec
        two = spec.protocol == 2.0
        protocol = {1: 1.0, 2: 2.0}.get(table.value("protocol_type")) if two else 1.0
        sign = -1 if two and table.value("drive_mode") & 1 else 1
        timed = timed_profile(self)
        return Settings(
            protocol=protocol,
            baudrate=spec.baud_rate(table.value("baud_rate")),
            return_delay=table.value("return_delay_time") * 2e-6,
            status_return_level=table.value("status_return_level"),
            torque_on=table.value("torque_enable") == 1,
            sign=sign,
            offset=table.value("homing_offset") if two else 0,
            watchdog=table.value("bus_watchdog") if two else 0,
            temperature_limit=table.value("temperature_limit"),
            volt_limits=(
                table.value("min_voltage_limit") / 10,
                table.value("max_voltage_limit") / 10,
            ),
            torque_limit=self._torque_of(hardware=False),
            torque_hardware=self._torque_of(hardware=True),
            inertia_per_accel=sign / self.physics.acceleration,
            positioning=not two or table.value("operating_mode") in (3, 4, 5),
            # A time-based profile's limits depend on the distance to go.
            timed=timed,
            profile=None if timed is not None else profile_limits(self, 0),
            alert=0x80 if two and table.value("hardware_error_status") else 0,
        )

    def kernel_read(self, address: int, size: int, now: float) -> int:
        """heard(now), update(now) and read_request(address, size) by sim.sync_kernel,
        which also frames the status packet into `kernel_frame`: this servo's part of a
        Sync Read of Present Position. Returns the packet's length; -1 once brought
        up to now with the packet left to the caller (it needs byte stuffing); 0
        where the kernel does not apply (nothing changed)."""
        _, args, _ = self.kernel_now()
        item = self.position_item
        if args is None or address != item.address or size != item.size:
            return 0
        return kernel.READ_POSITION(*args, address, size, now, self.kernel_frame)

    def kernel_fast_read(
        self, address: int, size: int, now: float, frame: bytearray, at: int, crc: int
    ) -> tuple[int, int]:
        """heard(now), update(now) and read_request(address, size) by sim.sync_kernel,
        which also writes this servo's part of a Fast Sync Read's status packet at
        frame[at:], its CRC after it (`crc`: the CRC of frame[:at]). Returns (where the
        packet ends now, the CRC of it so far); (-1, crc) once brought up to now with
        the part left to the caller (it needs byte stuffing); (-2, crc) where the
        kernel does not apply (nothing changed)."""
        _, args, _ = self.kernel_now()
        item = self.position_item
        if args is None or address != item.address or size != item.size:
            return -2, crc
        return kernel.FAST_READ_PART(*args, address, size, now, frame, at, crc)

    def kernel_write(self, address: int, size: int, body: bytes, at: int, now: float) -> bool:
        """heard(now), update(now) and write_request(address, body[at:at + size], now) by
        sim.sync_kernel: this servo's part of a Sync Write of Goal Position. False
        where the kernel does not apply (nothing changed: the caller takes the
        Python path)."""
        _, _, args = self.kernel_now()
        item = self.goal_item
        if args is None or address != item.address or size != item.size:
            return False
        done, goal = kernel.WRITE_GOAL(*args, body, at, address, now)
        if done == kernel.PYTHON:
            return False
        if done == kernel.DONE:
            self.received.append((now, goal))
        return True

    def _drop_kernel(self) -> None:
        """Something sim.sync_kernel's params depend on, outside the control table, has
        changed: the table's version moves, so that the params are worked out again,
        and the bus's batches (sim.sync_batch), which hold them, are made again."""
        self.table.touch()

    def kernel_now(self) -> tuple:
        """(table version, read args, write args), kept while the table's version stands."""
        if self._kernel[0] != self.table.version:
            self._kernel = self._kernel_items()
        return self._kernel

    def _kernel_items(self) -> tuple:
        """(table version, read args, write args) now: None off the plain path."""
        settings, version = self.settings, self.table.version
        plain = self._use_kernel and not self._injected and not self._external_load
        plain = plain and self.spec.protocol == 2.0 and settings.positioning
        low, high = settings.volt_limits
        plain = plain and low <= self._supply_voltage <= high
        if not plain or settings.status_return_level not in (1, 2):
            return version, None, None
        goal = self.goal_item
        rule = write_rule(self, goal.address, goal.size)
        p = np.zeros(kernel.PARAMS)
        p[kernel.P_TORQUE_ON], p[kernel.P_SIGN] = settings.torque_on, settings.sign
        p[kernel.P_OFFSET], p[kernel.P_TORQUE_LIMIT] = settings.offset, settings.torque_limit
        p[kernel.P_INERTIA] = settings.inertia_per_accel
        p[kernel.P_TEMPERATURE_LIMIT] = settings.temperature_limit
        if settings.timed is None:
            p[kernel.P_VMAX], p[kernel.P_AMAX] = settings.profile
        else:  # the limits follow each goal's distance (sim.telemetry.time_based_limits)
            p[kernel.P_TIMED] = 1.0
            p[kernel.P_TOTAL_MS], p[kernel.P_ACCEL_MS], p[kernel.P_VCAP] = settings.timed
            p[kernel.P_APHYS] = self.physics.acceleration
        p[kernel.P_FAST] = self.table.value("firmware_version") >= self.spec.fast_read_firmware
        p[kernel.P_WATCHDOG] = settings.watchdog
        p[kernel.P_GOAL_LO], p[kernel.P_GOAL_HI] = rule.lo, rule.hi
        p[kernel.P_LIMIT_LO], p[kernel.P_LIMIT_HI] = rule.limit_lo, rule.limit_hi
        p[kernel.P_POSITION] = self.spec.by_name["present_position"].address
        p[kernel.P_ALERT], p[kernel.P_ID] = settings.alert, self.id
        p[kernel.P_AMBIENT], p[kernel.P_HEAT_RISE] = AMBIENT_C, HEAT_RISE_C
        p[kernel.P_HEAT_TAU] = HEAT_TAU_S
        args = (self.drive.state, self.clock_state, p, self.table_bytes)
        return version, args, args if rule.goal else None

    @property
    def protocol(self) -> float | None:
        """1.0 or 2.0, the protocol the servo listens to now (None: an RC mode)."""
        return self.settings.protocol

    @property
    def baudrate(self) -> float:
        return self.settings.baudrate

    @property
    def return_delay(self) -> float:
        """Return Delay Time in seconds."""
        if self._settings_version == self.table.version:  # (every status packet's)
            return self._settings.return_delay
        return self.settings.return_delay

    @property
    def status_return_level(self) -> int:
        return self.settings.status_return_level

    def hears(self, now: float) -> bool:
        """Whether the servo is powered, booted and not silenced right now. (A servo
        that hears a packet is brought up to `now` by the instruction it acts on.)"""
        if now < self._boot_until:
            return False
        return not self._injected or self._injected.get("silent", -math.inf) <= now

    # ---- test access (no bus) ---------------------------------------------------------

    @property
    def control_table(self) -> ControlTable:
        """Items by e-Manual name, brought up to the present sim time."""
        with self._lock:
            self._sync()
            return self.table

    def read(self, address: int, size: int) -> int:
        """Raw value at address (signed if it is exactly a signed item), no bus involved."""
        with self._lock:
            self._sync()
            item = self.table.item_at(address)
            if item is not None and item.size == size:
                return self.table.value(item.name)
            return int.from_bytes(self.table.data[address : address + size], "little")

    def write(self, address: int, size: int, value: int) -> None:
        """Raw write, bypassing every refusal (a test's back door). Writing Present
        Position moves the horn by hand."""
        with self._lock:
            now = self._clock()
            self.update(now)
            item = self.table.item_at(address)
            if item is not None and item.name == "present_position":
                self.move_by_hand(value)
                return
            raw = int(value) & ((1 << (8 * size)) - 1)
            old = bytes(self.table.data)
            self.table.poke(address, raw.to_bytes(size, "little"))
            self._changed(old, address, size, now)

    def move_by_hand(self, position: int) -> None:
        """Put the horn at a Present Position (ticks), as a hand would; with torque on,
        the servo then pulls back to its goal."""
        with self._lock:
            self.update(self._clock())
            self.drive.place(self.theta_of(position))
            if self.torque_on:
                self._plan(self.table.value("goal_position"))
            self._publish()

    def inject(self, fault: str, duration: float | None = None) -> None:
        """Make a fault happen now: "overload", "overheating", "voltage", "encoder",
        "electrical_shock" or "silent" (stops answering). It lasts `duration` s of sim
        time, or until recover(); a latched hardware error lasts until reboot.
        "overload" is a load the horn cannot move: it trips after OVERLOAD_S with torque
        on, and not at all while torque is off (so a reboot clears it, and it trips
        again once torque is back on and the load still there)."""
        if fault not in FAULTS:
            raise SimError(f"unknown fault {fault!r} (known: {', '.join(FAULTS)})")
        with self._lock:
            now = self._clock()
            self.update(now)
            self._injected[fault] = math.inf if duration is None else now + duration
            self._drop_kernel()
            if fault == "overheating":
                self._temperature = max(
                    self._temperature, self.table.value("temperature_limit") + 5
                )
            self._check_conditions()
            self._publish()

    def recover(self) -> None:
        """End every injected condition (latched hardware errors stay until reboot)."""
        with self._lock:
            self.update(self._clock())
            self._injected.clear()
            self.supply_voltage = self.spec.voltage
            self._publish()

    # ---- time -------------------------------------------------------------------------

    def _sync(self) -> None:
        self.update(self._clock())
        self._publish()

    def attach(self, lock: threading.RLock, clock: Callable[[], float]) -> None:
        """Plug into a bus: share its lock and clock. A servo plugged in again after
        being unplugged powers up afresh (RAM defaults, torque off)."""
        replug = self._plugged_before
        self._lock, self._clock = lock, clock
        now = clock()
        self._rebase(now)
        self._plugged_before = True
        if replug:
            self.reboot(now)

    def detach(self) -> None:
        """Unplugged: time stands still for the servo until it is plugged in again."""
        frozen = self._clock()
        self._lock, self._clock = threading.RLock(), lambda: frozen

    def _rebase(self, now: float) -> None:
        shift = now - self._time
        self._time = now
        self._last_comm += shift
        self._boot_until += shift
        self._injected = {fault: until + shift for fault, until in self._injected.items()}

    def update(self, now: float) -> Settings:
        """Bring motion, heat, watchdog and faults up to sim time `now` (s); returns
        the settings in force then (a caller on a packet's path needs them next)."""
        settings = self._settings  # the settings property, inline: a call per packet less
        if self._settings_version != self.table.version:
            settings = self.settings
        if now <= self._time:
            return settings
        if settings.watchdog > 0 and settings.torque_on:
            trip = self._last_comm + settings.watchdog * 0.02
            if trip < now:
                self._evolve(trip - self._time, settings)
                self._time = trip
                self.table.set("bus_watchdog", -1)
                self.drive.stop()
                settings = self.settings
        self._evolve(now - self._time, settings)
        self._time = now
        if self._injected:
            for fault, until in list(self._injected.items()):
                if until <= now:
                    del self._injected[fault]
                    self._drop_kernel()
        if self._settings_version != self.table.version:
            return self.settings  # a fault the physics raised changed the table
        return settings

    def _evolve(self, dt: float, settings: Settings) -> None:
        if dt <= 0.0:
            return
        load = 0.0
        drive, injected = self.drive, self._injected
        external = self.external_load
        stuck = bool(injected) and "overload" in injected  # a load the motor cannot move
        if settings.torque_on and (
            external or stuck or drive.theta != drive.target or drive.velocity
        ):
            limit = settings.torque_limit
            load = settings.inertia_per_accel * drive.accel - external
            if not -limit <= load <= limit:  # (the clamp's calls only where it clamps)
                load = max(-limit, min(limit, load))
            if external:
                drive.run(dt, self._yield_velocity())
                saturated = stuck or abs(external) >= settings.torque_hardware > 0
            else:
                drive.run(dt)
                saturated = stuck
            self._overload_s = self._overload_s + dt if saturated else 0.0
        else:
            self._overload_s = 0.0
        temperature = self._temperature
        if load or temperature != AMBIENT_C:
            steady = AMBIENT_C + HEAT_RISE_C * load * load
            temperature = steady + (temperature - steady) * math.exp(-dt / HEAT_TAU_S)
            if abs(temperature - AMBIENT_C) < 1e-3 and not load:
                temperature = AMBIENT_C
            self._temperature = temperature
        if injected or self._overload_s >= OVERLOAD_S or temperature > settings.temperature_limit:
            self._check_conditions()
        elif not settings.volt_limits[0] <= self.supply_voltage <= settings.volt_limits[1]:
            self._check_conditions()  # (an injected voltage fault took the branch above)

    def _watchdog_deadline(self) -> float | None:
        settings = self.settings
        if not settings.torque_on:
            return None
        units = settings.watchdog
        return self._last_comm + units * 0.02 if units > 0 else None

    def touch(self, now: float) -> None:
        """An instruction packet for this servo arrived: the Bus Watchdog restarts."""
        self.update(now)
        self._last_comm = now

    def heard(self, now: float) -> None:
        """A broadcast arrived: the Bus Watchdog restarts. Motion and heat catch up
        when the servo is next acted on or observed, unless the watchdog ran out
        before this packet: the trip must happen first."""
        settings = self._settings
        if self._settings_version != self.table.version:
            settings = self.settings
        armed = settings.watchdog > 0 and settings.torque_on
        if armed and self._last_comm + settings.watchdog * 0.02 < now:
            self.update(now)
        self._last_comm = now

    # ---- physics ----------------------------------------------------------------------

    @property
    def torque_on(self) -> bool:
        return self.settings.torque_on

    @property
    def _sign(self) -> int:
        return self.settings.sign

    @property
    def _offset(self) -> int:
        return self.settings.offset

    def theta_of(self, position: float) -> float:
        """The motor's angle (ticks, its own frame) at a position item's value (ticks)."""
        return self._sign * (position - self._offset)

    def position_of(self, theta: float) -> float:
        """The position item's value (ticks) at the motor's angle `theta` (ticks)."""
        return self._sign * theta + self._offset

    @property
    def initial(self) -> dict:
        """The items the servo was made with (its ID among them), as a power-on sets them."""
        return dict(self._initial)

    @property
    def faults(self) -> dict[str, float]:
        """Injected faults and the sim time each ends (inf: until recovered)."""
        return dict(self._injected)

    @property
    def booting_until(self) -> float:
        """Sim time (s) until which the servo boots and answers nothing."""
        return self._boot_until

    @property
    def temperature(self) -> float:
        """°C, as Present Temperature reports it."""
        return self._temperature

    @property
    def time(self) -> float:
        """s: the servo's own clock, as far as it has simulated."""
        return self._time

    def _torque_available(self, hardware: bool = False) -> float:
        """Fraction of stall torque the motor may use now (Current/Torque Limit,
        and Goal Current in current-based position mode)."""
        settings = self.settings
        return settings.torque_hardware if hardware else settings.torque_limit

    def _torque_of(self, hardware: bool) -> float:
        table, spec = self.table, self.spec
        if spec.protocol == 1.0:
            return table.value("torque_limit") / 1023.0
        if spec.current_unit_ma is None:
            return table.value("pwm_limit") / 885.0
        ma = spec.current_unit_ma
        available = min(1.0, table.value("current_limit") * ma / spec.stall_current_ma)
        if not hardware and table.value("operating_mode") == 5:
            available = min(
                available, abs(table.value("goal_current")) * ma / spec.stall_current_ma
            )
        return available

    def _yield_velocity(self) -> float:
        if not self.external_load:
            return 0.0
        excess = abs(self.external_load) - self._torque_available()
        if excess <= 0.0:
            return 0.0
        return math.copysign(min(1.0, excess) * self.physics.speed, self._sign * self.external_load)

    @property
    def volts(self) -> float:
        """Input voltage (V); an injected voltage fault is a supply 2 V over the limit."""
        if "voltage" in self._injected:
            return self.table.value("max_voltage_limit") / 10 + 2.0
        return self.supply_voltage

    @property
    def load(self) -> float:
        """Motor torque, fraction of stall torque, signed in Present Position direction."""
        settings = self.settings
        return self._load(settings) if settings.torque_on else 0.0

    def _load(self, settings: Settings) -> float:
        limit = settings.torque_limit
        return max(
            -limit, min(limit, settings.inertia_per_accel * self.drive.accel - self.external_load)
        )

    def _conditions(self) -> set[str]:
        table = self.table
        # An overload is felt only while the motor drives against the load (torque on,
        # for OVERLOAD_S); the encoder, voltage and temperature are measured always.
        found = {f for f in ("encoder", "electrical_shock") if f in self._injected}
        if self._overload_s >= OVERLOAD_S:
            found.add("overload")
        if self._temperature > table.value("temperature_limit"):
            found.add("overheating")
        volts = self.volts
        lo, hi = table.value("min_voltage_limit") / 10, table.value("max_voltage_limit") / 10
        if not lo <= volts <= hi:
            found.add("voltage")
        return found

    def _check_conditions(self) -> None:
        """Latch what the Shutdown item selects; cut torque on a shutdown."""
        found = self._conditions()
        mask = self.table.value("shutdown")
        if self.spec.protocol == 2.0:
            latched = sum(HARDWARE_BITS[f] for f in found) & mask
            if latched:
                self.table.set(
                    "hardware_error_status", self.table.value("hardware_error_status") | latched
                )
        else:
            latched = sum(STATUS1_BITS.get(f, 0) for f in found) & mask
            self._p1_latched |= latched & STATUS1_BITS["overload"]
        if latched and self.torque_on:
            self.table.set("torque_enable", 0)
            self.drive.release()
            self._overload_s = 0.0
            self.torque_changes.append((self._time, False, self.table.value("goal_position")))

    @property
    def hardware_error(self) -> int:
        """Hardware Error Status bits (2.0) or the live status error bits (1.0)."""
        if self.spec.protocol == 2.0:
            return self.table.value("hardware_error_status")
        live = sum(STATUS1_BITS[f] for f in self._conditions() if f in STATUS1_BITS)
        return (live & ~STATUS1_BITS["overload"]) | self._p1_latched

    def error_byte(self, refusal: Refusal | None) -> int:
        """The status packet's error byte (2.0: Alert bit | error number; 1.0: bits)."""
        if self.spec.protocol == 2.0:
            return self.settings.alert | (int(refusal) if refusal else 0)
        return self.hardware_error | (refusal.bit1() if refusal else 0)

    def _publish(self) -> None:
        """Write the telemetry items from the physical state."""
        publish(self)

    # ---- instructions (protocol-neutral; sim.instructions frames them) ---------------

    def ping_params(self) -> bytes:
        number = self.table.value("model_number")
        if self.spec.protocol == 1.0:
            return b""
        return bytes([number & 0xFF, number >> 8, self.table.value("firmware_version")])

    def read_request(self, address: int, length: int) -> tuple[Refusal | None, bytes]:
        publish(self, address, length)
        data = self.table.data
        if address + length > len(data) or length == 0:
            return Refusal.ACCESS, b""
        low, high = self.table.indirect_span
        if address < high and low < address + length:
            self._read_through(address, length)
        return None, bytes(data[address : address + length])

    def _read_through(self, address: int, length: int) -> None:
        """The Indirect Data bytes in [address, address + length) filled with the bytes
        their Indirect Addresses name, as they are now."""
        table = self.table
        for at in range(address, address + length):
            if at in table.indirect:
                target = table.target(at)
                publish(self, target, 1)
                table.data[at] = table.data[target]

    def write_request(self, address: int, data: bytes, now: float) -> Refusal | None:
        """A write instruction: every touched item is checked before any is changed."""
        low, high = self.table.indirect_span
        if (
            address < high
            and low < address + len(data)
            and self._touches_indirect(address, len(data))
        ):
            return self._write_through(address, data, now)
        return self._write_direct(address, data, now)

    def _touches_indirect(self, address: int, length: int) -> bool:
        indirect = self.table.indirect
        return any(at in indirect for at in range(address, address + length))

    def _write_direct(self, address: int, data: bytes, now: float) -> Refusal | None:
        """A write of the items at `address` themselves (no Indirect Data among them)."""
        rule = write_rule(self, address, len(data))
        if rule.goal:  # the teleop case, every servo on every tick: the short path
            goal = int.from_bytes(data, "little", signed=rule.signed)
            refusal = value_refusal(rule, goal)
            if refusal is None:
                self.table.put_goal(address, data)
                self._on_goal(goal, now)
            return refusal
        refusal = check_write(self, address, data)
        if refusal is not None:
            return refusal
        table = self.table
        item = table.item_at(address)
        if item is not None and item.size == len(data):  # one whole item, as goals are
            before = table.poke_item(item, data)
            if item.name == "goal_position":
                self._on_goal(int.from_bytes(data, "little", signed=item.signed), now)
            elif before != data:
                self._on_write(item.name, now)
            return None
        old = bytes(table.data)
        table.poke(address, data)
        self._changed(old, address, len(data), now)
        return None

    def _write_through(self, address: int, data: bytes, now: float) -> Refusal | None:
        """A write that touches Indirect Data: each such byte goes where its Indirect
        Address points, bytes that land side by side as one write (four Indirect Data
        over Goal Position's four bytes are a write of Goal Position); each part is
        checked before any is written."""
        table = self.table
        parts: list[tuple[int, bytearray]] = []
        for k, byte in enumerate(data):
            at = address + k
            target = table.target(at) if at in table.indirect else at
            if parts and parts[-1][0] + len(parts[-1][1]) == target:
                parts[-1][1].append(byte)
            else:
                parts.append((target, bytearray([byte])))
        for target, chunk in parts:
            if target in table.indirect:  # Indirect Data that points at itself: a plain byte
                continue
            refusal = check_write(self, target, bytes(chunk))
            if refusal is not None:
                return refusal
        for target, chunk in parts:
            if target in table.indirect:
                table.poke(target, bytes(chunk))
            else:
                self._write_direct(target, bytes(chunk), now)
        return None

    def reg_write(self, address: int, data: bytes) -> Refusal | None:
        refusal = check_write(self, address, data)
        if refusal is None:
            self._registered = (address, bytes(data))
            self._set_registered(1)
        return refusal

    def action(self, now: float) -> Refusal | None:
        if self._registered is None:
            return None
        address, data = self._registered
        self._registered = None
        self._set_registered(0)
        return self.write_request(address, data, now)

    def _set_registered(self, flag: int) -> None:
        name = "registered_instruction" if self.spec.protocol == 2.0 else "registered"
        self.table.set(name, flag)

    def reboot(self, now: float) -> None:
        """Restart: RAM back to defaults, errors cleared, torque off, multi-turn lost."""
        keep = tuple(item.name for item in self.spec.items if item.address < self.spec.eeprom_end)
        position = self.table.value("present_position")
        self.table.reset(keep=keep)
        theta = self.theta_of(position) % self.spec.ticks_per_rev
        self.table.set("present_position", round(self.position_of(theta)))
        self.table.set("goal_position", round(self.position_of(theta)))
        self.drive = Drive(theta, self.physics.speed, self.physics.acceleration)
        self._overload_s = 0.0
        self._p1_latched = 0
        self._registered = None
        self._boot_until = now + BOOT_S
        self._last_comm = now
        self.torque_changes.append((now, False, self.table.value("goal_position")))
        self._check_conditions()
        self._publish()

    def factory_reset(self, option: int, now: float) -> None:
        """Factory reset: 0xFF everything, 0x01 all but ID, 0x02 all but ID and Baud Rate."""
        keep = {0x01: ("id",), 0x02: ("id", "baud_rate")}.get(option, ())
        kept = {name: self.table.value(name) for name in keep}
        self.table.reset(keep=("firmware_version",))
        for name, value in kept.items():
            self.table.set(name, value)
        self.reboot(now)

    def clear_multi_turn(self) -> Refusal | None:
        if self.drive.velocity:
            return Refusal.RESULT_FAIL
        self.drive.place(self.drive.theta % self.spec.ticks_per_rev)
        self._publish()
        return None

    # ---- side effects of accepted writes ---------------------------------------------

    def _changed(self, old: bytes, address: int, length: int, now: float) -> None:
        for item in self.table.items_at(address, length):
            before = int.from_bytes(old[item.address : item.address + item.size], "little")
            after = int.from_bytes(
                self.table.data[item.address : item.address + item.size], "little"
            )
            if before != after or item.name == "goal_position":
                self._on_write(item.name, now)

    def _on_write(self, name: str, now: float) -> None:
        table = self.table
        if name == "torque_enable":
            if self.torque_on:
                self._p1_latched = 0
                table.set("goal_position", round(self.position_of(self.drive.theta)))
                self._plan(table.value("goal_position"))
                self._last_comm = now
            else:
                self.drive.release()
            self.torque_changes.append((now, self.torque_on, table.value("goal_position")))
        elif name == "goal_position":
            self._on_goal(table.value("goal_position"), now)
        elif name == "bus_watchdog":
            self._last_comm = now
        elif name in ("homing_offset", "drive_mode"):
            self.drive.release()
        if name in CONDITION_ITEMS:
            self._check_conditions()

    def _on_goal(self, goal: int, now: float) -> None:
        self.received.append((now, goal))
        settings = self.settings
        if settings.torque_on:
            self._plan(goal, settings)

    def _plan(self, goal: int, settings: Settings | None = None) -> None:
        """A new goal position (table units): set the profile's limits and target."""
        settings = settings or self.settings
        if not settings.positioning:
            return  # velocity, current and PWM modes are not simulated: the horn holds
        vmax, amax = settings.profile or time_based_limits(self, goal, settings.timed)
        self.drive.plan(settings.sign * (goal - settings.offset), vmax, amax)
