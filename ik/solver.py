"""PinDragSolver: Yamane & Nakamura's pin-and-drag IK, one control step at a time.

Each step (K. Yamane and Y. Nakamura, "Natural Motion Animation through
Constraining and Deconstraining at Will", IEEE TVCG 2003, with damping at
both levels):

    level 1   the dragged link and the joint targets (drag_first), or the pins
              (pins_first)
    level 2   the other of the two, the reference posture (only while something
              is dragged) and the joint-limit rows
    qdot      = J1* v1 + W S* (v2 - J2 J1* v1)           (ik.linalg)
    scale     qdot = x1 + s W y, the largest s <= 1 with |qdot_i dt| <= min(max_step,
              v_max_i dt): level 2 saturates before level 1 is touched
    clamp     joints that would leave [lower, upper] are locked at the bound,
              their columns removed, and the step re-solved, so the error goes
              to the other joints instead of being lost
    integrate q += qdot dt; a floating base integrates its twist on SE(3)

The solver integrates the *commanded* configuration it is given; feeding it
measured servo angles makes a chain sag and drift.

What each mode promises (tests/ik/test_pins_first.py measures it):
- pins_first: pins hold to well under 1 mm and 0.1 degree whatever the drag asks,
  as long as the pins agree with each other (0.00 mm on the marionette's feet
  with a hand dragged into its own pelvis or thigh, and on a 90-DOF tree with
  six pose pins); the dragged link stops where the pins allow.
- drag_first: the dragged link follows wherever it can reach; pins give way by
  weight when the drag needs them to (2 mm at the marionette's feet in the
  same drags), and pull back once the drag is released.

State kept between steps (so step(q, dt) is a function of q, dt and this):
- the drag's previous target, for its feed-forward (reset by a new drag);
- the drag's trust, the share of its request it asks: a drag held past reach, or
  held back by pins or a contact, settles and stays instead of swinging between
  two poses every tick (ik.trust.next_trust; reset by a new drag);
- which joint-limit rows are on (the hysteresis);
- pin targets captured at the first step after pin(link) without a target.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from . import kernel_layout as L
from . import so3
from .balance import Balance
from .collision import ContactGuard, SelfCollision
from .compiled import CompiledStep
from .constants import CLAMP_SLACK
from .constraints import (
    DiagonalRows,
    Drag,
    JointLimits,
    JointTargets,
    LinkTask,
    Posture,
    Rows,
    axis_mask,
)
from .errors import SolverError
from .linalg import Damping, prioritized_solve, priority_scale
from .model import Kinematics, Model
from .shapes import Obstacle
from .style import StyleModel, StyleTerm
from .task_state import TaskState
from .tasks import DRIVEN, HELD, TOP, CoMPin, Coupling, RowTask, stack
from .trust import next_trust, returned_trust

PRIORITIES = ("drag_first", "pins_first")
COM = "com"  # pin("com", ...) pins the centre of mass (unless a link has that name)
ROTATION_TOLERANCE = 1e-6  # max |R R^T - I| of an accepted rotation matrix
POSITION_BOUND = 1e4  # targets beyond this many model lengths from the origin are refused
_FLOAT64 = np.dtype(np.float64)  # native-order float64 (_three_floats)
POSITIVE_OPTIONS = ("max_step", "drag_speed", "drag_rate")  # 0 would freeze the solver


@dataclass(frozen=True)
class SolverOptions:
    """Tuning of PinDragSolver. Gains in 1/s; weights are relative, per row.

    gain_drag, gain_pin, gain_posture, gain_limit: K_P, K_F, K_D, K_L.
    drag_speed (m/s), drag_rate (rad/s): caps on the drag's desired velocity,
        so a target far out of reach pulls steadily instead of violently.
    weight_drag: the drag's weight when it sits at level 2 (pins_first).
    weight_pin: default weight of a pin; weight_posture, weight_limit likewise.
    damping_k0, damping_w0, damping_floor: level-1 SR-inverse schedule
        (dimensionless: position rows are divided by the model's length).
    damping2_k0, damping2_w0, damping2_floor: the same for level 2.
    limit_margin (rad or m): joint-limit rows switch on this far inside the range;
    limit_hysteresis (rad or m): and off this much further in.
    max_step (rad or m per step): cap on any coordinate's change in one step.
    velocity_limit: per-coordinate speed cap (rad/s or m/s), default the model's.
    idle_posture: relax toward the reference even when nothing is dragged.
    resolve_iterations: how many times the clamp may lock joints and re-solve.
    compiled: run the step in ik.kernel (numba; the same commands within 1e-9
        rad, several times faster) once it is compiled, which happens in the
        background (ik.warm_up, ik.kernel_ready); until then, and with False,
        this module's numpy code runs, the readable reference.
    self_collision: keep the model's links apart (ik.collision.ContactGuard, with
        the pairs of Model.self_collision(); PinDragSolver.collision replaces them).
    collision_margin (m): pairs closer than this are watched; collision_stop (m):
        the distance a watched pair is held at; gain_collision (1/s) and
        weight_collision: its row's gain and weight (level 1, above the drag).
    style_weight: a style's weight (PinDragSolver.style): its joints are held toward
        the style's pose with about this weight where the examples are, less away
        from them (ik.style.StyleTerm), in place of weight_posture.
    weight_balance: the balance rows' weight (level 1, above the drag; their gain is
        gain_collision's): the drag that presses the CoM against an edge is weighed
        against it in drag_first, so it is heavier than a contact's.
    """

    gain_drag: float = 20.0
    gain_pin: float = 100.0  # dead-beat at 100 Hz: second-order drift is undone each step
    gain_posture: float = 2.0
    gain_limit: float = 20.0
    drag_speed: float = 0.5
    drag_rate: float = 4.0
    weight_drag: float = 1.0
    weight_pin: float = 1.0
    weight_posture: float = 1e-4
    weight_limit: float = 10.0
    damping_k0: float = 0.1
    damping_w0: float = 0.1
    damping_floor: float = 1e-6
    damping2_k0: float = 0.1
    damping2_w0: float = 0.1
    damping2_floor: float = 1e-6
    limit_margin: float = 0.05
    limit_hysteresis: float = 0.02
    max_step: float = 0.2
    velocity_limit: np.ndarray | None = None
    idle_posture: bool = False
    resolve_iterations: int = 3
    compiled: bool = True
    self_collision: bool = False
    collision_margin: float = 0.01
    collision_stop: float = 0.002
    gain_collision: float = 20.0
    weight_collision: float = 100.0
    weight_balance: float = 1e4
    style_weight: float = 1e-2

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name == "velocity_limit":
                continue
            if f.type in ("bool", bool):
                if not isinstance(value, bool):
                    raise SolverError(f"option {f.name} must be True or False, not {value!r}")
                continue
            if f.name == "resolve_iterations":
                if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                    raise SolverError(f"option {f.name} must be a whole number >= 0, not {value!r}")
                continue
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise SolverError(f"option {f.name} must be a number, not {value!r}")
            if not np.isfinite(value) or value < 0:
                raise SolverError(f"option {f.name} must be a finite number >= 0, not {value!r}")
            if f.name in POSITIVE_OPTIONS and value == 0:
                raise SolverError(f"option {f.name} must be > 0 (0 would never move), not 0")


@dataclass(frozen=True)
class PinView:
    """A pin as the solver holds it: world-frame target (None until captured)."""

    link: str
    target: np.ndarray | None
    axes: str
    weight: float


@dataclass(frozen=True)
class StepReport:
    """What the last step did. Errors are measured at the step's input q.

    drag_error (m) and drag_orientation_error (rad): NaN when nothing is dragged.
    pin_errors: link -> (position m, orientation rad) on the pin's held axes.
    joint_errors: joint -> |target - q| (rad or m) of each joint target.
    active_limits: joints whose limit rows were on; clamped: joints locked at a
    bound. damping: (k1, k2) used; sigma: smallest singular value per level where it
    is below the level's damping threshold w0, else w0 (a lower bound: the
    damping is then the floor, and the eigendecomposition was skipped).
    scale: how much of level 2 the speed limits let through (1 = not limited;
    negative: level 1 itself was scaled by -scale).
    contacts: the link pairs whose self-collision rows held the step, with their
    distances (m) at its input q.
    trust: the share of the drag's desired velocity that the next step asks (1: all
    of it; less after steps whose linear model overshot, as past reach; see
    ik.trust.next_trust).
    """

    drag_error: float = float("nan")
    drag_orientation_error: float = float("nan")
    pin_errors: dict = field(default_factory=dict)
    joint_errors: dict = field(default_factory=dict)
    active_limits: tuple[str, ...] = ()
    clamped: tuple[str, ...] = ()
    damping: tuple[float, float] = (0.0, 0.0)
    sigma: tuple[float, float] = (float("inf"), float("inf"))
    scale: float = 1.0
    moved: bool = False
    contacts: tuple[tuple[str, str, float], ...] = ()  # (link, link, distance m) held
    trust: float = 1.0


class PinDragSolver:
    """Drag one link, pin any others, keep joints in range and near a reference.

    model: an ik.Model. priority: "drag_first" (the paper: the drag wins and
    pins give way when they conflict) or "pins_first" (pins never slip; the
    dragged link stops at the edge of what they allow). obstacles: ik.Obstacle
    shapes (world frame) every link is kept off, with self-collision's rows and
    margins (on even when self_collision is off). options: SolverOptions.
    """

    def __init__(
        self, model: Model, *, priority: str = "drag_first", obstacles=(), style=None,
        **options,
    ) -> None:  # fmt: skip
        unknown = set(options) - {f.name for f in dataclasses.fields(SolverOptions)}
        if unknown:
            raise SolverError(f"unknown solver option(s): {', '.join(sorted(unknown))}")
        self.model = model
        self.options = SolverOptions(**options)
        self._state = TaskState(np.zeros(model.nv, dtype=bool))  # drag, pins, targets, locks
        self.priority = priority
        self._reference = model.neutral()
        o = self.options
        self._limits = JointLimits(
            model.lower, model.upper, o.limit_margin, o.limit_hysteresis, o.weight_limit
        )
        vmax = model.velocity_limit if o.velocity_limit is None else o.velocity_limit
        vmax = np.broadcast_to(np.asarray(vmax, float), (model.nv,)).copy()
        if np.any(np.isnan(vmax)) or np.any(vmax <= 0):
            raise SolverError("velocity_limit must be > 0 for every coordinate")
        self._vmax = vmax
        joints = np.arange(6 if model.floating_base else 0, model.nq)
        self._posture = Posture(self._reference, model.continuous, joints, o.weight_posture)
        self._weights = self._posture.weights  # the reference posture's (a style replaces them)
        self._damping = (
            Damping(o.damping_k0, o.damping_w0, o.damping_floor),
            Damping(o.damping2_k0, o.damping2_w0, o.damping2_floor),
        )
        self._report: StepReport | None = StepReport()
        self._raw = None  # a compiled step's RawReport, made a StepReport when read
        self._held: tuple = ()  # the last step's held pairs, for its report
        self._drag_rows: tuple = ()  # the drag's (J, residual, held) at the last solve's q
        self._trust = 1.0  # the last solve's drag trust (_starting_trust)
        self._compiled = (
            CompiledStep(model, self._state, self._limits, self._posture, self._vmax,
                         self._damping, o)
            if o.compiled else None
        )  # fmt: skip
        self._guard: ContactGuard | None = None
        self._outside: L.Rows | None = None  # this step's rows from outside (_levels)
        self._row_tasks: dict[str, RowTask] = {}  # see add_task
        self._row_errors: dict[str, float] = {}  # their errors at the last step's q (m, rad)
        self._balance: Balance | None = None  # see balance()
        self._held_rows: tuple[np.ndarray, np.ndarray] | None = None  # the contacts' rows
        self._style: StyleTerm | None = None
        self._style_weight = self.options.style_weight
        self.style = style
        if o.self_collision or len(obstacles):
            self.collision = model.self_collision(obstacles=obstacles, self_pairs=o.self_collision)

    @property
    def collision(self) -> SelfCollision | None:
        """The pairs kept apart (None: self_collision is off and no obstacle given)."""
        return None if self._guard is None else self._guard.collision

    @property
    def style(self) -> StyleModel | None:
        """The style (ik.StyleModel) whose likely poses replace the reference posture at
        level 2, or None; set it, or None to go back to the reference."""
        return None if self._style is None else self._style.style

    @style.setter
    def style(self, style: StyleModel | None) -> None:
        if style is None:
            self._style = None
            self._posture.reference, self._posture.weights = self._reference, self._weights
            return
        if not isinstance(style, StyleModel):
            raise SolverError(f"style must be an ik.StyleModel or None, not {type(style).__name__}")
        self._style = StyleTerm(style, self.model, self._style_weight)

    @property
    def style_weight(self) -> float:
        """The style's weight (SolverOptions.style_weight to start with)."""
        return self._style_weight

    @style_weight.setter
    def style_weight(self, weight: float) -> None:
        if isinstance(weight, bool) or not (np.isfinite(weight) and weight > 0):
            raise SolverError(f"style weight must be a number > 0, not {weight!r}")
        self._style_weight = float(weight)
        if self._style is not None:
            self._style.weight = self._style_weight

    @property
    def style_point(self) -> tuple[np.ndarray, float] | None:
        """(the style's latent point (d,), its log likelihood -L) at the last step, or None."""
        term = self._style
        return None if term is None or term.x is None else (term.x.copy(), term.likelihood)

    @property
    def compiled_step(self) -> CompiledStep | None:
        """The compiled step this solver runs once the kernel is ready (None when
        the option `compiled` is off)."""
        return self._compiled

    @property
    def velocity_limit(self) -> np.ndarray:
        """(nv,) each coordinate's speed limit (rad/s or m/s) the steps keep to."""
        return self._vmax.copy()

    @property
    def obstacles(self) -> tuple[Obstacle, ...]:
        """The fixed shapes (world frame) every link is kept off."""
        return () if self._guard is None else self._guard.collision.obstacles

    @collision.setter
    def collision(self, pairs: SelfCollision | None) -> None:
        """Keep these pairs apart from the next step on; None: none (links may then
        pass through each other and the obstacles)."""
        o = self.options
        if pairs is None:
            self._guard = None
            if self._compiled is not None:
                self._compiled.watch(None, o.collision_margin)
            return
        self._guard = ContactGuard(
            pairs, o.collision_margin, o.collision_stop, o.gain_collision,
            o.weight_collision, self.model.characteristic_length,
        )  # fmt: skip
        if self._compiled is not None:
            self._compiled.watch(pairs, o.collision_margin)

    # -- commands -------------------------------------------------------------
    @property
    def priority(self) -> str:
        return self._state.priority

    @priority.setter
    def priority(self, mode: str) -> None:
        if mode not in PRIORITIES:
            raise SolverError(f"priority must be one of {', '.join(PRIORITIES)}, not {mode!r}")
        self._state.priority = mode

    @property
    def reference(self) -> np.ndarray:
        """Reference posture q_ref (rad or m); a copy."""
        return self._reference.copy()

    @reference.setter
    def reference(self, q) -> None:
        self._reference = np.clip(self.model.check_q(q), self.model.lower, self.model.upper)
        if self._style is None:
            self._posture.reference = self._reference

    @property
    def dragging(self) -> str | None:
        """Name of the dragged link, or None."""
        return None if self._state.drag is None else self._state.drag.name

    @property
    def drag_target(self) -> np.ndarray | None:
        """The dragged link's target pose (4x4, world frame), or None; a copy."""
        return None if self._state.drag is None else self._state.drag.target.copy()

    def drag(self, link: str, position, orientation=None, point=None) -> None:
        """Drag `point` (link frame, m; default the origin) of `link` to a world target.

        position: (3,) m. orientation: (3, 3) rotation, or None to leave the
        orientation free. Call again as the target moves.
        """
        drag = self._state.drag
        if (  # every tick's call: the same position drag to a new float (3,) array
            drag is not None
            and orientation is None
            and point is None
            and drag.point is None
            and drag.axes == "position"
            and drag.name == link
            and type(position) is np.ndarray
            and position.dtype is _FLOAT64
            and position.shape == (3,)
        ):
            x, y, z = position.tolist()
            bound = POSITION_BOUND * self.model.characteristic_length
            if -bound <= x <= bound and -bound <= y <= bound and -bound <= z <= bound:  # not NaN
                target = drag.target.copy()  # a new array: drag.previous is the old one
                target[0, 3], target[1, 3], target[2, 3] = x, y, z
                drag.target = target
                return
        index = self.model.link_index(link)
        position = _checked_xyz(self.model, position, "drag position")
        rotation = None if orientation is None else check_rotation(orientation, "drag orientation")
        pt = None if point is None else _finite(point, (3,), "drag point")
        axes = "position" if orientation is None else "pose"
        same = drag is not None and drag.link == index and drag.axes == axes
        if same and pt is None and drag.point is None:
            # The same drag moves on: keep its task set and its feed-forward memory.
            # (Item by item: a slice assignment costs more than the copy.)
            target = drag.target.copy()
            target[0, 3], target[1, 3], target[2, 3] = position
            if rotation is not None:
                target[:3, :3] = rotation
            drag.target = target
            return
        target = np.eye(4)
        target[:3, 3] = position
        if rotation is not None:
            target[:3, :3] = rotation
        if same:
            # A new point on the same drag: new rows, the same feed-forward memory.
            drag.target, drag.point = target, pt
            self._state.task_set = None
            return
        o = self.options
        self._state.drag = Drag(
            index, link, target, axes, pt, o.weight_drag, o.gain_drag, o.drag_speed, o.drag_rate
        )
        self._state.task_set = None

    def release(self) -> None:
        """Stop dragging. The pose then holds where it is."""
        self._state.drag = None
        self._state.task_set = None

    def pin(
        self, link: str, target=None, axes: str = "pose", weight: float | None = None, point=None
    ) -> None:
        """Pin `link` at `target` (world frame), holding the chosen `axes`.

        target: None to hold the pose the link has at the next step; a (4, 4)
        pose; a (3,) position (axes of translation only); or a (3, 3) rotation
        (axes of rotation only). axes: "pose", "position", "orientation", or any of
        x y z rx ry rz in the world frame ("z" holds a height and lets the link
        slide; "xy rz" holds it in the plane and its heading).

        link "com" (when no link has that name): the centre of mass itself, on any
        of x y z ("pose" and "position": all three), target a (3,) position or None
        (ik.tasks.CoMPin).
        """
        if link == COM and COM not in self.model.link_names:
            self._pin_com(target, axes, weight)
            return
        index = self.model.link_index(link)
        axis_mask(axes)
        w = self.options.weight_pin if weight is None else float(weight)
        if not np.isfinite(w) or w <= 0:
            raise SolverError(f"pin weight for '{link}' must be > 0, not {weight!r}")
        pt = None if point is None else _finite(point, (3,), "pin point")
        target = _pin_target(target, axes)
        self._state.pins[link] = LinkTask(index, link, target, axes, pt, w, self.options.gain_pin)
        self._state.task_set = None
        self._state.uncaptured |= target is None

    def _pin_com(self, target, axes: str, weight: float | None) -> None:
        w = self.options.weight_pin if weight is None else float(weight)
        if not np.isfinite(w) or w <= 0:
            raise SolverError(f"pin weight for 'com' must be > 0, not {weight!r}")
        if target is not None:
            target = _finite(target, (3,), "com pin target")
        o, length = self.options, self.model.characteristic_length
        self.add_task(COM, CoMPin(target, axes, w, o.gain_pin, length))
        self._state.uncaptured |= target is None

    def unpin(self, link: str) -> None:
        """Remove the pin on `link`; ModelError if the link is unknown, no-op if unpinned."""
        if link == COM and COM not in self.model.link_names:
            self.remove_task(COM)
            return
        self.model.link_index(link)
        if self._state.pins.pop(link, None) is not None:
            self._state.task_set = None

    def move_joint(self, joint: str, angle: float, speed: float | None = None) -> float:
        """Drive `joint` to `angle` (rad or m; clipped into its range) at up to `speed`
        (rad/s; default and cap: its velocity limit), as a task beside the drag.
        Returns the clipped target. The target stays until stop_joint(joint)."""
        i = self.model.joint_index(joint)
        if isinstance(angle, bool) or not np.isfinite(angle):
            raise SolverError(f"joint target for '{joint}' must be a finite number, not {angle!r}")
        rate = self._vmax[i] if speed is None else float(speed)
        if not (np.isfinite(rate) and rate > 0):
            raise SolverError(f"joint speed for '{joint}' must be > 0 rad/s, not {speed!r}")
        target = float(np.clip(angle, self.model.lower[i], self.model.upper[i]))
        self._state.joint_targets[joint] = (i, target, min(rate, self._vmax[i]))
        return target

    def stop_joint(self, joint: str | None = None) -> None:
        """Drop the target of `joint` (or of every joint); the joint then holds."""
        if joint is None:
            self._state.joint_targets.clear()
        else:
            self._state.joint_targets.pop(joint, None)

    def couple(self, joint: str, master: str, ratio: float, offset: float = 0.0) -> None:
        """Hold q[joint] = ratio * q[master] + offset (rad or m): a gear, a linkage, two
        servos on one joint, a head that counter-turns the torso. One equality row

            qdot_joint - ratio qdot_master = g (ratio q_master + offset - q_joint) / dt,

        g = min(gain_pin dt, 1), put above every task at level 1 (as the contact rows
        are), so that neither the drag nor a pin bends it. Coupling `joint` again
        replaces its coupling."""
        i, m = self.model.joint_index(joint), self.model.joint_index(master)
        if i == m:
            raise SolverError(f"joint {joint!r} cannot be coupled to itself")
        for name, value in (("ratio", ratio), ("offset", offset)):
            if isinstance(value, bool) or not np.isfinite(value):
                raise SolverError(f"coupling {name} for {joint!r} must be finite, not {value!r}")
        other = self._row_tasks.get(f"coupling {master}")
        if isinstance(other, Coupling) and other.master == i:
            raise SolverError(f"{joint!r} and {master!r} would each be coupled to the other")
        gain = self.options.gain_pin
        self.add_task(f"coupling {joint}", Coupling(i, m, float(ratio), float(offset), gain))

    def uncouple(self, joint: str | None = None) -> None:
        """Drop the coupling of `joint` (or every coupling)."""
        if joint is None:
            for key in [k for k, t in self._row_tasks.items() if isinstance(t, Coupling)]:
                self.remove_task(key)
        else:
            self.model.joint_index(joint)
            self.remove_task(f"coupling {joint}")

    @property
    def couplings(self) -> MappingProxyType:
        """Read-only view: joint -> (master, ratio, offset)."""
        names = self.model.joint_names
        return MappingProxyType(
            {
                names[t.joint]: (names[t.master], t.ratio, t.offset)
                for t in self._row_tasks.values()
                if isinstance(t, Coupling)
            }
        )

    def add_task(self, key: str, task: RowTask) -> None:
        """Add (or replace) the row task `key` (ik.tasks): its rows go with its group at
        every step, in both the numpy and the compiled step."""
        self._row_tasks[key] = task

    @property
    def tasks(self) -> MappingProxyType:
        """Read-only view: key -> the row tasks added (add_task; a CoM pin's is "com")."""
        return MappingProxyType(self._row_tasks)

    def remove_task(self, key: str) -> None:
        """Drop the row task `key`; no-op if there is none."""
        self._row_tasks.pop(key, None)
        self._row_errors.pop(key, None)

    def _outside_rows(self, q, dt: float, contact=None) -> L.Rows | None:
        """The rows made outside the kernel at q (clipped into range): the row tasks',
        then `contact`'s (J, v) (the contacts and balance rows, above every task)."""
        if not self._row_tasks and contact is None:
            return None
        model = self.model
        parts = []
        if self._row_tasks:
            x = np.minimum(np.maximum(np.asarray(q, dtype=float), model.lower), model.upper)
            needed = any(t.kinematic for t in self._row_tasks.values())
            kin = model.kinematics(x) if needed else None
            for key, task in self._row_tasks.items():
                rows, self._row_errors[key] = task.rows(model, x, dt, kin)
                parts.append((task.group, rows))
        if contact is not None:
            parts.append((TOP, Rows(*contact)))
        return L.Rows(*stack(parts, model.nv))

    def balance(self, support=("l_foot", "r_foot"), margin: float = 0.01) -> None:
        """Keep the centre of mass's ground projection inside the convex hull of the
        `support` links' footprints (their shapes), shrunk by `margin` (m), as rows
        above every task where a step would cross it (ik.balance); None: off."""
        if support is None:
            self._balance = None
            return
        if isinstance(support, str):
            support = (support,)
        o = self.options
        self._balance = Balance(
            self.model, tuple(support), margin, o.gain_collision, o.weight_balance
        )

    @property
    def support(self) -> tuple[tuple[str, ...], float] | None:
        """(support links, margin m) while balance is on, else None."""
        b = self._balance
        return None if b is None else (b.support, b.margin)

    def balance_view(self, q) -> tuple[np.ndarray, np.ndarray, float] | None:
        """At q, while balance is on: (the support polygon's corners (k, 2), the CoM
        (3,), the slack (m)), all world frame; None while it is off."""
        b = self._balance
        if b is None:
            return None
        kin = self.model.kinematics(q)  # one forward kinematics for all three
        return b.polygon(kin), kin.com_point(), b.slack(kin)

    def balance_slack(self, q) -> float:
        """How far inside its shrunk support polygon the CoM's ground projection is at q
        (m; negative outside); NaN while balance is off."""
        if self._balance is None:
            return math.nan
        return self._balance.slack(self.model.kinematics(q))

    def lock_joint(self, joint: str) -> None:
        """Keep `joint` where step()'s q has it: it does not move, and every task is
        solved with the other coordinates (a joint set from outside, by hand)."""
        self._state.locked[self.model.joint_index(joint)] = True

    def unlock_joint(self, joint: str | None = None) -> None:
        """Let `joint` (or every locked joint) move again."""
        if joint is None:
            self._state.locked[:] = False
        else:
            self._state.locked[self.model.joint_index(joint)] = False

    @property
    def locked_joints(self) -> tuple[str, ...]:
        return tuple(self.model.joint_names[i] for i in np.flatnonzero(self._state.locked))

    @property
    def joint_targets(self) -> MappingProxyType:
        """Read-only view: joint -> target (rad or m)."""
        return MappingProxyType({j: t for j, (_, t, _) in self._state.joint_targets.items()})

    @property
    def pins(self) -> MappingProxyType:
        """Read-only view: link -> PinView (a CoM pin as "com", its target (3,) m)."""
        pins = {
            name: PinView(name, None if p.target is None else p.target.copy(), p.axes, p.weight)
            for name, p in self._state.pins.items()
        }
        com = self._row_tasks.get(COM)
        if com is not None:
            target = None if com.target is None else com.target.copy()
            pins[COM] = PinView(COM, target, com.axes, com.weight)
        return MappingProxyType(pins)

    @property
    def report(self) -> StepReport:
        """What the last step did (see StepReport)."""
        if self._report is None:
            self._report = _report_of(self._raw, self.model, self._held)
        com = self._row_errors.get(COM)
        if com is not None and COM not in self._report.pin_errors:  # a CoM pin's, as a pin's
            errors = {**self._report.pin_errors, COM: (com, 0.0)}
            self._report = dataclasses.replace(self._report, pin_errors=errors)
        return self._report

    # -- stepping -------------------------------------------------------------
    def step(self, q, dt: float) -> np.ndarray:
        """One control step of length dt (s) from the commanded q; returns a new q.

        Pure in q (q is not modified). The result is within [lower, upper] and,
        for an in-range q, no coordinate moves more than min(max_step, v_max dt).
        An out-of-range q is first clipped into range.
        """
        if type(dt) is not float or not 0.0 < dt < math.inf:  # the tick's: no call
            dt = _check_dt(dt)
        previous = None if self._state.drag is None else self._state.drag.previous
        self._held = ()
        if self._style is not None:  # the latent point follows the pose; its posture is used
            x = np.minimum(np.maximum(self.model.check_q(q), self.model.lower), self.model.upper)
            fast = self._compiled is not None and self._compiled.warm
            posture = self._style.posture(x, self._reference, self._weights, compiled=fast)
            self._posture.reference, self._posture.weights = posture
        compiled = self._compiled  # _free_step's fast path, without the call
        if compiled is not None and compiled.warm and not self._state.uncaptured:
            top = self._outside_rows(q, dt) if self._row_tasks else None
            q_new, self._raw = compiled.step(q, dt, top)
            self._report = None
        else:
            q_new = self._free_step(q, dt)
        self._held_rows = None
        if self._guard is not None and (self._report is not None or compiled.found[0]):
            # (a compiled step's broad phase found no pair near: no contact can hold it)
            q_new = self._guarded_step(q, q_new, dt, previous)
        if self._balance is not None:
            q_new = self._balanced_step(q, q_new, dt, previous)
        if self._state.drag is not None:  # the last solve's, once a step: re-solves start alike
            report = self._report
            self._state.drag.trust = self._raw.out.item(-2) if report is None else report.trust
        return q_new

    def _guarded_step(self, q, q_new: np.ndarray, dt: float, previous) -> np.ndarray:
        """The step again, with level-1 rows for the pairs it would bring together too
        fast (ContactGuard), until none is left or resolve_iterations runs out.
        previous: the drag's previous target before the step (each solve of this
        step feeds the same target motion forward)."""
        model, guard = self.model, self._guard
        compiled = self._report is None  # the free step ran compiled: its frames are at q
        q = model.check_q(q)
        contacts = guard.near(q, self._compiled if compiled else None)
        if not contacts:
            return q_new
        q = np.minimum(np.maximum(q, model.lower), model.upper)
        held: list = []
        for _ in range(self.options.resolve_iterations + 1):
            taken = {c.shapes for c in held}
            fresh = [c for c in guard.violated(contacts, q_new - q, dt) if c.shapes not in taken]
            if not fresh:
                break
            held += fresh
            if self._state.drag is not None:
                self._state.drag.previous = previous
            self._held_rows = guard.rows(held, dt)
            q_new = self._held_step(q, dt, self._outside_rows(q, dt, self._held_rows), compiled)
        if held:  # into the report when it is read: a compiled step's is made only then
            self._held = tuple((c.link_a, c.link_b, c.distance) for c in held)
            if self._report is not None:
                self._report = dataclasses.replace(self._report, contacts=self._held)
        return q_new

    def _balanced_step(self, q, q_new: np.ndarray, dt: float, previous) -> np.ndarray:
        """The step again, with rows for the support polygon's edges that it would bring
        the CoM across (ik.balance), and the contacts' rows it held, until none is
        left or resolve_iterations runs out."""
        model, balance = self.model, self._balance
        compiled = self._report is None
        q = np.minimum(np.maximum(model.check_q(q), model.lower), model.upper)
        if compiled:  # it left the frames at the clipped q: no forward kinematics again
            kin = Kinematics(model, q, self._compiled.frames.copy())
        else:
            kin = model.kinematics(q)
        held: tuple[np.ndarray, np.ndarray] | None = None
        edges: frozenset = frozenset()
        last = self.options.resolve_iterations
        for attempt in range(last + 1):
            J, v, more = balance.rows(kin, q_new - q, dt, edges, every=attempt == last)
            if not len(v):
                break
            edges |= set(more)
            held = (J, v) if held is None else (np.vstack((held[0], J)), np.append(held[1], v))
            rows = held if self._held_rows is None else _stacked(self._held_rows, held)
            if self._state.drag is not None:
                self._state.drag.previous = previous
            q_new = self._held_step(q, dt, self._outside_rows(q, dt, rows), compiled)
        return q_new

    def _held_step(self, q: np.ndarray, dt: float, rows, compiled: bool) -> np.ndarray:
        """The step from an in-range q with contact rows (J, v) first at level 1."""
        if compiled:
            q_new, self._raw = self._compiled.step(q, dt, rows)
            self._report = None
            return q_new
        self._outside = rows
        try:
            return self._numpy_step(q, self.model.kinematics(q), dt)
        finally:
            self._outside = None

    def _free_step(self, q, dt: float) -> np.ndarray:
        model = self.model
        compiled = self._compiled
        fast = compiled is not None and (compiled.warm or compiled.ready)
        if fast and not self._state.uncaptured:
            top = self._outside_rows(model.check_q(q), dt) if self._row_tasks else None
            q_new, self._raw = self._compiled.step(q, dt, top)  # it checks q
            self._report = None
            return q_new
        q = np.minimum(np.maximum(model.check_q(q), model.lower), model.upper)
        kin = model.kinematics(q)
        for pin in self._state.pins.values():
            if pin.target is None:
                pin.target = _point_pose(kin, pin)
        com = self._row_tasks.get(COM)
        if com is not None and com.target is None:
            self.add_task(COM, dataclasses.replace(com, target=kin.com_point()))
        self._state.uncaptured = False
        if self._compiled is not None:
            self._compiled.captured()
        if fast:
            return self._free_step(q, dt)
        self._outside = self._outside_rows(q, dt)
        try:
            return self._numpy_step(q, kin, dt)
        finally:
            self._outside = None

    def _numpy_step(self, q: np.ndarray, kin, dt: float) -> np.ndarray:
        """ik.solver's own step from an in-range q whose pins have their targets."""
        model = self.model
        levels, report = self._levels(kin, dt)
        if levels is None:
            self._report = StepReport(**report)
            return q
        qdot, clamped, scale, sol = self._velocity(q, levels, dt)
        q_new = self._integrate(q, qdot, dt)
        self._report = StepReport(
            **report,
            clamped=tuple(
                model.joint_names[i] for i in np.flatnonzero(clamped & ~self._state.locked)
            ),
            damping=sol.damping,
            sigma=sol.sigma,
            scale=scale,
            moved=True,
            trust=self._next_trust(qdot * dt, q_new),
        )
        return q_new

    def _next_trust(self, dq: np.ndarray, q_new: np.ndarray) -> float:
        """The drag's trust after a step of dq (tangent coordinates) to q_new, from its
        rows at the step's input (_levels kept them) and its error at q_new."""
        drag = self._state.drag
        if drag is None:
            return 1.0
        J, e, held = self._drag_rows
        after = self._state.task_set.residual(0, self.model.kinematics(q_new))
        predicted = e - J @ dq
        f = (float(e @ e), float(predicted @ predicted), float(after @ after))
        return next_trust(self._trust, *f, held)

    def _starting_trust(self, kin, held: bool) -> float:
        """The trust this step asks with: the drag's, or more if its target came nearer
        (returned_trust); 1 without a drag."""
        drag = self._state.drag
        if drag is None:
            return 1.0
        if held or drag.previous is None or drag.trust == 1.0:
            return drag.trust
        e, old = (self._state.task_set.residual(0, kin, t) for t in (drag.target, drag.previous))
        return returned_trust(drag.trust, float(e @ e), float(old @ old))

    def forget(self) -> None:
        """Forget what past steps leave behind: the limits' hysteresis, the style's
        latent point (found again from q) and the drag's feed-forward and trust.
        The next step then depends on its q and the tasks alone, as when a search
        (ik.plan) steps from poses in any order."""
        self._limits.active[:] = 0
        if self._style is not None:
            self._style.x = None
        drag = self._state.drag
        if drag is not None:
            drag.previous, drag.trust = None, 1.0

    def solve(self, q, tol: float = 1e-5, max_iter: int = 100) -> np.ndarray:
        """Iterate steps until no coordinate moves more than tol (offline use)."""
        dt = 1.0 / max(self.options.gain_drag, self.options.gain_pin, 1.0)
        for _ in range(max_iter):
            q_next = self.step(q, dt)
            if np.max(np.abs(q_next - q), initial=0.0) < tol:
                return q_next
            q = q_next
        return q

    # -- internals ------------------------------------------------------------
    def _levels(self, kin, dt: float):
        """This step's rows by level, or None when nothing asks to move."""
        o, model, q = self.options, self.model, kin.q
        empty = Rows(np.zeros((0, model.nv)), np.zeros(0))
        drag, pins, errors = empty, empty, np.zeros((0, 2))
        joints = self._joint_task()
        if self._state.drag or self._state.pins:
            self._state.link_tasks(model.characteristic_length)
            drag_task = self._state.drag
            held = drag_task is not None and _target_held(drag_task)  # before rows() moves it
            self._trust = self._starting_trust(kin, held)
            rows = self._state.task_set.rows(kin, dt)
            drag, pins = rows.split(1 if self._state.drag else 0)
            errors = rows.errors
            self._drag_rows = (drag.J, rows.residuals[: len(drag.v)], held)  # _next_trust's
        self._limits.update(q)
        names = list(self._state.pins)
        pin_err = errors[1:] if self._state.drag else errors
        joint_err = joints.errors(q) if joints else np.zeros(0)
        report = dict(
            drag_error=float(errors[0, 0]) if self._state.drag else np.nan,
            drag_orientation_error=float(errors[0, 1]) if self._state.drag else np.nan,
            pin_errors=dict(zip(names, map(tuple, pin_err.tolist()), strict=True)),
            joint_errors=dict(zip(self._state.joint_targets, joint_err.tolist(), strict=True)),
            active_limits=tuple(model.joint_names[i] for i in np.flatnonzero(self._limits.active)),
        )
        moving = self._state.drag or o.idle_posture or np.any(joint_err > 0)
        if self._outside is not None:  # a coupling off its ratio moves the puppet too
            moving = moving or np.any(self._outside.v != 0)
        if not (moving or np.any(pin_err > 1e-12)):
            return None, report  # an untouched puppet holds still
        diagonal = [self._limits.rows(q, dt, o.gain_limit)]
        if self._state.drag or o.idle_posture:
            diagonal.append(self._posture.rows(q, dt, o.gain_posture))
        if self._state.drag and self._trust != 1.0 and self.priority == "drag_first":
            drag = Rows(drag.J, drag.v * self._trust)  # (pins_first: _velocity scales level 2)
        driven = [drag, joints.rows(q, dt)] if joints else [drag]
        held_rows, top = [pins], []
        outside = self._outside
        if outside is not None:  # by group, in ik.kernel._levels' order
            for group, into in ((TOP, top), (HELD, held_rows), (DRIVEN, driven)):
                chosen = outside.group == group
                if chosen.any():
                    into.append(Rows(outside.J[chosen], outside.v[chosen]))
        if self.priority == "drag_first":
            levels = (top + driven, held_rows, diagonal)
        else:
            levels = (top + held_rows, driven, diagonal)
        return levels, report

    def _joint_task(self) -> JointTargets | None:
        if not self._state.joint_targets:
            return None
        i, target, rate = (
            np.array(c) for c in zip(*self._state.joint_targets.values(), strict=True)
        )
        return JointTargets(i.astype(int), target.astype(float), rate.astype(float))

    def _velocity(self, q, levels, dt):
        """Solve, scale to the speed limits, and lock joints that would leave range."""
        model, o = self.model, self.options
        (J1, v1), (J2, v2) = _stack(levels[0]), _stack(levels[1])
        d, r = _combine(levels[2], model.nv)
        cap = np.minimum(o.max_step, self._vmax * dt)
        locked = self._state.locked.copy()
        qdot = np.zeros(model.nv)
        below = 1.0 if self._state.drag is None else self._trust  # level 2's share
        for attempt in range(o.resolve_iterations + 1):
            if not locked.any():
                sol = prioritized_solve(J1, v1, J2, v2, d, r, *self._damping)
                qdot, scale = priority_scale(sol.primary, sol.with_share(below), cap / dt)
            else:
                free = ~locked
                sol = prioritized_solve(
                    J1[:, free],
                    v1 - J1[:, locked] @ qdot[locked],
                    J2[:, free],
                    v2 - J2[:, locked] @ qdot[locked],
                    d[free],
                    r[free],
                    *self._damping,
                )
                part = sol.with_share(below)
                qdot[free], scale = priority_scale(sol.primary, part, cap[free] / dt)
            q_new = q + qdot * dt
            over = (q_new > model.upper + CLAMP_SLACK) | (q_new < model.lower - CLAMP_SLACK)
            if not over.any() or attempt == o.resolve_iterations:
                break
            qdot = qdot.copy()
            bound = np.where(q_new > model.upper, model.upper, model.lower)
            qdot[over] = (bound[over] - q[over]) / dt
            locked |= over
        return qdot, locked, scale, sol

    def _integrate(self, q, qdot, dt):
        q_new = q + qdot * dt
        if self.model.floating_base:
            R = so3.exp(qdot[3:6] * dt) @ so3.exp(q[3:6])
            q_new[3:6] = so3.log(R)
        return np.minimum(np.maximum(q_new, self.model.lower), self.model.upper)


