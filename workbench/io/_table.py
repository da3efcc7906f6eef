"""Reading and validating tables (CSV, Parquet, Excel) with units in the header.

The machinery every tabular loader shares: read the raw cells as text together with the row number as numbered
in the file (physical line for CSV, sheet row for Excel, 1-based record for Parquet), parse each declared column
(unit from the header, number, range, allowed values), and collect *all* problems as
:class:`~workbench.errors.Problem`.  ``errors="raise"`` turns them into one :class:`~workbench.errors.DataError`;
``errors="collect"`` returns a :class:`LoadResult`: the valid rows plus a table of the rejected rows, one row per
problem (file, row, column, value, rule).  Nothing is dropped, clipped or reordered silently.
"""
from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd
import xarray as xr

from .. import units as _units
from ..datasets import sha256  # re-exported: the loaders record a file's sha256 in attrs
from ..errors import DataError, Problem
from ._times import TIMEZONE_NONE, TIMEZONE_UTC, parse_times

__all__ = ["Column", "RawTable", "LoadResult", "read_raw", "parse_table", "rejected_table", "file_attrs", "finish",
           "check_errors_mode", "check_dialect", "sha256", "ERRORS_MODES", "REJECTED_COLUMNS", "SEPARATORS",
           "DECIMALS"]

ERRORS_MODES = ("raise", "collect")
#: the columns of :attr:`LoadResult.rejected` (those of :class:`~workbench.errors.Problem`)
REJECTED_COLUMNS = ("file", "row", "column", "value", "rule")

# dimension -> SI unit; a column of a dimension accepts every unit of units.UNITS that converts to it
DIMENSIONS = {"length": "m", "force": "N", "frequency": "Hz", "speed": "m/s", "mass": "kg", "ratio": "1",
              "angle": "rad", "time": "s"}


@dataclass(frozen=True, eq=False)   # eq=False: a Dataset and a DataFrame have no single truth value
class LoadResult:
    """What a loader returns with ``errors="collect"``: the valid part of a file and what was left out.

    Parameters
    ----------
    data : xarray.Dataset
        The dataset of the valid rows, exactly as ``errors="raise"`` would return it for a file without them.
    rejected : pandas.DataFrame
        One row per problem, columns ``file``, ``row`` (as numbered in the file), ``column``, ``value`` and
        ``rule`` (:data:`REJECTED_COLUMNS`), sorted by row; empty if the file is clean.  A data row with a problem
        is left out of ``data`` (every problem of it is listed).
    """

    data: xr.Dataset
    rejected: pd.DataFrame

    @property
    def problems(self) -> list[Problem]:
        """The rejected rows as :class:`~workbench.errors.Problem` objects (e.g. to raise ``DataError`` later)."""
        return [Problem(r.file, None if pd.isna(r.row) else int(r.row), None if pd.isna(r.column) else r.column,
                        r.value, r.rule) for r in self.rejected.itertuples(index=False)]


def rejected_table(problems: list[Problem]) -> pd.DataFrame:
    """The :attr:`LoadResult.rejected` table of ``problems`` (sorted by row, file order kept within a row)."""
    frame = pd.DataFrame([p.to_dict() for p in problems], columns=list(REJECTED_COLUMNS))
    frame["row"] = frame["row"].astype("Int64")
    return frame.sort_values("row", kind="stable", na_position="first").reset_index(drop=True)


def check_errors_mode(errors: str) -> None:
    """Refuse an ``errors`` argument other than ``"raise"`` or ``"collect"`` (ValueError)."""
    if errors not in ERRORS_MODES:
        raise ValueError(f"errors must be one of {ERRORS_MODES}, got {errors!r}")


def finish(ds: xr.Dataset, problems: list[Problem], errors: str):
    """A loader's return value: ``ds`` for ``errors="raise"``, ``LoadResult(ds, rejected)`` for ``"collect"``."""
    return LoadResult(ds, rejected_table(problems)) if errors == "collect" else ds


