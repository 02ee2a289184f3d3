"""rigsense.sim: writes whole sessions with ground truth (docs/world.md, docs/session-format.md).

``python -m rigsense.sim --out DIR --seconds S --seed N`` (or :func:`simulate`) writes a session of
the rig of report 001 (three cameras at the Table 5.1 poses, the front Kinect0 with depth, audio and
skeletons, the top Kinect1 over the table) from the scripted scenario of
:mod:`rigsense.sim.scenario`, with sensor noise drawn from ``seed``, and the ground truth of every
primitive at every frame in ``ground_truth/<primitive>.csv``. With ``people=2`` (``--people 2``) a
therapist sits beside the child (:mod:`rigsense.sim.therapist`): both are in the front Kinect's
skeleton stream (occluded joints inferred with more noise, hidden bodies left out, new body
ids after a loss), her face
in the cameras, and ``ground_truth/people.csv`` has both people's heads and torsos; every other
ground-truth log stays the child's (``selectedCamera``'s camera is the most frontal of those whose
view of the child's face her head does not hide, with one ``child_face_hidden_camera<k>`` column
per camera). With ``rig_file=`` (``--rig``) the session is rendered on
that rig instead (e.g. the DREAM rig ``rigsense-calibrate import-dream`` writes): its poses and
intrinsics, its cameras named camera0/1/2 by camID (:func:`rigsense.sim.rig.use_rig_file`).
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Union

import numpy as np

from .. import _geometry
from ..world import SessionWriter
from . import audio, ground_truth, render, rig, scenario, therapist

__all__ = ["simulate"]


def simulate(out: Union[str, Path], seconds: float = 20.0, seed: int = 1, fps: float = 15.0,
             jpeg_quality: int = 90, people: int = 1, therapist_face: bool = True, scale: int = 1,
             rig_file: Union[str, Path, None] = None, seat: str = "scenario") -> dict:
    """Writes a session to `out` (a new folder).

    Parameters
    ----------
    out : folder to create (must not hold a session already)
    seconds : length of the session (the 20 s script repeats)
    seed : seed of every noise source (images, depth, skeleton, audio)
    fps : frame rate of the cameras, the Kinects, the skeleton and the ground truth
    people : 1 (the child alone, as always) or 2 (the child and a therapist beside it)
    therapist_face : with people=2, whether the cameras see the therapist's face (False: only her
        body is in the Kinects' views; to tell what her face costs the face modules from the rest)
    scale : image size, 1 (cameras 640x480, Kinects 320x240: fast) or 2 (DREAM's rig: cameras
        1280x960, Kinects 640x480; focal lengths doubled, so the scene is the same); with
        `rig_file`, 2 renders at the rig's own image sizes and 1 at half of them
    rig_file : a rig file to render on instead of report 001's rig (world frame kinect0_skeleton;
        cameras with camID 0, 1, 2 become camera0, camera1, camera2 of the session, beside
        kinect0 and kinect1); None: report 001's rig
    seat : where the child's head is: "scenario" (the script's, (0.05, 0.33, 0.90) m, where
        report 001's cameras look) or "cameras" (the point nearest the three cameras' optical
        axes, least squares: (0.055, 0.352, 0.933) m on report 001's rig, (-0.104, 0.049, 1.015)
        m on the DREAM rig, whose cameras look 0.3 m lower); the table, toys and robot stay

    Returns
    -------
    dict with ``frames``, ``seconds``, ``elapsed_s`` and ``directory``.

    Raises
    ------
    ValueError
        seconds or fps not positive, people or scale not 1 or 2, a rig file without the sensors
        the simulator needs, seat not "scenario" or "cameras".
    OSError
        a rig file that does not read (rigsense.FileError).
    """
    if not seconds > 0:
        raise ValueError(f"seconds: must be > 0, got {seconds}")
    if not fps > 0:
        raise ValueError(f"fps: must be > 0, got {fps}")
    if people not in (1, 2):
        raise ValueError(f"people: must be 1 or 2, got {people}")
    if seat not in ("scenario", "cameras"):
        raise ValueError(f"seat: must be 'scenario' or 'cameras', got {seat!r}")
    rig.set_scale(scale)
    script_head = scenario.HEAD_CENTRE
    try:
        names = rig.use_rig_file(rig_file)
        if seat == "cameras":
            scenario.HEAD_CENTRE = _where_the_cameras_look()
        report = _simulate(out, seconds, seed, fps, jpeg_quality, people, therapist_face, scale)
        if rig_file is not None:
            report["rig_file"] = str(rig_file)
            report["sensor_names"] = names
        report["head_centre"] = [float(v) for v in scenario.HEAD_CENTRE]
        return report
    finally:
        scenario.HEAD_CENTRE = script_head
        rig.set_scale(1)
        rig.use_rig_file(None)


def _where_the_cameras_look() -> np.ndarray:
    """The point nearest the three cameras' optical axes (least squares over the lines)."""
    poses = rig.world_from_sensor()
    A, b = np.zeros((3, 3)), np.zeros(3)
    for name in rig.CAMERAS:
        axis, centre = poses[name][:3, 2], poses[name][:3, 3]
        projector = np.eye(3) - np.outer(axis, axis)
        A += projector
        b += projector @ centre
    return np.linalg.solve(A, b)


