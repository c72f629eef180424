"""PoseCheck: whether a pose, and a straight joint-space move between two poses, keeps
what a plan must keep (ik.plan): no link deeper than `depth` into an obstacle or
another link, every pin within `pin_slip` of its target, the CoM inside its support
while balance is on, every coordinate in range.

A move is checked densely: at poses no farther apart than `resolution` (rad or m
on any coordinate) along the straight line, so that no point of a link travels
more than about resolution x the model's length between two checked poses.
"""

from __future__ import annotations

import math
import time

import numpy as np

from . import kernel_state
from .constraints import axis_mask, pose_error
from .kernel_layout import HELD, TOP
from .solver import PinDragSolver

DEPTH = 1e-3  # m: how deep a plan's poses may press into an obstacle or another link
PIN_SLIP = 1e-3  # m: how far a pin may leave its target on a plan's poses
RESOLUTION = 0.01  # rad or m: the largest step between two checked poses of a move
BALANCE_SLACK = -1e-3  # m: how far outside its shrunk support polygon the CoM may go


class PoseCheck:
    """Checks poses against `solver`'s collision model, pins and balance, counting the
    checks and the time they take (`checks`, `seconds`). The pins' targets are read
    once, at construction: every pin must have one (ik.plan captures them). Row
    tasks above the drag (couplings, a CoM pin) are held as pins. pins=False: neither
    is checked (a move that need not keep them, as a keyframe's)."""

    def __init__(
        self, solver: PinDragSolver, depth: float = DEPTH, pin_slip: float = PIN_SLIP,
        resolution: float = RESOLUTION, pins: bool = True,
    ) -> None:  # fmt: skip
        self.model, self.collision = solver.model, solver.collision
        self._frames: np.ndarray | None = None  # the compiled frames' buffer
        self._step = solver.compiled_step  # its packed tree: the frames compiled
        self.depth, self.pin_slip, self.resolution = depth, pin_slip, resolution
        self.balanced = solver.support is not None
        self._slack = solver.balance_slack
        self._pins = [  # (link index, target, held axes (6,) 0 or 1)
            (self.model.link_index(name), view.target, np.asarray(axis_mask(view.axes), float))
            for name, view in (solver.pins.items() if pins else ())
            if name not in solver.tasks  # a CoM pin is a row task
        ]
        held = solver.tasks.items() if pins else ()
        self._held = [(key, t) for key, t in held if t.group in (TOP, HELD)]
        self.checks, self.seconds = 0, 0.0

    def why_not(self, q: np.ndarray) -> str | None:
        """None if the pose q (rad or m) keeps everything; else what it breaks, in words."""
        start = time.perf_counter()
        self.checks += 1
        try:
            return self._why_not(q)
        finally:
            self.seconds += time.perf_counter() - start

    def _why_not(self, q: np.ndarray) -> str | None:
        model = self.model
        if np.any(q < model.lower - 1e-9) or np.any(q > model.upper + 1e-9):
            return "a joint leaves its range"
        frames = self.frames(q)
        slips = self._slips(q, frames)
        if slips is not None:
            return slips
        hit = self._deepest(frames)
        if hit is not None:
            a, b, d = hit
            return f"{b} is {-d * 1e3:.1f} mm into {a}"
        if self.balanced and self._slack(q) < BALANCE_SLACK:
            return "the CoM leaves its support"
        return None

    def deepest(self, q: np.ndarray) -> tuple[str, str, float] | None:
        """The pair deepest in each other at q, beyond `depth`, as (link or obstacle,
        link, signed distance m); None if there is none."""
        return self._deepest(self.frames(q))

    def _deepest(self, frames: np.ndarray) -> tuple[str, str, float] | None:
        if self.collision is None:
            return None
        deep = self.collision.overlapping(frames, self.depth)
        return min(deep, key=lambda x: x[2]) if deep else None

    def slips(self, q: np.ndarray) -> str | None:
        """None if every pin (and held row task) is within pin_slip at q; else which is not."""
        return self._slips(q, self.frames(q))

    def _slips(self, q: np.ndarray, frames: np.ndarray) -> str | None:
        model = self.model
        for link, target, axes in self._pins:
            slip = self._slip(frames, link, target, axes)
            if slip > self.pin_slip:
                return f"{model.link_names[link]} slips {slip * 1e3:.1f} mm off its pin"
        if self._held:
            kin = model.kinematics(q)
            for key, task in self._held:
                _, error = task.rows(model, q, 1.0, kin)
                if error > self.pin_slip:
                    return f"the task {key!r} slips by {error * 1e3:.1f} mm (or mrad)"
        return None

    def frames(self, q: np.ndarray) -> np.ndarray:
        """The model's world frames at q (Kinematics.frames), compiled once the kernel is."""
        step = self._step
        if step is None or not kernel_state.READY.is_set():
            return self.model.kinematics(q).frames
        from . import kernel

        tree = step.tree
        if self._frames is None:  # the last frame, the sentinel, stays the world's identity
            self._frames = np.tile(np.eye(4), (len(tree.node_i) + 2, 1, 1))
        frames = self._frames
        kernel.frames_of(q, tree.node_i, tree.node_f, tree.basis, frames, step.floating)
        return frames

    def _slip(self, frames, link: int, target: np.ndarray, held: np.ndarray) -> float:
        """m: how far a pin is from its target on its held axes (a turn counts as the
        model's length times its angle, rad)."""
        position, rotation = pose_error(self.model.pose_in(frames, link), target)  # (4, 4) targets
        turn = np.linalg.norm(rotation * held[3:]) * self.model.characteristic_length
        return float(max(np.linalg.norm(position * held[:3]), turn))

    def move_ok(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether every pose on the straight line from a to b (rad or m) passes, at
        most `resolution` apart; a itself is taken as checked."""
        steps = max(1, math.ceil(float(np.max(np.abs(b - a), initial=0.0)) / self.resolution))
        return all(self.why_not(a + (b - a) * (k / steps)) is None for k in range(1, steps + 1))
