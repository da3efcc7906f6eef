"""The notebook reports execute from start to end (jupytext percent scripts run through nbclient)."""
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.py"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes(path, tmp_path, monkeypatch):
    jupytext = pytest.importorskip("jupytext")
    nbclient = pytest.importorskip("nbclient")
    monkeypatch.setenv("WORKBENCH_NOTEBOOK_OUT", str(tmp_path))
    nb = jupytext.read(path)
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parents[1])}}).execute()
    assert any(tmp_path.glob("*.png")), "the notebook wrote no figure"
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.output_type == "error"]
    # inline figures (not Agg): the executed notebook holds its figures, as Jupyter shows them
    assert sum("image/png" in o.get("data", {}) for o in outputs) >= 5
