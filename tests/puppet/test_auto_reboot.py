"""Auto-reboot on the simulated bus (virtual clock): a servo in a hardware error rebooted
once the cause has passed, its torque back at its present angle without a lurch, and
one that faults again within a minute left off; judged by the faults, the notes, and
the goals the servo received."""

from __future__ import annotations

import numpy as np

from puppet.control.auto_reboot import RELIEF_S

from .conftest import run, virtual_controller

HEAD_PAN = 8


def faulted(state, joint="head_pan"):
    return {f.what for f in state.faults if f.joint == joint}


def test_an_overload_that_passes_is_rebooted_and_torque_comes_back_where_the_horn_is():
    controller, bus = virtual_controller(auto_reboot=True, state_every=5)
    run(controller, bus, 5)
    servo = bus.servo(HEAD_PAN)
    servo.inject("overload", duration=1.5)  # a hand held the head for 1.5 s
    state = run(controller, bus, 200)  # 2 s: it tripped, the load went
    assert "overload" in faulted(state)
    assert not any("rebooted" in n for n in state.notes)  # not before RELIEF_S
    servo.received.clear()
    state = run(controller, bus, int(RELIEF_S * 100) + 100)
    assert faulted(state) == set()
    assert any("head_pan: rebooted after overload" in n for n in state.notes)
    assert (
        servo.table.value("torque_enable") == 1 and servo.table.value("hardware_error_status") == 0
    )
    goals = np.array([g for _, g in servo.received], float)
    present = servo.table.value("present_position")
    spec = controller.puppet.servo("head_pan")
    step = np.abs(np.diff(goals)).max() * spec.servo.rad_per_tick if len(goals) > 1 else 0.0
    assert step <= spec.speed_limit * controller.period + 2 * spec.servo.rad_per_tick  # no lurch
    assert abs(goals[-1] - present) <= 20  # it holds where the horn is


def test_an_overload_that_stays_trips_again_and_the_servo_stays_off():
    controller, bus = virtual_controller(auto_reboot=True, state_every=5)
    run(controller, bus, 5)
    bus.servo(HEAD_PAN).inject("overload")  # held for good
    state = run(controller, bus, int((1.0 + RELIEF_S + 1.0 + 1.0 + RELIEF_S) * 100) + 200)
    notes = " | ".join(state.notes)
    assert notes.count("head_pan: rebooted after overload") == 1
    assert "head_pan: overload again" in notes and "it stays off" in notes
    assert "overload" in faulted(state)
    state = run(controller, bus, 500)  # and it is left alone
    assert " | ".join(state.notes).count("rebooted") == 1


def test_without_auto_reboot_a_hardware_error_waits_for_the_user():
    controller, bus = virtual_controller(state_every=5)
    run(controller, bus, 5)
    bus.servo(HEAD_PAN).inject("overload", duration=1.5)
    state = run(controller, bus, 800)
    assert "overload" in faulted(state) and state.notes == ()