def _stacked(a: tuple, b: tuple) -> tuple[np.ndarray, np.ndarray]:
    """Two (J, v) row blocks as one, a's first."""
    return np.vstack((a[0], b[0])), np.concatenate((a[1], b[1]))


def _report_of(raw, model: Model, contacts: tuple = ()) -> StepReport:
    n = 1 if raw.dragging else 0
    names = model.joint_names
    info = raw.info
    return StepReport(
        drag_error=float(raw.errors[0, 0]) if raw.dragging else np.nan,
        drag_orientation_error=float(raw.errors[0, 1]) if raw.dragging else np.nan,
        pin_errors=dict(zip(raw.pins, map(tuple, raw.errors[n:].tolist()), strict=True)),
        joint_errors=dict(zip(raw.joints, raw.joint_errors.tolist(), strict=True)),
        active_limits=tuple(names[i] for i in np.flatnonzero(raw.active)),
        clamped=tuple(names[i] for i in np.flatnonzero(raw.clamped)),
        damping=(float(info[0]), float(info[1])),
        sigma=(float(info[2]), float(info[3])),
        scale=float(info[4]),
        moved=bool(info[5]),
        contacts=contacts,
        trust=float(info[6]),
    )


def _target_held(drag: Drag) -> bool:
    """Whether the drag's target is where it was at the step before."""
    return drag.previous is not None and np.array_equal(drag.previous, drag.target)


