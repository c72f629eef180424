"""The `puppet` console script: Ctrl-C is one line from the very first moment.

Importing the CLI pulls in numpy, scipy and the URDF stack, which takes a
second; a Ctrl-C meanwhile would print a traceback. Here it prints one line and
exits 130 instead, and puppet.cli.main takes over from there.
"""

from __future__ import annotations

import os
import sys


def main(argv: list[str] | None = None) -> int:
    try:
        from .cli import main as run
    except KeyboardInterrupt:
        print("puppet: interrupted", file=sys.stderr, flush=True)
        # Nothing is open yet (no port, no servo): leave at once. A normal exit could
        # die of SIGINT after all, when the interrupt cut a module's import short.
        os._exit(130)
    return run(argv)


if __name__ == "__main__":
    sys.exit(main())
