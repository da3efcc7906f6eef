"""The FE side of the second-generation wheel modal model: the wheelset FE at the contact, in one call.

``fe_modal_model`` = wheelset FE (``wheelset``: axle + both wheels, the (0,C) torsion with its modal mass from the
FE shape) -> modal model of the contact (``wheelset.contact_modes``) -> shape evidence (``families``) -> the Table 2
assignment (rule "label" or "receptance") -> the "unobserved" modes (strong contact participation, not reported by
the modal test) and what to do with them -> psi and modal mass across the tread (``tread``), all in one Dataset.

Unobserved modes (``unobserved``):

* "include": kept as they are (the FE says they exist; the modal test did not report them);
* "downweight": kept with their residue ``psi_i psi_j / m`` multiplied by ``unobserved_weight`` (modal mass divided
  by it), a hedge between the two views;
* "exclude": dropped.

The option, the weight, the rule, the threshold and the list of unobserved modes are recorded in the attrs.  A Table
2 mode assigned to a FE mode whose classifier label differs (rule "receptance": e.g. the measured (2,R) is the FE's
"(2,R)#2") takes the measured label and the two FE modes swap labels; coord ``fe_label`` keeps the classifier's.
Damping is NaN: the paper's rules (Table 2 / Eq. 12) are applied by the modal model that uses this Dataset
(``workbench.wheel_model``), as are the measured frequencies.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import xarray as xr

from ..errors import ModelError
from .families import PROMINENCE_DB, mode_families, table2_assignment, unobserved_modes
from .tread import DEFAULT_OFFSETS, modes_at_offset, tread_modes
from .wheelset import WHEELSET_ELEMENT_SIZE, WheelsetGeometry, contact_modes, torsion_mode, wheelset_modal_model

__all__ = ["UNOBSERVED_OPTIONS", "FEModalEvidence", "fe_modal_evidence", "fe_modal_model", "modal_model_at_offset"]

UNOBSERVED_OPTIONS = ("include", "downweight", "exclude")


@dataclass(frozen=True)
class FEModalEvidence:
    """The modal model of ``fe_modal_model`` with the shape evidence it was decided on.

    Attributes
    ----------
    model : xarray.Dataset
        The ``fe_modal_model`` Dataset.
    families : pandas.DataFrame
        ``families.mode_families`` of every contact mode (index: the classifier's labels, coord ``fe_label`` of
        ``model``).
    assignment : pandas.DataFrame
        ``families.table2_assignment`` (index: measured label; ``fe_mode`` a classifier label).
    unobserved : pandas.DataFrame
        ``families.unobserved_modes`` (index: classifier labels).
    """

    model: xr.Dataset
    families: pd.DataFrame = field(repr=False)
    assignment: pd.DataFrame = field(repr=False)
    unobserved: pd.DataFrame = field(repr=False)


def fe_modal_model(geometry: WheelsetGeometry | None = None, material=None, *, support=None, n_max: int = 10,
                   f_max: float = 6.5e3, refine: int = 1, element_size: float = WHEELSET_ELEMENT_SIZE,
                   rule: str = "label", fe_frequencies=None, unobserved: str = "include",
                   unobserved_weight: float = 0.5,
                   modal_test=None, prominence_db: float = PROMINENCE_DB, zeta: float = 1e-3,
                   offsets=DEFAULT_OFFSETS, merge_split: float = 2e-3) -> xr.Dataset:
    """The wheelset FE's modal model of the contact with the Table 2 assignment, unobserved modes and tread shapes.

    Parameters
    ----------
    geometry : WheelsetGeometry, optional
        Default ``WheelsetGeometry()``.
    material : Material, optional
        Default the paper's steel.
    support : Support, optional
        Default free-free.
    n_max, f_max, refine, element_size
        FE settings (``wheelset.wheelset_modal_model``; f_max [Hz], element_size [m]).
    rule : {"label", "receptance", "given"}
        Table 2 assignment rule (``families.table2_assignment``).
    fe_frequencies : Mapping[str, float], optional
        For rule "given": measured label -> FE frequency [Hz] of its mode (e.g. ``WheelsetUpdate.table["fe_final"]``
        of the updating that produced ``geometry``: its shape-tracked identification).
    unobserved : {"include", "downweight", "exclude"}
        What to do with the unobserved modes (module docstring).
    unobserved_weight : float
        Residue factor [1] of "downweight", in (0, 1].
    modal_test : xarray.Dataset, optional
        Table 2 (``workbench.paper.modal_test()`` by default).
    prominence_db : float
        Prominence [dB] that makes a mode a clear peak of a tread point receptance.
    zeta : float
        Damping ratio [1] of the prominence computation.
    offsets : array_like
        Lateral contact positions [m] from the back of the flange for the tread shapes.
    merge_split : float
        Relative split below which a symmetric/antisymmetric pair is one wheel mode (``contact_modes``).

    Returns
    -------
    xarray.Dataset
        Over ``mode``: frequency [Hz] (FE), damping_ratio (NaN), modal_mass [kg], psi (mode, direction) at the
        reference contact, energy_share, ambiguous; coords n, family, m, symmetry, ``fe_label``, ``table2`` (the
        measured label assigned, "" if none), ``unobserved`` (bool), ``axle_share``; ``psi_tread`` (mode, offset,
        direction) and ``modal_mass_tread`` (mode, offset) with coords ``offset`` [m] and ``contact_r_tread`` [m];
        attrs of the wheelset model plus ``table2_rule``, ``unobserved_option``, ``unobserved_weight``,
        ``unobserved_modes``, ``unobserved_rule``, ``mode_0C_frequency_fe`` [Hz], ``mode_0C_modal_mass_fe`` [kg].
    """
    return fe_modal_evidence(geometry, material, support=support, n_max=n_max, f_max=f_max, refine=refine,
                             element_size=element_size, rule=rule, fe_frequencies=fe_frequencies,
                             unobserved=unobserved, unobserved_weight=unobserved_weight, modal_test=modal_test,
                             prominence_db=prominence_db, zeta=zeta, offsets=offsets, merge_split=merge_split).model


def fe_modal_evidence(geometry: WheelsetGeometry | None = None, material=None, *, support=None, n_max: int = 10,
                      f_max: float = 6.5e3, refine: int = 1, element_size: float = WHEELSET_ELEMENT_SIZE,
                      rule: str = "label", fe_frequencies=None, unobserved: str = "include",
                      unobserved_weight: float = 0.5,
                      modal_test=None, prominence_db: float = PROMINENCE_DB, zeta: float = 1e-3,
                      offsets=DEFAULT_OFFSETS, merge_split: float = 2e-3) -> FEModalEvidence:
    """The modal model of ``fe_modal_model`` together with its shape evidence (families, assignment, unobserved).

    Parameters
    ----------
    geometry : WheelsetGeometry, optional
        Default ``WheelsetGeometry()``.
    material : Material, optional
        Default the paper's steel.
    support : Support, optional
        Default free-free.
    n_max, f_max, refine, element_size
        FE settings (``wheelset.wheelset_modal_model``; f_max [Hz], element_size [m]).
    rule : {"label", "receptance", "given"}
        Table 2 assignment rule (``families.table2_assignment``).
    fe_frequencies : Mapping[str, float], optional
        For rule "given": measured label -> FE frequency [Hz] of its mode (e.g. ``WheelsetUpdate.table["fe_final"]``
        of the updating that produced ``geometry``: its shape-tracked identification).
    unobserved : {"include", "downweight", "exclude"}
        What to do with the unobserved modes (module docstring).
    unobserved_weight : float
        Residue factor [1] of "downweight", in (0, 1].
    modal_test : xarray.Dataset, optional
        Table 2 (``workbench.paper.modal_test()`` by default).
    prominence_db : float
        Prominence [dB] that makes a mode a clear peak of a tread point receptance.
    zeta : float
        Damping ratio [1] of the prominence computation.
    offsets : array_like
        Lateral contact positions [m] from the back of the flange for the tread shapes.
    merge_split : float
        Relative split below which a symmetric/antisymmetric pair is one wheel mode (``contact_modes``).

    Returns
    -------
    FEModalEvidence
        ``families``, ``assignment``, ``unobserved`` (the tables the model was decided on) and ``model``, an
        xarray.Dataset over ``mode``: frequency [Hz] (FE), damping_ratio (NaN), modal_mass [kg], psi (mode,
        direction) at the reference contact, energy_share, ambiguous; coords n, family, m, symmetry, ``fe_label``,
        ``table2`` (the measured label assigned, "" if none), ``unobserved`` (bool), ``axle_share``; ``psi_tread``
        (mode, offset, direction) and ``modal_mass_tread`` (mode, offset) with coords ``offset`` [m] and
        ``contact_r_tread`` [m]; attrs of the wheelset model plus ``table2_rule``, ``unobserved_option``,
        ``unobserved_weight``, ``unobserved_modes``, ``unobserved_rule``, ``mode_0C_frequency_fe`` [Hz],
        ``mode_0C_modal_mass_fe`` [kg].
    """
    if unobserved not in UNOBSERVED_OPTIONS:
        raise ModelError("unobserved", f"one of {UNOBSERVED_OPTIONS}, got {unobserved!r}")
    if not 0 < unobserved_weight <= 1:
        raise ModelError("unobserved_weight", f"must be in (0, 1], got {unobserved_weight!r}")
    if modal_test is None:
        from .. import paper
        modal_test = paper.modal_test()
    g = geometry or WheelsetGeometry()
    ws, sol = wheelset_modal_model(g, n_max, f_max, refine, material, support, element_size, return_solution=True)
    cm = contact_modes(ws, merge_split=merge_split)
    fam = mode_families(cm, sol, g.wheel, zeta=zeta)
    measured = modal_test.frequency_measured.to_series()
    assign = table2_assignment(fam, measured, rule, fe_frequencies)
    un = unobserved_modes(fam, assign, prominence_db)
    tread = tread_modes(cm, sol, offsets)
    labels = [str(x) for x in cm.mode.values]
    new = list(labels)
    for meas, row in assign.iterrows():  # the assigned FE mode takes the measured label (swap)
        fe = row["fe_mode"]
        if fe and fe != meas:
            i = labels.index(fe)
            if meas in new:
                new[new.index(meas)] = fe
            new[i] = meas
    table2 = {row["fe_mode"]: meas for meas, row in assign.iterrows() if row["fe_mode"]}
    out = cm.assign_coords(fe_label=("mode", labels), table2=("mode", [table2.get(k, "") for k in labels]),
                           unobserved=("mode", [k in un.index for k in labels]))
    out = out.assign(psi_tread=(("mode", "offset", "direction"), tread.psi.transpose("mode", "offset",
                                                                                     "direction").values,
                                tread.psi.attrs),
                     modal_mass_tread=(("mode", "offset"), tread.modal_mass.transpose("mode", "offset").values,
                                       tread.modal_mass.attrs))
    out = out.assign_coords(offset=tread.offset, contact_r_tread=("offset", tread.contact_r.values,
                                                                  tread.contact_r.attrs))
    out = out.assign_coords(mode=new)
    if unobserved == "downweight":
        w = np.where(out.unobserved.values, unobserved_weight, 1.0)
        out["modal_mass"] = out.modal_mass / xr.DataArray(w, dims="mode")
        out["modal_mass_tread"] = out.modal_mass_tread / xr.DataArray(w, dims="mode")
    elif unobserved == "exclude":
        out = out.isel(mode=np.nonzero(~out.unobserved.values)[0])
    tm = torsion_mode(ws)
    out.attrs.update(
        table2_rule=rule, unobserved_option=unobserved, unobserved_weight=float(unobserved_weight),
        unobserved_modes=", ".join(un.index), unobserved_rule=(
            f"n >= 2, not assigned to Table 2, prominence >= {prominence_db:g} dB in a point receptance at the "
            f"contact (zeta = {zeta:g} for every mode; workbench.wheelfe.families)"),
        mode_0C_frequency_fe=float(tm.frequency), mode_0C_modal_mass_fe=float(tm.modal_mass),
        reference_offset=float(tread.attrs["reference_offset"]),
        title="wheel modal model of the contact from the wheelset FE (workbench.wheelfe.wheelset_model)")
    return FEModalEvidence(model=out, families=fam, assignment=assign, unobserved=un)


def modal_model_at_offset(ds: xr.Dataset, offset: float) -> xr.Dataset:
    """The modal model of ``fe_modal_model`` at another lateral contact position.

    Parameters
    ----------
    ds : xarray.Dataset
        ``fe_modal_model`` output (variables psi_tread, modal_mass_tread).
    offset : float
        Lateral position [m] from the back of the flange, inside ``ds.offset``.

    Returns
    -------
    xarray.Dataset
        Same modes and coords with psi and modal_mass at that position (``tread.modes_at_offset``), attrs
        ``contact_offset`` and ``contact_r`` [m].
    """
    tread = xr.Dataset(dict(psi=ds.psi_tread, modal_mass=ds.modal_mass_tread, frequency=ds.frequency,
                            damping_ratio=ds.damping_ratio),
                       coords=dict(contact_r=ds.contact_r_tread))
    at = modes_at_offset(tread, offset)
    out = ds.drop_vars(["psi_tread", "modal_mass_tread"]).drop_dims("offset")
    out["psi"] = (("mode", "direction"), at.psi.values, ds.psi.attrs)
    out["modal_mass"] = ("mode", at.modal_mass.values, ds.modal_mass.attrs)
    out.attrs.update(contact_offset=float(offset), contact_r=float(at.attrs["contact_r"]))
    return out
