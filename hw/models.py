"""What the host needs to know of each servo model: resolution, range, addresses, units.

Figures are the ROBOTIS e-Manual's (control table of each model) and the data
sheets' (no-load speed at the recommended voltage). Items are (address, size,
signed); addresses below `eeprom_end` are EEPROM (X-series: written only with
torque off). Kept apart from sim's tables on purpose: the simulator checks us.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import SpecError


@dataclass(frozen=True)
class Item:
    address: int
    size: int
    signed: bool = False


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
        if self.protocol == 2.0:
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


def _x_items(current: bool) -> dict[str, Item]:
    items = {
        "model_number": Item(0, 2),
        "firmware_version": Item(6, 1),
        "id": Item(7, 1),
        "baud_rate": Item(8, 1),
        "return_delay_time": Item(9, 1),
        "drive_mode": Item(10, 1),
        "operating_mode": Item(11, 1),
        "protocol_type": Item(13, 1),
        "homing_offset": Item(20, 4, True),
        "moving_threshold": Item(24, 4),
        "temperature_limit": Item(31, 1),
        "max_voltage_limit": Item(32, 2),
        "min_voltage_limit": Item(34, 2),
        "pwm_limit": Item(36, 2),
        "velocity_limit": Item(44, 4),
        "max_position_limit": Item(48, 4),
        "min_position_limit": Item(52, 4),
        "shutdown": Item(63, 1),
        "torque_enable": Item(64, 1),
        "led": Item(65, 1),
        "status_return_level": Item(68, 1),
        "hardware_error_status": Item(70, 1),
        "velocity_i_gain": Item(76, 2),
        "velocity_p_gain": Item(78, 2),
        "position_d_gain": Item(80, 2),
        "position_i_gain": Item(82, 2),
        "position_p_gain": Item(84, 2),
        "feedforward_2nd_gain": Item(88, 2),
        "feedforward_1st_gain": Item(90, 2),
        "bus_watchdog": Item(98, 1, True),
        "goal_pwm": Item(100, 2, True),
        "goal_velocity": Item(104, 4, True),
        "profile_acceleration": Item(108, 4),
        "profile_velocity": Item(112, 4),
        "goal_position": Item(116, 4, True),
        "moving": Item(122, 1),
        "present_pwm": Item(124, 2, True),
        "present_velocity": Item(128, 4, True),
        "present_position": Item(132, 4, True),
        "present_input_voltage": Item(144, 2),
        "present_temperature": Item(146, 1),
    }
    if current:
        items |= {
            "current_limit": Item(38, 2),
            "goal_current": Item(102, 2, True),
            "present_current": Item(126, 2, True),
        }
    else:
        items["present_load"] = Item(126, 2, True)
    return items


def _p1_items(mx: bool) -> dict[str, Item]:
    items = {
        "model_number": Item(0, 2),
        "firmware_version": Item(2, 1),
        "id": Item(3, 1),
        "baud_rate": Item(4, 1),
        "return_delay_time": Item(5, 1),
        "cw_angle_limit": Item(6, 2),
        "ccw_angle_limit": Item(8, 2),
        "temperature_limit": Item(11, 1),
        "min_voltage_limit": Item(12, 1),
        "max_voltage_limit": Item(13, 1),
        "max_torque": Item(14, 2),
        "status_return_level": Item(16, 1),
        "alarm_led": Item(17, 1),
        "shutdown": Item(18, 1),
        "torque_enable": Item(24, 1),
        "led": Item(25, 1),
        "goal_position": Item(30, 2),
        "moving_speed": Item(32, 2),
        "torque_limit": Item(34, 2),
        "present_position": Item(36, 2),
        "present_speed": Item(38, 2),
        "present_load": Item(40, 2),
        "present_voltage": Item(42, 1),
        "present_temperature": Item(43, 1),
        "moving": Item(46, 1),
        "lock": Item(47, 1),
        "punch": Item(48, 2),
    }
    if mx:
        items |= {
            "d_gain": Item(26, 1),
            "i_gain": Item(27, 1),
            "p_gain": Item(28, 1),
            "goal_acceleration": Item(73, 1),
        }
    else:
        items |= {
            "cw_compliance_margin": Item(26, 1),
            "ccw_compliance_margin": Item(27, 1),
            "cw_compliance_slope": Item(28, 1),
            "ccw_compliance_slope": Item(29, 1),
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
        _x_items(current),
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
