"""The thermal budget on the simulated bus (virtual clock): a servo heated by a load it
holds is slowed as it nears its Temperature Limit, let go of (torque off) before its
own shutdown, and taken back once cool; it never latches an overheating error."""

from __future__ import annotations

from puppet.control.thermal import MIN_SCALE, RELEASE_C, RESUME_C, SLOW_C, ThermalBudget

from .conftest import run, virtual_controller

ELBOW = 12  # l_elbow's ID


def test_the_scale_falls_from_one_to_its_floor_before_the_release():
    budget = ThermalBudget({"a": 70.0})
    assert budget.scale("a", 70 - SLOW_C) == 1.0
    assert MIN_SCALE < budget.scale("a", 70 - SLOW_C / 2) < 1.0
    assert budget.scale("a", 70 - RELEASE_C - 0.01) >= MIN_SCALE
    assert budget.update({"a": 70 - RELEASE_C}, now=5.0) == {} and "a" in budget.cooling
    assert budget.update({"a": 70 - RESUME_C + 1}, now=6.0) == {} and "a" in budget.cooling
    budget.update({"a": 70 - RESUME_C}, now=7.0)
    assert "a" not in budget.cooling and "torque back on" in budget.notes[-1]


def test_a_servo_holding_a_load_is_slowed_released_before_its_shutdown_and_taken_back():
    controller, bus = virtual_controller(rate_hz=20.0, state_every=2)
    run(controller, bus, 5)
    servo = bus.servo(ELBOW)
    limit = servo.table.value("temperature_limit")
    servo.external_load = 0.9  # of its stall torque, held
    seen, slowed, hottest = [], False, 0.0
    for _ in range(400):  # 20 s of virtual time a round
        state = run(controller, bus, 400)
        hottest = max(hottest, servo.table.value("present_temperature"))
        scale = controller.motion.speed_scale
        slowed |= scale is not None and scale[controller.layout.slot("l_elbow")] < 1.0
        seen += [f.what for f in state.faults if f.joint == "l_elbow"]
        if any(w.startswith("cooling") for w in seen):
            break
    assert slowed, "it was not slowed before it was let go of"
    assert any(w.startswith("cooling: torque off") for w in seen)
    assert servo.table.value("torque_enable") == 0
    assert "overheating" not in seen and servo.table.value("hardware_error_status") == 0
    assert hottest < limit  # its own shutdown never came
    notes = " | ".join(state.notes)
    assert "l_elbow" in notes and "slowed" in notes and "torque off to cool" in notes
    servo.external_load = 0.0
    for _ in range(100):
        state = run(controller, bus, 400)
        if "torque back on" in " | ".join(state.notes):
            break
    assert "torque back on" in " | ".join(state.notes)
    run(controller, bus, 20)
    assert servo.table.value("torque_enable") == 1
    assert not any(f.joint == "l_elbow" for f in controller.state.faults)
