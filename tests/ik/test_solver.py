"""PinDragSolver: the properties the pin-and-drag notes hold it to."""

import numpy as np
import pytest

import ik

from .conftest import bent, humanoid_start

PINS = ("r_hand", "l_foot", "r_foot")


def pose_errors(model, q, link, target):
    ep, er = ik.pose_error(model.link_pose(q, link), target)
    return np.linalg.norm(ep), np.linalg.norm(er)


def run_drag(solver, q, link, path, dt=0.01):
    """Drag `link` along the positions of `path`, one step each; yields each new q."""
    for p in path:
        solver.drag(link, p)
        q_next = solver.step(q, dt)
        yield q, q_next
        q = q_next


def assert_safe_step(model, q, q_next, dt, slack=1e-9):
    assert np.all(np.isfinite(q_next))
    assert np.all(q_next >= model.lower) and np.all(q_next <= model.upper)
    assert np.all(np.abs(q_next - q) <= model.velocity_limit * dt + slack)


def test_feasible_drag_with_three_pose_pins(humanoid):
    q = humanoid_start(humanoid)
    held = {link: humanoid.link_pose(q, link) for link in PINS}
    solver = ik.PinDragSolver(humanoid)
    for link in PINS:
        solver.pin(link, axes="pose")
    start = humanoid.link_pose(q, "l_hand")[:3, 3]
    goal = start + np.array([0.03, 0.05, 0.08]) * (0.1 / np.linalg.norm([0.03, 0.05, 0.08]))
    path = [start + (goal - start) * k / 100 for k in range(101)]  # 10 cm in 1 s at 100 Hz
    q_start = q
    for _, q in run_drag(solver, q_start, "l_hand", path):
        for link, T in held.items():
            pos, ori = pose_errors(humanoid, q, link, T)
            assert pos <= 1e-3 and np.degrees(ori) <= 0.1, link
    assert np.linalg.norm(humanoid.link_pose(q, "l_hand")[:3, 3] - goal) <= 1e-3
    assert solver.report.moved and set(solver.report.pin_errors) == set(PINS)


def beyond_reach(model, q, link, direction, distance=1.5):
    p = model.link_pose(q, link)[:3, 3]
    return p + np.asarray(direction) / np.linalg.norm(direction) * distance


def test_infeasible_drag_pins_first_holds_pins(humanoid):
    q = humanoid_start(humanoid)
    held = {link: humanoid.link_pose(q, link) for link in PINS}
    solver = ik.PinDragSolver(humanoid, priority="pins_first")
    for link in PINS:
        solver.pin(link)
    far = beyond_reach(humanoid, q, "l_hand", [0.0, 1.0, 0.3])
    errors = []
    q_start = q
    for q_prev, q in run_drag(solver, q_start, "l_hand", [far] * 500):
        assert_safe_step(humanoid, q_prev, q, 0.01)
        for link, T in held.items():
            assert pose_errors(humanoid, q, link, T)[0] <= 1e-3, link
        errors.append(np.linalg.norm(humanoid.link_pose(q, "l_hand")[:3, 3] - far))
    # The hand closes in, then stops at the edge of reach: no overshoot, no jitter.
    assert errors[-1] < errors[0] - 0.1
    assert np.all(np.diff(errors[100:]) <= 1e-9)
    assert errors[-20] - errors[-1] < 2e-3  # creeping into full stretch at < 1 cm/s


def test_infeasible_drag_first_pins_give_way_smoothly(humanoid):
    q = humanoid_start(humanoid)
    target = humanoid.link_pose(q, "r_hand")
    solver = ik.PinDragSolver(humanoid, priority="drag_first")
    solver.pin("r_hand")
    far = beyond_reach(humanoid, q, "l_hand", [0.0, -1.0, -0.5])  # across the body
    pin_error = []
    q_start = q
    for q_prev, q in run_drag(solver, q_start, "l_hand", [far] * 400):
        assert_safe_step(humanoid, q_prev, q, 0.01)
        pin_error.append(pose_errors(humanoid, q, "r_hand", target)[0])
    assert max(pin_error) > 0.05  # the pin gave way to the drag ...
    step = solver.options.drag_speed * 0.01
    assert np.max(np.abs(np.diff(pin_error))) < 3 * step  # ... at the drag's pace, no jumps
    assert abs(pin_error[-1] - pin_error[-20]) < 1e-4  # and settled


