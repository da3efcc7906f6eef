"""``workbench report``: execute the notebooks (the paper's figures, the campaign validation, ...) and write one
self-contained HTML report with the executed ``.ipynb`` files (``workbench.notebook_report``)."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

EPILOG = """examples:
  workbench report --out out/report                 # full run (validation as 'workbench validate'), a few minutes
  workbench report --quick --out out/report-quick   # reduced resampling and creepage prior, about a minute
  workbench report --only validation --out out/val  # one notebook of notebooks/report.toml

Open out/report/report.html in a browser; out/report/notebooks/*.ipynb open in Jupyter with their outputs.
Needs the notebooks extra: pip install -e ".[notebooks]"."""


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not v > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
    return v


def register(sub) -> None:
    p = sub.add_parser("report", help="execute the notebooks and write one HTML report (report.html, "
                                      "notebooks/*.ipynb, each notebook's outputs)",
                       epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", type=Path, default=Path("out/report"), help="report directory (default out/report)")
    p.add_argument("--quick", action="store_true",
                   help="the notebooks' quick parameters of notebooks/report.toml (a fast check, not the full run)")
    p.add_argument("--only", nargs="+", metavar="NAME", help="execute only these notebooks (file stems)")
    p.add_argument("--notebooks", type=Path, default=None,
                   help="notebook directory with report.toml (default: the repository's notebooks/)")
    p.add_argument("--timeout", type=_positive, default=1800.0, help="longest a notebook cell may run [s] "
                                                                    "(default 1800)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..errors import ModelError
    missing = [m for m in ("jupytext", "nbclient", "ipykernel", "markdown_it") if not _importable(m)]
    if missing:
        raise ModelError("report", f"needs {', '.join(missing)}: install the notebooks extra, "
                                   "pip install 'squeal-workbench[notebooks]' (or -e \".[notebooks]\" in a clone)")
    from ..io.atomic import check_output_dir
    from ..notebook_report import NotebookExecutionError, build_report, notebook_specs
    check_output_dir(args.out)
    specs = notebook_specs(args.notebooks, quick=args.quick, only=args.only)
    cmd = "workbench report --out " + str(args.out) + (" --quick" if args.quick else "") + \
        (" --only " + " ".join(args.only) if args.only else "")
    try:
        page = build_report(args.out, specs=specs, timeout=args.timeout, command=cmd,
                            progress=lambda text: print(f"... {text}", file=sys.stderr, flush=True))
    except NotebookExecutionError as exc:
        print(f"error: {exc.argument}: {exc.message}; nothing written to {args.out}", file=sys.stderr)
        return 2
    print(f"wrote {page} and {len(specs)} executed notebook(s) in {page.parent / 'notebooks'}")
    return 0


def _importable(name: str) -> bool:
    import importlib.util
    return importlib.util.find_spec(name) is not None
