"""`puppet teleop`'s keyboard UI through a real pty: keys in, state and screen out."""

from __future__ import annotations

import contextlib
import os
import pty
import re
import select
import subprocess
import sys
import termios
import threading
import time

import numpy as np
import pytest

import puppet
from puppet.performance.keyframes import KeyframeStore
from puppet.performance.recording import read_recording
from puppet.performance.studio import Studio
from puppet.ui.keyboard import KeyboardTeleop

from .browser import free_port, wait_for


def read_screen(fd: int, seconds: float = 0.3) -> str:
    """What the UI drew on the pty in the next `seconds`."""
    out = b""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        ready, _, _ = select.select([fd], [], [], 0.05)
        if ready:
            try:
                out += os.read(fd, 65536)
            except OSError:
                break
    return out.decode("utf-8", "replace")


def last_status(screen: str) -> str:
    """The last redraw of the status area."""
    return screen.rsplit("\x1b[H", 1)[-1]


@contextlib.contextmanager
def keyboard_session(name: str, tmp_path):
    """A KeyboardTeleop on puppet `name` over the simulated bus, in a real pty:
    (ui, controller, bus, master, thread); the terminal is checked restored after."""
    description = puppet.load(name)
    chain, bus = puppet.open_chain(description, "sim")
    controller = puppet.Controller(description, chain)
    controller.start()
    master, slave = pty.openpty()
    before = termios.tcgetattr(slave)
    out = os.fdopen(os.dup(slave), "w")
    studio = Studio(controller, record_to=tmp_path / "take.csv", keyframes=tmp_path / "k.toml")
    ui = KeyboardTeleop(controller, slave, out, studio=studio)
    thread = threading.Thread(target=ui.run)
    thread.start()
    read_screen(master)
    try:
        yield ui, controller, bus, master, thread
    finally:
        if thread.is_alive():
            os.write(master, b"q")
            thread.join(5)
        assert termios.tcgetattr(slave) == before  # restored, whatever the test did
        controller.stop()
        chain.close()
        out.close()
        os.close(master)
        os.close(slave)


@pytest.fixture
def keyboard(tmp_path):
    with keyboard_session("marionette", tmp_path) as session:
        yield session


def test_tab_selects_the_next_link_and_digits_pick_one(keyboard):
    ui, _, _, master, _ = keyboard
    first = ui.selected
    os.write(master, b"\t")
    screen = last_status(read_screen(master))
    assert ui.selected != first and ui.selected in screen
    os.write(master, b"\x1b[Z")  # Shift-Tab, an escape sequence
    read_screen(master)
    assert ui.selected == first
    os.write(master, b"2")
    read_screen(master)
    assert ui.selected == ui.links[1]


def test_a_move_key_moves_the_target_by_the_step_and_plus_doubles_it(keyboard):
    ui, controller, _, master, _ = keyboard
    link = ui.selected
    start = controller.model.link_pose(controller.state.commanded, link)[:3, 3]
    os.write(master, b"i")  # +x
    state = wait_for(lambda: controller.state.dragging == link and controller.state)
    assert np.asarray(state.drag_target) == pytest.approx(start + [ui.step, 0, 0], abs=1e-9)
    os.write(master, b"+t")  # double the step, then +z
    read_screen(master)
    expected = start + [ui.step / 2, 0, ui.step]
    wait_for(lambda: np.allclose(controller.state.drag_target, expected, atol=1e-9))
    # A read can end inside a redraw (a CI run caught the status without its step
    # line): the status is read until one shows the step, within 10 s.
    shown, screen = f"step {1000 * ui.step:.1f} mm", ""
    deadline = time.monotonic() + 10
    while shown not in screen and time.monotonic() < deadline:
        screen = last_status(read_screen(master, 0.5))
    assert shown in screen and "target" in screen, screen


def test_p_toggles_a_pin_and_space_cuts_torque(keyboard):
    ui, controller, bus, master, _ = keyboard
    link = ui.selected
    os.write(master, b"p")
    wait_for(lambda: link in controller.state.pins, what="pinned")
    assert link in last_status(read_screen(master)).split("pins:")[1]
    os.write(master, b"p")
    wait_for(lambda: link not in controller.state.pins, what="unpinned")
    os.write(master, b" ")
    wait_for(lambda: all(s.control_table["torque_enable"].value == 0 for s in bus.servos))
    assert "E-STOP" in last_status(read_screen(master))
    os.write(master, b"r")
    wait_for(lambda: controller.state.torque, what="resumed")


