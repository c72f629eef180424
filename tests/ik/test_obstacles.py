"""Obstacles (ik.Obstacle): fixed shapes in the world that the solver keeps every link
off, with self-collision's rows, margin and stop distance, fixed base or floating."""

from pathlib import Path

import numpy as np
import pytest

import ik

MARIONETTE = Path(__file__).parents[2] / "puppet" / "models" / "marionette.urdf"
STOP = ik.SolverOptions().collision_stop  # m: where a watched pair is held


@pytest.fixture(scope="module")
def marionette():
    return ik.load_urdf(MARIONETTE)


def walls():
    """Three kinds in front of the right hand (it hangs at x = 0, y = -0.10 m)."""
    return {
        "box": ik.Obstacle.box("wall", (0.04, 0.2, 0.3), xyz=(0.07, -0.1, 0.15)),
        "sphere": ik.Obstacle.sphere("ball", 0.03, xyz=(0.08, -0.1, 0.12)),
        "capsule": ik.Obstacle.capsule("post", 0.02, 0.4, xyz=(0.07, -0.1, 0.1)),
    }


def nearest(solver, q) -> float:
    """The smallest distance (m) of any link shape to any obstacle at q."""
    collision = solver.collision
    kin = solver.model.kinematics(q)
    n_links = len(collision.shapes) - len(collision.obstacles)
    return min(
        collision.distance(kin, o, s)
        for o in range(n_links, len(collision.shapes))
        for s in range(n_links)
        if not solver.model.same_body(collision.shapes[s].link, "base")
        or solver.model.floating_base
    )


@pytest.mark.parametrize("kind", ["box", "sphere", "capsule"])
@pytest.mark.parametrize("priority", ["drag_first", "pins_first"])
@pytest.mark.parametrize("compiled", [True, False])
def test_a_hand_dragged_into_an_obstacle_stops_short_of_it(marionette, kind, priority, compiled):
    if compiled:
        assert ik.kernel_ready(timeout=None)
    obstacle = walls()[kind]
    solver = ik.PinDragSolver(
        marionette, priority=priority, obstacles=[obstacle], compiled=compiled
    )
    assert solver.obstacles == (obstacle,) and solver.options.self_collision is False
    for foot in ("l_foot", "r_foot"):
        solver.pin(foot)
    q = marionette.neutral()
    target = obstacle.pose[:3, 3].copy()  # into the obstacle: its centre
    target[2] = marionette.link_pose(q, "r_hand")[2, 3]  # at the hand's height
    gaps = []
    for _ in range(300):
        solver.drag("r_hand", target)
        q = solver.step(q, 0.01)
        gaps.append(nearest(solver, q))
    assert min(gaps) > -1e-3  # never more than 1 mm in
    assert abs(gaps[-1] - STOP) < 1e-3  # held at the stop distance, not left behind
    reached = marionette.link_pose(q, "r_hand")[:3, 3]
    assert reached[0] < target[0] - 0.015  # short of the target: it did not go in
    assert any(obstacle.name in (c[0], c[1]) for c in solver.report.contacts)


@pytest.mark.parametrize("priority", ["drag_first", "pins_first"])
def test_the_compiled_step_keeps_off_obstacles_as_the_numpy_step_does(marionette, priority):
    assert ik.kernel_ready(timeout=None)
    wall = walls()["box"]
    solvers = [
        ik.PinDragSolver(marionette, priority=priority, obstacles=[wall], compiled=c)
        for c in (True, False)
    ]
    q = marionette.neutral()
    target = marionette.link_pose(q, "r_hand")[:3, 3] + [0.2, 0.0, 0.05]
    for _ in range(150):
        steps = []
        for s in solvers:
            s.drag("r_hand", target)
            steps.append(s.step(q, 0.01))
        assert np.abs(steps[0] - steps[1]).max() <= 1e-9
        q = steps[1]
    assert solvers[0].report.contacts and solvers[1].report.contacts


