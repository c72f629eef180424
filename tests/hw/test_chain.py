"""ServoChain against the simulated bus through the in-process seam."""

from __future__ import annotations

import logging
import math
import subprocess
import sys
import threading

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import hw
import hw.dropouts
import sim

from .conftest import sim_chain

XL = "XL330-M288"


def test_connect_configures_only_what_differs_and_is_idempotent(caplog):
    caplog.set_level(logging.INFO, logger="hw")
    bus, chain = sim_chain([XL, "XM430-W350"], specs_kw={1: {"min_angle": -1.0, "max_angle": 1.5}})
    table = bus.servo(1).control_table
    low, high = chain.specs[0].tick_limits
    assert (table["min_position_limit"].value, table["max_position_limit"].value) == (low, high)
    assert table["return_delay_time"].value == 0
    assert table["velocity_limit"].value == table["profile_velocity"].value == 449
    assert table["bus_watchdog"].value == 25
    assert "wrote" in caplog.text
    caplog.clear()
    chain.connect()  # idempotent
    again = hw.ServoChain(hw.Bus(bus.port_handler()), chain.specs, clock=bus.now)
    again.connect()  # a fresh chain finds everything in place
    assert "wrote" not in caplog.text


def test_eeprom_writes_drop_torque_only_when_needed():
    bus, chain = sim_chain([XL])
    chain.torque(True)
    same = hw.ServoChain(hw.Bus(bus.port_handler()), chain.specs, clock=bus.now)
    same.connect()
    assert bus.servo(1).control_table["torque_enable"].value == 1  # nothing to write
    other = [hw.ServoSpec("j1", 1, XL, max_angle=1.0)]
    hw.ServoChain(hw.Bus(bus.port_handler()), other, clock=bus.now).connect()
    table = bus.servo(1).control_table
    assert table["torque_enable"].value == 0 and table["max_position_limit"].value < 4095


def test_settings_are_written_and_verified():
    _, chain = sim_chain(
        [XL],
        specs_kw={
            1: {"settings": {"operating_mode": 5, "current_limit": 600, "position_p_gain": 900}}
        },
    )
    bus = chain.bus
    assert [
        hw.configure.read_item(bus, chain.specs[0], n)
        for n in ("operating_mode", "current_limit", "position_p_gain")
    ] == [5, 600, 900]


def test_a_setting_the_servo_refuses_is_a_clear_error():
    with pytest.raises(hw.ServoError, match=r"ID 1 \(joint 'j1'\) refused current_limit=9999"):
        sim_chain([XL], specs_kw={1: {"settings": {"current_limit": 9999}}})


def test_connect_names_a_missing_servo_and_a_wrong_model():
    bus = sim.SimBus([sim.SimServo(1, XL)])
    missing = hw.ServoChain(hw.Bus(bus.port_handler()), [hw.ServoSpec("knee", 2, XL)])
    with pytest.raises(hw.BusError, match=r"no servo answers at ID 2 \(joint 'knee'\) on sim"):
        missing.connect()
    wrong = hw.ServoChain(hw.Bus(bus.port_handler()), [hw.ServoSpec("hip", 1, "XM430-W350")])
    with pytest.raises(hw.ServoError, match=r"ID 1 \(joint 'hip'\) .* is a XL330-M288, not"):
        wrong.connect()


def test_chain_refuses_mixed_protocols_and_duplicates():
    bus = hw.Bus("/dev/null")
    with pytest.raises(hw.SpecError, match="speaks Protocol 1.0, the bus 2.0"):
        hw.ServoChain(bus, [hw.ServoSpec("a", 1, "AX-12A")])
    with pytest.raises(hw.SpecError, match="servo ID 1 appears twice"):
        hw.ServoChain(bus, [hw.ServoSpec("a", 1, XL), hw.ServoSpec("b", 1, XL)])


