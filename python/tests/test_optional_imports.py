"""An optional Python module that is missing gives an ImportError that says who needs it and which
Debian and pip packages bring it (rigsense.optional_imports); the extras in pyproject.toml name them."""
import sys
import tomllib
from pathlib import Path

import pytest

from rigsense import optional_imports, rig

ROOT = Path(__file__).resolve().parents[2]


def test_a_missing_module_names_the_debian_and_pip_packages(monkeypatch):
    monkeypatch.setitem(sys.modules, "zmq", None)  # import zmq now raises ImportError
    with pytest.raises(ImportError, match=r"rigsense.rig.subscribe needs the Python module 'zmq': on Debian "
                                          r"`apt-get install python3-zmq`.*pip install pyzmq.*rigsense\[rig\]"):
        next(iter(rig.subscribe("tcp://127.0.0.1:1", timeout_s=0.1)))
    with pytest.raises(ImportError, match="rigsense.rig.control needs .*python3-zmq"):
        rig.control("tcp://127.0.0.1:1", "status")


def test_an_unknown_module_or_a_broken_dependency_is_not_relabelled(monkeypatch):
    with pytest.raises(ImportError) as e:
        optional_imports.require("rigsense_no_such_module", "x")
    assert "apt-get" not in str(e.value)


def test_every_extra_the_helper_names_is_declared():
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    for module, (debian, pip_name, extra) in optional_imports.PACKAGES.items():
        assert debian.startswith("python3-"), debian
        assert pip_name in extras[extra] and pip_name in extras["all"], (module, extra)


def test_plots_force_no_backend():
    # A backend chosen before importing rigsense.plots (as a notebook's inline one is) stays.
    import importlib

    import matplotlib
    import rigsense.plots
    chosen = "svg" if matplotlib.get_backend().lower() != "svg" else "pdf"
    matplotlib.use(chosen)
    importlib.reload(rigsense.plots)
    assert matplotlib.get_backend().lower() == chosen
