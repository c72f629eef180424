"""Where a compiled IK tick goes, warm and cold: the tick, the kernel alone, drag() alone.

    python bench/tick_parts.py [--case g1] [--priority pins_first] [--ticks 2000]

One control tick as the controller calls it (`drag()` with a new target, then
`step()`) on a benchmark case (bench/robots.py), timed with nothing between
ticks (warm: the tick's code and data stay in the caches) and with another
workload between them (cold), as in `python -m bench`, where the numpy step
runs between ours: touching 4 MB of data, a Python-only workload (JSON round
trips), or the numpy step itself. For each, the median microseconds of the
whole tick, of the compiled kernel's entry point called alone on the tick's
arguments, and of `drag()` alone (the rest of the tick is the step's Python
and the kernel's argument unboxing). What a cold tick pays beyond a warm one
shows whether it is data (the first workload) or code (the others).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import robots  # noqa: E402
from ik_step import Ours, path  # noqa: E402

import ik  # noqa: E402
from puppet.control.controller import single_blas_thread  # noqa: E402

WORKLOADS = ("none", "4 MB of data", "Python (JSON)", "the numpy step")


def timed(call, kind: str, k: int, other: Ours, junk) -> float:
    """Seconds of call() after the workload `kind` ("none": nothing)."""
    if kind == "4 MB of data":
        junk[::8] += 1.0  # one float of each 64-byte line
    elif kind == "Python (JSON)":
        for _ in range(3):
            json.loads(json.dumps({"a": list(range(200)), "b": {str(i): i for i in range(100)}}))
    elif kind == "the numpy step":
        other.tick(path(k % 600))
    t0 = time.perf_counter()
    call()
    return time.perf_counter() - t0


def kernel_call(ours: Ours):
    """The kernel's entry point and the arguments of the tick's call (captured by
    wrapping CompiledStep's entry point for one tick)."""
    compiled = ours.solver.compiled_step
    entry, seen = compiled._entry, []
    compiled._entry = lambda *args: (seen.append(args), entry(*args))
    ours.tick(path(0))
    compiled._entry = entry
    return entry, seen[0]


def medians(ours: Ours, other: Ours, ticks: int, junk) -> dict[str, tuple[float, ...]]:
    """{workload: median us of the tick, the kernel alone and drag() alone}. "none"
    runs alone (only the three calls, in turn: warm, as in a tight loop); the other
    workloads take turns tick by tick, so that the machine's drifting speed touches
    them alike."""
    entry, args = kernel_call(ours)
    times = {kind: ([], [], []) for kind in WORKLOADS}
    for kinds in (WORKLOADS[:1], WORKLOADS[1:]):
        for k in range(ticks):
            offset = path(k % 600)
            calls = (
                lambda offset=offset: ours.tick(offset),
                lambda: entry(*args),
                lambda offset=offset: ours.solver.drag(ours.case.drag, ours.start + offset),
            )
            for kind in kinds:
                for call, out in zip(calls, times[kind], strict=True):
                    out.append(timed(call, kind, k, other, junk))
    return {kind: tuple(statistics.median(x) * 1e6 for x in t) for kind, t in times.items()}


def main() -> None:
    import numpy as np

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default="g1", help="g1, human, talos or panda")
    parser.add_argument("--priority", default="pins_first", choices=("drag_first", "pins_first"))
    parser.add_argument("--ticks", type=int, default=2000)
    args = parser.parse_args()
    cases = {c.name: c for c in robots.peer_cases()}
    if args.case not in cases:
        parser.error(f"no case {args.case!r} (example-robot-data has {sorted(cases)})")
    case = cases[args.case]
    single_blas_thread()
    ik.kernel_ready(timeout=None)
    model = ik.load_urdf(case.urdf)
    ours = Ours(case, model, args.priority, True)
    other = Ours(case, model, args.priority, False)
    for k in range(300):  # past the start, as python -m bench's medians are
        ours.tick(path(k))
        other.tick(path(k))
    junk = np.zeros(4 << 17)  # 4 MB
    print(f"{case.name} ({model.nv}), {args.priority}: median us over {args.ticks} ticks\n")
    print("| between ticks | tick | kernel alone | drag() alone | rest of the tick |")
    print("|---|---:|---:|---:|---:|")
    for kind, (tick, kernel, drag) in medians(ours, other, args.ticks, junk).items():
        rest = tick - kernel - drag
        print(f"| {kind} | {tick:.1f} | {kernel:.1f} | {drag:.1f} | {rest:.1f} |")


if __name__ == "__main__":
    main()