def test_first_command_after_connect_starts_from_the_measured_position():
    now = [0.0]
    bus, chain = sim_chain([XL], servo_items={1: {"present_position": 1000}}, clock=lambda: now[0])
    chain.torque(True)
    now[0] = 0.01
    sent = chain.write_angles([0.0])  # 0 rad is tick 2048, far away
    step = chain.specs[0].speed_limit * 0.01 / chain.specs[0].servo.rad_per_tick
    assert bus.servo(1).received[-1][1] == math.floor(1000 + step)
    assert sent[0] == pytest.approx(chain.specs[0].to_angle(bus.servo(1).received[-1][1]))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    targets=st.lists(
        st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32), min_size=3, max_size=3),
        min_size=1,
        max_size=15,
    ),
    dts=st.lists(st.floats(0.0, 0.05), min_size=15, max_size=15),
)
def test_goals_are_clamped_and_rate_limited_never_refused(targets, dts):
    bus, chain = sim_chain(
        [XL, "XM430-W350", "XC330-M288"],
        specs_kw={
            1: {"min_angle": -0.5, "max_angle": 0.8},
            2: {"direction": -1, "velocity_limit": 2.0},
            3: {"offset": 1500},
        },
    )
    chain.torque(True)
    last = {s.id: bus.servo(s.id).read(116, 4) for s in chain.specs}
    for target, dt in zip(targets, dts, strict=False):
        bus.advance(dt)
        start = bus.now()
        chain.write_angles(target)
        for spec in chain.specs:
            servo = bus.servo(spec.id)
            time, goal = servo.received[-1]
            assert time >= start  # this very write was accepted: nothing was refused
            low, high = spec.tick_limits
            assert low <= goal <= high
            allowed = (
                spec.speed_limit
                * (time - servo.received[-2][0] if len(servo.received) > 1 else math.inf)
                / spec.servo.rad_per_tick
            )
            assert abs(goal - last[spec.id]) <= allowed + 1e-9
            last[spec.id] = goal


def test_unplugged_servo_is_reported_and_comes_back_configured():
    bus, chain = sim_chain([XL] * 4)
    chain.torque(True)
    target = [0.2, 0.3, 0.4, 0.5]
    for _ in range(50):
        chain.write_angles(target)
        bus.advance(0.01)
        chain.read_angles()
    servo = bus.remove(3)
    unplugged = bus.now()
    for _ in range(hw.dropouts.MISSING_AFTER - 1):  # a failed read or two is not a dropout
        assert math.isnan(chain.read_angles()[2]) and not chain.missing
    angles = chain.read_angles()
    assert math.isnan(angles[2]) and list(chain.missing) == ["j3"]  # the third in a row
    assert chain.missing["j3"] >= unplugged
    assert angles[[0, 1, 3]] == pytest.approx([0.2, 0.3, 0.5], abs=0.002)
    for _ in range(10):  # known missing: left out, the others keep going
        chain.write_angles(target)
        bus.advance(0.01)
        assert chain.read_angles()[[0, 1, 3]] == pytest.approx([0.2, 0.3, 0.5], abs=0.002)
    bus.add(servo)  # plugged back: it powers up afresh, torque off, Return Delay kept
    servo.write(9, 1, 250)  # say its EEPROM lost our setting too
    for _ in range(50):
        chain.write_angles(target)
        bus.advance(0.01)
        chain.read_angles()
        if not chain.missing:
            break
    assert not chain.missing, "the replugged servo is not back within 50 cycles"
    assert servo.control_table["return_delay_time"].value == 0
    assert servo.control_table["torque_enable"].value == 1
    for _ in range(100):
        chain.write_angles(target)
        bus.advance(0.01)
    assert chain.read_angles() == pytest.approx(target, abs=0.002)


