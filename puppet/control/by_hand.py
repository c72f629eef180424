"""Kinesthetic input: joints released to be moved by hand, in the solver's terms.

While some servo joints are released (torque off, moved by a person), each
motion step
- takes their angles from the measured servo vector (NaN: the last command);
- locks them in the solver (PinDragSolver.lock_joint): no task moves them;
- drags the link that all of them move (the child link of the most distal one,
  e.g. l_forearm for l_shoulder_roll and l_elbow) to its pose there, position
  and orientation, so that the part the hand holds stays where the hand holds it;
- runs the solver pins first, whatever the priority mode: the hand's link gives
  way to the pins, not they to it, and the other joints keep them.
Joints on several branches lock the same way but drag nothing.
"""

from __future__ import annotations

import numpy as np

import ik

from .joints import JointLayout


class HandGuide:
    """The released joints of one Motion, and what they ask of its solver."""

    def __init__(self, model: ik.Model, layout: JointLayout, solver: ik.PinDragSolver) -> None:
        self.model, self.layout, self.solver = model, layout, solver
        self.joints: tuple[str, ...] = ()
        self.link: str | None = None  # the link the hand moves, dragged

    def release(self, joints: tuple[str, ...]) -> None:
        """These joints (() for none) are moved by hand from now on."""
        model, solver = self.model, self.solver
        if self.link is not None:
            solver.release()
        solver.unlock_joint()
        self.joints, self.link = tuple(dict.fromkeys(joints)), None
        in_ik = [j for j in self.joints if j in model.joint_names]
        for joint in in_ik:
            solver.lock_joint(joint)
        moved = [model.child_link(j) for j in in_ik]
        common = [link for link in moved if all(model.moves(j, link) for j in in_ik)]
        self.link = common[0] if common else None

    def pose(self, vector: np.ndarray, measured: np.ndarray) -> np.ndarray:
        """`vector` (rad) with the released joints where the hand put them, and the
        hand's link dragged to its pose there (world frame)."""
        vector = np.array(vector, dtype=float)
        for joint in self.joints:
            k = self.layout.slot(joint)
            if np.isfinite(measured[k]):
                vector[k] = measured[k]
        if self.link is not None:
            q = np.clip(self.layout.to_model(vector), self.model.lower, self.model.upper)
            pose = self.model.link_pose(q, self.link)
            self.solver.drag(self.link, pose[:3, 3], pose[:3, :3])
        return vector

    def solve(self, q: np.ndarray, dt: float, steps: int) -> np.ndarray:
        """`steps` solver steps over dt (s), pins first while the hand drags a link."""
        solver, mode = self.solver, self.solver.priority
        if self.link is not None:
            solver.priority = "pins_first"
        try:
            for _ in range(steps):
                q = solver.step(q, dt / steps)
        finally:
            solver.priority = mode
        return q
