"""rigsense.audio: sound direction of arrival, sound side and keyword recognition.

Array frame (the Kinect SDK's user frame): +x = the user's right when the user faces the sensor,
+y up, +z out of the sensor. Azimuth is measured in the x-z plane from +z, positive towards +x,
so a positive azimuth is the user's right (the SDK's SoundSourceAngle sign). See docs/audio.md.
"""
from __future__ import annotations

import os
import warnings
import tempfile
from typing import Iterable, List, Mapping, Tuple, Union

import numpy as np

from ._audio import (  # noqa: F401
    DoaEstimate,
    DoaOptions,
    DoaSmoother,
    DoaStatus,
    KeywordHit,
    MfccOptions,
    MicArray,
    SoundSide,
    SoundSideTracker,
    StreamingDoa,
    estimate_doa_full,
    gcc_phat,
    keyword_recognition_available,
    SpeakerRecognition,
    SpeakerRecognizer,
    mel_filter_bank,
    mfcc,
    simulate_room,
    sound_side,
)
from ._audio import read_wav as _read_wav
from ._audio import write_wav as _write_wav
from ._audio import KeywordRecognizerCore as _KeywordRecognizerCore

__all__ = [
    "DoaEstimate", "DoaOptions", "DoaSmoother", "DoaStatus", "KeywordHit", "KeywordRecognizer", "MfccOptions", "MicArray",
    "SoundSide", "SoundSideTracker", "SpeakerRecognition", "SpeakerRecognizer", "StreamingDoa", "estimate_doa",
    "estimate_doa_full", "gcc_phat", "keyword_recognition_available", "mel_filter_bank", "mfcc", "read_wav",
    "simulate_room", "sound_side", "write_wav",
]


def read_wav(path, allow_truncated: bool = False) -> Tuple[np.ndarray, float]:
    """Read a WAV file (PCM int16 / int24 / int32 or float32).

    ``allow_truncated=True`` reads a recording that was cut off (its data chunk runs past the end
    of the file) up to the cut, with a RuntimeWarning that says how much the header declared.

    Returns
    -------
    samples : (N, C) float32 array in [-1, 1]
    sample_rate_hz : float

    Raises
    ------
    rigsense.FileError
        Missing, not RIFF/WAVE, unsupported encoding, or truncated (without ``allow_truncated``).
    """
    samples, fs, truncation = _read_wav(os.fspath(path), bool(allow_truncated))
    if truncation:
        warnings.warn(f"{os.fspath(path)}: {truncation}", RuntimeWarning, stacklevel=2)
    return samples, fs


def write_wav(path, samples, sample_rate_hz: float, format: str = "int16") -> None:
    """Write (N, C) or (N,) samples in [-1, 1] as 'int16', 'int32' or 'float32' PCM."""
    _write_wav(os.fspath(path), samples, sample_rate_hz, format)


def estimate_doa(samples, fs: float, mic_positions, **options) -> DoaEstimate:
    """Direction of arrival of the loudest sound in one block.

    SRP-PHAT (DiBiase 2000) with direct-path (onset) weighting, and in noise-limited blocks a
    noise-aware weighting from each bin's noise floor (``noise_floor_percentile``, 0: off;
    docs/audio.md, eq. 6b), maximised on a 1 deg grid and
    refined by Newton's method on the exact steered response
    ``P(theta) = sum_ij sum_f w(t, f) Re{G_ij(f) exp(j 2 pi f tau_ij(theta))}``,
    ``tau_ij = -(p_i - p_j) . (sin theta, 0, cos theta) / c`` (docs/audio.md, eq. 1-3).

    Parameters
    ----------
    samples : (N, C) array, or (C, N) with ``axis=1``
        float32 in [-1, 1] (int16 / int32 PCM is scaled), one column per microphone. Channels x
        samples (pyroomacoustics' ``room.mic_array.signals``) needs ``axis=1`` (the time axis);
        without it an array with more channels than samples is refused as transposed.
    fs : float
        Sample rate in Hz.
    mic_positions : (C, 3) array or MicArray
        Microphone positions in metres, array frame (see the module docstring).
    **options
        Passed to :func:`estimate_doa_full`: ``options=`` (a :class:`DoaOptions` or a dict of its
        fields), ``axis``, and any DoaOptions field by name on top (frame_length, hop_length,
        onset_ratio, min_rms_dbfs, noise_floor_percentile, coherence_memory, ...).

    Returns
    -------
    DoaEstimate
        ``success``, ``status`` and ``message``, ``azimuth_deg`` (positive towards +x, the user's
        right; NaN when the block is too quiet, clipped or too short: no direction is invented
        from silence), ``confidence`` in [0, 1] (0 when there is no direction; falls with noise
        and reverberation) and the rest of :func:`estimate_doa_full`'s estimate. It unpacks as
        the tuple this returned before issue 29: ``azimuth_deg, confidence = estimate_doa(...)``.

    Raises
    ------
    ValueError
        Channel count different from the number of microphones, an array that looks transposed
        (more channels than samples, without ``axis``), NaN / inf samples, bad options.
    """
    return estimate_doa_full(samples, fs, mic_positions, **options)


