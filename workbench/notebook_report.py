"""The notebook report of ``workbench report``: execute the notebooks of ``notebooks/`` with their parameters and
write one self-contained HTML page (figures embedded as base64 PNG, tables as HTML, a table of contents, the
SYNTHETIC banner where an input is synthetic, the inputs' sha256 and the package version) next to the executed
``.ipynb`` files.

Which notebooks, in which order and with which parameters is data: ``notebooks/report.toml``
(:func:`notebook_specs`); a notebook of the directory that the file does not list is executed after the listed
ones.  Parameters follow papermill's convention: the values are assigned in a cell inserted after the cell tagged
``parameters`` (:func:`inject_parameters`), so a notebook runs unchanged in Jupyter, under papermill or here.

A notebook tells the report what it read with :func:`record_inputs` (a display bundle of MIME type
:data:`INPUTS_MIME`: path, sha256, synthetic flag of every input file) and may show a table of headline numbers
with :func:`headline_html`; the report collects the first into its inputs table and its SYNTHETIC banners.
"""
from __future__ import annotations

import base64
import html
import json
import re
import subprocess
import sys
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Mapping

from .errors import ModelError

__all__ = ["INPUTS_MIME", "NOTEBOOK_DIR", "NotebookSpec", "ExecutedNotebook", "NotebookExecutionError",
           "notebook_specs", "inject_parameters", "execute_notebook", "record_inputs", "input_entry",
           "headline_html", "render_html", "build_report", "HEADLINE_SCORES", "HEADLINE_MODELS"]

#: the notebooks of the repository (a source checkout; an installed wheel does not carry them)
NOTEBOOK_DIR = Path(__file__).resolve().parents[1] / "notebooks"
#: MIME type of the display bundle of :func:`record_inputs`
INPUTS_MIME = "application/vnd.squeal-workbench.inputs+json"
#: the scores and rows of :func:`headline_html` (the bootstrap rows of ``scores.csv``)
HEADLINE_SCORES = ("accuracy", "balanced_accuracy", "kappa", "brier", "log_loss")
HEADLINE_MODELS = ("model", "majority", "logistic")
_SPEC_FILE = "report.toml"


class NotebookExecutionError(ModelError):
    """A notebook of the report raised an exception; the message names the notebook, the cell and the error."""

    def __init__(self, notebook: str, message: str):
        self.message = message
        super().__init__(f"notebook {notebook}", message)


@dataclass(frozen=True)
class NotebookSpec:
    """One notebook of the report.

    Attributes
    ----------
    path : pathlib.Path
        The jupytext percent ``.py`` file.
    title : str
        Section title in the report.
    parameters : Mapping
        Values injected after the cell tagged ``parameters``.
    """

    path: Path
    title: str
    parameters: Mapping = field(default_factory=dict)

    @property
    def name(self) -> str:
        """The notebook's file stem (``validation``)."""
        return self.path.stem


@dataclass(frozen=True)
class ExecutedNotebook:
    """An executed notebook and what the report takes from it.

    Attributes
    ----------
    spec : NotebookSpec
        What was executed.
    notebook : nbformat.NotebookNode
        The notebook with its outputs.
    elapsed : float
        Execution time [s].
    inputs : tuple of dict
        The inputs the notebook recorded (:func:`record_inputs`): ``name, path, sha256, synthetic``.
    """

    spec: NotebookSpec
    notebook: object
    elapsed: float
    inputs: tuple = ()

    @property
    def synthetic(self) -> bool:
        """Whether any recorded input is synthetic."""
        return any(bool(i.get("synthetic")) for i in self.inputs)


def _first_title(path: Path) -> str:
    for line in path.read_text(encoding="utf-8").splitlines():
        m = re.match(r"^#\s+#\s+(.+)$", line)
        if m:
            return m.group(1).strip()
    return path.stem


