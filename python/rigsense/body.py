"""rigsense.body (see docs/)."""
from ._body import *  # noqa: F401,F403
