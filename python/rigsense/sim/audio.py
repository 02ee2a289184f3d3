"""Sounds from scripted directions at the front Kinect's four microphones.

Far field: a source at azimuth theta (positive = the child's right, world +x) reaches microphone k
at p_k with the delay tau_k = -(p_k . u) / c, u = (sin theta, 0, cos theta), applied as a
fractional delay (a phase ramp in the frequency domain). Band-limited noise bursts (300-4000 Hz)
over independent sensor noise.
"""
from __future__ import annotations

import numpy as np

from . import rig, scenario

__all__ = [
    "burst", "synthesise",
]


SPEED_OF_SOUND_M_S = 343.0
SAMPLE_RATE_HZ = 16000
NOISE_RMS = 10 ** (-50 / 20)   # -50 dBFS sensor noise
EVENT_RMS = 10 ** (-16 / 20)   # -16 dBFS bursts (34 dB above the noise)


def synthesise(seconds: float, rng: np.random.Generator) -> np.ndarray:
    """(N, 4) float32 samples of the whole session."""
    n = int(round(seconds * SAMPLE_RATE_HZ))
    mics = rig.KINECT_MICS
    out = rng.normal(0, NOISE_RMS, (n, len(mics)))
    repeats = int(np.ceil(seconds / scenario.SCRIPT_S))
    for r in range(repeats):
        for start, duration, azimuth_deg in scenario.SOUNDS:
            first = int(round((start + r * scenario.SCRIPT_S) * SAMPLE_RATE_HZ))
            length = int(round(duration * SAMPLE_RATE_HZ))
            if first >= n:
                continue
            length = min(length, n - first)
            out[first:first + length] += burst(length, azimuth_deg, rng)
    return out.astype(np.float32)


def burst(length: int, azimuth_deg: float, rng: np.random.Generator) -> np.ndarray:
    pad = 256
    size = length + 2 * pad
    spectrum = np.fft.rfft(rng.normal(0, 1, size))
    f = np.fft.rfftfreq(size, 1.0 / SAMPLE_RATE_HZ)
    spectrum[(f < 300) | (f > 4000)] = 0
    theta = np.radians(azimuth_deg)
    u = np.array([np.sin(theta), 0.0, np.cos(theta)])
    channels = []
    for p in rig.KINECT_MICS:
        tau = -p.dot(u) / SPEED_OF_SOUND_M_S
        channels.append(np.fft.irfft(spectrum * np.exp(-2j * np.pi * f * tau), size)[pad:pad + length])
    x = np.stack(channels, axis=1)
    x *= EVENT_RMS / np.sqrt(np.mean(x ** 2))
    fade = min(160, length // 4)
    ramp = np.ones(length)
    ramp[:fade] = np.linspace(0, 1, fade)
    ramp[-fade:] = np.linspace(1, 0, fade)
    return x * ramp[:, None]
