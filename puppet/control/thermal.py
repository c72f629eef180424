"""ThermalBudget: a joint slowed as its servo nears its Temperature Limit L, and let go of
(torque off, to cool) before the servo's own shutdown at L, which would latch an
overheating error.

    speed scale = 1                                 T <= L - SLOW_C
                  1 - (1 - MIN_SCALE) x, x = (T - L + SLOW_C) / (SLOW_C - RELEASE_C)
    torque off                                      T >= L - RELEASE_C
    torque back (goal at its present angle)         T <= L - RESUME_C

T, L in °C as the servo reads them (Present Temperature, Temperature Limit). Each
change is kept as a note for the UIs.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping

SLOW_C = 10.0  # °C under the limit where slowing starts
RELEASE_C = 3.0  # °C under the limit where torque goes off
RESUME_C = 10.0  # °C under the limit where it comes back
MIN_SCALE = 0.25  # of the speed limit, just before release
NOTES = 20


class ThermalBudget:
    """limits: joint -> Temperature Limit (°C); joints without one are left alone. notes:
    where the changes are told (a deque the controller shares)."""

    def __init__(self, limits: Mapping[str, float], notes: deque | None = None) -> None:
        self.limits = dict(limits)
        self.cooling: dict[str, tuple[float, float]] = {}  # joint -> (°C, s) as torque went off
        self._slowed: set[str] = set()
        self.notes: deque[str] = deque(maxlen=NOTES) if notes is None else notes

    def scale(self, joint: str, temperature: float) -> float:
        """The share of its speed limit the joint may use at `temperature` (°C)."""
        limit = self.limits.get(joint)
        if limit is None or temperature <= limit - SLOW_C:
            return 1.0
        x = (temperature - limit + SLOW_C) / (SLOW_C - RELEASE_C)
        return max(MIN_SCALE, 1.0 - (1.0 - MIN_SCALE) * min(x, 1.0))

    def update(self, temperatures: Mapping[str, float], now: float = 0.0) -> dict[str, float]:
        """The speed scales (joint -> share < 1, for the joints slowed) at these
        temperatures (°C) at `now` (s), and `cooling` brought up to date (a note for
        each change)."""
        scales = {}
        for joint, temperature in temperatures.items():
            limit = self.limits.get(joint)
            if limit is None:
                continue
            if joint in self.cooling:
                if temperature <= limit - RESUME_C:
                    del self.cooling[joint]
                    self.notes.append(f"{joint}: cooled to {temperature:.0f} C: torque back on")
                continue
            if temperature >= limit - RELEASE_C:
                self.cooling[joint] = (temperature, now)
                self._slowed.discard(joint)
                self.notes.append(
                    f"{joint}: {temperature:.0f} C, {limit - temperature:.0f} C under its limit: "
                    f"torque off to cool; back below {limit - RESUME_C:.0f} C"
                )
                continue
            share = self.scale(joint, temperature)
            if share < 1.0:
                scales[joint] = share
                if joint not in self._slowed:
                    self._slowed.add(joint)
                    self.notes.append(
                        f"{joint}: {temperature:.0f} C: slowed as it nears {limit:.0f} C"
                    )
            else:
                self._slowed.discard(joint)
        return scales
