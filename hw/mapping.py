"""One joint's servo, and the map between its angle (rad) and the servo's ticks.

    ticks = offset + direction · angle / rad_per_tick

`offset` (ticks at angle 0, default the model's centre) and `direction` (+1 /
−1) are applied on the host: the servo's own Homing Offset and Drive Mode
reverse bit stay at 0, so what the host reads is the raw encoder. Joint limits
(rad) become tick limits rounded inward, so a goal inside the tick limits is
always inside [min_angle, max_angle].
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from .errors import SpecError
from .models import ServoModel, servo_model
from .protocol import protocol_for

EXTENDED_TICKS = 1_048_575  # Goal Position range in extended position mode (X-series)
MANAGED = frozenset(
    {  # items ServoChain.connect() sets itself
        "id",
        "baud_rate",
        "protocol_type",
        "return_delay_time",
        "homing_offset",
        "min_position_limit",
        "max_position_limit",
        "cw_angle_limit",
        "ccw_angle_limit",
        "velocity_limit",
        "torque_enable",
        "goal_position",
        "bus_watchdog",
    }
)


@dataclass(frozen=True)
class ServoSpec:
    """Which servo drives a joint and how: see the module docstring for the map.

    min/max_angle: rad (default: the servo's own range; ±inf both: a continuous
    joint, in extended position mode); velocity_limit: rad/s (default: the
    model's no-load speed); acceleration_limit: rad/s² (default: the model's,
    ServoModel.acceleration_limit), for planned moves; settings: control-table
    items (raw values) written on connect, e.g. {"operating_mode": 5,
    "current_limit": 600, "position_p_gain": 900}.
    """

    joint: str
    id: int
    model: str
    offset: int | None = None
    direction: int = 1
    min_angle: float | None = None
    max_angle: float | None = None
    velocity_limit: float | None = None
    settings: Mapping[str, int] | None = None
    acceleration_limit: float | None = None
    servo: ServoModel = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        where = f"joint {self.joint!r}"
        if not isinstance(self.joint, str) or not self.joint:
            raise SpecError(f"joint name {self.joint!r} is not a non-empty string")
        try:
            servo = servo_model(self.model)
        except SpecError as error:
            raise SpecError(f"{where}: {error}") from None
        object.__setattr__(self, "servo", servo)
        self._check_types(where)
        top = protocol_for(servo.protocol).top_id
        if not 0 <= self.id <= top:
            raise SpecError(f"{where}: servo ID {self.id!r} is outside 0-{top}")
        if self.direction not in (1, -1):
            raise SpecError(f"{where}: direction {self.direction!r} is not +1 or -1")
        self._check_offset(where)
        self._check_range(where)
        self._check_velocity(where)
        self._check_acceleration(where)
        self._check_settings(where)

    def _check_types(self, where: str) -> None:
        """Numbers that are numbers (True is an int to Python, not an ID), a mapping of
        settings; SpecError naming the field and the value otherwise."""
        integers = {"id": self.id, "direction": self.direction}
        if self.offset is not None:
            integers["offset"] = self.offset
        for name, value in integers.items():
            if isinstance(value, bool) or not isinstance(value, int):
                raise SpecError(f"{where}: {name} {value!r} is not an integer")
        numbers = {
            "min_angle": self.min_angle,
            "max_angle": self.max_angle,
            "velocity_limit": self.velocity_limit,
            "acceleration_limit": self.acceleration_limit,
        }
        for name, value in numbers.items():
            if value is not None and (
                isinstance(value, bool) or not isinstance(value, int | float)
            ):
                raise SpecError(f"{where}: {name} {value!r} is not a number")
        if self.settings is not None and not isinstance(self.settings, Mapping):
            raise SpecError(
                f"{where}: settings {self.settings!r} is not a mapping of item names to values"
            )

    def _check_offset(self, where: str) -> None:
        lo, hi = (-EXTENDED_TICKS, EXTENDED_TICKS) if self.continuous else self.servo.position_range
        if self.offset is not None and not (
            isinstance(self.offset, int) and lo <= self.offset <= hi
        ):
            raise SpecError(f"{where}: offset {self.offset!r} ticks is outside {lo}-{hi}")

    def _check_range(self, where: str) -> None:
        if self.continuous:
            if not self.servo.extended_position:
                raise SpecError(
                    f"{where}: a continuous joint needs extended position mode, "
                    f"which the {self.model} does not have"
                )
            return
        for angle in (self.min_angle, self.max_angle):
            if angle is not None and (
                not isinstance(angle, int | float) or not math.isfinite(angle)
            ):
                raise SpecError(
                    f"{where}: limit {angle!r} rad is not a finite number "
                    "(both -inf and inf make a continuous joint)"
                )
        low, high = self.angle_range
        full_low, full_high = self._servo_angle_range()
        if not low < high:
            raise SpecError(f"{where}: min_angle {low:.4f} rad is not below max_angle {high:.4f}")
        tolerance = self.servo.rad_per_tick / 2
        if low < full_low - tolerance or high > full_high + tolerance:
            raise SpecError(
                f"{where}: limits [{low:.4f}, {high:.4f}] rad are outside the {self.model}'s "
                f"range [{full_low:.4f}, {full_high:.4f}] rad at offset {self.ticks_offset}"
            )

    def _check_velocity(self, where: str) -> None:
        top = self.servo.no_load_speed
        limit = self.velocity_limit
        if limit is not None and not (math.isfinite(limit) and 0 < limit <= top * (1 + 1e-9)):
            raise SpecError(
                f"{where}: velocity_limit {self.velocity_limit!r} rad/s is not in "
                f"(0, {top:.3f}], the {self.model}'s no-load speed"
            )

    def _check_acceleration(self, where: str) -> None:
        limit = self.acceleration_limit
        if limit is not None and not (math.isfinite(limit) and limit > 0):
            raise SpecError(
                f"{where}: acceleration_limit {limit!r} rad/s² is not a positive finite number"
            )

    def _check_settings(self, where: str) -> None:
        for name, value in (self.settings or {}).items():
            if name in MANAGED:
                raise SpecError(f"{where}: setting {name!r} is managed by the chain itself")
            try:
                self.servo.item(name)
            except SpecError as error:
                raise SpecError(f"{where}: setting {name!r}: {error}") from None
            if not isinstance(value, int) or isinstance(value, bool):
                raise SpecError(f"{where}: setting {name}={value!r} is not an integer")
            if name == "drive_mode" and value & 1:
                raise SpecError(f"{where}: use direction=-1, not Drive Mode's reverse bit")

    # ---- the map --------------------------------------------------------------------

    @property
    def continuous(self) -> bool:
        return self.min_angle == -math.inf and self.max_angle == math.inf

    @property
    def ticks_offset(self) -> int:
        return self.servo.centre if self.offset is None else self.offset

    def to_ticks(self, angle: float) -> float:
        """Angle (rad) -> ticks (unrounded)."""
        return self.ticks_offset + self.direction * angle / self.servo.rad_per_tick

    def to_angle(self, ticks: float) -> float:
        """Ticks -> angle (rad)."""
        return self.direction * (ticks - self.ticks_offset) * self.servo.rad_per_tick

    def _servo_angle_range(self) -> tuple[float, float]:
        lo, hi = self.servo.position_range
        ends = sorted((self.to_angle(lo), self.to_angle(hi)))
        return ends[0], ends[1]

    @property
    def angle_range(self) -> tuple[float, float]:
        """[min_angle, max_angle] in rad, the servo's own range where not given."""
        if self.continuous:
            return -math.inf, math.inf
        full_low, full_high = self._servo_angle_range()
        low = full_low if self.min_angle is None else self.min_angle
        high = full_high if self.max_angle is None else self.max_angle
        return low, high

    @property
    def tick_limits(self) -> tuple[int, int]:
        """Goal limits in ticks, rounded inward and kept within the servo's range."""
        if self.continuous:
            return -EXTENDED_TICKS, EXTENDED_TICKS
        ends = sorted(self.to_ticks(angle) for angle in self.angle_range)
        lo, hi = self.servo.position_range
        return max(lo, math.ceil(ends[0] - 1e-9)), min(hi, math.floor(ends[1] + 1e-9))

    @property
    def speed_limit(self) -> float:
        """rad/s: velocity_limit, or the model's no-load speed."""
        return self.servo.no_load_speed if self.velocity_limit is None else self.velocity_limit

    @property
    def acceleration(self) -> float:
        """rad/s²: acceleration_limit, or the model's default."""
        limit = self.acceleration_limit
        return self.servo.acceleration_limit if limit is None else limit

    @property
    def velocity_units(self) -> int:
        """speed_limit in Velocity Limit / Profile Velocity units, rounded down (>= 1)."""
        units = math.floor(self.speed_limit / self.servo.rad_s_per_unit + 1e-9)
        return max(1, min(units, self.servo.velocity_limit_max))


