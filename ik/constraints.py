"""The solver's constraints, one small class each: what it wants, as Jacobian rows.

Every constraint turns the current kinematics into rows: a Jacobian J (r, nv)
and a desired velocity v (r,), so that it asks for J qdot = v: `Rows` for
tasks, `DiagonalRows` for rows of the identity (posture, joint limits). Position rows
are divided by the model's characteristic length L, which makes every row
dimensionless (rad/s) and the damping thresholds independent of units.
Gains are in 1/s; a discrete step applies g = min(K dt, 1) of the error, so no
gain can overshoot whatever dt is.

New kinds of row (self-collision, a centre-of-mass task) slot in as further
classes that return Rows; PinDragSolver stacks Rows by level.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from . import so3
from .errors import SolverError
from .model import Kinematics

AXIS_NAMES = ("x", "y", "z", "rx", "ry", "rz")  # world frame: translation, then rotation
AXES = {"position": "x y z", "orientation": "rx ry rz", "pose": "x y z rx ry rz"}
_AXIS_TOKEN = re.compile(r"r[xyz]|[xyz]")


def axis_mask(axes: str) -> tuple[bool, bool, bool, bool, bool, bool]:
    """The world axes a link task holds, as six flags (x y z rx ry rz): `axes` is
    "pose", "position", "orientation", or any of x y z rx ry rz, spaced or not
    ("z", "xy", "xyz rz"). SolverError naming what is wrong."""
    if not isinstance(axes, str):
        raise SolverError(f"axes must be a string such as 'pose' or 'xy rz', not {axes!r}")
    spelled = AXES.get(axes.strip(), axes)
    held = [False] * 6
    for token in spelled.split():
        names = _AXIS_TOKEN.findall(token)
        if "".join(names) != token:
            raise SolverError(
                f"axes {axes!r}: {token!r} is not made of {' '.join(AXIS_NAMES)} "
                f"(or one of {', '.join(AXES)})"
            )
        for name in names:
            k = AXIS_NAMES.index(name)
            if held[k]:
                raise SolverError(f"axes {axes!r} names {name!r} twice")
            held[k] = True
    if not any(held):
        raise SolverError(f"axes {axes!r} holds no axis (say 'pose', 'position', 'z', ...)")
    return tuple(held)  # type: ignore[return-value]


@dataclass(frozen=True)
class Rows:
    """Task rows J qdot = v, already scaled by sqrt(weight) row by row."""

    J: np.ndarray  # (r, nv)
    v: np.ndarray  # (r,)


@dataclass(frozen=True)
class DiagonalRows:
    """Selection rows of the identity, qdot_i = target_i with weight_i (0: no row).

    Posture and joint-limit rows have this shape; the solver adds them to its
    normal equations directly instead of stacking identity rows.
    """

    weight: np.ndarray  # (nv,)
    target: np.ndarray  # (nv,) rad/s or m/s


def pose_error(T: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(position error (m), orientation error (rad)) from pose T to target, world frame.

    The orientation error is the rotation vector of R_target R^T, the angular
    velocity that turns R into R_target in unit time.
    """
    return target[:3, 3] - T[:3, 3], so3.log(target[:3, :3] @ T[:3, :3].T)


@dataclass
class LinkTask:
    """A point of a link held at, or driven to, a world-frame target pose.

    Desired velocity on the held axes (AXES): v = g e / dt, e = pose_error
    from the point's pose to the target, g = min(gain dt, 1). A pin is a
    LinkTask; the drag adds a feed-forward (Drag).
    """

    link: int
    name: str
    target: np.ndarray | None  # (4, 4) world; None: take the link's pose at the next step
    axes: str = "pose"
    point: np.ndarray | None = None  # link frame (m)
    weight: float = 1.0
    gain: float = 20.0
    max_speed: float = np.inf  # m/s, cap on the desired linear velocity
    max_rate: float = np.inf  # rad/s, cap on the desired angular velocity

    def __post_init__(self):
        self.held = axis_mask(self.axes)  # six flags: x y z rx ry rz (world)

    def feedforward(self, dt: float) -> np.ndarray | None:
        return None


