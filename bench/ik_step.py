"""Microseconds per PinDragSolver.step() with one drag and three pose pins.

    python bench/ik_step.py [--steps N]

Runs the 7-DOF arm and the 30-DOF humanoid test models. When Pinocchio (`pin`)
is installed, it also runs the very same PinDragSolver code with Pinocchio
computing the kinematics (poses and Jacobians) in this process, and prints
our / reference ratios: the ratio is the price of our numpy kinematics.
Medians are what count on a shared machine.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import ik

HERE = Path(__file__).resolve().parent.parent / "tests" / "ik" / "urdf"
CASES = {
    "arm7": (
        "arm7.urdf",
        "tool",
        ["link2", "link4", "link6"],
        {"joint2": 0.5, "joint4": -1.2, "joint6": 0.6},
    ),
    "humanoid": (
        "humanoid.urdf",
        "l_hand",
        ["r_hand", "l_foot", "r_foot"],
        {"l_elbow": -1.0, "r_elbow": -1.0, "l_knee": 0.8, "r_knee": 0.8},
    ),
}


def start_pose(model: ik.Model, bends: dict[str, float]) -> np.ndarray:
    q = model.neutral()
    for name, value in bends.items():
        q[model.joint_index(name)] = value
    return q


def time_ours(model, drag, pins, q0, steps, iterations):
    solver = ik.PinDragSolver(model)
    for link in pins:
        solver.pin(link)
    p0 = model.link_pose(q0, drag)[:3, 3]
    q, out = q0, []
    for k in range(steps):
        solver.drag(drag, p0 + np.array([0.0, 0.0, 0.05]) * np.sin(k / 50))
        t0 = time.perf_counter()
        for _ in range(iterations):
            q = solver.step(q, 0.01)
        out.append(time.perf_counter() - t0)
    return np.array(out) * 1e6


class PinocchioKinematics:
    """ik.Kinematics' interface (pose, point_jacobians) computed by Pinocchio."""

    def __init__(self, ref: PinocchioModel, q: np.ndarray):
        pin = ref.pin
        self.q = q
        self.ref = ref
        pq = ref.to_pin(q)
        pin.computeJointJacobians(ref.pm, ref.data, pq)
        pin.updateFramePlacements(ref.pm, ref.data)

    def pose(self, link: int) -> np.ndarray:
        return self.ref.data.oMf[self.ref.frames[link]].homogeneous

    def point_jacobians(self, links, points=None):
        ref, pin = self.ref, self.ref.pin
        poses = np.array([ref.data.oMf[ref.frames[i]].homogeneous for i in links])
        J = (
            np.array(
                [pin.getFrameJacobian(ref.pm, ref.data, ref.frames[i], ref.world) for i in links]
            )
            @ ref.columns
        )
        return poses, J


class PinocchioModel:
    """Wraps an ik.Model so that PinDragSolver runs on Pinocchio's kinematics."""

    def __init__(self, path: Path, model: ik.Model):
        import pinocchio as pin

        self.pin, self.model = pin, model
        self.pm = pin.buildModelFromUrdf(str(path))
        self.data = self.pm.createData()
        self.world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        self.frames = [self.pm.getFrameId(name) for name in model.link_names]
        # Pinocchio q/v index of each of our joints; its mimic joints as regular ones.
        self.columns = np.zeros((self.pm.nv, model.nv))
        self.slots = []
        for jid in range(1, self.pm.njoints):
            name, joint = self.pm.names[jid], self.pm.joints[jid]
            master, mult, offset = self._master(name)
            self.columns[joint.idx_v, model.joint_index(master)] = mult
            self.slots.append((joint.idx_q, joint.nq, model.joint_index(master), mult, offset))

    def _master(self, name):
        tree = self.model._tree
        for node, j in enumerate(tree.node_names):
            if j == name:
                return self.model.joint_names[tree.master[node]], tree.mult[node], tree.offset[node]
        raise KeyError(name)

    def to_pin(self, q):
        pq = np.zeros(self.pm.nq)
        for iq, nq, master, mult, offset in self.slots:
            theta = mult * q[master] + offset
            if nq == 2:
                pq[iq], pq[iq + 1] = np.cos(theta), np.sin(theta)
            else:
                pq[iq] = theta
        return pq

    def kinematics(self, q):
        return PinocchioKinematics(self, self.model.check_q(q))

    def __getattr__(self, name):
        return getattr(self.model, name)


def time_reference(path, model, drag, pins, q0, steps):
    wrapped = PinocchioModel(path, model)
    return time_ours(wrapped, drag, pins, q0, steps, 1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000)
    args = parser.parse_args()
    try:
        import pinocchio  # noqa: F401

        have_pin = True
    except ImportError:
        have_pin = False
        print("pinocchio (pip install pin) not installed: no reference ratio")
    header = (
        f"{'model':10} {'dof':>4} {'variant':14} {'median':>8} {'p95':>8} {'min':>8} {'ratio':>6}"
    )
    print(header + "   (microseconds per step)")
    for name, (file, drag, pins, bends) in CASES.items():
        model = ik.load_urdf(HERE / file)
        q0 = start_pose(model, bends)
        ref_med = None
        if have_pin:
            ref = time_reference(HERE / file, model, drag, pins, q0, args.steps)
            ref_med = np.median(ref)
        for variant, iterations in (("1 iteration", 1), ("2 iterations", 2)):
            t = time_ours(model, drag, pins, q0, args.steps, iterations)
            ratio = f"{np.median(t) / ref_med:6.2f}" if ref_med and iterations == 1 else ""
            print(
                f"{name:10} {model.nq:4d} {variant:14} {np.median(t):8.1f} "
                f"{np.percentile(t, 95):8.1f} {t.min():8.1f} {ratio:>6}"
            )
        if ref_med is not None:
            print(
                f"{name:10} {model.nq:4d} {'pinocchio ref':14} {ref_med:8.1f} "
                f"{np.percentile(ref, 95):8.1f} {ref.min():8.1f}"
            )


if __name__ == "__main__":
    main()
