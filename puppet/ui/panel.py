"""The web UI's panel: controls that post commands, and live telemetry.

Controls: the selected link, pin / unpin (button and hotkey P), drag
orientation, priority, torque, e-stop, resume, home, a slider per servo joint
(IK joints jog through the solver; direct joints move as they are), and the
Studio's: record (button and hotkey R), save a keyframe, go to one, by hand.
Telemetry, refreshed a few times a second: tick rate and jitter, the selected
link's target and position, drag and pin errors, the link pairs that the
self-collision guard holds apart (with their distances), and per servo
temperature, load, voltage and faults.

A slider follows the commanded angle, except for a second after the user last
moved it, so that the browser and the state never fight over it.
"""

from __future__ import annotations

import math
import time
from collections import deque
from typing import TYPE_CHECKING

import numpy as np
from viser import uplot

import ik

from ..control import commands as cmd
from ..control.faults import remedy
from ..control.state import State, contact_text
from ..performance.studio import PIN_AXES, pin_text

if TYPE_CHECKING:
    from .web import WebTeleop

HANDS_OFF_S = 1.0  # how long a slider or box the user changed is left alone
TORQUE, PRIORITY, BY_HAND = "<torque>", "<priority>", "<by hand>"  # beside joints in _touched


class Panel:
    """The GUI controls of one WebTeleop (module docstring)."""

    def __init__(self, ui: WebTeleop) -> None:
        self.ui = ui
        gui = ui.server.gui
        controller = ui.controller
        model = controller.model
        links = list(model.link_names)
        self._link = gui.add_dropdown("Link", links, initial_value=ui.selected)
        self._link.on_update(lambda e: e.client and ui.select(self._link.value))
        self._pin_axes = gui.add_dropdown("Pin axes", PIN_AXES, initial_value=PIN_AXES[0])
        self._pin_axes.on_update(lambda e: e.client and ui.repin(self._pin_axes.value))
        pin = gui.add_button("Pin / unpin  (P)")
        pin.on_click(lambda _: ui.toggle_pin())
        gui.add_command("Pin or unpin the selected link", hotkey="P").on_trigger(
            lambda _: ui.toggle_pin()
        )
        self._orientation = gui.add_checkbox("Drag orientation", False)
        self._priority = gui.add_dropdown(
            "Priority", ik.solver.PRIORITIES, initial_value=controller.solver.priority
        )
        self._priority.on_update(lambda e: e.client and self._set_priority())
        self._torque = gui.add_checkbox("Torque", True)
        self._torque.on_update(lambda e: e.client and self._set_torque(self._torque.value))
        estop = gui.add_button("E-STOP", color="red")
        estop.on_click(lambda _: controller.estop())
        gui.add_button("Resume").on_click(lambda _: controller.resume())
        gui.add_button("Home").on_click(lambda _: ui.post(cmd.Home()))
        gui.add_button("Release drag").on_click(lambda _: ui.post(cmd.Release()))
        self._message = gui.add_markdown("")
        self._until = None  # (test of a State, message) that ends the message shown
        self._telemetry = gui.add_markdown("")
        self._sliders = {}
        self._touched: dict[str, float] = {}
        with gui.add_folder("Joints", expand_by_default=False):
            layout = controller.layout
            for k, joint in enumerate(layout.joints):
                slider = gui.add_slider(
                    joint,
                    min=float(layout.lower[k]),
                    max=float(layout.upper[k]),
                    step=0.01,
                    initial_value=float(min(max(0.0, layout.lower[k]), layout.upper[k])),
                )
                slider.on_update(lambda e, joint=joint: e.client and self._jog(joint))
                self._sliders[joint] = slider
        self._studio_controls(gui)
        if controller.motion.style is not None:
            self._style_controls(gui)
        with gui.add_folder("Servos", expand_by_default=False):
            self._servos = gui.add_markdown("")
            self.temperatures = TemperaturePlot(gui, controller.layout.joints)

    def _studio_controls(self, gui) -> None:
        """Record (button and hotkey R), keyframes (save, go to), by hand (toggle)."""
        studio = self.ui.studio
        with gui.add_folder("Record, keyframes, by hand", expand_by_default=True):
            self._record = gui.add_button("Record  (R)")
            self._record.on_click(lambda _: self._toggle_record())
            gui.add_command("Start or stop recording", hotkey="R").on_trigger(
                lambda _: self._toggle_record()
            )
            self._key_name = gui.add_text("Keyframe name", initial_value="")
            gui.add_button("Save keyframe").on_click(lambda _: self._save_keyframe())
            names = studio.keyframe_names() or ["(none yet)"]
            self._keyframes = gui.add_dropdown("Keyframe", names, initial_value=names[0])
            gui.add_button("Go to keyframe").on_click(lambda _: self._go_to())
            self._by_hand = gui.add_checkbox("By hand", False)
            self._by_hand.on_update(lambda e: e.client and self._toggle_by_hand())
            self._by_hand_joints = gui.add_text(
                "By-hand joints", initial_value=",".join(studio.by_hand_joints)
            )

    def _style_controls(self, gui) -> None:
        """Style on / off and its weight (log10), beside the latent map in the scene."""
        controller = self.ui.controller
        with gui.add_folder("Style-based IK", expand_by_default=True):
            self.style_on = gui.add_checkbox("Style", True)
            weight = math.log10(controller.solver.style_weight)
            self.style_weight = gui.add_slider(
                "Style weight (log10)", min=-5.0, max=0.0, step=0.1, initial_value=weight
            )

            def update(event) -> None:
                if event.client:
                    controller.set_style(self.style_on.value, 10.0**self.style_weight.value)

            self.style_on.on_update(update)
            self.style_weight.on_update(update)
            gui.add_markdown("Click the square on the floor: the pose the style has there.")

    def _go_to(self) -> None:
        """Go to the chosen keyframe; the panel says so until the move has ended."""
        name = self._keyframes.value
        message = self.ui.studio.go_to(name)
        if not message.startswith("going to"):
            self.say(message)
            return
        # The command takes effect at the next tick; a tick later the move is on or over.
        started = self.ui.controller.state.tick + 2
        self.say(
            message,
            until=lambda s: s.tick >= started and (s.playback is None or not s.playback.active),
            then=f"at keyframe {name!r}",
        )

    def _toggle_record(self) -> None:
        self.say(self.ui.studio.record())
        self._record.label = "Stop recording  (R)" if self.ui.studio.recording else "Record  (R)"

    def _save_keyframe(self) -> None:
        studio = self.ui.studio
        self.say(studio.save_keyframe(self._key_name.value.strip() or None))
        names = studio.keyframe_names()
        if names:
            self._keyframes.options = names
            self._keyframes.value = names[-1]

    def _toggle_by_hand(self) -> None:
        self._touched[BY_HAND] = time.monotonic()
        studio = self.ui.studio
        joints = tuple(j.strip() for j in self._by_hand_joints.value.split(",") if j.strip())
        for joint in joints:
            if joint not in self.ui.controller.layout.joints:
                self.say(f"by hand: no servo joint {joint!r}")
                self._by_hand.value = False
                return
        studio.by_hand_joints = joints
        if bool(self._by_hand.value) != studio.by_hand:
            self.say(studio.toggle_by_hand(self.ui.selected))

    @property
    def orientation(self) -> bool:
        return bool(self._orientation.value)

    @property
    def pin_axes(self) -> str:
        """The axes the Pin button pins on (world frame)."""
        return str(self._pin_axes.value)

    def selected(self, link: str) -> None:
        if self._link.value != link:
            self._link.value = link
        held = self.ui.controller.state.pin_axes.get(link)  # a pinned link shows its axes
        if held in PIN_AXES and self._pin_axes.value != held:
            self._pin_axes.value = held

    @property
    def message(self) -> str:
        """What the panel's message line says now."""
        return self._message.content

    @property
    def telemetry_text(self) -> str:
        """The telemetry block as shown (Markdown)."""
        return self._telemetry.content

    def say(self, message: str, until=None, then: str = "") -> None:
        """Show `message`; with `until` (a test of a State), until a shown state passes it,
        and then `then`."""
        self._message.content = message
        self._until = None if until is None else (until, then)

    def _set_priority(self) -> None:
        self._touched[PRIORITY] = time.monotonic()
        self.ui.post(cmd.SetPriority(self._priority.value))

    def _set_torque(self, on: bool) -> None:
        self._touched[TORQUE] = time.monotonic()
        if on:
            self.ui.controller.resume()
        else:
            self.ui.controller.estop()

    def _jog(self, joint: str) -> None:
        self._touched[joint] = time.monotonic()
        self.ui.post(cmd.SetJoint(joint, float(self._sliders[joint].value)))

    def _mirror(self, control, key: str, value: object, now: float) -> None:
        """Show the state's `value` on `control`, unless the user changed it within
        HANDS_OFF_S: their command may not have reached the state yet, and the
        old value put back would undo their click (and a second click then
        lands on a box that shows the opposite of the state)."""
        if control.value != value and now - self._touched.get(key, -math.inf) > HANDS_OFF_S:
            control.value = value

    def show(self, state: State) -> None:
        """Refresh the telemetry and the controls that mirror the state."""
        now = time.monotonic()
        self._mirror(self._torque, TORQUE, state.torque, now)
        self._mirror(self._priority, PRIORITY, state.priority, now)
        self._mirror(self._by_hand, BY_HAND, bool(state.by_hand), now)
        vector = self.ui.controller.layout.from_model(
            list(state.direct_commanded.get(j, 0.0) for j in self.ui.controller.layout.joints),
            state.commanded,
        )
        for k, (joint, slider) in enumerate(self._sliders.items()):
            if now - self._touched.get(joint, -math.inf) > HANDS_OFF_S:
                value = round(float(vector[k]), 2)
                if abs(slider.value - value) >= 0.01:
                    slider.value = min(max(value, slider.min), slider.max)
        if self._until is not None and self._until[0](state):
            self.say(self._until[1])
        self._telemetry.content = telemetry(self.ui, state)
        self._servos.content = servo_table(state)
        self.temperatures.show(state)


