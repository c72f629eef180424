"""The compiled step's inputs by name (ik.compiled packs them, ik.kernel reads them):
the slots of its `params` and the rows of its `joint_data`, and the named tuples
that kernel.step takes, grouped by how often they change.

numba compiles these numbers into ik.kernel, and its cache looks at kernel.py
alone: a change here goes with a new VERSION, which kernel.py must name too (it
refuses to load otherwise), so that the cache is compiled again.
"""

from typing import NamedTuple

import numpy as np

VERSION = 3

# params: the step's flags and constants (float64)
(
    DRAG_FIRST, IDLE_POSTURE, GAIN_LIMIT, GAIN_POSTURE, MAX_STEP, RESOLVE_ITERATIONS,
    LIMIT_WEIGHT, N_DRAG, HAS_PREVIOUS,
    DAMP1_K0, DAMP1_W0, DAMP1_FLOOR, DAMP2_K0, DAMP2_W0, DAMP2_FLOOR,
    CLAMP_SLACK, COLLISION_MARGIN, VERLET_SKIN, TRUST, FLOATING,
) = range(20)  # fmt: skip
PARAMS = 20
DAMPING_END = DAMP2_FLOOR + 1  # params[DAMP1_K0:DAMPING_END]: (k0, w0, floor) x 2

# joint_data rows, each (nv,): rad or m, rad/s or m/s
(
    LOWER, UPPER, SPEED, SOFT_UPPER, SOFT_LOWER, UPPER_OFF, LOWER_OFF,
    POSTURE_WEIGHT, CONTINUOUS, REFERENCE,
) = range(10)  # fmt: skip
JOINT_ROWS = 10


# the group of a row made outside the kernel (Rows.group)
TOP, HELD, DRIVEN = 0, 1, 2  # above every task; beside the pins; beside the drag


class Tree(NamedTuple):
    """The model, packed once. joint_data (JOINT_ROWS, nv); node_i (n, 3): parent frame,
    master, revolute; node_f (n, 5): multiplier, offset, axis; basis (n + 2, 4, 16);
    link_frame (L,), link_offset (L, 4, 4): where each link sits (ik.model)."""

    joint_data: np.ndarray
    node_i: np.ndarray
    node_f: np.ndarray
    basis: np.ndarray
    link_frame: np.ndarray
    link_offset: np.ndarray


class Tasks(NamedTuple):
    """The link and joint tasks (kernel.task_rows): task_i (k, 7) link and six held
    axes; task_f (k, 12) point (link frame, m), gain, caps, six row scales; targets
    (k, 4, 4), the pins'; drag_target and previous (4, 4), the drag's own; joint_tasks
    (m, 3): joint index, target, rate."""

    task_i: np.ndarray
    task_f: np.ndarray
    targets: np.ndarray
    drag_target: np.ndarray
    previous: np.ndarray
    joint_tasks: np.ndarray


class Rows(NamedTuple):
    """Rows made outside the kernel (ik.tasks, ik.collision, ik.balance), pre-weighted:
    J (r, nv), v (r,), group (r,) int64: TOP, HELD or DRIVEN."""

    J: np.ndarray
    v: np.ndarray
    group: np.ndarray


class Shapes(NamedTuple):
    """Self-collision's broad phase (kernel.shapes_near): shape_i (S,) frames, shape_f
    (S, 21), pairs (P, 2), memory, found (P + 1,)."""

    shape_i: np.ndarray
    shape_f: np.ndarray
    pairs: np.ndarray
    memory: np.ndarray
    found: np.ndarray


class State(NamedTuple):
    """What a step updates in place: active (nv,) int8, the limit rows' state; locked
    (nv,) bool; frames (n + 2, 4, 4), the world frames at the clipped q, then the
    world's own."""

    active: np.ndarray
    locked: np.ndarray
    frames: np.ndarray
