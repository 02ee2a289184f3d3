"""The world state (report 001 §2, V1-V29), the 25 perception primitives (F1-F25) and the session format.

World frame: the front Kinect's skeleton space (x to the child's right, y up, z towards the
child), metres and radians; the primitives' ``encode()`` gives report 001 §4.4's layouts
(metres, degrees). See docs/world.md, docs/primitives.md and docs/session-format.md.

>>> from rigsense.world import WorldState, primitives
>>> world = WorldState()
>>> world.set_sound(0.0, SoundDirection(horizontal_rad=-0.2, level_db=-20))
>>> primitives.getSoundDirection(world).side
'left'
"""
import sys as _sys

from . import _geometry  # noqa: F401  (RigidTransform, Rig, FileError)
from ._world import (  # noqa: F401
    JOINT_NAMES,
    Eyes,
    Gaze,
    Plane,
    PrimitiveOptions,
    Region,
    Session,
    SessionIssue,
    SessionWriter,
    SoundDirection,
    Stream,
    TrackedObject,
    WorldSnapshot,
    WorldState,
    open_session,
    primitives,
    read_audio,
    read_colour,
    read_depth,
)

# `import rigsense.world.primitives` and `from rigsense.world.primitives import getArmAngle` work too.
_sys.modules[__name__ + ".primitives"] = primitives

__all__ = [
    "JOINT_NAMES", "Eyes", "Gaze", "Plane", "PrimitiveOptions", "Region", "Session", "SessionIssue",
    "SessionWriter", "SoundDirection", "Stream", "TrackedObject", "WorldSnapshot", "WorldState",
    "open_session", "primitives", "read_audio", "read_colour", "read_depth",
]


from . import _pickling  # noqa: E402  (results and models pickle)
_pickling.register_options(*_pickling.options_classes(globals()))
