"""What the host needs to know of each servo model: resolution, range, addresses, units.

Figures are the ROBOTIS e-Manual's (control table of each model) and the data
sheets' (no-load speed at the recommended voltage). Items are (address, size,
signed, access, range, unit); addresses below `eeprom_end` are EEPROM
(X-series: written only with torque off). Kept apart from sim's tables on
purpose: the simulator checks us.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import SpecError


@dataclass(frozen=True)
class Item:
    """One control-table item: address, size (bytes), signed; access ("R" or "RW"); the
    raw range the e-Manual gives it (low, high; None where it follows another item,
    as Goal Position follows the position limits); its unit, as the e-Manual writes
    it ("" for a plain number or a code)."""

    address: int
    size: int
    signed: bool = False
    access: str = "RW"
    low: int | None = None
    high: int | None = None
    unit: str = ""

    @property
    def writable(self) -> bool:
        return self.access == "RW"

    @property
    def bounds(self) -> tuple[int, int]:
        """(low, high) raw: the e-Manual's range, else what the item's size holds."""
        bits = 8 * self.size
        low = self.low if self.low is not None else (-(1 << (bits - 1)) if self.signed else 0)
        top = (1 << (bits - 1 if self.signed else bits)) - 1
        return low, self.high if self.high is not None else top


def _rw(address: int, size: int, low=None, high=None, unit: str = "", signed=False) -> Item:
    return Item(address, size, signed, "RW", low, high, unit)


def _r(address: int, size: int, unit: str = "", signed: bool = False) -> Item:
    return Item(address, size, signed, "R", None, None, unit)


ACCELERATION_TIME = 0.25  # s from rest to the no-load speed at the default acceleration


@dataclass(frozen=True)
class ServoModel:
    """One model: `ticks_per_rev` (ticks per horn revolution), position range in
    ticks, no-load speed (rpm), the velocity unit of its items (rpm), how it reports
    load, and its control-table items by snake_case e-Manual name."""

    name: str
    number: int
    protocol: float
    ticks_per_rev: float
    position_range: tuple[int, int]
    no_load_rpm: float
    velocity_unit_rpm: float
    load_item: str  # "present_current", "present_load" (0.1 %) or "present_load" (10-bit)
    items: dict[str, Item]
    eeprom_end: int
    extended_position: bool = False
    velocity_limit_max: int = 1023
    fast_read_firmware: int = 45
    baud_rates: tuple[int, ...] = ()  # Protocol 2.0: the Baud Rate item's values, in bps

    def supports_baudrate(self, bps: int) -> bool:
        """Whether the servo's Baud Rate item can select `bps` (Protocol 1.0: 2 Mbps /
        (value + 1) within 3 %, as the e-Manual's table does, plus the MX's 2.25, 2.5
        and 3 Mbps)."""
        if self.baud_rates:
            return bps in self.baud_rates
        if self.name.startswith("MX") and bps in (2_250_000, 2_500_000, 3_000_000):
            return True
        first = 0 if self.name.startswith("MX") else 1  # an AX tops out at 1 Mbps
        return any(abs(2_000_000 / (v + 1) - bps) <= 0.03 * bps for v in range(first, 250))

    @property
    def centre(self) -> int:
        lo, hi = self.position_range
        return (lo + hi + 1) // 2

    @property
    def rad_per_tick(self) -> float:
        return 2.0 * math.pi / self.ticks_per_rev

    @property
    def no_load_speed(self) -> float:
        """rad/s."""
        return self.no_load_rpm * 2.0 * math.pi / 60.0

    @property
    def acceleration_limit(self) -> float:
        """rad/s²: the default acceleration bound, the no-load speed reached in
        ACCELERATION_TIME. The e-Manuals give no figure for a loaded horn; this one is
        conservative for a puppet's limbs and is overridden per servo."""
        return self.no_load_speed / ACCELERATION_TIME

    @property
    def rad_s_per_unit(self) -> float:
        """rad/s per unit of Velocity Limit / Profile Velocity / Present Velocity."""
        return self.velocity_unit_rpm * 2.0 * math.pi / 60.0

    def item(self, name: str) -> Item:
        try:
            return self.items[name]
        except KeyError:
            raise SpecError(f"{self.name} has no control-table item {name!r}") from None

    def is_eeprom(self, name: str) -> bool:
        return self.item(name).address < self.eeprom_end