def file_attrs(path, comments=()) -> dict:
    """The attrs every loader records: ``source``, ``sha256``, the header ``comment`` and ``synthetic`` (1 if a
    comment line says SYNTHETIC)."""
    return {"source": str(path), "sha256": sha256(path), "comment": "\n".join(comments),
            "synthetic": int(any("SYNTHETIC" in str(c).upper() for c in comments))}


@dataclass(frozen=True)
class Column:
    """A declared column: name, kind, dimension (for unit conversion), range in SI, requiredness.

    ``check`` is an extra rule on the text value (returns a rule text or None); ``canonical`` maps a valid text
    value to its canonical form (e.g. :func:`workbench.labels.canonical_label`), which is what the frame holds and
    what ``unique`` compares.
    """

    name: str
    kind: str = "float"                  # float | int | str | time
    dimension: str | None = None         # key of DIMENSIONS, for floats with a unit
    required: bool = False
    low: float | None = None             # SI, inclusive unless low_open
    high: float | None = None            # SI, inclusive
    low_open: bool = False
    long_name: str = ""
    unique: bool = False
    unit_required: bool = False         # a dimensionless column whose scale is ambiguous (damping: -, %, 1e-4)
    aliases: tuple[str, ...] = ()
    check: Callable[[str], str | None] | None = None   # extra rule on the text value: returns a rule text or None
    canonical: Callable[[str], str] | None = None       # canonical form of a valid text value

    def accepts(self, header_name: str) -> bool:
        key = header_name.strip().lower()
        return key == self.name or key in self.aliases

    def range_rule(self, unit_si: str) -> str:
        unit_si = "" if unit_si in ("1", "(SI)") else f" {unit_si}"
        lo = "" if self.low is None else f"{'>' if self.low_open else '>='} {self.low:g}{unit_si}"
        hi = "" if self.high is None else f"<= {self.high:g}{unit_si}"
        return f"{self.name} must be {' and '.join(x for x in (lo, hi) if x)}"


@dataclass
class RawTable:
    """Raw text cells of a table with the row number of every data row as numbered in the file."""

    file: str
    headers: list[str]
    rows: list[list[str]]
    row_numbers: list[int]
    header_row: int
    comments: list[str] = field(default_factory=list)
    row_problems: list = field(default_factory=list)    # problems of lines that are not data rows


#: a cell longer than this is refused (the limit of Python's csv module, kept for every format)
CELL_LIMIT = csv.field_size_limit()
#: the texts that mean "no value" in any column (compared case-insensitively)
MISSING = ("", "nan", "na", "n/a", "null", "none")
#: the spreadsheet formats and the package each needs
_SHEETS = {".xlsx": ("openpyxl", "the 'excel' extra: pip install 'squeal-workbench[excel]'"),
           ".xlsm": ("openpyxl", "the 'excel' extra: pip install 'squeal-workbench[excel]'"),
           ".xls": ("xlrd", "xlrd (pip install xlrd), or save the sheet as .xlsx or .csv"),
           ".ods": ("odf", "odfpy (pip install odfpy), or save the sheet as .xlsx or .csv")}
_PARQUET = (".parquet", ".pq")
_LINE_BREAK = re.compile(r"\r\n|\r|\n")


#: the column separators and decimal marks a CSV may be read with (``sep=``, ``decimal=``; ``--sep``, ``--decimal``)
SEPARATORS = {",": "comma", ";": "semicolon", "\t": "tab", "|": "vertical bar"}
DECIMALS = {".": "point", ",": "comma"}
#: a number written with a decimal comma (``4240,4``, ``-0,5``, ``1,2e3``) and one with a decimal point
_COMMA_NUMBER = re.compile(r"^[+-]?(?:[0-9]+,[0-9]*|,[0-9]+)(?:[eE][+-]?[0-9]+)?$")
_POINT_NUMBER = re.compile(r"^[+-]?(?:[0-9]+\.[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?$")


