"""The control loop: commands in, the motion step, goals out, state published.

One tick (default 100 Hz):
    apply queued commands -> Motion.step on the commanded servo vector ->
    hw write_angles -> read_angles -> telemetry for a share of the servos ->
    State to subscribers.

Who owns what:
- puppet.control.motion.Motion: the targets and the pure step (drag, pins, jogs, home);
- puppet.control.joints.JointLayout: the servo vector and its mapping onto the model;
- puppet.control.faults.FaultTracker: what is wrong with which servo;
- puppet.control.torque.TorqueSwitch: torque on, the e-stop, and resume;
- Controller (here): the thread, bus I/O, the snapshot.

The motion step integrates the *commanded* vector; measured angles are for
display and fault detection only. UIs never touch the solver or the bus: they
post commands (checked at once, in their own thread) and read snapshots.

Torque: estop() cuts it from the calling thread at once, whatever the loop is
doing (even before the first tick, or during connect); the loop then reads
Torque Enable back and repeats the cut until every servo confirms it (a servo
that does not answer has not confirmed; a missing one is sent it every tick).
A resume() posted before an estop() is cancelled by it: the last one wins. A
joint released by hand is likewise read back until its servo says torque off;
until then it is not in state.by_hand, and state.faults says so.

The command restarts from the measured pose wherever hw says a servo's goals do
(ServoChain.pop_restarts: torque on, a servo back, a bounce), so that a stale
command never pulls a servo back to where it was before.
"""

from __future__ import annotations

import dataclasses
import gc
import logging
import os
import queue
import threading
import time
from collections import deque
from collections.abc import Callable

import numpy as np

import hw
import ik

from ..description import Puppet
from . import commands as cmd
from .auto_reboot import HARDWARE, AutoReboot
from .faults import FaultTracker
from .motion import Motion
from .state import Balance, ContactTracker, Fault, State, StyleView, TickClock, frozen
from .thermal import ThermalBudget
from .torque import TorqueSwitch

log = logging.getLogger("puppet")
Subscriber = Callable[[State], None]
ESTOP_ATTEMPTS = 3  # torque-off sync writes per tick until every servo confirms
NOT_RELEASED = "not released: torque still on"


_BLAS_LIMIT: list = []
KERNEL_WAIT_S = 8.0  # longest start() waits for the compiled IK step (s)


def single_blas_thread() -> None:
    """Limit BLAS (OpenBLAS, MKL) to one thread in this process, once.

    The IK's matrices have tens of rows: extra threads only spin and take the
    core the control loop needs, most of all on a busy machine."""
    if not _BLAS_LIMIT:
        from threadpoolctl import threadpool_limits

        _BLAS_LIMIT.append(threadpool_limits(1, user_api="blas"))


def freeze_loaded_objects() -> None:
    """Move every object alive now (numba, the model, the UI's libraries: about a
    million) out of the garbage collector's reach (`gc.freeze`).

    A full collection scanned them all, for many control periods at once with
    numba loaded. After this, a collection scans only what was made since,
    and the loop makes little that lives. Called on every start: what a session
    loaded since the last start is frozen too."""
    gc.collect()
    gc.freeze()