def test_a_known_missing_servo_costs_at_most_one_timeout_per_cycle():
    bus, chain = sim_chain([XL] * 3)
    bus.remove(2)
    for _ in range(hw.dropouts.MISSING_AFTER):
        chain.read_angles()
    assert "j2" in chain.missing
    for _ in range(9):
        start = bus.now()
        chain.write_angles([0.0, 0.0, 0.0])
        chain.read_angles()  # and one short ping of the missing servo, every cycle
        assert bus.now() - start < 0.008  # the SDK's own timeout alone was ~34 ms


def test_overload_is_reported_and_reboot_restores_the_configuration():
    bus, chain = sim_chain([XL, XL])
    chain.torque(True)
    bus.servo(1).inject("overload", duration=1.2)
    bus.advance(1.1)  # the overload time, driving against it
    state = chain.read_state()
    assert state["j1"].errors == {"overload"} and not state["j2"].errors
    assert bus.servo(1).control_table["torque_enable"].value == 0
    assert chain.reboot() == ["j1"]
    table = bus.servo(1).control_table
    assert chain.read_state()["j1"].errors == frozenset()
    assert table["torque_enable"].value == 1  # as the chain wants it
    assert table["profile_velocity"].value == 449 and table["bus_watchdog"].value == 25


def test_watchdog_stops_the_servos_when_the_host_goes_quiet():
    bus, chain = sim_chain(
        [XL, XL], specs_kw={1: {"velocity_limit": 1.0}, 2: {"velocity_limit": 1.0}}
    )
    chain.torque(True)
    for _ in range(20):
        chain.write_angles([2.0, 2.0])
        bus.advance(0.01)
    bus.advance(0.6)  # the host stops sending
    stopped = chain.read_angles()
    bus.advance(1.0)
    assert chain.read_angles() == pytest.approx(stopped, abs=0.01)
    assert all(s.watchdog_tripped for s in chain.read_state().values())
    for _ in range(20):  # the next write re-arms it and motion resumes
        chain.write_angles([2.0, 2.0])
        bus.advance(0.01)
    assert not any(s.watchdog_tripped for s in chain.read_state().values())
    assert (chain.read_angles() > stopped + 0.1).all()


def test_close_on_exception_leaves_every_servo_torque_off():
    bus, chain = sim_chain([XL] * 3)
    with pytest.raises(RuntimeError), chain:
        chain.torque(True)
        raise RuntimeError("boom")
    assert all(s.control_table["torque_enable"].value == 0 for s in bus.servos)
    chain.close()  # again: harmless


def test_close_from_another_thread_while_the_loop_runs():
    bus, chain = sim_chain([XL] * 3)
    chain.torque(True)
    errors = []

    def loop():
        try:
            for _ in range(2000):
                chain.write_angles([0.1, 0.1, 0.1])
                chain.read_angles()
        except hw.BusError:
            return  # closed under it: expected
        except BaseException as error:  # noqa: BLE001
            errors.append(error)

    runner = threading.Thread(target=loop)
    runner.start()
    chain.close()
    runner.join(timeout=30)
    assert not errors
    assert all(s.control_table["torque_enable"].value == 0 for s in bus.servos)


def test_state_reports_load_temperature_and_voltage():
    bus, chain = sim_chain([XL, "XL430-W250"], specs_kw={2: {"direction": -1}})
    chain.torque(True)
    bus.servo(1).external_load = 0.3
    bus.servo(2).external_load = 0.3
    bus.advance(60.0)
    chain.write_angles([math.nan, math.nan])
    state = chain.read_state()
    assert state["j1"].load == pytest.approx(-0.3 * 1470 / 1750, abs=0.01)  # of Current Limit
    assert state["j2"].load == pytest.approx(0.3, abs=0.01)  # joint frame: direction -1
    assert state["j1"].temperature > 25 and state["j1"].voltage == 5.0
    assert state["j2"].voltage == pytest.approx(11.1)


