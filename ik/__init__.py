"""ik: kinematic models from URDF and Yamane & Nakamura's pin-and-drag solver.

Knows nothing of servos. Units: rad and m; poses are (4, 4) world-frame arrays.
"""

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
from .errors import ModelError, SolverError
from .model import BASE_COORDS, Kinematics, Model, load_urdf
from .solver import (
    PinDragSolver,
    PinView,
    SolverOptions,
    StepReport,
    check_position,
    check_rotation,
)

__all__ = [
    "BASE_COORDS",
    "DiagonalRows",
    "Drag",
    "JointLimits",
    "JointTargets",
    "Kinematics",
    "LinkTask",
    "Model",
    "ModelError",
    "PinDragSolver",
    "PinView",
    "Posture",
    "Rows",
    "SolverError",
    "SolverOptions",
    "StepReport",
    "check_position",
    "check_rotation",
    "load_urdf",
    "pose_error",
]
