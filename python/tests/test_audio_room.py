"""The project's room simulator against the numpy oracle's, streaming and smoothing from Python."""
import math

import numpy as np

import rigsense.audio as audio


def bursts(seconds, fs=16000, seed=0):
    rng = np.random.default_rng(seed)
    x = np.zeros(int(seconds * fs))
    t = 800
    while t < len(x):
        on = int(rng.uniform(0.08, 0.25) * fs)
        env = np.minimum(1, np.arange(on) / 40) * np.exp(-3 * np.arange(on) / on)
        seg = env * rng.standard_normal(on)
        x[t:t + on] = seg[: len(x[t:t + on])]
        t += on + int(rng.uniform(0.03, 0.15) * fs)
    return x.astype(np.float32)


def test_reverberation_pulls_towards_zero_but_sides_hold():
    array = audio.MicArray.kinect_v1()
    dry = bursts(1.5, seed=4)
    for azimuth in (-10.0, -7.0, 7.0, 10.0):
        x = audio.simulate_room(dry, array, azimuth, rt60_s=0.3, snr_db=20, seed=9)
        assert x.shape == (len(dry), 4) and x.dtype == np.float32
        estimates = [audio.estimate_doa(x[s:s + 8000], 16000, array)[0] for s in range(0, len(x) - 7999, 8000)]
        for az in estimates:
            assert audio.sound_side(az) == audio.sound_side(azimuth), (azimuth, az)
            assert abs(az - azimuth) < 2.5


def test_simulator_is_seeded_and_delays_match_the_geometry():
    array = audio.MicArray.kinect_v1()
    dry = bursts(0.5, seed=1)
    a = audio.simulate_room(dry, array, 30.0, rt60_s=0.0, snr_db=float("inf"), seed=3)
    b = audio.simulate_room(dry, array, 30.0, rt60_s=0.0, snr_db=float("inf"), seed=3)
    assert np.array_equal(a, b)
    # Anechoic: GCC-PHAT between mic 1 and mic 4 gives the spherical-wave delay (closed form).
    tau, peak = audio.gcc_phat(a[:, 0], a[:, 3], 16000, max_frequency_hz=7500)
    centre = np.array([3.0, 1.0, 1.2])
    source = centre + 1.5 * np.array([math.sin(math.radians(30)), math.cos(math.radians(30)), 0])
    d1 = np.linalg.norm(source - (centre + [-0.113, 0, 0]))
    d4 = np.linalg.norm(source - (centre + [0.113, 0, 0]))
    assert abs(tau - (d1 - d4) / 343.0) < 0.03 / 16000


def test_streaming_per_frame_with_smoothing():
    array = audio.MicArray.kinect_v1()
    x = audio.simulate_room(bursts(2.0, seed=6), array, 15.0, rt60_s=0.3, snr_db=20, seed=2)
    stream = audio.StreamingDoa(array, frames_per_estimate=1)
    smoother = audio.DoaSmoother(0.5)
    last = None
    count = 0
    for start in range(0, len(x), 1000):
        for estimate in stream.push(x[start:start + 1000]):
            count += 1
            smoothed = smoother.update(estimate, estimate.time_s)
            if smoothed.success:
                last = smoothed.azimuth_deg
    assert count == (len(x) - 512) // 128 + 1
    assert last is not None and abs(last - 15.0) < 2.0


def test_streaming_takes_channels_by_samples_with_axis():
    """Issue 29: StreamingDoa.push(samples, axis=1) for (C, N) buffers, as pyroomacoustics holds them."""
    array = audio.MicArray.kinect_v1()
    x = audio.simulate_room(bursts(1.0, seed=7), array, -20.0, rt60_s=0.2, snr_db=20, seed=3)
    a, b = audio.StreamingDoa(array), audio.StreamingDoa(array)
    successes = 0
    for start in range(0, len(x), 1000):
        ours = a.push(x[start:start + 1000])
        theirs = b.push(np.ascontiguousarray(x[start:start + 1000].T), axis=1)
        assert [e.success for e in ours] == [e.success for e in theirs]
        np.testing.assert_array_equal([e.azimuth_deg for e in ours], [e.azimuth_deg for e in theirs])
        successes += sum(e.success for e in ours)
    assert successes > 0
