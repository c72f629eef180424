"""A drag held past reach settles: the pose converges and stays (ik.trust.next_trust).

Each case drags a hand of the bundled marionette (both feet pinned, self-collision
on, as `puppet teleop` sets it up) to a target 50-70 cm from where the hand starts,
in a seeded random direction, and holds it there for 4 s at 100 Hz. Without the
drag's trust about half of these swung between two poses every tick for as long
as the drag was held, up to the joints' speed limit (a buzz of several degrees on
servos), in either mode and on either path.
"""

import numpy as np
import pytest

import ik
from puppet.description import load

PUPPET = load("marionette")
DT, HOLD_S, SETTLED_S = 0.01, 4.0, 2.5
STILL_RAD = 1e-3  # the most any joint may move in a tick once settled


def solver_for(priority: str, compiled: bool, other_hand: str | None) -> ik.PinDragSolver:
    solver = ik.PinDragSolver(
        PUPPET.model, priority=priority, compiled=compiled, self_collision=True
    )
    solver.collision = PUPPET.self_collision()
    solver.reference = PUPPET.reference
    for link in (*PUPPET.default_pins, *([other_hand] if other_hand else [])):
        solver.pin(link)
    return solver


def hold_far(priority, hand, pin_other, seed, compiled):
    """(steps (K, n), the solver) of a drag held 50-70 cm from where the hand starts."""
    model = PUPPET.model
    other = {"l_hand": "r_hand", "r_hand": "l_hand"}[hand] if pin_other else None
    solver = solver_for(priority, compiled, other)
    rng = np.random.default_rng(seed)
    direction = rng.normal(size=3)
    q = PUPPET.home.copy()
    target = model.link_pose(q, hand)[:3, 3] + direction / np.linalg.norm(direction) * (
        rng.uniform(0.5, 0.7)
    )
    qs = [q]
    for _ in range(round(HOLD_S / DT)):
        solver.drag(hand, target)
        q = solver.step(q, DT)
        qs.append(q)
    return np.array(qs), solver


CASES = [
    (priority, hand, pin_other)
    for priority in ik.solver.PRIORITIES
    for hand in ("l_hand", "r_hand")
    for pin_other in (False, True)
]


@pytest.mark.parametrize(("priority", "hand", "pin_other"), CASES)
@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "numpy"])
def test_a_drag_held_past_reach_converges_and_stays(priority, hand, pin_other, compiled):
    model = PUPPET.model
    seeds = range(4) if compiled else range(1)  # the numpy step is the slow one
    for seed in seeds:
        qs, solver = hold_far(priority, hand, pin_other, seed, compiled)
        assert solver.report.drag_error > 0.2, "the target is past reach by 20 cm or more"
        steps = np.abs(np.diff(qs, axis=0))
        late = steps[round(SETTLED_S / DT) :]
        worst = np.unravel_index(late.argmax(), late.shape)
        assert late.max() <= STILL_RAD, (
            f"seed {seed}: {model.joint_names[worst[1]]} moved {late.max() * 1e3:.1f} mrad "
            f"in a tick {SETTLED_S + worst[0] * DT:.2f} s into the hold"
        )
        # The guarantees that hold without it still hold: range and speed, every tick.
        assert np.all(qs >= model.lower - 1e-12) and np.all(qs <= model.upper + 1e-12)
        assert np.all(steps <= model.velocity_limit * DT + 1e-12)
        if priority == "pins_first":
            for link in PUPPET.default_pins:
                T0, T = (model.link_pose(qs[i], link) for i in (0, -1))
                assert np.linalg.norm(T[:3, 3] - T0[:3, 3]) < 1e-3


@pytest.mark.parametrize("priority", ik.solver.PRIORITIES)
def test_a_settled_drag_follows_again_when_its_target_comes_back_into_reach(priority):
    """The trust that settles a held drag grows back as soon as the target moves: a
    target brought back within reach is reached as fast as a fresh drag's."""
    model = PUPPET.model
    _, solver = hold_far(priority, "l_hand", False, seed=0, compiled=True)
    assert solver.report.trust < 0.01  # settled
    q = solver.step(PUPPET.home.copy(), DT)  # (any in-range q: the solver is stateless in it)
    start = model.link_pose(q, "l_hand")[:3, 3]
    goal = start + np.array([0.0, 0.0, 0.03])
    for k in range(60):  # 0.6 s: the target moves up 3 cm over 0.2 s, then holds
        solver.drag("l_hand", start + min(1.0, (k + 1) / 20) * (goal - start))
        q = solver.step(q, DT)
    assert np.linalg.norm(model.link_pose(q, "l_hand")[:3, 3] - goal) < 1e-3


def test_a_reachable_held_drag_keeps_its_trust_and_its_target():
    """Settling never cuts a reachable drag short: held 5 cm away, the hand gets there."""
    model = PUPPET.model
    solver = solver_for("drag_first", True, None)
    q = PUPPET.home.copy()
    goal = model.link_pose(q, "r_hand")[:3, 3] + np.array([0.03, -0.02, 0.04])
    for _ in range(100):
        solver.drag("r_hand", goal)
        q = solver.step(q, DT)
    assert np.linalg.norm(model.link_pose(q, "r_hand")[:3, 3] - goal) < 1e-4
    assert solver.report.trust == 1.0


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "numpy"])
def test_a_settled_drag_whose_target_jumps_back_into_reach_gets_there(compiled):
    """One jump of the target (a mouse event, a keyboard step, a script), then held: the
    trust comes back at once (ik.trust.returned_trust), not a doubling a step
    that a held target stops after the first."""
    model = PUPPET.model
    _, solver = hold_far("drag_first", "r_hand", False, seed=2, compiled=compiled)
    assert solver.report.trust < 0.01
    q = solver.step(PUPPET.home.copy(), DT)
    goal = model.link_pose(q, "r_hand")[:3, 3] + np.array([0.02, 0.0, 0.02])
    for _ in range(50):  # 0.5 s
        solver.drag("r_hand", goal)
        q = solver.step(q, DT)
    assert np.linalg.norm(model.link_pose(q, "r_hand")[:3, 3] - goal) < 1e-3
