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
    stopped_at: list[tuple[float, dict[int, int]]] = []  # (time, id -> ticks) torque-off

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
        where = {s.id: s.control_table["present_position"].value for s in bus.servos}
        stopped_at.append((bus.now(), where))  # torque off: the servos stay there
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
        # Within the limits, or between them and where a resume found the servo (the
        # jaw may sag past its stop while torque-off: it comes back from there).
        found = [w[spec.id] for _, w in stopped_at]
        assert min(low, *found) <= goals.min() and goals.max() <= max(high, *found)
        # A resume starts again from where each servo stands, not from its last goal
        # (a weak servo, the jaw, may lag a tick or two behind it): the first goal after
        # an estop is judged from the position the servo held while torque-off.
        pieces = np.searchsorted(times, [t for t, _ in stopped_at])
        starts = {int(k): w[spec.id] for k, (_, w) in zip(pieces, stopped_at, strict=True)}
        previous = np.array(
            [starts.get(k + 1, goals[k]) for k in range(len(goals) - 1)], dtype=float
        )
        since = np.array(
            [
                times[k + 1] - times[k] if k + 1 not in starts else 2 * controller.period
                for k in range(len(goals) - 1)
            ]  # fmt: skip
        )
        steps = np.abs(goals[1:] - previous) * spec.servo.rad_per_tick
        # hw times a step from the end of the previous send less its wire time; the
        # in-process simulator stamps a goal as its first byte arrives, one wire time
        # early (the virtual-clock state machine needs no allowance).
        wire = chain.bus.sync_write_time(4, len(chain.specs))
        rebased = np.array([k + 1 in starts for k in range(len(goals) - 1)])
        rounding = np.where(rebased, 2, 1) * spec.servo.rad_per_tick  # one more: P read twice
        allowed = spec.speed_limit * (since + wire) + rounding
        bad = np.flatnonzero(steps > allowed)
        assert len(bad) == 0, [
            (spec.joint, int(k), float(steps[k]), float(allowed[k]), float(since[k]))
            for k in bad[:3]
        ]
