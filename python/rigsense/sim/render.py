"""Rendering the simulated sensors: a textured face seen by each camera, irises at the scripted gaze,
Kinect depth by ray casting, and the top Kinect's view of the table and the toys.

The face texture is scikit-image's ``astronaut`` (Eileen Collins, a NASA photograph in the public
domain; Debian's python3-skimage ships it), cropped to the head. It is draped over a face-shaped
relief (``face_relief_m``: the cheeks, forehead and chin recede, the nose stands out 2.2 cm; zero at
both eye centres) in the scripted head pose, and each camera sees it by projecting a dense grid of
texture samples with a z-buffer. A flat photo would not do: seen 30 degrees off, a flat face is
only narrower, so landmarks and head pose could not tell how far it is turned, which is what
camera selection compares (report 001 §5.1). The photo's own irises are painted over with sclera,
and the iris and pupil are drawn where the scripted gaze puts them, clipped to the eye opening, so
eye centres and gaze can be scored.
"""
from __future__ import annotations

import zlib
from functools import lru_cache
from typing import Dict

import numpy as np

from ..optional_imports import require as _require

cv2 = _require("cv2", "rigsense.sim")

__all__ = [
    "NoiseBank", "add_noise", "depth_mm", "draw_face", "face_relief_m", "kinect0_depth",
    "kinect1_view", "project", "texture_to_head",
]


# Texture geometry (pixels of the 140 x 160 crop [40:200, 150:290] of astronaut()).
FACE_CROP = (slice(40, 200), slice(150, 290))
FACE_WIDTH_M = 0.16
FACE_METRES_PER_PX = FACE_WIDTH_M / 140.0
FACE_CENTRE_PX = (70.0, 80.0)
FACE_BOX_CENTRE_PX = (74.5, 73.5)        # centre of OpenCV's frontal-face detection on the photo
# The photo's image-left eye is the person's right eye.
EYE_CENTRES_PX = {"right": (51.5, 60.5), "left": (97.0, 63.0)}
EYE_HALF_AXES_PX = (8.5, 4.2)
IRIS_RADIUS_M = 0.0055
PUPIL_RADIUS_M = 0.0022
SCLERA_BGR = (222, 226, 232)
IRIS_BGR = (40, 60, 95)
SKIN_BGR = (120, 150, 200)


@lru_cache(maxsize=1)
def face_texture() -> np.ndarray:
    """(160, 140, 3) BGR face with the photo's irises replaced by sclera."""
    skimage_data = _require("skimage.data", "rigsense.sim's face texture")

    texture = np.ascontiguousarray(skimage_data.astronaut()[FACE_CROP][:, :, ::-1])
    for u, v in EYE_CENTRES_PX.values():
        cv2.ellipse(texture, (int(round(u * 4)), int(round(v * 4))),
                    (int(EYE_HALF_AXES_PX[0] * 4), int(EYE_HALF_AXES_PX[1] * 4)), 0, 0, 360, SCLERA_BGR, -1,
                    cv2.LINE_AA, shift=2)
    return texture


def project(points_in_world: np.ndarray, world_from_sensor: np.ndarray, K: np.ndarray):
    """(N, 3) world points -> (N, 2) pixels and (N,) depths in the sensor frame."""
    R, t = world_from_sensor[:3, :3], world_from_sensor[:3, 3]
    x = (np.atleast_2d(points_in_world) - t) @ R   # = R^T (p - t) row-wise
    uv = (x @ K.T)[:, :2] / x[:, 2:3]
    return uv, x[:, 2]


# The relief: where on the photo the eyes' midpoint and the nose tip are (texture pixels).
EYES_MIDPOINT_PX = (74.25, 61.75)
NOSE_TIP_PX = (72.0, 85.0)
NOSE_HEIGHT_M = 0.022
FACE_FORWARD_M = 0.08  # the eyes' plane in front of the head centre
SPLAT_SAMPLES_PER_TEXTURE_PX = 2