def test_pin_unpin_and_priority_switch_mid_drag_stay_within_speed(humanoid):
    q = humanoid_start(humanoid)
    solver = ik.PinDragSolver(humanoid)
    solver.pin("l_foot")
    start = humanoid.link_pose(q, "l_hand")[:3, 3]
    path = [start + np.array([0.0, 0.3, 0.2]) * min(k / 100, 1.0) for k in range(300)]
    q_start = q
    for k, (q_prev, q) in enumerate(run_drag(solver, q_start, "l_hand", path)):
        assert_safe_step(humanoid, q_prev, q, 0.01)
        if k == 30:
            solver.pin("r_hand")
        if k == 60:
            solver.pin("r_foot", axes="position")
        if k == 90:
            solver.priority = "pins_first"
        if k == 120:
            solver.unpin("r_hand")
        if k == 150:
            solver.priority = "drag_first"
        if k == 180:
            solver.unpin("l_foot")


def test_joint_range_is_never_left_and_clamped_error_moves_elsewhere(arm):
    q = bent(arm, joint2=0.5, joint4=-2.3, joint6=0.6)
    # Where the tool would be with the elbow folded past its -2.6 rad limit:
    target = arm.link_pose(bent(arm, joint2=0.5, joint4=-3.0, joint6=0.6), "tool")[:3, 3]
    solver = ik.PinDragSolver(arm)
    clamped = False
    q_start = q
    for q_prev, q in run_drag(solver, q_start, "tool", [target] * 300):
        assert_safe_step(arm, q_prev, q, 0.01)
        clamped |= "joint4" in solver.report.clamped
    assert clamped  # the elbow hit its limit ...
    assert np.linalg.norm(arm.link_pose(q, "tool")[:3, 3] - target) < 1e-4  # ... others took over


def test_stretched_singular_arm_damps_without_oscillation(arm):
    q = arm.neutral()  # straight up: joints 1, 3, 5, 7 share one axis
    solver = ik.PinDragSolver(arm)
    top = arm.link_pose(q, "tool")[:3, 3]
    target = top + np.array([0.0, 0.0, 0.2])  # straight up, beyond reach
    errors, damping = [], []
    q_start = q
    for q_prev, q in run_drag(solver, q_start, "tool", [target] * 100):
        assert_safe_step(arm, q_prev, q, 0.01)
        errors.append(np.linalg.norm(arm.link_pose(q, "tool")[:3, 3] - target))
        damping.append(solver.report.damping[0])
    assert max(damping) > 10 * solver.options.damping_floor  # damping engaged
    assert np.all(np.diff(errors) <= 1e-9)  # monotone or flat


def test_holding_still_without_a_drag(humanoid):
    q0 = humanoid_start(humanoid)
    solver = ik.PinDragSolver(humanoid)
    for link in PINS:
        solver.pin(link)
    q = q0
    for _ in range(50):  # pins alone, before any drag
        q = solver.step(q, 0.01)
    assert np.array_equal(q, q0)
    solver.drag("l_hand", humanoid.link_pose(q, "l_hand")[:3, 3] + [0.0, 0.0, 0.05])
    for _ in range(20):
        q = solver.step(q, 0.01)
    assert not np.array_equal(q, q0)
    solver.release()
    q1 = q
    for _ in range(100):
        q = solver.step(q, 0.01)
    assert np.abs(q - q1).max() < 0.01  # the pins take up their last millimetre ...
    q2 = q
    for _ in range(50):
        q = solver.step(q, 0.01)
    assert np.abs(q - q2).max() < 1e-9  # ... and then nothing moves
    assert solver.report.drag_error != solver.report.drag_error  # NaN: nothing dragged


def test_idle_posture_option_relaxes_toward_reference(arm):
    q = bent(arm, joint2=0.5, joint4=-1.0)
    solver = ik.PinDragSolver(arm, idle_posture=True)
    for _ in range(300):
        q = solver.step(q, 0.01)
    assert np.abs(q).max() < 0.05