def notebook_specs(directory=None, *, quick: bool = False, only: Iterable[str] | None = None) -> list[NotebookSpec]:
    """The notebooks of the report, from ``report.toml`` of the notebook directory.

    Parameters
    ----------
    directory : str or pathlib.Path, optional
        The notebook directory (default :data:`NOTEBOOK_DIR`).
    quick : bool
        Add each notebook's ``quick`` parameters (a fast check instead of the full run).
    only : iterable of str, optional
        Keep these notebooks (file stems) only, in the report's order.

    Returns
    -------
    list of NotebookSpec
        The listed notebooks in order, then the unlisted ``*.py`` notebooks of the directory by name.

    Raises
    ------
    ModelError
        No such directory, a listed file that does not exist, an unknown name in ``only``.
    """
    directory = Path(directory) if directory is not None else NOTEBOOK_DIR
    if not directory.is_dir():
        raise ModelError("notebooks", f"{directory} is not a directory: the report's notebooks live in the "
                                      "repository's notebooks/ (run from a clone, or give --notebooks DIR)")
    listed = []
    spec_file = directory / _SPEC_FILE
    if spec_file.exists():
        try:
            doc = tomllib.loads(spec_file.read_text(encoding="utf-8"))
        except tomllib.TOMLDecodeError as exc:
            raise ModelError("notebooks", f"{spec_file}: not valid TOML ({exc})") from None
        for k, entry in enumerate(doc.get("notebook", [])):
            if not isinstance(entry, dict) or "file" not in entry:
                raise ModelError("notebooks", f"{spec_file}: [[notebook]] number {k + 1} has no 'file'")
            path = directory / str(entry["file"])
            if not path.is_file():
                raise ModelError("notebooks", f"{spec_file}: notebook {entry['file']!r} does not exist in "
                                              f"{directory}")
            params = dict(entry.get("parameters", {}))
            if quick:
                params.update(entry.get("quick", {}))
            listed.append(NotebookSpec(path, str(entry.get("title") or _first_title(path)), params))
    seen = {s.path.name for s in listed}
    extra = [NotebookSpec(p, _first_title(p)) for p in sorted(directory.glob("*.py")) if p.name not in seen]
    specs = listed + extra
    if only is not None:
        only = list(only)
        names = [s.name for s in specs]
        unknown = [x for x in only if x not in names]
        if unknown:
            raise ModelError("only", f"no notebook named {unknown} in {directory}; there are {names}")
        specs = [s for s in specs if s.name in only]
    return specs


def inject_parameters(nb, parameters: Mapping):
    """Insert a cell assigning ``parameters`` after the cell tagged ``parameters`` (papermill's convention).

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook (changed in place and returned).
    parameters : Mapping
        Name -> value (literals: ``repr`` must give Python source).

    Returns
    -------
    nbformat.NotebookNode
        The notebook, with a code cell tagged ``injected-parameters``.

    Raises
    ------
    ModelError
        Parameters given for a notebook without a cell tagged ``parameters``.
    """
    import nbformat
    if not parameters:
        return nb
    where = [k for k, c in enumerate(nb.cells) if "parameters" in c.get("metadata", {}).get("tags", [])]
    if not where:
        raise ModelError("parameters", f"the notebook has no cell tagged 'parameters' to take {sorted(parameters)}")
    source = "# Parameters injected by workbench report\n" + "\n".join(f"{k} = {v!r}" for k, v in parameters.items())
    cell = nbformat.v4.new_code_cell(source, metadata={"tags": ["injected-parameters"]})
    nb.cells.insert(where[0] + 1, cell)
    return nb


