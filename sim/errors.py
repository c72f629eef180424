"""The simulator's one exception, for bad input to its own API."""


class SimError(ValueError):
    """Bad input to the simulator itself: an unknown model, a duplicate or out-of-range ID."""
