"""rigsense.audio (see docs/)."""
from ._audio import *  # noqa: F401,F403
