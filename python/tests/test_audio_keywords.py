"""Keyword recognition on espeak-ng speech made at test time (sox to 16 kHz mono)."""
import shutil
import subprocess

import numpy as np
import pytest

import rigsense.audio as audio

pytestmark = pytest.mark.skipif(
    not audio.keyword_recognition_available() or not shutil.which("espeak-ng") or not shutil.which("sox"),
    reason="pocketsphinx (libpocketsphinx-dev, pocketsphinx-en-us), espeak-ng or sox missing",
)


def speak(tmp_path, name, text):
    raw, wav = tmp_path / f"{name}_raw.wav", tmp_path / f"{name}.wav"
    subprocess.run(["espeak-ng", "-w", str(raw), text], check=True, capture_output=True)
    subprocess.run(["sox", "-R", str(raw), "-r", "16000", "-c", "1", "-b", "16", str(wav)], check=True, capture_output=True)
    return wav


def test_phrases_in_order_with_ids_from_a_mapping(tmp_path):
    recognizer = audio.KeywordRecognizer({"greet": "hello robot", "left": "turn left", "halt": "stop right now"})
    assert recognizer.mode == "kws"
    hits = recognizer.recognize_file(speak(tmp_path, "pos", "hello robot. please turn left. then stop right now."))
    assert [h.id for h in hits] == ["greet", "left", "halt"]
    assert [h.phrase for h in hits] == ["hello robot", "turn left", "stop right now"]
    starts = [h.start_s for h in hits]
    assert starts == sorted(starts) and all(h.end_s > h.start_s for h in hits)


def test_nothing_in_sentences_outside_the_dictionary(tmp_path):
    recognizer = audio.KeywordRecognizer(["hello robot", "turn left", "stop right now"])
    for i, text in enumerate(["the quick brown fox jumps over the lazy dog.", "what a lovely day it is today."]):
        samples, fs = audio.read_wav(speak(tmp_path, f"neg{i}", text))
        assert recognizer.recognize(samples[:, 0], fs) == []


def test_bad_input(tmp_path):
    recognizer = audio.KeywordRecognizer(["hello robot"])
    with pytest.raises(ValueError, match="sample_rate_hz"):
        recognizer.recognize(np.zeros(16000, np.float32), 8000)
    with pytest.raises(ValueError, match="mono"):
        recognizer.recognize(np.zeros((16000, 2), np.float32), 16000)
    with pytest.raises(ValueError, match="zzqxv"):
        audio.KeywordRecognizer(["hello zzqxv"])
