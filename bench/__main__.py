"""Every benchmark, one Markdown table: `python -m bench [--quick]`.

Each row is a median and a p95 (microseconds) and its ratio against the
reference measured in the same run, interleaved:
- IK step: the lean SR step on Pinocchio + numpy (bench/lean_sr.py);
- IK scale: none (the growth from 10 to 5,000 links is the result);
- IK self-collision: the same step with the guard off;
- sim cycle: the same sync write + read through the SDK's own PortHandler on a
  serial stand-in that replays the status packets from memory;
- hw cycle: the bare SDK's GroupSyncWrite + GroupSyncRead on the same bus;
- and both against the cycle's wire time at 1 and 4 Mbps;
- planning (bench/plan.py): its own table, seconds per plan and their split.
Parts that need something absent (Pinocchio, example-robot-data) are skipped
with a line saying so; --quick takes fewer steps and cycles. bench/show_drift.py (a
show against a sound output, a minute long) runs on its own.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bus_cycle  # noqa: E402
import ik_step  # noqa: E402
import plan  # noqa: E402
import sim_cycle  # noqa: E402
from cpu_timing import Row, interleaved_samples, markdown  # noqa: E402


def bus_rows(quick: bool) -> list[Row]:
    cycles, repeats = (100, 7) if quick else (300, 15)
    n = 12
    mine, sdk_alone, wire = sim_cycle.moving_cycles(n)
    sim = _cycle_rows(
        "sim cycle", f"{n} moving servos, sync write + read, CPU",
        interleaved_samples(mine, sdk_alone, cycles, repeats), "SDK on a replaying port", wire,
    )  # fmt: skip
    n = 6
    bus, mine, bare = bus_cycle.cycles(n)
    wire = bus_cycle.wire_time(bus, mine)
    hw = _cycle_rows(
        "hw cycle", f"{n} servos, write_angles + read_angles, CPU",
        interleaved_samples(mine, bare, cycles, repeats), "bare SDK group calls", wire,
    )  # fmt: skip
    return sim + hw


def _cycle_rows(name: str, case: str, samples, reference: str, wire_s: float) -> list[Row]:
    """A cycle's rows: against its reference's median (same run), and against its wire
    time (s) at 1 and 4 Mbps."""
    ours, ref = ([t * 1e6 for t in side] for side in samples)
    return [
        Row(name, case, ours, reference, statistics.median(ref)),
        Row(name, case, ours, "wire at 1 Mbps", wire_s * 1e6),
        Row(name, case, ours, "wire at 4 Mbps", wire_s * 1e6 / 4),
    ]


def plot_growth(sizes, rows: list[Row], path: Path) -> None:
    """Load and step time against links, log-log, beside a line of slope 1."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    load = [r.median / 1e6 for r in rows if r.case.endswith("load")]
    step = [r.median / 1e6 for r in rows if r.case.endswith("step")]
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    ax.loglog(sizes, load, "o-", label="load the URDF (s)")
    ax.loglog(sizes, step, "s-", label="one IK step, compiled (s)")
    ax.loglog(sizes, [step[-1] * n / sizes[-1] for n in sizes], "k:", label="linear growth")
    ax.set_xlabel("links in the chain")
    ax.set_ylabel("seconds")
    ax.set_title("ik: load and step time of a chain (drag at the tip, pose pin mid-way)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer steps and cycles")
    parser.add_argument("--plot", type=Path, help="write the IK growth curves here (PNG)")
    args = parser.parse_args()
    from puppet.control.controller import single_blas_thread

    single_blas_thread()
    began = time.perf_counter()
    rows = ik_step.peer_rows(300 if args.quick else 1500)
    rows += ik_step.floating_rows(300 if args.quick else 1500)
    rows += ik_step.collision_rows(300 if args.quick else 1500)
    rows += ik_step.balance_rows(300 if args.quick else 1500)
    rows += ik_step.style_rows(300 if args.quick else 1500)
    sizes = (10, 100, 1000) if args.quick else (10, 100, 1000, 5000)
    scale = ik_step.scale_rows(sizes, steps=20 if args.quick else 60)
    rows += scale
    if args.plot:
        plot_growth(sizes, scale, args.plot)
    rows += bus_rows(args.quick)
    planning = plan.run(10 if args.quick else 20)
    print(markdown(rows))
    print()
    print(plan.markdown(planning))
    command = "python -m bench" + (" --quick" if args.quick else "")
    machine = platform.processor() or platform.machine()
    took = time.perf_counter() - began
    print(f"\n`{command}` on {machine}, Python {platform.python_version()}: {took:.0f} s")


if __name__ == "__main__":
    main()
