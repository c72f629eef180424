"""`puppet style learn`: a style (ik.StyleModel) learned from recordings.

Every frame of every take is one example pose; its columns are the recording's
servo joints that the puppet's IK model has (the direct joints are left out).
Learning needs GPy (`pip install -e '.[style]'`); using a style needs only numpy.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import ik

from .. import files
from ..description import Puppet, load
from ..performance.recording import RecordingError, read_recording

MIN_FRAMES = 10


def add_commands(commands, puppets: str) -> None:
    """The `style` command's parser."""
    style = commands.add_parser("style", help="learn a style from recordings (style-based IK)")
    actions = style.add_subparsers(dest="action", required=True, metavar="ACTION")
    learn = actions.add_parser(
        "learn",
        help="learn a style from takes (CSV recordings)",
        description="Learn a scaled GPLVM of the takes' poses (Grochow et al. 2004): "
        "drags then keep the body in the takes' style (PinDragSolver(style=...)).",
    )
    learn.add_argument("takes", nargs="*", type=Path, help="recordings (CSV), one or more")
    learn.add_argument("--puppet", help=f"{puppets}; default: the takes' own")
    learn.add_argument("-o", "--output", type=Path, required=True, help="the style file to write")
    learn.add_argument("--latent", type=int, choices=(2, 3), default=2, help="latent dimensions")
    learn.add_argument("--iterations", type=int, default=400, help="optimiser iterations")
    learn.add_argument("--force", action="store_true", help="overwrite --output if it exists")


def cmd_style(args: argparse.Namespace) -> int:
    """`puppet style learn`: read and check the takes, learn, write the style."""
    poses, joints, puppet = _examples(args.takes, args.puppet)
    output = args.output
    if output.exists() and not args.force:
        raise RecordingError(f"{output}: already exists (give --force to overwrite it)")
    if args.iterations < 1:
        raise RecordingError(f"--iterations must be at least 1, not {args.iterations}")
    try:
        import GPy  # noqa: F401 (learn's, checked before the takes are worked on)
    except ImportError:
        raise RecordingError("learning a style needs GPy: pip install -e '.[style]'") from None
    from ik.style_learn import learn

    started, last = time.monotonic(), [0.0]

    def progress(done: int, total: int, objective: float) -> None:
        now = time.monotonic()
        if now - last[0] >= 1.0 or done == total:
            last[0] = now
            print(
                f"\rlearning {len(poses)} poses of {len(joints)} joints: {done}/{total} "
                f"iterations, -log likelihood {objective:.1f}, {now - started:.0f} s",
                end="", file=sys.stderr, flush=True,
            )  # fmt: skip

    style = learn(poses, joints, latent_dim=args.latent, iterations=args.iterations,
                  progress=progress)  # fmt: skip
    print(file=sys.stderr)
    try:
        with files.replacing(output) as temporary:
            style.save(temporary)
    except OSError as error:
        raise RecordingError(f"{output}: cannot write it ({error.strerror or error})") from None
    print(
        f"wrote {output}: a style of {puppet.name!r}, {len(joints)} joints, "
        f"{args.latent} latent dimensions, from {len(poses)} poses"
    )
    return 0


def _examples(takes: list[Path], given: str | None) -> tuple[np.ndarray, tuple, Puppet]:
    """(poses (N, D) rad, their joints, the puppet) of the takes, each checked: one
    puppet for all, the same IK joints in each, enough frames, every angle finite."""
    if not takes:
        raise RecordingError("no recordings given: name one or more takes (CSV)")
    recordings = [read_recording(path) for path in takes]
    names = {r.puppet for r in recordings}
    if len(names) > 1:
        raise RecordingError(f"the takes are of different puppets: {', '.join(sorted(names))}")
    puppet = load(given or recordings[0].puppet)
    if not given and puppet.name != recordings[0].puppet:
        raise RecordingError(f"the takes are of {recordings[0].puppet!r}, not {puppet.name!r}")
    if given and recordings[0].puppet != puppet.name:
        raise RecordingError(
            f"{takes[0]}: recorded on {recordings[0].puppet!r}, not {puppet.name!r}"
        )
    model = puppet.model
    joints = tuple(j for j in recordings[0].joints if j in model.joint_names)
    if not joints:
        raise RecordingError(f"{takes[0]}: none of its joints is in the model of {puppet.name!r}")
    blocks = []
    for path, recording in zip(takes, recordings, strict=True):
        if tuple(j for j in recording.joints if j in model.joint_names) != joints:
            raise RecordingError(f"{path}: its joints are not those of {takes[0]}")
        block = np.column_stack([recording.column(j) for j in joints])
        bad = np.argwhere(~np.isfinite(block))
        if len(bad):
            row, col = bad[0]
            raise RecordingError(f"{path}: row {row + 1} has no angle for {joints[col]} (NaN)")
        blocks.append(block)
    poses = np.vstack(blocks)
    if len(poses) < MIN_FRAMES:
        raise RecordingError(f"only {len(poses)} frames: a style needs at least {MIN_FRAMES}")
    return poses, joints, puppet


def load_style(path: str | Path, puppet: Puppet) -> ik.StyleModel:
    """A style file for `puppet`: StyleError naming the file when it is not one, or
    names a joint the puppet's model does not have."""
    style = ik.StyleModel.load(path)
    missing = [j for j in style.joint_names if j not in puppet.model.joint_names]
    if missing:
        raise ik.StyleError(f"{path}: joint {missing[0]!r} is not in {puppet.name!r}'s model")
    return style
