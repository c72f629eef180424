"""Where the user's files go, and how a file is replaced without losing the old one.

user_folder(): the per-user data folder (platformdirs: ~/.local/share/puppet on
Linux, ~/Library/Application Support/puppet on macOS, %LOCALAPPDATA%\\puppet on
Windows), for what belongs to a bundled puppet but is the user's, such as its
keyframes: the package's own folder may be read-only, and is replaced by an
upgrade.

replacing(path): a temporary file beside `path` that replaces it only once it is
written whole, so that a crash or a full disk never leaves half a file; it gets
the permissions a file made with open() would (the user's umask), or those of
the file it replaces, not the 0600 of a temporary file.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path

import platformdirs

APP = "puppet"


def user_folder(*parts: str) -> Path:
    """The user's data folder for puppet (platformdirs), or a folder inside it; not made."""
    return Path(platformdirs.user_data_dir(APP, appauthor=False)).joinpath(*parts)


@contextlib.contextmanager
def replacing(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary file's path beside `path`; when the block ends without an
    error, the file takes `path`'s place (module docstring). OSError if the
    temporary file cannot be made or moved; `path` is untouched then."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path()
    handle, name = tempfile.mkstemp(prefix=f".{path.name}.", dir=folder)
    os.close(handle)
    temporary = Path(name)
    try:
        yield temporary
        os.chmod(temporary, _mode_for(path))
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)


def _mode_for(path: Path) -> int:
    """The permission bits of the file at `path`, or those a new file gets there."""
    try:
        return stat.S_IMODE(path.stat().st_mode)
    except FileNotFoundError:
        return 0o666 & ~_umask()


def _umask() -> int:
    """The process's umask: Linux says it in /proc; elsewhere it is read by setting it,
    briefly (os.umask has no way to only read it)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except OSError:
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask
