"""rigsense.sim: writes whole sessions with ground truth (docs/world.md, docs/session-format.md).

``python -m rigsense.sim --out DIR --seconds S --seed N`` (or :func:`simulate`) writes a session of
the rig of report 001 (three cameras at the Table 5.1 poses, the front Kinect0 with depth, audio and
skeletons, the top Kinect1 over the table) from the scripted scenario of
:mod:`rigsense.sim.scenario`, with sensor noise drawn from ``seed``, and the ground truth of every
primitive at every frame in ``ground_truth/<primitive>.csv``.
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Union

import numpy as np

from .. import _geometry
from ..world import SessionWriter
from . import audio, ground_truth, render, rig, scenario

__all__ = ["simulate"]


def simulate(out: Union[str, Path], seconds: float = 20.0, seed: int = 1, fps: float = 15.0,
             jpeg_quality: int = 90) -> dict:
    """Writes a session to `out` (a new folder).

    Parameters
    ----------
    out : folder to create (must not hold a session already)
    seconds : length of the session (the 20 s script repeats)
    seed : seed of every noise source (images, depth, skeleton, audio)
    fps : frame rate of the cameras, the Kinects, the skeleton and the ground truth

    Returns
    -------
    dict with ``frames``, ``seconds``, ``elapsed_s`` and ``directory``.

    Raises
    ------
    ValueError
        seconds or fps not positive.
    """
    if not seconds > 0:
        raise ValueError(f"seconds: must be > 0, got {seconds}")
    if not fps > 0:
        raise ValueError(f"fps: must be > 0, got {fps}")
    started = time.perf_counter()
    rng = np.random.default_rng(seed)
    poses = rig.world_from_sensor()
    writer = SessionWriter(str(out), _geometry.parse_rig(rig.rig_json(), "rigsense.sim rig"),
                           name=f"sim-seed{seed}", jpeg_quality=jpeg_quality, duration_s=float(seconds))
    samples = audio.synthesise(seconds, rng)
    noise = render.NoiseBank(rng)
    frames = int(np.floor(seconds * fps + 1e-9))
    samples_per_frame = audio.SAMPLE_RATE_HZ / fps
    written = 0
    for i in range(frames):
        t = i / fps
        truth = scenario.state_at(t)
        for sensor in rig.CAMERAS + ("kinect0",):
            K, (w, h) = rig.intrinsics(sensor), rig.image_size(sensor)
            image = render.background(sensor, w, h).copy()
            render.draw_face(image, truth, poses[sensor], K)
            writer.add_colour(sensor, t, render.add_noise(image, noise))
        K0 = rig.intrinsics("kinect0")
        writer.add_depth("kinect0", t, render.kinect0_depth(truth, scenario, poses["kinect0"], K0,
                                                            rig.image_size("kinect0"), noise))
        colour, depth = render.kinect1_view(truth, scenario, poses["kinect1"], rig.intrinsics("kinect1"),
                                            rig.image_size("kinect1"), noise)
        writer.add_colour("kinect1", t, colour)
        writer.add_depth("kinect1", t, depth)
        # Skeleton in the Kinect0 sensor frame, with 1 cm joint noise.
        R0, t0 = poses["kinect0"][:3, :3], poses["kinect0"][:3, 3]
        joints_in_sensor = (truth.joints - t0) @ R0 + rng.normal(0, 0.01, truth.joints.shape)
        writer.add_skeleton("kinect0", t, np.ascontiguousarray(joints_in_sensor), True)
        end = int(round((i + 1) * samples_per_frame)) if i + 1 < frames else len(samples)
        writer.add_audio("kinect0", 0.0, np.ascontiguousarray(samples[written:end]), audio.SAMPLE_RATE_HZ)
        written = end
        for name, (columns, values) in ground_truth.rows(truth).items():
            writer.add_log(f"ground_truth/{name}", t, values, columns)
    writer.close()
    return {"frames": frames, "seconds": float(seconds), "elapsed_s": time.perf_counter() - started,
            "directory": str(Path(out).resolve())}
