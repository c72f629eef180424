"""Which servos of a chain have stopped answering, and what a probe of them finds.

A servo is *missing* once MISSING_AFTER position reads in a row have gone
unanswered (one lost packet is likelier than a dropout); its joint is then left
out of the group reads, and the chain probes the missing ones in turn. A probe
that gets a garbled answer GARBLED_IN_A_ROW times in a row suggests two servos
answering to one ID; one that gets another model's number names it. Both are
kept for the UIs until the servo is back.
"""

from __future__ import annotations

from collections.abc import Sequence

MISSING_AFTER = 3  # failed reads in a row before a servo counts as missing
GARBLED_IN_A_ROW = 3  # garbled probe answers before a collision is suspected (not noise)


class Dropouts:
    """The dropout record of a chain's `joints` (clock times in s)."""

    def __init__(self, joints: Sequence[str]) -> None:
        self.joints = tuple(joints)
        self.missing: dict[str, float] = {}  # joint -> since when
        self.failed: dict[str, int] = {}  # joint -> failed position reads in a row
        self.garbled: dict[str, int] = {}  # joint -> garbled probe answers in a row
        self.wrong_model: dict[str, int] = {}  # joint -> the model number answering there
        self._turn = 0

    def read(self, joint: str, answered: bool, now: float) -> bool:
        """Count one position read of `joint`; True if it has just gone missing."""
        if answered:
            self.failed.pop(joint, None)
            return False
        if joint in self.missing:
            return False
        failed = self.failed.get(joint, 0) + 1
        self.failed[joint] = failed
        if failed < MISSING_AFTER:
            return False
        self.missing[joint] = now
        del self.failed[joint]
        return True

    def next_probe(self) -> str:
        """The missing joint whose turn it is to be probed (in the chain's order)."""
        missing = sorted(self.missing, key=self.joints.index)
        joint = missing[self._turn % len(missing)]
        self._turn += 1
        return joint

    def probed(self, joint: str, number: int | None, garbled: bool, expected: int) -> bool:
        """Record a probe's answer (the model number, or None) and whether it came
        garbled; True if the servo answers as the model `expected`."""
        self.garbled[joint] = self.garbled.get(joint, 0) + 1 if garbled else 0
        if number is not None and number != expected:
            self.wrong_model[joint] = number
        elif number == expected:
            self.wrong_model.pop(joint, None)
        return number == expected

    def back(self, joint: str) -> None:
        """The servo answers and is set up again."""
        self.missing.pop(joint, None)

    def collided(self, joint: str) -> bool:
        """Whether the probes of `joint` have come back garbled often enough in a row."""
        return self.garbled.get(joint, 0) >= GARBLED_IN_A_ROW and joint in self.missing