Dictionary = Union[str, os.PathLike, Iterable[str], Mapping[str, str]]


class KeywordRecognizer:
    """Keywords and short sentences from a customisable dictionary (pocketsphinx).

    Parameters
    ----------
    dictionary : path, list of phrases, or mapping id -> phrase
        A file in the format of docs/audio.md (``[ID:] phrase [/threshold/]`` per line, or a JSGF
        grammar starting with ``#JSGF``), a list of phrases, or ``{speech_id: phrase}``.
    threshold : float
        Keyword-spotting threshold for phrases without their own (1e-10 by default; the reference kws.c uses 1e-20).
    model_dir : str
        pocketsphinx model folder (default: Debian's /usr/share/pocketsphinx/model/en-us).

    Raises
    ------
    rigsense.FileError
        pocketsphinx absent, model or dictionary unreadable.
    ValueError
        A word that is not in the pronouncing dictionary (named in the message).
    """

    def __init__(self, dictionary: Dictionary, threshold: float = 1e-10, model_dir: str = ""):
        if isinstance(dictionary, (str, os.PathLike)):
            self._core = _KeywordRecognizerCore(os.fspath(dictionary), model_dir, threshold)
            return
        if isinstance(dictionary, Mapping):
            lines = [f"{key}: {value}" for key, value in dictionary.items()]
        else:
            lines = [str(phrase) for phrase in dictionary]
        if not lines:
            raise ValueError("dictionary: no phrases")
        for line in lines:
            if "\n" in line:
                raise ValueError(f"dictionary: a phrase must be one line, got {line!r}")
        with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as handle:
            handle.write("\n".join(lines) + "\n")
            path = handle.name
        try:
            self._core = _KeywordRecognizerCore(path, model_dir, threshold)
        finally:
            os.unlink(path)

    @property
    def phrases(self):
        """The dictionary's phrases (id, phrase, threshold)."""
        return [(p.id, p.phrase, p.threshold) for p in self._core.phrases] if self._core.phrases else []

    @property
    def mode(self) -> str:
        """'kws' (keyword list) or 'jsgf' (grammar)."""
        return self._core.mode

    def recognize(self, samples, fs: float = 16000.0) -> List[KeywordHit]:
        """Dictionary phrases found in mono ``samples`` (16 kHz, [-1, 1]), in time order.

        Each hit has ``phrase``, ``id`` (the dictionary's speech_ID), ``start_s``, ``end_s`` and ``score``.
        """
        samples = np.asarray(samples)
        if samples.ndim == 2 and samples.shape[1] == 1:
            samples = samples[:, 0]
        if samples.ndim != 1:
            raise ValueError(f"samples: must be mono (N,), got shape {samples.shape}")
        return self._core.recognize(np.ascontiguousarray(samples), fs)

    def recognize_file(self, path) -> List[KeywordHit]:
        """:meth:`recognize` on a mono 16 kHz WAV file."""
        samples, fs = read_wav(os.fspath(path))
        if samples.shape[1] != 1:
            raise ValueError(f"path: {path} has {samples.shape[1]} channels, the recogniser needs mono")
        return self.recognize(samples[:, 0], fs)


from . import _pickling  # noqa: E402  (results and models pickle)
_pickling.register_options(*_pickling.options_classes(globals()))
_pickling.register_saved_models({SpeakerRecognizer: ".yml"})
