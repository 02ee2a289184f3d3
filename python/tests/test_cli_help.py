"""Every `python -m rigsense.X` entry point answers --help: rc 0 and a usage line naming the command.

Entry points are found, not listed: each module of the package whose source runs `main()` under
`if __name__ == "__main__"`, and each subpackage with a __main__.py, so a new tool is covered.
"""
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import rigsense


def entry_points() -> list:
    names = []
    for info in pkgutil.walk_packages(rigsense.__path__, "rigsense."):
        if info.ispkg:
            if (Path(info.module_finder.path) / info.name.rsplit(".", 1)[-1] / "__main__.py").exists():
                names.append(info.name)
            continue
        if info.name.rsplit(".", 1)[-1].startswith("_"):
            continue
        source = Path(info.module_finder.path) / (info.name.rsplit(".", 1)[-1] + ".py")
        if source.exists() and 'if __name__ == "__main__"' in source.read_text():
            names.append(info.name)
    return sorted(names)


def test_the_known_entry_points_are_found():
    found = entry_points()
    for name in ("rigsense.rig", "rigsense.sim", "rigsense.score", "rigsense.score_people",
                 "rigsense.sim.gestures", "rigsense.eval_faces", "rigsense.extract"):
        assert name in found, (name, found)


@pytest.mark.parametrize("module", entry_points())
def test_help_prints_usage(module):
    done = subprocess.run([sys.executable, "-m", module, "--help"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"usage: python -m {module} "), done.stdout[:200]
