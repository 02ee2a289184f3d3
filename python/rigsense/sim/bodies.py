"""Real people in the rig's Kinect view, for checking the pose network and the lifting on rendered
frames with a known 3-D truth (docs/body-pose.md, "On the simulator's rig").

The session simulator's frames hold no body a network can see (a face photograph over colour
noise). Here a real photograph of a person (../shared/data/people, read through a path, never
copied) stands in the room as a *billboard*: a vertical plane at a chosen place and turn, scaled so
the person's shoulders are ``shoulder_width_m`` apart, drawn into the Kinect's colour image by the
plane's homography and into its depth image by ray-plane intersection, over the room's own depth
(the table and the back wall, as :func:`rigsense.sim.render.kinect0_depth` casts them). The truth
of each annotated joint is its point on that plane, in the world frame.

A billboard has no body volume: the joints lie on its surface, so a check lifts with zero
surface-to-centre offsets (``depth_offset_m``); what it tests is the network on the rig's view, the
depth sampling around each keypoint, and the frames (pixels -> camera -> world). It says nothing of
self-occlusion or of how far a real joint centre lies behind the skin.
"""
from __future__ import annotations

import dataclasses
from typing import Dict, List, Sequence, Tuple

import numpy as np

from . import render, rig, scenario
from .render import cv2

__all__ = ["Billboard", "billboard", "render_kinect_view", "room_depth_m"]

UP = scenario.UP


@dataclasses.dataclass
class Billboard:
    """A photo crop standing in the world: crop pixel (x, y) is at origin + x right + y down."""
    photo_bgr: np.ndarray
    origin_in_world: np.ndarray   # (3,) the crop's pixel (0, 0)
    right_in_world: np.ndarray    # (3,) metres per crop pixel along +x
    down_in_world: np.ndarray     # (3,) metres per crop pixel along +y
    joints_in_world: Dict[str, np.ndarray]

    def point(self, xy) -> np.ndarray:
        return self.origin_in_world + xy[0] * self.right_in_world + xy[1] * self.down_in_world


def billboard(photo_bgr: np.ndarray, box_xywh: Sequence[float], joints_px: Dict[str, np.ndarray],
              shoulder_centre_in_world: Sequence[float], facing_point_in_world: Sequence[float],
              yaw_deg: float = 0.0, shoulder_width_m: float = 0.36, head_above_shoulders_m: float = 0.22,
              margin: float = 0.2) -> Billboard:
    """Stands the person of `photo_bgr` (its `box_xywh` grown by `margin` on each side, clipped to
    the photo) in the world: the midpoint of its annotated shoulders at `shoulder_centre_in_world`,
    upright (scenario.UP), facing `facing_point_in_world` turned by `yaw_deg` about the up axis,
    scaled so the shoulders are `shoulder_width_m` apart, or the head point `head_above_shoulders_m`
    from their midpoint if that gives a smaller person (a person turned sideways has close
    shoulders). `joints_px` needs "left_shoulder" and "right_shoulder"; each joint's truth is its
    point on the plane."""
    for name in ("left_shoulder", "right_shoulder"):
        if name not in joints_px:
            raise ValueError(f"joints_px: needs {name} to scale the photo")
    h, w = photo_bgr.shape[:2]
    x, y, bw, bh = (float(v) for v in box_xywh)
    x0, y0 = int(max(0, np.floor(x - margin * bw))), int(max(0, np.floor(y - margin * bh)))
    x1, y1 = int(min(w, np.ceil(x + bw * (1 + margin)))), int(min(h, np.ceil(y + bh * (1 + margin))))
    crop = np.ascontiguousarray(photo_bgr[y0:y1, x0:x1])
    left, right = np.asarray(joints_px["left_shoulder"], float), np.asarray(joints_px["right_shoulder"], float)
    # The scale from the less foreshortened of two lengths: the shoulders (short when the person is
    # turned) and, when the head is annotated, the head to the shoulders' midpoint.
    metres_per_px = shoulder_width_m / max(np.linalg.norm(left - right), 1e-6)
    if "head" in joints_px:
        head_px = np.linalg.norm(np.asarray(joints_px["head"], float) - 0.5 * (left + right))
        metres_per_px = min(metres_per_px, head_above_shoulders_m / max(head_px, 1e-6))
    # Facing the point: the plane's normal is the horizontal direction towards it, turned by yaw.
    centre = np.asarray(shoulder_centre_in_world, float)
    towards = np.asarray(facing_point_in_world, float) - centre
    towards -= towards.dot(UP) * UP
    towards /= np.linalg.norm(towards)
    yaw = np.radians(yaw_deg)
    normal = np.cos(yaw) * towards + np.sin(yaw) * np.cross(UP, towards)
    # The photo's image-right is the person's left; seen from the front that is the viewer's right.
    right_axis = np.cross(UP, normal)
    right_axis /= np.linalg.norm(right_axis)
    r, d = metres_per_px * right_axis, -metres_per_px * UP
    mid = 0.5 * (left + right) - (x0, y0)
    origin = centre - mid[0] * r - mid[1] * d
    board = Billboard(crop, origin, r, d, {})
    board.joints_in_world = {name: board.point(np.asarray(p, float) - (x0, y0)) for name, p in joints_px.items()}
    return board


