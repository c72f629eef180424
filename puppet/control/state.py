"""The controller's per-tick snapshot: immutable, so any thread may keep and read it."""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

import hw


@dataclass(frozen=True)
class Fault:
    """Something wrong with one joint's servo: what ("not answering", "stalled",
    "overload", ...) and since when (controller clock, s)."""

    joint: str
    what: str
    since: float


@dataclass(frozen=True)
class Jog:
    """A set_joint in progress or just ended: the joint, its target (rad, clipped into
    the joint's range), reached (within REACHED of it) and blocked (it cannot get
    closer: the pins, the drag or a limit hold it; the jog was dropped short)."""

    joint: str
    target: float
    reached: bool = False
    blocked: bool = False


@dataclass(frozen=True)
class Guarded:
    """Where a playback's guards changed the motion: kind "speed" (played slower than
    asked: `worst` is the lowest share of the asked speed, 0-1) or "range" (frames
    outside a joint's range, clamped: `worst` is the largest excess, rad). start /
    end: recording time (s); joints: those involved."""

    kind: str
    start: float
    end: float
    joints: tuple[str, ...]
    worst: float


@dataclass(frozen=True)
class Playback:
    """A trajectory being followed. phase: "ramp-in" (to the first frame at the safe
    speed), "playing", "loop" (back to the first frame), "done". time: s into the
    trajectory; frame / frames: its sample index and count; speed: the asked rate
    (1 = as recorded); loops: completed loops; guarded: the Guarded episodes (the
    first 100 that ended, and the one going on), unkept: how many more ended;
    active: still being followed (False once it ended, or another command stopped
    it)."""

    phase: str
    time: float
    duration: float
    frame: int
    frames: int
    speed: float = 1.0
    loops: int = 0
    guarded: tuple[Guarded, ...] = ()
    active: bool = True
    unkept: int = 0


@dataclass(frozen=True)
class Contact:
    """Two links that the self-collision guard keeps apart (ik.StepReport.contacts):
    the closest of their shapes' distances (m) when it last held a step, and when
    that was (controller clock, s)."""

    link_a: str
    link_b: str
    distance: float
    last: float


@dataclass(frozen=True)
class Timing:
    """period: mean tick period (s) over the last ticks; jitter: 99th percentile of
    |period - nominal| (s); overruns: ticks that ended after the next was due."""

    nominal: float
    period: float = float("nan")
    jitter: float = float("nan")
    overruns: int = 0
    ticks: int = 0


def contact_text(contacts: tuple[Contact, ...]) -> str:
    """The pairs the self-collision guard holds apart: "l_hand–l_shin 2.0 mm, ..."."""
    return ", ".join(f"{c.link_a}–{c.link_b} {1000 * c.distance:.1f} mm" for c in contacts)


def frozen(array: np.ndarray) -> np.ndarray:
    copy = np.array(array, dtype=float)
    copy.flags.writeable = False
    return copy


@dataclass(frozen=True)
class StyleView:
    """The puppet's style while it is on: the latent point (d,) and the pose's log
    likelihood there (higher: more in the style's manner)."""

    latent: tuple[float, ...]
    likelihood: float


@dataclass(frozen=True)
class Balance:
    """Balance at the commanded pose: the support polygon's corners (k, 2) and the
    CoM (3,), world m; margin: how far inside its shrunk polygon the CoM's ground
    projection is (m; negative outside)."""

    support: np.ndarray
    com: np.ndarray
    margin: float


