"""rigsense.audio direction of arrival: the Python contract, the kinect_sim set against the numpy
SRP-PHAT oracle on the same blocks, bad input (the speed of a 0.5 s block is measured by
scripts/eval-audio section 4 and bench/bench_audio_doa.cpp, not here)."""
import importlib.util
import math
import wave

import numpy as np
import pytest

from conftest import data_path, reference_path

import rigsense.audio as audio

KINECT_X = np.array([-0.113, 0.036, 0.076, 0.113])
KINECT = np.stack([KINECT_X, np.zeros(4), np.zeros(4)], 1)


def load_oracle():
    path = reference_path("audio_sim/sim_kinect_doa.py")
    spec = importlib.util.spec_from_file_location("sim_kinect_doa", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def read_int16_wav(path):
    """Independent reader (the wave module) to check rigsense.audio.read_wav against."""
    with wave.open(str(path)) as w:
        raw = np.frombuffer(w.readframes(w.getnframes()), "<i2").reshape(-1, w.getnchannels())
        return raw.astype(np.float32) / 32768, w.getframerate()


def reference_blocks(x, block=8000):
    """The blocks of the oracle's evaluation: 0.5 s, energy >= 0.1 of the file mean."""
    energy = np.mean(x.astype(float) ** 2)
    for start in range(0, len(x) - block, block):
        seg = x[start:start + block]
        if np.mean(seg.astype(float) ** 2) >= 0.1 * energy:
            yield seg


def test_contract_on_a_simulated_plane_wave():
    rng = np.random.default_rng(0)
    fs = 16000
    dry = rng.standard_normal(fs // 2 + 600)
    for azimuth in (-40.0, -7.0, 0.0, 6.0, 25.0):
        # far-field arrival t_m = -x_m sin(theta) / c, made exactly by a phase shift
        spectrum = np.fft.rfft(dry)
        f = np.fft.rfftfreq(len(dry), 1 / fs)
        delays = -KINECT_X * math.sin(math.radians(azimuth)) / 343.0
        x = np.stack([np.fft.irfft(spectrum * np.exp(-2j * np.pi * f * d), len(dry)) for d in delays], 1)
        x = (0.3 * x / np.abs(x).max()).astype(np.float32)[300:-300]
        az, confidence = audio.estimate_doa(x, fs, KINECT)
        assert abs(az - azimuth) < 0.05, (azimuth, az)
        assert 0.9 < confidence <= 1.0
        assert audio.sound_side(az) == ("left" if azimuth < -5 else "right" if azimuth > 5 else "middle")


def test_sound_side_contract():
    assert audio.sound_side(-11.0) == "left"
    assert audio.sound_side(4.9) == "middle"
    assert audio.sound_side(5.0, band_deg=5.0) == "middle"
    assert audio.sound_side(5.1) == "right"
    assert audio.sound_side(8.0, band_deg=10.0) == "middle"
    with pytest.raises(ValueError, match="azimuth_deg"):
        audio.sound_side(float("nan"))


def test_kinect_sim_beats_the_numpy_srp_phat_on_the_same_blocks():
    folder = data_path("audio/kinect_sim")
    oracle = load_oracle()
    srp = oracle.SRP()
    import csv
    rows = list(csv.DictReader(open(folder / "ground_truth.csv")))
    ours, theirs, sides = {}, {}, []
    for row in rows:
        rt60 = float(row["rt60_s"])
        if rt60 > 0.5:
            continue  # scripts/eval-audio covers RT60 0.6 s
        x, fs = audio.read_wav(folder / row["file"])
        check, fs_check = read_int16_wav(folder / row["file"])
        assert fs == fs_check == 16000 and np.array_equal(x, check)
        truth = float(row["azimuth_deg"])
        for seg in reference_blocks(x):
            az, confidence = audio.estimate_doa(seg, fs, KINECT)
            ours.setdefault(rt60, []).append(az - truth)
            theirs.setdefault(rt60, []).append(srp.locate(oracle.stft(seg.astype(float)))[0] - truth)
            if abs(truth) >= 7:
                sides.append(audio.sound_side(az) == audio.sound_side(truth))
    for rt60 in (0.0, 0.3):
        rmse = math.sqrt(np.mean(np.square(ours[rt60])))
        baseline = math.sqrt(np.mean(np.square(theirs[rt60])))
        print(f"RT60 {rt60}: ours {rmse:.3f} deg, numpy SRP-PHAT {baseline:.3f} deg, {len(ours[rt60])} blocks")
        assert rmse <= 1.0
        assert rmse < baseline
    assert np.mean(sides) >= 0.99


def test_bad_input_is_an_error_or_no_direction():
    rng = np.random.default_rng(1)
    x = (0.1 * rng.standard_normal((8000, 4))).astype(np.float32)
    with pytest.raises(ValueError, match="samples"):
        audio.estimate_doa(x[:, :1], 16000, KINECT)  # mono for a 4-mic array
    with pytest.raises(ValueError, match="mic_positions"):
        audio.estimate_doa(x, 16000, np.zeros((4, 3)))  # coincident microphones
    with pytest.raises(ValueError, match="sample_rate_hz"):
        audio.estimate_doa(x, 48000, audio.MicArray.kinect_v1())  # the Kinect array is 16 kHz
    bad = x.copy()
    bad[100, 2] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        audio.estimate_doa(bad, 16000, KINECT)
    az, confidence = audio.estimate_doa(np.zeros((8000, 4), np.float32), 16000, KINECT)
    assert math.isnan(az) and confidence == 0.0
    clipped = np.clip(x * 50, -1, 1).astype(np.float32)
    estimate = audio.estimate_doa_full(clipped, 16000, KINECT)
    assert not estimate.success and estimate.status == audio.DoaStatus.clipped
    with pytest.raises(ValueError, match="hop_length"):
        audio.estimate_doa(x, 16000, KINECT, hop_length=0)


def test_truncated_and_mono_files(tmp_path):
    rng = np.random.default_rng(2)
    x = (0.2 * rng.standard_normal((4000, 4))).astype(np.float32)
    for fmt, tol in (("int16", 1 / 32768), ("int32", 1e-7), ("float32", 0.0)):
        audio.write_wav(tmp_path / f"x_{fmt}.wav", x, 16000, fmt)
        back, fs = audio.read_wav(tmp_path / f"x_{fmt}.wav")
        assert fs == 16000 and back.shape == x.shape and np.max(np.abs(back - x)) <= tol
    path = tmp_path / "x_int16.wav"
    data = path.read_bytes()
    (tmp_path / "cut.wav").write_bytes(data[: len(data) // 2])
    import rigsense
    with pytest.raises(rigsense.FileError, match="truncated"):
        audio.read_wav(tmp_path / "cut.wav")
    # A recording cut off keeps everything before the cut, with a warning that says so.
    with pytest.warns(RuntimeWarning, match="4000 frames"):
        cut, fs = audio.read_wav(tmp_path / "cut.wav", allow_truncated=True)
    whole_frames = (len(data) // 2 - 44) // 8
    assert fs == 16000 and cut.shape == (whole_frames, 4)
    assert np.max(np.abs(cut - x[:whole_frames])) <= 1 / 32768
    audio.write_wav(tmp_path / "mono.wav", x[:, 0], 16000)
    mono, fs = audio.read_wav(tmp_path / "mono.wav")
    with pytest.raises(ValueError, match="1 channel"):
        audio.estimate_doa(mono, fs, audio.MicArray.kinect_v1())


def test_channels_by_samples_with_axis_and_a_clear_message_without():
    """pyroomacoustics hands (C, N) (room.mic_array.signals): axis=1 takes it; without it an array
    with more channels than samples is refused as transposed, naming the shape (issue 29)."""
    rng = np.random.default_rng(3)
    fs = 16000
    dry = rng.standard_normal(fs // 2 + 600)
    spectrum, f = np.fft.rfft(dry), np.fft.rfftfreq(len(dry), 1 / fs)
    delays = -KINECT_X * math.sin(math.radians(20.0)) / 343.0
    x = np.stack([np.fft.irfft(spectrum * np.exp(-2j * np.pi * f * d), len(dry)) for d in delays], 1)
    x = (0.3 * x / np.abs(x).max()).astype(np.float32)[300:-300]
    expected = audio.estimate_doa_full(x, fs, KINECT)
    for channels_first in (x.T, np.ascontiguousarray(x.T), (x.T * 32767).astype(np.int16)):
        for axis in (1, -1):
            got = audio.estimate_doa_full(channels_first, fs, KINECT, axis=axis)
            assert got.success and abs(got.azimuth_deg - expected.azimuth_deg) < 0.01
    assert audio.estimate_doa(x.T, fs, KINECT, axis=1) == audio.estimate_doa(x, fs, KINECT)
    assert audio.estimate_doa(x, fs, KINECT, axis=0) == audio.estimate_doa(x, fs, KINECT)
    with pytest.raises(ValueError) as raised:
        audio.estimate_doa(x.T, fs, KINECT)
    message = str(raised.value)
    assert message.startswith("samples: has shape (4, 8000), more channels than samples")
    assert "axis=1" in message and "channel(s)" not in message
    with pytest.raises(ValueError, match="^axis: must be 0"):
        audio.estimate_doa_full(x, fs, KINECT, axis=2)
    # a short block with as many channels as microphones is not mistaken for a transposed one
    assert not audio.estimate_doa_full(x[:3], fs, KINECT).success


def test_doa_estimates_pickle():
    import pickle
    rng = np.random.default_rng(4)
    x = (0.1 * rng.standard_normal((8000, 4))).astype(np.float32)
    for estimate in (audio.estimate_doa_full(x, 16000, KINECT),
                     audio.estimate_doa_full(np.zeros((8000, 4), np.float32), 16000, KINECT)):
        back = pickle.loads(pickle.dumps(estimate))
        for name in ("success", "status", "confidence", "coherence", "rms_dbfs", "clipped_fraction",
                     "frames_used", "time_s"):
            assert getattr(back, name) == getattr(estimate, name), name
        np.testing.assert_equal([back.azimuth_deg, back.azimuth_rad], [estimate.azimuth_deg, estimate.azimuth_rad])


def test_estimate_doa_returns_the_estimate_which_unpacks_as_the_old_tuple():
    """Issue 29: estimate_doa and estimate_doa_full return one type, with success and a message;
    `azimuth_deg, confidence = estimate_doa(...)` keeps working (NaN, 0.0 on a miss)."""
    rng = np.random.default_rng(5)
    x = (0.1 * rng.standard_normal((8000, 4))).astype(np.float32)
    estimate = audio.estimate_doa(x, 16000, KINECT)
    assert isinstance(estimate, audio.DoaEstimate) and estimate.success and estimate.message == ""
    az, confidence = estimate
    assert (az, confidence) == (estimate.azimuth_deg, estimate.confidence) == tuple(estimate)
    assert estimate == (az, confidence) and len(estimate) == 2 and estimate[0] == az
    for block, status, words in ((np.zeros((8000, 4), np.float32), audio.DoaStatus.too_quiet, "too quiet"),
                                 (x[:100], audio.DoaStatus.too_short, "too short"),
                                 (np.clip(x * 50, -1, 1), audio.DoaStatus.clipped, "clipped")):
        miss = audio.estimate_doa(block, 16000, KINECT)
        assert not miss.success and not miss and miss.status == status and words in miss.message
        az, confidence = miss
        assert math.isnan(az) and confidence == 0.0


def test_doa_options_as_an_object_a_dict_or_keywords_are_one_and_the_same():
    """One options convention (issue 29): estimate_doa(_full) takes options= (a DoaOptions or a
    dict of its fields) and any field by keyword on top; a name it lacks is refused with the
    field list."""
    rng = np.random.default_rng(3)
    fs = 16000
    dry = rng.standard_normal(fs // 2 + 600)
    spectrum, f = np.fft.rfft(dry), np.fft.rfftfreq(len(dry), 1 / fs)
    delays = -KINECT_X * math.sin(math.radians(-35.0)) / 343.0
    x = np.stack([np.fft.irfft(spectrum * np.exp(-2j * np.pi * f * d), len(dry)) for d in delays], 1)
    x = (0.3 * x / np.abs(x).max()).astype(np.float32)[300:-300]
    by_keyword = audio.estimate_doa_full(x, fs, KINECT, frame_length=1024, onset_ratio=3.0)
    assert by_keyword.success and abs(by_keyword.azimuth_deg + 35.0) < 1.0, by_keyword
    as_object = audio.DoaOptions(frame_length=1024, onset_ratio=3.0)
    for got in (audio.estimate_doa_full(x, fs, KINECT, options=as_object),
                audio.estimate_doa_full(x, fs, KINECT, options={"frame_length": 1024, "onset_ratio": 3.0}),
                audio.estimate_doa_full(x, fs, KINECT, options={"frame_length": 1024}, onset_ratio=3.0),
                audio.estimate_doa(x, fs, KINECT, options=as_object)):
        assert got.azimuth_deg == by_keyword.azimuth_deg and got.confidence == by_keyword.confidence
    default = audio.estimate_doa_full(x, fs, KINECT)
    assert audio.estimate_doa_full(x, fs, KINECT, options=audio.DoaOptions()).azimuth_deg == default.azimuth_deg
    on_top = audio.estimate_doa_full(x, fs, KINECT, options=as_object, onset_ratio=2.0, frame_length=512)
    assert on_top.success and (on_top.azimuth_deg, on_top.confidence) != (by_keyword.azimuth_deg, by_keyword.confidence)
    assert (as_object.frame_length, as_object.onset_ratio) == (1024, 3.0)  # the fields went on a copy
    assert audio.DoaOptions().frame_length == 512
    for bad in ({"options": {"frame_lenght": 1024}}, {"frame_lenght": 1024}):
        with pytest.raises(ValueError, match=r"^DoaOptions: unknown option 'frame_lenght' \(.*frame_length"):
            audio.estimate_doa_full(x, fs, KINECT, **bad)
    with pytest.raises(ValueError, match="^options: hop_length must be in"):
        audio.estimate_doa(x, fs, KINECT, options={"hop_length": 0})
