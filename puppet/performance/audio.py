"""A show's audio: read (soundfile: WAV, FLAC, OGG), its loudness, and playback through
the host's sound output (sounddevice) as the clock a show's motion follows.

The loudness envelope is the RMS of each frame of the control rate, smoothed by a
fast attack and a slower release (as a level meter is), and scaled so that the
95th percentile is 1:

    e_k = rms(x[k·n .. (k+1)·n]),   y_k = y_(k-1) + c · (e_k - y_(k-1)),
    c = 1 - exp(-dt / tau),  tau = ATTACK_S rising, RELEASE_S falling.

An AudioClock is where the listener is in the track (s): from the sound card's
own clock where there is one (PortAudio's DAC time of each buffer, so the latency
of the output is counted), else the host's monotonic clock from the start.
"""

from __future__ import annotations

import math
import threading
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ATTACK_S = 0.01  # s: the envelope rises within a syllable's onset
RELEASE_S = 0.08  # s: and falls slower, so a jaw does not flutter between syllables
PERCENTILE = 95.0  # the loudness that opens the jaw fully


class AudioError(ValueError):
    """Audio that cannot be read or played; the message names the file."""


@dataclass(frozen=True)
class Audio:
    """samples: (N, channels) float32 in [-1, 1]; rate: samples a second (Hz)."""

    path: Path
    samples: np.ndarray
    rate: int

    @property
    def duration(self) -> float:
        """s."""
        return len(self.samples) / self.rate

    def mono(self) -> np.ndarray:
        return self.samples.mean(axis=1)


def read_audio(path: str | Path) -> Audio:
    """The track at `path` (WAV, FLAC, OGG: whatever libsndfile reads); AudioError
    naming the file if it is missing, unreadable or empty."""
    import soundfile  # its C library loads only when a show has audio

    path = Path(path)
    if not path.is_file():
        raise AudioError(f"{path}: no such audio file")
    try:
        samples, rate = soundfile.read(str(path), dtype="float32", always_2d=True)
    except (RuntimeError, soundfile.LibsndfileError, TypeError) as error:
        raise AudioError(f"{path}: not a readable audio file ({error})") from None
    if len(samples) == 0:
        raise AudioError(f"{path}: the audio file holds no samples")
    return Audio(path, samples, int(rate))


def loudness(audio: Audio, rate_hz: float) -> np.ndarray:
    """The envelope (module docstring), one value in [0, 1] per 1 / rate_hz s from 0
    to the end of the track (ceil(duration · rate_hz) + 1 values)."""
    mono = audio.mono().astype(np.float64)
    count = math.ceil(audio.duration * rate_hz) + 1
    edges = np.minimum(np.round(np.arange(count + 1) / rate_hz * audio.rate).astype(int), len(mono))
    energy = np.concatenate([[0.0], np.cumsum(mono * mono)])
    width = np.maximum(edges[1:] - edges[:-1], 1)
    rms = np.sqrt(np.maximum(energy[edges[1:]] - energy[edges[:-1]], 0.0) / width)
    dt = 1.0 / rate_hz
    rise, fall = 1 - math.exp(-dt / ATTACK_S), 1 - math.exp(-dt / RELEASE_S)
    smooth = np.empty_like(rms)
    level = 0.0
    for k, value in enumerate(rms):
        level += (rise if value > level else fall) * (value - level)
        smooth[k] = level
    top = float(np.percentile(smooth, PERCENTILE))
    return np.clip(smooth / top, 0.0, 1.0) if top > 1e-6 else np.zeros_like(smooth)


def waveform(audio: Audio, bins: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(times s, low, high): the track's min and max over `bins` equal spans, for drawing."""
    mono = audio.mono()
    bins = max(1, min(bins, len(mono)))
    edges = np.linspace(0, len(mono), bins + 1).astype(int)
    low = np.minimum.reduceat(mono, edges[:-1])
    high = np.maximum.reduceat(mono, edges[:-1])
    times = (edges[:-1] + edges[1:]) / 2 / audio.rate
    return times, low, high


def resampled(audio: Audio, rate: int) -> np.ndarray:
    """The track's samples at `rate` (Hz), by polyphase filtering (scipy)."""
    from scipy.signal import resample_poly

    divisor = math.gcd(rate, audio.rate)
    out = resample_poly(audio.samples, rate // divisor, audio.rate // divisor, axis=0)
    return np.clip(out, -1.0, 1.0).astype(np.float32)


class AudioClock:
    """Where playback is in the track (s). `start(at)` begins at `at` s (playing the
    audio when an output is open); `position()` is the listener's time; `stop()`."""

    def __init__(self, audio: Audio | None, output: bool = True) -> None:
        self.audio = audio
        self.warning: str | None = None
        self._stream = None
        self._lock = threading.Lock()
        self._frame = 0  # the next sample to hand the card
        self._heard: tuple[float, float] | None = None  # (track s, stream time) of a buffer
        self._began: float | None = None  # monotonic time at which the track was at 0
        self._at = 0.0
        if audio is not None and output:
            self._open()

    @property
    def audible(self) -> bool:
        """Whether the track plays through a sound output (else the host's clock runs)."""
        return self._stream is not None

    def _open(self) -> None:
        try:
            import sounddevice
        except OSError as error:  # no PortAudio library
            self.warning = f"no sound output ({error}); playing without audio"
            return
        self._samples, self._rate = self.audio.samples, self.audio.rate
        try:
            try:
                self._stream = self._output(sounddevice)
            except sounddevice.PortAudioError:  # a card (or JACK) that runs at its own rate
                rate = int(sounddevice.query_devices(kind="output")["default_samplerate"])
                self._samples, self._rate = resampled(self.audio, rate), rate
                self._stream = self._output(sounddevice)
        except Exception as error:  # PortAudioError, or no default device (ValueError)
            self.warning = f"no sound output ({error}); playing without audio"
            self._stream = None

    def _output(self, sounddevice):
        return sounddevice.OutputStream(
            samplerate=self._rate, channels=self._samples.shape[1], dtype="float32",
            callback=self._fill,
        )  # fmt: skip

    def _fill(self, out: np.ndarray, frames: int, when, status) -> None:
        """PortAudio's callback (its own thread): the next samples, and when the first
        of them will be heard on the stream's clock."""
        samples = self._samples
        with self._lock:
            start = self._frame
            chunk = samples[start : start + frames]
            out[: len(chunk)] = chunk
            out[len(chunk) :] = 0.0
            self._frame = start + frames
            self._heard = (start / self._rate, when.outputBufferDacTime)

    def start(self, at: float = 0.0) -> None:
        """Begin at `at` s into the track."""
        self._at = max(0.0, at)
        self._began = time.monotonic() - self._at
        if self._stream is not None:
            with self._lock:
                self._frame = int(round(self._at * self._rate))
                self._heard = None
            self._stream.start()

    def position(self) -> float:
        """s into the track that the listener hears now (0 before start)."""
        if self._began is None:
            return 0.0
        if self._stream is None:
            return time.monotonic() - self._began
        with self._lock:
            heard = self._heard
        if heard is None:  # the first buffer is still on its way to the card
            return self._at
        track, dac = heard
        return max(self._at, track + (self._stream.time - dac))

    def stop(self) -> None:
        if self._stream is not None:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                self._stream.stop()
                self._stream.close()
            self._stream = None
        self._began = None
