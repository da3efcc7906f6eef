"""``workbench compare``: the paper-comparison table (every quantitative claim of the paper against the model)."""
from __future__ import annotations

import sys
from pathlib import Path

from ._case import case_arguments, case_from, check_case_options
from ._options import output


def register(sub) -> None:
    p = sub.add_parser("compare", help="table of the paper's quantitative claims against the workbench")
    case_arguments(p)
    p.add_argument("--out", type=Path, default=Path("out/compare"), help="output directory (default out/compare)")
    p.add_argument("--with-paper-fe", action="store_true",
                   help="add columns for the same FE model with the paper's FE frequencies of Table 2")
    p.set_defaults(func=run)


def run(args) -> int:
    check_case_options(args)
    with output(args, "compare") as out:
        return _run(args, out)


def _run(args, out) -> int:
    from ..report import paper_comparison, paper_comparison_both, write_comparison
    case = case_from(args)
    say = lambda msg: print(f"... {msg}", file=sys.stderr)  # noqa: E731
    table = paper_comparison_both(case, progress=say) if args.with_paper_fe else paper_comparison(case, progress=say)
    csv, md = write_comparison(table, out)
    print(md.read_text())
    agree = table["agree"]
    print(f"{int((agree == True).sum())} agree, {int((agree == False).sum())} disagree, "  # noqa: E712
          f"{int(agree.isna().sum())} not decided automatically; wrote {args.out / csv.name} and {args.out / md.name}")
    return 0