def test_floating_base_drag_moves_the_root(arm):
    model = ik.load_urdf(arm.source, floating_base=True)
    q = model.neutral()
    q[model.joint_index("joint4")] = -1.0
    solver = ik.PinDragSolver(model)
    target = model.link_pose(q, "tool")[:3, 3] + [0.5, 0.0, 0.0]
    for _ in range(200):
        solver.drag("tool", target)
        q = solver.step(q, 0.01)
    assert np.linalg.norm(model.link_pose(q, "tool")[:3, 3] - target) < 1e-3
    assert np.linalg.norm(q[:3]) > 0.1  # the root travelled with it


def test_orientation_drag_and_offline_solve(arm):
    q0 = bent(arm, joint2=0.4, joint4=-1.2, joint6=0.5)
    goal_q = bent(arm, joint1=0.3, joint2=0.6, joint4=-1.0, joint6=0.3)
    goal = arm.link_pose(goal_q, "tool")
    solver = ik.PinDragSolver(arm)
    solver.drag("tool", goal[:3, 3], goal[:3, :3], point=[0.0, 0.0, 0.01])
    q = solver.solve(q0, tol=1e-9, max_iter=500)
    T = arm.link_pose(q, "tool")
    pos, ori = ik.pose_error(T, goal)
    assert np.linalg.norm(pos - T[:3, :3] @ [0, 0, 0.01]) < 1e-5  # the point is on target
    assert np.linalg.norm(ori) < 1e-4


def test_pins_view_and_explicit_targets(arm):
    solver = ik.PinDragSolver(arm)
    solver.pin("link4", target=[0.0, 0.1, 0.3], axes="position")
    view = solver.pins["link4"]
    assert view.axes == "position" and np.allclose(view.target[:3, 3], [0.0, 0.1, 0.3])
    with pytest.raises(TypeError):
        solver.pins["link2"] = view  # read-only
    solver.pin("link2")
    assert solver.pins["link2"].target is None  # captured at the next step
    solver.step(arm.neutral(), 0.01)
    assert solver.pins["link2"].target is not None
    solver.unpin("link2")
    assert "link2" not in solver.pins


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (lambda s: s.drag("hand", [0, 0, 0]), ik.ModelError, "unknown link 'hand'"),
        (lambda s: s.pin("hand"), ik.ModelError, "unknown link 'hand'"),
        (lambda s: s.unpin("hand"), ik.ModelError, "unknown link 'hand'"),
        (lambda s: s.drag("tool", [0, np.nan, 0]), ValueError, "not finite"),
        (lambda s: s.drag("tool", [0, 0]), ValueError, "shape"),
        (lambda s: s.drag("tool", [0, 0, 0], np.ones((3, 3))), ValueError, "not a rotation"),
        (lambda s: s.pin("tool", axes="xyzw"), ValueError, "'xyzw' is not made of x y z"),
        (lambda s: s.pin("tool", target=[1, 2, 3], axes="pose"), ValueError, "(4, 4) pose"),
        (lambda s: s.pin("tool", weight=-1), ValueError, "weight"),
        (lambda s: setattr(s, "priority", "legs_first"), ValueError, "priority"),
        (lambda s: s.step(np.zeros(7), 0.0), ValueError, "dt"),
        (lambda s: s.step(np.full(7, np.nan), 0.01), ValueError, "not finite"),
    ],
)
def test_bad_input_is_refused(arm, call, error, message):
    solver = ik.PinDragSolver(arm)
    with pytest.raises(error, match=message.replace("(", r"\(").replace(")", r"\)")):
        call(solver)


@pytest.mark.parametrize(
    ("position", "message"),
    [
        (np.array([0.1, np.nan, 0.3]), "not finite"),
        (np.array([np.inf, 0.2, 0.3]), "not finite"),
        (np.array([0.1, 0.2, -1e9]), "further than"),
        (np.array([0.1, 0.2, 0.3], dtype=np.float32) * np.nan, "not finite"),
    ],
)
def test_a_moving_drag_refuses_a_bad_target_and_keeps_its_own(arm, position, message):
    solver = ik.PinDragSolver(arm)
    solver.drag("tool", np.array([0.1, 0.2, 0.3]))
    solver.drag("tool", np.array([0.1, 0.2, 0.35]))  # the same drag moving on
    with pytest.raises(ValueError, match=message):
        solver.drag("tool", position)
    assert solver.drag_target[:3, 3].tolist() == [0.1, 0.2, 0.35]
    solver.drag("link2", np.array([0.0, 0.1, 0.2]))  # another link: a new drag
    assert solver.dragging == "link2" and solver.drag_target[:3, 3].tolist() == [0.0, 0.1, 0.2]