def test_a_pins_the_link_on_the_next_axes_and_the_status_says_which(keyboard):
    ui, controller, _, master, _ = keyboard
    link = ui.selected
    for axes in ("pose", "position", "z", "xy", "orientation", "pose"):
        os.write(master, b"a")
        wait_for(lambda a=axes: controller.state.pin_axes.get(link) == a, what=f"on {axes}")
        assert link in controller.state.pins
    for axes in ("position", "z"):  # one press at a time, as a hand presses them
        os.write(master, b"a")
        wait_for(lambda a=axes: controller.state.pin_axes.get(link) == a, what=f"on {axes}")
    shown, screen, deadline = f"{link} (z)", "", time.monotonic() + 10
    while shown not in screen and time.monotonic() < deadline:
        screen = last_status(read_screen(master, 0.5))
    assert shown in screen.split("pins:")[1], screen


def test_a_hand_driven_into_its_shin_shows_the_contact_and_blocked(keyboard):
    """Keys drive the left hand 40 mm back, 60 mm right and 80 mm down, into its
    shin: the guard holds it off, and the status area says which pair and that the
    selected link is blocked (in bold magenta)."""
    ui, controller, _, master, _ = keyboard
    os.write(master, b"\t" * ((ui.links.index("l_hand") - ui.index) % len(ui.links)))
    read_screen(master)
    assert ui.selected == "l_hand"
    os.write(master, b"+" + b"," * 4 + b"l" * 6 + b"b" * 8)  # 10 mm steps
    wait_for(lambda: controller.state.contacts, what="a contact")
    # On its way down the hand may brush its thigh and the pelvis first (a busy machine
    # lets the pose lag the keys): the status is judged once it shows the shin.
    screens, contacts = "", ""
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        screens = last_status(read_screen(master, 0.5))
        if "BLOCKED" in screens and "contacts:" in screens:
            contacts = screens.split("contacts:")[1].splitlines()[0]
            if "l_palm–l_shin" in contacts:
                break
    assert re.search(r"l_palm–l_shin \d+\.\d mm", contacts), contacts
    assert "\x1b[1;35mBLOCKED by contact" in screens
    palm = controller.model.self_collision(home=controller.puppet.home)
    kin = controller.model.kinematics(controller.state.commanded)
    assert min((c.distance for c in palm.near(kin, 0.0)), default=0.0) > -1e-3


def test_q_quits_and_restores_the_terminal(keyboard):
    _, _, _, master, thread = keyboard
    os.write(master, b"q")
    thread.join(5)
    assert not thread.is_alive()  # the fixture compares termios before and after


@pytest.mark.parametrize(
    ("name", "ui", "first"),
    [("marionette", "keyboard", "l_hand"), ("marionette", "both", "l_hand"), ("op3", "both", "")],
)
def test_puppet_teleop_in_a_terminal_quits_on_q_with_exit_0(name, ui, first):
    port = str(free_port())
    argv = [
        "-m",
        "puppet.app.cli",
        "teleop",
        name,
        "--ui",
        ui,
        "--port",
        "sim",
        "--http-port",
        port,
    ]
    pid, master = pty.fork()
    if pid == 0:  # the child: the CLI in the pty
        os.execv(sys.executable, [sys.executable, *argv])
    try:
        screen = ""
        deadline = time.monotonic() + 60
        while "Hz" not in screen:
            assert time.monotonic() < deadline, screen
            screen += read_screen(master, 0.2)
        settings = termios.tcgetattr(master)
        assert not settings[3] & termios.ICANON  # cbreak while it runs
        os.write(master, b"q")
        _, status = os.waitpid(pid, 0)
        assert os.WEXITSTATUS(status) == 0
        assert termios.tcgetattr(master)[3] & termios.ICANON  # restored
        assert re.search(r"link \[\d+/\d+\] " + (first or r"\w+"), screen)
        if name == "op3":  # a free-standing puppet: its balance is on
            assert re.search(r"CoM margin \d+\.\d mm", screen), screen
        if ui == "both":  # the web UI ran beside it, on the same controller
            assert f"http://127.0.0.1:{port}" in screen
    finally:
        with contextlib.suppress(OSError):
            os.close(master)


