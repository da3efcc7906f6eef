"""The notebooks execute from start to end with inline figures: every notebook of notebooks/ (report.toml and the
unlisted ones) as ``workbench report --quick`` executes it (jupytext percent scripts through nbclient, parameters
injected papermill-style); the session's quick report is shared with tests/report/."""
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.py"))


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes(path, quick_report):
    nbformat = pytest.importorskip("nbformat")
    nb = nbformat.read(quick_report / "notebooks" / f"{path.stem}.ipynb", as_version=4)
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.output_type == "error"]
    # inline figures (not Agg): the executed notebook holds its figures, as Jupyter shows them
    assert sum("image/png" in o.get("data", {}) for o in outputs) >= 5
    assert any((quick_report / path.stem).glob("*.png")), "the notebook wrote no figure into its out_dir"
    assert any("injected-parameters" in c.get("metadata", {}).get("tags", []) for c in nb.cells)
