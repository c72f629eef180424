"""What a recording costs and what a crash loses.

    python bench/recording.py [--kills 5] [--ticks 2000]

1. Crash loss: a teleop recorder (the marionette on the simulated bus, dragged
   at 100 Hz) is killed with SIGKILL after 1-2 s, again and again; the loss is
   the time between the last row the loop queued (printed by the child after
   every tick) and the last row on disk. Target: at most 100 ms.
2. Loop cost: the controller's tick on the virtual-clock bus with and without
   a StateRecorder subscribed (the loop only converts and queues the row; the
   writer thread formats, writes and flushes). Reported as medians and their
   ratio, interleaved in one run.
3. Round trip: a scripted teleop drag recorded and played back; the worst
   measured sample against the test's bound, max(2 servo ticks, one control
   period of motion at the recorded speed), after aligning in time.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
# The crash test's recorder: it prints the time of each row the loop queued.
from tests.puppet.test_recording import RECORDER as CHILD  # noqa: E402


def crash_loss(folder: Path, run: int, rng: np.random.Generator) -> float:
    """ms of rows queued but not on disk when the recorder was killed."""
    from puppet.performance.recording import TruncatedRowWarning, read_recording

    path = folder / f"kill{run}.csv"
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(path)], stdout=subprocess.PIPE)
    child.stdout.readline()
    time.sleep(rng.uniform(1.0, 2.0))
    os.kill(child.pid, signal.SIGKILL)
    printed = child.stdout.read().split()
    child.wait()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TruncatedRowWarning)
        recording = read_recording(path)
    return 1000 * (float(printed[-1]) - recording.times[-1])


def tick_cost(ticks: int, folder: Path) -> tuple[float, float]:
    """Median tick time (µs) without and with a recorder, interleaved in blocks."""
    from puppet.performance.recorder import StateRecorder
    from tests.puppet.conftest import virtual_controller

    controller, bus = virtual_controller()
    hand = controller.model.link_pose(controller.state.commanded, "l_hand")[:3, 3]
    plain, recorded = [], []
    recorder = None
    for block in range(ticks // 100):
        if block % 2:
            recorder = StateRecorder(controller, folder / f"cost{block}.csv")
        for k in range(100):
            controller.drag("l_hand", hand + [0, 0.02 * np.sin(k / 10), 0])
            start = time.perf_counter()
            controller.tick()
            (recorded if recorder else plain).append(time.perf_counter() - start)
            bus.advance(controller.period)
        if recorder is not None:
            recorder.stop()
            recorder = None
    return 1e6 * float(np.median(plain)), 1e6 * float(np.median(recorded))


def round_trip(folder: Path) -> tuple[float, float]:
    """The test's round trip (tests/puppet/test_playback.py): the sample nearest its
    bound, (error, bound) in servo ticks."""
    from tests.puppet.conftest import virtual_controller
    from tests.puppet.test_playback import round_trip as measure

    controller, bus = virtual_controller()
    _, errors, bounds = measure(controller, bus, folder / "drag.csv")
    tick = max(spec.servo.rad_per_tick for spec in controller.puppet.servos)
    worst = np.unravel_index(np.argmax(errors / bounds), errors.shape)
    return errors[worst] / tick, bounds[worst] / tick


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kills", type=int, default=5)
    parser.add_argument("--ticks", type=int, default=2000)
    args = parser.parse_args()
    rng = np.random.default_rng(1)
    with tempfile.TemporaryDirectory() as folder:
        losses = [crash_loss(Path(folder), k, rng) for k in range(args.kills)]
        print(
            f"SIGKILL loss over {args.kills} kills: median {round(np.median(losses)):d} ms, "
            f"max {round(max(losses)):d} ms (target <= 100 ms)"
        )
        plain, recorded = tick_cost(args.ticks, Path(folder))
        print(
            f"tick median: {plain:.0f} us without a recorder, {recorded:.0f} us with one "
            f"(ratio {recorded / plain:.2f})"
        )
        worst, allowed = round_trip(Path(folder))
    print(
        f"round trip: the worst sample is {worst:.2f} ticks off where "
        f"max(2 ticks, a period of motion) allows {allowed:.2f} (ratio {worst / allowed:.2f})"
    )


if __name__ == "__main__":
    main()
