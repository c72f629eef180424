"""Search: RRT-Connect over a link's task-space position (OMPL's RRTConnect, the
`ompl` package), each tree state carrying a whole-body pose (ik.plan).

OMPL grows both trees and asks this module's motion validator whether a move
between two states is valid. The start tree asks checkMotion(node, new) and the
goal tree checkMotion(new, node), so the state that already has a pose is
the first for the one and the second for the other; where both have one (the
trees meet: a start-tree state and a goal-tree state), the link is tracked from
the first to the second and the two poses there joined by a checked straight
move. Every valid edge keeps its poses, in path order, for the path that OMPL
returns. States are keyed by their coordinates, which OMPL copies exactly.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from .errors import PlanError
from .plan_track import LinkTracker

RANGE = 0.03  # m: the longest edge the trees grow by
MARGIN = 0.06  # m: the search box reaches this far (or half the distance) past start and goal
PROGRESS_EVERY = 0.25  # s between progress calls


def _ompl():
    """OMPL's base, geometric and util modules, imported at the first search: a process
    that never plans never loads them (nor has nanobind's exit report to make)."""
    from ompl import base, geometric, util

    util.setLogLevel(util.LogLevel.LOG_NONE)  # its messages go to stderr, past the caller
    return base, geometric, util


class Search:
    """One RRT-Connect search from q_start to q_goal (rad or m) for tracker's link."""

    def __init__(
        self, tracker: LinkTracker, q_start: np.ndarray, q_goal: np.ndarray, seed: int,
        progress: Callable[[int, float], None] | None = None,
    ) -> None:  # fmt: skip
        self.tracker, self.progress = tracker, progress
        self.seed = int(seed) % (2**31 - 1) + 1  # OMPL's seeds are positive
        a, b = tracker.position(q_start), tracker.position(q_goal)
        self.ends = (a, b)
        self.start_poses: dict[tuple, np.ndarray] = {_key(a): q_start}
        self.goal_poses: dict[tuple, np.ndarray] = {_key(b): q_goal}
        self.edges: dict[tuple, list[np.ndarray]] = {}
        self.seconds, self.error = 0.0, None
        self._began, self._told = 0.0, 0.0

    @property
    def samples(self) -> int:
        return len(self.start_poses) + len(self.goal_poses)

    def run(self, timeout: float, given: float | None = None) -> list[np.ndarray]:
        """The poses of a path from q_start to q_goal, each move between two of them
        checked; ik.PlanError("timeout") if none is found in `timeout` s (of the
        `given` seconds of the whole plan, which the message names)."""
        self._began = time.perf_counter()
        ob, og, ou = _ompl()
        ou.RNG.setSeed(self.seed)
        space = ob.RealVectorStateSpace(3)
        bounds = ob.RealVectorBounds(3)
        a, b = self.ends
        margin = max(MARGIN, 0.5 * float(np.linalg.norm(b - a)))
        for i in range(3):
            bounds.setLow(i, min(a[i], b[i]) - margin)
            bounds.setHigh(i, max(a[i], b[i]) + margin)
        space.setBounds(bounds)
        si = ob.SpaceInformation(space)
        validator = _validator(ob, si, self)
        si.setMotionValidator(validator)
        si.setup()
        start, goal = space.allocState(), space.allocState()
        for i in range(3):
            start[i], goal[i] = float(a[i]), float(b[i])
        problem = ob.ProblemDefinition(si)
        problem.setStartAndGoalStates(start, goal)
        planner = og.RRTConnect(si)
        planner.setRange(RANGE)
        planner.setProblemDefinition(problem)
        planner.setup()
        try:
            planner.solve(float(timeout))
            found = problem.hasExactSolution()
            keys = [_key(s) for s in problem.getSolutionPath().getStates()] if found else []
        finally:
            # Gone before exit, or nanobind reports OMPL's objects as leaked.
            del planner, problem, validator, si, space, bounds, start, goal
            self.seconds = time.perf_counter() - self._began
        if self.error is not None:
            raise self.error
        if not keys:
            said = timeout if given is None else given
            raise PlanError("timeout", f"no path found in {said:g} s ({self.samples} samples)")
        return self._poses(keys)

    def _poses(self, keys: list[tuple]) -> list[np.ndarray]:
        path = [self.start_poses[keys[0]]]
        for a, b in zip(keys, keys[1:], strict=False):
            edge = self.edges.get((a, b))
            if edge is None:
                edge = self.edges[(b, a)][::-1]
            path += edge[1:]
        return path

    def check(self, s1, s2) -> bool:
        """The motion validator's answer (module docstring)."""
        a, b = _key(s1), _key(s2)
        now = time.perf_counter()
        if self.progress is not None and now - self._told > PROGRESS_EVERY:
            self._told = now
            self.progress(self.samples, now - self._began)
        if a in self.start_poses and b in self.goal_poses:
            return self._meet(a, b)
        if a in self.start_poses:
            poses = self.tracker.track(self.start_poses[a], np.array(b))
            if poses is None:
                return False
            self.start_poses[b] = poses[-1]
        elif b in self.goal_poses:
            poses = self.tracker.track(self.goal_poses[b], np.array(a))
            if poses is None:
                return False
            poses.reverse()
            self.goal_poses[a] = poses[0]
        else:
            return False  # neither has a pose: OMPL asks nothing else
        self.edges[(a, b)] = poses
        return True

    def _meet(self, a: tuple, b: tuple) -> bool:
        poses = self.tracker.track(self.start_poses[a], np.array(b))
        if poses is None:
            return False
        there = self.goal_poses[b]
        if not self.tracker.check.move_ok(poses[-1], there):
            return False
        poses.append(there)
        self.edges[(a, b)] = poses
        self.start_poses.setdefault(b, there)
        self.goal_poses.setdefault(a, poses[0])
        return True


def _validator(ob, si, search: Search):
    """An OMPL MotionValidator that asks `search`. Its class is made for each search and
    goes with it: a subclass of OMPL's kept past the search keeps OMPL's types alive
    at exit, which nanobind then reports as leaked."""

    class Validator(ob.MotionValidator):
        def __init__(self, si, search: Search) -> None:
            super().__init__(si)
            self.search = search

        def checkMotion(self, s1, s2, *last) -> bool:  # noqa: N802 (OMPL's name)
            search = self.search
            if search.error is not None:
                return False
            try:
                return search.check(s1, s2)
            except Exception as error:  # raised after the search, not into OMPL's C++
                search.error = error
                return False

    return Validator(si, search)


def _key(state) -> tuple[float, float, float]:
    return (float(state[0]), float(state[1]), float(state[2]))
