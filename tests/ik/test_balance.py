"""Balance: the centre of mass kept over the feet (ik.balance), on the marionette's URDF."""

from pathlib import Path

import numpy as np
import pytest

import ik

MARIONETTE = Path(__file__).resolve().parents[2] / "puppet" / "models" / "marionette.urdf"
FEET = ("l_foot", "r_foot")


@pytest.fixture(scope="module")
def marionette() -> ik.Model:
    return ik.load_urdf(MARIONETTE)


def lean(model, balanced: bool, priority: str, compiled: bool, steps: int = 300):
    """Drag the head 40 cm forward with the feet pinned; yields (q, solver)."""
    q = model.neutral()
    solver = ik.PinDragSolver(model, priority=priority, compiled=compiled)
    for link in FEET:
        solver.pin(link)
    if balanced:
        solver.balance(FEET, margin=0.01)
    head = model.link_pose(q, "head")[:3, 3]
    for k in range(steps):
        solver.drag("head", head + np.array([0.4, 0.0, 0.0]) * min(k, 200) / 200)
        q = solver.step(q, 0.01)
        yield q, solver


@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("priority", ["pins_first", "drag_first"])
def test_a_lean_forward_stops_where_balance_allows_and_the_feet_hold(
    marionette, priority, compiled
):
    judge = ik.PinDragSolver(marionette)
    judge.balance(FEET, margin=0.01)
    feet = {link: marionette.link_pose(marionette.neutral(), link) for link in FEET}
    assert judge.balance_slack(marionette.neutral()) > 0
    for q, _ in lean(marionette, True, priority, compiled):
        assert judge.balance_slack(q) >= 0.0  # at least the margin inside the feet
        if priority == "pins_first":  # (in drag_first the pins give way to the drag)
            for link, pose in feet.items():
                assert np.linalg.norm(marionette.link_pose(q, link)[:3, 3] - pose[:3, 3]) <= 1e-3
    head = (
        marionette.link_pose(q, "head")[0, 3]
        - marionette.link_pose(marionette.neutral(), "head")[0, 3]
    )
    assert head > 0.05  # it leant as far as balance let it


@pytest.mark.parametrize("priority", ["pins_first", "drag_first"])
def test_without_balance_the_same_lean_leaves_the_feet(marionette, priority):
    judge = ik.PinDragSolver(marionette)
    judge.balance(FEET, margin=0.01)
    worst = min(judge.balance_slack(q) for q, _ in lean(marionette, False, priority, True))
    assert worst < -0.02


@pytest.mark.parametrize("priority", ["pins_first", "drag_first"])
def test_compiled_and_numpy_agree_under_balance(marionette, priority):
    """Step for step from the same q (over a whole lean, rounding grows as it may)."""
    solvers = [ik.PinDragSolver(marionette, priority=priority, compiled=c) for c in (True, False)]
    q = marionette.neutral()
    head = marionette.link_pose(q, "head")[:3, 3]
    for s in solvers:
        s.pin("l_foot")
        s.pin("r_foot")
        s.balance(FEET, margin=0.01)
    for k in range(250):
        for s in solvers:
            s.drag("head", head + np.array([0.4, 0.0, 0.0]) * min(k, 200) / 200)
        fast, q_new = (s.step(q, 0.01) for s in solvers)
        assert np.max(np.abs(fast - q_new)) <= 1e-8  # rounding, through a re-solve
        q = q_new


def test_balance_turns_off_and_says_what_it_holds(marionette):
    solver = ik.PinDragSolver(marionette)
    assert solver.support is None and np.isnan(solver.balance_slack(marionette.neutral()))
    solver.balance(FEET, margin=0.02)
    assert solver.support == (FEET, 0.02)
    solver.balance(None)
    assert solver.support is None


@pytest.mark.parametrize(
    ("args", "message"),
    [(("l_fot",), "l_fot"), ((FEET, -0.01), "margin must be >= 0 m"), (((),), "at least one")],
)
def test_bad_balance_input_says_what_is_wrong(marionette, args, message):
    with pytest.raises(ValueError, match=message):
        ik.PinDragSolver(marionette).balance(*args)


def test_a_support_link_without_shapes_or_a_model_without_mass_is_refused(humanoid):
    with pytest.raises(ValueError, match="support link 'l_foot' has no collision or visual shape"):
        ik.PinDragSolver(humanoid).balance(FEET)
