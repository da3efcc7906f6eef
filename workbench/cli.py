"""Command line: ``workbench data list``, ``workbench data show NAME|PATH`` (and the model commands).

A file that breaks a validation rule prints the DataError's problems (no traceback) and exits with code 2; a
physically invalid model input (ModelError) and an option outside its range (OptionError, checked before any work)
likewise.
"""
from __future__ import annotations

import argparse
import difflib
import sys
from pathlib import Path

from .errors import DataError, ModelError, OptionError, Problem

__all__ = ["main"]


def _data_list(args) -> int:
    from . import datasets
    reg = datasets.registry()
    width = max(len(n) for n in reg)
    print(f"{'name':<{width}}  {'status':<8}  description")
    for name in sorted(reg):
        state = datasets.status(name)
        print(f"{name:<{width}}  {state:<8}  {_describe(name, state)}")
    print(f"\n{len(reg)} registered files; data directory: {datasets.DATA_DIR}")
    if any(datasets.status(n) == "CHANGED" for n in reg):
        print("CHANGED: the file does not match its sha256 in the registry; it is refused when read")
    return 0


def _describe(name: str, state: str) -> str:
    """The first comment (CSV) or title (TOML) of a registered file, read through the hash check."""
    from . import datasets
    if state == "remote":
        return "(download with workbench.datasets.fetch)"
    if state == "CHANGED":
        return "(sha256 mismatch: the file was changed)"
    path = datasets.fetch(name)
    if path.suffix in (".csv", ".toml"):
        for line in path.read_text(encoding="utf-8").splitlines():
            line = line.strip()
            if line.startswith("#"):
                return line.lstrip("# ")[:90]
            if line.startswith("title"):
                return line.split("=", 1)[1].strip().strip('"')[:90]
            if line:
                break
    if path.suffix == ".py":
        return "generator script"
    if path.suffix in (".uff", ".unv"):
        return "UFF file"
    return ""


def _show_target(text: str) -> Path:
    """The file ``data show`` reads: a registry name (hash-checked), a shipped file given by its path (read by its
    registry name, so hash-checked too) or a user's file."""
    from . import datasets
    reg = datasets.registry()
    if text in reg:
        return datasets.fetch(text)
    target = Path(text)
    if target.is_dir():
        raise DataError([Problem(text, None, None, text, "is a directory: give a data file or a registry name "
                                 "(see 'workbench data list')")])
    if target.exists():
        try:
            name = target.resolve().relative_to(datasets.DATA_DIR.resolve()).as_posix()
        except ValueError:
            return target
        return datasets.fetch(name) if name in reg else target
    close = ", ".join(difflib.get_close_matches(text, sorted(reg), n=3, cutoff=0.6))
    hint = f"; did you mean {close}?" if close else "; see 'workbench data list' for the registry names"
    raise DataError([Problem(text, None, None, text, f"no such file, and not a registry name either{hint}")])


def _data_show(args) -> int:
    from .io import load_any, parse_directions
    kwargs = {"directions": parse_directions(args.directions)} if args.directions else {}
    target = _show_target(args.target)
    if target.suffix == ".toml":
        print(target.read_text(encoding="utf-8"))
        return 0
    ds = load_any(target, kind=args.kind, sep=args.sep, decimal=args.decimal, **kwargs)
    print(f"{target}: {ds.attrs.get('kind', '?')} file" + ("" if args.kind else " (kind from its columns)"))
    print(ds)
    numeric = [v for v in ds.data_vars if ds[v].dtype.kind in "fi" and ds[v].ndim == 1]
    if numeric:
        print("\nSummary (SI units):")
        frame = ds[numeric].to_dataframe()[numeric].describe().T
        frame.insert(0, "units", [ds[v].attrs.get("units", "") for v in numeric])
        print(frame.to_string(float_format=lambda x: f"{x:.6g}"))
    for v in ds.data_vars:
        if ds[v].dtype.kind in "US" and ds[v].ndim == 1:
            counts = ds[v].to_series().value_counts()
            if len(counts) <= 12:
                print(f"\n{v}: " + ", ".join(f"{k} {n}" for k, n in counts.items()))
    return 0


def build_parser() -> argparse.ArgumentParser:
    from . import __version__
    parser = argparse.ArgumentParser(prog="workbench", description="Railway wheel squeal workbench")
    parser.add_argument("--version", action="version", version=f"%(prog)s (squeal-workbench) {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    data = sub.add_parser("data", help="shipped data: list the registry, show a dataset")
    dsub = data.add_subparsers(dest="data_command", required=True)
    dsub.add_parser("list", help="list the registered data files").set_defaults(func=_data_list)
    show = dsub.add_parser("show", help="load a registered file or a path and print a summary")
    show.add_argument("target", help="registry name (see 'workbench data list') or a file path")
    show.add_argument("--directions", help="UFF direction map, e.g. '3:3,1:1' (UFF code:contact direction)")
    from .commands._table_format import KINDS, table_format_arguments
    show.add_argument("--kind", choices=KINDS, help="what the file is (default: from its columns; "
                                                                 "a header that fits no kind or several is refused)")
    table_format_arguments(show)
    show.set_defaults(func=_data_show)
    from .commands import register_all
    from .commands._examples import attach_examples
    register_all(sub)
    attach_examples(parser)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except DataError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OptionError as exc:
        print(f"error: invalid option {exc}", file=sys.stderr)
        return 2
    except ModelError as exc:
        print(f"error: invalid model input: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