def _x_items(current: bool, velocity_max: int, baud_max: int, is_330: bool) -> dict[str, Item]:
    """An X-series control table (e-Manual: XL330-M288, XL430-W250, XM430-W350); the
    330s have a PWM Slope and fewer Drive Mode bits."""
    items = {
        "model_number": _r(0, 2),
        "model_information": _r(2, 4),
        "firmware_version": _r(6, 1),
        "id": _rw(7, 1, 0, 252),
        "baud_rate": _rw(8, 1, 0, baud_max),
        "return_delay_time": _rw(9, 1, 0, 254, "2 us"),
        "drive_mode": _rw(10, 1, 0, 5 if is_330 else 13),
        "operating_mode": _rw(11, 1, 0, 16),
        "secondary_id": _rw(12, 1, 0, 255),
        "protocol_type": _rw(13, 1),  # 1 or 2 (the 430s), 2 or 20-22 (the 330s)
        "homing_offset": _rw(20, 4, -1_044_479, 1_044_479, "pulse", signed=True),
        "moving_threshold": _rw(24, 4, 0, 1023, "0.229 rpm"),
        "temperature_limit": _rw(31, 1, 0, 100, "1 C"),
        "max_voltage_limit": _rw(32, 2, None, None, "0.1 V"),
        "min_voltage_limit": _rw(34, 2, None, None, "0.1 V"),
        "pwm_limit": _rw(36, 2, 0, 885, "0.113 %"),
        "velocity_limit": _rw(44, 4, 0, velocity_max, "0.229 rpm"),
        "max_position_limit": _rw(48, 4, 0, 4095, "pulse"),
        "min_position_limit": _rw(52, 4, 0, 4095, "pulse"),
        "startup_configuration": _rw(60, 1, 0, 3),
        "shutdown": _rw(63, 1, 0, 63),
        "torque_enable": _rw(64, 1, 0, 1),
        "led": _rw(65, 1, 0, 1),
        "status_return_level": _rw(68, 1, 0, 2),
        "registered_instruction": _r(69, 1),
        "hardware_error_status": _r(70, 1),
        "velocity_i_gain": _rw(76, 2, 0, 16383),
        "velocity_p_gain": _rw(78, 2, 0, 16383),
        "position_d_gain": _rw(80, 2, 0, 16383),
        "position_i_gain": _rw(82, 2, 0, 16383),
        "position_p_gain": _rw(84, 2, 0, 16383),
        "feedforward_2nd_gain": _rw(88, 2, 0, 16383),
        "feedforward_1st_gain": _rw(90, 2, 0, 16383),
        "bus_watchdog": _rw(98, 1, 0, 127, "20 ms", signed=True),
        "goal_pwm": _rw(100, 2, None, None, "0.113 %", signed=True),
        "goal_velocity": _rw(104, 4, None, None, "0.229 rpm", signed=True),
        "profile_acceleration": _rw(108, 4, 0, 32767, "214.577 rev/min^2"),
        "profile_velocity": _rw(112, 4, 0, 32767, "0.229 rpm"),
        "goal_position": _rw(116, 4, None, None, "pulse", signed=True),
        "realtime_tick": _r(120, 2, "1 ms"),
        "moving": _r(122, 1),
        "moving_status": _r(123, 1),
        "present_pwm": _r(124, 2, "0.113 %", signed=True),
        "present_velocity": _r(128, 4, "0.229 rpm", signed=True),
        "present_position": _r(132, 4, "pulse", signed=True),
        "velocity_trajectory": _r(136, 4, "0.229 rpm", signed=True),
        "position_trajectory": _r(140, 4, "pulse", signed=True),
        "present_input_voltage": _r(144, 2, "0.1 V"),
        "present_temperature": _r(146, 1, "1 C"),
        "backup_ready": _r(147, 1),
    }
    if current:
        items |= {
            "current_limit": _rw(38, 2, 0, None, "mA"),
            "goal_current": _rw(102, 2, None, None, "mA", signed=True),
            "present_current": _r(126, 2, "mA", signed=True),
        }
    else:
        items["present_load"] = _r(126, 2, "0.1 %", signed=True)
    if is_330:
        items["pwm_slope"] = _rw(62, 1, 1, 255, "3.955 mV/ms")
    return items


