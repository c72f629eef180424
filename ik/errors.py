"""The exceptions of the ik package."""


class ModelError(ValueError):
    """A kinematic model is malformed, or a name does not exist in it."""


class SolverError(ValueError):
    """A solver was given an input it cannot use (a NaN target, an unknown axes mode)."""


class PlanError(SolverError):
    """A plan (ik.plan) that cannot be made. `reason`: "start" (the start pose breaks
    the plan's check), "inside" (the goal is inside an obstacle), "unreachable",
    "blocked" (no clear pose holds the link at the goal) or "timeout" (no path in
    time)."""

    def __init__(self, reason: str, message: str) -> None:
        super().__init__(message)
        self.reason = reason