def face_relief_m(u, v):
    """How far the face surface stands out of the eyes' plane at texture pixel (u, v), metres
    (positive: towards the viewer). An ellipsoid-like fall-off to the sides (radius of curvature
    7.5 cm across, 20 cm up and down) plus a nose ridge rising from the bridge to the tip; zero at
    both eye centres, so the eyes and the pupils of the scenario do not move."""
    u, v = np.asarray(u, np.float64), np.asarray(v, np.float64)
    m = FACE_METRES_PER_PX
    dx, dy = (u - EYES_MIDPOINT_PX[0]) * m, (v - EYES_MIDPOINT_PX[1]) * m
    half_eye_distance = 0.5 * (EYE_CENTRES_PX["left"][0] - EYE_CENTRES_PX["right"][0]) * m
    curvature = -(dx ** 2 - half_eye_distance ** 2) / (2 * 0.075) - dy ** 2 / (2 * 0.20)
    tip_dy = (NOSE_TIP_PX[1] - EYES_MIDPOINT_PX[1]) * m
    rise = np.clip(dy / tip_dy, 0.0, 1.0)
    ridge = np.where(dy < 0, 0.008 * np.exp(-(dy / 0.010) ** 2),
                     np.where(dy <= tip_dy, 0.008 + (NOSE_HEIGHT_M - 0.008) * rise,
                              NOSE_HEIGHT_M * np.exp(-((dy - tip_dy) / 0.008) ** 2)))
    nose_dx = (u - (EYES_MIDPOINT_PX[0] + (NOSE_TIP_PX[0] - EYES_MIDPOINT_PX[0]) * rise)) * m
    width = 0.006 + 0.004 * rise
    return curvature + ridge * np.exp(-nose_dx ** 2 / (2 * width ** 2))


def texture_to_head(u, v) -> np.ndarray:
    """Texture pixels (u, v) -> points on the face surface in the head frame (metres), (..., 3).
    The photo's image-right is the person's left (-x_head); image-down is +y_head; the eyes' plane
    is FACE_FORWARD_M in front of the head centre."""
    u, v = np.asarray(u, np.float64), np.asarray(v, np.float64)
    return np.stack([-(u - FACE_CENTRE_PX[0]) * FACE_METRES_PER_PX, (v - FACE_CENTRE_PX[1]) * FACE_METRES_PER_PX,
                     FACE_FORWARD_M + face_relief_m(u, v)], axis=-1)


@lru_cache(maxsize=2)
def _face_samples(n: int = SPLAT_SAMPLES_PER_TEXTURE_PX):
    """The dense texture grid (n samples per texture pixel): head-frame points (N, 3) and their
    BGR colours (N, 3)."""
    texture = face_texture()
    h, w = texture.shape[:2]
    fine = cv2.resize(texture, (w * n, h * n), interpolation=cv2.INTER_LINEAR)
    v, u = np.mgrid[0:h * n, 0:w * n].astype(np.float64)
    u, v = (u + 0.5) / n - 0.5, (v + 0.5) / n - 0.5
    return texture_to_head(u, v).reshape(-1, 3), fine.reshape(-1, 3)


def _face_point(truth, u: float, v: float) -> np.ndarray:
    return truth.head_centre + truth.world_from_head @ texture_to_head(u, v)


#: The therapist's face of a two-person session (rigsense.sim.therapist): the same photograph (the
#: packages installed here hold no second usable face photograph), darker and warmer, per BGR channel.
THERAPIST_FACE_GAIN_BGR = (0.72, 0.80, 0.95)


def draw_face(image: np.ndarray, truth, world_from_sensor: np.ndarray, K: np.ndarray,
              colour_gain=None) -> bool:
    """Draws the face and the eyes into `image` in place; False when the face is turned away.
    `colour_gain` (B, G, R factors) recolours the skin texture (a second person's face)."""
    forward = truth.world_from_head[:, 2]
    camera_centre = world_from_sensor[:3, 3]
    if forward.dot(camera_centre - truth.face_point) <= 0:
        return False
    # Enough samples that a face near a long-focal camera has no holes (2 per texture pixel at 700 px).
    density = max(SPLAT_SAMPLES_PER_TEXTURE_PX, int(np.ceil(SPLAT_SAMPLES_PER_TEXTURE_PX * K[0, 0] / 700.0)))
    points_in_head, colours = _face_samples(density)
    points = truth.head_centre + points_in_head @ truth.world_from_head.T
    uv, z = project(points, world_from_sensor, K)
    if np.any(z <= 0.05):
        return False
    height, width = image.shape[:2]
    col, row = np.round(uv[:, 0]).astype(np.int64), np.round(uv[:, 1]).astype(np.int64)
    inside = (col >= 0) & (col < width) & (row >= 0) & (row < height)
    pixel = (row * width + col)[inside]
    depth, colour = z[inside], colours[inside]
    if colour_gain is not None:
        colour = np.clip(colour.astype(np.float32) * np.asarray(colour_gain, np.float32), 0, 255).astype(np.uint8)
    # z-buffer: per pixel the nearest sample (sort by pixel, then depth; keep each pixel's first).
    order = np.lexsort((depth, pixel))
    first = np.ones(order.size, bool)
    first[1:] = pixel[order][1:] != pixel[order][:-1]
    nearest = order[first]
    image.reshape(-1, 3)[pixel[nearest]] = colour[nearest]
    for side in ("left", "right"):
        _draw_eye(image, truth, side, world_from_sensor, K)
    return True


