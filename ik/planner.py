"""Collision-free paths for one link among obstacles, with natural whole-body poses
(Yamane, Kuffner & Hodgins 2004), for a PinDragSolver.

    plan(solver, q_start, link, position) -> Plan

1. The goal. A goal inside an obstacle, or out of the link's reach with the
   solver's pins (its IK with the contact rows off gets no nearer than 5 mm), is
   refused; otherwise its pose is that IK's, brought clear by the contact rows.
2. The search: RRT-Connect (OMPL's, `ompl`) in the link's task space (its
   origin's position, world frame, in a box about the start and the goal). The
   trees' states are positions; each carries a whole-body pose, found by the
   solver's own IK from the pose of the tree node it grows from
   (ik.plan_track.LinkTracker), with everything the solver holds: pins, limits,
   couplings, the style or reference posture, balance, and contact rows. An edge
   is valid when the IK follows it and every pose on it, and every straight move
   between two of them, passes ik.plan_check.PoseCheck (no link 1 mm deep into
   an obstacle or another link, pins within 1 mm). Where the two trees meet, the
   two poses at the meeting point are joined by a checked straight move.
3. Shortcuts: straight joint-space moves that skip poses, where the check passes.
4. Timing: ruckig moves between the remaining waypoints, time-optimal within each
   coordinate's velocity and acceleration limits and jerk-limited, phase
   synchronised from rest to rest, so that each is the straight move checked.

The solver is left as it was found but for its drag, which is released, and the
capture of pins that had no target (they take the start pose's).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .errors import PlanError, SolverError
from .plan_check import PoseCheck
from .plan_search import Search
from .plan_smooth import shortcut, timed
from .plan_track import LinkTracker
from .solver import PinDragSolver, check_position, check_rotation

REACH = 5e-3  # m: a goal the link's IK gets no nearer to than this is out of reach
ACCELERATION_TIME = 0.25  # s to reach a coordinate's speed limit, when no acceleration is given
_SEARCH_LOCK = threading.Lock()  # OMPL's seed is one per process


@dataclass(frozen=True)
class PlanStats:
    """What a plan cost: samples (task-space states the trees kept), ik_calls (solver
    steps), collision_checks (poses checked), and seconds: ik_s (in the solver's
    steps), collision_s (in the checks), search_s (the search's own: OMPL, its
    callbacks' bookkeeping), smoothing_s, timing_s, total_s."""

    samples: int
    ik_calls: int
    collision_checks: int
    ik_s: float
    collision_s: float
    search_s: float
    smoothing_s: float
    timing_s: float
    total_s: float


@dataclass(frozen=True)
class Plan:
    """q: (K, nq) poses (rad or m) at `times` (K,) s, from 0, one every 1 / rate_hz;
    link_path: (K, 3) the link's origin (world, m); waypoints: (M, nq) the poses the
    timed moves join (q's first and last among them); stats: PlanStats."""

    q: np.ndarray
    times: np.ndarray
    link_path: np.ndarray
    waypoints: np.ndarray
    stats: PlanStats


def plan(
    solver: PinDragSolver,
    q_start,
    link: str,
    position,
    orientation=None,
    timeout: float = 5.0,
    seed: int = 0,
    *,
    goal_pose=None,
    velocity=None,
    acceleration=None,
    rate_hz: float = 100.0,
    progress: Callable[[int, float], None] | None = None,
) -> Plan:
    """A collision-free path that brings `link` from where it is at q_start (rad or m)
    to `position` (world, m; and `orientation`, a (3, 3) rotation, if given), the
    rest of the body posed by `solver`'s IK (module docstring).

    timeout (s): for the whole plan. seed: the same seed, solver and start give
    the same plan. goal_pose: the whole-body pose (rad or m) to end in, instead
    of one the IK finds (a keyframe's; position is then where it puts the link).
    velocity, acceleration: per coordinate (rad/s, rad/s²; default the solver's
    speed limits, and those reached in ACCELERATION_TIME). progress:
    called now and then with (the samples so far, the seconds so far).
    PlanError (one line) when no plan can be made."""
    started = time.perf_counter()
    model = solver.model
    q_start = np.minimum(np.maximum(model.check_q(q_start), model.lower), model.upper)
    if position is None and goal_pose is not None:
        position = model.kinematics(model.check_q(goal_pose)).pose(link)[:3, 3]
    goal = check_position(model, position, "plan goal")
    rotation = None if orientation is None else check_rotation(orientation, "plan orientation")
    if not (isinstance(timeout, int | float) and timeout > 0):
        raise SolverError(f"plan timeout must be a number of seconds > 0, not {timeout!r}")
    vmax, amax = _limits(solver, velocity, acceleration)
    _capture_pins(solver, q_start)
    check = PoseCheck(solver)
    tracker = LinkTracker(solver, link, check)
    why = check.why_not(q_start)
    if why is not None:
        raise PlanError("start", f"the start pose is not clear: {why}")
    try:
        if goal_pose is None:
            q_goal = _goal_pose(solver, tracker, q_start, goal, rotation)
        else:
            q_goal = _given_goal(model, tracker, goal_pose, goal)
        before = tracker.seconds + check.seconds  # the goal's: not the search's
        with _SEARCH_LOCK:
            search = Search(tracker, q_start, q_goal, seed, progress)
            path = search.run(max(timeout - (time.perf_counter() - started), 1e-3), timeout)
    finally:
        solver.release()
        solver.forget()
    search_s = search.seconds - (tracker.seconds + check.seconds - before)
    mark = time.perf_counter()
    waypoints = shortcut(path, check, np.random.default_rng(seed))
    smoothed = time.perf_counter()
    times, q = timed(waypoints, vmax, amax, rate_hz, check)
    done = time.perf_counter()
    kin = [model.kinematics(row) for row in q]
    stats = PlanStats(
        samples=search.samples, ik_calls=tracker.steps, collision_checks=check.checks,
        ik_s=tracker.seconds, collision_s=check.seconds, search_s=search_s,
        smoothing_s=smoothed - mark, timing_s=done - smoothed, total_s=done - started,
    )  # fmt: skip
    link_path = np.array([k.pose(link)[:3, 3] for k in kin])
    return Plan(q, times, link_path, np.array(waypoints), stats)


def _limits(solver: PinDragSolver, velocity, acceleration) -> tuple[np.ndarray, np.ndarray]:
    n = solver.model.nq
    vmax = solver.velocity_limit if velocity is None else velocity
    vmax = np.broadcast_to(np.asarray(vmax, dtype=float), (n,)).copy()
    amax = vmax / ACCELERATION_TIME if acceleration is None else acceleration
    amax = np.broadcast_to(np.asarray(amax, dtype=float), (n,)).copy()
    for name, x in (("velocity", vmax), ("acceleration", amax)):
        if not np.all(np.isfinite(x) & (x > 0)):
            raise SolverError(f"plan {name} limits must be finite and > 0 for every coordinate")
    return vmax, amax


def _capture_pins(solver: PinDragSolver, q: np.ndarray) -> None:
    """Give every pin without a target the one it would take at q."""
    kin = solver.model.kinematics(q)
    for name, view in solver.pins.items():
        if view.target is None:
            target = kin.com_point() if name == "com" else kin.pose(name)
            solver.pin(name, target, view.axes, view.weight)


def _goal_pose(solver, tracker: LinkTracker, q_start, goal, rotation) -> np.ndarray:
    """A pose holding the link at the goal, clear of everything: the IK's from q_start
    with the contact rows off, then brought clear with them on; PlanError if the
    goal is inside an obstacle, out of reach, or held only by poses that collide."""
    for obstacle in solver.obstacles:
        if obstacle.holds(goal):
            where = f"the goal {_xyz(goal)} is inside the obstacle {obstacle.name!r}"
            raise PlanError("inside", where)
    collision = solver.collision
    solver.collision = None
    try:
        q_free, miss = tracker.settle(q_start, goal, rotation, steps=200)
    finally:
        solver.collision = collision
    if miss > REACH:
        raise PlanError(
            "unreachable",
            f"{tracker.link} cannot reach {_xyz(goal)}: its IK gets no nearer than "
            f"{miss * 1e3:.0f} mm",
        )
    slips = tracker.check.slips(q_free)
    if slips is not None:
        raise PlanError("unreachable", f"{tracker.link} reaches {_xyz(goal)} only if {slips}")
    found = []  # (miss m, pose, what is wrong with it or None)
    for q in (q_free, q_start):
        q_goal, miss = tracker.settle(q, goal, rotation, steps=200)
        found.append((miss, q_goal, tracker.check.why_not(q_goal)))
    clear = [(miss, q) for miss, q, why in found if why is None and miss <= REACH]
    if clear:
        return min(clear, key=lambda x: x[0])[1]
    miss, _, why = found[0]
    raise PlanError(
        "blocked",
        f"no clear pose holds {tracker.link} at {_xyz(goal)}: "
        f"{why or f'it stops {miss * 1e3:.0f} mm short'}",
    )


def _given_goal(model, tracker: LinkTracker, pose, goal: np.ndarray) -> np.ndarray:
    """The goal pose given, in range; PlanError if it is not clear or puts the link
    elsewhere than the goal."""
    q = np.minimum(np.maximum(model.check_q(pose), model.lower), model.upper)
    miss = float(np.linalg.norm(tracker.position(q) - goal))
    if miss > REACH:
        where = f"the goal pose puts {tracker.link} {miss * 1e3:.0f} mm from {_xyz(goal)}"
        raise PlanError("unreachable", where)
    why = tracker.check.why_not(q)
    if why is not None:
        raise PlanError("blocked", f"the goal pose is not clear: {why}")
    return q


def _xyz(p) -> str:
    return "(" + ", ".join(f"{x:.3f}" for x in p) + ") m"
