"""rigsense: perception kernels for a person in a room watched by several sensors.

Modules: ``rigsense.geometry`` (cameras, depth, transforms, pose), ``rigsense.face``,
``rigsense.tracking``, ``rigsense.audio``, ``rigsense.body``, ``rigsense.world``, ``rigsense.rig``.
Arrays are numpy in and numpy out; units are SI (metres, radians, seconds) unless a name says
``_deg`` or ``_px``. Bad input raises ``ValueError`` naming the argument.
"""
from . import _geometry  # first: the types the other modules use (RigidTransform, ...)
from ._geometry import FileError

__version__ = _geometry.__version__
__all__ = ["FileError", "__version__"]
