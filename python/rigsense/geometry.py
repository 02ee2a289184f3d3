"""Cameras, depth back-projection, depth-to-colour registration and rigid transforms.

Frames are in names: ``x_in_world = world_from_cam * x_in_cam``. See docs/geometry.md.
"""
from ._geometry import (  # noqa: F401
    PinholeCamera,
    RigidTransform,
    Rig,
    SensorCalibration,
    backproject,
    load_rig,
    parse_rig,
    point_at_reference_depth,
    register_depth,
    save_rig,
)
from ._pose import *  # noqa: F401,F403  (issue 3: EPnP, robust PnP, POSIT, rig calibration)
