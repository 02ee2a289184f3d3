"""Arm gestures on Kinect v1 skeletons, for the waving detector's hard negatives (issue 26 part 4).

A kinematic upper body (spine, shoulders, shoulder-elbow-wrist-hand chains; legs standing) in
the person's own frame (x to the person's right, y up, z forward, as rigsense.body's body frame),
driven per action by arm directions over time, then turned and tilted relative to the sensor and
observed like a Kinect v1: the 20-joint SDK order (rigsense.body.joint_names('kinect_v1')), world
frame y up, a few cm of joint noise, occasional jumps and dropouts (NaN), 15 or 30 Hz with
timestamp jitter and dropped frames.

Positives: ``wave_high`` (one forearm swinging side to side about the elbow, hand above it,
1-3 Hz), ``wave_horizontal`` (the arm out at shoulder height sweeping side to side),
``wave_two_hand``, ``wave_overhead`` (slow large arm sweeps over the head, as UTKinect's waveHands).
Negatives: ``hammer``, ``punch``, ``catch``, ``throw_high``, ``draw_x``, ``draw_tick``,
``draw_circle``, ``clap_chest``, ``clap_overhead``, ``reach_toy``, ``scratch_head``, ``walk_swing``,
``idle``.

``make_dataset(seed, subjects)`` gives every action once per subject; the same seed gives the same
sequences. ``python -m rigsense.sim.gestures --seed 1 --subjects 4 --out gestures.npz`` writes one.
numpy only.
"""
from __future__ import annotations

import argparse
from dataclasses import dataclass

import numpy as np

__all__ = [
    "POSITIVES", "NEGATIVES", "ACTIONS", "JOINTS", "Subject", "draw_subject", "make_dataset",
    "perform",
]


POSITIVES = ("wave_high", "wave_horizontal", "wave_two_hand", "wave_overhead")
NEGATIVES = ("hammer", "punch", "catch", "throw_high", "draw_x", "draw_tick", "draw_circle", "clap_chest",
             "clap_overhead", "reach_toy", "scratch_head", "walk_swing", "idle")
ACTIONS = POSITIVES + NEGATIVES

# Kinect v1 (NUI_SKELETON_POSITION) order, as rigsense.body.joint_names('kinect_v1').
JOINTS = ("HipCenter", "Spine", "ShoulderCenter", "Head", "ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft",
          "ShoulderRight", "ElbowRight", "WristRight", "HandRight", "HipLeft", "KneeLeft", "AnkleLeft", "FootLeft",
          "HipRight", "KneeRight", "AnkleRight", "FootRight")
_INDEX = {name: i for i, name in enumerate(JOINTS)}


@dataclass(frozen=True)
class Subject:
    """One performer: size, speed and how they stand in front of the sensor."""
    id: int
    height_m: float       # 1.1 (a child) .. 1.95 (a tall adult)
    tempo: float          # multiplies every action's frequency
    amplitude: float      # multiplies every action's angular / spatial amplitude
    right_handed: bool
    yaw_rad: float        # facing direction relative to facing the sensor
    tilt_rad: float       # sensor pitch (the world frame is the sensor's, y up)
    distance_m: float
    noise_m: float        # joint noise sigma (hands and wrists 1.3x)
    fps: float            # 15 or 30


def draw_subject(rng: np.random.Generator, subject_id: int) -> Subject:
    return Subject(id=subject_id, height_m=float(rng.uniform(1.1, 1.95)), tempo=float(rng.uniform(0.8, 1.25)),
                   amplitude=float(rng.uniform(0.8, 1.2)), right_handed=bool(rng.random() < 0.8),
                   yaw_rad=float(np.radians(rng.uniform(-40, 40))), tilt_rad=float(np.radians(rng.uniform(-10, 10))),
                   distance_m=float(rng.uniform(1.8, 3.2)), noise_m=float(rng.uniform(0.008, 0.025)),
                   fps=float(rng.choice([15.0, 30.0])))


def _direction(elevation, azimuth, outward):
    """Unit vectors in the person's frame: elevation from horizontal (+ up), azimuth from forward
    towards the arm's own side (`outward` +1 right arm, -1 left)."""
    e, a = np.asarray(elevation, float), np.asarray(azimuth, float)
    return np.stack([outward * np.cos(e) * np.sin(a), np.sin(e), np.cos(e) * np.cos(a)], axis=-1)


