"""Loading ik.kernel from numba's cache, and filling the cache on a first run.

warm_up() loads the kernel in a background thread; kernel_ready() tells
whether it is loaded. On a cache miss (a first run on a machine, or a changed
kernel) fill_cache() compiles it in child processes (ik.compiler_process)
first, so that numba's compile, Python that holds the GIL for a minute, does
not starve this process's threads. Until then solvers step with the numpy code.
"""

from __future__ import annotations

import threading
import warnings

import numpy as np

_WARM = threading.Event()  # set once ik.kernel is compiled (or loaded from its cache)
_DONE = threading.Event()  # set once that has succeeded or failed
_FILLING = threading.Lock()  # one fill_cache at a time in a process
_KERNEL: list = []  # ik.kernel, once _WARM is set (an import per call costs a microsecond)
_WARMING: list[threading.Thread] = []
_WARM_LOCK = threading.Lock()


def warm_up() -> None:
    """Load ik.kernel from numba's cache in a background thread; on a first run,
    compile it into the cache in child processes first (fill_cache).

    Until it is ready, compiled solvers step with ik.solver's numpy code, which
    gives the same commands: a first run (a compile of under a minute on a
    quiet machine) never waits, and a later start (under a second to load the
    cache) does not either."""
    with _WARM_LOCK:
        if _WARMING:
            return
        thread = threading.Thread(target=_compile, name="ik-kernel-compile", daemon=True)
        _WARMING.append(thread)
        thread.start()


def kernel_ready(timeout: float | None = 0.0) -> bool:
    """Whether the compiled step is ready; waits up to `timeout` s (None: until the
    compile has succeeded or failed; a failure is reported as a thread exception)."""
    warm_up()
    _DONE.wait(timeout)
    return _WARM.is_set()


def _warm_model():
    """A two-joint arm, made without parsing a URDF (yourdfpy's import alone is most
    of a second of the warm start)."""
    from .model import Model
    from .urdf import JointRecord, RobotRecord

    up = np.eye(4)
    up[2, 3] = 0.1
    joints = (
        JointRecord(
            "j1", "revolute", "a", "b", np.eye(4), np.array([0.0, 0, 1]), -1, 1, 1, None, None
        ),
        JointRecord("j2", "revolute", "b", "c", up, np.array([0.0, 1, 0]), -1, 1, 1, None, None),
    )
    return Model(RobotRecord("warm-up", "(warm-up)", ("a", "b", "c"), joints, "a"))


def _compile() -> None:
    from . import compiler_process as child

    try:
        try:
            with child.cache_only():
                exercise_kernel()
        except child.CacheMiss:
            error = fill_cache()
            if error is not None:
                message = f"ik: compiling in child processes failed ({error}); compiling here"
                warnings.warn(message, stacklevel=1)
            exercise_kernel(strict=False)  # loads what the children cached, compiles the rest
        _WARM.set()
    finally:
        _DONE.set()  # ready or not: the numpy step serves on if not


def fill_cache() -> str | None:
    """Compile ik.kernel into numba's cache in child processes (ik.compiler_process),
    two at once: the solver's core (kernel.velocity, over half of the compile)
    beside the kinematics and the self-collision functions; then the step,
    whose compile loads those parts from the cache. Returns None, or what went
    wrong."""
    from . import compiler_process as child

    parts = ("ik.kernel_cache:compile_solver_core", "ik.kernel_cache:compile_geometry")
    with _FILLING:  # a second caller waits, then finds the cache full
        first = child.compile_in_children(parts)
        return first or child.compile_in_child("ik.kernel_cache:exercise_kernel")


def part_signatures() -> dict[str, tuple]:
    """The argument types with which kernel.step calls its parts, by function name
    (exercise_kernel checks them whenever it compiles the step)."""
    import numba

    i1, i2 = np.zeros(1, np.int64), np.zeros((1, 1), np.int64)
    f1, f2, f3 = np.zeros(1), np.zeros((1, 1)), np.zeros((1, 1, 1))
    levels, flags = (f2, f1, f2, f1), np.zeros(1, bool)
    calls = {
        "velocity": (f1, 0.0, levels, f1, f1, (f1, f1, 0.0), f1, flags, f1, 0, f1),
        "frames_of": (f1, i2, f2, f3),
        "shapes_near": (f3, i1, f2, i2, f3, i1, 0.0, 0.0),
        "task_rows": (f3, (i2, f2, i1, f3, 0), (i2, f2, f3), (0, f2, False), 0.0, f2),
        "diagonal_rows": (f1, 0.0, np.zeros(1, np.int8), f2, f1, False),
        "_levels": (f1, 0.0, f2, f1, i2, f2, 0, False),
        "_above": (f2, f1, levels),
    }
    return {name: tuple(numba.typeof(a) for a in args) for name, args in calls.items()}


def compile_solver_core() -> None:
    """kernel.velocity, as kernel.step calls it, into numba's cache."""
    from . import kernel

    kernel.velocity.compile(part_signatures()["velocity"])


def compile_geometry() -> None:
    """The kinematics kernel.step calls, and ik.collision's compiled functions (its
    rows, broad and narrow phase), into numba's cache."""
    from . import kernel

    for name, signature in part_signatures().items():
        if name != "velocity":
            getattr(kernel, name).compile(signature)
    _exercise_collision(_warm_step()[1])


def _exercise_collision(step) -> None:
    from . import gjk, kernel

    pairs, points, normal = np.array([2]), np.zeros((1, 2, 3)), np.zeros((1, 3))
    tree = (step.frames, step.node_i, step.node_f, step.solver.model.nv)
    kernel.distance_rows(*tree, pairs, pairs - 1, points, normal)
    kernel.maybe_near(step.frames, np.zeros((3, 21)), np.zeros((1, 2), np.int64), 0.01)
    gjk.warm_up()


def exercise_kernel(strict: bool = True) -> None:
    """Call every ik.kernel and ik.gjk function a solver uses, with each argument
    type it uses: each is loaded from numba's cache, or compiled into it. A step
    compiled here whose parts were not called with part_signatures() raises
    (strict: fill_cache's child then fails, and names it) or warns."""
    from . import kernel

    m, step = _warm_step()
    if not _KERNEL:
        _KERNEL.append(kernel)
    step.step(m.neutral() + 0.1, 0.01)  # every kernel signature PinDragSolver uses
    # Compiled here, not loaded (a miss is counted even for a compile cache_only
    # stopped): its parts were typed, each loaded or compiled for what it is given.
    if not sum(kernel.step.stats.cache_hits.values()):
        for name, signature in part_signatures().items():
            if signature not in getattr(kernel, name).overloads:
                stale = f"kernel.step calls {name} with other types than {signature}"
                if strict:
                    raise RuntimeError(stale)
                warnings.warn(f"ik: {stale}: fill_cache compiles it for nothing", stacklevel=2)
    _exercise_collision(step)  # (not compile_geometry: a warm start loads only what it uses)


def _warm_step():
    """(model, CompiledStep) of a two-joint arm with a pin, a drag and a joint target:
    every kind of task (building it compiles nothing)."""
    from . import solver
    from .compiled import CompiledStep

    m = _warm_model()
    s = solver.PinDragSolver(m)
    s.pin("b")
    s.drag("c", [0.05, 0.0, 0.1])
    s.move_joint("j1", 0.5)
    return m, CompiledStep(s)