def _draw_eye(image, truth, side, world_from_sensor, K):
    u0, v0 = EYE_CENTRES_PX[side]
    angles = np.linspace(0, 2 * np.pi, 32, endpoint=False)
    opening = np.array([_face_point(truth, u0 + EYE_HALF_AXES_PX[0] * np.cos(a), v0 + EYE_HALF_AXES_PX[1] * np.sin(a))
                        for a in angles])
    opening_px, _ = project(opening, world_from_sensor, K)
    # The iris: a disc around the pupil point, perpendicular to this eye's gaze.
    pupil = truth.pupils[side]
    gaze = pupil - truth.eyeball_centres[side]
    gaze /= np.linalg.norm(gaze)
    a_axis = np.cross(gaze, [0.0, 1.0, 0.0])
    a_axis /= np.linalg.norm(a_axis)
    b_axis = np.cross(gaze, a_axis)
    def disc(radius):
        ring = pupil + radius * (np.outer(np.cos(angles), a_axis) + np.outer(np.sin(angles), b_axis))
        return project(ring, world_from_sensor, K)[0]
    iris_px, pupil_px = disc(IRIS_RADIUS_M), disc(PUPIL_RADIUS_M)
    x0, y0 = np.floor(opening_px.min(axis=0)).astype(int) - 2
    x1, y1 = np.ceil(opening_px.max(axis=0)).astype(int) + 3
    x0, y0 = max(x0, 0), max(y0, 0)
    x1, y1 = min(x1, image.shape[1]), min(y1, image.shape[0])
    if x1 <= x0 or y1 <= y0:
        return
    shift = 4
    scale = float(1 << shift)
    offset = np.array([x0, y0], np.float64)
    def mask(poly):
        m = np.zeros((y1 - y0, x1 - x0), np.uint8)
        cv2.fillPoly(m, [np.round((poly - offset) * scale).astype(np.int32)], 255, cv2.LINE_AA, shift)
        return m.astype(np.float32) / 255.0
    inside = mask(opening_px)
    roi = image[y0:y1, x0:x1].astype(np.float32)
    for poly, colour in ((iris_px, IRIS_BGR), (pupil_px, (15, 15, 15))):
        alpha = (mask(poly) * inside)[:, :, None]
        roi = roi * (1 - alpha) + alpha * np.array(colour, np.float32)
    image[y0:y1, x0:x1] = np.clip(roi, 0, 255).astype(np.uint8)


@lru_cache(maxsize=8)
def background(sensor: str, width: int, height: int) -> np.ndarray:
    """A smooth, fixed, low-contrast room background per sensor (no face-like structure)."""
    rng = np.random.default_rng(zlib.crc32(sensor.encode()))
    coarse = rng.uniform(70, 150, size=(6, 8, 3)).astype(np.float32)
    coarse[..., 0] *= 0.9
    return cv2.resize(coarse, (width, height), interpolation=cv2.INTER_CUBIC).clip(0, 255).astype(np.uint8)


class NoiseBank:
    """Gaussian noise fields drawn once from the session's seed; each frame takes a random crop of
    one, which is statistically the same as fresh noise per pixel at a fraction of the cost."""

    def __init__(self, rng: np.random.Generator, shape=(520, 680, 3), count: int = 4):
        self.rng = rng
        self.fields = [rng.standard_normal(shape, dtype=np.float32) for _ in range(count)]

    def sample(self, shape) -> np.ndarray:
        field = self.fields[int(self.rng.integers(len(self.fields)))]
        y = int(self.rng.integers(field.shape[0] - shape[0] + 1))
        x = int(self.rng.integers(field.shape[1] - shape[1] + 1))
        crop = field[y:y + shape[0], x:x + shape[1]]
        return crop if len(shape) == 3 else crop[..., 0]


def add_noise(image: np.ndarray, noise: NoiseBank, sigma: float = 2.5) -> np.ndarray:
    noisy = image.astype(np.float32) + sigma * noise.sample(image.shape)
    return np.clip(noisy, 0, 255).astype(np.uint8)


# --- ray casting (Kinect depth, the top view) ---------------------------------------------------

def _rays(world_from_sensor, K, width, height):
    u, v = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
    d_cam = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones_like(u)], axis=-1)
    return world_from_sensor[:3, 3], d_cam @ world_from_sensor[:3, :3].T   # world directions, z_cam = 1


def _sphere(origin, dirs, centre, radius):
    oc = origin - centre
    a = np.einsum("...i,...i", dirs, dirs)
    b = 2 * dirs @ oc
    c = oc @ oc - radius * radius
    disc = b * b - 4 * a * c
    t = (-b - np.sqrt(np.maximum(disc, 0))) / (2 * a)
    return np.where((disc > 0) & (t > 0), t, np.inf)


