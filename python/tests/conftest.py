"""Shared pytest helpers: where the real data and the reference oracles live."""
import os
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
