"""Fixtures for puppet: descriptions written to tmp files, controllers on a virtual-clock bus."""

from __future__ import annotations

import os
import time
from pathlib import Path

import puppet

MODELS = Path(puppet.__file__).parent / "models"


def write_description(tmp_path: Path, text: str, name: str = "broken.toml") -> Path:
    """A description in tmp_path whose urdf = "@marionette" points at the bundled URDF."""
    urdf = os.path.relpath(MODELS / "marionette.urdf", tmp_path)
    path = tmp_path / name
    path.write_text(text.replace("@marionette", urdf), encoding="utf-8")
    return path


def marionette_text(**replace: str) -> str:
    """The bundled marionette TOML with its urdf line pointing at the bundled URDF."""
    text = (MODELS / "marionette.toml").read_text(encoding="utf-8")
    text = text.replace('urdf = "marionette.urdf"', 'urdf = "@marionette"')
    for old, new in replace.items():
        assert old in text, old
        text = text.replace(old, new)
    return text


def virtual_controller(name: str = "marionette", bus_items=None, **kw):
    """A Controller on the puppet's simulated bus, virtual clock: (controller, bus)."""
    description = puppet.load(name)
    bus = puppet.sim_bus(description, clock="virtual")
    for id_, items in (bus_items or {}).items():
        for item, value in items.items():
            bus.servo(id_).write(
                bus.servo(id_).control_table[item].address,
                bus.servo(id_).control_table[item].size,
                value,
            )
    chain, _ = puppet.open_chain(description, "sim", bus=bus, clock=bus.now)
    controller = puppet.Controller(description, chain, clock=bus.now, **kw)
    return controller, bus


def run(controller, bus, ticks: int, each=None):
    state = None
    for k in range(ticks):
        if each is not None:
            each(k)
        state = controller.tick()
        bus.advance(controller.period)
    return state


def await_ticks(controller, n: int = 2, timeout: float = 10.0):
    """Wait (real clock) until the threaded loop has ticked n more times; its state."""
    tick = controller.state.tick
    deadline = time.monotonic() + timeout
    while controller.state.tick < tick + n:
        assert time.monotonic() < deadline, f"the loop did not tick {n} times in {timeout} s"
        time.sleep(0.002)
    return controller.state


def torque_values(bus) -> list[int]:
    """Torque Enable of every simulated servo, as the servos hold it."""
    return [s.control_table["torque_enable"].value for s in bus.servos]