def execute_notebook(spec: NotebookSpec, workdir, *, parameters: Mapping | None = None,
                     optional: Mapping | None = None, timeout: float = 1800,
                     kernel_name: str = "python3") -> ExecutedNotebook:
    """Execute one notebook (jupytext + nbclient) in ``workdir``.

    Parameters
    ----------
    spec : NotebookSpec
        The notebook.
    workdir : str or pathlib.Path
        The kernel's working directory.
    parameters : Mapping, optional
        Injected on top of ``spec.parameters``.
    optional : Mapping, optional
        Injected too if the notebook has a cell tagged ``parameters`` (else left out: a notebook without
        parameters runs as it is).
    timeout : float
        Longest a cell may run [s].
    kernel_name : str
        Jupyter kernel (``python3``: the interpreter running this, with ipykernel).

    Returns
    -------
    ExecutedNotebook
        The notebook with its outputs.

    Raises
    ------
    NotebookExecutionError
        A cell raised; the message names the cell and the error.
    """
    import jupytext
    import nbclient
    from nbclient.exceptions import CellExecutionError, CellTimeoutError
    nb = jupytext.read(spec.path)
    tagged = any("parameters" in c.get("metadata", {}).get("tags", []) for c in nb.cells)
    inject_parameters(nb, {**(dict(optional or {}) if tagged else {}), **dict(spec.parameters),
                           **dict(parameters or {})})
    nb.metadata.setdefault("kernelspec", {"name": kernel_name, "display_name": "Python 3", "language": "python"})
    start = time.perf_counter()
    client = nbclient.NotebookClient(nb, timeout=timeout, kernel_name=kernel_name,
                                     resources={"metadata": {"path": str(workdir)}})
    try:
        # the kernel process's own log (e.g. ipykernel's notice about its local TCP sockets) is not the report's:
        # what the notebook prints or raises reaches the outputs through the kernel protocol
        client.execute(stderr=subprocess.DEVNULL)
    except CellTimeoutError:
        raise NotebookExecutionError(spec.path.name, f"a cell ran longer than {timeout:g} s (--timeout)") from None
    except CellExecutionError as exc:
        cells = [k for k, c in enumerate(nb.cells) if c.cell_type == "code" and any(
            o.get("output_type") == "error" for o in c.get("outputs", []))]
        where = f"code cell {cells[0] + 1}" if cells else "a cell"
        first = nb.cells[cells[0]].source.strip().splitlines()[:1] if cells else []
        code = f" ({first[0][:80]!r})" if first else ""
        raise NotebookExecutionError(spec.path.name, f"{where}{code} raised {exc.ename}: {exc.evalue}") from None
    elapsed = time.perf_counter() - start
    inputs = []
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            if out.get("output_type") in ("display_data", "execute_result") and INPUTS_MIME in out.get("data", {}):
                inputs.extend(out["data"][INPUTS_MIME].get("inputs", []))
    return ExecutedNotebook(spec, nb, elapsed, tuple(inputs))


def _is_synthetic(path: Path) -> bool:
    """A file whose header comment says ``# SYNTHETIC DATA`` (the label of every generated file of data/)."""
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            for _, line in zip(range(40), fh):
                if re.match(r"^#\s*SYNTHETIC\b", line):
                    return True
    except OSError:
        return False
    return False


def input_entry(path, name: str | None = None) -> dict:
    """An input file as the report lists it.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    name : str, optional
        What it is (default: its path below ``data/`` for a shipped file, else the file name).

    Returns
    -------
    dict
        ``name, path, sha256, synthetic`` (synthetic: its header comments say SYNTHETIC).
    """
    from .datasets import DATA_DIR, sha256
    path = Path(path).resolve()
    if name is None:
        try:
            name = path.relative_to(Path(DATA_DIR).resolve()).as_posix()
        except ValueError:
            name = path.name
    return {"name": name, "path": str(path), "sha256": sha256(path), "synthetic": _is_synthetic(path)}


def record_inputs(paths, synthetic: bool | None = None):
    """Show the inputs of a notebook as a display bundle the report collects (call it from a notebook).

    Parameters
    ----------
    paths : iterable of str or pathlib.Path, or a mapping name -> path
        The input files.
    synthetic : bool, optional
        Mark every input synthetic (e.g. a campaign whose loader said so); default: from each file's header.

    Returns
    -------
    list of dict
        The entries (:func:`input_entry`), also displayed (MIME :data:`INPUTS_MIME` and a plain-text table).
    """
    items = paths.items() if isinstance(paths, Mapping) else ((None, p) for p in paths)
    entries = [input_entry(p, name) for name, p in items]
    if synthetic:
        for e in entries:
            e["synthetic"] = True
    text = "\n".join(f"{e['name']}: sha256 {e['sha256']}" + ("  [SYNTHETIC]" if e["synthetic"] else "")
                     for e in entries)
    try:
        from IPython.display import display
    except ImportError:  # pragma: no cover - outside IPython the entries are only returned
        return entries
    display({INPUTS_MIME: {"inputs": entries}, "text/plain": "inputs:\n" + text}, raw=True)
    return entries


