"""The hardware layer's exceptions. Messages are one sentence naming the port, ID or joint."""

from __future__ import annotations


class BusError(Exception):
    """The bus cannot do what was asked: no port, no permission, nobody answers."""


class ServoError(BusError):
    """A servo reports a hardware error (or the wrong model): carries its ID and flags."""

    def __init__(
        self,
        message: str,
        *,
        id: int,
        flags: frozenset[str] = frozenset(),
        joint: str | None = None,
    ) -> None:
        super().__init__(message)
        self.id, self.flags, self.joint = id, frozenset(flags), joint


class SpecError(ValueError):
    """A ServoSpec that cannot work: unknown model or item, limits outside the servo."""