def test_keyboard_ui_without_a_terminal_is_refused_with_exit_2():
    done = subprocess.run(
        [sys.executable, "-m", "puppet.app.cli", "teleop", "--ui", "keyboard", "--port", "sim"],
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 2
    assert done.stderr.strip().count("\n") == 0 and "needs a terminal" in done.stderr


def test_R_records_f_saves_a_keyframe_g_goes_there_and_y_releases_by_hand(keyboard):
    ui, controller, bus, master, _ = keyboard
    os.write(master, b"R")
    wait_for(lambda: ui.studio.recording is not None, what="recording")
    assert "recording" in last_status(read_screen(master, 0.5))
    os.write(master, b"f")  # the pose now, as key1
    wait_for(lambda: "key1" in ui.studio.keyframe_names(), what="keyframe key1")
    assert ui.selected.endswith("hand")  # then a drag of it away from key1
    for _ in range(6):
        os.write(master, b"t")
        time.sleep(0.05)
    wait_for(lambda: controller.state.dragging is not None, what="the drag")
    time.sleep(0.5)
    os.write(master, b"R")
    wait_for(lambda: ui.studio.recording is None, what="recording stopped")
    recording = read_recording(ui.studio.record_to)
    assert len(recording.times) > 30 and recording.source == "commanded"
    assert np.ptp(recording.angles, axis=0).max() > 0.005  # the drag is in it
    os.write(master, b"g")  # back to key1, a planned move
    wait_for(
        lambda: controller.state.playback is not None and not controller.state.playback.active,
        what="the move to key1",
    )
    key1 = KeyframeStore(controller.puppet, ui.studio.store.path).vector("key1")
    here = np.array([controller.state.commanded[controller.model.joint_index(j)]
                     if j in controller.model.joint_names else controller.state.direct_commanded[j]
                     for j in controller.layout.joints])  # fmt: skip
    assert np.abs(here - key1).max() < 1e-4
    os.write(master, b"y")
    wait_for(lambda: controller.state.by_hand, what="by hand")
    joint = controller.state.by_hand[0]
    servo = bus.servo(controller.puppet.servo(joint).id)
    wait_for(lambda: servo.control_table["torque_enable"].value == 0, what="torque off")
    os.write(master, b"y")
    wait_for(lambda: not controller.state.by_hand, what="by hand off")
    wait_for(lambda: servo.control_table["torque_enable"].value == 1, what="torque on again")


@pytest.mark.parametrize("columns", [100, 60])
def test_the_help_fits_the_terminal_and_breaks_between_keys(keyboard, columns):
    """At 100 columns (and 60) the help came as one line that the terminal broke
    mid-word: it is broken between key groups, each line within the width."""
    import fcntl
    import struct

    from puppet.ui.keyboard import HELP

    ui, _, _, master, _ = keyboard
    fcntl.ioctl(ui.fd, termios.TIOCSWINSZ, struct.pack("HHHH", 24, columns, 0, 0))
    read_screen(master, 0.5)
    screen = last_status(read_screen(master, 0.5))
    lines = [
        line.replace("\x1b[K", "").replace("\x1b[J", "").strip("\r")
        for line in screen.split("\r\n")
    ]
    groups = HELP.split("  ")
    shown = [line for line in lines if any(line.startswith(g) for g in groups)]
    assert len(shown) > 1
    assert all(len(line) <= columns for line in shown)
    assert "  ".join(shown) == HELP  # every group whole, in order


def test_the_status_shows_the_com_margin_while_balance_is_on(keyboard):
    import dataclasses

    import numpy as np

    from puppet.control.state import Balance

    ui, controller, _, _, _ = keyboard
    state = controller.state
    assert not any("CoM margin" in line for line in ui.lines(state))
    square = np.array([[0.1, 0.1], [-0.1, 0.1], [-0.1, -0.1], [0.1, -0.1]])
    balanced = dataclasses.replace(state, balance=Balance(square, np.zeros(3), 0.0123))
    assert any("CoM margin 12.3 mm" in line for line in ui.lines(balanced))
