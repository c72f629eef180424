"""LinkTracker: one link moved along a straight segment by a PinDragSolver's own IK,
every pose on the way checked (ik.plan_check), as ik.plan grows its trees.

The segment is cut into sub-targets `spacing` m apart; the link is dragged to each
in turn with steps of PLAN_DT, at which the solver's gains are dead-beat (a step
asks for the whole error), so that a few steps reach each. The IK brings along
everything the solver holds: pins, limits, couplings, the style or the reference
posture, balance, and its contact rows, which stop a link at an obstacle. A
segment fails where the link falls behind its sub-target (blocked, or out of
reach) or a pose (or the move to it) breaks the check.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .plan_check import PoseCheck
from .solver import PinDragSolver

PLAN_DT = 0.05  # s: every gain of the default options is dead-beat at 1 / 20 s
SPACING = 0.01  # m between sub-targets
TOLERANCE = 1e-3  # m: a sub-target (and a segment's end) is reached this near
LAG = 4e-3  # m: farther than this behind a sub-target after its steps, the link is held back
STEPS = 4  # solver steps at most per sub-target (more at the segment's end)


class LinkTracker:
    """Moves `link` with `solver` (whose drag it takes over) under `check`, counting the
    solver's steps and their time (`steps`, `seconds`)."""

    def __init__(self, solver: PinDragSolver, link: str, check: PoseCheck) -> None:
        self.solver, self.link, self.check = solver, link, check
        self._index = solver.model.link_index(link)
        self.steps, self.seconds = 0, 0.0

    def position(self, q: np.ndarray) -> np.ndarray:
        """(3,) m, world frame: the link's origin at q."""
        return self.solver.model.kinematics(q).pose(self._index)[:3, 3].copy()

    def step(self, q: np.ndarray) -> np.ndarray:
        """One IK step from q toward the drag's target."""
        start = time.perf_counter()
        self.steps += 1
        try:
            return self.solver.step(q, PLAN_DT)
        finally:
            self.seconds += time.perf_counter() - start

    def track(self, q: np.ndarray, target: np.ndarray) -> list[np.ndarray] | None:
        """The poses from q (first) to one whose link is within TOLERANCE of `target`
        (world, m; last), each passing the check, each move between two of them
        too; None where the IK cannot follow."""
        solver = self.solver
        start = self.position(q)
        count = max(1, math.ceil(float(np.linalg.norm(target - start)) / SPACING))
        poses = [q]
        solver.forget()
        for k in range(1, count + 1):
            sub = start + (target - start) * (k / count)
            solver.drag(self.link, sub)
            last = k == count
            for _ in range(3 * STEPS if last else STEPS):
                q_new = self.step(poses[-1])
                if not self.check.move_ok(poses[-1], q_new):
                    return None
                poses.append(q_new)
                error = float(np.linalg.norm(self.position(q_new) - sub))
                if error <= TOLERANCE:
                    break
            if error > (TOLERANCE if last else LAG):
                return None
        return poses

    def settle(self, q: np.ndarray, target: np.ndarray, orientation=None, steps: int = 60):
        """Steps from q with the link dragged to `target` (and `orientation`, (3, 3), if
        given) until the pose stops moving: (the last pose, the link's distance to
        the target (m))."""
        self.solver.forget()
        self.solver.drag(self.link, target, orientation)
        for _ in range(steps):
            q_new = self.step(q)
            moved = float(np.max(np.abs(q_new - q), initial=0.0))
            q = q_new
            if moved < 1e-7:
                break
        return q, float(np.linalg.norm(self.position(q) - target))
