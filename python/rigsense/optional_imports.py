"""rigsense.optional_imports: imports of the optional Python packages, with an error that says what to install.

rigsense's core needs only numpy; parts need more (``pyproject.toml``'s extras say which): the rig
client ZeroMQ (``rigsense[rig]``), the simulator, the drawing helpers and the evaluations OpenCV's
Python module (``rigsense[sim]``, ``rigsense[draw]``), the simulator's face scikit-image, the
plots and reports matplotlib (``rigsense[plots]``), the DREAM dataset's validation jsonschema
(``rigsense[dream]``). On Debian 12 each comes as a python3-* package for /usr/bin/python3.
"""
from __future__ import annotations

import importlib

__all__ = ["PACKAGES", "require"]

#: module -> (Debian package, pip package, rigsense extra)
PACKAGES = {
    "zmq": ("python3-zmq", "pyzmq", "rig"),
    "cv2": ("python3-opencv", "opencv-python", "sim"),
    "skimage": ("python3-skimage", "scikit-image", "sim"),
    "matplotlib": ("python3-matplotlib", "matplotlib", "plots"),
    "jsonschema": ("python3-jsonschema", "jsonschema", "dream"),
}


def require(module: str, needed_by: str):
    """Imports `module` (e.g. "zmq", "matplotlib.pyplot") and returns it; when it is missing, raises
    ImportError naming what needs it and the Debian and pip packages that bring it."""
    try:
        return importlib.import_module(module)
    except ImportError as e:
        top = module.split(".")[0]
        if top not in PACKAGES or (e.name is not None and e.name.split(".")[0] != top):
            raise
        debian, pip_name, extra = PACKAGES[top]
        raise ImportError(f"{needed_by} needs the Python module {top!r}: on Debian `apt-get install {debian}` "
                          f"(for /usr/bin/python3), else `pip install {pip_name}` or `pip install "
                          f"rigsense[{extra}]`", name=top) from e
