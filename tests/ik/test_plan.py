"""ik.plan on the bundled marionette-shelf: both feet pinned, the right hand from under
the shelf to over it (a straight drag stops at the board) and back. Every row of a
plan is judged on its own: by a collision model built afresh from the URDF's
shapes, the feet's poses, the joints' ranges and speed limits, the goal."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import ik
from ik.plan_check import PoseCheck
from ik.plan_track import LinkTracker
from puppet import description
from puppet.control.motion import Motion

UNDER = np.array([0.06, -0.12, 0.14])  # m, world: below the shelf's board
OVER = np.array([0.07, -0.12, 0.20])  # above it


@pytest.fixture(scope="module")
def shelf():
    """(puppet, solver as teleop builds it) for marionette-shelf."""
    assert ik.kernel_ready(timeout=None)
    puppet = description.load("marionette-shelf")
    return puppet, Motion(puppet).solver


def judge(puppet, plan: ik.Plan, start, goal, link="r_hand", reach=5e-3):
    """Assert everything a plan must keep, row by row; the goal within `reach` m."""
    model = puppet.model
    fresh = puppet.self_collision()  # links and the shelf, from the URDF and description
    start_kin = model.kinematics(start)
    for row in plan.q:
        kin = model.kinematics(row)
        deep = fresh.overlapping(kin.frames, 1e-3)
        assert not deep, f"a row collides: {deep}"
        for foot in ("l_foot", "r_foot"):
            slip = np.linalg.norm(kin.pose(foot)[:3, 3] - start_kin.pose(foot)[:3, 3])
            assert slip <= 1e-3, f"{foot} slips {slip * 1e3:.2f} mm"
        assert np.all(row >= model.lower - 1e-9) and np.all(row <= model.upper + 1e-9)
    speed = np.abs(np.diff(plan.q, axis=0)) / np.diff(plan.times)[:, None]
    assert np.all(speed <= model.velocity_limit * (1 + 1e-6)), "a joint passes its speed limit"
    dt = plan.times[1] - plan.times[0]
    accel = np.abs(np.diff(plan.q, 2, axis=0)) / dt**2  # the default: v_max reached in 0.25 s
    assert np.all(accel <= model.velocity_limit / ik.planner.ACCELERATION_TIME * 1.05)
    np.testing.assert_allclose(plan.q[0], start, atol=1e-12)
    reached = model.kinematics(plan.q[-1]).pose(link)[:3, 3]
    assert np.linalg.norm(reached - goal) <= reach
    np.testing.assert_allclose(plan.link_path[-1], reached, atol=1e-12)
    assert np.allclose(np.diff(plan.times), plan.times[1] - plan.times[0])


def through_obstacle(puppet, a: np.ndarray, b: np.ndarray) -> bool:
    """Whether the straight line from a to b (world, m) passes through the obstacle."""
    (shelf,) = puppet.obstacles
    return any(shelf.holds(a + (b - a) * t) for t in np.linspace(0, 1, 200))


def test_a_hand_from_under_the_shelf_to_over_it_and_back(shelf):
    puppet, solver = shelf
    assert through_obstacle(puppet, UNDER, OVER)
    to_under = ik.plan(solver, puppet.home, "r_hand", UNDER, seed=0)
    judge(puppet, to_under, puppet.home, UNDER, reach=1e-3)
    q_under = to_under.q[-1]
    check = PoseCheck(solver)
    assert LinkTracker(solver, "r_hand", check).track(q_under, OVER) is None  # a drag stops
    up = ik.plan(solver, q_under, "r_hand", OVER, seed=0)
    judge(puppet, up, q_under, OVER, reach=1e-3)
    assert up.stats.samples > 2 and len(up.waypoints) > 2  # it went around
    down = ik.plan(solver, up.q[-1], "r_hand", UNDER, seed=1)
    judge(puppet, down, up.q[-1], UNDER, reach=1e-3)
    s = up.stats
    assert s.ik_calls > 0 and s.collision_checks > 0 and s.total_s > 0
    assert s.ik_s + s.collision_s + s.search_s <= s.total_s


def test_a_hand_around_an_object_between_the_hands():
    puppet = description.load("marionette")
    vase = ik.Obstacle.box("vase", (0.03, 0.02, 0.06), xyz=(0.045, -0.08, 0.14))
    puppet = dataclasses.replace(puppet, obstacles=(vase,))
    solver = Motion(puppet).solver
    kin = puppet.model.kinematics(puppet.home)
    hands = kin.pose("r_hand")[:3, 3], kin.pose("l_hand")[:3, 3]
    assert hands[0][1] < vase.pose[1, 3] < hands[1][1]  # between them
    goal = np.array([0.05, -0.04, 0.15])  # past it, toward the left hand
    assert through_obstacle(puppet, hands[0], goal)
    plan = ik.plan(solver, puppet.home, "r_hand", goal, seed=0)
    judge(puppet, plan, puppet.home, goal)


def test_the_same_seed_gives_the_same_plan(shelf):
    puppet, solver = shelf
    start = ik.plan(solver, puppet.home, "r_hand", UNDER, seed=0).q[-1]
    a, b = (ik.plan(solver, start, "r_hand", OVER, seed=3) for _ in range(2))
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.times, b.times)


@pytest.mark.parametrize(
    "goal, reason, words",
    [
        ((0.075, -0.12, 0.17), "inside", "inside the obstacle 'shelf'"),
        ((0.40, -0.12, 0.20), "unreachable", "cannot reach"),
    ],
)
def test_goals_it_refuses_in_one_line(shelf, goal, reason, words):
    puppet, solver = shelf
    with pytest.raises(ik.PlanError) as caught:
        ik.plan(solver, puppet.home, "r_hand", goal)
    assert caught.value.reason == reason
    assert words in str(caught.value) and "\n" not in str(caught.value)


def test_no_path_in_time_is_a_timeout(shelf):
    puppet, solver = shelf
    start = ik.plan(solver, puppet.home, "r_hand", UNDER, seed=0).q[-1]
    with pytest.raises(ik.PlanError) as caught:
        ik.plan(solver, start, "r_hand", OVER, timeout=1e-3)
    assert caught.value.reason == "timeout" and "no path found" in str(caught.value)


def test_bad_arguments_are_named(shelf):
    puppet, solver = shelf
    with pytest.raises(ik.ModelError, match="no_such_link"):
        ik.plan(solver, puppet.home, "no_such_link", OVER)
    with pytest.raises(ik.SolverError, match="plan goal"):
        ik.plan(solver, puppet.home, "r_hand", (np.nan, 0, 0))
    with pytest.raises(ik.SolverError, match="timeout"):
        ik.plan(solver, puppet.home, "r_hand", OVER, timeout=-1)


def test_the_solver_is_left_as_it_was(shelf):
    puppet, solver = shelf
    pins = {k: v.target.copy() for k, v in solver.pins.items() if v.target is not None}
    ik.plan(solver, puppet.home, "r_hand", UNDER, seed=0)
    assert solver.dragging is None and solver.collision is not None
    for link, target in pins.items():
        np.testing.assert_array_equal(solver.pins[link].target, target)


def test_a_sweep_of_random_goals_around_the_shelf(shelf):
    """Goals drawn around the shelf (those with a clear pose at them), each one planned
    and judged: every plan keeps everything, whichever side of the board it ends on."""
    puppet, solver = shelf
    rng = np.random.default_rng(7)
    low, high = np.array([0.02, -0.19, 0.12]), np.array([0.11, -0.05, 0.23])
    planned, crossing = 0, 0
    while planned < 8:
        goal = rng.uniform(low, high)
        try:
            plan = ik.plan(solver, puppet.home, "r_hand", goal, seed=planned)
        except ik.PlanError as error:
            assert error.reason in ("inside", "unreachable", "blocked"), str(error)
            continue
        judge(puppet, plan, puppet.home, goal)
        start = puppet.model.kinematics(puppet.home).pose("r_hand")[:3, 3]
        crossing += through_obstacle(puppet, start, goal)
        planned += 1
    assert crossing >= 2  # some of them had to go around the board