def headline_html(scores, *, scores_=HEADLINE_SCORES, models=HEADLINE_MODELS) -> str:
    """The headline scores as an HTML table whose cells carry their values (for people and for tests).

    Parameters
    ----------
    scores : pandas.DataFrame
        ``ScoreReport.scores`` (columns ``model, score, estimate, ci_low, ci_high, interval``).
    scores_ : tuple of str
        Score names, one row each.
    models : tuple of str
        Model rows of ``scores``, one column each.

    Returns
    -------
    str
        ``<table class="headline">``; each value cell has ``data-model``, ``data-score`` and ``data-estimate``,
        ``data-ci-low``, ``data-ci-high`` (``repr`` of the floats); it shows ``estimate [ci_low, ci_high]`` with
        three decimals.
    """
    boot = scores[scores["interval"] == "bootstrap percentile"]
    head = "".join(f"<th>{html.escape(m)}</th>" for m in models)
    rows = []
    for s in scores_:
        cells = []
        for m in models:
            r = boot[(boot["model"] == m) & (boot["score"] == s)]
            if not len(r):
                cells.append(f'<td data-model="{html.escape(m)}" data-score="{s}">n/a</td>')
                continue
            est, lo, hi = (float(r.iloc[0][k]) for k in ("estimate", "ci_low", "ci_high"))
            cells.append(f'<td class="score" data-model="{html.escape(m)}" data-score="{s}" data-estimate="{est!r}" '
                         f'data-ci-low="{lo!r}" data-ci-high="{hi!r}"><span class="estimate">{est:.3f}</span> '
                         f'<span class="ci">[{lo:.3f}, {hi:.3f}]</span></td>')
        rows.append(f"<tr><th>{s}</th>{''.join(cells)}</tr>")
    return (f'<table class="headline"><caption>Headline scores, 95 % bootstrap intervals</caption>'
            f"<thead><tr><th>score</th>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>")


