"""The runner's voice module end to end: two espeak-ng voices enrolled on some sentences
(rigsense.audio.SpeakerRecognizer, saved), other sentences of theirs spoken into the Kinect audio
of a simulated session, replayed at recorded speed: F21 identifyVoice names who spoke each one."""
import numpy as np

from conftest import run_runner, runner_path, speak
from rigsense import audio
from rigsense.sim import simulate

ENROLMENT = ["the quick brown fox jumps over the lazy dog", "please put the red block on the table",
             "where is the little robot going today", "my favourite colour is blue and green"]
VOICES = {1: "en+m3", 2: "en+f2"}  # 1: the therapist, 2: the child
# (start s, voice, sentence): between the simulator's sound bursts at 1.0, 4.0 and 6.5 s.
SPOKEN = [(1.6, 2, "can you show me the ball"), (4.4, 1, "look at the window")]


def test_who_spoke_each_utterance_is_published_as_identify_voice(tmp_path):
    runner_path()  # skips before the work when the runner is not built
    recognizer = audio.SpeakerRecognizer()
    recognizer.fit([speak(s, tmp_path, v) for v in VOICES.values() for s in ENROLMENT],
                   [label for label in VOICES for _ in ENROLMENT], 16000)
    recognizer.save(str(tmp_path / "voices.yml"))
    session = tmp_path / "session"
    simulate(session, seconds=7.0, seed=4, fps=5.0)
    wav = session / "kinect0" / "audio.wav"
    samples, rate = audio.read_wav(wav)
    ends = []
    for start_s, label, text in SPOKEN:
        said = speak(text, tmp_path, VOICES[label])
        begin = int(start_s * rate)
        end = min(len(samples), begin + len(said))
        samples[begin:end] += 0.5 * said[: end - begin, None]  # the same speech on all four microphones
        ends.append(end / rate)
    audio.write_wav(wav, np.clip(samples, -1, 1), rate)
    messages = [m for m in run_runner({"modules": ["voice"], "voice_model": "voices.yml",
                                       "sources": [{"kind": "replay", "id": "*", "uri": str(session)}]}, tmp_path)
                if m["function"] == "identifyVoice"]
    heard = [(m["timestamp_s"], int(m["vector"][0]), m.get("note", "")) for m in messages if m["state"] == 1]
    print("identifyVoice valid:", heard)
    for (start_s, label, text), end_s in zip(SPOKEN, ends):
        # Published after the utterance ends (0.5 s closing silence + recognition), within 2 s of it.
        near = [(t, i) for t, i, _ in heard if end_s < t < end_s + 2.0]
        assert near and all(i == label for _, i in near), (text, heard)
    assert messages[0]["state"] == 0 and "listening" in messages[0].get("note", ""), messages[0]