def check_dialect(sep: str, decimal: str, file: str = "(arguments)") -> None:
    """Refuse a separator or decimal mark the CSV reader does not take, or the two being the same character.

    Parameters
    ----------
    sep : str
        Column separator, one of :data:`SEPARATORS`.
    decimal : str
        Decimal mark, one of :data:`DECIMALS`.
    file : str
        Named in the error.
    """
    problems = []
    if sep not in SEPARATORS:
        problems.append(Problem(file, None, None, sep, f"column separator must be one of {sorted(SEPARATORS)}"))
    if decimal not in DECIMALS:
        problems.append(Problem(file, None, None, decimal, f"decimal mark must be one of {sorted(DECIMALS)}"))
    if not problems and sep == decimal:
        problems.append(Problem(file, None, None, sep, "the column separator and the decimal mark must differ "
                                                       "(a decimal comma needs sep=';')"))
    if problems:
        raise DataError(problems)


def _cells(line: str, sep: str = ",") -> list[str]:
    """The cells of one CSV line (``csv.Error`` for a broken quote); the fast path for lines without quotes."""
    if '"' not in line:
        return [c.strip() for c in line.split(sep)]
    return [c.strip() for c in next(csv.reader([line], delimiter=sep, skipinitialspace=True, strict=True))]


def _check_file(path: Path) -> None:
    name = str(path)
    if not path.exists():
        raise DataError([Problem(name, None, None, name, "file does not exist")])
    if path.is_dir():
        raise DataError([Problem(name, None, None, name, "is a directory, not a file")])
    if not path.is_file():
        raise DataError([Problem(name, None, None, name, "is not a regular file (a device or a pipe?)")])


def _read_frame(path: Path) -> tuple[pd.DataFrame, int]:
    """A Parquet file (and 0: its column names are the header) or the one sheet with data of a workbook (and
    None: the header is the first non-empty sheet row)."""
    name, suffix = str(path), path.suffix.lower()
    if suffix in _PARQUET:
        try:
            return pd.read_parquet(path), 0
        except ImportError as exc:
            raise DataError([Problem(name, None, None, suffix, "cannot read Parquet files without pyarrow: install "
                                     "the 'parquet' extra: pip install 'squeal-workbench[parquet]'")]) from exc
        except Exception as exc:  # noqa: BLE001 - pyarrow raises many types for a damaged file
            raise DataError([Problem(name, None, None, type(exc).__name__,
                                     f"not a readable Parquet file: {exc}")]) from exc
    module, hint = _SHEETS[suffix]
    try:
        __import__(module)
    except ImportError as exc:
        raise DataError([Problem(name, None, None, suffix, f"cannot read {suffix} files without {module}: install "
                                 f"{hint}")]) from exc
    try:
        sheets = pd.read_excel(path, sheet_name=None, header=None, dtype=str, keep_default_na=False)
    except Exception as exc:  # noqa: BLE001 - the spreadsheet engines raise many types for a damaged file
        raise DataError([Problem(name, None, None, type(exc).__name__,
                                 f"not a readable {suffix} workbook (damaged or another format): {exc}")]) from exc
    used = {k: v for k, v in sheets.items() if v.size and (v != "").to_numpy().any()}
    if len(used) > 1:
        raise DataError([Problem(name, None, None, sorted(used),
                                 "the workbook has more than one sheet with data: a loader reads one table, so "
                                 "keep only that sheet (nothing is read silently from the first)")])
    if not used:
        raise DataError([Problem(name, None, None, "", "file has no header row")])
    return next(iter(used.values())), None