def _simulate(out, seconds, seed, fps, jpeg_quality, people, therapist_face, scale) -> dict:
    started = time.perf_counter()
    rng = np.random.default_rng(seed)
    poses = rig.world_from_sensor()
    writer = SessionWriter(str(out), _geometry.parse_rig(rig.rig_json(), "rigsense.sim rig"),
                           name=f"sim-seed{seed}" + ("" if people == 1 else f"-people{people}") + ("" if scale == 1 else f"-scale{scale}")
                           + ("" if rig.rig_source() is None else "-rig"), jpeg_quality=jpeg_quality, duration_s=float(seconds))
    samples = audio.synthesise(seconds, rng)
    sizes = [rig.image_size(name) for name in rig.CAMERAS + ("kinect0", "kinect1")]
    noise = render.NoiseBank(rng, shape=(max(520 * scale, max(h for _, h in sizes) + 40),
                                         max(680 * scale, max(w for w, _ in sizes) + 40), 3))
    frames = int(np.floor(seconds * fps + 1e-9))
    samples_per_frame = audio.SAMPLE_RATE_HZ / fps
    written = 0
    bodies = therapist.KinectBodies() if people == 2 else None
    for i in range(frames):
        t = i / fps
        truth = scenario.state_at(t)
        adult = therapist.state_at(t, truth.head_centre) if people == 2 else None
        adult_face = (scenario.posed_face(adult.world_from_head, adult.head_centre)
                      if adult is not None and therapist_face else None)
        for sensor in rig.CAMERAS + ("kinect0",):
            K, (w, h) = rig.intrinsics(sensor), rig.image_size(sensor)
            image = render.background(sensor, w, h).copy()
            if adult_face is not None:
                # The farther face first, so the nearer one covers it.
                centre = poses[sensor][:3, 3]
                if np.linalg.norm(adult_face.face_point - centre) > np.linalg.norm(truth.face_point - centre):
                    render.draw_face(image, adult_face, poses[sensor], K, render.THERAPIST_FACE_GAIN_BGR)
                    render.draw_face(image, truth, poses[sensor], K)
                else:
                    render.draw_face(image, truth, poses[sensor], K)
                    render.draw_face(image, adult_face, poses[sensor], K, render.THERAPIST_FACE_GAIN_BGR)
            else:
                render.draw_face(image, truth, poses[sensor], K)
            writer.add_colour(sensor, t, render.add_noise(image, noise))
        K0 = rig.intrinsics("kinect0")
        depth_others, top_others = (), ()
        if adult is not None:
            depth_others = [(adult.head_centre, therapist.HEAD_RADIUS_M),
                            (0.5 * (adult.joints[0] + adult.hip), therapist.TORSO_RADIUS_M + 0.03)]
            top_others = [(adult.head_centre, therapist.HEAD_RADIUS_M, (45, 50, 60)),
                          (adult.joints[9], 0.04, render.SKIN_BGR)]
        writer.add_depth("kinect0", t, render.kinect0_depth(truth, scenario, poses["kinect0"], K0,
                                                            rig.image_size("kinect0"), noise, depth_others))
        colour, depth = render.kinect1_view(truth, scenario, poses["kinect1"], rig.intrinsics("kinect1"),
                                            rig.image_size("kinect1"), noise, top_others)
        writer.add_colour("kinect1", t, colour)
        writer.add_depth("kinect1", t, depth)
        # Skeleton in the Kinect0 sensor frame, with 1 cm joint noise.
        R0, t0 = poses["kinect0"][:3, :3], poses["kinect0"][:3, 3]
        joints_in_sensor = (truth.joints - t0) @ R0 + rng.normal(0, 0.01, truth.joints.shape)
        if adult is None:
            writer.add_skeleton("kinect0", t, np.ascontiguousarray(joints_in_sensor), True)
        else:
            adult_in_sensor = (adult.joints - t0) @ R0 + rng.normal(0, 0.01, adult.joints.shape)
            child_hidden = therapist.occluded(t0, truth.joints, therapist.therapist_volumes(adult))
            adult_hidden = therapist.occluded(t0, adult.joints, therapist.child_volumes(truth.joints))
            ids = {"child": bodies.update(t, "child", therapist.hidden(child_hidden)),
                   "therapist": bodies.update(t, "therapist", therapist.hidden(adult_hidden))}
            seen = []
            for name, joints, mask in (("child", joints_in_sensor, child_hidden),
                                       ("therapist", adult_in_sensor, adult_hidden)):
                if ids[name] is not None:
                    # An occluded joint of a tracked body is "inferred" by the SDK: written (the
                    # session format takes no NaN in a tracked body) with more noise.
                    j = joints + np.where(mask[:, None], rng.normal(0, therapist.INFERRED_NOISE_M, joints.shape), 0.0)
                    seen.append((ids[name], np.ascontiguousarray(j)))
            seen.sort(key=lambda body: body[0])   # the SDK's order: by body id, not by person
            if seen:
                writer.add_skeleton("kinect0", t, seen[0][1], True, seen[0][0], seen[1:])
            else:
                writer.add_skeleton("kinect0", t, np.full((10, 3), np.nan), False)
            columns, values = ground_truth.people_row(truth, adult, ids, child_hidden, adult_hidden)
            writer.add_log("ground_truth/people", t, values, columns)
        end = int(round((i + 1) * samples_per_frame)) if i + 1 < frames else len(samples)
        writer.add_audio("kinect0", 0.0, np.ascontiguousarray(samples[written:end]), audio.SAMPLE_RATE_HZ)
        written = end
        face_hidden = None
        if adult is not None:
            # Her face (drawn at her head) hides the child's from a camera whose line of sight to
            # the child's face passes through her head; without her face drawn nothing does.
            her_head = [(adult.head_centre, adult.head_centre, therapist.HEAD_RADIUS_M)]
            face_hidden = [bool(adult_face is not None and
                                therapist.occluded(poses[c][:3, 3], truth.face_point[None], her_head)[0])
                           for c in rig.CAMERAS]
        for name, (columns, values) in ground_truth.rows(truth, face_hidden).items():
            writer.add_log(f"ground_truth/{name}", t, values, columns)
    writer.close()
    return {"frames": frames, "seconds": float(seconds), "elapsed_s": time.perf_counter() - started,
            "directory": str(Path(out).resolve()), "people": people, "scale": scale}
