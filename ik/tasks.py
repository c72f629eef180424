"""Row tasks: the solver's tasks whose rows are made here, once, for both of its steps
(ik.solver's numpy step stacks them; ik.kernel takes them as kernel_layout.Rows).

A row task is one small class with a `group` and one `rows` method:

    group  TOP     above every task at level 1 (a constraint: a coupling)
           HELD    beside the pins (level 1 pins first, level 2 drag first)
           DRIVEN  beside the drag

    rows(model, q, dt, kin) -> (Rows (J (r, nv), v (r,)), error): pre-weighted like
    the link tasks' rows (position rows divided by the model's length, times
    sqrt(weight)), and how far the task is from held at q (m or rad). kin: the
    kinematics at q for a task that says it is `kinematic` (else None: q is all).

Adding a kind of row is one class here and one PinDragSolver method that adds it
(PinDragSolver.add_task); neither kernel nor packer changes. The link tasks (the
drag, the pins) and the joint targets stay in ik.constraints and ik.kernel: they
run every tick and are written for speed in both.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .constraints import Rows, axis_mask, pose_error
from .errors import SolverError
from .kernel_layout import DRIVEN, HELD, TOP
from .model import Kinematics

__all__ = ["DRIVEN", "HELD", "TOP", "CoMPin", "Coupling", "RelativePin", "RowTask", "stack"]


class RowTask:
    """A task whose rows are made in numpy (module docstring); a subclass sets `group`
    (and `kinematic` when its rows need forward kinematics) and defines rows()."""

    group: int = TOP
    kinematic: bool = False

    def rows(self, model, q: np.ndarray, dt: float, kin: Kinematics | None):
        raise NotImplementedError


@dataclass(frozen=True)
class Coupling(RowTask):
    """q[joint] = ratio q[master] + offset (rad or m), held above every task:

        qdot_joint - ratio qdot_master = g (ratio q_master + offset - q_joint) / dt,

    g = min(gain dt, 1). joint, master: indices into q."""

    joint: int
    master: int
    ratio: float
    offset: float
    gain: float
    group: int = TOP

    def rows(self, model, q: np.ndarray, dt: float, kin=None) -> tuple[Rows, float]:
        J = np.zeros((1, len(q)))
        J[0, self.joint], J[0, self.master] = 1.0, -self.ratio
        e = self.ratio * q[self.master] + self.offset - q[self.joint]
        return Rows(J, np.array([e * (min(self.gain * dt, 1.0) / dt)])), abs(float(e))


@dataclass(frozen=True)
class CoMPin(RowTask):
    """The centre of mass c held at `target` (world, m) on the world axes `axes` (any of
    x y z, or "position"), as a pin is:

        J_c,a qdot = g (target - c)_a / dt,     g = min(gain dt, 1),

    J_c the CoM's Jacobian (Kinematics.com, the velocity coordinates), each row
    divided by `length` (m) and times sqrt(weight). target None: the CoM where the
    next step starts (PinDragSolver captures it)."""

    target: np.ndarray | None
    axes: str
    weight: float
    gain: float
    length: float
    group: int = HELD
    kinematic: bool = True

    def __post_init__(self):
        held = axis_mask("position" if self.axes == "pose" else self.axes)
        if any(held[3:]):
            raise SolverError(f"the CoM is a point: pin it on x, y or z, not {self.axes!r}")
        object.__setattr__(self, "held", np.array(held[:3]))

    def rows(self, model, q: np.ndarray, dt: float, kin: Kinematics) -> tuple[Rows, float]:
        c, Jc = kin.com()
        e = (self.target - c)[self.held]
        g = min(self.gain * dt, 1.0) / dt
        scale = np.sqrt(self.weight) / self.length
        return Rows(Jc[self.held] * scale, e * (g * scale)), float(np.linalg.norm(e))


@dataclass(frozen=True)
class RelativePin(RowTask):
    """Link b held at the pose `offset` (4, 4) in link a's frame, as a pin is held in the
    world's: both hands on one carried box, a tool in a hand. With T_a, T_b their
    world poses and T* = T_a offset the target,

        (J_b - J_a*) qdot = g e / dt,     e = pose_error(T_b, T*),   g = min(gain dt, 1),

    J_a* the Jacobian of the point of a at T*'s origin (a's frame moves the target),
    J_b that of b's origin; position rows divided by `length` (m), all times
    sqrt(weight). a, b: link indices. Its error is |e| (m, and rad times length)."""

    a: int
    b: int
    offset: np.ndarray
    weight: float
    gain: float
    length: float
    group: int = HELD
    kinematic: bool = True

    def rows(self, model, q: np.ndarray, dt: float, kin: Kinematics) -> tuple[Rows, float]:
        poses, J = kin.point_jacobians([self.a, self.b], [self.offset[:3, 3], None])
        target = poses[0].copy()
        target[:3, :3] = poses[0, :3, :3] @ self.offset[:3, :3]
        position, rotation = pose_error(poses[1], target)
        g = min(self.gain * dt, 1.0) / dt
        scale = np.sqrt(self.weight) * np.array([1 / self.length] * 3 + [1.0] * 3)
        e = np.concatenate((position, rotation))
        error = max(float(np.linalg.norm(position)), float(np.linalg.norm(rotation)) * self.length)
        return Rows((J[1] - J[0]) * scale[:, None], e * g * scale), error


def stack(parts: list[tuple[int, Rows]], nv: int):
    """(J (r, nv), v (r,), group (r,) int64) of (group, Rows) parts, in order."""
    if not parts:
        return np.zeros((0, nv)), np.zeros(0), np.zeros(0, np.int64)
    J = np.vstack([rows.J for _, rows in parts])
    v = np.concatenate([rows.v for _, rows in parts])
    group = np.concatenate([np.full(len(rows.v), g, np.int64) for g, rows in parts])
    return J, v, group
