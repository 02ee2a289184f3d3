"""MFCCs against a numpy implementation of the same definition (docs/audio.md), and speaker
identification on espeak-ng voices: eight voices heard by one Kinect microphone in a simulated
reverberant room (RT60 0.3 s, SNR 20 dB), enrolled on some sentences and tested on others (the
enrolment in the same room, as a therapy room's would be), compared with scikit-learn's
GaussianMixture on the same features (the peer)."""
import numpy as np
import pytest

from conftest import speak
from rigsense import audio

TRAINING = ["the quick brown fox jumps over the lazy dog", "please put the red block on the table",
            "where is the little robot going today", "my favourite colour is blue and green"]
TESTING = ["can you show me the ball", "it is time to play a new game", "look at the window over there"]
VOICES = {k + 1: v for k, v in enumerate(["en+m1", "en+m2", "en+m3", "en+m4", "en+f1", "en+f2", "en+f3", "en+f4"])}


def numpy_mfcc(x, fs=16000, frame=400, hop=160, nfft=512, bands=26, coefficients=13, a=0.97):
    """The definition in include/rigsense/audio/mfcc.hpp, written independently in numpy."""
    y = np.concatenate([[x[0]], x[1:] - a * x[:-1]])
    n = 1 + (len(x) - frame) // hop
    window = 0.54 - 0.46 * np.cos(2 * np.pi * np.arange(frame) / (frame - 1))
    frames = np.stack([y[t * hop:t * hop + frame] * window for t in range(n)])
    power = np.abs(np.fft.rfft(frames, nfft)) ** 2 / nfft
    mel = lambda f: 2595 * np.log10(1 + f / 700)  # noqa: E731
    edges = 700 * (10 ** (np.linspace(0, mel(fs / 2), bands + 2) / 2595) - 1)
    f = np.arange(nfft // 2 + 1) * fs / nfft
    bank = np.zeros((bands, len(f)))
    for m in range(bands):
        lo, c, hi = edges[m:m + 3]
        bank[m] = np.where((f > lo) & (f <= c), (f - lo) / (c - lo), 0) + np.where((f > c) & (f < hi), (hi - f) / (hi - c), 0)
    log_mel = np.log(np.maximum(power @ bank.T, 1e-10))
    k = np.arange(bands)
    dct = np.sqrt(2 / bands) * np.cos(np.pi * np.arange(coefficients)[:, None] * (k + 0.5) / bands)
    dct[0] /= np.sqrt(2)
    return log_mel @ dct.T


def test_mfcc_matches_a_numpy_implementation_of_the_definition():
    rng = np.random.default_rng(4)
    t = np.arange(8000) / 16000
    x = (0.3 * np.sin(2 * np.pi * 440 * t) + 0.05 * rng.standard_normal(t.size)).astype(np.float32)
    ours = audio.mfcc(x)
    oracle = numpy_mfcc(x.astype(np.float64))
    assert ours.shape == oracle.shape == (1 + (8000 - 400) // 160, 13)
    np.testing.assert_allclose(ours, oracle, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(audio.mel_filter_bank().sum(axis=0)[20:200], 1.0, atol=1e-12)


def test_bad_input_is_named():
    recognizer = audio.SpeakerRecognizer()
    with pytest.raises(ValueError, match="utterances"):
        recognizer.fit([np.zeros((100, 2), np.float32)], [1], 16000)
    with pytest.raises(ValueError, match="labels"):
        recognizer.fit([np.zeros(16000, np.float32)] * 2, [1], 16000)
    options = audio.MfccOptions()
    options.coefficients = 40
    with pytest.raises(ValueError, match="coefficients"):
        audio.mfcc(np.zeros(1000, np.float32), options)


def _render(text, voice, folder, seed):
    """`text` said by `voice` 1.5 m away at 20 deg, as microphone 1 of a Kinect v1 hears it."""
    dry = speak(text, folder, voice)
    heard = audio.simulate_room(dry, audio.MicArray.kinect_v1(), 20.0, rt60_s=0.3, snr_db=20.0, seed=seed)
    return heard[:, 0].copy(), 16000.0


def test_espeak_voices_are_told_apart_on_unseen_sentences_as_well_as_by_the_peer(tmp_path):
    mixture = pytest.importorskip("sklearn.mixture")
    train = [(label, _render(s, v, tmp_path, 100 * label + k)) for label, v in VOICES.items()
             for k, s in enumerate(TRAINING)]
    test = [(label, _render(s, v, tmp_path, 1000 + 100 * label + k)) for label, v in VOICES.items()
            for k, s in enumerate(TESTING)]
    recognizer = audio.SpeakerRecognizer()
    recognizer.fit([x for _, (x, _) in train], [label for label, _ in train], 16000)
    assert recognizer.classes_ == sorted(VOICES)
    results = [recognizer.recognize(x, fs) for _, (x, fs) in test]
    assert all(r.success for r in results)
    ours = np.mean([r.label == label for r, (label, _) in zip(results, test)])
    # The peer: one scikit-learn diagonal GaussianMixture per voice on our voiced MFCC frames
    # (c_1..c_12 of the frames within 30 dB of the loudest), the same decision rule.
    def voiced(x):
        c = audio.mfcc(x)
        frame = np.lib.stride_tricks.sliding_window_view(np.concatenate([[x[0]], x[1:] - 0.97 * x[:-1]]), 400)[::160]
        window = 0.54 - 0.46 * np.cos(2 * np.pi * np.arange(400) / 399)
        energy = 10 * np.log10(((frame[:len(c)] * window) ** 2).sum(axis=1) + 1e-12)
        keep = (energy >= energy.max() - 30) & (energy >= -50 + 10 * np.log10(400))
        return c[keep, 1:]
    peers = {label: mixture.GaussianMixture(16, covariance_type="diag", random_state=0).fit(
        np.concatenate([voiced(x) for l2, (x, _) in train if l2 == label])) for label in VOICES}
    peer = np.mean([max(peers, key=lambda s: peers[s].score(voiced(x))) == label for label, (x, _) in test])
    print(f"speaker identification on {len(test)} unseen sentences: ours {ours:.3f}, scikit-learn {peer:.3f}")
    assert ours >= 0.9
    assert ours >= peer - 1 / len(test)  # at most one sentence worse than the peer
    # Saved and loaded, the same answers; silence gives none.
    recognizer.save(str(tmp_path / "voices.yml"))
    loaded = audio.SpeakerRecognizer.load(str(tmp_path / "voices.yml"))
    assert [loaded.recognize(x, fs).label for _, (x, fs) in test] == [r.label for r in results]
    assert not recognizer.recognize(np.zeros(16000, np.float32), 16000).success
