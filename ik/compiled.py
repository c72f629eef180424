"""CompiledStep: PinDragSolver's state packed as arrays for ik.kernel.step.

The model's constants are packed once (kernel_layout.Tree); a task set's arrays
when the solver rebuilds it (a drag, pin or unpin); per step only the drag
target, dt and the priority are written. The kernel takes kernel_layout's named
tuples; numba's dispatcher types every item of them on every call, so once the
types are known the compiled entry point is called directly. It reads the
solver's TaskState, never the solver. What the kernel reports stays one flat
array until someone reads PinDragSolver.report.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import kernel_layout as L
from .constants import CLAMP_SLACK, VERLET_SKIN_M
from .constraints import LinkTaskSet
from .kernel_state import KERNEL, READY, warm_up
from .task_state import TaskState

_FLOAT64 = np.dtype(np.float64)  # native-order float64; any other q goes through check_q


class RawReport(NamedTuple):
    """A compiled step's outcome as the kernel left it (see StepReport). A named
    tuple: a frozen dataclass costs microseconds to make, every tick."""

    pins: tuple[str, ...]
    joints: tuple[str, ...]
    dragging: bool
    out: np.ndarray  # errors (k, 2), joint errors (m,), clamped (nv,), active (nv,), info (8,)

    @property
    def errors(self) -> np.ndarray:
        k = len(self.pins) + self.dragging
        return self.out[: 2 * k].reshape(k, 2)

    @property
    def joint_errors(self) -> np.ndarray:
        k = 2 * (len(self.pins) + self.dragging)
        return self.out[k : k + len(self.joints)]

    def _joint_rows(self) -> tuple[int, int]:
        """(where the per-joint part of out starts, nv): clamped, then active."""
        start = 2 * (len(self.pins) + self.dragging) + len(self.joints)
        return start, (len(self.out) - start - 8) // 2

    @property
    def clamped(self) -> np.ndarray:
        start, nv = self._joint_rows()
        return self.out[start : start + nv] > 0

    @property
    def active(self) -> np.ndarray:
        """(nv,) bool: the limit rows that were on."""
        start, nv = self._joint_rows()
        return self.out[start + nv : start + 2 * nv] != 0

    @property
    def info(self) -> np.ndarray:
        """[k1, k2, sigma1, sigma2, scale, moved, trust, failed]."""
        return self.out[-8:]


class _Tasks:
    """A LinkTaskSet's arrays in the kernel's layout (see kernel.task_rows)."""

    def __init__(
        self, task_set: LinkTaskSet | None, pins: tuple[str, ...], dragging: bool, nv: int
    ):
        tasks = [] if task_set is None else task_set.tasks
        k = len(tasks)
        self.set, self.pins, self.dragging = task_set, pins, dragging
        self.task_i = np.zeros((k, 7), np.int64)
        self.task_f = np.zeros((k, 12))
        self.targets = np.zeros((k, 4, 4))
        if task_set is not None:
            self.task_i[:, 0] = task_set.links
            self.task_i[:, 1:] = task_set.held
            for i, t in enumerate(tasks):
                if t.point is not None:
                    self.task_f[i, :3] = t.point
            self.task_f[:, 3] = task_set.gains
            self.task_f[:, 4:6] = task_set.caps
            self.task_f[:, 6:] = task_set.scale
        self.filled = False
        self.out_size = 2 * k + 2 * nv + 8  # the step's `out` less the joint tasks' m

    def fill(self) -> None:
        """Copy the tasks' targets in (a pin's target is captured at its first step)."""
        for i, t in enumerate(self.set.tasks if self.set else ()):
            self.targets[i] = t.target
        self.filled = True


class CompiledStep:
    """PinDragSolver.step through ik.kernel.step."""

    def __init__(self, model, state: TaskState, limits, posture, vmax, damping, options):
        """model: an ik.Model; state: its solver's TaskState (read every step);
        limits, posture: its JointLimits and Posture; vmax (nv,) rad/s or m/s; damping:
        the two levels' ik.linalg.Damping; options: its SolverOptions."""
        self.model, self.state, self.limits, self.posture = model, state, limits, posture
        tree, o = model.tree, options
        node_i = np.column_stack((tree.parent_frame, tree.master, tree.rev_mask > 0))
        node_f = np.column_stack((tree.mult, tree.offset, tree.axis)).astype(float)
        lim = limits
        weights = posture.weights
        data = np.zeros((L.JOINT_ROWS, model.nv))
        data[L.LOWER], data[L.UPPER], data[L.SPEED] = model.lower, model.upper, vmax
        data[L.SOFT_UPPER], data[L.SOFT_LOWER] = lim.soft_upper, lim.soft_lower
        data[L.UPPER_OFF], data[L.LOWER_OFF] = lim.upper_off, lim.lower_off
        data[L.POSTURE_WEIGHT], data[L.CONTINUOUS] = weights, model.continuous
        data[L.REFERENCE] = posture.reference
        self.reference, self.weights = posture.reference, posture.weights
        self.tree = L.Tree(
            data, node_i.astype(np.int64), node_f, np.ascontiguousarray(tree.basis),
            tree.link_frame.astype(np.int64), np.ascontiguousarray(tree.link_offset),
        )  # fmt: skip
        d1, d2 = damping
        self.params = params = np.zeros(L.PARAMS)
        params[L.IDLE_POSTURE], params[L.MAX_STEP] = o.idle_posture, o.max_step
        params[L.GAIN_LIMIT], params[L.GAIN_POSTURE] = o.gain_limit, o.gain_posture
        params[L.RESOLVE_ITERATIONS], params[L.LIMIT_WEIGHT] = o.resolve_iterations, lim.weight
        params[L.DAMP1_K0 : L.DAMPING_END] = (d1.k0, d1.w0, d1.floor, d2.k0, d2.w0, d2.floor)
        params[L.CLAMP_SLACK], params[L.VERLET_SKIN] = CLAMP_SLACK, VERLET_SKIN_M
        params[L.TRUST], params[L.FLOATING] = 1.0, model.floating_base
        self.floating = model.floating_base
        self._no_drag = np.eye(4)  # the target and previous passed when no drag has them
        # the last step's world frames, and the world's own (the identity: obstacles')
        self.frames = np.zeros((len(tree.parent_frame) + 2, 4, 4))
        self.frames[-1] = np.eye(4)
        self.kernel_state = L.State(limits.active, state.locked, self.frames)
        self.no_rows = L.Rows(np.zeros((0, model.nv)), np.zeros(0), np.zeros(0, np.int64))
        self._shape = (model.nq,)
        self.watch(None, 0.0)
        self._flags = (False, False, False)  # DRAG_FIRST, N_DRAG, HAS_PREVIOUS as written
        self._trust = 1.0  # params[TRUST], the drag's trust, as last written
        self.warm = False  # the kernel was ready at a step (it stays so)
        self._entry = None  # the kernel's compiled entry point for these argument types
        self._entry_for: tuple = (None, None)  # the task arrays it was found for
        self.tasks: _Tasks | None = None
        self.joints_key: tuple | None = None
        self.joint_tasks = np.zeros((0, 3))

    def watch(self, collision, margin: float) -> None:
        """Run `collision`'s broad phase (an ik.collision.SelfCollision, or None) in
        each step, for pairs nearer than `margin` m: `found` then holds its count
        and the pairs' indices, and the collision's memory the shapes' poses."""
        if collision is None:
            none = np.zeros(0, np.int64), np.zeros((0, 2), np.int64)
            arrays = (none[0], np.zeros((0, 21)), none[1], np.zeros((0, 4, 4)))
            self.found = np.zeros(1, np.int64)
        else:
            arrays = collision.packed()
            self.found = np.zeros(len(collision.pairs) + 1, np.int64)
        self.shapes = L.Shapes(*arrays, self.found)
        self.params[L.COLLISION_MARGIN] = margin

    @property
    def ready(self) -> bool:
        """Whether the kernel is compiled; the first ask starts compiling it (a solver
        that never steps, as in `puppet check`, never loads numba). Once it is, `warm`
        says so without the property's calls."""
        if READY.is_set():
            self.warm = True
            return True
        warm_up()
        return False

    def step(
        self, q: np.ndarray, dt: float, rows: L.Rows | None = None
    ) -> tuple[np.ndarray, RawReport]:
        """One step from an in-range or not q (the kernel clips it); only once ready.
        q: anything Model.check_q takes; a float array of the right shape goes to
        the kernel unchecked, which checks it is finite (check_q then names the
        joints), and one that is read-only or strided as a copy: numba would
        compile the whole step again for its type, a minute inside the caller's
        tick. rows: kernel_layout.Rows made outside (couplings, contacts, balance,
        a CoM pin), each at its group's place. The frames at the clipped q are left
        in `frames`."""
        s = self.state
        if type(q) is not np.ndarray or q.dtype is not _FLOAT64 or q.shape != self._shape:
            q = self.model.check_q(q)
        layout = q.flags
        if not (layout.c_contiguous and layout.writeable):
            q = np.array(q, dtype=np.float64)
        tasks = self.tasks  # as _tasks() would find them, checked without the call:
        if tasks is None or tasks.set is not s.task_set or tasks.set is None or not tasks.filled:
            tasks = self._tasks()
        drag, params = s.drag, self.params
        flags = (s.priority == "drag_first", drag is not None)
        flags += (flags[1] and drag.previous is not None,)
        if flags != self._flags:  # a numpy item write costs more than this compare
            params[L.DRAG_FIRST], params[L.N_DRAG], params[L.HAS_PREVIOUS] = self._flags = flags
        trust = 1.0 if drag is None else drag.trust
        if trust != self._trust:
            params[L.TRUST] = self._trust = trust
        # The drag's own arrays, not copies: drag() makes each target a fresh (4, 4)
        # float array and never writes into it, and only this step's end makes it previous.
        target = self._no_drag if drag is None else drag.target
        previous = drag.previous if flags[2] else self._no_drag
        posture = self.posture  # a style gives both anew each step
        if posture.reference is not self.reference or posture.weights is not self.weights:
            self.reference, self.weights = posture.reference, posture.weights
            self.tree.joint_data[L.REFERENCE] = self.reference
            self.tree.joint_data[L.POSTURE_WEIGHT] = self.weights
        joint_tasks = self._joint_tasks() if s.joint_targets else _NO_JOINTS
        out = np.empty(tasks.out_size + len(joint_tasks))
        # tuple.__new__: a NamedTuple's own __new__ is a Python call, every tick.
        inputs = (tasks.task_i, tasks.task_f, tasks.targets, target, previous, joint_tasks)
        args = (
            q, dt, params, self.tree, tuple.__new__(L.Tasks, inputs),
            self.no_rows if rows is None else rows, self.shapes, self.kernel_state, out,
            np.empty(self._shape),
        )  # fmt: skip
        known = self._entry_for  # _call's fast path, without the call
        if self._entry is not None and known[0] is tasks and known[1] is joint_tasks:
            self._entry(*args)
            q_new = args[-1]
        else:
            q_new = self._call(args, tasks, joint_tasks)
        failed = out.item(-1)
        if failed == 2:
            self.model.check_q(q)  # raises: q is not finite
        if drag is not None:
            drag.previous = drag.target  # drag() replaces the target, never writes into it
        if failed:  # ik.linalg raises the same
            raise np.linalg.LinAlgError("eigendecomposition of a task block failed")
        joints = tuple(s.joint_targets) if s.joint_targets else ()
        raw = (tasks.pins, joints, drag is not None, out)
        return q_new, tuple.__new__(RawReport, raw)

    def _call(self, args: tuple, tasks: _Tasks, joint_tasks: np.ndarray) -> np.ndarray:
        """The kernel on `args` through numba's dispatcher, and the compiled entry
        point for their types, which step calls directly from then on: the
        dispatcher works out the type of every argument on every call (a large
        share of a small robot's step); they change only with the task arrays (made here), as q
        is always a plain contiguous writable float array (step makes it one)."""
        kernel = KERNEL[0].step
        kernel(*args)
        compiled = kernel.overloads.get(tuple(kernel.typeof_pyval(a) for a in args))
        self._entry = None if compiled is None else compiled.entry_point
        self._entry_for = (tasks, joint_tasks)
        return args[-1]

    def _tasks(self) -> _Tasks:
        s = self.state
        task_set = s.link_tasks(self.model.characteristic_length)
        if self.tasks is None or self.tasks.set is not task_set:
            self.tasks = _Tasks(task_set, tuple(s.pins), s.drag is not None, self.model.nv)
        if not self.tasks.filled:
            self.tasks.fill()
        return self.tasks

    def captured(self) -> None:
        """A pin took its target: refill the targets at the next step."""
        if self.tasks is not None:
            self.tasks.filled = False

    def _joint_tasks(self) -> np.ndarray:
        """The joint targets as (m, 3) rows; step calls it only when there are some."""
        key = tuple(self.state.joint_targets.values())
        if key != self.joints_key:
            self.joints_key = key
            self.joint_tasks = np.array(key, dtype=float).reshape(-1, 3)
        return self.joint_tasks


_NO_JOINTS = np.zeros((0, 3))
