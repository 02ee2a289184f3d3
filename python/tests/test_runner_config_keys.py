"""The runner config's top-level keys are described once, in the table src/rig/runner_config.cpp
reads and `rigsense-runner --help` prints; docs/runner.md names each of them, so a new key cannot
land without a word in the page."""
import re
import subprocess
from pathlib import Path

from conftest import runner_path

ROOT = Path(__file__).resolve().parents[2]


def help_keys():
    text = subprocess.run([str(runner_path()), "--help"], capture_output=True, text=True, timeout=30).stdout
    config = text[text.index("CONFIG FILE"):text.index("Binding a non-loopback")]
    return re.findall(r"^  ([a-z_]+)\s", config, re.M)


def test_docs_runner_md_names_every_config_key():
    keys = help_keys()
    assert len(keys) > 30, keys
    page = (ROOT / "docs" / "runner.md").read_text()
    missing = [k for k in keys if f"`{k}`" not in page and f'"{k}"' not in page]
    assert not missing, f"docs/runner.md does not name these config keys: {missing}"

