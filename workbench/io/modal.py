"""Modal tests and wheel modal models.

``load_modal_test`` reads a modal-test table like the paper's Table 2 (columns ``mode``,
``frequency_measured [Hz]``, optional ``frequency_fe [Hz]``, ``damping_ratio [-|%|1e-4]``), or the normal modes of
a UFF type 55 file.  ``load_wheel_modes`` reads a wheel modal model (the input of Eqs. 1-3)::

    mode, n, family, frequency [Hz], damping_ratio [-], modal_mass [kg], psi1 [-], psi2 [-], psi3 [-]

Normalisation of a wheel modal model (the convention of ``workbench.physics.wheel``): psi_j is the dimensionless
contact-point amplitude of the mode in direction j (1 longitudinal = wheel circumferential, 2 lateral = axial,
3 vertical = radial) for a mode scaled to modal mass ``modal_mass``, so that a stationary n = 0 mode contributes
``psi_i psi_j / (modal_mass (w^2 - omega^2 + 2 i zeta omega w))`` to the receptance.  Only the products
psi_i psi_j / modal_mass are physical.  For n > 0 a row is one doublet: psi2 and psi3 belong to the cosine
partner (antinode at the contact), psi1 to the sine partner, as Eqs. 1-3 assume.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from ..errors import DataError, Problem
from ..labels import FAMILIES, canonical_label, parse_mode_label
from ..ranges import RANGES
from ._table import Column, as_dataset_vars, check_errors_mode, file_attrs, finish, parse_table, read_raw
from .csv_safe import write_csv
from .events import _mode_rule

__all__ = ["load_modal_test", "load_wheel_modes", "write_wheel_modes", "MODAL_TEST_COLUMNS", "WHEEL_MODE_COLUMNS"]

#: the mode label column: unique by canonical label (``(2,c)`` and ``(2,C)`` are the same mode)
MODE_COLUMN = Column("mode", "str", required=True, unique=True, long_name="mode label", check=_mode_rule,
                     canonical=canonical_label)

_F_MAX = RANGES["frequency"].high
#: the coordinates the modal loaders add (a column of such a name would be overwritten)
MODAL_TEST_RESERVED = ("row", "n", "family", "m")
WHEEL_MODE_RESERVED = ("row", "m", "direction", "psi")

# a modal test may hold undamped modes (an FE's normal modes have zero damping): 0 <= damping <= 1
MODAL_TEST_COLUMNS = [
    MODE_COLUMN,
    Column("frequency_measured", "float", "frequency", required=True, low=0.0, low_open=True, high=_F_MAX,
           long_name="measured natural frequency", aliases=("frequency",)),
    Column("frequency_fe", "float", "frequency", low=0.0, low_open=True, high=_F_MAX,
           long_name="natural frequency of the FE model"),
    Column("damping_ratio", "float", "ratio", low=0.0, high=1.0, long_name="modal damping ratio",
           unit_required=True),
]


def _family_rule(text: str) -> str | None:
    return None if text in FAMILIES else f"family must be one of {', '.join(FAMILIES)}"


WHEEL_MODE_COLUMNS = [
    MODE_COLUMN,
    Column("n", "int", required=True, low=0, high=50, long_name="nodal diameters"),
    Column("family", "str", required=True, long_name="mode family", check=_family_rule),
    Column("frequency", "float", "frequency", required=True, low=0.0, low_open=True, high=_F_MAX,
           long_name="natural frequency of the stationary wheel"),
    # the model's damping must be > 0 (zero damping makes the mobility infinite at resonance): workbench.ranges
    Column("damping_ratio", "float", "ratio", required=True, low=RANGES["damping_ratio"].low,
           high=RANGES["damping_ratio"].high, long_name="modal damping ratio", unit_required=True),
    Column("modal_mass", "float", "mass", required=True, low=0.0, low_open=True, high=RANGES["modal_mass"].high,
           long_name="modal mass"),
    *(Column(f"psi{j}", "float", "ratio", required=True, low=RANGES["psi"].low, high=RANGES["psi"].high,
             long_name=f"contact-point amplitude, {what}")
      for j, what in ((1, "longitudinal (sine partner)"), (2, "lateral (cosine partner)"),
                      (3, "vertical (cosine partner)"))),
    Column("frequency_fe", "float", "frequency", low=0.0, low_open=True, high=_F_MAX,
           long_name="natural frequency of the FE model"),
    Column("frequency_source", "str", long_name="where the frequency comes from"),
    Column("damping_rule", "str", long_name="damping rule applied (paper Sec. 4.2)"),
    Column("ambiguous", "str", long_name="mode identification ambiguous (FE classification)"),
]
_OPTIONAL_OUT = {"frequency_fe": "frequency_fe [Hz]", "frequency_source": "frequency_source",
                 "damping_rule": "damping_rule", "ambiguous": "ambiguous"}


def _label_coords(labels) -> dict:
    parsed = [parse_mode_label(s) for s in labels]
    return {"n": ("mode", np.array([p.n for p in parsed], dtype=int), {"long_name": "nodal diameters"}),
            "family": ("mode", np.array([p.family for p in parsed], dtype=str), {"long_name": "mode family"}),
            "m": ("mode", np.array([p.m for p in parsed], dtype=int),
                  {"long_name": "nodal circles (axial modes; -1 otherwise)"})}


def load_modal_test(path, errors: str = "raise", *, sep: str = ",", decimal: str = "."):
    """Read a modal test like the paper's Table 2, or the normal modes of a UFF type 55 file.

    Parameters
    ----------
    path : str or pathlib.Path
        CSV/Parquet/Excel with columns ``mode``, ``frequency_measured [Hz]``, optional ``frequency_fe [Hz]`` and
        ``damping_ratio [-|%|1e-4]`` (the unit is required: damping is written in several scales); a
        ``.uff``/``.unv`` file is read by :func:`~workbench.io.read_uff_normal_modes` instead.
    errors : {"raise", "collect"}
        As for :func:`~workbench.io.load_events` (a UFF file has no rejected rows: it loads or raises).
    sep : str
        CSV column separator: ``","`` (default), ``";"``, ``"\\t"`` or ``"|"``.
    decimal : str
        CSV decimal mark: ``"."`` (default) or ``","`` (with ``sep=";"``, as European spreadsheets export).

    Returns
    -------
    xarray.Dataset or LoadResult
        Over ``mode`` (canonical labels, unique): ``frequency_measured`` [Hz], ``frequency_fe`` [Hz],
        ``damping_ratio`` [1]; coords ``n``, ``family``, ``m`` parsed from the label and ``row``.  With
        ``errors="collect"`` a :class:`~workbench.io.LoadResult`.
    """
    path = Path(path)
    if path.suffix.lower() in (".uff", ".unv"):
        check_errors_mode(errors)
        from .receptance import read_uff_normal_modes
        return finish(read_uff_normal_modes(path), [], errors)
    raw = read_raw(path, sep=sep, decimal=decimal)
    frame, meta, problems = parse_table(raw, MODAL_TEST_COLUMNS, errors=errors, reserved=MODAL_TEST_RESERVED)
    labels = list(frame["mode"])
    ds = xr.Dataset(as_dataset_vars(frame, meta, "mode", skip=("mode",)), coords={"mode": ("mode", labels)})
    ds = ds.assign_coords(_label_coords(labels))
    ds.coords["row"] = ("mode", frame.index.to_numpy(), {"long_name": "row number in the source file"})
    ds.attrs.update(file_attrs(path, raw.comments))
    return finish(ds, problems, errors)


def load_wheel_modes(path, errors: str = "raise"):
    """Read a wheel modal model, the input of Eqs. 1-3 (schema and normalisation in the module docstring).

    Parameters
    ----------
    path : str or pathlib.Path
        CSV/Parquet/Excel with columns ``mode, n, family, frequency [Hz], damping_ratio [-], modal_mass [kg],
        psi1, psi2, psi3`` (optional ``frequency_fe [Hz]``, ``frequency_source``, ``damping_rule``,
        ``ambiguous``).  The label must agree with ``n`` and ``family``.
    errors : {"raise", "collect"}
        As for :func:`~workbench.io.load_events`.

    Returns
    -------
    xarray.Dataset or LoadResult
        Over ``mode`` (canonical labels) and ``direction`` (1, 2, 3): ``frequency`` [Hz], ``damping_ratio`` [1],
        ``modal_mass`` [kg], ``psi`` (mode x direction) [1]; coords ``n``, ``family``, ``m``, ``row``.  With
        ``errors="collect"`` a :class:`~workbench.io.LoadResult`.
    """
    path = Path(path)
    raw = read_raw(path)
    frame, meta, problems = parse_table(raw, WHEEL_MODE_COLUMNS, errors=errors, reserved=WHEEL_MODE_RESERVED)
    mismatch = []
    lowest = RANGES["effective_mass"]
    for row, label, n, family, mass, *psi in zip(frame.index, frame["mode"], frame["n"], frame["family"],
                                                 frame["modal_mass"], frame["psi1"], frame["psi2"], frame["psi3"]):
        parsed = parse_mode_label(label)
        if parsed.n != n or parsed.family != family:
            mismatch.append(Problem(str(path), int(row), "mode", label,
                                    f"label disagrees with n={n}, family={family}"))
        tiny = [(j, mass / p**2) for j, p in enumerate(psi, start=1) if p != 0 and mass / p**2 < lowest.low]
        if tiny:
            j, effective = tiny[0]
            mismatch.append(Problem(str(path), int(row), f"psi{j}", psi[j - 1],
                                    f"effective mass modal_mass / psi{j}^2 = {effective:g} kg: {lowest.rule()} "
                                    f"({lowest.why})"))
    if mismatch and errors == "raise":
        raise DataError(mismatch)
    frame = frame.drop(index=sorted({p.row for p in mismatch}))
    problems = sorted(problems + mismatch, key=lambda p: p.row)
    labels = list(frame["mode"])
    psi = np.column_stack([frame[f"psi{j}"].to_numpy(float) for j in (1, 2, 3)])
    data = as_dataset_vars(frame, meta, "mode", skip=("mode", "n", "family", "psi1", "psi2", "psi3"))
    data["psi"] = (("mode", "direction"), psi, {"units": "1", "long_name": "contact-point mode-shape amplitude"})
    ds = xr.Dataset(data, coords={"mode": ("mode", labels),
                                  "direction": ("direction", np.array([1, 2, 3]),
                                                {"long_name": "contact direction: 1 longitudinal, 2 lateral, "
                                                              "3 vertical"})})
    ds = ds.assign_coords(_label_coords(labels))
    ds.coords["row"] = ("mode", frame.index.to_numpy(), {"long_name": "row number in the source file"})
    ds.attrs.update(file_attrs(path, raw.comments))
    ds.attrs["normalisation"] = ("psi_i psi_j / modal_mass is the modal constant; n>0 rows are doublets: psi2, "
                                 "psi3 of the cosine partner, psi1 of the sine partner at the contact")
    return finish(ds, problems, errors)


def write_wheel_modes(ds: xr.Dataset, path, comment: str = "") -> Path:
    """Write a wheel modal model in the :func:`load_wheel_modes` CSV schema (its round trip).

    Parameters
    ----------
    ds : xarray.Dataset
        A wheel modal model as :func:`load_wheel_modes` returns it (SI units).
    path : str or pathlib.Path
        The CSV file to write (overwritten).
    comment : str
        Written above the header as ``#`` lines (say SYNTHETIC here for synthetic models).  Text cells are
        escaped against spreadsheet formula injection (:func:`workbench.io.csv_safe.write_csv`).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    import pandas as pd
    path = Path(path)
    frame = pd.DataFrame({
        "mode": ds["mode"].values, "n": ds["n"].values, "family": ds["family"].values,
        "frequency [Hz]": ds["frequency"].values, "damping_ratio [-]": ds["damping_ratio"].values,
        "modal_mass [kg]": ds["modal_mass"].values,
        **{f"psi{j} [-]": ds["psi"].sel(direction=j).values for j in (1, 2, 3)},
        **{header: ds[name].values for name, header in _OPTIONAL_OUT.items() if name in ds.variables}})
    return write_csv(frame, path, comment=comment, float_format="%.10g")