def _p1_items(mx: bool) -> dict[str, Item]:
    """A Protocol 1.0 control table (e-Manual: AX-12A, MX-28)."""
    top = 4095 if mx else 1023
    items = {
        "model_number": _r(0, 2),
        "firmware_version": _r(2, 1),
        "id": _rw(3, 1, 0, 253),
        "baud_rate": _rw(4, 1, 0, 254),
        "return_delay_time": _rw(5, 1, 0, 254, "2 us"),
        "cw_angle_limit": _rw(6, 2, 0, top, "pulse"),
        "ccw_angle_limit": _rw(8, 2, 0, top, "pulse"),
        "temperature_limit": _rw(11, 1, 0, 99, "1 C"),
        "min_voltage_limit": _rw(12, 1, 50, 250, "0.1 V"),
        "max_voltage_limit": _rw(13, 1, 50, 250, "0.1 V"),
        "max_torque": _rw(14, 2, 0, 1023, "0.1 %"),
        "status_return_level": _rw(16, 1, 0, 2),
        "alarm_led": _rw(17, 1, 0, 127),
        "shutdown": _rw(18, 1, 0, 127),
        "torque_enable": _rw(24, 1, 0, 1),
        "led": _rw(25, 1, 0, 1),
        "goal_position": _rw(30, 2, 0, top, "pulse"),
        "moving_speed": _rw(32, 2, 0, 2047, "0.111 rpm" if not mx else "0.114 rpm"),
        "torque_limit": _rw(34, 2, 0, 1023, "0.1 %"),
        "present_position": _r(36, 2, "pulse"),
        "present_speed": _r(38, 2, "0.111 rpm" if not mx else "0.114 rpm"),
        "present_load": _r(40, 2, "0.1 %"),
        "present_voltage": _r(42, 1, "0.1 V"),
        "present_temperature": _r(43, 1, "1 C"),
        "registered": _r(44, 1),
        "moving": _r(46, 1),
        "lock": _rw(47, 1, 0, 1),
        "punch": _rw(48, 2, 0, 1023),
    }
    if mx:
        items |= {
            "d_gain": _rw(26, 1, 0, 254),
            "i_gain": _rw(27, 1, 0, 254),
            "p_gain": _rw(28, 1, 0, 254),
            "goal_acceleration": _rw(73, 1, 0, 254, "8.583 deg/s^2"),
        }
    else:
        items |= {
            "cw_compliance_margin": _rw(26, 1, 0, 255, "pulse"),
            "ccw_compliance_margin": _rw(27, 1, 0, 255, "pulse"),
            "cw_compliance_slope": _rw(28, 1, 0, 254),
            "ccw_compliance_slope": _rw(29, 1, 0, 254),
        }
    return items


BAUD_X = (9600, 57600, 115200, 1_000_000, 2_000_000, 3_000_000, 4_000_000)
BAUD_X_FAST = (*BAUD_X, 4_500_000)  # the XL430 and XM430 also have 4.5 Mbps


def _x_model(
    name: str,
    number: int,
    no_load_rpm: float,
    current: bool,
    velocity_limit_max: int,
    baud_rates: tuple[int, ...] = BAUD_X,
) -> ServoModel:
    """An X-series model: 4096 ticks a turn, Protocol 2.0, extended position mode."""
    return ServoModel(
        name,
        number,
        2.0,
        4096,
        (0, 4095),
        no_load_rpm,
        0.229,
        "present_current" if current else "present_load",
        _x_items(current, velocity_limit_max, len(baud_rates) - 1, baud_rates is BAUD_X),
        64,
        extended_position=True,
        velocity_limit_max=velocity_limit_max,
        baud_rates=baud_rates,
    )


MODELS: dict[str, ServoModel] = {
    model.name: model
    for model in (
        _x_model("XL330-M288", 1200, 103.0, current=True, velocity_limit_max=2047),
        _x_model("XC330-M288", 1240, 81.0, current=True, velocity_limit_max=2047),
        _x_model("XL430-W250", 1060, 57.0, False, 1023, BAUD_X_FAST),
        _x_model("XM430-W350", 1020, 46.0, True, 1023, BAUD_X_FAST),
        ServoModel(
            "AX-12A",
            12,
            1.0,
            1024 * 360 / 300,
            (0, 1023),
            59.0,
            0.111,
            "present_load",
            _p1_items(False),
            24,
        ),
        ServoModel(
            "MX-28", 29, 1.0, 4096, (0, 4095), 55.0, 0.114, "present_load", _p1_items(True), 24
        ),
    )
}
BY_NUMBER = {model.number: model for model in MODELS.values()}


def servo_model(name: str) -> ServoModel:
    """The ServoModel called `name`; SpecError listing the known ones."""
    try:
        return MODELS[name]
    except KeyError:
        raise SpecError(f"unknown servo model {name!r} (known: {', '.join(MODELS)})") from None


def model_name(number: int) -> str:
    model = BY_NUMBER.get(number)
    return model.name if model else f"unknown model {number}"