@dataclass
class Drag(LinkTask):
    """The dragged link. Adds the target's own motion as feed-forward.

    With g = min(K_P dt, 1) the feed-forward is (1 - g) (T_k - T_{k-1}) / dt, so
    the discrete error obeys e_{k+1} = (1 - g) e_k: the link chases a moving
    target without lag, and g = 1 is dead-beat.
    """

    previous: np.ndarray | None = field(default=None, repr=False)
    trust: float = 1.0  # see next_trust

    def feedforward(self, dt: float) -> np.ndarray:
        ff = np.zeros(6)
        if self.previous is not None:
            g = min(self.gain * dt, 1.0)
            ff[:3] = (self.target[:3, 3] - self.previous[:3, 3]) * ((1 - g) / dt)
            if any(self.held[3:]):
                rot = self.target[:3, :3] @ self.previous[:3, :3].T
                ff[3:] = so3.log(rot) * ((1 - g) / dt)
        self.previous = self.target.copy()
        return ff


@dataclass(frozen=True)
class LinkRows:
    """Rows of several link tasks, in task order; `counts` rows each."""

    J: np.ndarray  # (r, nv), pre-weighted by sqrt(weight)
    v: np.ndarray  # (r,)
    counts: list[int]
    errors: np.ndarray  # (k, 2): position (m) and orientation (rad) error norms
    residuals: np.ndarray  # (r,): each row's error, scaled as J (see LinkTaskSet.residual)

    def split(self, n: int) -> tuple[Rows, Rows]:
        """(rows of the first n tasks, rows of the rest)."""
        r = sum(self.counts[:n])
        return Rows(self.J[:r], self.v[:r]), Rows(self.J[r:], self.v[r:])


class LinkTaskSet:
    """Several link tasks evaluated together: one batched Jacobian and error.

    The per-task constants (held axes, gains, row scales) are gathered once
    when the set is built; the solver rebuilds it when tasks come or go.
    Position rows are divided by `length` (m), so all rows are in rad/s.
    """

    def __init__(self, tasks: list[LinkTask], length: float):
        self.tasks = tasks
        self.links = [t.link for t in tasks]
        self.points = [t.point for t in tasks] if any(t.point is not None for t in tasks) else None
        self.held = np.array([t.held for t in tasks], dtype=bool).reshape(len(tasks), 6)
        self.counts = [int(c) for c in self.held.sum(axis=1)]
        self.oriented = [i for i, t in enumerate(tasks) if any(t.held[3:])]
        self.gains = np.array([t.gain for t in tasks], dtype=float)
        self.caps = np.array([(t.max_speed, t.max_rate) for t in tasks], dtype=float)
        self.capped = bool(np.isfinite(self.caps).any())
        unit = np.array([1.0 / length] * 3 + [1.0] * 3)
        self.scale = np.sqrt([t.weight for t in tasks])[:, None] * unit * self.held

    def rows(self, kin: Kinematics, dt: float) -> LinkRows:
        poses, J = kin.point_jacobians(self.links, self.points)
        targets = np.array([t.target for t in self.tasks])
        e = np.zeros((len(self.tasks), 6))
        e[:, :3] = targets[:, :3, 3] - poses[:, :3, 3]
        o = self.oriented
        if o:
            e[o, 3:] = so3.log_many(targets[o, :3, :3] @ poses[o, :3, :3].transpose(0, 2, 1))
        e *= self.held
        v = e * (np.minimum(self.gains * dt, 1.0) / dt)[:, None]
        for i, t in enumerate(self.tasks):
            ff = t.feedforward(dt)
            if ff is not None:
                v[i] += ff
        if self.capped:  # a target far out of reach asks for a bounded speed, not a huge one
            norms = np.sqrt((v * v).reshape(-1, 2, 3).sum(axis=2))
            factor = np.minimum(1.0, self.caps / np.maximum(norms, 1e-300))
            v *= factor.repeat(3, axis=1)
        J *= self.scale[:, :, None]
        v *= self.scale
        errors = np.sqrt((e * e).reshape(-1, 2, 3).sum(axis=2))
        held = self.held
        return LinkRows(J[held], v[held], self.counts, errors, (e * self.scale)[held])

    def residual(self, i: int, kin: Kinematics, target: np.ndarray | None = None) -> np.ndarray:
        """Task i's error rows at kin, scaled as its rows of J: (target - pose) on the
        held axes, position / length, times sqrt(weight) (dimensionless); against
        `target` (4x4, world) when given, else the task's own."""
        task = self.tasks[i]
        T = kin.pose(task.link)
        if task.point is not None:
            T = T.copy()
            T[:3, 3] += T[:3, :3] @ task.point
        goal = task.target if target is None else target
        e = np.concatenate(pose_error(T, goal)) * self.scale[i]
        return e[self.held[i]]