def _stack(rows: list[Rows]) -> tuple[np.ndarray, np.ndarray]:
    """Stack the (pre-weighted) task rows of one level."""
    if len(rows) == 1:
        return rows[0].J, rows[0].v
    return np.concatenate([r.J for r in rows]), np.concatenate([r.v for r in rows])


def _combine(rows: list[DiagonalRows], nv: int) -> tuple[np.ndarray, np.ndarray]:
    """Sum diagonal rows on each coordinate: total weight, weighted-mean target."""
    d, wt = np.zeros(nv), np.zeros(nv)
    for r in rows:
        d += r.weight
        wt += r.weight * r.target
    return d, np.divide(wt, d, out=np.zeros(nv), where=d > 0)


def _point_pose(kin, task: LinkTask) -> np.ndarray:
    T = kin.pose(task.link).copy()
    if task.point is not None:
        T[:3, 3] += T[:3, :3] @ task.point
    return T


def _check_dt(dt) -> float:
    """dt as a float (s), or SolverError unless it is a positive finite number."""
    try:
        value = float(dt)
    except (TypeError, ValueError):
        value = float("nan")
    if not (math.isfinite(value) and value > 0):
        raise SolverError(f"dt must be a positive number of seconds, not {dt!r}")
    return value


def _three_floats(x) -> tuple[float, float, float] | None:
    """x as three finite floats, if it plainly is (the drag's hot path, every control
    tick: no array calls); None for anything that needs _finite's checks."""
    kind = type(x)
    if kind is np.ndarray and x.dtype is _FLOAT64 and x.shape == (3,):
        a, b, c = x.tolist()  # one call for three Python floats
    elif (kind is list or kind is tuple or kind is np.ndarray and x.ndim == 1) and len(x) == 3:
        try:
            a, b, c = float(x[0]), float(x[1]), float(x[2])
        except (TypeError, ValueError):
            return None
    else:
        return None
    if math.isfinite(a) and math.isfinite(b) and math.isfinite(c):
        return a, b, c
    return None