# ------------------------------------------------------------------------------------------------ HTML
_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;max-width:1100px;margin:0 auto;padding:0 1.2em 3em;
line-height:1.45;color:#1b1b1b}
header{border-bottom:2px solid #444;margin-bottom:1em}
.banner{background:#b00020;color:#fff;font-weight:bold;padding:.6em 1em;margin:.8em 0;border-radius:4px}
nav.toc{background:#f4f4f4;padding:.5em 1.2em;border-radius:4px}
nav.toc ul{margin:.2em 0;padding-left:1.2em}
pre{background:#f7f7f7;padding:.5em;overflow-x:auto;font-size:.85em}
pre.error{background:#fde8e8}
details.code{margin:.3em 0;font-size:.9em} details.code summary{color:#666;cursor:pointer}
img{max-width:100%;height:auto;display:block;margin:.5em 0}
div.output{overflow-x:auto}
table{border-collapse:collapse;font-size:.85em;margin:.5em 0}
th,td{border:1px solid #ccc;padding:.2em .5em;text-align:right} caption{font-weight:bold;text-align:left}
table.inputs td{text-align:left;font-family:monospace}
.meta{color:#555;font-size:.9em}
"""


def _markdown(text: str, section: str, shift: int, toc: list) -> str:
    """Markdown to HTML (markdown-it), headings shifted down ``shift`` levels with ids collected into ``toc``."""
    from markdown_it import MarkdownIt
    md = MarkdownIt("commonmark").enable("table")
    tokens = md.parse(text)
    for k, tok in enumerate(tokens):
        if tok.type in ("heading_open", "heading_close"):
            level = min(6, int(tok.tag[1]) + shift)
            tok.tag = f"h{level}"
            if tok.type == "heading_open":
                title = tokens[k + 1].content
                anchor = f"{section}-{len(toc) + 1}"
                tok.attrSet("id", anchor)
                toc.append((level, title, anchor))
    return md.renderer.render(tokens, md.options, {})


def _output_html(out, figure_label: str) -> str:
    kind = out.get("output_type")
    if kind == "stream":
        return f'<pre class="stream">{html.escape(out.get("text", ""))}</pre>'
    if kind == "error":
        return f'<pre class="error">{html.escape(out.get("ename", ""))}: {html.escape(out.get("evalue", ""))}</pre>'
    data = out.get("data", {})
    if INPUTS_MIME in data:
        return ""                           # collected into the inputs table
    if "image/png" in data:
        png = data["image/png"]
        png = png if isinstance(png, str) else base64.b64encode(png).decode()
        return f'<img alt="{html.escape(figure_label)}" src="data:image/png;base64,{png.strip()}">'
    if "text/html" in data:
        return f'<div class="output">{data["text/html"]}</div>'
    if "text/markdown" in data:
        return f'<div class="output">{_markdown(data["text/markdown"], "md", 0, [])}</div>'
    if "text/plain" in data:
        return f'<pre class="result">{html.escape(data["text/plain"])}</pre>'
    return ""


def render_html(executed: list[ExecutedNotebook], *, title: str = "Squeal workbench report",
                command: str | None = None, version: str | None = None) -> str:
    """One self-contained HTML page of the executed notebooks.

    Parameters
    ----------
    executed : list of ExecutedNotebook
        In report order.
    title : str
        Page title.
    command : str, optional
        The command that made it (shown in the header).
    version : str, optional
        Package version (default: the installed one).

    Returns
    -------
    str
        The page: header with version, time and SYNTHETIC banner (if any input is synthetic), table of contents,
        inputs with sha256, then one section per notebook (its markdown, outputs, figures as base64 PNG, the code
        folded).
    """
    from .io.atomic import package_version
    version = version or package_version()
    sections, toc_items, n_fig = [], [], 0
    for k, ex in enumerate(executed):
        anchor = f"nb-{ex.spec.name}"
        toc: list = []
        parts = [f'<section id="{anchor}" data-notebook="{html.escape(ex.spec.name)}">',
                 f"<h2>{html.escape(ex.spec.title)}</h2>",
                 f'<p class="meta">notebook <code>{html.escape(ex.spec.path.name)}</code>, executed in '
                 f"{ex.elapsed:.0f} s; parameters <code>{html.escape(json.dumps(dict(ex.spec.parameters)))}</code>; "
                 f'executed notebook <a href="notebooks/{html.escape(ex.spec.name)}.ipynb">'
                 f"notebooks/{html.escape(ex.spec.name)}.ipynb</a></p>"]
        if ex.synthetic:
            names = ", ".join(i["name"] for i in ex.inputs if i.get("synthetic"))
            parts.append(f'<div class="banner synthetic">SYNTHETIC data: {html.escape(names)} - made by '
                         "data/synthetic/generate.py, not measured; these results validate the pipeline, not the "
                         "model against the field.</div>")
        first_markdown = True
        for cell in ex.notebook.cells:
            if cell.cell_type == "markdown":
                source = cell.source
                if first_markdown:        # the notebook's own title: the section heading says it
                    source = re.sub(r"\A\s*#\s[^\n]*\n?", "", source)
                    first_markdown = False
                parts.append(_markdown(source, anchor, 1, toc))
            elif cell.cell_type == "code":
                tags = cell.get("metadata", {}).get("tags", [])
                label = ("parameters" if "parameters" in tags else "injected parameters"
                         if "injected-parameters" in tags else "code")
                parts.append(f'<details class="code"><summary>{label}</summary><pre>{html.escape(cell.source)}'
                             "</pre></details>")
                for out in cell.get("outputs", []):
                    if "image/png" in out.get("data", {}):
                        n_fig += 1
                    parts.append(_output_html(out, f"figure {n_fig} ({ex.spec.name})"))
        parts.append("</section>")
        sections.append("\n".join(parts))
        toc_items.append((ex.spec.title, anchor, [t for t in toc if t[0] <= 3]))
    inputs = {}
    for ex in executed:
        for i in ex.inputs:
            key = (i["path"], i["sha256"])
            inputs.setdefault(key, {**i, "notebooks": []})["notebooks"].append(ex.spec.name)
    any_synthetic = any(ex.synthetic for ex in executed)
    toc_html = "<ul>" + "".join(
        f'<li><a href="#{a}">{html.escape(t)}</a>' + ("<ul>" + "".join(
            f'<li><a href="#{sa}">{html.escape(st)}</a></li>' for _, st, sa in subs) + "</ul>" if subs else "")
        + "</li>" for t, a, subs in toc_items) + '<li><a href="#inputs">Inputs and their sha256</a></li></ul>'
    rows = "".join(
        f"<tr><td>{html.escape(i['name'])}</td><td>{i['sha256']}</td><td>{'SYNTHETIC' if i['synthetic'] else ''}</td>"
        f"<td>{html.escape(', '.join(i['notebooks']))}</td></tr>" for i in inputs.values())
    created = time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())
    banner = ('<div class="banner synthetic" id="synthetic-banner">SYNTHETIC: part of this report runs on synthetic '
              "data (marked in its section and in the inputs table); those results validate the pipeline, not the "
              "model against measurements.</div>") if any_synthetic else ""
    py = ".".join(str(x) for x in sys.version_info[:3])
    cmd = f"; command <code>{html.escape(command)}</code>" if command else ""
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width,initial-scale=1">
<title>{html.escape(title)}</title><style>{_CSS}</style></head>
<body>
<header><h1>{html.escape(title)}</h1>
<p class="meta">squeal-workbench <span id="package-version">{html.escape(version)}</span>, Python {py}; created
{created}{cmd}; {len(executed)} notebook(s), {n_fig} figure(s).</p>
{banner}</header>
<nav class="toc" id="toc"><h2>Contents</h2>{toc_html}</nav>
{''.join(sections)}
<section id="inputs"><h2>Inputs and their sha256</h2>
<table class="inputs"><thead><tr><th>input</th><th>sha256</th><th>data</th><th>notebooks</th></tr></thead>
<tbody>{rows}</tbody></table></section>
</body></html>
"""


def build_report(out, *, specs: list[NotebookSpec] | None = None, quick: bool = False, timeout: float = 1800,
                 command: str | None = None, progress: Callable[[str], None] | None = None) -> Path:
    """Execute the notebooks and write the report directory atomically.

    Parameters
    ----------
    out : str or pathlib.Path
        The report directory (``workbench.io.atomic.atomic_output``): ``report.html``, ``notebooks/NAME.ipynb``
        and each notebook's own outputs in ``NAME/`` (the parameter ``out_dir``, injected into a notebook that
        has a parameters cell, relative to the kernel's working directory, the report directory).
    specs : list of NotebookSpec, optional
        Default :func:`notebook_specs` (``quick`` passed on).
    quick : bool
        The notebooks' quick parameters.
    timeout : float
        Longest a cell may run [s].
    command : str, optional
        Recorded in the page and the manifest.
    progress : callable, optional
        Called with a line of text before and after each notebook.

    Returns
    -------
    pathlib.Path
        The HTML page.
    """
    import nbformat

    from .io.atomic import atomic_output, check_output_dir
    target = check_output_dir(out)
    specs = notebook_specs(quick=quick) if specs is None else specs
    if not specs:
        raise ModelError("notebooks", "no notebook to execute")
    say = progress or (lambda text: None)
    with atomic_output(target, command=command, inputs={"quick": quick, "notebooks": [s.path.name for s in specs]}) \
            as tmp:
        (tmp / "notebooks").mkdir()
        executed = []
        for k, spec in enumerate(specs):
            say(f"notebook {k + 1}/{len(specs)}: {spec.path.name} ...")
            ex = execute_notebook(spec, tmp, optional={"out_dir": spec.name}, timeout=timeout)
            say(f"notebook {k + 1}/{len(specs)}: {spec.path.name} done in {ex.elapsed:.0f} s")
            nbformat.write(ex.notebook, tmp / "notebooks" / f"{spec.name}.ipynb")
            executed.append(ex)
        page = tmp / "report.html"
        page.write_text(render_html(executed, command=command), encoding="utf-8")
    return target / "report.html"