def _frame_table(path: Path) -> RawTable:
    name = str(path)
    frame, header_row = _read_frame(path)

    def text(v) -> str:
        return "" if v is None or (isinstance(v, float) and math.isnan(v)) or v is pd.NaT else str(v).strip()

    if header_row == 0:             # Parquet: the column names are the header, records numbered from 1
        cells = [[text(v) for v in rec] for rec in frame.itertuples(index=False)]
        return RawTable(name, [str(c) for c in frame.columns], cells, list(range(1, len(cells) + 1)), 0)
    grid = [[text(v) for v in rec] for rec in frame.itertuples(index=False)]
    filled = [k for k, rec in enumerate(grid) if any(rec)]
    headers = list(grid[filled[0]])
    width = len(headers)
    # the engines pad every row to the widest one: drop the columns empty in the header and in every row
    while width and headers[width - 1] == "" and not any(grid[k][width - 1] for k in filled[1:]):
        width -= 1
    rows = [grid[k][:width] for k in filled[1:]]
    return RawTable(name, headers[:width], rows, [k + 1 for k in filled[1:]], filled[0] + 1)


def read_raw(path, sep: str = ",", decimal: str = ".") -> RawTable:
    """Read a CSV (``#`` comment lines allowed before the header), Parquet or spreadsheet file as text cells.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    sep : str
        CSV column separator (:data:`SEPARATORS`).  A header that is one cell holding another separator (a
        semicolon file read with ``sep=","``) is refused with the option to use: nothing is guessed.
    decimal : str
        CSV decimal mark (:data:`DECIMALS`).  With ``","`` a number cell ``4240,4`` is read as 4240.4 and a cell
        written with a decimal point is a problem of its row (a file uses one mark).

    Returns
    -------
    RawTable
        Headers and the data rows' cells (stripped) with their row numbers in the file; a line that cannot be
        read (a broken quote, a cell over :data:`CELL_LIMIT` characters, a comment inside the data) is a problem
        of ``row_problems``, not a data row.  A file that cannot be read at all is a DataError.
    """
    path = Path(path)
    name = str(path)
    check_dialect(sep, decimal, name)
    _check_file(path)
    suffix = path.suffix.lower()
    if suffix in _PARQUET or suffix in _SHEETS:
        raw = _frame_table(path)
    else:
        raw = _csv_table(path, sep, decimal)
    for k, cell in enumerate(raw.headers):
        if len(cell) > CELL_LIMIT:
            raise DataError([Problem(name, raw.header_row, None, f"{cell[:40]}...",
                                     f"header cell {k + 1} is longer than {CELL_LIMIT} characters")])
    return raw


def _quoted_lines(lines: list[str], sep: str = ",") -> list[list[str]] | None:
    """All lines parsed by one csv reader (fast), or None if a line is not a complete CSV record by itself (then
    the caller parses line by line to name the line)."""
    reader = csv.reader(lines, delimiter=sep, skipinitialspace=True, strict=True)
    out: list[list[str]] = []
    try:
        for cells in reader:
            if reader.line_num != len(out) + 1:      # a quote left open: the record ran into the next line
                return None
            out.append([c.strip() for c in cells])
    except csv.Error:
        return None
    return out if len(out) == len(lines) else None


def _csv_problem(name: str, lineno: int, line: str, exc: csv.Error) -> Problem:
    rule = (f"a cell is longer than {CELL_LIMIT} characters" if "field limit" in str(exc)
            else f"not a valid CSV line ({exc}): check the quotes")
    return Problem(name, lineno, None, line.strip()[:60], rule)


def _sniff_refusal(name: str, header_row: int, header: list[str], sep: str) -> None:
    """A header of one cell that holds another separator: the file has another separator than ``sep``."""
    if len(header) != 1:
        return
    others = [(c, what) for c, what in SEPARATORS.items() if c != sep and c in header[0]]
    if others:
        c, what = others[0]
        hint = (" and decimal=',' (--decimal ,) if its numbers are written with a decimal comma (4240,4)"
                if c == ";" else "")
        raise DataError([Problem(name, header_row, None, header[0][:60],
                                 f"the header is one cell containing the {what} {c!r}: the file looks "
                                 f"{what}-separated but was read with sep={sep!r}; read it with sep={c!r} "
                                 f"(--sep {c!r} on the command line){hint}")])


