"""AutoReboot: a servo in a hardware error rebooted once the cause has passed
(Controller(auto_reboot=True), `puppet teleop --auto-reboot`).

A hardware error (overload, overheating, voltage, encoder, electrical shock)
latches: the servo cuts its own torque until it is rebooted. With auto-reboot
on, the controller reboots it when
- overheating: it has cooled COOL_MARGIN_C below its Temperature Limit;
- anything else: RELIEF_S have passed since the error (the load let go of, the
  supply back);
and the chain sets it up again with its goal at its present position, so that
torque comes back where the horn is, without a lurch. A servo that faults
again within AGAIN_S of its reboot stays off (a cause that did not pass), and
says so. Each step is kept as a note for the UIs (`notes`).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Mapping

import hw

from .state import Fault

HARDWARE = frozenset({"overload", "overheating", "voltage", "encoder", "electrical_shock"})
COOL_MARGIN_C = 5.0  # °C below the Temperature Limit an overheated servo waits for
RELIEF_S = 3.0  # s after any other hardware error
AGAIN_S = 60.0  # s: a fault again this soon after a reboot, and the servo stays off
NOTES = 20  # notes kept


class AutoReboot:
    """Which faulted servos to reboot now (module docstring). limits: joint -> its
    Temperature Limit (°C); notes: where what it did is told (a deque the controller
    shares)."""

    def __init__(self, limits: Mapping[str, float], notes: deque | None = None) -> None:
        self.limits = dict(limits)
        self.rebooted: dict[str, float] = {}  # joint -> when it was last rebooted
        self.kept_off: set[str] = set()
        self.notes: deque[str] = deque(maxlen=NOTES) if notes is None else notes

    def due(self, now: float, faults: Iterable[Fault], servos: Mapping[str, hw.ServoState]):
        """The joints to reboot at `now` (s, controller clock) of those in `faults`."""
        due = []
        for fault in faults:
            joint = fault.joint
            if fault.what not in HARDWARE or joint in self.kept_off or joint in due:
                continue
            last = self.rebooted.get(joint)
            if last is not None and fault.since - last < AGAIN_S:
                self.kept_off.add(joint)
                self.notes.append(
                    f"{joint}: {fault.what} again {fault.since - last:.0f} s after its "
                    "reboot: it stays off (puppet reboot ID once the cause is gone)"
                )
                continue
            if fault.what == "overheating":
                state = servos.get(joint)
                limit = self.limits.get(joint, float("inf"))
                if state is None or state.temperature > limit - COOL_MARGIN_C:
                    continue
            elif now - fault.since < RELIEF_S:
                continue
            due.append(joint)
        return due

    def done(self, now: float, joints: Iterable[str], what: Mapping[str, str]) -> None:
        """The joints rebooted at `now`, each after `what[joint]`."""
        for joint in joints:
            self.rebooted[joint] = now
            self.notes.append(
                f"{joint}: rebooted after {what.get(joint, 'a hardware error')}; torque back "
                "at its present angle"
            )

    def failed(self, joint: str, error: Exception) -> None:
        self.kept_off.add(joint)
        self.notes.append(f"{joint}: the reboot failed ({error}); it stays off")