@dataclass(frozen=True)
class JointTargets:
    """Joints driven to target angles: qdot_i = clip((target_i - q_i) / dt, +-rate_i).

    The rows are selection rows of the identity like the posture's, but they are
    a task: the solver stacks them with the drag, so the priority mode decides
    whether a jogged joint or a pin wins when they conflict. Dead-beat (the whole
    error in one step) once within rate_i dt of the target.
    index: coordinates; target: rad (or m); rate: rad/s (or m/s), > 0.
    """

    index: np.ndarray
    target: np.ndarray
    rate: np.ndarray
    weight: float = 1.0

    def rows(self, q: np.ndarray, dt: float) -> Rows:
        v = np.clip((self.target - q[self.index]) / dt, -self.rate, self.rate)
        J = np.zeros((len(self.index), len(q)))
        J[np.arange(len(self.index)), self.index] = 1.0
        w = np.sqrt(self.weight)
        return Rows(J * w, v * w)

    def errors(self, q: np.ndarray) -> np.ndarray:
        """|target - q| per joint (rad or m)."""
        return np.abs(self.target - q[self.index])


@dataclass
class Posture:
    """Joints pulled toward the reference posture: qdot_D = K_D (q_ref - q).

    Rows are the identity on the joint coordinates (not on a floating base), each
    weighted by `weights` (a style sets them joint by joint, ik.style); continuous
    joints take the short way round.
    """

    reference: np.ndarray
    continuous: np.ndarray
    joints: np.ndarray  # indices of the coordinates it acts on
    weight: float = 1e-3
    weights: np.ndarray = field(init=False, repr=False)  # (nv,): `weight` on `joints`

    def __post_init__(self):
        self.weights = np.zeros(len(self.reference))
        self.weights[self.joints] = self.weight

    def rows(self, q: np.ndarray, dt: float, gain: float) -> DiagonalRows:
        err = self.reference - q
        if self.continuous.any():
            wrap = self.continuous
            err[wrap] = (err[wrap] + np.pi) % (2 * np.pi) - np.pi
        return DiagonalRows(self.weights, err * (min(gain * dt, 1.0) / dt))


@dataclass
class JointLimits:
    """Joints near their range's ends pushed back inside.

    A row for joint i becomes active when q_i passes the soft limit (upper -
    margin, lower + margin) and stays active until q_i is back by `hysteresis`
    more, so rows do not switch on and off each step. An active row asks for
    qdot_i = K_L min(0, upper_soft - q_i) (max(0, ...) at the lower end): back
    toward the soft limit when past it, and no further approach inside the
    hysteresis band. Margins shrink on short ranges (at most 10 % of the range).
    The hard range itself is enforced after integration by the solver's clamp.
    soft_upper, soft_lower (rad or m): where a row switches on; upper_off,
    lower_off: where it switches off again.
    """

    lower: np.ndarray
    upper: np.ndarray
    margin: float
    hysteresis: float
    weight: float = 10.0
    active: np.ndarray = field(init=False)

    def __post_init__(self):
        span = self.upper - self.lower
        finite = np.isfinite(span)
        self._margin = np.where(finite, np.minimum(self.margin, 0.1 * span), 0.0)
        self._hyst = np.where(finite, np.minimum(self.hysteresis, 0.05 * span), 0.0)
        self.soft_upper = np.where(np.isfinite(self.upper), self.upper - self._margin, np.inf)
        self.soft_lower = np.where(np.isfinite(self.lower), self.lower + self._margin, -np.inf)
        self.upper_off, self.lower_off = self.soft_upper - self._hyst, self.soft_lower + self._hyst
        self.active = np.zeros(len(self.lower), dtype=np.int8)  # +1 upper, -1 lower

    def update(self, q: np.ndarray) -> None:
        """Switch rows on past the soft limits and off past the hysteresis band."""
        was_hi, was_lo = self.active == 1, self.active == -1
        hi = q > np.where(was_hi, self.upper_off, self.soft_upper)
        lo = q < np.where(was_lo, self.lower_off, self.soft_lower)
        # in place: the compiled step holds this array (kernel_layout.State)
        np.subtract(hi, lo, out=self.active, dtype=np.int8, casting="unsafe")

    def rows(self, q: np.ndarray, dt: float, gain: float) -> DiagonalRows:
        g = min(gain * dt, 1.0) / dt
        target = (
            np.minimum(0.0, self.soft_upper - q) * (self.active == 1)
            + np.maximum(0.0, self.soft_lower - q) * (self.active == -1)
        ) * g
        return DiagonalRows(np.abs(self.active) * self.weight, target)
