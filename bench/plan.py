"""Planning on marionette-shelf: `python bench/plan.py [--goals N]`.

Both feet pinned, the right hand from home to random reachable goals around the
shelf (in a box about it, not inside it, each one the link's IK reaches clear of
everything), one seeded plan each (seed k for goal k). Printed: how many plans
succeeded, the median and p95 planning time, and the medians of its split:
IK (the solver's steps), collision checks, the search's own time (OMPL and its
bookkeeping), shortcuts and timing. Target: median <= 2 s, success >= 95 %.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import ik
from puppet import description
from puppet.control.motion import Motion

AROUND = (np.array([0.02, -0.19, 0.12]), np.array([0.11, -0.05, 0.23]))  # m, world
NOT_GOALS = ("inside", "unreachable", "blocked")  # refused before any search: resampled


def goals(solver, start: np.ndarray, count: int, rng: np.random.Generator):
    """`count` random goals around the shelf that have a clear pose (ik.plan's first
    phase accepts them), with the plan of each: (goal, ik.Plan or ik.PlanError)."""
    out = []
    while len(out) < count:
        goal = rng.uniform(*AROUND)
        try:
            out.append((goal, ik.plan(solver, start, "r_hand", goal, seed=len(out))))
        except ik.PlanError as error:
            if error.reason not in NOT_GOALS:
                out.append((goal, error))
    return out


def through(puppet, start: np.ndarray, goal: np.ndarray) -> bool:
    """Whether the straight line from the hand at start to the goal crosses the shelf."""
    (shelf,) = puppet.obstacles
    a = puppet.model.kinematics(start).pose("r_hand")[:3, 3]
    return any(shelf.holds(a + (goal - a) * t) for t in np.linspace(0, 1, 200))


def summary(results) -> dict[str, float]:
    plans = [r for _, r in results if isinstance(r, ik.Plan)]
    if not plans:
        return {"runs": len(results), "success": 0.0}

    def median(field: str) -> float:
        return statistics.median(getattr(p.stats, field) for p in plans)

    total = [p.stats.total_s for p in plans]
    return {
        "runs": len(results),
        "success": len(plans) / len(results),
        "median_s": statistics.median(total),
        "p95_s": float(np.percentile(total, 95)),
        "ik_s": median("ik_s"),
        "collision_s": median("collision_s"),
        "search_s": median("search_s"),
        "smoothing_s": median("smoothing_s") + median("timing_s"),
        "samples": median("samples"),
    }


def markdown(rows: list[tuple[str, dict[str, float]]]) -> str:
    lines = [
        "| planning | goals | success | median (s) | p95 (s) | IK (s) | collision (s) "
        "| search (s) | shortcut + timing (s) | samples |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for case, s in rows:
        if "median_s" not in s:
            lines.append(f"| {case} | {s['runs']} | 0% | | | | | | | |")
            continue
        lines.append(
            f"| {case} | {s['runs']} | {s['success']:.0%} | {s['median_s']:.2f} "
            f"| {s['p95_s']:.2f} | {s['ik_s']:.2f} | {s['collision_s']:.2f} "
            f"| {s['search_s']:.2f} | {s['smoothing_s']:.2f} | {s['samples']:.0f} |"
        )
    return "\n".join(lines)


def run(count: int) -> list[tuple[str, dict[str, float]]]:
    """The table's rows: every goal, and those whose straight line crosses the shelf."""
    ik.kernel_ready(timeout=None)
    puppet = description.load("marionette-shelf")
    solver = Motion(puppet).solver
    ik.plan(solver, puppet.home, "r_hand", (0.06, -0.12, 0.14))  # imports and first calls
    results = goals(solver, puppet.home, count, np.random.default_rng(0))
    crossing = [(g, r) for g, r in results if through(puppet, puppet.home, g)]
    case = "marionette-shelf, feet pinned, r_hand from home"
    return [
        (case, summary(results)),
        ("... of those, straight line through the shelf", summary(crossing)),
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--goals", type=int, default=20, help="how many goals (default 20)")
    args = parser.parse_args()
    from puppet.control.controller import single_blas_thread

    single_blas_thread()
    began = time.perf_counter()
    print(markdown(run(args.goals)))
    print(f"\n`python bench/plan.py --goals {args.goals}`: {time.perf_counter() - began:.0f} s")


if __name__ == "__main__":
    main()
