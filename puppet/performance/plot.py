"""A recording as a figure: joint angles over time, one panel per limb.

Limbs are the puppet's kinematic tree cut at its branch points: each panel
holds a chain of joints between two branchings (a leg, the spine, an arm, the
neck), titled by its first joint and the link it ends on; the servos outside the IK share one
panel. Each joint's range is shaded in its colour, and where the recording
moves a joint faster than its speed limit the samples are marked with a red x.
"""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")  # files only: no display needed, and no GUI toolkit imported

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..control.joints import JointLayout  # noqa: E402
from ..description import Puppet  # noqa: E402
from .recording import Recording  # noqa: E402

SIZE_IN = (13.0, 7.5)  # a laptop screen at 100 dpi
DPI = 100


def limbs(puppet: Puppet) -> list[tuple[str, list[str]]]:
    """(title, joints) per limb: unbranched chains of the tree, root side first."""
    model = puppet.model
    joints = [j for j in model.joint_names if j not in puppet.passive]
    parent: dict[str, str | None] = {}
    for joint in joints:
        upstream = [j for j in joints if j != joint and model.moves(j, model.child_link(joint))]
        # the nearest upstream joint is the one that the most others also move
        parent[joint] = max(upstream, key=lambda j: _depth(model, joints, j), default=None)
    children: dict[str | None, list[str]] = {}
    for joint in joints:
        children.setdefault(parent[joint], []).append(joint)
    chains: list[tuple[str, list[str]]] = []
    starts = list(children.get(None, []))
    while starts:
        chain = [starts.pop(0)]
        while len(children.get(chain[-1], [])) == 1:
            chain.append(children[chain[-1]][0])
        starts.extend(children.get(chain[-1], []))
        chains.append((f"{chain[0]} \u2192 {model.child_link(chain[-1])}", chain))
    if puppet.direct:
        chains.append(("outside the IK", list(puppet.direct)))
    return chains


def _depth(model, joints: list[str], joint: str) -> int:
    return sum(model.moves(j, model.child_link(joint)) for j in joints if j != joint)


def speed_violations(recording: Recording, layout: JointLayout) -> dict[str, np.ndarray]:
    """joint -> times (s) of the samples reached faster than its speed limit."""
    if len(recording.times) < 2:
        return {}
    dt = np.diff(recording.times)
    found = {}
    for joint in recording.joints:
        if joint not in layout.joints:
            continue
        speed = np.abs(np.diff(recording.column(joint))) / dt
        fast = speed > layout.speed[layout.slot(joint)] * (1 + 1e-6)
        if fast.any():
            found[joint] = recording.times[1:][fast]
    return found


def plot(recording: Recording, puppet: Puppet, output: str | os.PathLike) -> int:
    """Write the figure to `output` (PNG); the number of panels."""
    drawn, panels = figure_of(recording, puppet)
    drawn.savefig(output, format="png")
    plt.close(drawn)
    return panels


def figure_of(recording: Recording, puppet: Puppet):
    """(the matplotlib Figure of `recording`, its number of panels); close it after use.
    Each panel's legend stands beside it, not over its lines."""
    layout = JointLayout.of(puppet)
    groups = [
        (title, [j for j in joints if j in recording.joints]) for title, joints in limbs(puppet)
    ]
    groups = [(title, joints) for title, joints in groups if joints]
    columns = 2 if len(groups) > 3 else 1
    rows = -(-len(groups) // columns)
    figure, axes = plt.subplots(rows, columns, figsize=SIZE_IN, dpi=DPI, sharex=True, squeeze=False)
    fast = speed_violations(recording, layout)
    t = recording.times - recording.times[0]
    for ax, (title, joints) in zip(axes.flat, groups, strict=False):
        for colour, joint in zip(
            plt.rcParams["axes.prop_cycle"].by_key()["color"] * 4, joints, strict=False
        ):
            k = layout.slot(joint)
            ax.axhspan(layout.lower[k], layout.upper[k], color=colour, alpha=0.08, lw=0)
            ax.plot(t, recording.column(joint), color=colour, lw=1.4, label=joint)
            if joint in fast:
                marks = np.isin(recording.times, fast[joint])
                ax.plot(t[marks], recording.column(joint)[marks], "x", color="red", ms=5)
        ax.set_title(title, fontsize=10, loc="left")
        ax.set_ylabel("rad")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    for ax in list(axes.flat)[len(groups) :]:
        ax.set_visible(False)
    for column in range(columns):  # the lowest panel shown in each column gets the time axis
        shown = [ax for ax in axes[:, column] if ax.get_visible()]
        shown[-1].set_xlabel("time (s)")
        shown[-1].tick_params(labelbottom=True)
    marked = f"; red x: faster than the speed limit ({len(fast)} joints)" if fast else ""
    figure.suptitle(
        f"{recording.puppet}: {recording.source} angles, {recording.duration:.2f} s, "
        f"ranges shaded{marked}",
        fontsize=11,
    )
    figure.tight_layout()
    return figure, len(groups)
