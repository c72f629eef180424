"""Loading ik.kernel from numba's cache, and filling the cache on a first run.

load() is ik.kernel_state's loader (ik.warm_up runs it in a background thread):
it exercises the kernel on a small solver, every kind of task (its warm-up
fixtures), which loads each function from numba's cache. On a cache miss (a
first run on a machine, or a changed kernel) a detached worker (ik.warmup)
fills the cache with fill_cache(), in child processes (ik.compiler_process),
so that numba's compile, Python that holds the GIL for tens of seconds, does
not starve this process's threads, and so that it finishes even if this
process ends first. Until then solvers step with the numpy code.

The children split the compile by parts (CORE_PARTS, GEOMETRY_PARTS), each
compiled for the types its callers give it (part_signatures), so that each
function is compiled once, by one of them, and the other loads it.
"""

from __future__ import annotations

import threading
import warnings

import numpy as np

from . import compiler_process as child
from . import kernel_layout as L
from . import kernel_state
from .compile_worker import compile_detached
from .model import Model
from .solver import PinDragSolver
from .urdf import JointRecord, RobotRecord

_FILLING = threading.Lock()  # one fill_cache at a time in a process


def _warm_model():
    """A two-joint arm, made without parsing a URDF (yourdfpy's import alone is most
    of a second of the warm start)."""
    up = np.eye(4)
    up[2, 3] = 0.1
    joints = (
        JointRecord(
            "j1", "revolute", "a", "b", np.eye(4), np.array([0.0, 0, 1]), -1, 1, 1, None, None
        ),
        JointRecord("j2", "revolute", "b", "c", up, np.array([0.0, 1, 0]), -1, 1, 1, None, None),
    )
    return Model(RobotRecord("warm-up", "(warm-up)", ("a", "b", "c"), joints, "a"))


def load() -> None:
    """Load ik.kernel from numba's cache into kernel_state.KERNEL; on a cache miss,
    say so (kernel_state.COMPILING) and fill the cache in child processes first."""
    try:
        with child.cache_only():
            exercise_kernel()
    except child.CacheMiss:
        kernel_state.COMPILING.set()
        error = compile_detached()  # by a worker that outlives this process (ik.warmup)
        if error is not None:
            message = f"ik: {error}; compiling in this process"
            warnings.warn(message, stacklevel=1)
        exercise_kernel(strict=False)  # loads what the worker cached, compiles the rest


# The functions ik calls from Python: only these get numba's module-level
# optimization in fill_cache's children (compiler_process.optimizing_only).
ENTRY_POINTS = (
    "step",
    "maybe_near",
    "distance_rows",
    "measure_pairs",
    "posed_distance",
    "posed_penetration",
    "track",
    "fill_posture",
    "frames_of",  # ik.plan_check's forward kinematics, a pose a check
)
# What each of fill_cache's two children compiles, in this order, before the
# step (the core) or ik.gjk (the geometry): about even in time, and each part
# cached by the time the other child types its caller. The geometry child's
# level-1 parts come first, the core child's own parts of velocity before it.
GEOMETRY_PARTS = (
    "_eigh",
    "_cholesky",
    "_dot_t",
    "_spd_inverse",
    "_block_inverses",
    "frames_of",
    "shapes_near",
    "task_rows",
    "_levels",
)
CORE_PARTS = (
    "_woodbury",
    "_project",
    "priority_scale",
    "_columns",
    "_free",
    "_column_groups",
    "_add_wdw",
    "_dense_solve",
    "_level_two_damping",
    "velocity",
    "diagonal_rows",
)
_STEP_PARTS = "the step's parts"  # announced by the geometry child once they are cached


def fill_cache() -> str | None:
    """Compile ik.kernel into numba's cache in two child processes
    (ik.compiler_process), side by side:

    - the core: CORE_PARTS (velocity among them), then, once the other has
      announced its parts, the step;
    - the geometry: GEOMETRY_PARTS and the self-collision rows and broad phase
      (announced), then ik.gjk.

    Returns None, or what went wrong."""
    parts = ("ik.kernel_cache:compile_core_and_step", "ik.kernel_cache:compile_geometry")
    with _FILLING:  # a second caller waits, then finds the cache full
        return child.compile_in_children(parts)


def part_signatures() -> dict[str, tuple]:
    """The argument types with which each of CORE_PARTS and GEOMETRY_PARTS is
    called, by function name (_check_parts holds them to the calls)."""
    return {name: types for name, (_, types) in _calls().items()}