class TemperaturePlot:
    """Every servo's temperature (°C) over the last HISTORY_S, a line each (uPlot),
    redrawn once a second."""

    HISTORY_S, EVERY_S = 120.0, 1.0

    def __init__(self, gui, joints: tuple[str, ...]) -> None:
        self.joints = joints
        self.samples: deque[tuple[float, list[float]]] = deque()
        self._drawn = -math.inf
        series = [uplot.Series(label="s")] + [uplot.Series(label=j) for j in joints]
        empty = tuple(np.zeros(2) for _ in range(len(joints) + 1))
        self.handle = gui.add_uplot(empty, tuple(series), title="temperature (C)", aspect=1.6)

    def show(self, state: State) -> None:
        now = state.time
        temps = [
            state.servos[j].temperature if j in state.servos else math.nan for j in self.joints
        ]
        self.samples.append((now, temps))
        while self.samples and self.samples[0][0] < now - self.HISTORY_S:
            self.samples.popleft()
        if now - self._drawn < self.EVERY_S or len(self.samples) < 2:
            return
        self._drawn = now
        times = np.array([t - now for t, _ in self.samples])
        values = np.array([v for _, v in self.samples]).T
        self.handle.data = (times, *values)


def telemetry(ui: WebTeleop, state: State) -> str:
    """The panel's live numbers, as Markdown."""
    timing = state.timing
    rate = 1.0 / timing.period if timing.period > 0 else math.nan
    link = ui.selected
    here = ui.model.link_pose(state.commanded, link)[:3, 3]
    measured_q = state.measured
    lines = [
        f"**{rate:.1f} Hz**, jitter p99 {1000 * timing.jitter:.2f} ms, {timing.overruns} overruns",
        f"torque **{'on' if state.torque else 'OFF'}**"
        + (" · **E-STOP**" if state.estopped else "")
        + (" · homing" if state.homing else ""),
        f"**{link}** at {_xyz(here)} m",
    ]
    if all(map(math.isfinite, measured_q)):
        lines.append(f"measured {_xyz(ui.model.link_pose(measured_q, link)[:3, 3])} m")
    if state.dragging is not None and state.drag_target is not None:
        # While stopped the solver does not step: its last error is not the distance.
        at = ui.model.link_pose(state.commanded, state.dragging)[:3, 3]
        error = np.linalg.norm(np.asarray(state.drag_target) - at)
        lines.append(
            f"dragging {state.dragging} to {_xyz(state.drag_target)} m, "
            f"error {1000 * error:.1f} mm" + (" (stopped)" if state.estopped else "")
        )
    if state.pins:
        errors = ", ".join(pin_text(state, p) for p in state.pins)
        lines.append(f"pins: {errors}")
    if state.balance is not None:
        lines.append(f"CoM margin {1000 * state.balance.margin:.1f} mm")
    if state.contacts:
        lines.append(f"**contact:** {contact_text(state.contacts)}")
    if ui.studio.recording is not None:
        lines.append(f"**{ui.studio.recording_status()}**")
    if state.by_hand:
        lines.append(f"**by hand:** {', '.join(state.by_hand)} (torque off)")
    if state.playback is not None and state.playback.active:
        play = state.playback
        lines.append(f"{play.phase} {play.time:.2f} / {play.duration:.2f} s")
    if state.jog is not None:
        jog = state.jog
        how = "reached" if jog.reached else "blocked" if jog.blocked else "moving"
        lines.append(f"jog {jog.joint} → {jog.target:.3f} rad: {how}")
    if state.error:
        lines.append(f"**error:** {state.error}")
    if state.notes:
        lines.append(f"**auto-reboot:** {state.notes[-1]}")
    for fault in state.faults:
        todo = remedy(fault.what)
        lines.append(f"**fault:** {fault.joint}: {fault.what}" + (f" — {todo}" if todo else ""))
    return "  \n".join(lines)


def servo_table(state: State) -> str:
    """Per servo: temperature, load, voltage and faults, as a Markdown table."""
    faults: dict[str, list[str]] = {}
    for fault in state.faults:
        faults.setdefault(fault.joint, []).append(fault.what)
    rows = ["| joint | °C | load | V | faults |", "|---|---|---|---|---|"]
    for joint, servo in state.servos.items():
        rows.append(
            f"| {joint} | {servo.temperature:.0f} | {100 * servo.load:+.0f} % | "
            f"{servo.voltage:.1f} | {', '.join(faults.get(joint, [])) or '-'} |"
        )
    return "\n".join(rows)


def _xyz(p) -> str:
    return "(" + ", ".join(f"{float(v):+.3f}" for v in p) + ")"
