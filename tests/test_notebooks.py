"""notebooks/*.ipynb run top to bottom (nbclient) on a tiny quickstart output, and are committed without outputs."""

from __future__ import annotations

from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
NAMES = ("dataset", "pretraining", "rl")


def test_the_notebooks_are_there_and_committed_without_outputs() -> None:
    assert sorted(p.stem for p in NOTEBOOKS.glob("*.ipynb")) == sorted(NAMES)
    for name in NAMES:
        nb = nbformat.read(NOTEBOOKS / f"{name}.ipynb", as_version=4)
        nbformat.validate(nb)
        code = [c for c in nb.cells if c.cell_type == "code"]
        assert code and all(not c.outputs and c.execution_count is None for c in code), f"{name}: clear outputs"
        assert "M2R_QUICKSTART" in code[0].source, f"{name}: the first cell holds the paths"


@pytest.mark.parametrize("name", NAMES)
def test_notebook_runs_top_to_bottom_on_a_quickstart_output(
    name: str, tiny_quickstart: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("M2R_QUICKSTART", str(tiny_quickstart))  # the kernel inherits the environment
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    nb = nbformat.read(NOTEBOOKS / f"{name}.ipynb", as_version=4)
    client = nbclient.NotebookClient(
        nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(NOTEBOOKS)}}
    )
    client.execute()  # raises CellExecutionError, with the cell and its traceback, on any error
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert images, f"{name}: no figure was drawn"
    text = "".join(o.get("text", "") for o in outputs)
    if name == "dataset":
        assert "4 complete episodes" in text and len(images) >= 4
    elif name == "pretraining":
        assert "held-out frames" in text and "mean R²" in text  # the probe ran on both encoders
        assert text.count("mean R²") == 2
    else:
        assert "M2CURL-SAC (joint)" in text and "SAC (frozen)" in text
        assert "R_zero" in text  # the score: EdgeFollow has reference returns
        assert "20 steps, return" in text  # the rollout ran a whole (20-step) episode