def test_bad_options_are_refused(arm):
    with pytest.raises(ik.SolverError, match="unknown solver option.*gain_dragg"):
        ik.PinDragSolver(arm, gain_dragg=3)
    with pytest.raises(ik.SolverError, match="gain_pin"):
        ik.PinDragSolver(arm, gain_pin=-1)


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [
        ("resolve_iterations", 1.5, "resolve_iterations must be a whole number"),
        ("max_step", 0, "max_step must be > 0"),
        ("gain_drag", "3", "gain_drag must be a number"),
        ("idle_posture", 1, "idle_posture must be True or False"),
    ],
)
def test_options_that_would_fail_or_freeze_later_are_refused_now(arm, option, value, message):
    with pytest.raises(ValueError, match=message):
        ik.PinDragSolver(arm, **{option: value})


@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("priority", ["pins_first", "drag_first"])
def test_a_pin_on_z_holds_the_height_and_lets_the_link_slide(humanoid, compiled, priority):
    """solver.pin(link, axes="z"): the world height holds over a drag; the other axes
    are free, so the pinned hand moves sideways with the body."""
    q = humanoid_start(humanoid)
    solver = ik.PinDragSolver(humanoid, priority=priority, compiled=compiled)
    solver.pin("l_foot")
    solver.pin("r_foot")
    solver.pin("r_hand", axes="z")
    start = humanoid.link_pose(q, "r_hand")[:3, 3]
    hand = humanoid.link_pose(q, "l_hand")[:3, 3]
    goal = hand + np.array([0.0, 0.04, -0.03])
    path = [hand + (goal - hand) * min(k, 100) / 100 for k in range(151)]
    q_start = q
    for _, q in run_drag(solver, q_start, "l_hand", path):
        here = humanoid.link_pose(q, "r_hand")[:3, 3]
        assert abs(here[2] - start[2]) <= 1e-3
    assert np.linalg.norm(here[:2] - start[:2]) > 5e-3  # it slid
    assert np.linalg.norm(humanoid.link_pose(q, "l_hand")[:3, 3] - goal) < 5e-3


@pytest.mark.parametrize(
    ("axes", "held"),
    [
        ("pose", (1, 1, 1, 1, 1, 1)),
        ("position", (1, 1, 1, 0, 0, 0)),
        ("orientation", (0, 0, 0, 1, 1, 1)),
        ("z", (0, 0, 1, 0, 0, 0)),
        ("xy", (1, 1, 0, 0, 0, 0)),
        ("xyz rz", (1, 1, 1, 0, 0, 1)),
        (" rx ry ", (0, 0, 0, 1, 1, 0)),
    ],
)
def test_pin_axes_are_any_world_axes(axes, held):
    assert ik.constraints.axis_mask(axes) == tuple(bool(h) for h in held)


@pytest.mark.parametrize(
    ("axes", "message"),
    [("w", "'w' is not made of x y z rx ry rz"), ("x x", "names 'x' twice"), ("", "holds no axis"),
     ("r", "'r' is not made of"), (3, "must be a string")],
)  # fmt: skip
def test_bad_pin_axes_say_what_is_wrong(arm, axes, message):
    solver = ik.PinDragSolver(arm)
    with pytest.raises(ValueError, match=message):
        solver.pin(arm.link_names[-1], axes=axes)


def test_a_pin_target_matches_its_axes(arm):
    solver = ik.PinDragSolver(arm)
    tool = arm.link_names[-1]
    solver.pin(tool, [0.1, 0.0, 0.3], axes="xz")  # a position for translation axes
    solver.pin(tool, np.eye(3), axes="rz")  # a rotation for rotation axes
    with pytest.raises(ValueError, match=r"axes 'z rz' must be a \(4, 4\) pose, got shape"):
        solver.pin(tool, [0.1, 0.0, 0.3], axes="z rz")


def coupling_error(model, q, joint, master, ratio, offset=0.0) -> float:
    return abs(q[model.joint_index(joint)] - ratio * q[model.joint_index(master)] - offset)