def _plane_y(origin, dirs, y, x_range=None, z_range=None):
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (y - origin[1]) / dirs[..., 1]
    hit = origin + t[..., None] * dirs
    ok = t > 0
    if x_range:
        ok &= (hit[..., 0] >= x_range[0]) & (hit[..., 0] <= x_range[1])
    if z_range:
        ok &= (hit[..., 2] >= z_range[0]) & (hit[..., 2] <= z_range[1])
    return np.where(ok, t, np.inf)


def _plane_z(origin, dirs, z):
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (z - origin[2]) / dirs[..., 2]
    return np.where(t > 0, t, np.inf)


def _box(origin, dirs, centre, half, world_from_sensor, K):
    """Ray-box hits, computed only inside the box's projected bounding rectangle."""
    out = np.full(dirs.shape[:2], np.inf)
    corners = centre + half * np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    uv, z = project(corners, world_from_sensor, K)
    if np.any(z <= 0):
        return out
    x0, y0 = np.maximum(np.floor(uv.min(axis=0)).astype(int) - 1, 0)
    x1, y1 = np.minimum(np.ceil(uv.max(axis=0)).astype(int) + 2, [dirs.shape[1], dirs.shape[0]])
    if x1 <= x0 or y1 <= y0:
        return out
    out[y0:y1, x0:x1] = _box_hits(origin, dirs[y0:y1, x0:x1], centre, half)
    return out


def _box_hits(origin, dirs, centre, half):
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / dirs
        t0 = (centre - half - origin) * inv
        t1 = (centre + half - origin) * inv
    # No ray direction component is exactly 0 (pixel centres are off the principal point), so
    # plain max/min are safe here and much faster than their nan-aware versions.
    near = np.minimum(t0, t1).max(axis=-1)
    far = np.maximum(t0, t1).min(axis=-1)
    return np.where((far >= near) & (near > 0), near, np.inf)


def depth_mm(t: np.ndarray, noise: NoiseBank) -> np.ndarray:
    """Range along z_cam (t, since the rays have z_cam = 1) -> noisy 16-bit millimetres (0 = no reading)."""
    z = np.where(np.isfinite(t) & (t < 4.0), t, 0.0)
    noisy = z + noise.sample(z.shape) * 1.5e-3 * z * z   # Kinect-like sigma ~ z^2
    return np.where(z > 0, np.round(noisy * 1000), 0).astype(np.uint16)


def kinect0_depth(truth, scene, world_from_sensor, K, size, noise, others=()) -> np.ndarray:
    """`others`: more people's (centre, radius) spheres (head, torso) in the view."""
    origin, dirs = _rays(world_from_sensor, K, *size)
    hits = [_sphere(origin, dirs, truth.head_centre, scene.HEAD_RADIUS_M),
            _sphere(origin, dirs, truth.joints[0] - np.array([0, 0.14, -0.02]), 0.15),
            _plane_y(origin, dirs, scene.TABLE_Y, scene.TABLE_X, scene.TABLE_Z),
            _plane_z(origin, dirs, 2.4)]
    hits += [_sphere(origin, dirs, centre, radius) for centre, radius in others]
    for k, p in truth.toys.items():
        hits.append(_box(origin, dirs, p, np.full(3, scene.TOY_SIZE_M / 2), world_from_sensor, K))
    return depth_mm(np.minimum.reduce(hits), noise)


def kinect1_view(truth, scene, world_from_sensor, K, size, noise, others=()):
    """The top Kinect: (colour BGR, depth mm) of the table, the toys, the child's head and left hand
    (and `others`: more people's (centre, radius, BGR) spheres)."""
    origin, dirs = _rays(world_from_sensor, K, *size)
    layers = [(_plane_y(origin, dirs, -0.75), (62, 60, 58)),
              (_plane_y(origin, dirs, scene.TABLE_Y, scene.TABLE_X, scene.TABLE_Z), (238, 238, 236)),
              (_sphere(origin, dirs, truth.head_centre, scene.HEAD_RADIUS_M), SKIN_BGR),
              (_sphere(origin, dirs, truth.joints[5], 0.035), SKIN_BGR)]
    layers += [(_sphere(origin, dirs, centre, radius), colour) for centre, radius, colour in others]
    for k, p in truth.toys.items():
        layers.append((_box(origin, dirs, p, np.full(3, scene.TOY_SIZE_M / 2), world_from_sensor, K),
                       scene.TOY_COLOURS_BGR[k]))
    ts = np.stack([t for t, _ in layers])
    nearest = np.argmin(ts, axis=0)
    colours = np.array([c for _, c in layers], np.uint8)
    colour = colours[nearest]
    t = np.min(ts, axis=0)
    return add_noise(colour, noise), depth_mm(t, noise)
