"""The marionette's 100 Hz loop on a lossy, corrupting simulated bus (virtual clock).

    python bench/lossy_bus.py [--seeds 0-9] [--ticks 1000]

For 1 %, 3 % and 5 % packet loss plus as much corruption, per seed: does connecting
succeed; then a circling drag with both feet pinned for --ticks ticks, where each
tick lasts its period or the bus time it took, whichever is longer (so the rate
is what the loop would reach in real time at 1 Mbps). Prints the achieved rate,
the servos flagged missing per tick, and the longest run of ticks any servo (none
is unplugged) stayed flagged missing. Targets at 5 % + 5 %: >= 90 Hz, no servo
missing for more than 3 ticks in a row, every seed connects.
"""

from __future__ import annotations

import argparse
import math
import statistics

import numpy as np

import hw
import puppet
import sim
from sim.__main__ import parse_ids


def run(rate: float, seed: int, ticks: int) -> dict[str, float] | None:
    description = puppet.load("marionette")
    faults = sim.Faults(loss=rate, corrupt=rate, seed=seed)
    bus = sim.SimBus(puppet.control.wiring.sim_servos(description), faults=faults)
    chain, _ = puppet.open_chain(description, "sim", bus=bus, clock=bus.now)
    controller = puppet.Controller(description, chain, clock=bus.now)
    try:
        start = controller.tick().commanded
    except hw.BusError:
        return None  # the connect failed
    hand = description.model.link_pose(start, "l_hand")[:3, 3]
    began, missing, runs, longest = bus.now(), [], {}, 0
    for k in range(ticks):
        controller.drag("l_hand", hand + 0.02 * np.array([0, math.sin(k / 50), math.cos(k / 50)]))
        t0 = bus.now()
        controller.tick()
        spent = bus.now() - t0
        if spent < controller.period:
            bus.advance(controller.period - spent)
        now = set(chain.missing)
        missing.append(len(now))
        runs = {joint: runs.get(joint, 0) + 1 for joint in now}
        longest = max([longest, *runs.values()])
    return {
        "rate": ticks / (bus.now() - began),
        "missing": statistics.mean(missing),
        "longest": longest,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0-9", type=parse_ids)
    parser.add_argument("--ticks", type=int, default=1000)
    args = parser.parse_args()
    print(
        "| loss + corruption | connected | rate Hz (min / median) | missing per tick | "
        "longest missing run (ticks) |"
    )
    print("|---|---|---|---|---|")
    verdicts = []
    for rate in (0.01, 0.03, 0.05):
        results = [run(rate, seed, args.ticks) for seed in args.seeds]
        done = [r for r in results if r is not None]
        rates = [r["rate"] for r in done]
        longest = max((r["longest"] for r in done), default=0)
        print(
            f"| {rate:.0%} + {rate:.0%} | {len(done)}/{len(results)} | "
            f"{min(rates):.1f} / {statistics.median(rates):.1f} | "
            f"{statistics.mean(r['missing'] for r in done):.3f} | {longest} |"
        )
        if rate == 0.05:
            verdicts = [
                ("every seed connects", len(done) == len(results)),
                ("the loop holds >= 90 Hz", min(rates) >= 90.0),
                ("no servo missing > 3 ticks in a row", longest <= 3),
            ]
    print()
    for what, ok in verdicts:
        print(f"{'met' if ok else 'NOT met'}: {what} (5 % + 5 %)")


if __name__ == "__main__":
    main()