TABLE_BGR = (238, 238, 236)


def room_depth_m(world_from_sensor: np.ndarray, K: np.ndarray, size: Tuple[int, int]):
    """Ray range along z_cam to the simulated room, metres, and where it is the table: the table top
    and the back wall at z = 2.4 m, as render.kinect0_depth casts them."""
    origin, dirs = render._rays(world_from_sensor, K, *size)
    table = render._plane_y(origin, dirs, scenario.TABLE_Y, scenario.TABLE_X, scenario.TABLE_Z)
    wall = render._plane_z(origin, dirs, 2.4)
    return np.minimum(table, wall), table < wall


def render_kinect_view(boards: List[Billboard], sensor: str = "kinect0", noise_seed: int = 0
                       ) -> Tuple[np.ndarray, np.ndarray]:
    """The sensor's (colour BGR uint8, depth float32 metres, 0 = no reading) with `boards` in the
    room, the nearer board over the farther; Kinect-like depth noise (sigma 1.5 mm x z^2) and the
    simulator's image noise. Intrinsics and pose are the simulator rig's (rig.set_scale applies)."""
    K, (w, h) = rig.intrinsics(sensor), rig.image_size(sensor)
    world_from_sensor = rig.world_from_sensor()[sensor]
    R, c = world_from_sensor[:3, :3], world_from_sensor[:3, 3]
    colour = render.background(sensor, w, h).copy()
    depth, table = room_depth_m(world_from_sensor, K, (w, h))
    colour[table] = TABLE_BGR
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    pixels = np.stack([u, v, np.ones_like(u)], axis=-1)
    for board in sorted(boards, key=lambda b: -np.linalg.norm(b.point(np.array(b.photo_bgr.shape[1::-1]) / 2) - c)):
        # Crop pixel (x, y, 1) -> image pixel: H = K R^T [r, d, o - c].
        H = K @ R.T @ np.column_stack([board.right_in_world, board.down_in_world, board.origin_in_world - c])
        ch, cw = board.photo_bgr.shape[:2]
        warped = cv2.warpPerspective(board.photo_bgr, H, (w, h), flags=cv2.INTER_LINEAR)
        inside = cv2.warpPerspective(np.full((ch, cw), 255, np.uint8), H, (w, h), flags=cv2.INTER_NEAREST) > 0
        # Depth on the plane: back through H^-1 to crop coordinates, then z_cam of that point.
        xyw = pixels @ np.linalg.inv(H).T
        xy = xyw[..., :2] / xyw[..., 2:3]
        points = board.origin_in_world + xy[..., :1] * board.right_in_world + xy[..., 1:2] * board.down_in_world
        z = (points - c) @ R[:, 2]
        nearer = inside & (z > 0) & (z < depth)
        colour[nearer] = warped[nearer]
        depth = np.where(nearer, z, depth)
    rng = np.random.default_rng(noise_seed)
    noise = render.NoiseBank(rng, shape=(h + 8, w + 8, 3), count=1)
    depth_mm = render.depth_mm(depth, noise).astype(np.float32)
    return render.add_noise(colour, noise), depth_mm / 1000.0
