"""Self-collision on the bundled marionette (issue 14): with both feet pinned as
poses, a hand dragged into its own shin, or down to the table plate, over 1.5 s
at 100 Hz, stops at contact instead of sinking in."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ik
import puppet

TICKS, DT = 150, 0.01


@pytest.fixture(scope="module")
def marionette():
    description = puppet.load("marionette")
    ik.kernel_ready(None)
    return description


def _goal(model, home, hand: str, into: str) -> np.ndarray:
    if into == "base":  # down through the plate's top, inside its edge
        kin = model.kinematics(home)
        plate = next(s for s in model.shapes if s.link == "base")
        centre = (kin.pose("base") @ plate.origin)[:3, 3]
        start = model.link_pose(home, hand)[:3, 3]
        inside = np.clip(
            start[:2], centre[:2] - plate.half[:2] + 0.02, centre[:2] + plate.half[:2] - 0.02
        )
        return np.array([inside[0], inside[1], centre[2] - 0.02])
    kin = model.kinematics(home)
    shin = next(s for s in model.shapes if s.link == into and s.kind == "box")
    return (kin.pose(into) @ shin.origin)[:3, 3]  # the shin box's centre


def _drag(description, hand: str, into: str, priority: str, guard: bool):
    """Every tick's q and the solver, for a drag from home toward `into`."""
    model, home = description.model, description.home
    solver = ik.PinDragSolver(model, priority=priority, self_collision=guard)
    if guard:
        solver.collision = model.self_collision(home=home)
    for foot in ("l_foot", "r_foot"):
        solver.pin(foot)
    start, goal = model.link_pose(home, hand)[:3, 3], _goal(model, home, hand, into)
    q, trace = home.copy(), []
    for k in range(TICKS):
        solver.drag(hand, start + min(1.0, (k + 1) / TICKS) * (goal - start))
        q = solver.step(q, DT)
        trace.append(q)
    return trace, solver


CASES = [("l_hand", "l_shin"), ("r_hand", "r_shin"), ("l_hand", "base")]


@pytest.mark.parametrize("priority", ["pins_first", "drag_first"])
@pytest.mark.parametrize(("hand", "into"), CASES)
def test_a_dragged_hand_stops_at_contact(marionette, hand, into, priority):
    model, home = marionette.model, marionette.home
    checker = model.self_collision(home=home)
    trace, solver = _drag(marionette, hand, into, priority, guard=True)
    feet = {f: model.link_pose(home, f) for f in ("l_foot", "r_foot")}
    palm = hand.replace("hand", "palm")
    previous = home
    for q in trace:
        assert np.all(np.isfinite(q))
        assert np.all(q >= model.lower) and np.all(q <= model.upper)
        assert np.all(np.abs(q - previous) <= model.velocity_limit * DT + 1e-12)
        previous = q
        kin = model.kinematics(q)
        deepest = min((c.distance for c in checker.near(kin, 0.0)), default=0.0)
        assert deepest > -1e-3, f"{hand} into {into}: {deepest * 1e3:.2f} mm deep"
        if priority == "pins_first":
            for foot, pose in feet.items():
                assert np.linalg.norm(kin.pose(foot)[:3, 3] - pose[:3, 3]) < 1e-3
    kin = model.kinematics(trace[-1])
    reach = min(
        checker.distance(kin, i, j)
        for i, a in enumerate(checker.shapes)
        for j, b in enumerate(checker.shapes)
        if a.link == palm and b.link == into
    )
    assert reach < 0.025, f"the {palm} stopped {reach * 1e3:.1f} mm from the {into}"


@pytest.mark.parametrize(("hand", "into"), CASES[:1])
def test_without_the_guard_the_hand_sinks_in(marionette, hand, into):
    """The check above can fail: the same drag with self_collision off goes in."""
    model = marionette.model
    checker = model.self_collision(home=marionette.home)
    trace, _ = _drag(marionette, hand, into, "pins_first", guard=False)
    deepest = min(
        min((c.distance for c in checker.near(model.kinematics(q), 0.0)), default=0.0)
        for q in trace
    )
    assert deepest < -3e-3


