"""The whole stack under faults: the marionette's controller on a lossy simulated bus.

    python bench/fault_soak.py [--seeds 0-9] [--ticks 3000] [--loss 0.03] [--corrupt 0.03]
                               [--puppet marionette|arm7]

Per seed (virtual clock, deterministic): a circling drag of l_hand (arm7: tool)
with the default pins, seeded packet loss, corruption and reply jitter, servos unplugged and
plugged back at random, overloads injected, reboot() called now and then. Then
every servo is plugged in again and the bus is clean for 3 s. It prints, per
seed, the goals the servos received outside a joint limit, how often a horn
moved faster than its joint's speed limit (sampled every tick), the servos still
missing, and the faults left (the overloads nobody rebooted); it exits 1 if any
of the first three is not zero.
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


def goals_out_of_limits(chain: hw.ServoChain, bus: sim.SimBus) -> int:
    """Goals the servos received outside their joint's tick limits."""
    broken = 0
    for spec in chain.specs:
        low, high = spec.tick_limits
        goals = np.array([goal for _, goal in bus.servo(spec.id).received])
        broken += int(np.sum((goals < low) | (goals > high)))
    return broken


class HornWatch:
    """Each servo's present position after every tick, and how often a horn moved
    faster than its joint's speed limit. (Goal to goal is the wrong yardstick: after a
    servo rejoins or is rebooted, the next goal jumps back to where it already is.)"""

    def __init__(self, chain: hw.ServoChain, bus: sim.SimBus) -> None:
        self.chain, self.bus = chain, bus
        self.last: dict[int, tuple[float, int]] = {}
        self.too_fast = 0

    def sample(self) -> None:
        now = self.bus.now()
        plugged = {servo.id: servo for servo in self.bus.servos}
        for spec in self.chain.specs:
            servo = plugged.get(spec.id)
            if servo is None:
                self.last.pop(spec.id, None)
                continue
            ticks = servo.control_table["present_position"].value
            if spec.id in self.last:
                then, before = self.last[spec.id]
                moved = abs(ticks - before) * spec.servo.rad_per_tick
                if moved > spec.speed_limit * (now - then) * 1.02 + spec.servo.rad_per_tick:
                    self.too_fast += 1
            self.last[spec.id] = (now, ticks)


def soak(seed: int, ticks: int, loss: float, corrupt: float, name: str = "marionette") -> int:
    description = puppet.load(name)
    faults = sim.Faults(loss=loss, corrupt=corrupt, delay_jitter=0.001, seed=seed)
    bus = sim.SimBus(puppet.control.wiring.sim_servos(description), faults=faults)
    chain, _ = puppet.open_chain(description, "sim", bus=bus, clock=bus.now)
    controller = puppet.Controller(description, chain, clock=bus.now)
    rng = random.Random(seed)
    link = "l_hand" if "l_hand" in description.model.link_names else "tool"
    hand = description.model.link_pose(controller.tick().commanded, link)[:3, 3]
    unplugged: dict[int, sim.SimServo] = {}
    watch = HornWatch(chain, bus)
    for k in range(ticks):
        phase = k / 60
        controller.drag(link, hand + 0.03 * np.array([0, math.sin(phase), 1 - math.cos(phase)]))
        if rng.random() < 0.005:
            id_ = rng.randint(1, len(description.servos))
            if id_ in unplugged:
                bus.add(unplugged.pop(id_))
            else:
                unplugged[id_] = bus.remove(id_)
        if rng.random() < 0.002:
            bus.servo(rng.choice([s.id for s in bus.servos])).inject("overload", duration=1.2)
        if rng.random() < 0.003:
            try:
                chain.reboot()
            except hw.BusError as error:
                print(f"  reboot: {error}")
        controller.tick()
        bus.advance(controller.period)
        watch.sample()
    for servo in unplugged.values():
        bus.add(servo)
    bus.faults = sim.Faults()  # a clean bus again: everything must come back
    for _ in range(300):
        state = controller.tick()
        bus.advance(controller.period)
        watch.sample()
    broken = goals_out_of_limits(chain, bus)
    faults_left = sorted({(f.joint, f.what) for f in state.faults})
    print(
        f"seed {seed}: goals out of limits {broken}, horns too fast {watch.too_fast}, "
        f"missing {sorted(chain.missing)}, faults {faults_left}"
    )
    return broken + watch.too_fast + len(chain.missing)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0-9", help="e.g. 0-9 or 3,5")
    parser.add_argument("--ticks", type=int, default=3000)
    parser.add_argument("--loss", type=float, default=0.03)
    parser.add_argument("--corrupt", type=float, default=0.03)
    parser.add_argument("--puppet", default="marionette", help="marionette or arm7")
    args = parser.parse_args()
    logging.basicConfig(level=logging.ERROR)
    seeds = parse_ids(args.seeds)
    bad = sum(soak(seed, args.ticks, args.loss, args.corrupt, args.puppet) for seed in seeds)
    print(f"{len(seeds)} seeds x {args.ticks} ticks: {bad} limits broken or servos missing")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
