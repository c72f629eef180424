"""Planned moves of a puppet (ik.plan): a link to a place, or the puppet to a keyframe,
around the description's obstacles and the puppet itself.

A MovePlanner holds a solver set up as teleop sets it up (puppet.control.motion.Motion:
pins, collision, couplings, balance, style) and plans with it:
- to_place: `link` to a position (and orientation), as a "planned" Recording;
- to_pose: to a servo vector (a keyframe). A straight move there is checked
  first (every pose on it, densely, against the obstacles and the puppet's own
  shapes); only a move that would collide is planned, with the link that moves
  farthest as the planner's, and the keyframe's pose as the goal.
Timing keeps every servo's speed and acceleration limits. Joints outside the IK
(the jaw) hold their start angle; the planned moves end exactly at the goal.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

import ik
from ik.plan_check import PoseCheck

from ..control.joints import JointLayout
from ..control.motion import Motion
from ..control.trajectory import Trajectory, plan_move
from ..description import DescriptionError, Puppet
from .recording import Recording


@dataclass(frozen=True)
class PlannedMove:
    """trajectory: servo vectors (rad) at times (s); plan: the ik.Plan it came from;
    link: the planned link."""

    trajectory: Trajectory
    plan: ik.Plan
    link: str

    def recording(self, puppet: Puppet, joints: tuple[str, ...], meta: dict[str, str]) -> Recording:
        """The move as a "planned" recording at the plan's rate."""
        t = self.trajectory
        rate = 1.0 / float(t.times[1] - t.times[0]) if len(t.times) > 1 else 100.0
        return Recording(puppet.name, joints, t.times, t.vectors, "planned", rate, meta)


class MovePlanner:
    """Plans for `puppet` (module docstring); rate_hz: the planned rows' rate."""

    def __init__(self, puppet: Puppet, rate_hz: float = 100.0) -> None:
        self.puppet, self.rate_hz = puppet, rate_hz
        self.layout = JointLayout.of(puppet)
        self.model = puppet.model
        self.solver = Motion(puppet).solver

    def limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Per model coordinate (rad/s, rad/s²): the servos' speed and acceleration
        limits where a servo drives it, the solver's and ik.plan's default elsewhere."""
        velocity = self.solver.velocity_limit
        acceleration = velocity / ik.planner.ACCELERATION_TIME
        layout = self.layout
        velocity[layout.ik_coords] = layout.speed[layout.ik_slots]
        acceleration[layout.ik_coords] = layout.acceleration[layout.ik_slots]
        return velocity, acceleration

    def to_place(
        self, start: np.ndarray, link: str, position, orientation=None, *, timeout: float = 5.0,
        seed: int = 0, progress: Callable[[int, float], None] | None = None,
    ) -> PlannedMove:  # fmt: skip
        """`link` from the servo vector `start` to `position` (world, m; `orientation` a
        (3, 3) rotation or None); ik.PlanError (one line) when it cannot be planned."""
        q = self._model_pose(start)
        velocity, acceleration = self.limits()
        self._pins_anew()
        plan = ik.plan(
            self.solver, q, link, position, orientation, timeout, seed,
            velocity=velocity, acceleration=acceleration, rate_hz=self.rate_hz,
            progress=progress,
        )  # fmt: skip
        return self._move(start, plan, link)

    def collision_on_the_way(self, start: np.ndarray, goal: np.ndarray):
        """The first collision of a straight move from servo vector `start` to `goal`, as
        (link or obstacle, link, signed distance m), or None when it is clear."""
        check = PoseCheck(self.solver, pins=False)
        a, b = self._model_pose(start), self._model_pose(goal)
        steps = max(1, int(np.ceil(np.max(np.abs(b - a), initial=0.0) / check.resolution)))
        for k in range(steps + 1):
            hit = check.deepest(a + (b - a) * (k / steps))
            if hit is not None:
                return hit
        return None

    def to_pose(
        self, start: np.ndarray, goal: np.ndarray, *, timeout: float = 5.0, seed: int = 0,
        progress: Callable[[int, float], None] | None = None,
    ) -> PlannedMove:  # fmt: skip
        """From servo vector `start` to `goal` (NaN: the joint keeps start's angle)
        around what is in the way; ik.PlanError when it cannot be planned."""
        goal = np.where(np.isfinite(goal), goal, start)
        a, b = self._model_pose(start), self._model_pose(goal)
        hit = self.collision_on_the_way(start, goal)
        link = self.planned_link(a, b, hit[1] if hit else None)
        target = self.model.kinematics(b).pose(link)[:3, 3]
        velocity, acceleration = self.limits()
        self._pins_anew()
        plan = ik.plan(
            self.solver, a, link, target, None, timeout, seed, goal_pose=b, velocity=velocity,
            acceleration=acceleration, rate_hz=self.rate_hz, progress=progress,
        )  # fmt: skip
        return self._move(start, plan, link, goal)

    def planned_link(self, a: np.ndarray, b: np.ndarray, hit: str | None = None) -> str:
        """The link a move from model pose a to b is planned for: of the links at or
        past `hit` (the link that would collide; None: every link), the one whose
        origin moves most, so that a hand is planned, not the elbow that hit."""
        model = self.model
        names = model.link_names
        if hit is not None:
            joints = [j for j in model.joint_names if j in self.layout.joints]
            upstream = {j for j in joints if model.moves(j, hit)}
            names = tuple(n for n in names if upstream <= {j for j in joints if model.moves(j, n)})
        ka, kb = model.kinematics(a), model.kinematics(b)
        index = [model.link_index(n) for n in names]
        moved = np.linalg.norm(kb.poses()[index, :3, 3] - ka.poses()[index, :3, 3], axis=1)
        return names[int(np.argmax(moved))]

    def _pins_anew(self) -> None:
        """Let every pin take its target again where the next plan starts."""
        for link, view in self.solver.pins.items():
            self.solver.pin(link, None, view.axes, view.weight)

    def _model_pose(self, vector: np.ndarray) -> np.ndarray:
        vector = np.asarray(vector, dtype=float)
        if vector.shape != (len(self.layout.joints),) or not np.all(np.isfinite(vector)):
            raise DescriptionError(
                f"a pose of {self.puppet.name} needs {len(self.layout.joints)} finite angles"
            )
        return self.layout.to_model(vector)

    def _move(self, start, plan: ik.Plan, link: str, goal=None) -> PlannedMove:
        rows = np.array([self.layout.from_model(start, q) for q in plan.q])
        times = plan.times
        direct = self.layout.direct_slots
        if goal is not None and len(direct) and np.any(goal[direct] != start[direct]):
            times, rows = self._direct_moves(times, rows, start[direct], goal[direct])
        if goal is not None:
            rows[-1] = goal  # the keyframe itself
        return PlannedMove(Trajectory(times, rows), plan, link)

    def _direct_moves(self, times, rows, a: np.ndarray, b: np.ndarray):
        """The direct joints (outside the IK) moved from a to b by one ruckig move as
        long as the plan, or longer (the planned joints then hold at the end)."""
        layout, dt = self.layout, 1.0 / self.rate_hz
        slots = layout.direct_slots
        speed, acceleration = layout.speed[slots], layout.acceleration[slots]
        move = plan_move(a, b, speed, acceleration, float(times[-1]))
        extra = max(0, int(np.ceil(move.duration / dt - 1e-9)) - (len(times) - 1))
        rows = np.vstack([rows] + [rows[-1:]] * extra)
        times = np.arange(len(rows)) * dt
        for k, t in enumerate(times):
            rows[k, slots] = b if t >= move.duration else move.at_time(t)[0]
        return times, rows
