"""From a Puppet to a connected-ready hw.ServoChain, on a real port or a simulated bus.

Motion between ticks: X-series servos get the time-based profile with each goal
reached in two tick periods, accelerating for half a period. A stream of goals
then never lets the horn brake: it lags the command by about 1.5 periods, more
than the half-period braking distance, so each goal blends into the next.
On the simulated XL330 at 100 Hz and 6 rad/s the horn's speed stays within
+-1 % between goals; reaching each goal in 1.5 periods leaves +-12 %, and the
velocity-based profile hw sets by default 4.4-8.7 rad/s (stop and go).
A step is still never faster than the velocity limit: hw limits each step to
velocity_limit · dt and the servo spreads it over more than dt. Settings a
description gives win.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable

import hw
import sim

from ..description import DescriptionError, Puppet

TIME_BASED = 0b100  # Drive Mode bit 2


def matched_profile(spec: hw.ServoSpec, rate_hz: float) -> hw.ServoSpec:
    """The spec with Drive Mode's time-based profile matched to the tick period."""
    settings = dict(spec.settings or {})
    if spec.servo.protocol != 2.0 or {"drive_mode", "profile_velocity"} & settings.keys():
        return spec
    period_ms = 1000.0 / rate_hz
    settings |= {
        "drive_mode": TIME_BASED,
        "profile_velocity": round(2 * period_ms),
        "profile_acceleration": round(0.5 * period_ms),
    }
    return dataclasses.replace(spec, settings=settings)


def sim_servos(puppet: Puppet, pose: str = "home") -> list[sim.SimServo]:
    """One simulated servo per servo of the puppet, standing at the home pose (or at
    "neutral": every joint at 0 rad, clipped into its range)."""
    if pose not in ("home", "neutral"):
        raise DescriptionError(f"pose {pose!r} is not 'home' or 'neutral'")
    q = puppet.home if pose == "home" else puppet.model.neutral()
    servos = []
    for spec in puppet.servos:
        if spec.joint in puppet.direct:
            angle = puppet.direct_home.get(spec.joint, 0.0) if pose == "home" else 0.0
        else:
            angle = float(q[puppet.model.joint_index(spec.joint)])
        ticks = round(spec.to_ticks(angle))
        servos.append(
            sim.SimServo(spec.id, spec.model, present_position=ticks, goal_position=ticks)
        )
    return servos


def sim_bus(puppet: Puppet, *, clock: str = "real", pose: str = "home") -> sim.SimBus:
    """The puppet's servos on a simulated bus ("real" or "virtual" clock)."""
    return sim.SimBus(
        sim_servos(puppet, pose),
        protocol=puppet.bus.protocol,
        baudrate=puppet.bus.baudrate,
        clock=clock,
    )


def open_chain(
    puppet: Puppet,
    port: str | None = None,
    *,
    rate_hz: float = 100.0,
    clock: Callable[[], float] = time.monotonic,
    bus: sim.SimBus | None = None,
) -> tuple[hw.ServoChain, sim.SimBus | None]:
    """A ServoChain for the puppet on `port` (default: the description's; "sim": an
    in-process simulated bus on the real-time clock, returned too, or `bus` if given)."""
    if port == "":
        raise DescriptionError("the port is empty: give a device path or 'sim'")
    port = port or puppet.bus.port
    specs = [matched_profile(spec, rate_hz) for spec in puppet.servos]
    simulated = None
    if port == "sim":
        simulated = bus or sim_bus(puppet)
        handle: str | object = simulated.port_handler()
    else:
        handle = port
    try:
        link = hw.Bus(handle, baudrate=puppet.bus.baudrate, protocol=puppet.bus.protocol)
        return hw.ServoChain(link, specs, clock=clock), simulated
    except hw.SpecError as error:
        raise DescriptionError(f"{puppet.path}: {error}") from None
