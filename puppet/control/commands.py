"""What a UI (or a recording, or a script) asks of the controller: small frozen records.

The controller checks a command when it is posted (so a bad link name fails in
the caller's thread, with a clear message) and applies it at the next tick.
Being plain data, commands can be logged, recorded and replayed as they are.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .trajectory import Trajectory


@dataclass(frozen=True)
class Drag:
    """Drag `link`'s origin to `position` (world, m); `orientation` (3x3) or None (free)."""

    link: str
    position: tuple[float, float, float]
    orientation: tuple[tuple[float, ...], ...] | None = None

    @classmethod
    def of(cls, link: str, position, orientation=None) -> Drag:
        """From array-likes: a (3,) position (m) and a (3, 3) rotation or None."""
        p = _numbers(position, (3,), "drag target (m)")
        R = None if orientation is None else _numbers(orientation, (3, 3), "drag orientation")
        return cls(link, tuple(p.tolist()), None if R is None else tuple(map(tuple, R.tolist())))

    def arrays(self) -> tuple[np.ndarray, np.ndarray | None]:
        rotation = None if self.orientation is None else np.array(self.orientation, float)
        return np.array(self.position, float), rotation


@dataclass(frozen=True)
class Release:
    """Stop dragging; the pose holds."""


@dataclass(frozen=True)
class Pin:
    """Hold `link` on `axes` (ik.PinDragSolver.pin's: "pose", "position", "z", "xy rz",
    ... world frame): at `target` (4x4 world pose, m, as nested tuples), or where it
    is at the next tick (None). A pinned link pinned again takes the new axes."""

    link: str
    target: tuple[tuple[float, ...], ...] | None = None
    axes: str = "pose"

    def __post_init__(self) -> None:
        if self.target is not None:  # JSON gives lists: a frozen command keeps tuples
            rows = tuple(tuple(float(v) for v in row) for row in self.target)
            object.__setattr__(self, "target", rows)


@dataclass(frozen=True)
class Unpin:
    link: str


@dataclass(frozen=True)
class SetJoint:
    """Move one joint (of the IK chain or outside it) to `angle` (rad) at its speed limit."""

    joint: str
    angle: float


@dataclass(frozen=True)
class SetPriority:
    """ "drag_first" (the drag wins, pins give way) or "pins_first" (pins never slip)."""

    mode: str


@dataclass(frozen=True)
class SetStyle:
    """Use the puppet's style (on: likely poses of its examples) or the reference
    posture (off) for what the drag and pins leave free; weight: the style's weight
    (ik.SolverOptions.style_weight), or None to keep it."""

    on: bool
    weight: float | None = None


@dataclass(frozen=True)
class Home:
    """Release the drag and go to the home pose at the controller's safe speed."""


@dataclass(frozen=True)
class Play:
    """Follow `trajectory` (a puppet.control.trajectory.Trajectory of servo vectors, NaN: hold):
    a ramp-in to its first frame at the safe speed, then the frames at `speed`
    times their pace (slowed where a joint's speed limit needs it), again and
    again if `loop`. A move to one pose is a one-frame trajectory."""

    trajectory: Trajectory
    speed: float = 1.0
    loop: bool = False
    # The trajectory's time (s from its start) read from this clock instead of the
    # loop's own, once the ramp-in is done (a show's audio: puppet.performance.audio.AudioClock).
    clock: Callable[[], float] | None = None


@dataclass(frozen=True)
class Hold:
    """Stop whatever moves (drag, jog, home, playback); the pose holds."""


@dataclass(frozen=True)
class ByHand:
    """Release `joints` (torque off) to be moved by hand; () takes them back. The link
    they move is dragged to where the hand puts it, and the IK keeps the pins with
    the other joints. Taken back, they rejoin the IK where they are, without a jump."""

    joints: tuple[str, ...] = ()


@dataclass(frozen=True)
class Resume:
    """After an emergency stop: start from the measured pose, torque on again.

    `estop` is the count of emergency stops when the resume was asked for: an
    emergency stop that comes after it (before the next tick) cancels it."""

    estop: int | None = None


def _numbers(value, shape: tuple[int, ...], what: str) -> np.ndarray:
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be numbers, not {value!r}") from None
    if array.shape != shape:
        raise ValueError(f"{what} must have shape {shape}, not {array.shape}")
    return array


Command = (
    Drag
    | Release
    | Pin
    | Unpin
    | SetJoint
    | SetPriority
    | SetStyle
    | Home
    | Play
    | Hold
    | ByHand
    | Resume
)


KEPT = (Drag, Release, Pin, Unpin, SetJoint, SetPriority, SetStyle, Home, Hold, ByHand)
"""Commands a recording keeps beside the angles: those that say what the performer
asked, so that the IK can solve them again on an edited puppet. (Play carries a
whole trajectory, and Resume belongs to the session, not the performance.)"""


def plain(command: Command) -> Command:
    """`command` with numpy numbers and arrays made Python floats and tuples, as to_json
    writes them: the controller keeps, and the recorder writes, commands in this form."""
    match command:
        case Drag():
            return Drag.of(command.link, command.position, command.orientation)
        case SetJoint():
            return SetJoint(command.joint, float(command.angle))
        case _:
            return command


def to_json(command: Command) -> str:
    """One kept command as a line of JSON: {"command": "Drag", "link": ...}."""
    fields = {f.name: getattr(command, f.name) for f in dataclasses.fields(command)}
    return json.dumps({"command": type(command).__name__, **fields}, separators=(",", ":"))


def from_json(text: str) -> Command:
    """The command of a to_json line; ValueError saying what is wrong."""
    try:
        data = json.loads(text)
        kind = {c.__name__: c for c in KEPT}[data.pop("command")]
    except (json.JSONDecodeError, KeyError, TypeError, AttributeError):
        raise ValueError(f"not a kept command: {text[:60]!r}") from None
    try:
        if kind is Drag:
            return Drag.of(data["link"], data["position"], data.get("orientation"))
        if kind is ByHand:
            return ByHand(tuple(data["joints"]))
        return kind(**data)
    except (KeyError, TypeError) as error:
        raise ValueError(f"{kind.__name__} {text[:60]!r}: {error}") from None
