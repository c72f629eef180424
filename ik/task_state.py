"""TaskState: what a PinDragSolver has been asked to hold and move, shared by its numpy
step (ik.solver) and the kernel's packer (ik.compiled), which reads it and never the
solver itself."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .constraints import Drag, LinkTask, LinkTaskSet


@dataclass
class TaskState:
    """drag: the dragged link's task, or None. pins: link -> its task. joint_targets:
    joint -> (q index, target rad or m, rate rad/s or m/s). locked: (nv,) bool, the
    coordinates held where q has them. priority: "drag_first" or "pins_first".
    task_set: the drag and pins as one LinkTaskSet, None until built (link_tasks).
    uncaptured: a pin waits for its first step to take its target."""

    locked: np.ndarray
    priority: str = "drag_first"
    drag: Drag | None = None
    pins: dict[str, LinkTask] = field(default_factory=dict)
    joint_targets: dict[str, tuple[int, float, float]] = field(default_factory=dict)
    task_set: LinkTaskSet | None = None
    uncaptured: bool = False

    def link_tasks(self, length: float) -> LinkTaskSet | None:
        """The drag (first) and the pins as one LinkTaskSet, built when they changed;
        None when there are none. length: the model's (m), the position rows' unit."""
        if self.task_set is None and (self.drag or self.pins):
            tasks = ([self.drag] if self.drag else []) + list(self.pins.values())
            self.task_set = LinkTaskSet(tasks, length)
        return self.task_set
