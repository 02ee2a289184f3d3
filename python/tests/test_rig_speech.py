"""The runner's speech module end to end: phrases spoken (espeak-ng) into the Kinect audio of a
simulated session, replayed at recorded speed through pocketsphinx, come out as F22
recognizeSpeech with the dictionary's index and phrase; the simulator's noise bursts and the
phrase that was not said do not."""
import shutil
from pathlib import Path

import numpy as np
import pytest

from conftest import run_runner, runner_path, speak

from rigsense import audio
from rigsense.sim import simulate

SPOKEN = [(2.2, "hello robot"), (4.9, "stop right now")]  # (start s, text): between the sim's bursts at 1.0, 4.0, 6.5
DICTIONARY = "greet: hello robot\nleft: turn left\nhalt: stop right now\n"


def test_spoken_phrases_are_published_as_recognize_speech(tmp_path):
    if not audio.keyword_recognition_available():
        pytest.skip("rigsense was built without pocketsphinx")
    if not Path("/usr/share/pocketsphinx/model/en-us/en-us").exists():
        pytest.skip("pocketsphinx-en-us model absent under /usr/share/pocketsphinx/model/en-us")
    if not (shutil.which("espeak-ng") and shutil.which("sox")):
        pytest.skip("espeak-ng or sox not installed")
    runner_path()  # skips before the work when the runner is not built
    session = tmp_path / "session"
    simulate(session, seconds=7.0, seed=3, fps=5.0)
    wav = session / "kinect0" / "audio.wav"
    samples, rate = audio.read_wav(wav)
    for start_s, text in SPOKEN:
        speech = speak(text, tmp_path)
        begin = int(start_s * rate)
        end = min(len(samples), begin + len(speech))
        samples[begin:end] += 0.5 * speech[: end - begin, None]  # the same speech on all four microphones
    audio.write_wav(wav, np.clip(samples, -1, 1), rate)
    (tmp_path / "commands.txt").write_text(DICTIONARY)
    messages = [m for m in run_runner({"modules": ["speech"], "speech_dictionary": "commands.txt",
                                       "sources": [{"kind": "replay", "id": "*", "uri": str(session)}]}, tmp_path)
                if m["function"] == "recognizeSpeech"]
    assert messages, "no recognizeSpeech message at all"
    heard = [(m["timestamp_s"], int(m["vector"][0]), m.get("text")) for m in messages if m["state"] == 1]
    said = [(t, ["hello robot", "turn left", "stop right now"].index(text), text) for t, text in SPOKEN]
    # Each spoken phrase, with its dictionary index and text, after it was said and within 3 s of it
    # (0.5 s closing silence + recognition, at recorded speed); the one not said never.
    for start_s, index, text in said:
        assert any(i == index and x == text and start_s < t < start_s + 3.0 for t, i, x in heard), (text, heard)
    assert all(i != 1 for _, i, _ in heard), heard
    # Before the first phrase the primitive says the module is listening, not that nothing writes it.
    first = messages[0]
    assert first["state"] == 0 and "listening" in first.get("note", ""), first
