"""Writes the bundled show's clip, puppet/models/marionette-hello.ogg: six seconds of
synthesised speech-like syllables (a voiced buzz through two vowel formants, each
syllable with its own pitch contour and loudness), the same bytes' worth of sound
on every run (fixed seed).

    python scripts/hello_audio.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import soundfile

RATE = 16_000
LENGTH = 6.0  # s
# (start s, length s, vowel formants Hz, loudness): "hel-lo", "how are you", "bye-bye"
SYLLABLES = [
    (0.60, 0.22, (530, 1840), 0.8), (0.86, 0.38, (570, 840), 1.0),
    (1.90, 0.20, (660, 1720), 0.7), (2.14, 0.22, (730, 1090), 0.9), (2.42, 0.34, (300, 870), 1.0),
    (3.40, 0.18, (270, 2290), 0.6), (3.62, 0.30, (640, 1190), 0.9),
    (4.60, 0.26, (730, 1090), 1.0), (5.00, 0.40, (640, 1190), 0.8),
]  # fmt: skip
OUT = Path(__file__).resolve().parent.parent / "puppet" / "models" / "marionette-hello.ogg"


def syllable(length: float, formants: tuple[int, int], pitch: float) -> np.ndarray:
    t = np.arange(int(length * RATE)) / RATE
    f0 = pitch * (1.1 - 0.2 * t / length)  # the pitch falls through a syllable
    phase = 2 * np.pi * np.cumsum(f0) / RATE
    sound = np.zeros_like(t)
    for harmonic in range(1, 30):
        frequency = harmonic * f0
        gain = sum(np.exp(-(((frequency - f) / 120.0) ** 2)) for f in formants) / harmonic**0.5
        sound += gain * np.sin(harmonic * phase)
    envelope = np.sin(np.pi * t / length) ** 0.6  # a soft onset and release
    return sound * envelope


def main() -> None:
    rng = np.random.default_rng(7)
    clip = np.zeros(int(LENGTH * RATE))
    for start, length, formants, loud in SYLLABLES:
        part = syllable(length, formants, 130 + 30 * rng.random())
        at = int(start * RATE)
        clip[at : at + len(part)] += loud * part / np.max(np.abs(part))
    clip += 0.002 * rng.standard_normal(len(clip))  # a quiet room, not digital silence
    clip = 0.7 * clip / np.max(np.abs(clip))
    soundfile.write(OUT, clip.astype(np.float32), RATE, format="OGG", subtype="VORBIS")
    print(f"wrote {OUT} ({OUT.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
