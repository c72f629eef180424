"""ik: kinematic models from URDF and Yamane & Nakamura's pin-and-drag solver.

Knows nothing of servos. Units: rad and m; poses are (4, 4) world-frame arrays.
"""

from pathlib import Path

from . import kernel_cache  # registers the kernel's loader with kernel_state
from .constraints import (
    DiagonalRows,
    Drag,
    JointLimits,
    JointTargets,
    LinkTask,
    Posture,
    Rows,
    pose_error,
)
from .errors import ModelError, PlanError, SolverError
from .kernel_state import kernel_ready, warm_up
from .model import BASE_COORDS, Kinematics, Model, load_urdf
from .planner import Plan, PlanStats, plan
from .shapes import Obstacle, Shape
from .solver import (
    PinDragSolver,
    PinView,
    SolverOptions,
    StepReport,
    check_position,
    check_rotation,
)
from .style import StyleError, StyleModel

EXAMPLES = Path(__file__).parent / "models"
"""Bundled example URDFs: EXAMPLES / "humanoid.urdf" (30 joints, with mimic joints)."""

__all__ = [
    "EXAMPLES",
    "BASE_COORDS",
    "DiagonalRows",
    "Drag",
    "JointLimits",
    "JointTargets",
    "Kinematics",
    "LinkTask",
    "Model",
    "Obstacle",
    "ModelError",
    "PinDragSolver",
    "PinView",
    "Plan",
    "PlanError",
    "PlanStats",
    "Posture",
    "Rows",
    "Shape",
    "SolverError",
    "SolverOptions",
    "StepReport",
    "StyleError",
    "StyleModel",
    "check_position",
    "check_rotation",
    "kernel_cache",
    "kernel_ready",
    "load_urdf",
    "plan",
    "pose_error",
    "warm_up",
]
