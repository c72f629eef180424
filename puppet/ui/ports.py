"""Where the web UI listens: checked before anything starts (and without viser, so that
the CLI can say so at once)."""

from __future__ import annotations

import ipaddress
import socket

from ..description import DescriptionError


class HttpPortError(DescriptionError):
    """The web UI cannot listen where it was asked to."""


def check_http_port(host: str, port: int) -> None:
    """HttpPortError naming the port when it cannot be listened on."""
    if not 0 < port < 65536:
        raise HttpPortError(f"HTTP port {port} is not a TCP port (1-65535)")
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        # As the server will: a port left in TIME_WAIT by a last run is free to listen on.
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind((host, port))
        except OSError as error:
            raise HttpPortError(
                f"cannot listen on {host}:{port} ({error.strerror or error})"
            ) from None


def is_loopback(host: str) -> bool:
    """Whether `host` is this machine only (localhost, 127.0.0.0/8, ::1): elsewhere,
    whoever reaches the page can move the puppet."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False
