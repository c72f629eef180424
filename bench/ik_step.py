"""Microseconds per IK control step, ours against the lean Pinocchio + numpy SR step.

    python bench/ik_step.py [--steps N] [--quick] [--scale]

What is timed is one control step as the controller calls it: drag() with the
new target, then step(). Each case (bench/robots.py: g1, human, talos, the
panda with an elbow pin, and trees of two and three humanoids) runs our
compiled step, our numpy step and the lean reference (bench/lean_sr.py)
interleaved, step by step, in one process with one BLAS thread, and prints
medians, p95s and our / reference ratios, for drag_first and pins_first.
Targets (issue 13): <= 0.5x at 29-36 joints, <= 0.7x at 72 and 108.

--scale prints load and step times of chains of 10 to 5,000 links (a drag at
the tip, a pose pin in the middle), which should grow about linearly.

It also times the marionette's step with self_collision on against off
(issue 14): with no pair near (target: within 10 % of off), and with its
hand pressed on its shin (two pairs active: printed); and with balance on
against off, swaying well inside its feet and leaning at the edge; and g1's and
talos's compiled step on a floating base against a fixed one (target: <= 1.3x);
and the marionette's step with a style against the same step without (<= 2x).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import robots  # noqa: E402
from cpu_timing import Row, markdown  # noqa: E402

import ik  # noqa: E402

PRIORITIES = ("drag_first", "pins_first")


class Ours:
    """PinDragSolver on a case, dragging its link along a circle-ish path."""

    def __init__(self, case: robots.Case, model: ik.Model, priority: str, compiled: bool):
        self.case = case
        self.solver = ik.PinDragSolver(model, priority=priority, compiled=compiled)
        for link in case.pins:
            self.solver.pin(link)
        for link in case.position_pins:
            self.solver.pin(link, axes="position")
        self.q = robots.start_pose(model.lower, model.upper)
        self.start = model.link_pose(self.q, case.drag)[:3, 3]

    def tick(self, offset: np.ndarray) -> float:
        t0 = time.perf_counter()
        self.solver.drag(self.case.drag, self.start + offset)
        self.q = self.solver.step(self.q, 0.01)
        return time.perf_counter() - t0


class Lean:
    """The lean reference on the same case and start pose."""

    def __init__(self, case: robots.Case, model: ik.Model):
        import pinocchio as pin
        from lean_sr import LeanStep

        self.ref = LeanStep(case.urdf, case.drag, case.pins, case.position_pins)
        self.q = pin.neutral(self.ref.model)
        ours = robots.start_pose(model.lower, model.upper)
        for i, name in enumerate(model.joint_names):
            if self.ref.model.existJointName(name):
                joint = self.ref.model.joints[self.ref.model.getJointId(name)]
                if joint.nq == 1:
                    self.q[joint.idx_q] = ours[i]
        self.start = self.ref.start(self.q)

    def tick(self, offset: np.ndarray) -> float:
        t0 = time.perf_counter()
        self.ref.drag(self.start + offset)
        self.q = self.ref.step(self.q)
        return time.perf_counter() - t0


def path(k: int) -> np.ndarray:
    """The drag's offset at step k (m): 10 cm loops, one every 6 s at 100 Hz."""
    a = 2 * np.pi * k / 600
    return np.array([0.1 * np.sin(a), 0.05 * np.sin(2 * a), 0.1 * (np.cos(a) - 1)])


def interleaved(runners: dict, steps: int) -> dict[str, np.ndarray]:
    """Microseconds per tick of each runner, the runners taking turns every step."""
    times = {name: [] for name in runners}
    for k in range(steps):
        offset = path(k)
        for name, runner in runners.items():
            times[name].append(runner.tick(offset))
    return {name: np.array(t) * 1e6 for name, t in times.items()}


def have_pinocchio() -> bool:
    try:
        import pinocchio  # noqa: F401
    except ImportError:
        return False
    return True


def peer_rows(steps: int) -> list[Row]:
    """Rows of the peer cases, or a line saying what is missing."""
    if not have_pinocchio():
        print("skipped: the lean reference needs Pinocchio (pip install pin)")
        return []
    trees = [c for c in (robots.humanoid_tree(2), robots.humanoid_tree(3)) if c]
    cases = robots.peer_cases() + trees
    if not cases:
        print("skipped: the peers' URDFs need example-robot-data (pip install example-robot-data)")
        return []
    ik.kernel_ready(timeout=None)
    rows = []
    for case in cases:
        model = ik.load_urdf(case.urdf)
        for priority in PRIORITIES:
            runners = {
                "compiled": Ours(case, model, priority, True),
                "numpy": Ours(case, model, priority, False),
                "lean": Lean(case, model),
            }
            t = interleaved(runners, steps)
            ref = float(np.median(t["lean"]))
            what = f"{case.name} ({model.nv}), {priority}"
            for name in ("compiled", "numpy"):
                rows.append(Row("IK step", f"{what}: {name}", t[name], "lean SR step", ref))
            rows.append(Row("IK step", f"{what}: lean SR step", t["lean"], "", None))
    return rows


