"""The whole stack under faults: the marionette's controller on a lossy simulated bus.

    python bench/fault_soak.py [--seeds 0-9] [--ticks 3000] [--loss 0.03] [--corrupt 0.03]

Per seed (virtual clock, deterministic): a circling drag of l_hand with both feet
pinned, seeded packet loss, corruption and reply jitter, servos unplugged and
plugged back at random, overloads injected, reboot() called now and then. Then
every servo is plugged in again and the bus is clean for 3 s. It prints, per
seed, the goals that broke a joint limit or the speed limit, the servos still
missing, and the faults left (the overloads nobody rebooted), and exits 1 if any
goal broke a limit or any servo is still missing.
"""

from __future__ import annotations

import argparse
import logging
import math
import random
import sys

import numpy as np

import hw
import puppet
import sim
from sim.__main__ import parse_ids


def broken_goals(chain: hw.ServoChain, bus: sim.SimBus) -> int:
    """Goals the servos received outside the tick limits or faster than the limit."""
    broken = 0
    for spec in chain.specs:
        low, high = spec.tick_limits
        received = bus.servo(spec.id).received
        goals = np.array([goal for _, goal in received])
        times = np.array([t for t, _ in received])
        broken += int(np.sum((goals < low) | (goals > high)))
        steps = np.abs(np.diff(goals)) * spec.servo.rad_per_tick
        broken += int(np.sum(steps > spec.speed_limit * np.diff(times) + spec.servo.rad_per_tick))
    return broken


def soak(seed: int, ticks: int, loss: float, corrupt: float) -> int:
    description = puppet.load("marionette")
    faults = sim.Faults(loss=loss, corrupt=corrupt, delay_jitter=0.001, seed=seed)
    bus = sim.SimBus(puppet.wiring.sim_servos(description), faults=faults)
    chain, _ = puppet.open_chain(description, "sim", bus=bus, clock=bus.now)
    controller = puppet.Controller(description, chain, clock=bus.now)
    rng = random.Random(seed)
    hand = description.model.link_pose(controller.tick().commanded, "l_hand")[:3, 3]
    unplugged: dict[int, sim.SimServo] = {}
    for k in range(ticks):
        phase = k / 60
        controller.drag("l_hand", hand + 0.03 * np.array([0, math.sin(phase), 1 - math.cos(phase)]))
        if rng.random() < 0.005:
            id_ = rng.randint(1, len(description.servos))
            if id_ in unplugged:
                bus.add(unplugged.pop(id_))
            else:
                unplugged[id_] = bus.remove(id_)
        if rng.random() < 0.002:
            bus.servo(rng.choice([s.id for s in bus.servos])).inject("overload", duration=0.05)
        if rng.random() < 0.003:
            try:
                chain.reboot()
            except hw.BusError as error:
                print(f"  reboot: {error}")
        controller.tick()
        bus.advance(controller.period)
    for servo in unplugged.values():
        bus.add(servo)
    bus.faults = sim.Faults()  # a clean bus again: everything must come back
    for _ in range(300):
        state = controller.tick()
        bus.advance(controller.period)
    broken = broken_goals(chain, bus)
    faults_left = sorted({(f.joint, f.what) for f in state.faults})
    print(
        f"seed {seed}: broken goals {broken}, missing {sorted(chain.missing)}, faults {faults_left}"
    )
    return broken + len(chain.missing)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0-9", help="e.g. 0-9 or 3,5")
    parser.add_argument("--ticks", type=int, default=3000)
    parser.add_argument("--loss", type=float, default=0.03)
    parser.add_argument("--corrupt", type=float, default=0.03)
    args = parser.parse_args()
    logging.basicConfig(level=logging.ERROR)
    seeds = parse_ids(args.seeds)
    bad = sum(soak(seed, args.ticks, args.loss, args.corrupt) for seed in seeds)
    print(
        f"{len(seeds)} seeds x {args.ticks} ticks: {bad} goals broke a limit or servos "
        "stayed missing"
    )
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
