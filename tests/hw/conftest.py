"""Fixtures for hw: a simulated bus handed to hw as a port (hw never imports sim)."""

from __future__ import annotations

import hw
import sim


def sim_chain(
    models, *, protocol: float = 2.0, servo_items=None, specs_kw=None, faults=None, **chain_kw
):
    """A SimBus with one servo per model (IDs 1..n) and a connected ServoChain on it."""
    servo_items = servo_items or {}
    specs_kw = specs_kw or {}
    servos = [
        sim.SimServo(i, model, **servo_items.get(i, {})) for i, model in enumerate(models, start=1)
    ]
    bus = sim.SimBus(servos, protocol=protocol, faults=faults)
    specs = [
        hw.ServoSpec(f"j{i}", i, model, **specs_kw.get(i, {}))
        for i, model in enumerate(models, start=1)
    ]
    chain_kw.setdefault("clock", bus.now)
    chain = hw.ServoChain(hw.Bus(bus.port_handler(), protocol=protocol), specs, **chain_kw)
    chain.connect()
    return bus, chain
