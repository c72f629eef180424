"""Row tasks (ik.tasks): a CoM pin, couplings, and a task added from outside, each
held the same by the numpy and the compiled step."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

import ik
from ik.constraints import Rows
from ik.tasks import DRIVEN, RowTask

MODELS = Path(__file__).resolve().parents[2] / "puppet" / "models"
FEET = ("l_foot", "r_foot")


@pytest.fixture(scope="module")
def marionette() -> ik.Model:
    return ik.load_urdf(MODELS / "marionette.urdf")


@pytest.fixture(scope="module", autouse=True)
def compiled_kernel():
    assert ik.kernel_ready(timeout=None)


@pytest.mark.parametrize("axes", ["xy", "z", "position"])
@pytest.mark.parametrize("compiled", [True, False])
def test_a_com_pin_holds_the_com_on_its_axes_while_a_hand_is_dragged(marionette, axes, compiled):
    solver = ik.PinDragSolver(marionette, priority="pins_first", compiled=compiled)
    for foot in FEET:
        solver.pin(foot)
    solver.pin("com", axes=axes)
    q = marionette.neutral()
    com = marionette.com(q)
    held = np.array(ik.constraints.axis_mask(axes)[:3]) if axes != "position" else np.ones(3, bool)
    hand = marionette.link_pose(q, "l_hand")[:3, 3]
    free_moved, worst = 0.0, 0.0
    for k in range(150):
        solver.drag("l_hand", hand + np.array([0.1, 0.05, 0.05]) * min(k, 100) / 100)
        q = solver.step(q, 0.01)
        moved = marionette.com(q) - com
        worst = max(worst, np.abs(moved[held]).max())
        free_moved = max(free_moved, np.abs(moved[~held]).max(initial=0.0))
    assert worst <= 2e-4  # m: each step's linearisation, taken back at the next
    assert np.linalg.norm(marionette.link_pose(q, "l_hand")[:3, 3] - hand) > 0.02  # it moved
    if not held.all():
        assert free_moved > 1e-3  # the free axes were left free
    pin = solver.pins["com"]
    assert pin.axes == axes and np.allclose(pin.target, com)
    assert solver.report.pin_errors["com"][0] <= 2e-4


def test_without_the_com_pin_the_same_drag_moves_the_com(marionette):
    solver = ik.PinDragSolver(marionette, priority="pins_first")
    for foot in FEET:
        solver.pin(foot)
    q = marionette.neutral()
    com, hand = marionette.com(q), marionette.link_pose(q, "l_hand")[:3, 3]
    for k in range(150):
        solver.drag("l_hand", hand + np.array([0.1, 0.05, 0.05]) * min(k, 100) / 100)
        q = solver.step(q, 0.01)
    assert np.linalg.norm((marionette.com(q) - com)[:2]) > 2e-3


def test_a_com_pin_on_a_floating_base_holds_as_the_feet_do():
    model = ik.load_urdf(MODELS / "op3.urdf", floating_base=True)
    q = model.neutral()
    target = model.com(q) + [0.01, 0.0, -0.01]  # a target: 1 cm forward and down
    for compiled in (True, False):
        solver = ik.PinDragSolver(model, priority="pins_first", compiled=compiled)
        solver.pin("com", target)
        x = q.copy()
        for _ in range(50):
            x = solver.step(x, 0.01)
        assert np.linalg.norm(model.com(x) - target) <= 1e-5


def test_unpin_com_lets_it_go_and_bad_com_pins_are_refused(marionette):
    solver = ik.PinDragSolver(marionette)
    solver.pin("com")
    assert "com" in solver.pins
    solver.unpin("com")
    assert "com" not in solver.pins
    with pytest.raises(ik.SolverError, match="the CoM is a point: pin it on x, y or z"):
        solver.pin("com", axes="rz")
    with pytest.raises(ik.SolverError, match="com pin target"):
        solver.pin("com", [0.0, np.nan, 0.0])
    with pytest.raises(ik.SolverError, match="pin weight for 'com'"):
        solver.pin("com", weight=-1.0)


@dataclass(frozen=True)
class JointSum(RowTask):
    """A task written only here: q[a] + q[b] driven to `total` beside the drag."""

    a: int
    b: int
    total: float
    group: int = DRIVEN

    def rows(self, model, q, dt, kin=None):
        J = np.zeros((1, model.nv))
        J[0, self.a] = J[0, self.b] = 1.0
        e = self.total - q[self.a] - q[self.b]
        return Rows(J, np.array([e * min(20.0 * dt, 1.0) / dt])), abs(float(e))


@pytest.mark.parametrize("priority", ["drag_first", "pins_first"])
def test_a_row_task_written_outside_ik_runs_the_same_in_both_steps(marionette, priority):
    """One class and one add_task call: no kernel or packer change, and the compiled
    step gives the numpy step's commands to 1e-9 rad."""
    a, b = marionette.joint_index("l_shoulder_pitch"), marionette.joint_index("r_shoulder_pitch")
    solvers = [ik.PinDragSolver(marionette, priority=priority, compiled=c) for c in (True, False)]
    for s in solvers:
        s.pin("l_foot")
        s.add_task("sum", JointSum(a, b, 0.6))
    q = marionette.neutral()
    for _ in range(100):
        steps = [s.step(q, 0.01) for s in solvers]
        assert np.abs(steps[0] - steps[1]).max() <= 1e-9
        q = steps[1]
    assert abs(q[a] + q[b] - 0.6) < 1e-3  # driven there
    solvers[0].remove_task("sum")
    assert solvers[0].step(q, 0.01) == pytest.approx(q)  # nothing asks to move now
