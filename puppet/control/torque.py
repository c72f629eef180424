"""The controller's torque and emergency-stop states, and the one lock they change under.

    driving (torque on) --estop()--> e-stopped (torque off, no motion)
    e-stopped --resume (stamped with the e-stops so far)--> driving

An e-stop acts at once from the calling thread, whatever the loop is doing. A
resume is a command that the loop takes at its next tick: it is stamped with
the number of e-stops when it was posted, so that an e-stop after it cancels it
(the last one wins). By-hand releases and torque-on take the same lock, so that
none of them runs halfway through another.
"""

from __future__ import annotations

import logging
import threading

import hw

log = logging.getLogger("puppet")


class TorqueSwitch:
    """Whether the servos are driven (`on`), e-stopped (`estopped`), and how many
    e-stops there have been (`estops`), changed under `lock`."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.on = False
        self.estopped = False
        self.estops = 0

    @property
    def driving(self) -> bool:
        """Torque on, and not e-stopped: goals may be sent."""
        return self.on and not self.estopped

    def estop(self, chain: hw.ServoChain) -> None:
        """Torque off now, from the calling thread (the loop repeats the cut until
        every servo confirms it); a resume posted before this is cancelled."""
        with self.lock:
            self.estops += 1
            self.estopped, self.on = True, False
            try:
                chain.emergency_stop()
            except hw.BusError as error:  # the loop repeats it until confirmed
                log.error("emergency stop: %s", error)
        log.warning("emergency stop: torque off")

    def may_resume(self, stamp: int | None) -> bool:
        """Whether a resume stamped `stamp` (None: unstamped) ends the e-stop (the lock
        held): only while e-stopped, and only if no e-stop came after it."""
        return self.estopped and stamp in (None, self.estops)
