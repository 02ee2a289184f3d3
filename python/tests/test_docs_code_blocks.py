"""Every ```python block of README.md and docs/*.md runs as written, so the docs cannot drift.

Each block runs alone in a fresh interpreter (the same one and PYTHONPATH as the tests), in a
temporary folder, so a block that saves a file leaves nothing in the tree and no block can lean
on another's variables. A block that needs files it cannot make says so on its first line,
`# needs: PATH` (relative to the repository root, e.g. ../shared/data/... or a fetched model),
and is skipped, naming PATH, when that is absent. Nothing else is skipped.
"""
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT

import rigsense

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def python_blocks(page: Path) -> list:
    """(first line number, code) of each ```python fence of `page`."""
    blocks, code, start = [], None, 0
    for number, line in enumerate(page.read_text().splitlines(), 1):
        if code is None and re.fullmatch(r"```python\s*", line):
            code, start = [], number + 1
        elif code is not None and line.startswith("```"):
            blocks.append((start, "\n".join(code) + "\n"))
            code = None
        elif code is not None:
            code.append(line)
    assert code is None, f"{page}: ```python block from line {start} is not closed"
    return blocks


BLOCKS = [(page, line, code) for page in PAGES for line, code in python_blocks(page)]


def test_the_readme_block_is_found():
    assert any(page.name == "README.md" for page, _, _ in BLOCKS)


@pytest.mark.parametrize("page,line,code", BLOCKS,
                         ids=[f"{p.relative_to(ROOT)}:{n}" for p, n, _ in BLOCKS])
def test_block_runs(page, line, code, tmp_path):
    first = code.splitlines()[0].strip() if code.strip() else ""
    needs = re.fullmatch(r"#\s*needs:\s*(\S+).*", first)
    if needs and not (ROOT / needs.group(1)).exists():
        pytest.skip(f"{page.name}:{line} needs {needs.group(1)}, absent")
    # The package the tests import, found from the temporary folder too; a block that plots must
    # not need a display.
    package_root = str(Path(rigsense.__file__).absolute().parent.parent)  # not resolved: a symlinked tree stays itself
    env = dict(os.environ, MPLBACKEND="Agg",
               RIGSENSE_DATA=os.environ.get("RIGSENSE_DATA", str(ROOT.parent / "shared" / "data")),
               PYTHONPATH=os.pathsep.join(filter(None, [package_root, os.environ.get("PYTHONPATH")])))
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, f"{page.name}:{line}:\n{code}\n{done.stderr}"