def test_continuous_joint_uses_extended_position_mode():
    bus, chain = sim_chain([XL], specs_kw={1: {"min_angle": -math.inf, "max_angle": math.inf}})
    chain.torque(True)
    assert bus.servo(1).control_table["operating_mode"].value == 4
    for _ in range(600):
        chain.write_angles([4 * math.pi])
        bus.advance(0.01)
    assert chain.read_angles()[0] == pytest.approx(4 * math.pi, abs=0.002)


def test_a_goal_that_needs_byte_stuffing_reaches_the_servo():
    # -131073 ticks is FF FF FD FF on the wire: dynamixel-sdk 4.1 alone would lose it
    spec = {"min_angle": -math.inf, "max_angle": math.inf, "offset": 0}
    now = [0.0]
    bus, chain = sim_chain([XL], specs_kw={1: spec}, clock=lambda: now[0])
    now[0] = 1000.0  # long enough for the rate limit to allow the whole way
    chain.write_angles([chain.specs[0].to_angle(-131073)])
    assert bus.servo(1).received[-1][1] == -131073


def test_old_firmware_falls_back_to_sync_read():
    bus, chain = sim_chain([XL, XL], servo_items={2: {"firmware_version": 44}})
    assert chain.read_angles() == pytest.approx([0.0, 0.0])


@pytest.mark.parametrize("model", ["AX-12A", "MX-28"])
def test_protocol_1_chain(model):
    items = {i: {"baud_rate": 1} for i in (1, 2)}  # 1 Mbps
    bus, chain = sim_chain([model, model], protocol=1.0, servo_items=items)
    chain.torque(True)
    for _ in range(200):
        chain.write_angles([0.3, -0.3])
        bus.advance(0.01)
    assert chain.read_angles() == pytest.approx([0.3, -0.3], abs=0.006)
    bus.servo(1).inject("voltage", duration=0.5)  # measured always, torque on or off
    assert chain.read_state()["j1"].errors == {"voltage"}
    with pytest.raises(hw.ServoError, match="Protocol 1.0 has no reboot"):
        chain.reboot(["j1"])
    bus.advance(1.0)
    assert chain.reboot(["j1"]) == ["j1"]
    assert bus.servo(1).control_table["torque_enable"].value == 1


def test_bus_faults_never_break_the_loop_or_the_limits():
    faults = sim.Faults(loss=0.03, corrupt=0.03, delay_jitter=0.0005, seed=11)
    bus, chain = sim_chain([XL] * 4, faults=faults)
    chain.torque(True)
    rng = np.random.default_rng(2)
    for _ in range(300):
        chain.write_angles(rng.uniform(-4, 4, 4))
        bus.advance(0.01)
        chain.read_angles()
    for spec in chain.specs:
        low, high = spec.tick_limits
        goals = [goal for _, goal in bus.servo(spec.id).received]
        assert low <= min(goals) and max(goals) <= high
    for _ in range(60):
        chain.write_angles([0, 0, 0, 0])
        bus.advance(0.01)
        chain.read_angles()
    assert len(chain.missing) <= 1


def test_interpreter_exit_leaves_the_servos_torque_off():
    script = """
import atexit, hw, sim
bus = sim.SimBus([sim.SimServo(1), sim.SimServo(2)])
atexit.register(lambda: print([s.control_table["torque_enable"].value for s in bus.servos]))
chain = hw.ServoChain(hw.Bus(bus.port_handler()), [hw.ServoSpec("a", 1, "XL330-M288"),
                                                   hw.ServoSpec("b", 2, "XL330-M288")])
chain.connect()
chain.torque(True)
print([s.control_table["torque_enable"].value for s in bus.servos])
"""
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["[1,", "1]", "[0,", "0]"]


