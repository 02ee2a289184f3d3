"""Shared pytest helpers: where the real data, the reference oracles and the built runner live."""
import os
import socket
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(os.environ.get("RIGSENSE_DATA", ROOT.parent / "shared" / "data"))
REFERENCE = Path(os.environ.get("RIGSENSE_REFERENCE", ROOT.parent / "shared" / "reference"))


def data_path(relative: str) -> Path:
    """`relative` under the data folder; skips the test with a clear message when absent."""
    path = DATA / relative
    if not path.exists():
        pytest.skip(f"real data absent: {relative} not found under RIGSENSE_DATA={DATA}")
    return path


def reference_path(relative: str) -> Path:
    path = REFERENCE / relative
    if not path.exists():
        pytest.skip(f"reference oracle absent: {relative} not found under RIGSENSE_REFERENCE={REFERENCE}")
    return path


def runner_path() -> Path:
    """The built rigsense-runner (RIGSENSE_BUILD_DIR, default build/); skips when it is not built."""
    build = Path(os.environ.get("RIGSENSE_BUILD_DIR", ROOT / "build"))
    runner = build / "src" / "apps" / "rigsense-runner"
    if not runner.exists():
        pytest.skip(f"rigsense-runner not built at {runner}")
    return runner


def free_port() -> int:
    """A loopback TCP port free right now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]
