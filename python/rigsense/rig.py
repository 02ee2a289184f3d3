"""rigsense.rig (see docs/)."""
from ._rig import *  # noqa: F401,F403
