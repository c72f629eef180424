"""python -m sim: serve simulated servos on a pty until Ctrl-C.

    python -m sim --model XL330-M288 --ids 1-12 [--protocol 2.0] [--baud 1000000]

Prints the device path on the first line of stdout, so any Dynamixel program
(DYNAMIXEL Wizard, the SDK examples, `puppet --port <path>`) can open it.
"""

from __future__ import annotations

import argparse
import sys

from .bus import SimBus
from .control_table import MODELS
from .errors import SimError
from .port import serve_until_signalled
from .servo import SimServo


def parse_ids(text: str) -> list[int]:
    """IDs from text like 1-12 or 1,3,5-7, sorted; SimError naming the bad part."""
    ids: set[int] = set()
    for part in text.split(","):
        low, _, high = part.strip().partition("-")
        try:
            first, last = int(low), int(high or low)
        except ValueError:
            raise SimError(f"--ids: {part.strip()!r} is not an ID or a range like 1-12") from None
        if first > last:
            raise SimError(f"--ids: range {part.strip()!r} runs backwards")
        ids.update(range(first, last + 1))
    return sorted(ids)


def _arguments(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m sim", description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="XL330-M288", help=f"one of {', '.join(MODELS)}")
    parser.add_argument("--ids", default="1-12", help="IDs, e.g. 1-12 or 1,3,5-7")
    parser.add_argument("--protocol", type=float, default=2.0, choices=(1.0, 2.0))
    parser.add_argument("--baud", type=int, default=1_000_000, help="bits per second")
    parser.add_argument(
        "--clock",
        choices=("real", "virtual"),
        default="real",
        help="real: servos move in wall-clock time (default)",
    )
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = _arguments(argv)
    try:
        servos = [SimServo(id_, args.model) for id_ in parse_ids(args.ids)]
        bus = SimBus(servos, protocol=args.protocol, baudrate=args.baud, clock=args.clock)
    except SimError as error:
        print(f"python -m sim: error: {error}", file=sys.stderr)
        return 2
    banner = (
        f"{len(servos)} x {args.model}, IDs {args.ids}, Protocol {args.protocol}, "
        f"{args.baud} bps, on {{path}}; Ctrl-C stops"
    )
    serve_until_signalled(bus, banner)
    return 0


if __name__ == "__main__":
    sys.exit(main())
