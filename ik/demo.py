"""A short pin-and-drag run printed as a table (`puppet teleop` drags interactively).

    python -m ik.demo [URDF] [--drag LINK] [--pin LINK ...] [--priority MODE]

Drags a link 10 cm up and 10 cm sideways in 2 s at 100 Hz, with the other
links pinned as full poses, and prints the drag and pin errors every 0.2 s.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from . import ModelError, PinDragSolver, SolverError, load_urdf, pose_error

DEFAULT = Path(__file__).parent / "models" / "humanoid.urdf"  # bundled: runs from anywhere


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="pin-and-drag IK demo")
    parser.add_argument("urdf", nargs="?", type=Path, default=DEFAULT)
    parser.add_argument("--drag", default="l_hand")
    parser.add_argument("--pin", action="append", default=None)
    parser.add_argument("--priority", default="drag_first")
    args = parser.parse_args(argv)
    pins = args.pin if args.pin is not None else ["r_hand", "l_foot", "r_foot"]
    try:
        model = load_urdf(args.urdf)
        solver = PinDragSolver(model, priority=args.priority)
        q = model.neutral()
        for name in model.joint_names:  # a relaxed pose: bend what bends
            if name.endswith(("elbow", "joint4")):
                q[model.joint_index(name)] = np.clip(
                    -1.0, model.lower[model.joint_index(name)], model.upper[model.joint_index(name)]
                )
        held = {link: model.link_pose(q, link) for link in pins}
        for link in pins:
            solver.pin(link)
        start = model.link_pose(q, args.drag)[:3, 3]
    except (ModelError, SolverError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{model.name}: {model.nq} joints; dragging {args.drag}, pinned {', '.join(pins)}")
    print(f"{'t (s)':>6} {'drag err (mm)':>14} {'worst pin (mm)':>15} {'step (us)':>10}")
    cost = []
    for k in range(201):
        target = start + np.array([0.0, 0.1, 0.1]) * min(k / 200, 1.0)
        solver.drag(args.drag, target)
        t0 = time.perf_counter()
        q = solver.step(q, 0.01)
        cost.append(time.perf_counter() - t0)
        if k % 20 == 0:
            err = np.linalg.norm(model.link_pose(q, args.drag)[:3, 3] - target)
            worst = max(
                (
                    np.linalg.norm(pose_error(model.link_pose(q, link), T)[0])
                    for link, T in held.items()
                ),
                default=0.0,
            )
            print(
                f"{k / 100:6.2f} {err * 1e3:14.3f} {worst * 1e3:15.3f} "
                f"{np.median(cost) * 1e6:10.0f}"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
