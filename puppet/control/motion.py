"""The pure motion step: what the puppet is asked to do, and one step of it.

`Motion` holds the targets (the drag, the pins, joint jogs, home) and turns a
commanded servo vector into the next one:

    step(servo vector, dt) -> servo vector

with no bus, no thread and no clock, so it is tested on its own. Every IK
motion goes through ik.PinDragSolver, as one of its tasks:
- the drag and the pins, by priority mode;
- a jog of an IK joint (`SetJoint`) is a joint target beside the drag, so in
  drag_first the jog wins and the pins give way, in pins_first the pins hold
  and the jog stops where they let it (`Jog.blocked`);
- home releases the drag and drives every joint to its home angle at the
  safe speed, with the pins set aside; at the end the pins are taken again
  where home put their links, so the puppet stays at home.
- a playback or a move to a pose (`Play`) bypasses the solver: the Follower
  gives the wanted vector (its ramps are ruckig moves), and at its end the
  pins are taken again where it left their links;
- by hand (`ByHand`): puppet.control.by_hand.HandGuide locks the released joints at
  their measured angles and drags the link they move; the other joints keep
  the pins (pins first, whatever the priority mode).
Direct joints (`ik = false`) move toward their targets at their speed limit.
The result passes JointLayout.limit_step: one speed limit for the sum.

`check` is the one place where commands are validated, in the caller's
thread: whatever it accepts, `apply` and `step` take without raising.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections import deque
from dataclasses import dataclass, field

import numpy as np

import ik

from ..description import DescriptionError, Puppet
from . import commands as cmd
from .by_hand import HandGuide
from .follow import Follower
from .joints import JointLayout
from .state import Jog, Playback

REACHED = 1e-5  # rad: a jog or home closer than this has arrived
STUCK_STEPS = 25  # a jog is blocked when over this many steps it came closer by less
CREEP = 0.02  # than this share of what the joint's speed limit allows (or REACHED)


@dataclass
class _JogProgress:
    target: float
    errors: deque[float] = field(default_factory=lambda: deque(maxlen=STUCK_STEPS + 1))


class Motion:
    """Targets, and the step toward them (module docstring).

    home_speed: rad/s of a home move (capped by each joint's limit).
    steps: solver steps per call of step(). solver_options: ik.SolverOptions fields.
    """

    def __init__(
        self,
        puppet: Puppet,
        *,
        home_speed: float = 0.5,
        steps: int = 1,
        solver_options: dict | None = None,
    ) -> None:
        if not (np.isfinite(home_speed) and home_speed > 0) or steps < 1:
            raise ValueError("home_speed must be > 0 rad/s and steps >= 1")
        self.puppet, self.model = puppet, puppet.model
        self.layout = JointLayout.of(puppet)
        self.home_speed, self.steps = home_speed, steps
        options = dict(solver_options or {})
        if puppet.collision.enabled:
            options.setdefault("self_collision", True)
            options.setdefault("collision_margin", puppet.collision.margin)
        self.solver = ik.PinDragSolver(self.model, obstacles=puppet.obstacles, **options)
        if self.solver.collision is not None:
            self_pairs = self.solver.options.self_collision
            self.solver.collision = puppet.self_collision(self_pairs=self_pairs)
        self.solver.reference = puppet.reference
        self.solver.priority = puppet.priority
        self.style = None if puppet.style is None else ik.StyleModel.load(puppet.style)
        self.solver.style = self.style  # (the description checked that it fits)
        for link in puppet.default_pins:
            self.solver.pin(link)
        for c in puppet.couplings:
            self.solver.couple(c.joint, c.master, c.ratio, c.offset)
        if puppet.balance.enabled:
            self.solver.balance(puppet.balance.support, puppet.balance.margin)
        self.homing = False
        self.speed_scale: np.ndarray | None = None  # per servo, < 1 for a hot one (thermal)
        self.jog: Jog | None = None
        self.playback: Playback | None = None  # the last Follower's status
        self._follower: Follower | None = None
        self.hand = HandGuide(self.model, self.layout, self.solver)
        self._jogs: dict[str, _JogProgress] = {}
        self._direct_targets: dict[int, float] = {}  # servo-vector slot -> rad
        self._set_aside: dict[str, ik.PinView] = {}  # pins during home
        self._home = self.layout.from_model(np.zeros(len(self.layout.joints)), puppet.home)
        for joint, angle in puppet.direct_home.items():
            self._home[self.layout.slot(joint)] = angle

    # ---- commands ---------------------------------------------------------------------

    @property
    def pins(self) -> tuple[str, ...]:
        """Pinned links, including those set aside while homing."""
        return tuple(self.solver.pins) + tuple(self._set_aside)

    @property
    def pin_axes(self) -> dict[str, str]:
        """The axes each pin holds (set-aside ones included): link -> axes."""
        views = dict(self.solver.pins) | self._set_aside
        return {link: view.axes for link, view in views.items()}

    def check(self, command: cmd.Command) -> None:
        """ValueError (ik.ModelError, ik.SolverError, DescriptionError) naming what is
        wrong with `command`; nothing that passes can fail later in the loop."""
        model = self.model
        if isinstance(command, cmd.Drag | cmd.Pin | cmd.Unpin):
            model.link_index(command.link)
        if isinstance(command, cmd.Pin):
            ik.constraints.axis_mask(command.axes)
        if isinstance(command, cmd.Pin) and command.target is not None:
            pose = np.asarray(command.target, dtype=float)
            if pose.shape != (4, 4):
                raise ValueError(f"pin target for {command.link!r} must be a 4x4 pose")
            ik.check_position(model, pose[:3, 3], "pin target")
            ik.check_rotation(pose[:3, :3], "pin target rotation")
        if isinstance(command, cmd.Drag):
            ik.check_position(model, command.position, "drag target")
            if command.orientation is not None:
                ik.check_rotation(command.orientation, "drag orientation")
        if isinstance(command, cmd.SetJoint):
            self.layout.slot(command.joint)
            angle = command.angle
            # A real number only: a list or an array fails in the loop, a complex one
            # would lose its imaginary part, a string is no angle.
            if (
                not isinstance(angle, numbers.Real)
                or isinstance(angle, bool)
                or not (math.isfinite(angle))
            ):
                raise DescriptionError(
                    f"joint angle {command.angle!r} for {command.joint!r} is not a finite "
                    "number (rad)"
                )
        if isinstance(command, cmd.Play):
            self._check_play(command)
        if isinstance(command, cmd.ByHand):
            for joint in command.joints:
                self.layout.slot(joint)
        if isinstance(command, cmd.SetStyle) and command.weight is not None:
            weight = command.weight
            if isinstance(weight, bool) or not (np.isfinite(weight) and weight > 0):
                raise DescriptionError(f"style weight must be a number > 0, not {weight!r}")
        if isinstance(command, cmd.SetStyle) and command.on and self.style is None:
            raise DescriptionError(
                f"{self.puppet.name!r} has no style (give the session or the description one)"
            )
        if isinstance(command, cmd.SetPriority) and command.mode not in ik.solver.PRIORITIES:
            raise DescriptionError(
                f"priority must be one of {', '.join(ik.solver.PRIORITIES)}, not {command.mode!r}"
            )

    def _check_play(self, command: cmd.Play) -> None:
        vectors = np.asarray(command.trajectory.vectors)
        width = len(self.layout.joints)
        if vectors.ndim != 2 or vectors.shape[1] != width or len(vectors) == 0:
            raise DescriptionError(f"a trajectory needs rows of {width} angles (the servos)")
        if np.any(np.isinf(vectors)):
            raise DescriptionError("a trajectory's angles must be finite (NaN holds)")
        times = np.asarray(command.trajectory.times)
        if times.shape != (len(vectors),) or np.any(np.diff(times) <= 0):
            raise DescriptionError("a trajectory's times must increase, one per row")
        if not (np.isfinite(command.speed) and command.speed > 0):
            raise DescriptionError(f"playback speed must be > 0, not {command.speed!r}")

    def apply(self, command: cmd.Command) -> None:
        """Take a checked command (Resume and ByHand's torque are the controller's)."""
        solver = self.solver
        if self.jog is not None and (self.jog.reached or self.jog.blocked):
            self.jog = None  # an ended jog is reported until the next command
        if isinstance(command, cmd.Drag | cmd.SetJoint | cmd.Home | cmd.Play | cmd.Hold):
            self._end_follow()
        match command:
            case cmd.Drag():
                self._end_home()
                position, rotation = command.arrays()
                solver.drag(command.link, position, rotation)
            case cmd.Release():
                solver.release()
            case cmd.Pin():
                self._set_aside.pop(command.link, None)
                target = None if command.target is None else np.array(command.target)
                if self.homing:
                    view = ik.PinView(command.link, target, command.axes, 1.0)
                    self._set_aside[command.link] = view
                else:
                    solver.pin(command.link, target, axes=command.axes)
            case cmd.Unpin():
                self._set_aside.pop(command.link, None)
                solver.unpin(command.link)
            case cmd.SetJoint():
                self._end_home()
                self._start_jog(command.joint, command.angle)
            case cmd.SetPriority():
                solver.priority = command.mode
            case cmd.SetStyle():
                solver.style = self.style if command.on else None
                if command.weight is not None:
                    solver.style_weight = command.weight
            case cmd.Home():
                self._start_home()
            case cmd.Play():
                self._start_follow(command)
            case cmd.Hold():
                solver.release()
                self._end_home()
                self._stop_jogs()
                self.jog = None
                self._retake_pins()
            case cmd.ByHand():
                self._set_by_hand(command.joints)

    def restart(self) -> None:
        """After an emergency stop: drop the drag, jogs, home, playback and by-hand;
        pins are taken again where their links are now."""
        self._set_by_hand(())
        if self._follower is not None:  # a playback stopped by the estop has ended
            self.playback = dataclasses.replace(self._follower.status(), active=False)
            self._follower = None
        self.solver.release()
        self._end_home()
        self._stop_jogs()
        self.jog = None
        self._retake_pins()

    def _start_jog(self, joint: str, angle: float) -> None:
        slot = self.layout.slot(joint)
        target = float(np.clip(angle, self.layout.lower[slot], self.layout.upper[slot]))
        if slot in self.layout.direct_slots:
            self._direct_targets[slot] = target
        else:
            target = self.solver.move_joint(joint, target)
        self._jogs[joint] = _JogProgress(target)
        self.jog = Jog(joint, target)

    def _stop_jogs(self) -> None:
        self.solver.stop_joint()
        self._jogs.clear()
        self._direct_targets.clear()

    def _start_home(self) -> None:
        self.solver.release()
        self._stop_jogs()
        self.jog = None
        if not self.homing:
            self._set_aside = dict(self.solver.pins)
            for link in self._set_aside:
                self.solver.unpin(link)
        for k in self.layout.ik_slots:
            self.solver.move_joint(self.layout.joints[k], self._home[k], self.home_speed)
        for i in range(self.layout.base):  # a free-standing puppet's base goes home too
            home = self.puppet.home[i]
            self.solver.move_joint(self.model.joint_names[i], home, self.home_speed)
        for k in self.layout.direct_slots:
            self._direct_targets[k] = self._home[k]
        self.homing = True

    def _end_home(self) -> None:
        """Stop homing where the puppet is; the set-aside pins are taken there."""
        if not self.homing:
            return
        self.homing = False
        self._stop_jogs()
        self._retake_pins()

    def _start_follow(self, command: cmd.Play) -> None:
        self.solver.release()
        self._end_home()
        self._stop_jogs()
        self.jog = None
        self._follower = Follower(
            self.layout,
            command.trajectory,
            self.layout.acceleration,
            speed=command.speed,
            loop=command.loop,
            ramp_speed=self.home_speed,
            clock=command.clock,
        )
        self.playback = self._follower.status()

    def _end_follow(self) -> None:
        if self._follower is None:
            return
        self.playback = dataclasses.replace(self._follower.status(), active=False)
        self._follower = None
        self._retake_pins()

    @property
    def by_hand(self) -> tuple[str, ...]:
        """The joints released to be moved by hand (puppet.control.by_hand)."""
        return self.hand.joints

    def _set_by_hand(self, joints: tuple[str, ...]) -> None:
        self.hand.release(joints)
        if self.hand.link is not None:  # the hand's drag ends a playback or home
            self._end_follow()
            self._end_home()
        if not self.by_hand:
            self._retake_pins()

    def _retake_pins(self) -> None:
        pins = dict(self.solver.pins) | self._set_aside
        self._set_aside = {}
        for link, view in pins.items():
            self.solver.pin(link, axes=view.axes, weight=view.weight)

    # ---- the step ---------------------------------------------------------------------

    def step(self, vector: np.ndarray, dt: float, measured: np.ndarray | None = None) -> np.ndarray:
        """The next commanded servo vector (rad) after `dt` s from `vector`; `measured`
        (a servo vector, NaN: unknown) gives the by-hand joints' angles."""
        layout = self.layout
        if self.jog is not None and self.jog.reached:
            self.jog = None  # published once as reached; then no jog is active
        if self.by_hand and measured is not None:
            vector = self.hand.pose(vector, measured)
        if self._follower is not None:
            return self._follow_step(vector, dt)
        q = self.hand.solve(layout.to_model(vector), dt, self.steps)
        layout.carry(q)
        wanted = layout.from_model(vector, q)
        for k, target in self._direct_targets.items():
            speed = min(self.home_speed, layout.speed[k]) if self.homing else layout.speed[k]
            wanted[k] = vector[k] + np.clip(target - vector[k], -speed * dt, speed * dt)
        out = layout.limit_step(vector, wanted, dt, self.speed_scale)
        if self.homing:
            return self._finish_home(vector, out, dt)
        self._follow_jogs(out, dt)
        return out

    def _follow_step(self, vector: np.ndarray, dt: float) -> np.ndarray:
        follower = self._follower
        wanted = follower.step(vector, dt)
        for joint in self.by_hand:  # a hand-held joint is not played
            wanted[self.layout.slot(joint)] = vector[self.layout.slot(joint)]
        out = self.layout.limit_step(vector, wanted, dt, self.speed_scale)
        self._stand(out)
        self.playback = follower.status()
        if follower.done and np.max(np.abs(out - wanted), initial=0.0) <= REACHED:
            self._end_follow()
        return out

    def _stand(self, vector: np.ndarray) -> None:
        """Move a free-standing puppet's base so that its first pinned default pin stays
        where it is pinned while a playback moves the joints alone (no solver step
        moves the base then): the feet stay on the floor and the body moves."""
        layout = self.layout
        if not layout.base:
            return
        views = dict(self.solver.pins) | self._set_aside
        links = [
            p for p in self.puppet.default_pins
            if p in views and views[p].target is not None and views[p].axes == "pose"
        ]  # fmt: skip
        if not links:
            return
        target = views[links[0]].target
        q = layout.to_model(vector)
        kin = self.model.kinematics(q)
        base = target @ np.linalg.inv(kin.pose(links[0])) @ kin.frames[0]
        q[:3], q[3:6] = base[:3, 3], ik.so3.log(base[:3, :3])
        layout.carry(q)

    def _finish_home(self, previous: np.ndarray, vector: np.ndarray, dt: float) -> np.ndarray:
        """Home ends exactly at home: the last micro-radians are taken at once, when
        that step is within the home speed too."""
        layout, base = self.layout, self.layout.base
        if np.max(np.abs(vector - self._home), initial=0.0) > REACHED:
            return vector
        speed = np.minimum(self.home_speed, layout.speed)
        if np.any(np.abs(self._home - previous) > speed * dt):
            return vector
        away = layout.reference[:base] - self.puppet.home[:base]
        if np.max(np.abs(away), initial=0.0) > self.home_speed * dt:
            return vector
        self._end_home()
        layout.carry(self.puppet.home)
        return self._home.copy()

    def _follow_jogs(self, vector: np.ndarray, dt: float) -> None:
        for joint, progress in list(self._jogs.items()):
            slot = self.layout.slot(joint)
            error = abs(progress.target - vector[slot])
            progress.errors.append(error)
            reached = bool(error <= REACHED)
            creep = max(REACHED, CREEP * self.layout.speed[slot] * dt * STUCK_STEPS)
            full = len(progress.errors) == progress.errors.maxlen
            blocked = not reached and full and progress.errors[0] - error < creep
            if reached or blocked:
                self._end_jog(joint, reached, blocked)

    def _end_jog(self, joint: str, reached: bool, blocked: bool) -> None:
        progress = self._jogs.pop(joint)
        slot = self.layout.slot(joint)
        self._direct_targets.pop(slot, None)
        self.solver.stop_joint(joint)
        if self.jog is not None and self.jog.joint == joint:
            self.jog = Jog(joint, progress.target, reached, blocked)
        if not self._jogs:
            self._retake_pins()  # the pose the jog left is the one the pins now hold