def _finite(x, shape, what: str) -> np.ndarray:
    if shape == (3,) and (xyz := _three_floats(x)) is not None:
        return np.array(xyz)
    try:
        arr = np.array(x, dtype=float)
    except (TypeError, ValueError):
        raise SolverError(f"{what} must be numbers, not {x!r}") from None
    if arr.shape != shape:
        raise SolverError(f"{what} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise SolverError(f"{what} is not finite: {arr.tolist()}")
    return arr


def check_position(model: Model, position, what: str = "position") -> np.ndarray:
    """position as a (3,) array (m, world), or SolverError: not three finite numbers,
    or further than POSITION_BOUND model lengths from the origin."""
    return np.array(_checked_xyz(model, position, what))


def _checked_xyz(model: Model, position, what: str) -> tuple[float, float, float]:
    """check_position's three floats, without the array (drag() writes them into its
    target by item)."""
    xyz = _three_floats(position) or tuple(_finite(position, (3,), what).tolist())
    bound = POSITION_BOUND * model.characteristic_length
    if max(abs(xyz[0]), abs(xyz[1]), abs(xyz[2])) > bound:
        raise SolverError(f"{what} {list(xyz)} is further than {bound:g} m from the origin")
    return xyz


def check_rotation(R, what: str = "orientation") -> np.ndarray:
    """R as a (3, 3) array, or SolverError unless it is a proper rotation: orthonormal
    within ROTATION_TOLERANCE and det +1 (a mirror is refused)."""
    R = _finite(R, (3, 3), what)
    off = float(np.max(np.abs(R @ R.T - np.eye(3))))
    if off > ROTATION_TOLERANCE:
        raise SolverError(
            f"{what} is not a rotation matrix: R R^T is {off:.1e} off the identity "
            f"(tolerance {ROTATION_TOLERANCE:g})"
        )
    if np.linalg.det(R) < 0:
        raise SolverError(f"{what} is a mirror (det -1), not a rotation")
    return R


def _pin_target(target, axes: str) -> np.ndarray | None:
    if target is None:
        return None
    held = axis_mask(axes)
    moves, turns = any(held[:3]), any(held[3:])
    arr = np.asarray(target, dtype=float)
    T = np.eye(4)
    if arr.shape == (4, 4):
        T[:3, 3] = _finite(arr[:3, 3], (3,), "pin target")
        T[:3, :3] = check_rotation(arr[:3, :3], "pin target rotation")
    elif arr.shape == (3,) and not turns:
        T[:3, 3] = _finite(arr, (3,), "pin target")
    elif arr.shape == (3, 3) and not moves:
        T[:3, :3] = check_rotation(arr, "pin target")
    else:
        raise SolverError(
            f"a pin target for axes {axes!r} must be a (4, 4) pose"
            f"{' or (3,) position' if not turns else ''}"
            f"{' or (3, 3) rotation' if not moves else ''}, "
            f"got shape {arr.shape}"
        )
    return T
