"""rigsense.extract: the face chain over a video, an image folder, a camera or a session, one CSV
row per frame and face (docs/extract.md).

``python -m rigsense.extract INPUT --out DIR`` runs the C++ command ``rigsense-extract`` with the
same arguments (one implementation, the same rows from C++ and Python), found as
``$RIGSENSE_EXTRACT``, else beside the package in a build tree (``<build>/src/apps``), else on
``PATH``. ``run`` does the same from Python and returns the exit status.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Optional, Sequence

__all__ = ["binary_path", "run"]

PROG = "python -m rigsense.extract"


def binary_path() -> Optional[Path]:
    """The ``rigsense-extract`` executable, or None when none is found."""
    env = os.environ.get("RIGSENSE_EXTRACT")
    if env:
        return Path(env)
    here = Path(__file__).resolve().parent
    # <build>/python/rigsense/extract.py -> <build>/src/apps/rigsense-extract
    for candidate in (here.parents[1] / "src" / "apps" / "rigsense-extract",):
        if candidate.is_file() and os.access(candidate, os.X_OK):
            return candidate
    found = shutil.which("rigsense-extract")
    return Path(found) if found else None


def run(args: Sequence[str]) -> int:
    """Runs ``rigsense-extract`` with ``args`` (stdout and stderr are the caller's); its exit
    status: 0 done, 2 unreadable input or bad argument, 1 other failure."""
    binary = binary_path()
    if binary is None:
        print(f"{PROG}: the rigsense-extract command is not built (scripts/build, or set RIGSENSE_EXTRACT)",
              file=sys.stderr)
        return 1
    env = dict(os.environ, RIGSENSE_EXTRACT_PROG=PROG)
    return subprocess.run([str(binary), *args], env=env).returncode


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if binary_path() is None and any(a in ("-h", "--help") for a in args):
        print(f"usage: {PROG} INPUT --out DIR [options]\n\n"
              "Runs rigsense-extract (not found here: build it with scripts/build, or set RIGSENSE_EXTRACT).")
        return 0
    return run(args)


if __name__ == "__main__":
    sys.exit(main())
