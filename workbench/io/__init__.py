"""Loaders and writers: files -> ``xarray`` datasets in SI units with ``units``/``long_name`` attrs.

Every loader validates its file and reports every problem in one :class:`~workbench.errors.DataError` (file, row
as numbered in the file, column, value, rule).  The tabular loaders take ``errors="collect"`` to get a
:class:`LoadResult` ``(data, rejected)`` instead: the valid rows and a table of the problems.  File formats and
rules (and what is refused, and why): ``data/README.md``.  UFF files are read by the strict record reader of
:mod:`workbench.io.uff`.  Writers: :mod:`workbench.io.atomic` (atomic output directories with a manifest, and
``check_output_dir`` to refuse a bad ``--out`` before any work) and :mod:`workbench.io.csv_safe` (CSV tables with
text escaped against spreadsheet formula injection).
"""
from ._table import LoadResult
from .events import load_events, load_wheel_loads
from .modal import load_modal_test, load_wheel_modes, write_wheel_modes
from .outline import load_outline
from .receptance import (
    check_directions,
    load_receptance,
    parse_directions,
    read_uff_normal_modes,
    write_receptance_uff,
)

__all__ = ["load_events", "load_wheel_loads", "load_modal_test", "load_wheel_modes", "write_wheel_modes",
           "load_receptance", "read_uff_normal_modes", "write_receptance_uff", "load_outline", "load_any",
           "LoadResult", "check_directions", "parse_directions", "file_kind", "FILE_KINDS"]


#: the kinds of table ``load_any`` tells apart, each with the columns that mark it (any one of a set) and all it needs
FILE_KINDS = {
    "events": ({"event_id", "diameter"}, "event_id, diameter [mm], wheel_load [kN], frequency [Hz], wheel_type"),
    "wheel-loads": ({"wagon"}, "wagon, wheel_load [kN]"),
    "modal-test": ({"frequency_measured"}, "mode, frequency_measured [Hz], damping_ratio [unit]"),
    "wheel-modes": ({"psi1", "modal_mass"}, "mode, n, family, frequency [Hz], damping_ratio, modal_mass [kg], "
                                            "psi1, psi2, psi3"),
    "outline": ({"r", "z"}, "r [mm], z [mm]"),
    "receptance": ({"hij"}, "frequency [Hz] and H11_real, H11_imag, ... (or _magnitude/_phase)"),
}


def file_kind(headers) -> str:
    """What a table is, from the columns that mark each kind (:data:`FILE_KINDS`); refuses to guess.

    Parameters
    ----------
    headers : list of str
        The header cells (with or without units).

    Returns
    -------
    str
        One key of :data:`FILE_KINDS`.

    Raises
    ------
    DataError
        No kind's marking columns, or those of more than one kind (give the kind explicitly).
    """
    import re

    from ..errors import DataError, Problem
    from ..units import parse_header
    names = {parse_header(h)[0].strip().lower() for h in headers}
    if any(re.match(r"^h[123][123][ _]", n) for n in names):
        names.add("hij")
    if {"id", "event"} & names and "wagon" not in names:
        names.add("event_id")
    found = [k for k, (marks, _) in FILE_KINDS.items() if marks & names]
    if len(found) == 1:
        return found[0]
    what = "; ".join(f"{k}: {need}" for k, (_, need) in FILE_KINDS.items())
    shown = ", ".join(sorted(str(h) for h in headers))[:200]
    rule = (f"the columns fit more than one kind of file ({', '.join(found)})" if found else
            "the columns fit no kind of file the workbench reads")
    raise DataError([Problem("(header)", None, None, shown, f"{rule}; the kinds and their columns are {what}; "
                                                             "give the kind (--kind on the command line)")])


def load_any(path, kind: str | None = None, *, sep: str = ",", decimal: str = ".", **kwargs):
    """Load a file with the loader of its kind (used by ``workbench data show``).

    Parameters
    ----------
    path : str or pathlib.Path
        A UFF file (type 55 normal modes or type 58 FRFs) or a table (CSV, Parquet, Excel).
    kind : str, optional
        One of :data:`FILE_KINDS`; default: from the header (:func:`file_kind`), refused when ambiguous.
    sep, decimal : str
        CSV column separator and decimal mark (the tabular loaders).
    **kwargs
        Passed to :func:`load_receptance` (e.g. ``directions``).

    Returns
    -------
    xarray.Dataset
        What the chosen loader returns (``errors="raise"``); attrs ``kind``.
    """
    from pathlib import Path

    from ..errors import DataError, Problem
    from ._table import read_raw
    path = Path(path)
    if kind is not None and kind not in FILE_KINDS:
        raise DataError([Problem(str(path), None, None, kind, f"kind must be one of {sorted(FILE_KINDS)}")])
    if path.suffix.lower() in (".uff", ".unv"):
        from .uff import record_types
        types = set(record_types(path))
        ds = read_uff_normal_modes(path) if types == {55} else load_receptance(path, **kwargs)
        ds.attrs["kind"] = "wheel-modes (UFF 55)" if types == {55} else "receptance"
        return ds
    if kind is None:
        headers = read_raw(path, sep=sep, decimal=decimal).headers
        try:
            kind = file_kind(headers)
        except DataError as exc:
            raise DataError([Problem(str(path), None, None, p.value, p.rule) for p in exc.problems]) from None
    table = {"sep": sep, "decimal": decimal}
    if kind == "events":
        ds = load_events(path, **table)
    elif kind == "wheel-loads":
        ds = load_wheel_loads(path, **table)
    elif kind == "modal-test":
        ds = load_modal_test(path, **table)
    elif kind == "wheel-modes":
        ds = load_wheel_modes(path)
    elif kind == "outline":
        ds = load_outline(path)
    else:
        ds = load_receptance(path, **kwargs)
    ds.attrs["kind"] = kind
    return ds
