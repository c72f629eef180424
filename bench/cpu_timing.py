"""Timing helper shared by the bench scripts (run them as `python bench/NAME.py`)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def interleaved_medians(
    first: Callable[[], None], second: Callable[[], None], cycles: int, repeats: int
) -> tuple[float, float]:
    """Median CPU seconds per call of two functions, sampled alternately so that both
    see the same load on a shared machine."""
    samples: tuple[list[float], list[float]] = ([], [])
    for _ in range(repeats):
        for run, out in zip((first, second), samples, strict=True):
            start = time.process_time()
            for _ in range(cycles):
                run()
            out.append((time.process_time() - start) / cycles)
    return statistics.median(samples[0]), statistics.median(samples[1])