def _calls() -> dict[str, tuple[tuple[str, ...], tuple]]:
    """{part: (the functions that call it, its argument types)}."""
    import numba

    i1, i2 = np.zeros(1, np.int64), np.zeros((1, 1), np.int64)
    f1, f2, f3 = np.zeros(1), np.zeros((1, 1)), np.zeros((1, 1, 1))
    levels, flags = (f2, f1, f2, f1), np.zeros(1, bool)
    step, solve = ("step",), ("two_level",)
    calls = {
        "velocity": (step, (f1, 0.0, levels, f1, f1, (f1, f1, 0.0), f1, flags, f1, 0, f1)),
        "frames_of": (step, (f1, i2, f2, f3, f3, False)),
        "shapes_near": (step, (f3, i1, f2, i2, f3, i1, 0.0, 0.0)),
        "task_rows": (
            step,
            (f3, (i2, f2, i1, f3, 0, False), (i2, f2, f3), (0, f2, f2, False), 0.0, f2),
        ),
        "diagonal_rows": (step, (f1, 0.0, np.zeros(1, np.int8), f2, f1, False)),
        "_levels": (step, (f1, 0.0, (f2, f1), i2, f2, 0, False, L.Rows(f2, f1, i1))),
        "_eigh": (("_block_inverses", "_smallest_eigenvalue"), (f2,)),
        "_cholesky": (("_block_inverses", "_dense_solve", "_level_two_damping"), (f2, 0.0)),
        "_dot_t": (
            ("_abt", "_block_inverses", "_dense_solve", "_level_one", "two_level"),
            (f2, f2),
        ),
        "_spd_inverse": (("_block_inverses",), (f2,)),
        "_block_inverses": (("_level_one",), (f2, f1)),
        "_woodbury": (solve, (f2, f2, f2, f1, 0.0, f1)),
        "_project": (solve, (f2, f2, f1)),
        "priority_scale": (("velocity",), (f1, f1, f1)),
        "_columns": (("velocity",), (f2, f1, f1, flags)),
        "_free": (("velocity",), (f1, flags)),
        "_dense_solve": (solve, (f2, f2, f2, f1, 0.0, f1)),
        "_column_groups": (("_add_wdw",), (f2,)),
        "_add_wdw": (("_dense_solve",), (f2, f2, f2, f1, False)),
        "_level_two_damping": (solve, (f2, 0.0, 0.0, 0.0)),
    }
    typeof = numba.typeof
    return {name: (by, tuple(typeof(a) for a in args)) for name, (by, args) in calls.items()}


def _check_parts(strict: bool) -> None:
    """Each part whose caller was compiled in this process (not loaded: a compile
    cache_only stopped counts no hit either) must have been called with
    part_signatures()'s types, and with no others, or what fill_cache compiled
    for it was for nothing; raise (strict: fill_cache's child then fails, and
    names it) or warn."""
    from . import kernel

    for name, (callers, signature) in _calls().items():
        compiled_here = [
            f for f in (getattr(kernel, c) for c in callers)
            if f.overloads and not sum(f.stats.cache_hits.values())
        ]  # fmt: skip
        if compiled_here and set(getattr(kernel, name).overloads) != {signature}:
            stale = f"{callers[0]} calls {name} with other types than {signature}"
            if strict:
                raise RuntimeError(stale)
            warnings.warn(f"ik: {stale}: fill_cache compiles it for nothing", stacklevel=2)


def _compile_parts(names: tuple[str, ...]) -> None:
    from . import kernel

    signatures = part_signatures()
    for name in names:
        getattr(kernel, name).compile(signatures[name])


def compile_core_and_step() -> None:
    """fill_cache's core child: CORE_PARTS, then kernel.step once the geometry
    child has announced GEOMETRY_PARTS and the collision rows."""
    with child.optimizing_only(ENTRY_POINTS):
        _compile_parts(CORE_PARTS)
        child.wait_for(_STEP_PARTS)
        _exercise_step(_warm_step()[1], strict=True)


def compile_geometry() -> None:
    """fill_cache's geometry child: GEOMETRY_PARTS and ik.collision's rows and broad
    phase (then announced), then ik.gjk."""
    from . import gjk

    with child.optimizing_only(ENTRY_POINTS):
        _compile_parts(GEOMETRY_PARTS)
        _exercise_collision(_warm_step()[1], with_gjk=False)
        _check_parts(strict=True)
        child.announce(_STEP_PARTS)
        gjk.warm_up()
        exercise_style()


def _exercise_collision(step, with_gjk: bool = True) -> None:
    from . import gjk, kernel

    pairs, points, normal = np.array([2]), np.zeros((1, 2, 3)), np.zeros((1, 3))
    tree = (step.frames, step.tree.node_i, step.tree.node_f, step.model.nv, step.floating)
    kernel.distance_rows(*tree, pairs, pairs - 1, points, normal)
    kernel.maybe_near(step.frames, np.zeros((3, 21)), np.zeros((1, 2), np.int64), 0.01)
    if with_gjk:
        gjk.warm_up()


def exercise_kernel(strict: bool = True) -> None:
    """Call every ik.kernel and ik.gjk function a solver uses, with each argument
    type it uses: each is loaded from numba's cache, or compiled into it (and
    its parts then checked: _check_parts)."""
    step = _warm_step()[1]
    _exercise_step(step, strict)
    _exercise_collision(step)  # (not compile_geometry: a warm start loads only what it uses)
    exercise_style()


def exercise_style() -> None:
    """Call ik.style_kernel's functions once, with the types StyleTerm uses."""
    from . import style_kernel
    from .style import StyleModel

    latent, poses = np.array([[0.0, 0.0], [1.0, 1.0]]), np.array([[0.0], [1.0]])
    kernel = np.array([1.0, 1.0, 0.1, 0.01])
    tiny = StyleModel(("a",), latent, poses, np.zeros(1), np.ones(1), kernel, latent)
    model, train = tiny.packed()
    out = np.empty(5)
    style_kernel.track(np.zeros(2), np.zeros(1), model, train, np.array([4.0, 0.3, 8.0]), out)
    index, one = np.zeros(1, dtype=np.int64), np.ones(1)
    style_kernel.fill_posture(out, 2, index, -one, one, one, one, one, np.empty(1), np.empty(1))


def _exercise_step(step, strict: bool) -> None:
    from . import kernel

    if not kernel_state.KERNEL:
        kernel_state.KERNEL.append(kernel)
    step.step(step.model.neutral() + 0.1, 0.01)  # every signature PinDragSolver uses
    _check_parts(strict)


def _warm_step():
    """(model, CompiledStep) of a two-joint arm with a pin, a drag and a joint target:
    every kind of task (building it compiles nothing)."""
    m = _warm_model()
    s = PinDragSolver(m)
    s.pin("b")
    s.drag("c", [0.05, 0.0, 0.1])
    s.move_joint("j1", 0.5)
    return m, s.compiled_step


kernel_state.set_loader(load)
