"""Which servo is wrong, and since when: the controller's fault report.

Kinds (Fault.what):
- "not answering": the chain lists the servo as missing;
- "wrong model: <name> answers": missing, and another model answers at its ID
  (replugged as the wrong servo);
- "garbled answers: two servos on ID <n>?": missing, and its ID answers only
  with garbled status packets (two servos sharing an ID collide);
- hardware errors as the servo reports them ("overload", "overheating", ...);
- "torque off": torque should be on, and the servo says Torque Enable is 0
  (cut from outside, or a shutdown);
- "stalled": the servo has stayed further than stall_angle from what hw sent
  it for stall_time while it should be driving;
- "bus": the last bus transaction failed (the controller adds it).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping

import numpy as np

import hw

from .state import Fault

FAR = "far from command"


class FaultTracker:
    """Turns one tick's observations into faults, each with the time it began.

    stall_angle: rad; stall_time: s (controller clock).
    """

    def __init__(self, stall_angle: float = 0.15, stall_time: float = 0.5) -> None:
        self.stall_angle, self.stall_time = stall_angle, stall_time
        self._since: dict[tuple[str, str], float] = {}

    def update(
        self,
        now: float,
        chain: hw.ServoChain,
        servos: Mapping[str, hw.ServoState],
        sent: Mapping[str, float],
        measured: Mapping[str, float],
        driving: bool,
        released: Collection[str] = (),
    ) -> tuple[Fault, ...]:
        """Faults at `now`. servos: latest telemetry by joint; sent / measured: rad by
        joint (NaN: unknown); driving: torque should be on and goals are being sent;
        released: joints torque-off on purpose (moved by hand)."""
        missing, wrong, garbled = chain.missing, chain.wrong_models, chain.garbled
        current = [(j, _missing(j, wrong, garbled)) for j in missing]
        for joint, servo in servos.items():
            if joint in missing:
                continue
            current += [(joint, error) for error in sorted(servo.errors)]
            if driving and not servo.torque and joint not in released:
                current.append((joint, "torque off"))
        if driving:
            for joint, angle in measured.items():
                commanded = sent.get(joint, np.nan)
                torque = servos[joint].torque if joint in servos else True
                if torque and abs(angle - commanded) > self.stall_angle:  # NaN: never far
                    current.append((joint, FAR))
        self._since = {key: self._since.get(key, now) for key in current}
        faults = []
        for (joint, what), start in self._since.items():
            if what != FAR:
                faults.append(Fault(joint, what, missing.get(joint, start)))
            elif now - start >= self.stall_time:
                faults.append(Fault(joint, "stalled", start))
        return tuple(faults)

    def forget(self, joints) -> None:
        """The joints' faults start afresh (a rebooted servo's are over)."""
        for key in [k for k in self._since if k[0] in set(joints)]:
            del self._since[key]


def _missing(joint: str, wrong: Mapping[str, str], garbled: Mapping[str, int]) -> str:
    if joint in wrong:
        return f"wrong model: {wrong[joint]} answers"
    if joint in garbled:
        return f"garbled answers: two servos on ID {garbled[joint]}?"
    return "not answering"


REMEDIES = {  # what to do, by Fault.what (its first word for the ones that carry a name)
    "overload": "the horn was held or the load is too heavy: relieve it, then reboot the "
    "servo (puppet reboot ID); torque stays off until then",
    "overheating": "it passed its Temperature Limit: let it cool with torque off, then "
    "reboot it (puppet reboot ID)",
    "voltage": "the supply is outside the servo's range: check the supply and the wiring, "
    "then reboot it",
    "encoder": "its position sensor failed: reboot it; if it comes back, replace the servo",
    "electrical_shock": "its circuit failed: power it off and check the wiring; reboot it, "
    "and replace it if it comes back",
    "not answering": "check its cable and power; puppet scan shows where it answers",
    "wrong model": "another servo model answers at its ID: plug in the right one, or set "
    "it up (puppet setup --joints JOINT)",
    "garbled": "two servos answer at one ID: give one another ID (puppet setup)",
    "torque off": "torque was cut from outside, or by a shutdown: press Resume",
    "stalled": "it cannot reach its goal (blocked or too heavy): free it, or move it less",
    "cooling": "it was near its Temperature Limit: it comes back by itself once cool; "
    "lighten its load or slow the motion",
}


def remedy(what: str) -> str:
    """What a user can do about a fault (Fault.what), in a line; "" when nothing is known."""
    if what in REMEDIES:
        return REMEDIES[what]
    head = what.split(":")[0].split()[0] if what else ""
    return REMEDIES.get(head, REMEDIES.get(what.split(":")[0], ""))