@dataclass(frozen=True)
class State:
    """One tick of the controller.

    commanded / measured: rad, in model.joint_names order (measured NaN where a
    servo is missing or not read this tick). direct_commanded / direct_measured: the
    servos outside the IK chain (`ik = false`), by joint. drag_error and
    pin_errors: m (the position error of the drag and of each pin, at this tick's
    input); pin_axes: the world axes each pin holds ("pose", "z", ...). servos:
    the latest hw.ServoState per joint (read every few ticks).
    torque: the servos were last told torque on, and those that answer confirm it.
    jog: the latest set_joint (None once it has been reached, or after another
    command). error: the last exception of the motion step (the pose then holds),
    cleared by the next command that moves the puppet, or by resume. playback:
    the trajectory being followed, or the last one followed (then not active).
    by_hand: the joints released to be moved by hand. contacts: the link pairs
    the self-collision guard held within the last ContactTracker.shown seconds.
    """

    time: float
    tick: int
    commanded: np.ndarray
    measured: np.ndarray
    direct_commanded: Mapping[str, float] = field(default_factory=dict)
    direct_measured: Mapping[str, float] = field(default_factory=dict)
    dragging: str | None = None
    drag_target: np.ndarray | None = None
    drag_error: float = float("nan")
    pins: tuple[str, ...] = ()
    pin_axes: Mapping[str, str] = field(default_factory=dict)
    balance: Balance | None = None  # while the solver keeps balance
    style: StyleView | None = None  # while a style is on
    pin_errors: Mapping[str, float] = field(default_factory=dict)
    priority: str = "drag_first"
    servos: Mapping[str, hw.ServoState] = field(default_factory=dict)
    faults: tuple[Fault, ...] = ()
    timing: Timing = field(default_factory=lambda: Timing(float("nan")))
    torque: bool = False
    estopped: bool = False
    homing: bool = False
    jog: Jog | None = None
    error: str | None = None
    playback: Playback | None = None
    by_hand: tuple[str, ...] = ()
    contacts: tuple[Contact, ...] = ()
    notes: tuple[str, ...] = ()  # what the controller did on its own (auto-reboot), newest last

    def __post_init__(self) -> None:
        for name in ("direct_commanded", "direct_measured", "pin_errors", "servos"):
            object.__setattr__(self, name, MappingProxyType(dict(getattr(self, name))))


class TickClock:
    """Tick start times -> Timing (the last `window` periods)."""

    def __init__(self, nominal: float, window: int = 200) -> None:
        self.nominal = nominal
        self.starts: deque[float] = deque(maxlen=window + 1)
        self.deviations: deque[float] = deque(maxlen=window)  # |period - nominal| (s)
        self.overruns = 0
        self.ticks = 0

    def record(self, start: float) -> None:
        if self.starts:
            self.deviations.append(abs(start - self.starts[-1] - self.nominal))
        self.starts.append(start)
        self.ticks += 1

    def timing(self) -> Timing:
        """Mean period and the 99th percentile of |period - nominal| (linear
        interpolation, as np.percentile). It runs every tick: the deviations are
        kept as they come, so a tick costs one sort in C, not a loop over them."""
        starts = self.starts
        if len(starts) < 2:
            return Timing(self.nominal, overruns=self.overruns, ticks=self.ticks)
        nominal = self.nominal
        deviation = sorted(self.deviations)
        at = 0.99 * (len(deviation) - 1)
        low = int(at)
        high = min(low + 1, len(deviation) - 1)
        jitter = deviation[low] + (deviation[high] - deviation[low]) * (at - low)
        period = (starts[-1] - starts[0]) / (len(starts) - 1)
        return Timing(nominal, period, jitter, self.overruns, self.ticks)


class ContactTracker:
    """The solver's held pairs, step by step -> the link pairs held within `shown`
    seconds (s). A pair at rest on its contact is held on some steps and not on
    others (the step that already stops short needs no row), so the UIs would
    flicker if they showed one step's pairs."""

    def __init__(self, shown: float = 0.5) -> None:
        self.shown = shown
        self._pairs: dict[tuple[str, str], Contact] = {}

    def update(self, now: float, held: tuple[tuple[str, str, float], ...]) -> tuple[Contact, ...]:
        """Add one step's (link, link, distance m) pairs; the pairs still shown."""
        closest: dict[tuple[str, str], float] = {}
        for a, b, distance in held:  # several shape pairs may join one link pair
            key = (a, b) if a <= b else (b, a)
            closest[key] = min(distance, closest.get(key, np.inf))
        for key, distance in closest.items():
            self._pairs[key] = Contact(key[0], key[1], float(distance), now)
        for key in [k for k, c in self._pairs.items() if now - c.last > self.shown]:
            del self._pairs[key]
        return tuple(self._pairs.values())
