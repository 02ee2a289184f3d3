"""rigsense.world (see docs/)."""
from ._world import *  # noqa: F401,F403
