"""rigsense.face (see docs/)."""
from ._face import *  # noqa: F401,F403
