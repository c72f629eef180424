"""hw.status: what a status packet carries back, whichever protocol sent it."""

from __future__ import annotations

from typing import NamedTuple

ALERT = 0x80  # Protocol 2.0 ERR byte: the servo has a hardware error


class Status(NamedTuple):
    """A status packet's ERR byte and data (bytes, little-endian)."""

    error: int
    data: bytes

    def value(self, signed: bool = False, offset: int = 0, size: int | None = None) -> int:
        chunk = self.data[offset : offset + (size or len(self.data) - offset)]
        return int.from_bytes(chunk, "little", signed=signed)
