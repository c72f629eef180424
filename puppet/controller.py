"""The control loop: commands in, IK on the commanded model, goals out, state published.

One tick (default 100 Hz):
    apply queued commands -> ik.PinDragSolver.step on the commanded q (or a
    home move, or joint jogs) -> hw write_angles -> read_angles (every
    `read_every` ticks), read_state (every `state_every`) -> State to subscribers.

The IK integrates on the commanded model; measured angles are for display and
fault detection only. UIs never touch the solver or the bus: they post commands
(checked at once in their own thread) and read immutable snapshots.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections.abc import Callable

import numpy as np

import hw
import ik

from . import commands as cmd
from .description import DescriptionError, Puppet
from .state import Fault, State, TickClock, frozen

log = logging.getLogger("puppet")
Subscriber = Callable[[State], None]


class Controller:
    """Drives `chain` so that `puppet` follows drags and holds pins (module docstring).

    home_speed: rad/s of a home() move; stall_angle (rad) and stall_time (s): a servo
    that stays further than stall_angle from its command for stall_time is "stalled".
    bus_grace (s): how long the threaded loop rides out failing bus transactions (a
    "bus" fault meanwhile) before it stops, torque-off, with the error in `.error`.
    solver_options: ik.SolverOptions fields.
    """

    def __init__(
        self,
        puppet: Puppet,
        chain: hw.ServoChain,
        *,
        rate_hz: float = 100.0,
        clock: Callable[[], float] = time.monotonic,
        read_every: int = 1,
        state_every: int = 10,
        steps_per_tick: int = 1,
        home_speed: float = 0.5,
        stall_angle: float = 0.15,
        stall_time: float = 0.5,
        bus_grace: float = 0.5,
        solver_options: dict | None = None,
    ) -> None:
        if rate_hz <= 0 or read_every < 1 or state_every < 1 or steps_per_tick < 1:
            raise ValueError("rate_hz must be > 0 and read_every, state_every, steps_per_tick >= 1")
        self.puppet, self.chain, self.clock = puppet, chain, clock
        self.model = model = puppet.model
        self.period = 1.0 / rate_hz
        self.read_every, self.state_every, self.steps = read_every, state_every, steps_per_tick
        self.home_speed, self.stall_angle, self.stall_time = home_speed, stall_angle, stall_time
        self.bus_grace = bus_grace
        self.solver = ik.PinDragSolver(model, **(solver_options or {}))
        self.solver.reference = puppet.reference
        for link in puppet.default_pins:
            self.solver.pin(link)
        self._slots = [
            (k, model.joint_index(j)) for k, j in enumerate(chain.joints) if j in model.joint_names
        ]
        self._extra_slots = [(k, j) for k, j in enumerate(chain.joints) if j in puppet.extra]
        self._q = puppet.reference.copy()
        self._extra = dict(puppet.extra_home)
        self._jog: dict[str, float] = {}
        self._homing = False
        self._estopped = False
        self._estops = 0
        self._started = False
        self._commands: queue.SimpleQueue[cmd.Command] = queue.SimpleQueue()
        self._subscribers: list[Subscriber] = []
        self._lock = threading.RLock()
        self._tick = 0
        self._clock = TickClock(self.period)
        self._measured = np.full(model.nq, np.nan)
        self._sent = np.full(len(chain.joints), np.nan)  # what hw sent at the last tick (rad)
        self._extra_measured: dict[str, float] = {}
        self._servos: dict[str, hw.ServoState] = {}
        self._since: dict[tuple[str, str], float] = {}
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self.error: BaseException | None = None
        self._bus_error: Fault | None = None
        self._state = State(clock(), 0, frozen(self._q), frozen(self._measured))

    # ---- commands (any thread) --------------------------------------------------------

    def post(self, command: cmd.Command) -> None:
        """Queue a command for the next tick (after checking it)."""
        self._check(command)
        self._commands.put(command)

    def drag(self, link: str, position, orientation=None) -> None:
        """Drag `link` to `position` (world, m), with `orientation` (3x3) or free."""
        rotation = None if orientation is None else tuple(map(tuple, np.asarray(orientation)))
        self.post(
            cmd.Drag(link, tuple(float(v) for v in np.asarray(position).reshape(3)), rotation)
        )

    def release(self) -> None:
        self.post(cmd.Release())

    def pin(self, link: str) -> None:
        self.post(cmd.Pin(link))

    def unpin(self, link: str) -> None:
        self.post(cmd.Unpin(link))

    def set_joint(self, joint: str, angle: float) -> None:
        self.post(cmd.SetJoint(joint, float(angle)))

    def set_priority(self, mode: str) -> None:
        self.post(cmd.SetPriority(mode))

    def home(self) -> None:
        self.post(cmd.Home())

    def resume(self) -> None:
        self.post(cmd.Resume(self._estops))

    def estop(self) -> None:
        """Torque off now, from the calling thread; no motion until resume()."""
        self._estopped = True
        self._estops += 1  # cancels a resume still waiting for its tick
        with self.chain.bus.lock:
            if self._started:
                self.chain.torque(False)
        log.warning("emergency stop: torque off")

    def _check(self, command: cmd.Command) -> None:
        model = self.model
        if isinstance(command, cmd.Drag | cmd.Pin | cmd.Unpin):
            model.link_index(command.link)  # ModelError naming an unknown link
        if isinstance(command, cmd.Drag):
            position, rotation = command.arrays()
            if not np.all(np.isfinite(position)):
                raise ValueError(f"drag target {command.position} is not a finite position (m)")
            if rotation is not None and not np.allclose(
                rotation @ rotation.T, np.eye(3), atol=1e-6
            ):
                raise ValueError("drag orientation is not a rotation matrix")
        if isinstance(command, cmd.SetJoint):
            if command.joint not in model.joint_names and command.joint not in self.puppet.extra:
                raise DescriptionError(f"no joint {command.joint!r} in puppet {self.puppet.name!r}")
            if not np.isfinite(command.angle):
                raise ValueError(f"joint angle {command.angle!r} is not a finite number (rad)")
        if isinstance(command, cmd.SetPriority) and command.mode not in ik.solver.PRIORITIES:
            raise ValueError(
                f"priority must be one of {', '.join(ik.solver.PRIORITIES)}, not {command.mode!r}"
            )

    def _apply(self, command: cmd.Command) -> None:
        solver = self.solver
        match command:
            case cmd.Drag():
                position, rotation = command.arrays()
                solver.drag(command.link, position, rotation)
                self._homing = False
            case cmd.Release():
                solver.release()
            case cmd.Pin():
                solver.pin(command.link)
            case cmd.Unpin():
                solver.unpin(command.link)
            case cmd.SetJoint():
                self._jog[command.joint] = command.angle
            case cmd.SetPriority():
                solver.priority = command.mode
            case cmd.Home():
                solver.release()
                self._jog.clear()
                self._homing = True
            case cmd.Resume():
                if command.estop is None or command.estop == self._estops:
                    self._resume()

    # ---- the loop -----------------------------------------------------------------------

    @property
    def state(self) -> State:
        return self._state

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def subscribe(self, callback: Subscriber) -> Callable[[], None]:
        """Call `callback(state)` after every tick (from the loop's thread); returns an
        unsubscribe function. A callback that raises is logged and kept."""
        self._subscribers.append(callback)
        return lambda: self._subscribers.remove(callback)

    def start(self) -> None:
        """Connect (idempotent), start from the measured pose, run the loop in a thread."""
        with self._lock:
            self._startup()
            if self.running:
                return
            self._stop.clear()
            self._thread = threading.Thread(target=self._run, name="puppet-loop", daemon=True)
            self._thread.start()

    def stop(self) -> None:
        """End the loop, leave every servo torque-off, join the thread."""
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join()
        with self._lock:
            if self._started:
                self._torque_off()
                self._started = False  # a later start() or tick() measures and torques up again

    def _torque_off(self) -> None:
        try:
            self.chain.torque(False)
        except hw.BusError as error:
            log.error("could not turn torque off: %s", error)

    def _run(self) -> None:
        deadline = self.clock()
        failing_since = None
        try:
            while not self._stop.is_set():
                try:
                    self.tick()
                    failing_since = self._bus_error = None
                except hw.BusError as error:  # one bad transaction must not drop the puppet
                    now = self.clock()
                    if failing_since is None:
                        failing_since = now
                        log.warning("tick failed: %s", error)
                    self._bus_error = Fault("bus", f"error: {error}", failing_since)
                    if now - failing_since > self.bus_grace:
                        raise
                deadline += self.period
                late = self.clock() - deadline
                if late > 0:
                    self._clock.overruns += 1
                    deadline += late  # start again from now rather than catch up in a burst
                else:
                    _sleep_until(self.clock, deadline, self._stop)
        except BaseException as error:  # the loop must never die with torque on
            self.error = error
            log.exception("control loop stopped")
            self._torque_off()

    def _startup(self) -> None:
        if self._started:
            return
        self.chain.connect()
        measured = self._to_model(self.chain.read_angles())
        q = np.where(np.isfinite(measured), measured, self.puppet.reference)
        self._q = np.clip(q, self.model.lower, self.model.upper)
        self._extra.update({j: a for j, a in self._extra_measured.items() if np.isfinite(a)})
        self.chain.torque(True)
        self._started = True

    def _resume(self) -> None:
        measured = self._to_model(self.chain.read_angles())
        self._q = np.clip(
            np.where(np.isfinite(measured), measured, self._q), self.model.lower, self.model.upper
        )
        for link in list(self.solver.pins):
            self.solver.pin(link)  # hold where the links are now, not where they were
        self.chain.torque(True)
        self._estopped = False

    def tick(self) -> State:
        """One tick, synchronously (the loop calls it; tests and soaks may too)."""
        with self._lock:
            self._startup()
            now = self.clock()
            self._clock.record(now)
            while not self._commands.empty():
                self._apply(self._commands.get_nowait())
            if not self._estopped:
                self._advance(self.period)
                self._sent = self.chain.write_angles(self._chain_vector())
            if self._tick % self.read_every == 0:
                self._measured = self._to_model(self.chain.read_angles())
            self._read_some_states()
            state = self._snapshot(now)
            self._state = state
            self._tick += 1
        for callback in list(self._subscribers):
            try:
                callback(state)
            except Exception:  # a UI bug must not stop the puppet
                log.exception("state subscriber failed")
        return state

    def _read_some_states(self) -> None:
        """Telemetry for a share of the servos each tick: all of them every state_every
        ticks, without one tick paying for a whole-chain read."""
        joints = self.chain.joints
        share = -(-len(joints) // self.state_every)
        start = (self._tick % self.state_every) * share
        chosen = joints[start : start + share]
        if chosen:
            fresh = self.chain.read_state(chosen)
            for joint in chosen:
                if joint in fresh:
                    self._servos[joint] = fresh[joint]
                else:
                    self._servos.pop(joint, None)

    # ---- one tick's motion --------------------------------------------------------------

    def _advance(self, dt: float) -> None:
        model = self.model
        if self._homing:
            step = self.home_speed * dt
            self._q = self._q + np.clip(self.puppet.home - self._q, -step, step)
            for joint, target in self.puppet.extra_home.items():
                self._extra[joint] = _toward(self._extra.get(joint, target), target, step)
            at_home = np.allclose(self._q, self.puppet.home, atol=1e-9) and all(
                abs(self._extra.get(j, t) - t) < 1e-9 for j, t in self.puppet.extra_home.items()
            )
            self._homing = not at_home
            return
        for joint, target in list(self._jog.items()):
            if joint in self.puppet.extra:
                spec = self.puppet.servo(joint)
                low, high = spec.angle_range
                goal = min(max(target, low), high)
                now = _toward(self._extra.get(joint, goal), goal, spec.speed_limit * dt)
                self._extra[joint] = now
            else:
                i = model.joint_index(joint)
                goal = min(max(target, model.lower[i]), model.upper[i])
                now = _toward(self._q[i], goal, model.velocity_limit[i] * dt)
                self._q[i] = now
            if now == goal:
                del self._jog[joint]
        for _ in range(self.steps):
            self._q = self.solver.step(self._q, dt / self.steps)

    def _chain_vector(self) -> np.ndarray:
        vector = np.full(len(self.chain.joints), np.nan)
        for k, i in self._slots:
            vector[k] = self._q[i]
        for k, joint in self._extra_slots:
            vector[k] = self._extra.get(joint, np.nan)
        return vector

    def _to_model(self, chain_angles: np.ndarray) -> np.ndarray:
        q = np.full(self.model.nq, np.nan)
        for k, i in self._slots:
            q[i] = chain_angles[k]
        self._extra_measured = {joint: float(chain_angles[k]) for k, joint in self._extra_slots}
        return q

    # ---- the snapshot -------------------------------------------------------------------

    def _faults(self, now: float) -> tuple[Fault, ...]:
        current: list[tuple[str, str]] = [(j, "not answering") for j in self.chain.missing]
        for joint, servo in self._servos.items():
            current += [(joint, error) for error in sorted(servo.errors)]
        if not self._estopped:
            sent = dict(zip(self.chain.joints, self._sent, strict=True))
            measured = dict(zip(self.model.joint_names, self._measured, strict=True))
            measured |= self._extra_measured
            for joint, angle in measured.items():
                far = np.isfinite(angle) and abs(angle - sent.get(joint, angle)) > self.stall_angle
                if far:
                    current.append((joint, "far from command"))
        since = {key: self._since.get(key, now) for key in current}
        self._since = since
        faults = []
        for (joint, what), start in since.items():
            if what == "far from command":
                if now - start >= self.stall_time:
                    faults.append(Fault(joint, "stalled", start))
            else:
                faults.append(Fault(joint, what, self.chain.missing.get(joint, start)))
        if self._bus_error is not None:
            faults.append(self._bus_error)
        return tuple(faults)

    def _snapshot(self, now: float) -> State:
        report = self.solver.report
        dragging = self.solver.dragging
        pose = self.solver.drag_target
        target = None if pose is None else frozen(pose[:3, 3])
        return State(
            time=now,
            tick=self._tick,
            commanded=frozen(self._q),
            measured=frozen(self._measured),
            extra_commanded=dict(self._extra),
            extra_measured=dict(self._extra_measured),
            dragging=dragging,
            drag_target=target,
            drag_error=report.drag_error,
            pins=tuple(self.solver.pins),
            pin_errors={link: err[0] for link, err in report.pin_errors.items()},
            priority=self.solver.priority,
            servos=dict(self._servos),
            faults=self._faults(now),
            timing=self._clock.timing(),
            torque=self._started and not self._estopped,
            estopped=self._estopped,
            homing=self._homing,
        )


def _toward(value: float, target: float, step: float) -> float:
    return target if abs(target - value) <= step else value + np.copysign(step, target - value)


def _sleep_until(clock: Callable[[], float], deadline: float, stop: threading.Event) -> None:
    """Wait until `deadline` (clock time): sleep most of it, spin the last half ms
    (Event.wait alone overshoots by up to a millisecond)."""
    remaining = deadline - clock()
    if remaining > 0.0005:
        stop.wait(remaining - 0.0005)
    while clock() < deadline and not stop.is_set():
        pass
