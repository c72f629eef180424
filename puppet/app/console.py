"""The `puppet` console script: Ctrl-C is one line from the very first moment.

Importing the CLI pulls in numpy, scipy and the URDF stack, which takes a
second; a Ctrl-C meanwhile waits for the import it lands in to finish
(puppet.app.interrupts), then prints one line and exits 130, and puppet.app.cli.main
takes over from there.
"""

from __future__ import annotations

import os
import signal
import sys

from . import interrupts


def main(argv: list[str] | None = None) -> int:
    interrupts.install()  # before the imports: a Ctrl-C waits for the import it lands in
    try:
        from .cli import main as run

        if interrupts.INTERRUPTED.is_set():  # put off until the import had ended
            raise KeyboardInterrupt
    except BaseException:
        if not interrupts.INTERRUPTED.is_set():
            raise
        _leave()
    try:
        code = run(argv)
    except KeyboardInterrupt:  # between the imports and the CLI's own handling
        interrupts.leaving()
        print("puppet: interrupted", file=sys.stderr, flush=True)
        code = 130
    # Done, and said so: a Ctrl-C now (or one put off during an import) would only cut
    # the exit short, and kill the process by SIGINT instead of its exit code.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    return code


def _leave() -> None:
    interrupts.leaving()
    print("puppet: interrupted", file=sys.stderr, flush=True)
    # Nothing is open yet (no port, no servo): leave at once. A normal exit could die of
    # SIGINT after all, where the interrupt cut a module's import short.
    os._exit(130)


if __name__ == "__main__":
    sys.exit(main())
