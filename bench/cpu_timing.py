"""Timing helper shared by the bench scripts (run them as `python bench/NAME.py`)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def interleaved_samples(
    first: Callable[[], None], second: Callable[[], None], cycles: int, repeats: int
) -> tuple[list[float], list[float]]:
    """CPU seconds per call of two functions, `repeats` samples of `cycles` calls each,
    taken alternately so that both see the same load on a shared machine."""
    samples: tuple[list[float], list[float]] = ([], [])
    for _ in range(repeats):
        for run, out in zip((first, second), samples, strict=True):
            start = time.process_time()
            for _ in range(cycles):
                run()
            out.append((time.process_time() - start) / cycles)
    return samples


def interleaved_medians(
    first: Callable[[], None], second: Callable[[], None], cycles: int, repeats: int
) -> tuple[float, float]:
    """Median CPU seconds per call of two functions (interleaved_samples)."""
    a, b = interleaved_samples(first, second, cycles, repeats)
    return statistics.median(a), statistics.median(b)


class Row:
    """One line of a benchmark table: samples (microseconds) against a reference's
    median measured in the same run (None: the row is a reference, or has none)."""

    def __init__(self, bench: str, case: str, samples, reference: str = "", ref=None):
        import numpy as np

        samples = np.asarray(samples, dtype=float)
        self.bench, self.case, self.reference = bench, case, reference
        self.median = float(np.median(samples))
        self.p95 = float(np.percentile(samples, 95))
        self.ratio = None if ref is None else self.median / ref


def markdown(rows: list[Row]) -> str:
    """The rows as one Markdown table (microseconds; ratio = median / reference median)."""
    lines = [
        "| benchmark | case | median (us) | p95 (us) | reference | ratio |",
        "|---|---|---:|---:|---|---:|",
    ]
    for r in rows:
        ratio = "" if r.ratio is None else f"{r.ratio:.2f}"
        lines.append(
            f"| {r.bench} | {r.case} | {_us(r.median)} | {_us(r.p95)} | {r.reference} | {ratio} |"
        )
    return "\n".join(lines)


def _us(value: float) -> str:
    return f"{value:,.0f}" if value >= 100 else f"{value:.1f}"
