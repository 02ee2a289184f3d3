"""The rig of report 001 §2 and Table 5.1, in the world frame of docs/world.md.

World frame = the front Kinect's skeleton space (Kinect SDK convention): x to the child's right
(the sensor's left), y up, z out of the sensor towards the child, metres. Report 001 Table 5.1
gives the three cameras "with respect to the Kinect0" as P = R P' + t with t in millimetres,
i.e. ``world_from_camera`` in this frame (their optical axes meet about 0.8 m in front of the
Kinect, where the child sits). The Kinect0 colour camera itself is an OpenCV camera (x right,
y down), so ``world_from_kinect0 = diag(-1, -1, 1)``.

:func:`use_rig_file` replaces that rig by a rig file's (e.g. the DREAM rig that
``rigsense-calibrate import-dream`` writes): its poses and intrinsics, the sensor names mapped onto
the simulator's (docs/geometry.md, "The DREAM rig").
"""
from __future__ import annotations

import json

import numpy as np

__all__ = [
    "image_size", "intrinsics", "orthonormalised", "rig_json", "rig_source", "set_scale", "use_rig_file",
    "world_from_sensor",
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
    if _loaded is not None:
        return {name: T.copy() for name, T in _loaded["poses"].items()}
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
    if _loaded is not None:
        return _scaled_K(_loaded["K"][sensor])
    f = _scale * (KINECT_FOCAL_PX if sensor.startswith("kinect") else CAMERA_FOCAL_PX)
    w, h = image_size(sensor)
    return np.array([[f, 0, (w - 1) / 2.0], [0, f, (h - 1) / 2.0], [0, 0, 1.0]])


def image_size(sensor: str):
    if _loaded is not None:
        w, h = _loaded["size"][sensor]
        return (w // _rig_divisor(), h // _rig_divisor())
    w, h = KINECT_SIZE if sensor.startswith("kinect") else CAMERA_SIZE
    return (_scale * w, _scale * h)


def _sensor_entry(name: str, T: np.ndarray, K: np.ndarray, with_skew: bool = False, cam_id=None) -> dict:
    """One sensor of the rig file: its intrinsics at the rendered size and its pose; a Kinect's depth
    is simulated on its colour grid (registered: the same camera, identity colour_from_depth)."""
    w, h = image_size(name)
    camera = {"width": w, "height": h, "fx": K[0, 0], "fy": K[1, 1], "cx": K[0, 2], "cy": K[1, 2]}
    if with_skew:
        camera["skew"] = K[0, 1]
    entry = {"id": name, "kind": "kinect_v1" if name.startswith("kinect") else "camera", "intrinsics": camera,
             "world_from_sensor": {"R": T[:3, :3].tolist(), "t": T[:3, 3].tolist()}}
    if name.startswith("kinect"):
        entry["depth_intrinsics"] = camera
        entry["colour_from_depth"] = {"R": np.eye(3).tolist(), "t": [0.0, 0.0, 0.0]}
        entry["depth_scale"] = 1000.0
    if cam_id is not None:
        entry["cam_id"] = cam_id
    return entry


def rig_json() -> str:
    """The rig file (docs/session-format.md) as JSON text, for rigsense.geometry.parse_rig."""
    if _loaded is not None:
        return _loaded_rig_json()
    sensors = [_sensor_entry(name, T, intrinsics(name)) for name, T in world_from_sensor().items()]
    order = ["kinect0", "camera0", "camera1", "camera2", "kinect1"]
    sensors.sort(key=lambda s: order.index(s["id"]))
    return json.dumps({"version": 1, "world_frame": "kinect0_skeleton", "sensors": sensors}, indent=2)


# --- a rig file instead of report 001's rig ------------------------------------------------------

#: The rig file in use (None: report 001's rig above): poses, K and sizes under the simulator's names.
_loaded = None


def _rig_divisor() -> int:
    """A rig file's images are rendered at its own size with scale 2, at half of it with scale 1
    (DREAM's 1280x960 and 640x480 then become the simulator's usual 640x480 and 320x240)."""
    return 2 // _scale


def _scaled_K(K: np.ndarray) -> np.ndarray:
    """K for images 1/d the size: pixel centres map as u' = (u + 0.5) / d - 0.5."""
    d = float(_rig_divisor())
    out = np.array(K, float)
    out[0, 0], out[0, 1], out[1, 1] = K[0, 0] / d, K[0, 1] / d, K[1, 1] / d
    out[0, 2], out[1, 2] = (K[0, 2] + 0.5) / d - 0.5, (K[1, 2] + 0.5) / d - 0.5
    return out


def rig_source():
    """The rig file in use, or None for report 001's rig."""
    return None if _loaded is None else _loaded["source"]


def use_rig_file(path) -> dict:
    """Renders the next sessions on the rig of `path` (None: back to report 001's rig).

    The simulator's sensor names stay what its scenario and ground truth use: ``camera0``,
    ``camera1``, ``camera2`` are the rig's cameras whose camID (``geometry.cam_id_of``: ``cam_id``,
    else the place among the cameras) is 0, 1, 2 (report 001: middle, left, right; for the DREAM
    rig camera_middle, camera_left, camera_right); ``kinect0`` and ``kinect1`` are the sensors of
    those ids. Returns {simulator name: the rig's id}. Raises ValueError when the rig lacks one of
    them, OSError (rigsense.FileError) when the file does not read.
    """
    global _loaded
    if path is None:
        _loaded = None
        return {}
    from .. import _geometry
    rig = _geometry.load_rig(str(path))
    if rig.world_frame != "kinect0_skeleton":
        raise ValueError(f"rig: {path}: world_frame must be kinect0_skeleton (the y-up frame of docs/world.md the "
                         f"scenario is written in), got {rig.world_frame!r}")
    names = {}
    for index, sensor in enumerate(rig.sensors):
        if sensor.kind == "camera":
            cam_id = _geometry.cam_id_of(rig, index)
            if cam_id in (0, 1, 2):
                if f"camera{cam_id}" in names:
                    raise ValueError(f"rig: {path}: two cameras with camID {cam_id} "
                                     f"({names[f'camera{cam_id}']}, {sensor.id})")
                names[f"camera{cam_id}"] = sensor.id
    for kinect in ("kinect0", "kinect1"):
        if any(s.id == kinect for s in rig.sensors):
            names[kinect] = kinect
    missing = [n for n in CAMERAS + ("kinect0", "kinect1") if n not in names]
    if missing:
        raise ValueError(f"rig: {path}: the simulator needs cameras with camID 0, 1, 2 and sensors kinect0, "
                         f"kinect1; missing {', '.join(missing)} (sensors: {', '.join(s.id for s in rig.sensors)})")
    poses, Ks, sizes = {}, {}, {}
    for name, rig_id in names.items():
        sensor = rig.sensor(rig_id)
        poses[name] = np.asarray(sensor.world_from_sensor.matrix, float)
        Ks[name] = np.asarray(sensor.colour.K, float)
        sizes[name] = (int(sensor.colour.width), int(sensor.colour.height))
        if sizes[name][0] <= 0 or sizes[name][1] <= 0:
            raise ValueError(f"rig: {path}: sensor {rig_id} has no image size")
    _loaded = {"source": str(path), "names": names, "poses": poses, "K": Ks, "size": sizes,
               "cam_id": {f"camera{k}": k for k in range(3)}}
    return dict(names)


def _loaded_rig_json() -> str:
    """The session's rig file: the loaded rig's poses and intrinsics (scaled as rendered; the
    Kinects' depth rendered on their colour grid, so depth = colour and identity colour_from_depth,
    as for report 001's rig), under the simulator's names, with camID kept."""
    sensors = [_sensor_entry(name, _loaded["poses"][name], intrinsics(name), with_skew=True,
                             cam_id=None if name.startswith("kinect") else _loaded["cam_id"][name])
               for name in ("kinect0",) + CAMERAS + ("kinect1",)]
    return json.dumps({"version": 1, "world_frame": "kinect0_skeleton", "sensors": sensors}, indent=2)
