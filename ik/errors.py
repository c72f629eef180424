"""The exceptions of the ik package."""


class ModelError(ValueError):
    """A kinematic model is malformed, or a name does not exist in it."""


class SolverError(ValueError):
    """A solver was given an input it cannot use (a NaN target, an unknown axes mode)."""
