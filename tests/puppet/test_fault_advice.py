"""A hardware error shown with what to do about it: in the keyboard UI (a real pty) and
in the web panel's telemetry text."""

from __future__ import annotations

import time

from puppet.control.faults import REMEDIES, remedy

from .test_teleop_keyboard import keyboard_session, read_screen


def test_every_fault_the_tracker_reports_has_a_remedy():
    kinds = ["overload", "overheating", "voltage", "encoder", "electrical_shock", "stalled"]
    kinds += ["not answering", "torque off", "wrong model: XL430-W250 answers"]
    kinds += ["garbled answers: two servos on ID 3?"]
    for what in kinds:
        assert remedy(what), what
    assert remedy("something new") == ""
    assert "reboot" in REMEDIES["overload"]


def test_the_keyboard_shows_an_overload_and_what_to_do(tmp_path):
    with keyboard_session("marionette", tmp_path) as (_, controller, bus, master, _):
        bus.servo(controller.puppet.servo("head_pan").id).inject("overload")
        deadline, screen = time.monotonic() + 15, ""
        while "relieve it" not in screen and time.monotonic() < deadline:
            screen += read_screen(master, 0.3)
        assert "head_pan: overload" in screen and "relieve it, then reboot" in screen
