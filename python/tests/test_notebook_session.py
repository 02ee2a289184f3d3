"""examples/notebooks/session_walkthrough.ipynb runs headless (nbclient + ipykernel), so it cannot rot."""
import os
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOK = Path(__file__).resolve().parents[2] / "examples" / "notebooks" / "session_walkthrough.ipynb"


def test_notebook_executes(monkeypatch, tmp_path):
    # A short session keeps the default test run fast; the notebook itself defaults to 20 s.
    monkeypatch.setenv("RIGSENSE_NOTEBOOK_SECONDS", "4")
    # The notebook keeps its session in a tempfile.TemporaryDirectory that its last cell removes;
    # here the kernel's temporary folder is pytest's, so the test can see that nothing is left.
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    monkeypatch.setenv("RIGSENSE_NOTEBOOK_FPS", "5")
    # The kernel runs in the notebook's folder: make the package path absolute for it.
    paths = [str(Path(p).resolve()) for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(paths))
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(notebook, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(NOTEBOOK.parent)}})
    client.execute(env=dict(os.environ))
    outputs = "".join(o.get("text", "") for cell in notebook.cells if cell.cell_type == "code" for o in cell.outputs)
    assert "frames;" in outputs and "median elevation error" in outputs
    # The runner replayed the session (found through RIGSENSE_BUILD_DIR) and its gaze was scored.
    assert "getEyeGaze median error" in outputs, outputs
    # Plots are shown inline (no Agg backend), one PNG per figure cell.
    images = [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.outputs
              if "image/png" in o.get("data", {})]
    assert len(images) >= 5, len(images)
    assert not any(tmp_path.iterdir()), f"the notebook left {list(tmp_path.iterdir())} behind"