@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("priority", ["pins_first", "drag_first"])
def test_couplings_hold_over_a_drag(humanoid, compiled, priority):
    """solver.couple(joint, master, ratio, offset): held above the drag and the pins."""
    q = humanoid_start(humanoid)  # both couplings hold here
    solver = ik.PinDragSolver(humanoid, priority=priority, compiled=compiled)
    for link in ("l_foot", "r_foot"):
        solver.pin(link)
    solver.couple("l_elbow", "l_shoulder_pitch", 2.0)
    solver.couple("head_yaw", "waist_yaw", -1.0, 0.0)
    hand = humanoid.link_pose(q, "l_hand")[:3, 3]
    goal = hand + np.array([0.05, 0.08, 0.06])
    path = [hand + (goal - hand) * min(k, 100) / 100 for k in range(151)]
    q_start = q
    moved = 0.0
    for q_prev, q in run_drag(solver, q_start, "l_hand", path):
        assert_safe_step(humanoid, q_prev, q, 0.01)
        assert coupling_error(humanoid, q, "l_elbow", "l_shoulder_pitch", 2.0) <= 1e-4
        assert coupling_error(humanoid, q, "head_yaw", "waist_yaw", -1.0) <= 1e-4
        moved = max(moved, abs(q[humanoid.joint_index("l_elbow")] - q_start[7]))
    assert moved > 0.05  # the coupled joints took part in the drag
    assert solver.couplings["l_elbow"] == ("l_shoulder_pitch", 2.0, 0.0)


@pytest.mark.parametrize("compiled", [True, False])
def test_a_coupling_off_its_ratio_is_brought_to_it_with_nothing_dragged(humanoid, compiled):
    q = humanoid_start(humanoid)
    solver = ik.PinDragSolver(humanoid, compiled=compiled)
    solver.couple("r_elbow", "r_shoulder_pitch", 1.0, 0.2)  # at start: 0.7 rad off
    for _ in range(300):
        q_next = solver.step(q, 0.01)
        assert_safe_step(humanoid, q, q_next, 0.01)
        q = q_next
    assert coupling_error(humanoid, q, "r_elbow", "r_shoulder_pitch", 1.0, 0.2) <= 1e-4


def test_compiled_and_numpy_agree_with_couplings(humanoid):
    q = humanoid_start(humanoid)
    solvers = [ik.PinDragSolver(humanoid, compiled=c) for c in (True, False)]
    hand = humanoid.link_pose(q, "r_hand")[:3, 3]
    for s in solvers:
        s.pin("l_foot")
        s.couple("r_elbow", "r_shoulder_pitch", 1.5, -0.25)
        s.couple("waist_pitch", "head_pitch", 0.5)
    qs = [q, q]
    for k in range(60):
        for s in solvers:
            s.drag("r_hand", hand + np.array([0.0, -0.001, 0.001]) * k)
        qs = [s.step(x, 0.01) for s, x in zip(solvers, qs, strict=True)]
        assert np.max(np.abs(qs[0] - qs[1])) <= 1e-9


@pytest.mark.parametrize(
    ("args", "message"),
    [(("l_elbow", "l_elbow", 1.0), "to itself"), (("l_elbow", "nope", 1.0), "nope"),
     (("l_elbow", "l_shoulder_pitch", float("nan")), "ratio .* must be finite"),
     (("l_elbow", "l_shoulder_pitch", 1.0, float("inf")), "offset .* must be finite")],
)  # fmt: skip
def test_bad_couplings_say_what_is_wrong(humanoid, args, message):
    solver = ik.PinDragSolver(humanoid)
    with pytest.raises(ValueError, match=message):
        solver.couple(*args)


def test_two_joints_cannot_each_be_coupled_to_the_other(humanoid):
    solver = ik.PinDragSolver(humanoid)
    solver.couple("l_elbow", "l_shoulder_pitch", 2.0)
    with pytest.raises(ValueError, match="each be coupled to the other"):
        solver.couple("l_shoulder_pitch", "l_elbow", 0.5)
    solver.uncouple("l_elbow")
    solver.couple("l_shoulder_pitch", "l_elbow", 0.5)
    assert set(solver.couplings) == {"l_shoulder_pitch"}
