"""workbench.notebook_report: the notebook list from report.toml, papermill-style parameters, the HTML page, and a
quick ``workbench report`` end to end (executed notebooks with inline figures, headline = scores.csv, inputs'
sha256 = the files')."""
from __future__ import annotations

import base64
import json
import re
from html.parser import HTMLParser
from pathlib import Path

import nbformat
import pandas as pd
import pytest

from workbench.errors import ModelError
from workbench.notebook_report import (
    HEADLINE_MODELS,
    HEADLINE_SCORES,
    INPUTS_MIME,
    NOTEBOOK_DIR,
    ExecutedNotebook,
    NotebookSpec,
    headline_html,
    inject_parameters,
    notebook_specs,
    render_html,
)

NB_HEADER = "# ---\n# jupyter:\n#   jupytext:\n#     formats: py:percent\n# ---\n\n"


class _Collect(HTMLParser):
    """Elements with their attributes and text (enough to read the report page without a browser)."""

    def __init__(self):
        super().__init__()
        self.elements, self._stack = [], []

    def handle_starttag(self, tag, attrs):
        el = {"tag": tag, "attrs": dict(attrs), "text": ""}
        self.elements.append(el)
        if tag not in ("img", "meta", "br", "hr", "link"):
            self._stack.append(el)

    def handle_endtag(self, tag):
        while self._stack:
            if self._stack.pop()["tag"] == tag:
                break

    def handle_data(self, data):
        for el in self._stack:
            el["text"] += data


def parse(text: str) -> list[dict]:
    p = _Collect()
    p.feed(text)
    return p.elements


def test_shipped_specs_follow_report_toml():
    specs = notebook_specs()
    names = [s.name for s in specs]
    assert names[:2] == ["paper_figures", "validation"]
    assert set(names) == {p.stem for p in NOTEBOOK_DIR.glob("*.py")}       # every notebook is in the report
    val = specs[names.index("validation")]
    assert val.parameters == {"full": True}
    assert notebook_specs(quick=True)[names.index("validation")].parameters == {"full": False}
    assert [s.name for s in notebook_specs(only=["validation"])] == ["validation"]
    with pytest.raises(ModelError, match="no notebook named"):
        notebook_specs(only=["nope"])


def test_unlisted_notebook_runs_after_the_listed(tmp_path):
    (tmp_path / "b.py").write_text(NB_HEADER + "# %% [markdown]\n# # Bee\n", encoding="utf-8")
    (tmp_path / "a.py").write_text(NB_HEADER + "# %%\nx = 1\n", encoding="utf-8")
    (tmp_path / "report.toml").write_text('[[notebook]]\nfile = "b.py"\ntitle = "B first"\n', encoding="utf-8")
    specs = notebook_specs(tmp_path)
    assert [(s.name, s.title) for s in specs] == [("b", "B first"), ("a", "a")]
    (tmp_path / "report.toml").write_text('[[notebook]]\nfile = "missing.py"\n', encoding="utf-8")
    with pytest.raises(ModelError, match="does not exist"):
        notebook_specs(tmp_path)


def test_parameters_injected_after_the_tagged_cell():
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("a = 1", metadata={"tags": ["parameters"]}),
                                         nbformat.v4.new_code_cell("print(a)")])
    inject_parameters(nb, {"a": 2, "name": "x'y"})
    assert nb.cells[1].metadata["tags"] == ["injected-parameters"]
    ns = {}
    exec(nb.cells[0].source + "\n" + nb.cells[1].source, ns)
    assert ns["a"] == 2 and ns["name"] == "x'y"
    with pytest.raises(ModelError, match="no cell tagged 'parameters'"):
        inject_parameters(nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("b = 1")]), {"b": 2})


def _scores() -> pd.DataFrame:
    rows = [{"model": m, "score": s, "estimate": 0.1 * i + 0.01 * j, "ci_low": 0.1 * i, "ci_high": 0.1 * i + 0.05,
             "interval": "bootstrap percentile"} for i, m in enumerate(HEADLINE_MODELS)
            for j, s in enumerate(HEADLINE_SCORES)]
    rows.append({"model": "model", "score": "accuracy", "estimate": 99.0, "ci_low": 0, "ci_high": 0,
                 "interval": "asymptotic"})       # not a headline row
    return pd.DataFrame(rows)


def test_headline_cells_carry_the_bootstrap_rows():
    scores = _scores()
    cells = [e for e in parse(headline_html(scores)) if e["attrs"].get("class") == "score"]
    assert len(cells) == len(HEADLINE_MODELS) * len(HEADLINE_SCORES)
    boot = scores[scores["interval"] == "bootstrap percentile"].set_index(["model", "score"])
    for c in cells:
        row = boot.loc[(c["attrs"]["data-model"], c["attrs"]["data-score"])]
        assert float(c["attrs"]["data-estimate"]) == row["estimate"]
        assert c["text"].split()[0] == f"{row['estimate']:.3f}"


