"""The rig of report 001 §2 and Table 5.1, in the world frame of docs/world.md.

World frame = the front Kinect's skeleton space (Kinect SDK convention): x to the child's right
(the sensor's left), y up, z out of the sensor towards the child, metres. Report 001 Table 5.1
gives the three cameras "with respect to the Kinect0" as P = R P' + t with t in millimetres,
i.e. ``world_from_camera`` in this frame (their optical axes meet about 0.8 m in front of the
Kinect, where the child sits). The Kinect0 colour camera itself is an OpenCV camera (x right,
y down), so ``world_from_kinect0 = diag(-1, -1, 1)``.
"""
from __future__ import annotations

import json

import numpy as np

__all__ = [
    "image_size", "intrinsics", "orthonormalised", "rig_json", "set_scale", "world_from_sensor",
]


# Report 001 Table 5.1 (rotation rows, translation in mm): world_from_camera.
TABLE_5_1 = {
    "camera0": ([[-0.98808, 0.08217, 0.13015], [-0.01150, -0.88261, 0.46996], [0.15349, 0.46287, 0.87304]],
                [-23.4745, -139.0706, 36.2407]),
    "camera1": ([[-0.94568, 0.24830, 0.20983], [0.01914, -0.60182, 0.79841], [0.32452, 0.75906, 0.56438]],
                [-265.7251, -640.1735, 251.9052]),
    "camera2": ([[-0.83212, -0.43233, -0.34736], [-0.11177, -0.48276, 0.86859], [-0.54321, 0.76160, 0.35339]],
                [457.1840, -634.0433, 509.5746]),
}
#: Selected-camera ids of report 001 §4.2: 0 middle, 1 left, 2 right.
CAMERAS = ("camera0", "camera1", "camera2")

CAMERA_SIZE = (640, 480)   # the report's cameras are 1280x960; half keeps the simulator fast
CAMERA_FOCAL_PX = 700.0
KINECT_SIZE = (320, 240)   # Kinect v1 QVGA mode (the report uses 640x480)
KINECT_FOCAL_PX = 262.5    # 525 px at 640x480, halved

# Kinect v1 microphones in the array (= world) frame, metres (data/audio/README.txt: ch1..ch4).
KINECT_MICS = np.array([[-0.113, 0.0, 0.0], [0.036, 0.0, 0.0], [0.076, 0.0, 0.0], [0.113, 0.0, 0.0]])

#: The top Kinect above the table, looking straight down; image "down" points towards the child.
KINECT1_POSITION = np.array([0.0, 0.80, 0.48])


def orthonormalised(R) -> np.ndarray:
    u, _, vt = np.linalg.svd(np.asarray(R, float))
    return u @ vt


def world_from_sensor() -> dict:
    """4x4 world_from_sensor of every sensor."""
    poses = {}
    for name, (R, t_mm) in TABLE_5_1.items():
        T = np.eye(4)
        T[:3, :3] = orthonormalised(R)
        T[:3, 3] = np.asarray(t_mm) / 1000.0
        poses[name] = T
    poses["kinect0"] = np.diag([-1.0, -1.0, 1.0, 1.0])
    # Kinect1: optical axis (z) = world -y, image x = world +x, image y = world +z.
    T = np.eye(4)
    T[:3, :3] = np.column_stack([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])
    T[:3, 3] = KINECT1_POSITION
    poses["kinect1"] = T
    return poses


#: Image scale of every sensor: 1, the sizes above; 2, DREAM's (cameras 1280x960, Kinects 640x480,
#: the focal lengths doubled with them). :func:`rigsense.sim.simulate` sets it for one session.
_scale = 1


def set_scale(scale: int) -> None:
    """Sets the image scale (1 or 2) for the sessions written next."""
    global _scale
    if scale not in (1, 2):
        raise ValueError(f"scale: must be 1 (cameras 640x480, Kinects 320x240) or 2 (DREAM's 1280x960, 640x480), got {scale}")
    _scale = scale


def intrinsics(sensor: str) -> np.ndarray:
    f = _scale * (KINECT_FOCAL_PX if sensor.startswith("kinect") else CAMERA_FOCAL_PX)
    w, h = image_size(sensor)
    return np.array([[f, 0, (w - 1) / 2.0], [0, f, (h - 1) / 2.0], [0, 0, 1.0]])


def image_size(sensor: str):
    w, h = KINECT_SIZE if sensor.startswith("kinect") else CAMERA_SIZE
    return (_scale * w, _scale * h)


def rig_json() -> str:
    """The rig file (docs/session-format.md) as JSON text, for rigsense.geometry.parse_rig."""
    sensors = []
    for name, T in world_from_sensor().items():
        K = intrinsics(name)
        w, h = image_size(name)
        camera = {"width": w, "height": h, "fx": K[0, 0], "fy": K[1, 1], "cx": K[0, 2], "cy": K[1, 2]}
        entry = {"id": name, "kind": "kinect_v1" if name.startswith("kinect") else "camera",
                 "intrinsics": camera,
                 "world_from_sensor": {"R": T[:3, :3].tolist(), "t": T[:3, 3].tolist()}}
        if name.startswith("kinect"):
            # Depth is simulated on the colour grid (registered): same camera, identity transform.
            entry["depth_intrinsics"] = camera
            entry["colour_from_depth"] = {"R": np.eye(3).tolist(), "t": [0.0, 0.0, 0.0]}
            entry["depth_scale"] = 1000.0
        sensors.append(entry)
    order = ["kinect0", "camera0", "camera1", "camera2", "kinect1"]
    sensors.sort(key=lambda s: order.index(s["id"]))
    return json.dumps({"version": 1, "world_frame": "kinect0_skeleton", "sensors": sensors}, indent=2)