class TickMap:
    """The maps and limits of a chain's specs, for whole-chain commands.

    `limit` does for every joint at once what the module docstring says: clip to
    [min_angle, max_angle], round to ticks, stay within speed_limit·dt of the last
    goal (ticks), then within the tick limits, or between them and the last goal
    where that was outside them (a measured position: it comes back, at its speed).
    With the time-based profile (Drive Mode bit 2) a servo takes Profile Velocity
    ms for any step, so dt counts up to that long only: after a pause of the host,
    a long dt would otherwise allow a big step that the servo then takes in one
    profile time, far too fast.

    The joints are few (a puppet has 6 to 30), so the maps are plain lists: one
    numpy call costs more here than the whole loop over the joints.
    """

    def __init__(self, specs: list[ServoSpec]) -> None:
        self.offset = [float(s.ticks_offset) for s in specs]
        self.scale = [s.direction / s.servo.rad_per_tick for s in specs]
        # Per joint: offset, scale, angle range (rad), tick limits, ticks/s, move time (s).
        self._joints = tuple(
            (offset, scale, float(s.angle_range[0]), float(s.angle_range[1]),
             int(s.tick_limits[0]), int(s.tick_limits[1]),
             s.speed_limit / s.servo.rad_per_tick, float(_move_time(s)))
            for s, offset, scale in zip(specs, self.offset, self.scale, strict=True)
        )  # fmt: skip

    def to_angles(self, ticks: Sequence[float]) -> np.ndarray:
        """Ticks -> rad, per joint (NaN stays NaN): (tick - offset) / scale, by a loop
        and one numpy call: inside a bus cycle, twice a cycle, this loop costs less
        than whole-array arithmetic at a puppet's joint count (`bench/bus_cycle.py`)."""
        if len(ticks) != len(self.offset):
            raise ValueError(f"{len(ticks)} ticks for {len(self.offset)} joints")
        pairs = zip(ticks, self.offset, self.scale, strict=True)
        return np.array([(tick - offset) / scale for tick, offset, scale in pairs])

    def limit(
        self,
        targets: Sequence[float],
        last: Sequence[int],
        dt: float,
        since: Mapping[int, float] | None = None,
    ) -> list[int]:
        """Goals (ticks) for target angles (rad; NaN or inf holds the last goal), each
        within speed·dt of `last`; `since` gives some joints (by index) a shorter dt
        (s): those whose `last` is a position measured since the last goals."""
        goals = _limit(targets, last, dt, self._joints)
        for k, dt_k in (since or {}).items():
            goals[k] = _limit([targets[k]], [last[k]], min(dt, dt_k), self._joints[k : k + 1])[0]
        return goals