@settings(max_examples=10, deadline=None)
@given(
    hand=st.sampled_from(["l_hand", "r_hand", "head"]),
    priority=st.sampled_from(["pins_first", "drag_first"]),
    targets=st.lists(
        st.tuples(*[st.floats(-0.12, 0.12)] * 2, st.floats(-0.05, 0.2)), min_size=1, max_size=3
    ),
)
def test_random_drags_never_sink_one_link_into_another(marionette, hand, priority, targets):
    model, home = marionette.model, marionette.home
    checker = model.self_collision(home=home)
    solver = ik.PinDragSolver(model, priority=priority, self_collision=True)
    solver.collision = checker
    for foot in ("l_foot", "r_foot"):
        solver.pin(foot)
    q = home.copy()
    for target in targets:  # each held for 0.3 s, reached in a straight line in 0.2 s
        start = model.link_pose(q, hand)[:3, 3]
        for k in range(30):
            solver.drag(hand, start + min(1.0, (k + 1) / 20) * (np.array(target) - start))
            q = solver.step(q, DT)
            deepest = min((c.distance for c in checker.near(model.kinematics(q), 0.0)), default=0)
            assert deepest > -1e-3, f"{deepest * 1e3:.2f} mm deep dragging {hand} to {target}"


def test_the_state_lists_the_pairs_held_apart_and_forgets_them_once_apart(marionette):
    """Through the controller on the simulated bus: a hand dragged into its shin shows
    the pair in State.contacts at about the guard's stop distance, with the angles
    the servos received keeping the pair apart; dragged back up, the pair goes."""
    from puppet.control import commands as cmd

    from .conftest import run, virtual_controller

    controller, bus = virtual_controller()
    model = controller.model
    checker = model.self_collision(home=marionette.home)
    state = run(controller, bus, 5)
    start = model.link_pose(state.commanded, "l_hand")[:3, 3]
    controller.post(cmd.Drag.of("l_hand", start + np.array([-0.04, -0.06, -0.08])))
    seen: dict = {}
    for _ in range(150):
        state = run(controller, bus, 1)
        for c in state.contacts:
            seen[(c.link_a, c.link_b)] = c.distance
    assert ("l_palm", "l_shin") in seen, seen
    assert 0.0 < seen[("l_palm", "l_shin")] < 0.01
    sent = state.commanded.copy()  # then the last goal each servo received, in rad
    for joint in model.joint_names:
        spec = controller.puppet.servo(joint)
        sent[model.joint_index(joint)] = spec.to_angle(bus.servo(spec.id).received[-1][1])
    deepest = min((c.distance for c in checker.near(model.kinematics(sent), 0.0)), default=0.0)
    assert deepest > -1e-3
    controller.post(cmd.Drag.of("l_hand", start + np.array([0.0, 0.0, 0.05])))
    state = run(controller, bus, 150)
    assert state.contacts == ()


def test_a_contact_tracker_joins_shape_pairs_and_forgets_after_shown():
    from puppet.control.state import ContactTracker

    tracker = ContactTracker(shown=0.5)
    held = (("l_palm", "l_shin", 0.003), ("l_shin", "l_palm", 0.002), ("base", "l_palm", 0.004))
    first = tracker.update(1.0, held)
    assert {(c.link_a, c.link_b): c.distance for c in first} == {
        ("l_palm", "l_shin"): 0.002,
        ("base", "l_palm"): 0.004,
    }
    assert len(tracker.update(1.4, (("l_palm", "l_shin", 0.001),))) == 2
    still = tracker.update(1.6, ())
    assert [(c.link_a, c.link_b, c.distance, c.last) for c in still] == [
        ("l_palm", "l_shin", 0.001, 1.4)
    ]
    assert tracker.update(2.0, ()) == ()