def test_connect_without_configure_only_looks():
    bus = sim.SimBus([sim.SimServo(1, return_delay_time=250)])
    chain = hw.ServoChain(
        hw.Bus(bus.port_handler()), [hw.ServoSpec("a", 1, XL, max_angle=1.0)], clock=bus.now
    )
    chain.connect(configure=False)
    table = bus.servo(1).control_table
    assert table["return_delay_time"].value == 250 and table["max_position_limit"].value == 4095
    assert chain.read_angles() == pytest.approx([0.0])
    with pytest.raises(hw.BusError, match="connected with configure=False: it only reads"):
        chain.write_angles([0.1])
    chain.torque(False)  # allowed: it only makes things safer
    assert not bus.servo(1).received
    before = bytes(bus.servo(1).table.data[:64])
    assert set(chain.read_state()) == {"a"}  # its RAM at defaults is no reason to write
    assert bytes(bus.servo(1).table.data[:64]) == before
    assert table["bus_watchdog"].value == 0 and table["profile_velocity"].value == 0


def test_a_servo_that_answers_again_in_error_rejoins_and_reboot_recovers_it():
    bus, chain = sim_chain([XL, XL, XL])
    chain.torque(True)
    bus.servo(2).inject("overload", duration=1.2)  # latched: torque off until a reboot
    bus.advance(1.1)
    bus.servo(2).inject("silent", duration=5.0)
    for _ in range(10):
        chain.write_angles([0.1, 0.1, 0.1])
        bus.advance(0.01)
        chain.read_angles()
    assert "j2" in chain.missing
    bus.advance(5.0)
    for _ in range(10):
        chain.write_angles([0.1, 0.1, 0.1])
        bus.advance(0.01)
        chain.read_angles()
    assert not chain.missing  # back, though in error: not "missing"
    assert chain.read_state()["j2"].errors == {"overload"}
    assert chain.reboot() == ["j2"]
    assert bus.servo(2).control_table["torque_enable"].value == 1
    assert not chain.read_state()["j2"].errors


def test_reboot_clears_an_overload_and_torque_on_trips_it_again_while_the_load_stays():
    bus, chain = sim_chain([XL, XL])
    chain.torque(True)
    bus.servo(1).inject("overload")  # the load never goes away
    bus.advance(1.1)
    assert chain.read_state()["j1"].errors == {"overload"}
    assert chain.reboot(["j1"]) == ["j1"]  # Hardware Error Status reads clear at once
    state = chain.read_state()["j1"]
    assert not state.errors and state.torque  # the chain turned torque back on
    bus.advance(1.1)
    state = chain.read_state()["j1"]
    assert state.errors == {"overload"} and not state.torque  # and it tripped again


@pytest.mark.parametrize(
    "make",
    [
        list,
        tuple,
        np.array,
        lambda q: np.array(q, dtype=np.float32),
        lambda q: np.array([q]).T[:, 0],
    ],
    ids=["list", "tuple", "float64 array", "float32 array", "strided array"],
)
def test_write_angles_takes_any_sequence_of_the_chain_s_length_alike(make):
    """The same goals reach the servos whatever the sequence; a wrong length or shape
    is refused, naming the joints, and nothing is sent."""
    targets = [0.25, -0.5, math.nan]
    got = []
    for q in (targets, make(targets)):
        bus, chain = sim_chain([XL, XL, XL])
        chain.torque(True)
        bus.advance(1.0)
        held = bus.servo(3).read(116, 4)
        chain.write_angles(q)
        got.append([bus.servo(i).read(116, 4) for i in (1, 2, 3)])
        assert got[-1][2] == held  # NaN holds
    assert got[0] == got[1]
    bus, chain = sim_chain([XL, XL, XL])
    chain.torque(True)
    before = [bus.servo(i).read(116, 4) for i in (1, 2, 3)]
    for wrong in (make(targets[:2]), np.zeros((2, 3)), np.zeros(4)):
        with pytest.raises(
            hw.SpecError, match=r"write_angles got \d+ angles for 3 joints \(j1, j2, j3\)"
        ):
            chain.write_angles(wrong)
    assert [bus.servo(i).read(116, 4) for i in (1, 2, 3)] == before
