"""Control tables of the simulated models, as the ROBOTIS e-Manual lists them.

An *item* is a named field of the control table: address, size (bytes),
access ("R" or "RW"), initial value and range, all in raw units (ticks,
0.229 rpm, ...). Items below `ModelSpec.eeprom_end` live in the EEPROM area.
A range bound given as an item name ("max_position_limit", "-pwm_limit")
follows that item's present value, as the e-Manual's "Min Position Limit(52) ~
Max Position Limit(48)" does; a value outside such a bound is a *limit*
refusal (Data Limit error), outside a fixed bound a *range* refusal.

Indirect Address n holds the address that Indirect Data n stands for (sim.servo reads
and writes through it); a read or write past the table's last item is refused
with an Access error.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field

from .errors import SimError

Bound = int | str


@dataclass(frozen=True, eq=False)  # identity hash: items are looked up per byte
class Item:
    """One control-table item: address, size (bytes), access, initial value, range (raw)."""

    name: str
    address: int
    size: int
    access: str
    default: int = 0
    lo: Bound = 0
    hi: Bound | None = None
    signed: bool = False

    @property
    def writable(self) -> bool:
        return self.access == "RW"


@dataclass(frozen=True)
class ItemValue:
    """A snapshot of one item: where it is, what it may hold, and its raw value now."""

    name: str
    address: int
    size: int
    access: str
    range: tuple[int, int]
    value: int
    eeprom: bool


@dataclass(frozen=True)
class ModelSpec:
    """What the simulator needs to know about one servo model.

    Physical figures are the data sheet's at the recommended voltage:
    no-load speed (rpm), stall torque (N m), the ticks per revolution and the
    position range (ticks) of position mode, and the unit of each telemetry item.
    """

    name: str
    model_number: int
    firmware: int
    protocol: float
    items: tuple[Item, ...]
    eeprom_end: int
    ticks_per_rev: float  # position ticks per revolution of the horn
    position_range: tuple[int, int]
    no_load_rpm: float
    voltage: float
    velocity_unit_rpm: float  # of Present Velocity / Profile Velocity / Moving Speed
    current_unit_ma: float | None = None  # Present Current unit; None: Present Load (0.1 %)
    stall_current_ma: float = 1500.0
    baud_rates: tuple[int, ...] = ()  # Protocol 2.0: Baud Rate item value -> bps
    fast_read_firmware: int = 45  # first firmware with fast sync/bulk read
    by_name: dict[str, Item] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        self.by_name.update({item.name: item for item in self.items})

    @property
    def centre(self) -> int:
        lo, hi = self.position_range
        return (lo + hi + 1) // 2

    def baud_rate(self, value: int) -> float:
        """Bits per second for a Baud Rate item value."""
        if self.protocol == 2.0:
            return float(self.baud_rates[value]) if value < len(self.baud_rates) else 0.0
        return {250: 2_250_000.0, 251: 2_500_000.0, 252: 3_000_000.0}.get(
            value, 2_000_000.0 / (value + 1)
        )

    def baud_value(self, bps: float) -> int:
        """The Baud Rate item value closest to `bps` (bits per second)."""
        candidates = range(len(self.baud_rates)) if self.protocol == 2.0 else range(255)
        return min(candidates, key=lambda v: abs(self.baud_rate(v) - bps))


_X_RAM = (  # RAM items every X-series model has alike
    # -1 (raw 0xFF) is the tripped state; only 0 ~ 127 may be written.
    Item("bus_watchdog", 98, 1, "RW", 0, 0, 127, signed=True),
    Item("goal_pwm", 100, 2, "RW", 0, "-pwm_limit", "pwm_limit", signed=True),
    Item("goal_velocity", 104, 4, "RW", 0, "-velocity_limit", "velocity_limit", signed=True),
    Item("profile_acceleration", 108, 4, "RW", 0, 0, 32767),
    Item("profile_velocity", 112, 4, "RW", 0, 0, 32767),
    Item("goal_position", 116, 4, "RW", 2048, -1_048_575, 1_048_575, signed=True),
    Item("realtime_tick", 120, 2, "R"),
    Item("moving", 122, 1, "R"),
    Item("moving_status", 123, 1, "R"),
    Item("present_pwm", 124, 2, "R", signed=True),
    Item("present_velocity", 128, 4, "R", signed=True),
    Item("present_position", 132, 4, "R", 2048, signed=True),
    Item("velocity_trajectory", 136, 4, "R", signed=True),
    Item("position_trajectory", 140, 4, "R", signed=True),
    Item("present_input_voltage", 144, 2, "R"),
    Item("present_temperature", 146, 1, "R"),
    Item("backup_ready", 147, 1, "R"),
)


def _x_series(
    name: str,
    number: int,
    *,
    baud_max: int,
    drive_max: int,
    protocols: tuple[int, int],
    temp: int,
    volt: tuple[int, int, int],
    current: int | None,
    velocity: tuple[int, int],
    gains: tuple[int, int, int, int],
    shutdown: int,
    pwm_slope: bool,
    indirect: tuple[tuple[int, int, int, int], ...],
) -> tuple[Item, ...]:
    """The X-series control table (Protocol 2.0) with one model's figures. indirect:
    its blocks of Indirect Address / Data items, (address of Indirect Address n, of
    Indirect Data n, how many, n of the first)."""
    vmax, vmin, vlo = volt
    items = [
        Item("model_number", 0, 2, "R", number),
        Item("model_information", 2, 4, "R"),
        Item("firmware_version", 6, 1, "R"),
        Item("id", 7, 1, "RW", 1, 0, 252),
        Item("baud_rate", 8, 1, "RW", 1, 0, baud_max),
        Item("return_delay_time", 9, 1, "RW", 250, 0, 254),
        Item("drive_mode", 10, 1, "RW", 0, 0, drive_max),
        Item("operating_mode", 11, 1, "RW", 3, 0, 16),
        Item("secondary_id", 12, 1, "RW", 255, 0, 255),
        Item("protocol_type", 13, 1, "RW", 2, *protocols),
        Item("homing_offset", 20, 4, "RW", 0, -1_044_479, 1_044_479, signed=True),
        Item("moving_threshold", 24, 4, "RW", 10, 0, 1023),
        Item("temperature_limit", 31, 1, "RW", temp, 0, 100),
        Item("max_voltage_limit", 32, 2, "RW", vmax, vlo, vmax),
        Item("min_voltage_limit", 34, 2, "RW", vmin, vlo, vmax),
        Item("pwm_limit", 36, 2, "RW", 885, 0, 885),
        Item("velocity_limit", 44, 4, "RW", velocity[0], 0, velocity[1]),
        Item("max_position_limit", 48, 4, "RW", 4095, 0, 4095),
        Item("min_position_limit", 52, 4, "RW", 0, 0, 4095),
        Item("startup_configuration", 60, 1, "RW", 0, 0, 3),
        Item("shutdown", 63, 1, "RW", shutdown, 0, 63),
        Item("torque_enable", 64, 1, "RW", 0, 0, 1),
        Item("led", 65, 1, "RW", 0, 0, 1),
        Item("status_return_level", 68, 1, "RW", 2, 0, 2),
        Item("registered_instruction", 69, 1, "R"),
        Item("hardware_error_status", 70, 1, "R"),
        Item("velocity_i_gain", 76, 2, "RW", gains[0], 0, 16383),
        Item("velocity_p_gain", 78, 2, "RW", gains[1], 0, 16383),
        Item("position_d_gain", 80, 2, "RW", gains[2], 0, 16383),
        Item("position_i_gain", 82, 2, "RW", 0, 0, 16383),
        Item("position_p_gain", 84, 2, "RW", gains[3], 0, 16383),
        Item("feedforward_2nd_gain", 88, 2, "RW", 0, 0, 16383),
        Item("feedforward_1st_gain", 90, 2, "RW", 0, 0, 16383),
        *_X_RAM,
    ]
    if current:
        items += [
            Item("present_current", 126, 2, "R", signed=True),
            Item("current_limit", 38, 2, "RW", current, 0, current),
            Item("goal_current", 102, 2, "RW", 0, "-current_limit", "current_limit", signed=True),
        ]
    else:
        items.append(Item("present_load", 126, 2, "R", signed=True))
    if pwm_slope:
        items.append(Item("pwm_slope", 62, 1, "RW", 140, 1, 255))
    items += _indirect_items(indirect)
    return tuple(sorted(items, key=lambda item: item.address))


def _indirect_items(blocks: tuple[tuple[int, int, int, int], ...]) -> list[Item]:
    """Indirect Address n (2 bytes, RW: the address Indirect Data n stands for, RAM
    only, from 64 to the table's last byte; by default Indirect Data n's own) and
    Indirect Data n (1 byte, RW: that address's byte, read and written through it)."""
    last = max(data + count - 1 for _, data, count, _ in blocks)
    items = []
    for address, data, count, first in blocks:
        for k in range(count):
            n = first + k
            items.append(
                Item(f"indirect_address_{n}", address + 2 * k, 2, "RW", data + k, 64, last)
            )
            items.append(Item(f"indirect_data_{n}", data + k, 1, "RW", 0, 0, 255))
    return items


def _protocol1(
    number: int, *, ticks: int, baud: int, temp: int, volt_max: int, mx: bool
) -> tuple[Item, ...]:
    """The AX / MX (Protocol 1.0) control table with one model's figures."""
    top = ticks - 1
    items = [
        Item("model_number", 0, 2, "R", number),
        Item("firmware_version", 2, 1, "R"),
        Item("id", 3, 1, "RW", 1, 0, 253),
        Item("baud_rate", 4, 1, "RW", baud, 0, 254),
        Item("return_delay_time", 5, 1, "RW", 250, 0, 254),
        Item("cw_angle_limit", 6, 2, "RW", 0, 0, top),
        Item("ccw_angle_limit", 8, 2, "RW", top, 0, top),
        Item("temperature_limit", 11, 1, "RW", temp, 0, 99),
        Item("min_voltage_limit", 12, 1, "RW", 60, 50, 250),
        Item("max_voltage_limit", 13, 1, "RW", volt_max, 50, 250),
        Item("max_torque", 14, 2, "RW", 1023, 0, 1023),
        Item("status_return_level", 16, 1, "RW", 2, 0, 2),
        Item("alarm_led", 17, 1, "RW", 36, 0, 127),
        Item("shutdown", 18, 1, "RW", 36, 0, 127),
        Item("torque_enable", 24, 1, "RW", 0, 0, 1),
        Item("led", 25, 1, "RW", 0, 0, 1),
        Item("goal_position", 30, 2, "RW", ticks // 2, 0, top),
        Item("moving_speed", 32, 2, "RW", 0, 0, 2047),
        Item("torque_limit", 34, 2, "RW", 1023, 0, 1023),
        Item("present_position", 36, 2, "R", ticks // 2),
        Item("present_speed", 38, 2, "R"),
        Item("present_load", 40, 2, "R"),
        Item("present_voltage", 42, 1, "R"),
        Item("present_temperature", 43, 1, "R"),
        Item("registered", 44, 1, "R"),
        Item("moving", 46, 1, "R"),
        Item("lock", 47, 1, "RW", 0, 0, 1),
        Item("punch", 48, 2, "RW", 0 if mx else 32, 0, 1023),
    ]
    if mx:
        items += [
            Item("multi_turn_offset", 20, 2, "RW", 0, -24576, 24576, signed=True),
            Item("resolution_divider", 22, 1, "RW", 1, 1, 4),
            Item("d_gain", 26, 1, "RW", 0, 0, 254),
            Item("i_gain", 27, 1, "RW", 0, 0, 254),
            Item("p_gain", 28, 1, "RW", 32, 0, 254),
            Item("realtime_tick", 50, 2, "R"),
            Item("goal_acceleration", 73, 1, "RW", 0, 0, 254),
        ]
    else:
        items += [
            Item("cw_compliance_margin", 26, 1, "RW", 1, 0, 255),
            Item("ccw_compliance_margin", 27, 1, "RW", 1, 0, 255),
            Item("cw_compliance_slope", 28, 1, "RW", 32, 0, 254),
            Item("ccw_compliance_slope", 29, 1, "RW", 32, 0, 254),
        ]
    return tuple(sorted(items, key=lambda item: item.address))


_BAUD_X = (9600, 57600, 115200, 1_000_000, 2_000_000, 3_000_000, 4_000_000, 4_500_000)

_X_SHARED = {  # every X-series model here alike
    "eeprom_end": 64,
    "ticks_per_rev": 4096,
    "position_range": (0, 4095),
    "velocity_unit_rpm": 0.229,
}


def _x_model(
    name: str,
    number: int,
    table: dict,
    *,
    no_load_rpm: float,
    voltage: float,
    current_unit_ma: float | None,
    stall_current_ma: float,
    baud_rates: tuple[int, ...],
) -> ModelSpec:
    """An X-series ModelSpec (firmware 46, Protocol 2.0): its name and model number once,
    `table` the keyword arguments of its control table (_x_series)."""
    return ModelSpec(
        name,
        number,
        46,
        2.0,
        _x_series(name, number, **table),
        no_load_rpm=no_load_rpm,
        voltage=voltage,
        current_unit_ma=current_unit_ma,
        stall_current_ma=stall_current_ma,
        baud_rates=baud_rates,
        **_X_SHARED,
    )


MODELS: dict[str, ModelSpec] = {
    spec.name: spec
    for spec in (
        _x_model(
            "XL330-M288",
            1200,
            dict(
                baud_max=6,
                drive_max=5,
                protocols=(2, 22),
                temp=70,
                volt=(70, 35, 31),
                current=1750,
                velocity=(445, 2047),
                gains=(1600, 180, 0, 400),
                shutdown=53,
                pwm_slope=True,
                indirect=((168, 208, 20, 1),),
            ),
            no_load_rpm=103.0,
            voltage=5.0,
            current_unit_ma=1.0,
            stall_current_ma=1470.0,
            baud_rates=_BAUD_X[:7],
        ),
        _x_model(
            "XC330-M288",
            1240,
            dict(
                baud_max=6,
                drive_max=5,
                protocols=(2, 22),
                temp=70,
                volt=(70, 35, 31),
                current=2352,
                velocity=(350, 2047),
                gains=(1600, 50, 500, 1100),
                shutdown=52,
                pwm_slope=True,
                indirect=((168, 208, 20, 1),),
            ),
            no_load_rpm=81.0,
            voltage=5.0,
            current_unit_ma=1.0,
            stall_current_ma=1800.0,
            baud_rates=_BAUD_X[:7],
        ),
        _x_model(
            "XL430-W250",
            1060,
            dict(
                baud_max=7,
                drive_max=13,
                protocols=(1, 2),
                temp=72,
                volt=(140, 60, 60),
                current=None,
                velocity=(265, 1023),
                gains=(1000, 100, 4000, 640),
                shutdown=52,
                pwm_slope=False,
                indirect=((168, 224, 28, 1), (578, 634, 28, 29)),
            ),
            no_load_rpm=57.0,
            voltage=11.1,
            current_unit_ma=None,
            stall_current_ma=1300.0,
            baud_rates=_BAUD_X,
        ),
        _x_model(
            "XM430-W350",
            1020,
            dict(
                baud_max=7,
                drive_max=13,
                protocols=(1, 2),
                temp=80,
                volt=(160, 95, 95),
                current=1193,
                velocity=(200, 1023),
                gains=(1920, 100, 0, 800),
                shutdown=52,
                pwm_slope=False,
                indirect=((168, 224, 28, 1), (578, 634, 28, 29)),
            ),
            no_load_rpm=46.0,
            voltage=12.0,
            current_unit_ma=2.69,
            stall_current_ma=2300.0,
            baud_rates=_BAUD_X,
        ),
        ModelSpec(
            "AX-12A",
            12,
            24,
            1.0,
            _protocol1(12, ticks=1024, baud=1, temp=70, volt_max=140, mx=False),
            eeprom_end=24,
            ticks_per_rev=1024 * 360 / 300,
            position_range=(0, 1023),
            no_load_rpm=59.0,
            voltage=11.1,
            velocity_unit_rpm=0.111,
            stall_current_ma=1500.0,
        ),
        ModelSpec(
            "MX-28",
            29,
            41,
            1.0,
            _protocol1(29, ticks=4096, baud=34, temp=80, volt_max=160, mx=True),
            eeprom_end=24,
            ticks_per_rev=4096,
            position_range=(0, 4095),
            no_load_rpm=55.0,
            voltage=12.0,
            velocity_unit_rpm=0.114,
            stall_current_ma=1400.0,
        ),
    )
}


def model_spec(name: str) -> ModelSpec:
    """The ModelSpec of a model name ("XL330-M288"); SimError naming the known ones."""
    try:
        return MODELS[name]
    except KeyError:
        known = ", ".join(MODELS)
        raise SimError(f"unknown servo model {name!r} (known: {known})") from None


class ControlTable(Mapping[str, ItemValue]):
    """The bytes of one servo's control table, with items by snake_case e-Manual name.

    `table["goal_position"]` is an ItemValue snapshot (address, size, access,
    range, raw value); `value(name)` / `set(name, raw)` are the fast paths the
    servo uses. Values are little-endian; signed items are two's complement.
    """

    def __init__(self, spec: ModelSpec) -> None:
        self.spec = spec
        end = max(item.address + item.size for item in spec.items)
        self.data = bytearray(end)
        self._by_address = {item.address: item for item in spec.items}
        self._byte_owner: list[Item | None] = [None] * end
        for item in spec.items:
            self._byte_owner[item.address : item.address + item.size] = [item] * item.size
        # Indirect Data n's address -> Indirect Address n's (sim.servo reads and writes
        # through them)
        self.indirect = {
            item.address: self._address_of(item.name.replace("data", "address"))
            for item in spec.items
            if item.name.startswith("indirect_data_")
        }
        self.indirect_span = (
            (min(self.indirect), max(self.indirect) + 1) if self.indirect else (0, 0)
        )
        # RW items but Goal Position: telemetry and sim.sync_kernel write behind its back
        self._memo: dict[str, int] = {}
        self.version = 0  # counts changes to items other than Goal Position (and touch())
        # Counts them too, shared by the tables of one bus (sim.bus: any change, at a look)
        self.changes = [0]
        self.reset()

    def _address_of(self, name: str) -> int:
        return next(item.address for item in self.spec.items if item.name == name)

    def target(self, address: int) -> int:
        """The address Indirect Data at `address` stands for (its Indirect Address)."""
        at = self.indirect[address]
        return self.data[at] | self.data[at + 1] << 8

    def reset(self, keep: tuple[str, ...] = ()) -> None:
        """Every item back to its initial value, except the items named in `keep`."""
        kept = {name: self.value(name) for name in keep}
        self.poke(0, bytes(len(self.data)))
        for item in self.spec.items:
            self.set(item.name, kept.get(item.name, item.default))
        self.set("firmware_version", kept.get("firmware_version", self.spec.firmware))

    def item(self, name: str) -> Item:
        try:
            return self.spec.by_name[name]
        except KeyError:
            raise SimError(f"{self.spec.name} has no control-table item {name!r}") from None

    def value(self, name: str) -> int:
        """The item's raw value (signed items as signed ints)."""
        memo = self._memo.get(name)
        if memo is not None:
            return memo
        item = self.spec.by_name[name]
        raw = int.from_bytes(self.data[item.address : item.address + item.size], "little")
        if item.signed and raw >= 1 << (8 * item.size - 1):
            raw -= 1 << (8 * item.size)
        if item.access == "RW" and name != "goal_position":  # (sim.sync_kernel writes it)
            self._memo[name] = raw
        return raw

    def set(self, name: str, value: int) -> None:
        item = self.spec.by_name[name]
        raw = int(value) & ((1 << (8 * item.size)) - 1)
        self.data[item.address : item.address + item.size] = raw.to_bytes(item.size, "little")
        self._memo.pop(name, None)
        if name != "goal_position":
            self.touch()

    def poke(self, address: int, data: bytes) -> None:
        """Write raw bytes at an address (every item they touch changes)."""
        self.data[address : address + len(data)] = data
        for item in self.items_at(address, len(data)):
            self._memo.pop(item.name, None)
            if item.name != "goal_position":
                self.touch()

    def poke_item(self, item: Item, data: bytes) -> bytes:
        """Write one whole item's raw bytes; returns the bytes it held before."""
        start, stop = item.address, item.address + item.size
        before = bytes(self.data[start:stop])
        if before != data:
            self.data[start:stop] = data
            self._memo.pop(item.name, None)
            if item.name != "goal_position":
                self.touch()
        return before

    def touch(self) -> None:
        """Count a change (of an item other than Goal Position, or one made outside the
        table that readers of `version` must see: sim.servo's kernel inputs)."""
        self.version += 1
        self.changes[0] += 1

    def put_goal(self, address: int, data: bytes) -> None:
        """Write Goal Position's raw bytes at its address (which the caller knows)."""
        self.data[address : address + len(data)] = data

    def bounds(self, item: Item) -> tuple[int, int]:
        """The item's range now (raw), resolving bounds that follow other items."""

        def resolve(bound: Bound | None, default: int) -> int:
            if bound is None:
                return default
            if isinstance(bound, int):
                return bound
            sign = -1 if bound.startswith("-") else 1
            return sign * self.value(bound.lstrip("-"))

        full = 1 << (8 * item.size)
        lo_default, hi_default = (-full // 2, full // 2 - 1) if item.signed else (0, full - 1)
        return resolve(item.lo, lo_default), resolve(item.hi, hi_default)

    def items_at(self, address: int, length: int) -> list[Item]:
        """Items that overlap the byte range [address, address + length)."""
        item = self._by_address.get(address)
        if item is not None and item.size == length:
            return [item]
        owners = self._byte_owner[max(0, address) : address + length]
        return list(dict.fromkeys(item for item in owners if item is not None))

    def item_at(self, address: int) -> Item | None:
        return self._by_address.get(address)

    def snapshot(self, item: Item) -> ItemValue:
        return ItemValue(
            item.name,
            item.address,
            item.size,
            item.access,
            self.bounds(item),
            self.value(item.name),
            item.address < self.spec.eeprom_end,
        )

    def __getitem__(self, name: str) -> ItemValue:
        return self.snapshot(self.item(name))

    def __iter__(self) -> Iterator[str]:
        return iter(item.name for item in self.spec.items)

    def __len__(self) -> int:
        return len(self.spec.items)