def _decimal_commas(name: str, headers: list[str], rows: list[list[str]], numbers: list[int]) -> list[Problem]:
    """Rewrite decimal-comma numbers to points in place; a point-decimal number is a problem of its row."""
    problems = []
    for k, cells in zip(numbers, rows):
        for j, c in enumerate(cells):
            if "," in c and _COMMA_NUMBER.match(c):
                cells[j] = c.replace(",", ".")
            elif "." in c and _POINT_NUMBER.match(c):
                col = headers[j] if j < len(headers) else None
                problems.append(Problem(name, k, col, c, "a decimal point in a file read with decimal=',': a "
                                                         "file uses one decimal mark"))
    return problems


def _csv_table(path: Path, sep: str = ",", decimal: str = ".") -> RawTable:
    name = str(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise DataError([Problem(name, None, None, f"byte {exc.start}", "file is not UTF-8 text")]) from exc
    comments, header, header_row, data, inner = [], None, 0, [], []
    for lineno, line in enumerate(_LINE_BREAK.split(text), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            if header is None:
                comments.append(stripped.lstrip("#").strip())
            else:
                inner.append(Problem(name, lineno, None, stripped[:60],
                                     "comment line inside the data block (a commented-out row is not loaded): "
                                     "put comments above the header or delete the row"))
        elif header is None:
            try:
                header, header_row = _cells(line, sep), lineno
            except csv.Error as exc:
                raise DataError([_csv_problem(name, lineno, line, exc)]) from None
            _sniff_refusal(name, header_row, header, sep)
        else:
            data.append((lineno, line))
    if header is None:
        raise DataError([Problem(name, None, None, "", "file has no header row")])
    parsed: dict[int, list[str]] = {}
    quoted = [(k, line) for k, line in data if '"' in line]
    batch = _quoted_lines([line for _, line in quoted], sep) if quoted else []
    for (k, line), cells in zip(quoted, batch or []):
        parsed[k] = cells
    for k, line in data:
        if k in parsed:
            continue
        try:
            parsed[k] = _cells(line, sep)
        except csv.Error as exc:
            inner.append(_csv_problem(name, k, line, exc))
    rows, numbers = [], []
    for k, _ in data:
        cells = parsed.get(k)
        if cells is None:
            continue
        long = [j for j, c in enumerate(cells) if len(c) > CELL_LIMIT]
        if long:
            inner.append(Problem(name, k, None, f"{cells[long[0]][:40]}...",
                                 f"a cell is longer than {CELL_LIMIT} characters (cell {long[0] + 1})"))
            continue
        rows.append(cells)
        numbers.append(k)
    if decimal == ",":
        bad = _decimal_commas(name, header, rows, numbers)
        if bad:
            rows_bad = {p.row for p in bad}
            keep = [j for j, k in enumerate(numbers) if k not in rows_bad]
            rows, numbers = [rows[j] for j in keep], [numbers[j] for j in keep]
            inner.extend(bad)
    inner.sort(key=lambda p: p.row)
    return RawTable(name, header, rows, numbers, header_row, comments, inner)


#: a plain decimal number: digits 0-9, optional sign, point and exponent (no '_', no spelled-out words)
_NUMBER = r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
_INFINITE = r"[+-]?(?:inf|infinity)"


def _header_problems(raw: RawTable, columns: list[Column], reserved: tuple[str, ...]):
    """Map headers to declared columns; the structural problems of the header (always raised)."""
    file = raw.file
    structural: list[Problem] = []
    index_of: dict[str, int] = {}
    unit_of: dict[str, str | None] = {}
    extra: dict[str, int] = {}
    seen: dict[str, int] = {}
    for j, header in enumerate(raw.headers):
        name, unit = _units.parse_header(header)
        if name == "" or re.fullmatch(r"Unnamed: \d+", name):
            structural.append(Problem(file, raw.header_row, f"column {j + 1}", header,
                                      "column has no name (a trailing comma in the header?): every column needs "
                                      "a name"))
            continue
        if name.lower() in seen:
            structural.append(Problem(file, raw.header_row, header, header, "duplicate column name"))
            continue
        seen[name.lower()] = j
        col = next((c for c in columns if c.accepts(name)), None)
        if col is None:
            if name.lower() in reserved:
                structural.append(Problem(file, raw.header_row, header, header,
                                          f"column name {name!r} is reserved: the loader makes a coordinate of "
                                          "that name (the row number in the file, or a part of the mode label); "
                                          "rename the column"))
                continue
            extra[header] = j
            continue
        if col.name in index_of:
            structural.append(Problem(file, raw.header_row, header, header,
                                      f"a second column for {col.name!r} (first: {raw.headers[index_of[col.name]]!r})"))
            continue
        index_of[col.name] = j
        unit_of[col.name] = unit
    for col in columns:
        if col.required and col.name not in index_of:
            structural.append(Problem(file, raw.header_row, col.name, None,
                                      f"required column {col.name!r} is missing (header has {raw.headers})"))
    meta: dict[str, dict] = {}
    for col in columns:
        if col.name not in index_of:
            continue
        header = raw.headers[index_of[col.name]]
        unit = unit_of[col.name]
        if col.dimension is not None:
            si = DIMENSIONS[col.dimension]
            known = sorted(u for u, (s, _) in _units.UNITS.items() if s == si)
            if unit is None:
                if si == "1" and not col.unit_required:
                    unit = "-"
                else:
                    structural.append(Problem(file, raw.header_row, header, header,
                                              f"column needs its unit in the header, e.g. '{col.name} [{known[0]}]'"
                                              f" (known: {', '.join(known)})"))
                    continue
            elif unit not in _units.UNITS or _units.UNITS[unit][0] != si:
                structural.append(Problem(file, raw.header_row, header, unit,
                                          f"unknown unit for a {col.dimension}; known: {', '.join(known)}"))
                continue
            meta[col.name] = {"unit_in_file": unit, "units": si, "long_name": col.long_name or col.name}
        else:
            meta[col.name] = {"units": "", "long_name": col.long_name or col.name}
    return structural, index_of, extra, meta


def _parse_column(col: Column, cells: tuple, meta: dict, rows: np.ndarray, problem):
    """Parse one declared column of cell texts; ``problem(k, text, rule)`` records a problem of data row k.

    Returns the values: floats (NaN where missing or invalid) for numbers, ``datetime64[us]`` (NaT) for times, an
    object array of text (None where missing or invalid) otherwise.
    """
    n = len(cells)
    texts = pd.Series(cells, dtype=object)
    lower = texts.str.lower()
    missing = lower.isin(MISSING).to_numpy()
    if col.required:
        for k in np.flatnonzero(missing):
            problem(k, cells[k], "missing value in a required column")
    present = ~missing
    if col.kind in ("float", "int"):
        number = texts.str.fullmatch(_NUMBER).to_numpy(dtype=bool) & present
        infinite = lower.str.fullmatch(_INFINITE).to_numpy(dtype=bool) & present
        for k in np.flatnonzero(present & ~number & ~infinite):
            hint = ("; a decimal comma? read the file with decimal=',' (--decimal ,)"
                    if _COMMA_NUMBER.match(cells[k]) else "")
            problem(k, cells[k], f"not a number (a plain decimal number like 905.2 or 1.2e3 is expected){hint}")
        for k in np.flatnonzero(infinite):
            problem(k, cells[k], "number must be finite")
        x = np.full(n, np.nan)
        x[number] = texts[number].to_numpy(dtype=object).astype(float)
        finite = np.isfinite(x)
        for k in np.flatnonzero(number & ~finite):
            problem(k, cells[k], "number must be finite")
        ok = number & finite
        if col.kind == "int":
            whole = np.zeros(n, bool)
            whole[ok] = x[ok] == np.round(x[ok])
            for k in np.flatnonzero(ok & ~whole):
                problem(k, cells[k], "must be an integer")
            ok &= whole
        unit = meta.get("unit_in_file")
        si = x * _units.UNITS[unit][1] if unit else x
        low_bad = np.zeros(n, bool) if col.low is None else (si <= col.low if col.low_open else si < col.low)
        high_bad = np.zeros(n, bool) if col.high is None else si > col.high
        out_of_range = ok & (low_bad | high_bad)
        rule = col.range_rule(meta["units"] or "(SI)") + " (physical range)"
        for k in np.flatnonzero(out_of_range):
            problem(k, cells[k], f"{rule}; got {si[k]:g}")
        ok &= ~out_of_range
        return np.where(ok, x if col.kind == "int" else si, np.nan)
    if col.kind == "time":
        idx = np.flatnonzero(present)
        stamps, rules, offset = parse_times([cells[k] for k in idx])
        good = np.array([r is None for r in rules], dtype=bool)
        for pos in np.flatnonzero(~good):
            problem(int(idx[pos]), cells[idx[pos]], rules[pos])
        if good.any():
            kind = offset[good][0]
            mixed = good & (offset != kind)
            first = int(rows[idx[np.flatnonzero(good)[0]]])
            for pos in np.flatnonzero(mixed):
                problem(int(idx[pos]), cells[idx[pos]],
                        f"time {'has' if offset[pos] else 'has no'} UTC offset but the file's first time (row "
                        f"{first}) {'has' if kind else 'has none'}: give offsets on every time of a file or on "
                        "none")
            good &= ~mixed
            meta["timezone"] = TIMEZONE_UTC if kind else TIMEZONE_NONE
        values = np.full(n, np.datetime64("NaT", "us"))
        values[idx[good]] = stamps[good]
        return values
    values = np.full(n, None, dtype=object)
    verdict: dict[str, tuple[str | None, str]] = {}      # text -> (rule or None, stored value), once per text
    for k in np.flatnonzero(present).tolist():
        text = cells[k]
        if text not in verdict:
            rule = col.check(text) if col.check is not None else None
            value = text
            if not rule and col.canonical is not None:
                try:
                    value = col.canonical(text)
                except ValueError as exc:
                    rule = str(exc)
            verdict[text] = (rule, value)
        rule, value = verdict[text]
        if rule:
            problem(k, text, rule)
        else:
            values[k] = value
    return values


def parse_table(raw: RawTable, columns: list[Column], *, errors: str = "raise",
                reserved: tuple[str, ...] = ("row",)) -> tuple[pd.DataFrame, dict, list[Problem]]:
    """Parse and validate ``raw`` against ``columns``.

    Returns ``(frame, meta, problems)``: the valid rows in file order (SI values; index = row number in the file),
    per-column metadata (``unit_in_file``, SI ``units``, ``long_name``, ``timezone`` for times; ``meta["_extra"]``
    lists the columns not declared, kept as text) and every problem of the data rows.  ``errors="raise"`` raises
    them as one DataError instead.  Structural problems (duplicate, unnamed, reserved or missing required column,
    unknown or missing unit) always raise.  ``reserved`` are the names of the coordinates the loader adds (an
    undeclared column of such a name would be overwritten).

    Cells: a number is a plain decimal number (``905.2``, ``-1.5e3``; not ``9_05.2``, ``١٢``, ``0x10``);
    :data:`MISSING` texts are no value (an optional text column stores ``""``, an optional number NaN); times are
    ISO 8601 (:mod:`workbench.io._times`).
    """
    check_errors_mode(errors)
    file = raw.file
    structural, index_of, extra, meta = _header_problems(raw, columns, tuple(r.lower() for r in reserved))
    n = len(raw.rows)
    if n == 0 and not raw.row_problems:
        structural.append(Problem(file, raw.header_row, None, "", "the file has a header but no data rows"))
    if structural:
        raise DataError(structural)
    ncols = len(raw.headers)
    keyed: list[tuple[tuple, Problem]] = [((0, k, 0, 0), p) for k, p in enumerate(raw.row_problems)]
    bad_rows = np.zeros(n, bool)
    rows = np.asarray(raw.row_numbers, dtype=np.int64)
    grid = raw.rows
    ragged = [k for k, cells in enumerate(grid) if len(cells) != ncols]
    if ragged:
        grid = list(grid)
        for k in ragged:
            cells = grid[k]
            keyed.append(((1, k, -1, 0), Problem(file, int(rows[k]), None, len(cells),
                                                 f"row has {len(cells)} cells, header has {ncols}")))
            bad_rows[k] = True
            grid[k] = (list(cells) + [""] * ncols)[:ncols]
    text_columns = list(zip(*grid)) if n else [()] * ncols
    values: dict[str, np.ndarray] = {}
    for position, col in enumerate(columns):
        if col.name not in index_of:
            continue
        j = index_of[col.name]
        header = raw.headers[j]

        def problem(k, text, rule, _header=header, _position=position):
            keyed.append(((1, int(k), _position, 1), Problem(file, int(rows[k]), _header, text, rule)))
            bad_rows[k] = True

        values[col.name] = _parse_column(col, text_columns[j], meta[col.name], rows, problem)
    # uniqueness (first occurrence stays valid, every later duplicate is a problem naming the first row)
    for position, col in enumerate(columns):
        if col.unique and col.name in values:
            first: dict = {}
            header = raw.headers[index_of[col.name]]
            for k, v in enumerate(values[col.name]):
                if v is None:
                    continue
                if v in first:
                    keyed.append(((2, position, k, 0), Problem(file, int(rows[k]), header, v, f"duplicate {col.name} "
                                                               f"(first at row {rows[first[v]]})")))
                    bad_rows[k] = True
                else:
                    first[v] = k
    keyed.sort(key=lambda item: item[0])
    problems = [p for _, p in keyed]
    if problems and errors == "raise":
        raise DataError(problems)
    keep = ~bad_rows
    data = {}
    for col in columns:
        if col.name not in values:
            continue
        v = values[col.name][keep]
        if col.kind == "int":
            data[col.name] = v if np.isnan(v).any() else v.astype(np.int64)
        elif col.kind in ("float", "time"):
            data[col.name] = v
        else:
            data[col.name] = np.array(["" if x is None else x for x in v], dtype=object)
    for h, j in extra.items():
        data[h] = np.asarray(text_columns[j], dtype=object)[keep]
    frame = pd.DataFrame(data, index=pd.Index(rows[keep], name="row"))
    meta["_extra"] = list(extra)
    return frame, meta, problems


def as_dataset_vars(frame: pd.DataFrame, meta: dict, dim: str, skip: tuple[str, ...] = ()) -> dict:
    """Data variables for an xarray Dataset over ``dim``, with CF ``units``/``long_name`` attrs."""
    out = {}
    for name in frame.columns:
        if name in skip:
            continue
        attrs = {k: v for k, v in meta.get(name, {"units": "", "long_name": name}).items() if v != ""}
        if name in meta.get("_extra", []):
            attrs = {"long_name": name, "comment": "column not known to the loader, kept as text"}
        data = frame[name].to_numpy()
        if data.dtype.kind == "M":
            attrs.pop("units", None)
        elif data.dtype.kind not in "fiub":
            data = np.asarray(["" if v is None else str(v) for v in data], dtype=str)
        out[name] = (dim, data, attrs)
    return out
