"""Squeal events and wheel-load samples.

``load_events`` reads a field campaign: one row per squeal event with at least ``event_id``, ``diameter``,
``wheel_load`` and ``frequency`` (units in the header, e.g. ``diameter [mm]``, ``wheel_load [kN]``,
``frequency [Hz]``).  Optional columns are kept: ``wheel_type``, ``speed``, ``site``, ``time``, ``axle``,
``wheel_position``, ``mode`` (the observed mode, e.g. ``(2,C)``); unknown columns are kept as text.
``load_wheel_loads`` reads a sample of measured wheel loads (``wagon``, ``wheel_load [kN]``).
"""
from __future__ import annotations

from pathlib import Path

import xarray as xr

from ..labels import canonical_label, is_mode_label
from ..ranges import RANGES
from ._table import Column, as_dataset_vars, file_attrs, finish, parse_table, read_raw

__all__ = ["load_events", "load_wheel_loads", "EVENT_COLUMNS", "WHEEL_LOAD_COLUMNS"]


def _mode_rule(text: str) -> str | None:
    return None if is_mode_label(text) else "not a mode label like '(2,C)', '(7,R)' or '(3,1)'"


EVENT_COLUMNS = [
    Column("event_id", "str", required=True, unique=True, long_name="squeal event id", aliases=("id", "event")),
    Column("diameter", "float", "length", required=True, low=0.3, high=1.5, long_name="wheel diameter"),
    Column("wheel_load", "float", "force", required=True, low=0.0, low_open=True, high=RANGES["wheel_load"].high,
           long_name="quasi-static wheel load"),
    Column("frequency", "float", "frequency", required=True, low=0.0, low_open=True, high=RANGES["frequency"].high,
           long_name="squeal frequency"),
    Column("wheel_type", "str", long_name="wheel type"),
    Column("speed", "float", "speed", low=0.0, high=100.0, long_name="vehicle speed"),
    Column("site", "str", long_name="measurement site"),
    Column("time", "time", long_name="time of the event"),
    Column("axle", "str", long_name="axle position (leading/trailing)"),
    Column("wheel_position", "str", long_name="wheel position (inner/outer)"),
    Column("mode", "str", long_name="observed squeal mode", aliases=("observed_mode",), check=_mode_rule,
           canonical=canonical_label),
]

WHEEL_LOAD_COLUMNS = [
    Column("wagon", "str", required=True, unique=True, long_name="wagon id"),
    Column("wheel_load", "float", "force", required=True, low=0.0, low_open=True, high=RANGES["wheel_load"].high,
           long_name="quasi-static wheel load"),
    Column("position", "str", long_name="wheel position"),
]


def _dataset(path, columns, dim, errors, sep=",", decimal="."):
    path = Path(path)
    raw = read_raw(path, sep=sep, decimal=decimal)
    frame, meta, problems = parse_table(raw, columns, errors=errors)
    id_col = columns[0].name
    ids = frame[id_col].astype(str).to_numpy()
    ds = xr.Dataset(as_dataset_vars(frame, meta, dim, skip=(id_col,)), coords={dim: (dim, ids)})
    ds.coords["row"] = (dim, frame.index.to_numpy(), {"long_name": "row number in the source file"})
    ds.attrs.update(file_attrs(path, raw.comments))
    return finish(ds, problems, errors)


def load_events(path, errors: str = "raise", *, sep: str = ",", decimal: str = "."):
    """Read a field campaign of squeal events (one row per event; columns in the module docstring).

    Parameters
    ----------
    path : str or pathlib.Path
        CSV (``#`` comment lines above the header), Parquet or Excel file; units in the header
        (``diameter [mm]``, ``wheel_load [kN]``, ``frequency [Hz]``, ...).
    errors : {"raise", "collect"}
        ``"raise"``: one :class:`~workbench.errors.DataError` listing every problem of the file.  ``"collect"``:
        the valid rows and the rejected ones (a problem of the header, such as an unknown unit, still raises).
    sep : str
        CSV column separator: ``","`` (default), ``";"``, ``"\\t"`` or ``"|"``.
    decimal : str
        CSV decimal mark: ``"."`` (default) or ``","`` (with ``sep=";"``, as European spreadsheets export).

    Returns
    -------
    xarray.Dataset or LoadResult
        Over dim ``event`` (the ids): ``diameter`` [m], ``wheel_load`` [N], ``frequency`` [Hz] and the optional
        columns (``speed`` [m/s], ``time``, ``mode`` as canonical labels, ...); coord ``row`` (row in the file);
        attrs ``source``, ``sha256``, ``comment`` and ``synthetic`` (1 if the header comments say SYNTHETIC).
        With ``errors="collect"`` a :class:`~workbench.io.LoadResult` ``(data, rejected)``.
    """
    return _dataset(path, EVENT_COLUMNS, "event", errors, sep, decimal)


def load_wheel_loads(path, errors: str = "raise", *, sep: str = ",", decimal: str = "."):
    """Read a sample of measured wheel loads (columns ``wagon``, ``wheel_load [kN]``, optional ``position``).

    Parameters
    ----------
    path : str or pathlib.Path
        CSV, Parquet or Excel file with units in the header.
    errors : {"raise", "collect"}
        As for :func:`load_events`.
    sep : str
        CSV column separator: ``","`` (default), ``";"``, ``"\\t"`` or ``"|"``.
    decimal : str
        CSV decimal mark: ``"."`` (default) or ``","`` (with ``sep=";"``, as European spreadsheets export).

    Returns
    -------
    xarray.Dataset or LoadResult
        Over dim ``wagon``: ``wheel_load`` [N] (and ``position``); attrs as :func:`load_events`.  With
        ``errors="collect"`` a :class:`~workbench.io.LoadResult`.
    """
    return _dataset(path, WHEEL_LOAD_COLUMNS, "wagon", errors, sep, decimal)
