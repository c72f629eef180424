"""`puppet plan`: a collision-free move of one link (or to a keyframe), as a recording.

The move starts at home (or --from KEYFRAME) and ends with the link at --to X Y Z
(world, m; --orientation R P Y in rad, URDF's roll-pitch-yaw) or in the keyframe
--to-keyframe NAME; the rest of the body is posed by the puppet's own IK with its
pins, limits, style and balance, around the description's [[obstacle]] entries
and the puppet itself (ik.plan). The recording has "planned" columns that
`puppet play` plays. A goal inside an obstacle, out of reach, or with no path in
time is one line and exit 2, and no file is written.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from ..performance.keyframes import KeyframeStore
from ..performance.planning import MovePlanner
from ..performance.recording import check_new, write_recording
from .common import UsageError, load_checked

MAX_TIMEOUT_S = 600.0


def add_commands(commands, puppets: str, number) -> None:
    """The `plan` command's parser; `number` makes a checked number type (common.number)."""
    plan = commands.add_parser(
        "plan",
        help="a collision-free move of a link (or to a keyframe), as a recording",
        description="Plan a move around the description's obstacles and the puppet "
        "itself (RRT-Connect, each pose by the puppet's IK); write it as a recording "
        "that `puppet play` plays.",
    )
    plan.add_argument("puppet", nargs="?", default="marionette", help=puppets)
    plan.add_argument("--link", help="the link to move (required with --to)")
    plan.add_argument(
        "--to", nargs=3, type=number(np.isfinite, "a number (m)"), metavar=("X", "Y", "Z"),
        help="where the link goes, world frame (m)",
    )  # fmt: skip
    plan.add_argument(
        "--orientation", nargs=3, type=number(np.isfinite, "an angle (rad)"),
        metavar=("R", "P", "Y"), help="and how it is turned there (rad, roll pitch yaw)",
    )  # fmt: skip
    plan.add_argument("--to-keyframe", metavar="NAME", help="end in this keyframe instead")
    plan.add_argument("--from", dest="start", metavar="KEYFRAME", help="start here (default home)")
    plan.add_argument("-o", "--output", required=True, help="the recording to write (CSV)")
    seconds = number(lambda v: 0 < v <= MAX_TIMEOUT_S, f"seconds in (0, {MAX_TIMEOUT_S:g}]")
    plan.add_argument(
        "--timeout", type=seconds, default=5.0, metavar="S",
        help="give up after this long (default 5 s)",
    )  # fmt: skip
    plan.add_argument(
        "--seed", type=number(lambda v: v >= 0 and v == int(v), "a whole number >= 0"),
        default=0, metavar="N", help="the search's seed: the same seed, the same plan",
    )  # fmt: skip
    plan.add_argument("--keyframes", help="keyframe file (default: the puppet's)")
    plan.add_argument("--force", action="store_true", help="overwrite --output if it exists")


def cmd_plan(args: argparse.Namespace) -> int:
    """Check everything, plan, write the recording."""

    _check_goal_args(args)
    puppet = load_checked(args.puppet)
    check_new(args.output, args.force)
    store = KeyframeStore(puppet, args.keyframes)
    planner = MovePlanner(puppet)
    layout = planner.layout
    start = layout.from_model(np.zeros(len(layout.joints)), puppet.home)
    for joint, angle in puppet.direct_home.items():
        start[layout.slot(joint)] = angle
    if args.start is not None:
        start = store.vector(args.start, start)
    if args.link is not None:
        puppet.model.link_index(args.link)  # an unknown link is named before any search
    progress = ProgressLine()
    try:
        if args.to_keyframe is not None:
            goal = store.vector(args.to_keyframe, start)
            move = planner.to_pose(
                start, goal, timeout=args.timeout, seed=int(args.seed), progress=progress
            )
        else:
            orientation = None if args.orientation is None else _rotation(args.orientation)
            move = planner.to_place(
                start, args.link, args.to, orientation, timeout=args.timeout,
                seed=int(args.seed), progress=progress,
            )  # fmt: skip
    finally:
        progress.done()
    goal_text = args.to_keyframe or " ".join(f"{x:g}" for x in args.to)
    meta = {"plan": f"{move.link} to {goal_text}"}
    recording = move.recording(puppet, layout.joints, meta)
    write_recording(args.output, recording, force=args.force)
    stats = move.plan.stats
    print(
        f"wrote {args.output}: {move.link} to {goal_text}, {recording.duration:.2f} s, "
        f"{len(recording.times)} rows; planned in {stats.total_s:.2f} s "
        f"({stats.samples} samples, {len(move.plan.waypoints)} waypoints)"
    )
    return 0


def _check_goal_args(args: argparse.Namespace) -> None:
    if (args.to is None) == (args.to_keyframe is None):
        raise UsageError("give one goal: --to X Y Z (with --link) or --to-keyframe NAME")
    if args.to is not None and args.link is None:
        raise UsageError("--to needs --link: the link that goes there")
    if args.orientation is not None and args.to is None:
        raise UsageError("--orientation goes with --to (a keyframe sets its own)")


def _rotation(rpy) -> np.ndarray:
    from ik.shapes import world_pose

    return world_pose((0.0, 0.0, 0.0), rpy)[:3, :3]


class ProgressLine:
    """A progress line on stderr while the search runs (a terminal only)."""

    def __init__(self) -> None:
        self.shown = False
        self.began = time.monotonic()

    def __call__(self, samples: int, seconds: float) -> None:
        if sys.stderr.isatty():
            sys.stderr.write(f"\rplanning: {samples} samples, {seconds:.1f} s ")
            sys.stderr.flush()
            self.shown = True

    def done(self) -> None:
        if self.shown:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()
