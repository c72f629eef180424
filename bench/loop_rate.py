"""Achieved control-loop rate and jitter with the marionette's servos on the simulated bus.

    python bench/loop_rate.py [--seconds 5]

Runs puppet.Controller in its own thread at 100 Hz and at 200 Hz against the
in-process simulated bus on the real-time clock (17 IK servos + the jaw, drag of
l_hand with both feet pinned, a target circling at 0.5 Hz), and prints the
achieved rate, the median and 99th-percentile deviation of the tick period from
nominal, the overruns, and the median CPU time of one tick (the reference: what
the loop must fit into one period).
"""

from __future__ import annotations

import argparse
import math
import statistics
import threading
import time

import numpy as np

import puppet


def run(rate_hz: float, seconds: float) -> dict[str, float]:
    description = puppet.load("marionette")
    chain, _ = puppet.open_chain(description, "sim", rate_hz=rate_hz)
    controller = puppet.Controller(description, chain, rate_hz=rate_hz, state_every=20)
    starts: list[float] = []
    controller.subscribe(lambda state: starts.append(state.time))
    controller.start()
    centre = description.model.link_pose(controller.state.commanded, "l_hand")[:3, 3]
    stop = threading.Event()

    def drive() -> None:
        begin = time.monotonic()
        while not stop.wait(0.02):
            phase = 2 * math.pi * 0.5 * (time.monotonic() - begin)
            controller.drag(
                "l_hand", centre + 0.02 * np.array([0, math.cos(phase), math.sin(phase)])
            )

    driver = threading.Thread(target=drive)
    driver.start()
    time.sleep(seconds)
    stop.set()
    driver.join()
    overruns = controller.state.timing.overruns
    controller.stop()
    chain.close()
    periods = np.diff(np.array(starts))
    deviation = np.abs(periods - 1.0 / rate_hz)
    return {
        "rate": (len(starts) - 1) / (starts[-1] - starts[0]),
        "median_dev": float(np.median(deviation)),
        "p99_dev": float(np.percentile(deviation, 99)),
        "overruns": overruns,
        "tick_cpu": tick_cost(rate_hz),
    }


def tick_cost(rate_hz: float, ticks: int = 300) -> float:
    """Median wall time of one synchronous tick on the virtual clock (no sleeping)."""
    description = puppet.load("marionette")
    bus = puppet.sim_bus(description, clock="virtual")
    chain, _ = puppet.open_chain(description, "sim", rate_hz=rate_hz, bus=bus, clock=bus.now)
    controller = puppet.Controller(description, chain, rate_hz=rate_hz, clock=bus.now)
    target = description.model.link_pose(controller.tick().commanded, "l_hand")[:3, 3]
    samples = []
    for k in range(ticks):
        controller.drag("l_hand", target + 0.02 * np.array([0, math.cos(k / 50), math.sin(k / 50)]))
        start = time.perf_counter()
        controller.tick()
        samples.append(time.perf_counter() - start)
        bus.advance(1.0 / rate_hz)
    return statistics.median(samples)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0)
    args = parser.parse_args()
    print("target Hz  achieved Hz  median |dT-T| ms  p99 |dT-T| ms  overruns  tick ms (period ms)")
    for rate in (100.0, 200.0):
        m = run(rate, args.seconds)
        print(
            f"{rate:9.0f}  {m['rate']:11.1f}  {m['median_dev'] * 1e3:16.3f}  "
            f"{m['p99_dev'] * 1e3:13.3f}  {m['overruns']:8d}  {m['tick_cpu'] * 1e3:7.2f} "
            f"({1e3 / rate:.1f})"
        )


if __name__ == "__main__":
    main()