class Controller:
    """Drives `chain` so that `puppet` follows drags and holds pins (module docstring).

    home_speed: rad/s of a home() move; stall_angle (rad) and stall_time (s): a servo
    that stays further than stall_angle from its command for stall_time is "stalled".
    bus_grace (s): how long the threaded loop rides out failing bus transactions (a
    "bus" fault meanwhile) before it stops, torque-off, with the error in `.error`.
    read_every: ticks between position reads; state_every: ticks over which the whole
    chain's telemetry is read once; steps_per_tick: solver steps per tick.
    solver_options: ik.SolverOptions fields. realtime: the loop thread asks the OS for
    real-time scheduling (SCHED_FIFO; as root or with CAP_SYS_NICE), so that a busy
    machine (a software-rendering browser takes both cores) does not delay its ticks.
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
        realtime: bool = False,
        auto_reboot: bool = False,
    ) -> None:
        if not rate_hz > 0 or read_every < 1 or state_every < 1:
            raise ValueError("rate_hz must be > 0 and read_every, state_every >= 1")
        self.puppet, self.chain, self.clock = puppet, chain, clock
        self.model = puppet.model
        self.period = 1.0 / rate_hz
        self.read_every, self.state_every, self.bus_grace = read_every, state_every, bus_grace
        self.realtime = realtime
        self.motion = Motion(
            puppet, home_speed=home_speed, steps=steps_per_tick, solver_options=solver_options
        )
        self.layout = layout = self.motion.layout
        if tuple(chain.joints) != layout.joints:
            raise ValueError(f"the chain's joints {chain.joints} are not the puppet's servos")
        self.faults = FaultTracker(stall_angle, stall_time)
        self.solver = self.motion.solver
        self._commanded = layout.from_model(np.zeros(len(layout.joints)), puppet.reference)
        self._measured = np.full(len(layout.joints), np.nan)
        self._sent = np.full(len(layout.joints), np.nan)  # what hw sent at the last tick (rad)
        self._commands: queue.SimpleQueue[cmd.Command] = queue.SimpleQueue()
        self._subscribers: list[Subscriber] = []
        self._command_listeners: list[Callable[[float, cmd.Command], None]] = []
        self._lock = threading.RLock()  # one tick at a time
        self._torque = TorqueSwitch()  # estop, resume and torque-on, in order
        self._started = False
        self._servo_torque: dict[str, bool] = {}
        self._releasing: dict[str, float] = {}  # by hand, torque-off not confirmed: since
        self._servos: dict[str, hw.ServoState] = {}
        self._tick = 0
        self._clock = TickClock(self.period)
        self._contacts = ContactTracker()
        self._last_report = None  # the report the contacts were last taken from
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self.error: BaseException | None = None  # why the threaded loop stopped
        self._step_error: str | None = None
        self._bus_error: Fault | None = None
        self._state = State(clock(), 0, frozen(puppet.reference), frozen(self._measured_q()))
        self.auto_reboot: AutoReboot | None = None  # made at start(), once limits can be read
        self._wants_auto_reboot = auto_reboot
        self.notes: deque[str] = deque(maxlen=20)  # what it did on its own, for the UIs
        self.thermal = ThermalBudget({}, self.notes)  # its limits are read at start()
        self._user_by_hand: tuple[str, ...] = ()  # the joints the user released

    # ---- commands (any thread) --------------------------------------------------------

    def post(self, command: cmd.Command) -> None:
        """Queue a command for the next tick, after checking it (ValueError naming what
        is wrong): nothing that is accepted can fail in the loop."""
        if not isinstance(command, cmd.Command):
            raise TypeError(f"{command!r} is not a puppet command")
        try:
            self.motion.check(command)
        except (TypeError, AttributeError, IndexError) as error:  # a field of the wrong kind
            raise ValueError(f"{type(command).__name__}: {error}") from None
        command = cmd.plain(command)  # numpy fields as Python numbers: what a recording writes
        if isinstance(command, cmd.Resume) and command.estop is None:
            # Stamped now: an e-stop after this call cancels it, however it was posted.
            command = cmd.Resume(self._torque.estops)
        self._commands.put(command)

    def drag(self, link: str, position, orientation=None) -> None:
        """Drag `link` to `position` (world, m), with `orientation` (3x3) or free."""
        self.post(cmd.Drag.of(link, position, orientation))

    def release(self) -> None:
        self.post(cmd.Release())

    def pin(self, link: str, axes: str = "pose") -> None:
        """Pin `link` where it is, on `axes` (world frame; see commands.Pin)."""
        self.post(cmd.Pin(link, axes=axes))

    def unpin(self, link: str) -> None:
        self.post(cmd.Unpin(link))

    def set_joint(self, joint: str, angle: float) -> None:
        """Move one joint (IK or direct) to `angle` (rad) at its speed limit; state.jog
        tells whether it got there."""
        self.post(cmd.SetJoint(joint, float(angle)))

    def set_style(self, on: bool, weight: float | None = None) -> None:
        """Use the puppet's style (on) or its reference posture (off), at `weight` if
        given (puppet.SetStyle)."""
        self.post(cmd.SetStyle(bool(on), weight))

    def set_priority(self, mode: str) -> None:
        self.post(cmd.SetPriority(mode))

    def home(self) -> None:
        self.post(cmd.Home())

    def play(self, trajectory, speed: float = 1.0, loop: bool = False, clock=None) -> None:
        """Follow a puppet.control.trajectory.Trajectory (see commands.Play), clocked by `clock`
        (s) if given; state.playback tells how far it is."""
        self.post(cmd.Play(trajectory, float(speed), bool(loop), clock))

    def hold(self) -> None:
        """Stop whatever moves; the pose holds, torque on."""
        self.post(cmd.Hold())

    def by_hand(self, joints) -> None:
        """Release `joints` to be moved by hand (torque off); by_hand(()) takes them back."""
        self.post(cmd.ByHand(tuple(joints)))

    def resume(self) -> None:
        """After estop(): start again from the measured pose, torque on (next tick)."""
        self.post(cmd.Resume(self._torque.estops))

    def estop(self) -> None:
        """Torque off now, from the calling thread; no motion until resume()."""
        self._torque.estop(self.chain)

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

    def on_command(self, callback: Callable[[float, cmd.Command], None]) -> Callable[[], None]:
        """Call `callback(time, command)` for each command as a tick takes it (from the
        loop's thread, before that tick's state; time on the controller clock, s);
        returns an unsubscribe function. A callback that raises is logged and kept."""
        self._command_listeners.append(callback)
        return lambda: self._command_listeners.remove(callback)

    def start(self) -> None:
        """Connect (idempotent), start from the measured pose, run the loop in a thread."""
        with self._lock:
            self.error = None
            self._startup()
            if self.running:
                return
            self._stop.clear()
            single_blas_thread()
            # Let numba load the compiled IK step (1-3 s, holding the GIL) before the loop
            # runs, not during its first seconds (a 100 Hz recording came out at 45 Hz).
            # A first run on a machine compiles instead (15-25 s, in child processes):
            # the loop then starts at once on the numpy step and switches when it is ready.
            ik.kernel_ready(timeout=KERNEL_WAIT_S, or_compiling=True)
            freeze_loaded_objects()
            self._thread = threading.Thread(target=self._run, name="puppet-loop", daemon=True)
            self._thread.start()

    def stop(self, torque_off: bool = True) -> None:
        """End the loop and join the thread; every servo torque-off, unless `torque_off`
        is False: then they hold their last goal, torque on (a playback that must not
        let the puppet slump), except those released by hand."""
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join()
        with self._lock:
            if self._started and torque_off:
                self._torque_off()

    def _torque_off(self) -> None:
        """Torque off and forget the start: a later start() or tick() measures the pose
        and turns torque on again."""
        with self._torque.lock:
            self._torque.on = self._started = False
            try:
                self.chain.emergency_stop()
            except hw.BusError as error:
                log.error("could not turn torque off: %s", error)

    def _run(self) -> None:
        if self.realtime:
            _ask_for_realtime()
        deadline = None  # the schedule starts when the first tick ends (see _wait)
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
                except Exception as error:  # a bug: report it and keep the loop going
                    self._report(error, "tick failed")
                deadline = self._wait(deadline)
        except BaseException as error:  # the loop must never end with torque on
            self.error = error
            log.error("control loop stopped: %s", error)
            log.debug("control loop stopped", exc_info=error)
            self._torque_off()

    def _wait(self, deadline: float | None) -> float:
        """Sleep until the next tick is due; its start (clock time, s). The first tick
        of a start() pays one-time costs (the compiled step's first call, the bus's
        first packets), which may be more than a period. No period
        has begun for it to overrun, so the schedule starts when it ends."""
        if deadline is None:
            deadline = self.clock()
        deadline += self.period
        late = self.clock() - deadline
        if late > 0:
            self._clock.overruns += 1
            return deadline + late  # start again from now rather than catch up in a burst
        _sleep_until(self.clock, deadline, self._stop)
        return deadline

    def _startup(self) -> None:
        if self._started:
            return
        self.chain.connect()
        limits = self._temperature_limits()
        self.thermal.limits = limits
        if self._wants_auto_reboot and self.auto_reboot is None:
            self.auto_reboot = AutoReboot(limits, self.notes)
        self._commanded = self._from_measured(self._commanded)
        self.motion.restart()
        with self._torque.lock:
            if not self._torque.estopped:
                self._torque_up()
        self._started = True

    def _temperature_limits(self) -> dict[str, float]:
        """Each servo's Temperature Limit (°C) as it reads it (the item's, where known)."""
        limits = {}
        for joint in self.chain.joints:
            spec = self.chain.spec(joint)
            if "temperature_limit" in spec.servo.items and joint not in self.chain.missing:
                value = self.chain.read_item(joint, "temperature_limit")
                if value is not None:
                    limits[joint] = float(value)
        return limits

    def _torque_up(self) -> None:
        """Torque on (the torque lock held) and read it back."""
        self.chain.torque(True)
        self._restart_from_measured()
        self._read_torque()
        self._torque.on = True

    def _restart_from_measured(self) -> None:
        """The command of every joint whose goals hw restarted from a measurement."""
        for joint, angle in self.chain.pop_restarts().items():
            self._commanded[self.layout.slot(joint)] = angle

    def _read_torque(self, joints=None) -> None:
        """Torque Enable read back, into the telemetry too: the servos whose state was
        read while torque was off would otherwise report it off (a "torque off" fault)
        until their turn to be read comes round."""
        fresh = self.chain.read_torque(joints)
        if joints is None:
            self._servo_torque = fresh
        else:
            self._servo_torque.update(fresh)
        for joint, on in fresh.items():
            if joint in self._servos:
                self._servos[joint] = dataclasses.replace(self._servos[joint], torque=on)

    def _from_measured(self, fallback: np.ndarray) -> np.ndarray:
        """The measured servo vector, `fallback` where a servo does not answer. Out of
        range angles are kept: limit_step brings them back at the joint's speed."""
        self._measured = self.chain.read_angles()
        return np.where(np.isfinite(self._measured), self._measured, fallback)

    def _resume(self, command: cmd.Resume) -> None:
        with self._torque.lock:
            if not self._torque.may_resume(command.estop):
                return
            self._commanded = self._from_measured(self._commanded)
            self.motion.restart()  # by hand ends (a joint still cooling is let go of again)
            self._user_by_hand = ()
            self._releasing.clear()
            self._torque_up()
            self._torque.estopped = False

    def tick(self) -> State:
        """One tick, synchronously (the loop calls it; tests and soaks may too)."""
        with self._lock:
            self._startup()
            now = self.clock()
            self._clock.record(now)
            self._apply_commands(now)
            if not self._torque.estopped:
                if self.thermal.limits:
                    self._keep_cool(now)
                self._move()
                self._sent = self.chain.write_angles(self._commanded)
            if self._tick % self.read_every == 0:
                self._measured = self.chain.read_angles()
            self._read_some_states()
            if self._torque.estopped:
                self._confirm_estop()
            elif self._releasing:
                self._confirm_released()
            if self.auto_reboot is not None and self._torque.driving:
                self._auto_reboot(now)
            self._restart_from_measured()
            state = self._snapshot(now)
            self._state = state
            self._tick += 1
        for callback in list(self._subscribers):
            try:
                callback(state)
            except Exception:  # a UI bug must not stop the puppet
                log.exception("state subscriber failed")
        return state

    def _auto_reboot(self, now: float) -> None:
        """Reboot the servos AutoReboot says are due (their faults from the last tick);
        the chain sets each up again at its present angle (pop_restarts)."""
        faults = self._state.faults
        due = self.auto_reboot.due(now, faults, self._servos)
        if not due:
            return
        what = {f.joint: f.what for f in faults if f.joint in due and f.what in HARDWARE}
        done = []
        for joint in due:
            try:
                self.chain.reboot([joint])
                done.append(joint)
            except (hw.BusError, hw.ServoError) as error:
                self.auto_reboot.failed(joint, error)
        self.auto_reboot.done(now, done, what)
        self.faults.forget(done)
        self._servos.update(self.chain.read_state(done))  # not the errors read before it

    def _apply_commands(self, now: float) -> None:
        while not self._commands.empty():
            command = self._commands.get_nowait()
            self._step_error = None
            for callback in list(self._command_listeners):
                try:
                    callback(now, command)
                except Exception:  # a recorder bug must not stop the puppet
                    log.exception("command listener failed")
            if isinstance(command, cmd.Resume):
                self._resume(command)
            elif isinstance(command, cmd.ByHand):
                self._user_by_hand = tuple(command.joints)
                self._by_hand(self._released())
            else:
                self.motion.apply(command)

    def _released(self) -> tuple[str, ...]:
        """The joints torque-off on purpose: the user's by hand, and the hot ones cooling."""
        cooling = tuple(j for j in self.thermal.cooling if j not in self._user_by_hand)
        return self._user_by_hand + cooling

    def _keep_cool(self, now: float) -> None:
        """The thermal budget at the latest temperatures: hot joints slowed, a joint near
        its limit released to cool, and taken back once cool (puppet.control.thermal)."""
        temperatures = {j: s.temperature for j, s in self._servos.items()}
        scales = self.thermal.update(temperatures, now)
        if scales:
            scale = np.ones(len(self.layout.joints))
            for joint, share in scales.items():
                scale[self.layout.slot(joint)] = share
            self.motion.speed_scale = scale
        else:
            self.motion.speed_scale = None
        released = self._released()
        if set(released) != set(self.motion.by_hand):
            self._by_hand(released)

    def _by_hand(self, joints: tuple[str, ...]) -> None:
        """Torque off the newly released servos and on again those taken back; nothing
        while estopped (resume ends by-hand)."""
        with self._torque.lock:
            if self._torque.estopped:
                return
            released, kept = set(joints), set(self.motion.by_hand)
            back = [j for j in self.motion.by_hand if j not in released]
            if back:  # they rejoin where the hand left them: no jump (pop_restarts)
                for joint in back:
                    self._releasing.pop(joint, None)
                self.chain.torque(True, back)
                self._restart_from_measured()
                self._read_torque(back)
            off = [j for j in joints if j not in kept]
            if off:
                self.chain.torque(False, off)
                now = self.clock()
                self._releasing.update((joint, now) for joint in off)
            self.motion.apply(cmd.ByHand(joints))

    def _confirm_released(self) -> None:
        """Read Torque Enable of the joints released by hand back; cut again where a
        servo still says on or did not answer."""
        fresh = self.chain.read_torque(list(self._releasing))
        self._servo_torque.update(fresh)
        for joint in [j for j in self._releasing if fresh.get(j) is False]:
            del self._releasing[joint]
        if self._releasing:
            with self._torque.lock:
                if not self._torque.estopped:
                    self.chain.torque(False, list(self._releasing))

    def _move(self) -> None:
        """The motion step; if it fails, the pose holds and the state says why."""
        try:
            self._commanded = self.motion.step(self._commanded, self.period, self._measured)
        except Exception as error:  # a bug must not drop the puppet: hold, report, go on
            self._report(error, "motion step failed, holding the pose")

    def _report(self, error: Exception, what: str) -> None:
        """Log an unexpected error once (until it changes) and put it in the state."""
        message = f"{type(error).__name__}: {error}"
        if message != self._step_error:
            log.error("%s: %s", what, message)
            log.debug(what, exc_info=error)
        self._step_error = message

    def _confirm_estop(self) -> None:
        """Read Torque Enable back; cut again until every servo that is not missing says
        off (one that did not answer has not), and once a tick while one is missing."""
        unsure: list[str] = []
        for _ in range(ESTOP_ATTEMPTS):
            self._servo_torque = torque = self.chain.read_torque()
            missing = self.chain.missing
            unsure = [j for j in self.chain.joints if j not in missing and torque.get(j, True)]
            if not unsure and not missing:
                return
            with self._torque.lock:
                if self._torque.estopped:
                    self.chain.emergency_stop()
            if not unsure:
                return
        log.error("emergency stop: %s not confirmed torque off", ", ".join(unsure))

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
                    self._servo_torque[joint] = fresh[joint].torque
                else:
                    self._servos.pop(joint, None)

    # ---- the snapshot -------------------------------------------------------------------

    def _measured_q(self) -> np.ndarray:
        q = np.full(self.model.nq, np.nan)
        q[self.layout.ik_coords] = self._measured[self.layout.ik_slots]
        return q

    def _balance_view(self) -> Balance | None:
        """Balance at the commanded pose, while the solver keeps it."""
        if self.solver.support is None:
            return None
        polygon, com, margin = self.solver.balance_view(self.layout.to_model(self._commanded))
        return Balance(frozen(polygon), frozen(com), margin)

    def _snapshot(self, now: float) -> State:
        motion, solver, layout = self.motion, self.solver, self.layout
        report = solver.report
        held = report.contacts if report is not self._last_report else ()
        self._last_report = report  # a report seen again is no new step: nothing held
        pose = solver.drag_target
        driving = self._torque.driving
        joints = layout.joints
        faults = self.faults.update(
            now,
            self.chain,
            self._servos,
            dict(zip(joints, self._sent, strict=True)),
            dict(zip(joints, self._measured, strict=True)),
            driving,
            motion.by_hand,
        )
        if self._bus_error is not None:
            faults += (self._bus_error,)
        faults += tuple(Fault(j, NOT_RELEASED, t) for j, t in self._releasing.items())
        faults += tuple(
            Fault(j, f"cooling: torque off at {t:.0f} C", since)
            for j, (t, since) in self.thermal.cooling.items()
        )
        return State(
            time=now,
            tick=self._tick,
            commanded=frozen(layout.to_model(self._commanded)),
            measured=frozen(self._measured_q()),
            direct_commanded=layout.direct(self._commanded),
            direct_measured=layout.direct(self._measured),
            dragging=solver.dragging,
            drag_target=None if pose is None else frozen(pose[:3, 3]),
            drag_error=report.drag_error,
            pins=motion.pins,
            pin_axes=motion.pin_axes,
            balance=self._balance_view(),
            style=_style_view(solver.style_point),
            pin_errors={link: err[0] for link, err in report.pin_errors.items()},
            priority=solver.priority,
            servos=dict(self._servos),
            faults=faults,
            timing=self._clock.timing(),
            torque=driving and any(self._servo_torque.get(j, False) for j in joints),
            estopped=self._torque.estopped,
            homing=motion.homing,
            jog=motion.jog,
            error=self._step_error,
            playback=motion.playback,
            by_hand=tuple(
                j for j in motion.by_hand if j not in self._releasing and j in self._user_by_hand
            ),
            contacts=self._contacts.update(now, held),
            notes=tuple(self.notes),
        )


def _style_view(point) -> StyleView | None:
    """The state's view of the solver's style_point ((x, -L) or None)."""
    if point is None:
        return None
    return StyleView(tuple(float(v) for v in point[0]), float(point[1]))


def _ask_for_realtime(priority: int = 20) -> None:
    """SCHED_FIFO for the calling thread, if the OS allows it (the kernel's RT throttling
    still leaves other threads 5 % of each core)."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (AttributeError, OSError) as error:  # not Linux, or not allowed
        log.info("no real-time scheduling for the control loop: %s", error)


def _sleep_until(clock: Callable[[], float], deadline: float, stop: threading.Event) -> None:
    """Wait until `deadline` (clock time): sleep most of it, spin the last half ms
    (Event.wait alone overshoots by up to a millisecond)."""
    remaining = deadline - clock()
    if remaining > 0.0005:
        stop.wait(remaining - 0.0005)
    while clock() < deadline and not stop.is_set():
        pass
