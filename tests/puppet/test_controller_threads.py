"""Several threads at once against the real-clock loop: the same invariants hold."""

from __future__ import annotations

import threading
import time

import numpy as np

import puppet

from .conftest import await_ticks, torque_values


def test_drags_pins_estops_and_resumes_from_several_threads():
    description = puppet.load("marionette")
    chain, bus = puppet.open_chain(description, "sim")
    controller = puppet.Controller(description, chain)
    controller.start()
    model = description.model
    hand = model.link_pose(controller.state.commanded, "l_hand")[:3, 3]
    stop = threading.Event()
    failures: list[BaseException] = []
    estop_checks: list[bool] = []

    def guarded(body):
        def run():
            rng = np.random.default_rng(threading.get_ident() % 1000)
            try:
                while not stop.is_set():
                    body(rng)
            except BaseException as error:  # reported by the main thread
                failures.append(error)

        return threading.Thread(target=run)

    def dragger(rng):
        controller.drag("l_hand", hand + rng.uniform(-0.04, 0.04, 3))
        time.sleep(0.02)

    def pinner(rng):
        link = str(rng.choice(["r_hand", "head", "torso"]))
        (controller.pin if rng.random() < 0.5 else controller.unpin)(link)
        controller.set_joint("jaw", float(rng.uniform(-1.0, 1.0)))
        time.sleep(0.03)

    def stopper(rng):
        time.sleep(rng.uniform(0.05, 0.15))
        controller.estop()
        await_ticks(controller, 2)
        state = controller.state
        servos_off = not any(torque_values(bus))
        estop_checks.append(state.estopped and not state.torque and servos_off)
        controller.resume()

    threads = [guarded(f) for f in (dragger, dragger, pinner, pinner, stopper)]
    for thread in threads:
        thread.start()
    time.sleep(3.0)
    stop.set()
    for thread in threads:
        thread.join()
    controller.estop()
    await_ticks(controller, 2)
    assert not any(torque_values(bus))
    state = controller.state
    controller.stop()
    chain.close()
    assert not failures, failures
    assert controller.error is None and state.error is None
    assert estop_checks and all(estop_checks), estop_checks
    for spec in chain.specs:
        received = bus.servo(spec.id).received
        goals = np.array([goal for _, goal in received])
        times = np.array([t for t, _ in received])
        low, high = spec.tick_limits
        assert low <= goals.min() and goals.max() <= high
        steps = np.abs(np.diff(goals)) * spec.servo.rad_per_tick
        # hw times a step from the end of the previous send less its wire time; the
        # in-process simulator stamps a goal as its first byte arrives, one wire time
        # early (the virtual-clock state machine needs no allowance).
        wire = chain.bus.sync_write_time(4, len(chain.specs))
        allowed = spec.speed_limit * (np.diff(times) + wire) + spec.servo.rad_per_tick
        assert np.all(steps <= allowed), spec.joint
