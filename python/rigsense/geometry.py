"""Cameras, depth back-projection, depth-to-colour registration and rigid transforms.

Frames are in names: ``x_in_world = world_from_cam * x_in_cam``. See docs/geometry.md.
"""
from ._geometry import (  # noqa: F401
    DreamReading,
    DreamRig,
    DreamSettings,
    PinholeCamera,
    RigidTransform,
    Rig,
    SensorCalibration,
    backproject,
    cam_id_of,
    dream_settings_json,
    load_rig,
    parse_rig,
    point_at_reference_depth,
    register_depth,
    rig_from_dream,
    save_rig,
)
from ._geometry_pose import *  # noqa: F401,F403  (issue 3: EPnP, robust PnP, POSIT, rig calibration)

# Listed, not computed from the extensions, so help(rigsense.geometry) and `import *` show every
# class and a new binding that is not added here fails python/tests/test_module_all.py.
__all__ = [
    # _geometry: cameras, depth, transforms, the rig file (FileError is rigsense.FileError)
    "PinholeCamera", "RigidTransform", "Rig", "SensorCalibration", "backproject", "load_rig", "parse_rig",
    "point_at_reference_depth", "register_depth", "save_rig",
    # _geometry: DREAM's calibration folder imported (docs/geometry.md, "The DREAM rig")
    "DreamReading", "DreamRig", "DreamSettings", "cam_id_of", "dream_settings_json", "rig_from_dream",
    # _geometry_pose: EPnP, robust PnP, POSIT, rig calibration
    "Pose", "PoseResult", "RobustPnPOptions", "calibrate_rig", "epnp", "p3p", "posit", "refine_pose",
    "solve_pnp_resampled", "solve_pnp_robust", "synthetic_pnp",
]


from . import _pickling  # noqa: E402  (results and models pickle)
_pickling.register_options(*_pickling.options_classes(globals()))