def _limit(targets: Sequence[float], last: Sequence[int], dt: float, joints: tuple) -> list[int]:
    """TickMap.limit for `joints` (TickMap._joints entries), one dt."""
    goals = []
    inf = math.inf
    # Comparisons, not min()/max() calls: this runs for every joint every tick.
    # Each clamp is max-then-min, as np.clip is.
    for target, held, joint in zip(targets, last, joints, strict=True):
        offset, scale, low, high, low_tick, high_tick, speed, move_time = joint
        if -inf < target < inf:  # NaN and inf hold
            angle = low if target < low else target
            angle = high if angle > high else angle
            wanted = round(offset + scale * angle)
        else:
            wanted = held
        step = math.floor(speed * (dt if dt < move_time else move_time) + 1e-9)
        goal = held - step if wanted < held - step else wanted
        goal = held + step if goal > held + step else goal
        # Within the tick limits, or between them and a held goal outside them
        # (a servo measured out of its range comes back at its speed, never out).
        goal = low_tick if goal < low_tick and goal < held else goal
        goals.append(high_tick if goal > high_tick and goal > held else goal)
    return goals


def _move_time(spec: ServoSpec) -> float:
    """How long the servo takes for any goal step (s): its time-based profile's
    Profile Velocity (ms), or inf with the velocity-based profile."""
    settings = spec.settings or {}
    if settings.get("drive_mode", 0) & 0b100 and settings.get("profile_velocity", 0) > 0:
        return settings["profile_velocity"] / 1000.0
    return np.inf