def _tiny_executed(tmp_path, synthetic: bool) -> ExecutedNotebook:
    png = base64.b64encode(b"\x89PNG fake").decode()
    inputs = [{"name": "x.csv", "path": str(tmp_path / "x.csv"), "sha256": "ab" * 32, "synthetic": synthetic}]
    nb = nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_markdown_cell("# Own title\n\nSome *text*.\n\n## Part one"),
        nbformat.v4.new_code_cell("plot()", outputs=[
            nbformat.v4.new_output("display_data", data={"image/png": png, "text/plain": "<Figure>"}),
            nbformat.v4.new_output("display_data", data={INPUTS_MIME: {"inputs": inputs}, "text/plain": "in"}),
            nbformat.v4.new_output("stream", name="stdout", text="a < b\n")]),
    ])
    return ExecutedNotebook(NotebookSpec(tmp_path / "tiny.py", "Tiny section"), nb, 1.5, tuple(inputs))


def test_page_has_toc_figures_inputs_and_banner(tmp_path):
    page = render_html([_tiny_executed(tmp_path, synthetic=True)], version="9.9.9")
    els = parse(page)
    imgs = [e for e in els if e["tag"] == "img"]
    assert len(imgs) == 1 and imgs[0]["attrs"]["src"].startswith("data:image/png;base64,")
    ids = {e["attrs"].get("id") for e in els}
    toc_links = [e["attrs"]["href"][1:] for e in els if e["tag"] == "a" and e["attrs"].get("href", "").startswith("#")]
    assert toc_links and all(t in ids for t in toc_links)               # every TOC entry has its target
    assert "synthetic-banner" in ids
    assert any(e["attrs"].get("id") == "package-version" and e["text"] == "9.9.9" for e in els)
    assert "ab" * 32 in page and "a &lt; b" in page and "Own title" not in page
    assert "synthetic-banner" not in {e["attrs"].get("id") for e in parse(
        render_html([_tiny_executed(tmp_path, synthetic=False)], version="9.9.9"))}


@pytest.mark.slow
def test_quick_report_end_to_end(quick_report: Path):
    page = (quick_report / "report.html").read_text(encoding="utf-8")
    els = parse(page)
    # the executed notebooks are there and hold their figures (inline backend, not Agg)
    for name in ("paper_figures", "validation"):
        nb = nbformat.read(quick_report / "notebooks" / f"{name}.ipynb", as_version=4)
        pngs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if "image/png" in
                o.get("data", {})]
        assert len(pngs) >= 5, name
        assert not [o for c in nb.cells for o in c.get("outputs", []) if o.get("output_type") == "error"]
    imgs = [e for e in els if e["tag"] == "img"]
    assert len(imgs) >= 13 and all(i["attrs"]["src"].startswith("data:image/png;base64,") for i in imgs)
    assert not re.search(r'<(img|script|link)[^>]+(src|href)="(?!data:|#)', page)    # self-contained
    # headline numbers = scores.csv of the validation notebook's output directory
    scores = pd.read_csv(quick_report / "validation" / "scores.csv", comment="#")
    boot = scores[scores["interval"] == "bootstrap percentile"].set_index(["model", "score"])
    cells = [e for e in els if e["attrs"].get("class") == "score"]
    assert len(cells) == len(HEADLINE_MODELS) * len(HEADLINE_SCORES)
    for c in cells:
        row = boot.loc[(c["attrs"]["data-model"], c["attrs"]["data-score"])]
        assert float(c["attrs"]["data-estimate"]) == pytest.approx(row["estimate"], rel=1e-9, abs=1e-12)
        assert c["text"].split()[0] == f"{row['estimate']:.3f}"
    # the synthetic campaign is flagged; the inputs' sha256 are the files'
    assert any(e["attrs"].get("id") == "synthetic-banner" for e in els)
    from workbench.datasets import fetch, sha256
    for name in ("synthetic/campaign_events.csv", "paper/modal_test_type_A.csv", "wheel/wheel_modes_type_A_916mm.csv"):
        assert sha256(fetch(name)) in page, name
    manifest = json.loads((quick_report / "manifest.json").read_text())
    assert "report.html" in manifest["files"] and manifest["package_version"] in page


def test_failing_notebook_exit_2_and_nothing_written(tmp_path, capsys):
    """A notebook that raises: exit code 2, the message names the notebook and the error, no report directory."""
    pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    from workbench.cli import main
    nbdir = tmp_path / "nbs"
    nbdir.mkdir()
    (nbdir / "bad.py").write_text(NB_HEADER + "# %% [markdown]\n# # Bad\n\n# %%\nraise ValueError('no data here')\n",
                                  encoding="utf-8")
    out = tmp_path / "rep"
    assert main(["report", "--notebooks", str(nbdir), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "notebook bad.py" in err and "no data here" in err and "Traceback (most recent call last)" not in err
    assert not out.exists()
