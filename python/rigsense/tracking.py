"""rigsense.tracking (see docs/)."""
from ._tracking import *  # noqa: F401,F403