def _smoothstep(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


class _Body:
    """Segment lengths and the standing joints of one subject, in the person's frame (metres)."""

    def __init__(self, s: Subject):
        h = s.height_m
        self.shoulder_y, self.half_width = 0.82 * h, 0.105 * h
        self.upper, self.fore, self.hand = 0.17 * h, 0.145 * h, 0.045 * h

    def shoulder(self, outward):
        return np.array([outward * self.half_width, self.shoulder_y, 0.0])

    def ik_elbow(self, shoulder, wrist, outward):
        """Elbow of a two-link arm reaching `wrist` (T, 3), bent outwards and down (pole vector)."""
        d = wrist - shoulder
        dist = np.linalg.norm(d, axis=-1, keepdims=True)
        reach = np.clip(dist, 1e-3, 0.999 * (self.upper + self.fore))
        d = d / np.maximum(dist, 1e-9)
        along = (self.upper ** 2 - self.fore ** 2 + reach ** 2) / (2 * reach)
        radius = np.sqrt(np.maximum(self.upper ** 2 - along ** 2, 0.0))
        pole = np.array([outward * 0.7, -0.7, -0.2])
        pole = pole - np.sum(pole * d, axis=-1, keepdims=True) * d
        pole /= np.maximum(np.linalg.norm(pole, axis=-1, keepdims=True), 1e-9)
        return shoulder + along * d + radius * pole


def _rest(t, outward):
    """Arm hanging by the side with the forearm a little forward (elevation, azimuth per segment)."""
    one = np.ones_like(t)
    return -1.35 * one, 0.25 * one, -1.1 * one, 0.15 * one


class _Gesture:
    """One arm's trajectory: either directions (upper e/a, forearm e/a) or wrist targets."""

    def __init__(self, directions=None, wrist=None):
        self.directions, self.wrist = directions, wrist


def _arm_gesture(action, t, body, outward, rng, tempo, amp, phase, mirror):
    """The active arm's trajectory for `action` over times `t` (seconds since the gesture began)."""
    two_pi = 2 * np.pi
    if action in ("wave_high", "wave_two_hand"):
        f = tempo * rng.uniform(1.0, 2.6)
        swing = amp * np.radians(rng.uniform(25, 45))
        theta = np.radians(rng.uniform(-5, 20)) + mirror * swing * np.sin(two_pi * f * t + phase)
        up_e = np.radians(rng.uniform(-5, 40)) * np.ones_like(t)
        up_a = np.radians(rng.uniform(50, 85)) * np.ones_like(t)
        # Forearm in the frontal plane: theta from vertical, towards the arm's own side.
        fore_e, fore_a = np.pi / 2 - np.abs(theta), np.where(theta >= 0, np.pi / 2, -np.pi / 2)
        fore_a = fore_a * np.ones_like(t) + np.radians(rng.uniform(-10, 10))
        return _Gesture(directions=(up_e, up_a, fore_e, fore_a))
    if action == "wave_horizontal":
        f = tempo * rng.uniform(0.8, 1.6)
        centre, swing = np.radians(rng.uniform(25, 55)), amp * np.radians(rng.uniform(25, 40))
        a = centre + swing * np.sin(two_pi * f * t + phase)
        e = np.radians(rng.uniform(-10, 15)) * np.ones_like(t)
        return _Gesture(directions=(e, a, e + np.radians(rng.uniform(0, 20)), a + np.radians(15)))
    if action == "wave_overhead":
        f = tempo * rng.uniform(0.45, 0.8)
        low, high = np.radians(rng.uniform(-10, 20)), np.radians(rng.uniform(65, 85))
        e = low + (high - low) * 0.5 * (1 - np.cos(two_pi * f * t + phase))
        a = np.radians(rng.uniform(60, 90)) * np.ones_like(t)
        return _Gesture(directions=(e, a, e + np.radians(10), a))
    if action == "hammer":
        f = tempo * rng.uniform(1.0, 2.2)
        up_e = np.radians(rng.uniform(-10, 25)) * np.ones_like(t)
        up_a = np.radians(rng.uniform(10, 35)) * np.ones_like(t)
        # Forearm in the sagittal plane: from up-and-back to forward-down.
        stroke = 0.5 * (1 - np.cos(two_pi * f * t + phase))
        fore_e = np.radians(95) - amp * np.radians(rng.uniform(100, 130)) * stroke
        return _Gesture(directions=(up_e, up_a, fore_e, np.radians(10) * np.ones_like(t)))
    if action == "punch":
        f = tempo * rng.uniform(0.8, 1.8)
        out = 0.5 * (1 - np.cos(two_pi * f * t + phase)) ** 2
        start = body.shoulder(outward) + np.array([outward * -0.02, -0.08, 0.12]) * body.upper / 0.3
        end = body.shoulder(outward) + np.array([outward * -0.1, 0.0, 0.95 * (body.upper + body.fore)])
        return _Gesture(wrist=start + out[:, None] * (end - start))
    if action == "catch":
        s = _smoothstep(t / 0.6) - _smoothstep((t - 1.0) / 0.5)
        high = body.shoulder(outward) + np.array([-outward * 0.1, 0.15 * amp, 0.85 * (body.upper + body.fore)])
        chest = body.shoulder(outward) + np.array([-outward * 0.12, -0.15, 0.18])
        return _Gesture(wrist=chest + s[:, None] * (high - chest))
    if action == "throw_high":
        # Wind up (arm back over the shoulder), release forward, follow through down.
        e = np.interp(t, [0, 0.6, 0.9, 1.2, 1.8], np.radians([-70, 70, 60, -10, -60]))
        a = np.interp(t, [0, 0.6, 0.9, 1.2], np.radians([20, 100, 60, 10]))
        fe = np.interp(t, [0, 0.6, 0.9, 1.2, 1.8], np.radians([-40, 120, 60, -20, -60]))
        return _Gesture(directions=(e, a, fe, a))
    if action in ("draw_x", "draw_tick", "draw_circle"):
        size = amp * rng.uniform(0.15, 0.28) * body.upper / 0.3
        centre = body.shoulder(outward) + np.array([-outward * 0.1, -0.05, 0.75 * (body.upper + body.fore)])
        if action == "draw_circle":
            f = tempo * rng.uniform(0.5, 1.2)
            aspect = rng.uniform(0.8, 1.25)
            angle = two_pi * f * t + phase
            offset = np.stack([size * np.cos(angle), aspect * size * np.sin(angle), 0 * t], axis=-1)
        else:
            # Draw x: top-left to bottom-right, back up, top-right to bottom-left; tick: down, long up.
            corners = ([[-1, 1], [1, -1], [1, 1], [-1, -1], [-1, 1]] if action == "draw_x"
                       else [[-0.5, 0.1], [0, -0.5], [1, 1], [1, 1], [-0.5, 0.1]])
            period = rng.uniform(1.6, 2.8) / tempo
            u = (t % period) / period * (len(corners) - 1)
            path = np.asarray(corners, float)
            x = np.interp(u, np.arange(len(path)), path[:, 0])
            y = np.interp(u, np.arange(len(path)), path[:, 1])
            offset = np.stack([size * x, size * y, 0 * t], axis=-1)
        return _Gesture(wrist=centre + offset)
    if action in ("clap_chest", "clap_overhead"):
        f = tempo * rng.uniform(1.5, 3.0)
        apart = amp * rng.uniform(0.12, 0.22) * (1 - np.cos(two_pi * f * t)) / 2
        height = -0.15 if action == "clap_chest" else 0.95 * body.upper + 0.1
        forward = 0.3 * (body.upper + body.fore) if action == "clap_chest" else 0.15
        centre = np.array([0.0, body.shoulder_y + height, forward])
        wrist = centre + np.stack([outward * (0.04 + apart), 0 * t, 0 * t], axis=-1)
        return _Gesture(wrist=wrist)
    if action == "reach_toy":
        s = _smoothstep(t / 1.0) - _smoothstep((t - 1.8) / 1.0)
        toy = body.shoulder(outward) + np.array([outward * rng.uniform(-0.1, 0.2), -0.35, 0.8 * (body.upper + body.fore)])
        rest = body.shoulder(outward) + np.array([outward * 0.05, -0.9 * (body.upper + body.fore), 0.05])
        return _Gesture(wrist=rest + s[:, None] * (toy - rest))
    if action == "scratch_head":
        f = tempo * rng.uniform(3.0, 5.0)
        head = np.array([outward * 0.6 * body.half_width, body.shoulder_y + 0.9 * body.upper / 1.7, 0.0])
        jitter = 0.03 * amp * np.stack([np.sin(two_pi * f * t), np.cos(two_pi * f * t * 0.7), 0 * t], axis=-1)
        return _Gesture(wrist=head + jitter)
    if action == "walk_swing":
        f = tempo * rng.uniform(0.8, 1.1)
        a = amp * np.radians(25) * np.sin(two_pi * f * t + phase)
        e = -np.pi / 2 + np.abs(a) + 0.05
        az = np.where(a >= 0, 0.0, np.pi)
        return _Gesture(directions=(e, az, e + 0.3, az))
    if action == "idle":
        drift = [np.cumsum(rng.normal(0, 0.01, t.shape)) for _ in range(3)]
        e0, a0, fe0, fa0 = _rest(t, outward)
        return _Gesture(directions=(e0 + 0.2 * np.tanh(drift[0]), a0 + 0.3 * np.tanh(drift[1]),
                                    fe0 + 0.5 * np.tanh(drift[2]), fa0))
    raise ValueError(f"action: unknown {action!r}; one of {', '.join(ACTIONS)}")


def _arm_positions(gesture, t, body, outward, blend):
    """Shoulder, elbow, wrist, hand (T, 3) each, the gesture blended in and out of rest by `blend`."""
    shoulder = np.broadcast_to(body.shoulder(outward), t.shape + (3,))
    e0, a0, fe0, fa0 = _rest(t, outward)
    rest_elbow = shoulder + body.upper * _direction(e0, a0, outward)
    rest_wrist = rest_elbow + body.fore * _direction(fe0, fa0, outward)
    if gesture.directions is not None:
        e, a, fe, fa = (np.asarray(x, float) * np.ones_like(t) for x in gesture.directions)
        b = blend
        e, a, fe, fa = e0 + b * (e - e0), a0 + b * (a - a0), fe0 + b * (fe - fe0), fa0 + b * (fa - fa0)
        elbow = shoulder + body.upper * _direction(e, a, outward)
        wrist = elbow + body.fore * _direction(fe, fa, outward)
    else:
        wrist = rest_wrist + blend[:, None] * (gesture.wrist - rest_wrist)
        elbow = body.ik_elbow(shoulder, wrist, outward)
    fore = wrist - elbow
    hand = wrist + body.hand * fore / np.maximum(np.linalg.norm(fore, axis=-1, keepdims=True), 1e-9)
    return shoulder, elbow, wrist, hand


def _rotation(yaw, tilt):
    cy, sy, ct, st = np.cos(yaw), np.sin(yaw), np.cos(tilt), np.sin(tilt)
    about_up = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    about_x = np.array([[1, 0, 0], [0, ct, -st], [0, st, ct]])
    return about_x @ about_up


def perform(action: str, subject: Subject, rng: np.random.Generator) -> dict:
    """One sequence of `action` by `subject`: rest, the gesture, rest.

    Returns a dict: ``joints`` (T, 20, 3) metres in the sensor frame (y up; NaN = not tracked),
    ``timestamps_s`` (T,), ``gesture`` (T,) bool (the frames where the gesture is performed),
    ``action``, ``subject`` (id), ``positive`` (a wave), ``fps``.
    """
    if action not in ACTIONS:
        raise ValueError(f"action: unknown {action!r}; one of {', '.join(ACTIONS)}")
    body = _Body(subject)
    lead, length, tail = rng.uniform(0.8, 2.0), rng.uniform(3.0, 6.0), rng.uniform(0.8, 2.0)
    if action in ("catch", "throw_high"):
        length = 2.0
    if action == "reach_toy":
        length = 3.0
    dt = 1.0 / subject.fps
    t = np.arange(0.0, lead + length + tail, dt)
    local = t - lead
    blend = _smoothstep((local + 0.3) / 0.4) * (1 - _smoothstep((local - length) / 0.4))
    active = (local >= 0) & (local <= length)
    # Gesture time frozen outside the window so that rest does not keep oscillating.
    g_time = np.clip(local, 0.0, length)
    two_hands = action in ("wave_two_hand", "wave_overhead", "catch", "clap_chest", "clap_overhead", "walk_swing",
                           "idle") and not (action == "wave_overhead" and rng.random() < 0.3)
    main = +1 if subject.right_handed else -1
    phase = rng.uniform(0, 2 * np.pi)
    arms = {}
    arm_seed = int(rng.integers(1 << 62))
    for outward in (+1, -1):
        if outward == main or two_hands:
            # Two-handed waves go mirrored or in step; walking swings the arms in opposition.
            mirror = 1.0 if outward == main else float(rng.choice([1.0, -1.0]))
            arm_phase = phase + (np.pi if action == "walk_swing" and outward != main else 0.0)
            # The same draws for both arms of one gesture (same frequency and size), except fidgeting.
            sub = np.random.default_rng(arm_seed + (outward if action == "idle" else 0))
            gesture = _arm_gesture(action, g_time, body, outward, sub, subject.tempo, subject.amplitude, arm_phase,
                                   mirror)
            arms[outward] = _arm_positions(gesture, g_time, body, outward, blend)
        else:
            arms[outward] = _arm_positions(_Gesture(directions=_rest(g_time, outward)), g_time, body, outward, blend)
    n = len(t)
    joints = np.zeros((n, 20, 3))
    h = subject.height_m
    sway = 0.01 * np.sin(2 * np.pi * 0.3 * t + rng.uniform(0, 6))
    put = lambda name, p: joints.__setitem__((slice(None), _INDEX[name]), p)  # noqa: E731
    put("HipCenter", [0, 0.53 * h, 0]); put("Spine", [0, 0.66 * h, 0.01]); put("ShoulderCenter", [0, 0.83 * h, 0])
    put("Head", [0, 0.93 * h, 0.01])
    for side, outward in (("Left", -1), ("Right", +1)):
        shoulder, elbow, wrist, hand = arms[outward]
        put("Shoulder" + side, shoulder); put("Elbow" + side, elbow); put("Wrist" + side, wrist)
        put("Hand" + side, hand)
        put("Hip" + side, [outward * 0.06 * h, 0.51 * h, 0]); put("Knee" + side, [outward * 0.06 * h, 0.28 * h, 0.01])
        put("Ankle" + side, [outward * 0.06 * h, 0.04 * h, 0]); put("Foot" + side, [outward * 0.06 * h, 0.01, 0.06])
    joints[:, :, 0] += sway[:, None]
    if action == "walk_swing":  # walking across the room: the whole body moves sideways
        joints[:, :, 0] += np.clip(local, 0, length)[:, None] * 0.8 * np.sign(rng.uniform(-1, 1))
    # Person frame (x right, y up, z forward) -> sensor frame: facing the sensor (forward = -z),
    # turned by yaw, the sensor pitched by tilt, standing distance_m in front at the floor 0.8 m
    # below the sensor.
    flip = np.diag([1.0, 1.0, -1.0])
    rotation = _rotation(subject.yaw_rad, subject.tilt_rad) @ flip
    world = joints @ rotation.T + np.array([0.0, -0.8, subject.distance_m]) @ _rotation(0, subject.tilt_rad).T
    # Kinect-like observation noise, hands noisier; jumps of a joint for a few frames; dropouts.
    sigma = np.full(20, subject.noise_m)
    for name in ("HandLeft", "HandRight", "WristLeft", "WristRight"):
        sigma[_INDEX[name]] *= 1.3
    world += rng.normal(0, 1, world.shape) * sigma[None, :, None]
    for _ in range(rng.poisson(0.004 * n * 20)):
        i, j = rng.integers(n), rng.integers(20)
        world[i:i + rng.integers(1, 4), j] += rng.normal(0, 0.15, 3)
    world[rng.random((n, 20)) < 0.01] = np.nan
    # Timestamps with jitter; dropped frames removed.
    times = t + rng.normal(0, 0.003, n)
    times = np.maximum.accumulate(times)
    keep = rng.random(n) >= rng.uniform(0.0, 0.05)
    return {"joints": world[keep], "timestamps_s": times[keep], "gesture": active[keep], "action": action,
            "subject": subject.id, "positive": action in POSITIVES, "fps": subject.fps}


def make_dataset(seed: int, subjects: int = 6, actions=ACTIONS, first_subject: int = 0) -> list:
    """Every action in `actions` once per subject; subjects ``first_subject ..`` drawn from `seed`.

    Deterministic by seed: the same arguments give the same sequences (see :func:`perform`).
    """
    rng = np.random.default_rng(seed)
    out = []
    people = [draw_subject(rng, first_subject + k) for k in range(subjects)]
    for person in people:
        for action in actions:
            out.append(perform(action, person, np.random.default_rng(rng.integers(1 << 62))))
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m rigsense.sim.gestures", description=__doc__.split("\n")[0])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--subjects", type=int, default=6)
    parser.add_argument("--out", required=True, help=".npz file: seq<k>_joints, _timestamps_s, _gesture, _action")
    args = parser.parse_args(argv)
    data = make_dataset(args.seed, args.subjects)
    arrays = {}
    for k, seq in enumerate(data):
        for key in ("joints", "timestamps_s", "gesture"):
            arrays[f"seq{k}_{key}"] = seq[key]
        arrays[f"seq{k}_action"] = np.array(seq["action"])
        arrays[f"seq{k}_subject"] = np.array(seq["subject"])
    np.savez_compressed(args.out, **arrays)
    print(f"{len(data)} sequences ({args.subjects} subjects x {len(ACTIONS)} actions) -> {args.out}")


if __name__ == "__main__":
    main()