def scale_rows(sizes=(10, 100, 1000, 5000), steps: int = 60) -> list[Row]:
    """Load and step times of chains of `sizes` links (no reference: printed growth)."""
    ik.kernel_ready(timeout=None)
    rows = []
    for links in sizes:
        case = robots.chain(links)
        t0 = time.perf_counter()
        model = ik.load_urdf(case.urdf)
        load = time.perf_counter() - t0
        runner = Ours(case, model, "drag_first", True)
        runner.q *= 0.1  # nearly straight: nothing near a limit
        runner.start = model.link_pose(runner.q, case.drag)[:3, 3]
        t = interleaved({"ours": runner}, steps if links < 5000 else max(10, steps // 4))
        rows.append(Row("IK scale", f"chain of {links} links: load", np.array([load * 1e6])))
        rows.append(Row("IK scale", f"chain of {links} links: step", t["ours"]))
    return rows


class Marionette:
    """The bundled marionette, both feet pinned, its left hand dragged with the
    self-collision guard on or off: `into` None, in small loops in front of it
    (no pair near); "plate", pressed 2 cm down into the table plate (two
    forearm-plate shape pairs hold it); "shin", into its shin (its forearm and
    palm meet the thigh and pelvis on the way: nine shape pairs)."""

    def __init__(self, guard: bool, into: str | None) -> None:
        import puppet

        description = puppet.load("marionette")
        model, self.q = description.model, description.home.copy()
        self.solver = ik.PinDragSolver(model, priority="pins_first", self_collision=guard)
        if guard:
            self.solver.collision = model.self_collision(home=description.home)
        for foot in ("l_foot", "r_foot"):
            self.solver.pin(foot)
        hand = model.link_pose(self.q, "l_hand")[:3, 3]
        kin = model.kinematics(self.q)
        if into == "shin":
            shin = next(s for s in model.shapes if s.link == "l_shin" and s.kind == "box")
            self.centre = (kin.pose("l_shin") @ shin.origin)[:3, 3]
        elif into == "plate":
            plate = next(s for s in model.shapes if s.link == "base")
            top = (kin.pose("base") @ plate.origin)[2, 3] + plate.half[2]
            self.centre = np.array([hand[0], hand[1], top - 0.02])
        else:
            self.centre = hand + np.array([0.04, 0.0, 0.04])
        self.into = into is not None
        for k in range(300):  # onto the contact, or into the loop
            self.tick(0.01 * path(k) if not into else np.zeros(3))

    def tick(self, offset: np.ndarray) -> float:
        t0 = time.perf_counter()
        self.solver.drag("l_hand", self.centre + (0.0 if self.into else 0.2 * offset))
        self.q = self.solver.step(self.q, 0.01)
        return time.perf_counter() - t0


def collision_rows(steps: int) -> list[Row]:
    """The step with the self-collision guard against the same step without it."""
    ik.kernel_ready(timeout=None)
    rows = []
    cases = ((None, "no pair near"), ("plate", "hand pressed down on the table plate"),
             ("shin", "hand pressed on its shin"))  # fmt: skip
    for into, case in cases:
        runners = {"on": Marionette(True, into), "off": Marionette(False, into)}
        active = len(runners["on"].solver.report.contacts)
        what = f"marionette (17), {case} ({active} pairs active)"
        rows += on_and_off("IK self-collision", what, runners, steps)
    return rows


def on_and_off(benchmark: str, what: str, runners: dict, steps: int) -> list[Row]:
    """Rows for runners "on" and "off", interleaved, "on" as a ratio to "off"."""
    t = interleaved(runners, steps)
    ref = float(np.median(t["off"]))
    return [Row(benchmark, f"{what}: on", t["on"], "off", ref),
            Row(benchmark, f"{what}: off", t["off"], "", None)]  # fmt: skip


class Leaning:
    """The marionette, feet pinned, its head dragged back and forth in x (m), with
    balance on or off: `at_edge` leans far enough to keep the CoM at its edge."""

    def __init__(self, balanced: bool, at_edge: bool) -> None:
        import puppet

        description = puppet.load("marionette")
        model, self.q = description.model, description.home.copy()
        self.solver = ik.PinDragSolver(model, priority="pins_first")
        for foot in ("l_foot", "r_foot"):
            self.solver.pin(foot)
        if balanced:
            self.solver.balance(("l_foot", "r_foot"), margin=0.01)
        self.head = model.link_pose(self.q, "head")[:3, 3]
        self.lean = 0.4 if at_edge else 0.0  # m forward, past where balance allows
        for k in range(300):  # into the lean (or the sway)
            self.tick(0.01 * path(k))

    def tick(self, offset: np.ndarray) -> float:
        t0 = time.perf_counter()
        sway = np.array([self.lean + 0.2 * offset[0], 0.0, 0.0])  # offset: a few cm
        self.solver.drag("head", self.head + sway)
        self.q = self.solver.step(self.q, 0.01)
        return time.perf_counter() - t0


def balance_rows(steps: int) -> list[Row]:
    """The step with balance on against the same step without it."""
    ik.kernel_ready(timeout=None)
    rows = []
    cases = ((False, "a small sway at home, 10 mm inside"), (True, "a lean held at the edge"))
    for at_edge, case in cases:
        runners = {"on": Leaning(True, at_edge), "off": Leaning(False, at_edge)}
        rows += on_and_off("IK balance", f"marionette (17), {case}", runners, steps)
    return rows


class Styled:
    """The marionette, feet pinned, its right hand dragged along the path, with the
    bundled wave style (puppet/models/marionette-wave.style) or without."""

    def __init__(self, styled: bool) -> None:
        import puppet

        description = puppet.load("marionette")
        model, self.q = description.model, description.home.copy()
        style = ik.StyleModel.load(Path(puppet.__file__).parent / "models/marionette-wave.style")
        self.solver = ik.PinDragSolver(model, style=style if styled else None)
        for foot in ("l_foot", "r_foot"):
            self.solver.pin(foot)
        self.hand = model.link_pose(self.q, "r_hand")[:3, 3]

    def tick(self, offset: np.ndarray) -> float:
        t0 = time.perf_counter()
        self.solver.drag("r_hand", self.hand + 0.5 * offset)
        self.q = self.solver.step(self.q, 0.01)
        return time.perf_counter() - t0


def style_rows(steps: int) -> list[Row]:
    """The step with a style against the same step without (target: <= 2x)."""
    ik.kernel_ready(timeout=None)
    runners = {"on": Styled(True), "off": Styled(False)}
    return on_and_off("IK style", "marionette (17), feet pinned, a hand dragged", runners, steps)


def floating_rows(steps: int) -> list[Row]:
    """The compiled step of g1 and talos on a floating base (their root free, the
    feet pinned) against the same robot bolted to the world, interleaved."""
    ik.kernel_ready(timeout=None)
    rows = []
    for case in [c for c in robots.peer_cases() if c.name in ("g1", "talos")]:
        fixed = ik.load_urdf(case.urdf)
        floating = ik.load_urdf(case.urdf, floating_base=True)
        for priority in PRIORITIES:
            runners = {
                "on": Ours(case, floating, priority, True),
                "off": Ours(case, fixed, priority, True),
            }
            start = robots.start_pose(fixed.lower, fixed.upper)
            runners["on"].q = np.concatenate((np.zeros(6), start))
            what = f"{case.name} ({fixed.nv} + 6), {priority}, compiled"
            t = interleaved(runners, steps)
            ref = float(np.median(t["off"]))
            rows += [Row("IK floating base", f"{what}: floating", t["on"], "fixed base", ref),
                     Row("IK floating base", f"{what}: fixed", t["off"], "", None)]  # fmt: skip
    return rows


def _count(text: str) -> int:
    """A whole number of steps, at least 10 (a median of nothing is NaN)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if value < 10:
        raise argparse.ArgumentTypeError(f"at least 10 steps, not {value}")
    return value


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=_count, default=1500, help="steps a case (>= 10)")
    parser.add_argument("--quick", action="store_true", help="300 steps a case")
    parser.add_argument("--scale", action="store_true", help="chains of 10 to 5,000 links")
    args = parser.parse_args()
    from puppet.control.controller import single_blas_thread

    single_blas_thread()
    if args.scale:
        print(markdown(scale_rows(steps=20 if args.quick else 60)))
        return
    steps = 300 if args.quick else args.steps
    rows = peer_rows(steps) + floating_rows(steps) + collision_rows(steps) + balance_rows(steps)
    rows += style_rows(steps)
    print(markdown(rows))


if __name__ == "__main__":
    main()
