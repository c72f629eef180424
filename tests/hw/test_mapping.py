"""Angle <-> tick maps, limits and ServoSpec validation."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

import hw

MODELS = list(hw.MODELS)


@given(
    model=st.sampled_from(MODELS),
    direction=st.sampled_from([1, -1]),
    offset_fraction=st.floats(0.2, 0.8),
    fraction=st.floats(0.0, 1.0),
)
def test_angle_tick_round_trip_within_one_tick(model, direction, offset_fraction, fraction):
    servo = hw.MODELS[model]
    lo, hi = servo.position_range
    offset = round(lo + offset_fraction * (hi - lo))
    spec = hw.ServoSpec("j", 1, model, offset=offset, direction=direction)
    low, high = spec.angle_range
    angle = low + fraction * (high - low)
    ticks = round(spec.to_ticks(angle))
    assert abs(spec.to_angle(ticks) - angle) <= servo.rad_per_tick / 2 + 1e-12
    assert spec.to_ticks(spec.to_angle(ticks)) == pytest.approx(ticks, abs=1e-9)


def test_direction_and_offset_are_applied_on_the_host():
    forward = hw.ServoSpec("j", 1, "XL330-M288", offset=1000)
    backward = hw.ServoSpec("j", 1, "XL330-M288", offset=1000, direction=-1)
    assert forward.to_ticks(0.0) == backward.to_ticks(0.0) == 1000
    assert forward.to_ticks(math.pi / 2) == pytest.approx(2024)
    assert backward.to_ticks(math.pi / 2) == pytest.approx(-24)


def test_tick_limits_are_rounded_inward():
    spec = hw.ServoSpec("j", 1, "XM430-W350", min_angle=-0.5, max_angle=0.7, direction=-1)
    low, high = spec.tick_limits
    angles = sorted([spec.to_angle(low), spec.to_angle(high)])
    assert -0.5 <= angles[0] < -0.5 + spec.servo.rad_per_tick
    assert 0.7 - spec.servo.rad_per_tick < angles[1] <= 0.7


def test_defaults_are_the_servo_range_and_no_load_speed():
    spec = hw.ServoSpec("j", 1, "AX-12A")
    tick = math.radians(300) / 1024
    assert spec.angle_range == pytest.approx((-512 * tick, 511 * tick))
    assert spec.speed_limit == pytest.approx(59 * 2 * math.pi / 60)
    assert spec.velocity_units == 531  # 59 rpm / 0.111 rpm


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"model": "XL999"}, "unknown servo model 'XL999'"),
        ({"id": 253}, "servo ID 253 is outside 0-252"),
        ({"direction": 0}, "direction 0 is not +1 or -1"),
        ({"offset": 5000}, "offset 5000 ticks is outside 0-4095"),
        ({"min_angle": -4.0}, "are outside the XL330-M288's range"),
        ({"min_angle": 1.0, "max_angle": 0.5}, "is not below max_angle"),
        ({"max_angle": math.nan}, "is not a finite number"),
        ({"velocity_limit": 50.0}, "is not in (0, 10.786], the XL330-M288's no-load speed"),
        ({"settings": {"goal_postion": 3}}, "has no control-table item 'goal_postion'"),
        ({"settings": {"homing_offset": 3}}, "setting 'homing_offset' is managed by the chain"),
        ({"settings": {"drive_mode": 1}}, "use direction=-1"),
        (
            {"model": "AX-12A", "min_angle": -math.inf, "max_angle": math.inf},
            "continuous joint needs extended position mode",
        ),
        ({"id": True}, "id True is not an integer"),
        ({"direction": True}, "direction True is not an integer"),
        ({"offset": True}, "offset True is not an integer"),
        ({"min_angle": True}, "min_angle True is not a number"),
        ({"velocity_limit": True}, "velocity_limit True is not a number"),
        ({"velocity_limit": "3"}, "velocity_limit '3' is not a number"),
        ({"velocity_limit": math.nan}, "velocity_limit nan rad/s is not in"),
        ({"settings": [("operating_mode", 5)]}, "is not a mapping of item names"),
    ],
)
def test_bad_specs_say_what_and_which_joint(kwargs, message):
    arguments = {"joint": "elbow", "id": 3, "model": "XL330-M288"} | kwargs
    with pytest.raises(hw.SpecError) as raised:
        hw.ServoSpec(**arguments)
    assert message in str(raised.value)
    assert "elbow" in str(raised.value) or "model" in kwargs