def test_obstacles_and_self_collision_together(marionette):
    """Both kinds of pairs at once: the hand off the wall and off the other links."""
    wall = walls()["box"]
    solver = ik.PinDragSolver(marionette, obstacles=[wall], self_collision=True)
    collision = solver.collision
    names = {name for pair in collision.pairs for name in pair}
    assert "wall" in names and "torso" in names
    self_pairs = [p for p in collision.pairs if "wall" not in p]
    assert len(self_pairs) == len(marionette.self_collision().pairs)
    # every link shape that can move is paired with the wall (the fixed base's cannot)
    wall_pairs = {p[1] for p in collision.pairs if p[0] == "wall"}
    moving = {s.link for s in marionette.shapes if not marionette.same_body(s.link, "base")}
    assert wall_pairs == moving and "l_foot" not in moving  # it stands on its left foot


def test_a_floating_base_is_kept_off_an_obstacle():
    """The whole body moves with a free root, so every shape is paired, the root's too;
    a head dragged up into a ceiling stops under it, the feet still pinned."""
    model = ik.load_urdf(MARIONETTE, floating_base=True)
    q = model.neutral()
    head = model.link_pose(q, "head")[:3, 3]
    above = (head[0], head[1], head[2] + 0.1)  # 4 cm over the head's top
    ceiling = ik.Obstacle.box("ceiling", (0.4, 0.4, 0.02), xyz=above)
    for compiled in (True, False):
        solver = ik.PinDragSolver(
            model, priority="pins_first", obstacles=[ceiling], compiled=compiled
        )
        assert "base" in {p[1] for p in solver.collision.pairs}
        for foot in ("l_foot", "r_foot"):  # standing: the legs, not the root, hold it
            solver.pin(foot)
        gaps = []
        for _ in range(200):
            solver.drag("head", head + [0.0, 0.0, 0.2])
            q_next = solver.step(q, 0.01)
            gaps.append(nearest(solver, q_next))
            q = q_next
        assert min(gaps) > -1e-3
        assert model.link_pose(q, "head")[2, 3] < head[2] + 0.07
        assert max(err[0] for err in solver.report.pin_errors.values()) < 1e-3  # feet held
        q = model.neutral()


def test_an_obstacle_touching_a_link_at_home_is_left_out_and_said(marionette):
    floor = ik.Obstacle.box("floor", (1.0, 1.0, 0.02), xyz=(0, 0, -0.01))
    collision = marionette.self_collision(obstacles=[floor], self_pairs=False)
    touching = {(a, b) for a, b, _ in collision.overlapping_at_home}
    assert touching == {("floor", "r_foot")}  # the left foot is the fixed base's
    assert ("floor", "r_foot") not in collision.pairs and ("floor", "r_shin") in collision.pairs


@pytest.mark.parametrize(
    "obstacles, message",
    [
        ([ik.Obstacle.sphere("head", 0.1)], "obstacle #1: the name 'head' is a link's"),
        (
            [ik.Obstacle.sphere("ball", 0.1), ik.Obstacle.sphere("ball", 0.2)],
            "obstacle #2: the name 'ball' is another obstacle's",
        ),
        ([("box", 1.0)], "obstacle #1 must be an ik.Obstacle, not tuple"),
    ],
)
def test_bad_obstacles_are_refused_by_name(marionette, obstacles, message):
    with pytest.raises(ik.ModelError, match=message):
        ik.PinDragSolver(marionette, obstacles=obstacles)


def test_an_obstacles_pose_is_its_xyz_and_rpy():
    box = ik.Obstacle.box("b", (0.1, 0.2, 0.3), xyz=(1, 2, 3), rpy=(0, 0, np.pi / 2))
    assert np.allclose(box.pose[:3, 3], [1, 2, 3])
    assert np.allclose(box.pose[:3, :3] @ [1, 0, 0], [0, 1, 0])
    assert np.allclose(box.shape.half, [0.05, 0.1, 0.15]) and box.name == "b"
