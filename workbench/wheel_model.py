"""The default wheel modal model of wheel type A (916 mm), built by the project's own axisymmetric FE.

Two FE models (``fe=``, ``FE_MODELS``; the default ``DEFAULT_FE`` = ``"wheel"``, the clamped wheel: the switch to
the wheelset was evaluated and not adopted yet, docs/wheelset_default_evaluation.md):

* ``"wheelset"``: the second-generation model, the axisymmetric FE of the whole wheelset (axle + both wheels,
  free-free; ``workbench.wheelfe.wheelset_model.fe_modal_model``) with the updated geometry and Young's modulus of
  ``data/wheel/wheelset_update.json`` (:func:`default_update`).  The Table 2 modes are the FE modes the updating
  identified (its receptance rule at the start, tracked by MAC of the shapes: rule "given" of
  ``wheelfe.families.table2_assignment``); the measured frequency is used for them as below, the damping follows the
  same Sec. 4.2 rules.  The (0,C) torsion is the FE's own mode (antisymmetric n = 0: the wheels in anti-phase on the
  axle): its frequency is the measured 111.3 Hz like every matched mode (the FE's is in the attrs,
  ``mode_0C_fe_frequency``), its modal mass at the contact comes from the FE shape (``mode_0C_mass``; the axle's
  inertia included, so it lies between ``2 J / R^2`` and ``(2 J + J_axle) / R^2``).  The FE modes with a clear
  contact peak that Table 2 does not report ("unobserved", ``wheelfe.families.unobserved_modes``) are included,
  down-weighted or excluded (``unobserved=``; recorded in the attrs).  The diameter sweep is the wheelset's
  (``wheelfe.wheelset_sweep.cached_wheelset_sweep``, (0,C) a FE mode like the others).
* ``"wheel"``: the first-generation model, the single wheel clamped at the bore (below).

Clamped wheel: :func:`build_wheel_modes` with ``fe="wheel"`` = FE solve (``workbench.wheelfe``, n = 0..10, modes to
6.5 kHz, clamped at the bore, the contact point 105 mm from the back of flange) + the paper's rules (Sec. 4.2):
measured damping of Table 2 for n >= 2 (matched by label), Eq. 12 for n = 0 and 1, (1,R) damping 1, (0,0) at the
first radial FRF peak, and the (0,C) wheelset-torsion mode. These rules are what this module adds to the FE; the FE
itself (also of a user's drawn cross-section, ``workbench.wheelfe.outline``) is ``workbench.wheelfe``'s.

Frequencies (``frequencies=``):

* ``"measured"`` (default): the measured frequency of Table 2 where an FE mode is matched to a Table 2 mode by
  its label, the FE frequency otherwise.  Our FE is further from Table 2 than the paper's own FE (the wheel FE
  report, ``workbench wheel-report``, gives the errors), and the squeal frequencies of a campaign follow the real
  wheel, so the measured frequency is the better input.
* ``"fe"``: the FE frequency of every mode (what the paper did with its own FE).
* Caveat of ``"measured"``: measured frequencies on FE shapes can bring two waves of different modes closer
  together than the FE puts them, which can change the direction map of the rotating wheel; ``"paper_fe"`` is the
  check.  Substitution is by label, ambiguous labels included (the ``ambiguous`` column says which).
* ``"paper_fe"``: the paper's FE frequency of Table 2 where matched (reproduces the paper's inputs as closely as
  its published tables allow: used to check the model equations against the paper's numbers).

(0,C): the measured (0,C) mode of Table 2 is the wheelset's torsion (the two wheels in anti-phase on the axle),
which a wheel clamped at its bore cannot give (the clamped FE (0,C) lies far above it; its frequency is recorded in
the attrs, ``mode_0C_clamped_fe_frequency``).  It is replaced by a single-degree-of-freedom torsion mode: the
frequency and damping of ``data/paper/wheel.toml`` ``[special_modes]`` (Table 2), psi1 = 1 and modal mass
``2 J / R^2`` at the contact radius R, with J the wheel's polar inertia from the FE mesh.  Assumptions: the two
wheels rotate in anti-phase about a node at mid-axle, the axle's own polar inertia is neglected (it would add
about J_axle/3 per side), and only the tread point of the modelled wheel is observed.  The value is exposed
(``mode_0C_mass``) so its influence can be studied: the (0,C) loop gain goes as 1/m, so the mass decides where
(0,C) takes over in the stability chart.

A user's drawing: ``build_wheel_modes(outline="section.csv", contact=(r, z))`` meshes the cross-section outline
(``workbench.wheelfe.outline.outline_fe_model``: ``workbench.io.load_outline``, gmsh) instead of the parametric
geometry and applies the same rules.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import pandas as pd
import xarray as xr

from . import datasets, paper
from .errors import ModelError
from .io import load_modal_test
from .physics.wheel import with_paper_rules
from .wheelfe import WheelGeometry, wheel_modal_model
from .wheelfe.outline import DEFAULT_OUTLINE_ELEMENT_SIZE, outline_fe_model
from .wheelfe.sweep import D_MAX, D_MIN, cached_sweep
from .wheelfe.sweep import dfdD_table as fe_dfdD_table
from .wheelfe.wheelset import WheelsetGeometry
from .wheelfe.wheelset_model import UNOBSERVED_OPTIONS, fe_modal_model
from .wheelfe.wheelset_sweep import cached_wheelset_sweep
from .wheelfe.wheelset_update import WheelsetUpdate, load_update

__all__ = ["build_wheel_modes", "wheel_modes_at", "SweepModes", "sweep_modes", "dfdD_table", "comment_for",
           "resolve_modal_test", "default_update", "default_sweep", "tread_amplitudes", "FREQUENCY_SOURCES",
           "FE_MODELS", "DEFAULT_FE", "DEFAULT_UNOBSERVED", "TORSION_FREQUENCY", "DEFAULT_PATH", "MODAL_TEST",
           "WHEELSET_UPDATE"]

DEFAULT_PATH = datasets.path("wheel/wheel_modes_type_A_916mm.csv")   # shipped data, hash-checked
MODAL_TEST = datasets.path("paper/modal_test_type_A.csv")
WHEELSET_UPDATE = datasets.path("wheel/wheelset_update.json")   # the updated wheelset geometry (shipped)
FREQUENCY_SOURCES = ("measured", "fe", "paper_fe")
#: The FE behind the modal model: the updated wheelset (default) or the first-generation clamped wheel.
FE_MODELS = ("wheelset", "wheel")
DEFAULT_FE = "wheel"
#: What the default model does with the FE modes the modal test did not report (``wheelset_model``).
DEFAULT_UNOBSERVED = "include"
#: The (0,C) wheelset torsion [Hz] (Table 2 measured; data/paper/wheel.toml [special_modes]).
TORSION_FREQUENCY = float(paper.get("wheel.special_modes.mode_0C_frequency"))
_FIRST_RADIAL_PEAK = float(paper.get("wheel.special_modes.mode_00_frequency"))   # Hz, (0,0) of Sec. 4.2


def resolve_modal_test(modal_test=None) -> xr.Dataset:
    """The modal test (Table 2 by default) as a Dataset.

    Parameters
    ----------
    modal_test : str, Path or xarray.Dataset, optional
        A modal-test file (``load_modal_test``) or its Dataset; None: the paper's Table 2
        (:func:`workbench.paper.modal_test`).

    Returns
    -------
    xarray.Dataset
        The ``load_modal_test`` Dataset.
    """
    if isinstance(modal_test, xr.Dataset):
        return modal_test
    return paper.modal_test() if modal_test is None else load_modal_test(modal_test)


@functools.lru_cache(maxsize=1)
def _shipped_update() -> WheelsetUpdate:
    return load_update(WHEELSET_UPDATE)


def default_update(update=None) -> WheelsetUpdate:
    """The wheelset updating result behind the default modal model (``data/wheel/wheelset_update.json``).

    Parameters
    ----------
    update : str, Path or WheelsetUpdate, optional
        Another updating result (``wheelfe.wheelset_update.save_update`` JSON or the object); None: the shipped one.

    Returns
    -------
    WheelsetUpdate
        Its geometry, material and per-mode table (``fe_final``: the FE frequency of each Table 2 mode).
    """
    if update is None:
        return _shipped_update()
    return update if isinstance(update, WheelsetUpdate) else load_update(update)


def _resolve_fe(fe, geometry, outline) -> str:
    if fe is None:
        wheel_only = outline is not None or (geometry is not None and not isinstance(geometry, WheelsetGeometry))
        fe = "wheel" if wheel_only else DEFAULT_FE
    if fe not in FE_MODELS:
        raise ModelError("fe", f"one of {FE_MODELS}, got {fe!r}")
    if fe == "wheelset" and outline is not None:
        raise ModelError("outline", "a drawn outline is meshed as the clamped wheel: use fe='wheel'")
    return fe


def _used_frequencies(test, frequencies: str, keys, matched, f_fe, fe_source: str, how: str = ""):
    """The frequency [Hz] of each FE mode by the ``frequencies`` rule (module doc): Table 2's (``keys``: its mode
    labels) where ``matched``, else the FE's; and the source text of each."""
    if frequencies == "fe":
        return f_fe.copy(), [fe_source] * len(keys)
    column = "frequency_measured" if frequencies == "measured" else "frequency_fe"
    f_used = np.array([float(test[column].sel(mode=k)) if ok else f for k, ok, f in zip(keys, matched, f_fe)])
    what = "Table 2 measured" if frequencies == "measured" else "Table 2 paper FE"
    return f_used, [f"{what}{how}" if ok else fe_source for ok in matched]


def build_wheel_modes(frequencies: str = "measured", mode_0C_mass: float | None = None, modal_test=None,
                      refine: int = 1, geometry=None, outline=None, contact=None,
                      element_size: float = DEFAULT_OUTLINE_ELEMENT_SIZE, rim_radius: float | None = None,
                      web_line=None, fe: str | None = None, unobserved: str = DEFAULT_UNOBSERVED,
                      update=None) -> xr.Dataset:
    """The wheel modal model of wheel type A from the FE and the paper's rules (module doc).

    ``fe="wheelset"``: the updated wheelset FE (``default_update()``; module doc).  ``fe="wheel"`` (the default,
    ``DEFAULT_FE``; docs/wheelset_default_evaluation.md says why the wheelset is not yet the default): the
    first-generation clamped wheel, the parametric ``geometry`` (``WheelGeometry()``) on the mapped mesh
    (``refine``), or with ``outline`` the user's drawing (``workbench.wheelfe.outline.outline_fe_model``; its source
    and sha256 in the attrs, ``outline_source``, ``outline_sha256``); the same Sec. 4.2 rules follow.  ``fe=None``
    picks "wheel" when an outline or a ``WheelGeometry`` is given, else the default.

    Parameters
    ----------
    frequencies : str
        ``measured``, ``fe`` or ``paper_fe`` (module doc).
    mode_0C_mass : float, optional
        Modal mass [kg] of the (0,C) wheelset torsion; default: the wheelset FE's modal mass at the contact
        (``fe="wheelset"``) or ``2 J / R^2`` from the wheel mesh (``fe="wheel"``).
    modal_test : str, Path or xarray.Dataset, optional
        The modal test (default Table 2, :func:`resolve_modal_test`).
    refine : int
        Refinement of the FE mesh.
    geometry : WheelGeometry or WheelsetGeometry, optional
        ``fe="wheel"``: the parametric wheel (default ``WheelGeometry()``); ``fe="wheelset"``: a wheelset (default
        the updating's; the Table 2 assignment is then the receptance rule instead of the updating's tracked modes).
    outline : str, Path or xarray.Dataset, optional
        A cross-section outline (``workbench.io.load_outline``) to mesh instead (``fe="wheel"``).
    contact : tuple of float, optional
        With ``outline``: the contact point (r, z) [m] (required).
    element_size : float
        With ``outline``: gmsh element size [m].
    rim_radius : float, optional
        With ``outline``: radius [m] where the rim begins.
    web_line : array_like, optional
        With ``outline``: web centre polyline (K, 2) [r, z] in m.
    fe : {"wheelset", "wheel"}, optional
        The FE behind the model (``FE_MODELS``; None: see above).
    unobserved : {"include", "downweight", "exclude"}
        ``fe="wheelset"``: the FE modes the modal test did not report (``wheelfe.wheelset_model``).
    update : str, Path or WheelsetUpdate, optional
        ``fe="wheelset"``: the updating result (default ``data/wheel/wheelset_update.json``).

    Returns
    -------
    xarray.Dataset
        The ``load_wheel_modes`` schema plus ``frequency_fe`` [Hz], ``frequency_source``, ``damping_rule``,
        ``ambiguous``; attrs ``fe``, ``polar_inertia`` [kg m^2], ``contact_radius`` [m], ``mode_0C_mass`` [kg], ...
    """
    fe = _resolve_fe(fe, geometry, outline)
    if fe == "wheelset":
        return _wheelset_modes(frequencies, mode_0C_mass, modal_test, refine, geometry, unobserved, update)
    return _clamped_wheel_modes(frequencies, mode_0C_mass, modal_test, refine, geometry, outline, contact,
                                element_size, rim_radius, web_line)


def _wheelset_modes(frequencies, mode_0C_mass, modal_test, refine, geometry, unobserved, update) -> xr.Dataset:
    """The default modal model from the updated wheelset FE (module doc)."""
    if frequencies not in FREQUENCY_SOURCES:
        raise ModelError("frequencies", f"one of {FREQUENCY_SOURCES}, got {frequencies!r}")
    if unobserved not in UNOBSERVED_OPTIONS:
        raise ModelError("unobserved", f"one of {UNOBSERVED_OPTIONS}, got {unobserved!r}")
    if mode_0C_mass is not None and not float(mode_0C_mass) > 0:
        raise ModelError("mode_0C_mass", f"must be > 0 kg, got {mode_0C_mass!r}")
    upd = default_update(update)
    test = resolve_modal_test(modal_test)
    if geometry is None:
        g, rule, given = upd.geometry, "given", upd.table["fe_final"].to_dict()
    else:
        g, rule, given = geometry, "receptance", None
    fe = fe_modal_model(g, upd.material, refine=refine, rule=rule, fe_frequencies=given, unobserved=unobserved,
                        modal_test=test)
    labels = [str(x) for x in fe["mode"].values]
    table2 = [str(x) for x in fe["table2"].values]
    f_fe = fe["frequency"].values.astype(float)
    tlabels = [str(x) for x in test["mode"].values]
    matched = [t != "" and t in tlabels for t in table2]
    f_used, source = _used_frequencies(test, frequencies, table2, matched, f_fe, "FE (wheelset)",
                                       f" (matched by shape, rule {rule})")
    source = [f"Sec. 4.2: first radial FRF peak ({_FIRST_RADIAL_PEAK:g} Hz)" if lab == "(0,0)" else x
              for lab, x in zip(labels, source)]
    mass = fe["modal_mass"].values.astype(float).copy()
    if "(0,C)" not in labels:
        raise ModelError("geometry", "the wheelset FE has no (0,C) torsion mode")
    t = labels.index("(0,C)")
    mass_0C_fe = float(mass[t])
    if mode_0C_mass is not None:
        mass[t] = float(mode_0C_mass)
    source[t] = (source[t] + "; wheelset torsion") if frequencies != "fe" else "FE (wheelset torsion)"

    def col(values, attrs):
        return ("mode", np.asarray(values), attrs)

    ds = xr.Dataset(
        {"frequency": col(f_used, {"units": "Hz", "long_name": "natural frequency of the stationary wheelset"}),
         "frequency_fe": col(f_fe, {"units": "Hz", "long_name": "natural frequency of our FE model (updated "
                                                                "wheelset, free-free)"}),
         "frequency_source": col(source, {}),
         "damping_ratio": col(np.full(len(labels), np.nan), {"units": "1"}),
         "modal_mass": col(mass, {"units": "kg"}),
         "psi": (("mode", "direction"), fe["psi"].transpose("mode", "direction").values, {"units": "1"}),
         "ambiguous": col(fe["ambiguous"].values.astype(str), {}),
         "psi_tread": (("mode", "offset", "direction"),
                       fe["psi_tread"].transpose("mode", "offset", "direction").values, fe["psi_tread"].attrs),
         "modal_mass_tread": (("mode", "offset"), fe["modal_mass_tread"].transpose("mode", "offset").values,
                              fe["modal_mass_tread"].attrs)},
        coords={"mode": labels, "direction": [1, 2, 3], "n": ("mode", fe["n"].values.astype(int)),
                "offset": ("offset", fe["offset"].values, {"units": "m", "long_name": "lateral contact position "
                                                                                       "from the back of the flange"}),
                "family": ("mode", fe["family"].values.astype(str)), "m": ("mode", fe["m"].values.astype(int)),
                "fe_label": ("mode", fe["fe_label"].values.astype(str)),
                "table2": ("mode", np.asarray(table2)), "symmetry": ("mode", fe["symmetry"].values.astype(str)),
                "unobserved": ("mode", fe["unobserved"].values.astype(bool))})
    ds = with_paper_rules(ds, modal_test=test)
    ds["damping_ratio"].attrs.update(units="1", long_name="modal damping ratio (paper Sec. 4.2 rules)")
    ds = ds.reset_coords("damping_rule")
    ds = ds.sortby("frequency")
    a = fe.attrs
    if unobserved == "exclude":  # the rows are gone: the FE classifier's names of what was dropped
        unobserved_names = f"{a['unobserved_modes']} (FE classifier labels; excluded)"
    else:
        unobserved_names = "; ".join(str(k) for k, u in zip(ds["mode"].values, ds["unobserved"].values) if u)
    ds.attrs.update(
        title="wheel modal model of wheel type A (916 mm) from the workbench's updated wheelset FE",
        fe="wheelset", frequencies=frequencies, polar_inertia=float(a["polar_inertia"]),
        contact_radius=float(a["contact_r"]), mode_0C_mass=float(mass[t]), mode_0C_mass_fe=mass_0C_fe,
        mode_0C_fe_frequency=float(a["mode_0C_frequency_fe"]),
        mode_0C_2J_over_R2=2.0 * float(a["polar_inertia"]) / float(a["contact_r"]) ** 2,
        fe_mass=float(a["mass"]), wheelset_mass=float(a["wheelset_mass"]),
        axle_polar_inertia=float(a["axle_polar_inertia"]),
        table2_rule=str(a["table2_rule"]), unobserved_option=str(a["unobserved_option"]),
        unobserved_weight=float(a["unobserved_weight"]), unobserved_modes=unobserved_names,
        unobserved_rule=str(a["unobserved_rule"]), update_rms_pct=float(upd.rms_final),
        update_max_pct=float(upd.max_final), update_rule=str(upd.rule),
        element_size=float(a["element_size"]), boundary_condition=str(a["boundary_condition"]),
        convention=str(a.get("convention", "")),
        **{k: float(v) for k, v in a.items() if k.startswith(("geometry_", "material_"))})
    if update is None and geometry is None:
        ds.attrs["update_source"] = "wheel/wheelset_update.json"
        ds.attrs["update_sha256"] = datasets.sha256(WHEELSET_UPDATE)
    return ds


def _clamped_wheel_modes(frequencies, mode_0C_mass, modal_test, refine, geometry, outline, contact, element_size,
                         rim_radius, web_line) -> xr.Dataset:
    """The first-generation model: the clamped single wheel + the hand-made (0,C) torsion (module doc)."""
    if frequencies not in FREQUENCY_SOURCES:
        raise ModelError("frequencies", f"one of {FREQUENCY_SOURCES}, got {frequencies!r}")
    if outline is None:
        fe = wheel_modal_model(geometry or WheelGeometry(), n_max=10, f_max=6.5e3, refine=refine)
    else:
        if geometry is not None:
            raise ModelError("geometry", "give either a parametric geometry or an outline, not both")
        if refine != 1:
            raise ModelError("refine", "refines the parametric mapped mesh only; for an outline use element_size")
        fe = outline_fe_model(outline, contact, element_size=element_size, rim_radius=rim_radius,
                              web_line=web_line)
    test = resolve_modal_test(modal_test)
    radius = float(fe.attrs["contact_r"])
    J = float(fe.attrs["polar_inertia"])
    torsion_mass = 2.0 * J / radius**2 if mode_0C_mass is None else float(mode_0C_mass)
    if not torsion_mass > 0:
        raise ModelError("mode_0C_mass", f"must be > 0 kg, got {mode_0C_mass!r}")

    labels = [str(x) for x in fe["mode"].values]
    clamped_0C = float(fe["frequency"].sel(mode="(0,C)")) if "(0,C)" in labels else float("nan")
    keep = [k for k, lab in enumerate(labels) if lab != "(0,C)"]
    fe = fe.isel(mode=keep)
    labels = [labels[k] for k in keep]
    f_fe = fe["frequency"].values.astype(float)
    matched = [lab in test["mode"].values for lab in labels]
    f_used, source = _used_frequencies(test, frequencies, labels, matched, f_fe, "FE")

    source = [f"Sec. 4.2: first radial FRF peak ({_FIRST_RADIAL_PEAK:g} Hz)" if lab == "(0,0)" else x
              for lab, x in zip(labels, source)]

    def col(values, attrs):
        return ("mode", np.asarray(values), attrs)

    # the (0,C) wheelset torsion row
    labels_all = labels + ["(0,C)"]
    ds = xr.Dataset(
        {"frequency": col(np.append(f_used, TORSION_FREQUENCY),
                          {"units": "Hz", "long_name": "natural frequency of the stationary wheel"}),
         "frequency_fe": col(np.append(f_fe, clamped_0C),
                             {"units": "Hz", "long_name": "natural frequency of our FE model (clamped wheel)"}),
         "frequency_source": col(source + ["Table 2 measured (wheelset torsion)"], {}),
         "damping_ratio": col(np.full(len(labels_all), np.nan), {"units": "1"}),
         "modal_mass": col(np.append(fe["modal_mass"].values, torsion_mass), {"units": "kg"}),
         "psi": (("mode", "direction"), np.vstack([fe["psi"].transpose("mode", "direction").values,
                                                   [1.0, 0.0, 0.0]]), {"units": "1"}),
         "ambiguous": col(np.append(fe["ambiguous"].values.astype(str), "False"), {})},
        coords={"mode": labels_all, "direction": [1, 2, 3],
                "n": ("mode", np.append(fe["n"].values, 0)),
                "family": ("mode", np.append(fe["family"].values.astype(str), "circumferential")),
                "m": ("mode", np.append(fe["m"].values, -1))})
    ds = with_paper_rules(ds, modal_test=test)
    ds["damping_ratio"].attrs.update(units="1", long_name="modal damping ratio (paper Sec. 4.2 rules)")
    ds = ds.reset_coords("damping_rule")
    ds = ds.sortby("frequency")
    ds.attrs.update(
        title="wheel modal model of wheel type A (916 mm) from the workbench's axisymmetric FE (clamped wheel)",
        fe="wheel", frequencies=frequencies, polar_inertia=J, contact_radius=radius, mode_0C_mass=torsion_mass,
        mode_0C_clamped_fe_frequency=clamped_0C, fe_mass=float(fe.attrs["mass"]),
        convention=str(fe.attrs.get("convention", "")))
    if outline is not None:
        ds.attrs.update({k: v for k, v in fe.attrs.items() if k.startswith("outline_")})
        ds.attrs["title"] = ("wheel modal model from the user's cross-section outline "
                             f"{fe.attrs['outline_source']} (workbench axisymmetric FE, gmsh mesh)")
    return ds


def comment_for(ds: xr.Dataset) -> str:
    """The provenance header of a written wheel modal model (the shipped CSV).

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`build_wheel_modes` result.

    Returns
    -------
    str
        Comment lines (without the ``#``).
    """
    if "outline_source" in ds.attrs:
        a = ds.attrs
        head = [
            "Wheel modal model from a cross-section outline: produced by the workbench's axisymmetric harmonic FE",
            f"(workbench.wheelfe, gmsh mesh of {a['outline_source']}, sha256 {a['outline_sha256']},",
            f"element size {a['outline_element_size'] * 1e3:g} mm, bore r = {a['outline_bore_radius'] * 1e3:g} mm "
            f"clamped, rim from r = {a['outline_rim_radius'] * 1e3:.4g} mm, n = 0..10, modes to 6.5 kHz)",
            "with the paper's Sec. 4.2 rules.",
            f"Regenerate: workbench wheel-modes --outline {a['outline_source']} --contact "
            f"{a['outline_contact_requested_r'] * 1e3:g},{a['outline_contact_requested_z'] * 1e3:g} "
            f"--element-size {a['outline_element_size'] * 1e3:g} --frequencies {a['frequencies']} --out FILE",
        ]
    elif ds.attrs.get("fe") == "wheelset":
        a = ds.attrs
        unob = "" if a["unobserved_option"] == DEFAULT_UNOBSERVED else f" --unobserved {a['unobserved_option']}"
        return "\n".join([
            "Wheel modal model of wheel type A, 916 mm: produced by the workbench's axisymmetric harmonic FE of the",
            "whole wheelset (workbench.wheelfe.wheelset_model: axle + both wheels, free-free, element "
            f"{a['element_size'] * 1e3:g} mm, n = 0..10, modes to 6.5 kHz)",
            f"with the updated geometry of {a.get('update_source', 'a wheelset updating')} (sha256 "
            f"{a.get('update_sha256', '-')[:16]}...; 13 geometry parameters + E,",
            f"RMS {a['update_rms_pct']:.2f} %, max {a['update_max_pct']:.2f} % over the 23 Table 2 modes) and the "
            "paper's Sec. 4.2 rules.",
            f"Regenerate: workbench wheel-modes --frequencies {a['frequencies']}{unob} --out FILE",
            f"frequencies: {a['frequencies']} where a FE mode is matched to Table 2 by shape (rule {a['table2_rule']}: "
            f"the updating's {a['update_rule']}-rule modes, tracked by MAC); damping: Table 2 / Eq. 12 / (1,R)=1;",
            f"(0,C): wheelset torsion of the FE ({a['mode_0C_fe_frequency']:.2f} Hz; used at {TORSION_FREQUENCY:g} "
            f"Hz measured), modal mass at the contact from the FE shape {a['mode_0C_mass']:.4g} kg "
            f"(2J/R^2 = {a['mode_0C_2J_over_R2']:.4g} kg); (0,0) at {_FIRST_RADIAL_PEAK:g} Hz.",
            f"unobserved (FE modes with a clear contact peak that Table 2 does not report): {a['unobserved_option']}"
            f" ({a['unobserved_modes']}).",
            "psi: contact-point amplitudes for the modal mass (doublets: psi2, psi3 cosine partner, psi1 sine "
            "partner);",
            "directions 1 = longitudinal/circumferential, 2 = lateral/axial, 3 = vertical/radial "
            "(workbench.physics.wheel).",
        ])
    else:
        head = [
            "Wheel modal model of wheel type A, 916 mm: produced by the workbench's axisymmetric harmonic FE",
            "(workbench.wheelfe, default WheelGeometry, clamped at the bore, n = 0..10, modes to 6.5 kHz) with the "
            "paper's Sec. 4.2 rules.",
            f"Regenerate: workbench wheel-modes --fe wheel --frequencies {ds.attrs['frequencies']} --out FILE",
        ]
    return "\n".join([
        *head,
        f"frequencies: {ds.attrs['frequencies']} (see workbench/wheel_model.py); damping: Table 2 / Eq. 12 / (1,R)=1;",
        f"(0,C): wheelset torsion {TORSION_FREQUENCY:g} Hz, modal mass 2J/R^2 = {ds.attrs['mode_0C_mass']:.4g} kg "
        f"(J = {ds.attrs['polar_inertia']:.5g} kg m^2, R = {ds.attrs['contact_radius']:.4g} m); (0,0) at "
        f"{_FIRST_RADIAL_PEAK:g} Hz.",
        "psi: contact-point amplitudes for the modal mass (doublets: psi2, psi3 cosine partner, psi1 sine partner);",
        "directions 1 = longitudinal/circumferential, 2 = lateral/axial, 3 = vertical/radial "
        "(workbench.physics.wheel).",
    ])


# ------------------------------------------------------------------------------------------------------------------
# The wheel modal model at a worn diameter (870-916 mm) from the cached FE diameter sweep
# ------------------------------------------------------------------------------------------------------------------

def _sweep_geometry(sweep: xr.Dataset):
    """The (916 mm) geometry a sweep was computed for, from its ``geometry_*`` attrs."""
    fields = {k[len("geometry_"):]: float(v) for k, v in sweep.attrs.items() if k.startswith("geometry_")}
    return WheelGeometry(**fields) if fields else WheelGeometry()


_BASE_CACHE: dict = {}


def _base_model(frequencies: str, geometry) -> xr.Dataset:
    key = (frequencies, geometry)
    if key not in _BASE_CACHE:
        _BASE_CACHE[key] = build_wheel_modes(frequencies=frequencies, geometry=geometry, fe="wheel")
    return _BASE_CACHE[key]


def _sweep_fe(sweep: xr.Dataset) -> str:
    """Which FE a diameter sweep is of: "wheelset" (``wheelset_sweep``) or "wheel" (``sweep``, the clamped wheel)."""
    return str(sweep.attrs.get("fe", "wheel"))


def default_sweep(fe: str | None = None) -> xr.Dataset:
    """The cached FE diameter sweep (916 -> 870 mm) behind the modal model of ``fe``.

    Parameters
    ----------
    fe : {"wheelset", "wheel"}, optional
        ``wheelset``: the updated wheelset (``wheelfe.wheelset_sweep.cached_wheelset_sweep`` of
        :func:`default_update`'s geometry and material); ``wheel``: the clamped default wheel
        (``wheelfe.sweep.cached_sweep``); None: ``DEFAULT_FE``.

    Returns
    -------
    xarray.Dataset
        The sweep (shared: ``.copy()`` before modifying).
    """
    fe = fe or DEFAULT_FE
    if fe not in FE_MODELS:
        raise ModelError("fe", f"one of {FE_MODELS}, got {fe!r}")
    if fe == "wheel":
        return cached_sweep()
    upd = default_update()
    return cached_wheelset_sweep(upd.geometry, upd.material)


def _wheelset_base(frequencies: str, sweep: xr.Dataset, unobserved: str) -> xr.Dataset:
    """The 916 mm wheelset model a wheelset sweep belongs to (the default update's geometry only)."""
    g = default_update().geometry
    mine = {f"wheel_{k}": float(v) for k, v in g.wheel.to_dict().items()}
    mine.update({f"axle_{k}": float(v) for k, v in g.axle.to_dict().items()})
    if any(abs(float(sweep.attrs.get(k, np.nan)) - v) > 1e-12 for k, v in mine.items()):
        raise ModelError("sweep", "a wheelset sweep of another geometry than the default updating's "
                                  "(data/wheel/wheelset_update.json)")
    key = (frequencies, "wheelset", unobserved)
    if key not in _BASE_CACHE:
        _BASE_CACHE[key] = build_wheel_modes(frequencies=frequencies, fe="wheelset", unobserved=unobserved)
    return _BASE_CACHE[key]


def _wheelset_at(D: float, frequencies, sweep, mode_0C_mass, unobserved) -> xr.Dataset:
    """``wheel_modes_at`` of a wheelset sweep: the :class:`SweepModes` numbers as a Dataset."""
    sm = sweep_modes(frequencies, sweep=sweep, mode_0C_mass=mode_0C_mass, unobserved=unobserved)
    base = _wheelset_base(frequencies, sweep, unobserved)
    v = sm.at([D])
    ia, ib, w = (x[0] for x in sm.weights([D]))
    near = int(ia if w <= 0.5 else ib)
    out = base.sel(mode=list(sm.labels)).drop_vars(["psi_tread", "modal_mass_tread"]).drop_dims("offset")
    out = out.copy(deep=True)
    for name in ("frequency", "frequency_fe", "modal_mass"):
        out[name] = ("mode", v[name][0], base[name].attrs)
    out["psi"] = (("mode", "direction"), v["psi"][0], base["psi"].attrs)
    sw_labels = [str(x) for x in sweep["mode"].values]
    cols = [sw_labels.index(x) for x in out["fe_label"].values]
    out["ambiguous"] = ("mode", sweep["ambiguous"].values[near, cols].astype(bool).astype(str), base["ambiguous"].attrs)
    out = out.sortby("frequency")
    out.attrs.update(
        title=f"wheel modal model of wheel type A at {D * 1e3:.1f} mm (worn from 916 mm) from the updated "
              "wheelset FE diameter sweep",
        diameter=D, polar_inertia=float(v["polar_inertia"][0]), contact_radius=float(v["contact_radius"][0]),
        mode_0C_mass=float(v["modal_mass"][0][sm.torsion]),
        interpolation=f"linear between sweep nodes {sm.nodes[ia]:.4f} m and {sm.nodes[ib]:.4f} m, weight {w:.4f}",
        frequency_rule="f(D) = f_916 + f_FE(D) - f_FE(916), (0,C) included (see workbench.wheel_model.wheel_modes_at)",
        wear_model=str(sweep.attrs.get("wear_model", "")))
    return out


def wheel_modes_at(diameter: float, frequencies: str = "measured", sweep: xr.Dataset | None = None,
                   mode_0C_mass: float | None = None, fe: str | None = None,
                   unobserved: str = DEFAULT_UNOBSERVED) -> xr.Dataset:
    """The wheel modal model of wheel type A at a worn tread diameter, from the cached FE diameter sweep.

    Same schema and the same mode labels as ``build_wheel_modes`` (the 916 mm model): every mode keeps its 916 mm
    label (tracked through the wear sweep by MAC, ``workbench.wheelfe.sweep``), whatever the classifier would call
    it at the worn diameter, and the damping of the paper's Sec. 4.2 rules follows the label.  ``sweep``: a
    ``wheelfe.sweep.diameter_sweep`` / ``cached_sweep`` Dataset whose first diameter is the geometry's (916 mm)
    diameter; default the cached sweep of the default geometry (916 -> 870 mm, computed once).

    Between the two bracketing sweep nodes D_a <= D <= D_b, with w = (D - D_a) / (D_b - D_a):

    * frequency: ``f(D) = f_916 + f_FE(D) - f_FE(916)``, f_FE linearly interpolated.  ``f_916`` is the 916 mm
      model's value, i.e. for ``frequencies="measured"`` the measured Table 2 frequency is shifted by the FE
      frequency CHANGE (the FE has an error in level but a wear trend of its own, and the measured level is the
      better anchor), for ``"paper_fe"`` likewise the paper's FE value, for ``"fe"`` it is simply f_FE(D).
      The (0,0) frequency of the Sec. 4.2 rule is shifted in the same way.  ``frequency_fe`` = our FE at D.
    * modal_mass and psi: linear interpolation, psi of D_b sign-aligned to D_a (psi_a . psi_b > 0), then scaled
      back to the convention "largest |psi| = +1" (psi / c, m / c^2 with c the signed largest component, which
      leaves psi_i psi_j / m unchanged and is a no-op when both nodes are normalised on the same component).
    * (0,C) wheelset torsion: modal mass ``2 J(D) / R(D)^2`` (J, R interpolated; or ``mode_0C_mass``), frequency
      ``f_0C(916) sqrt(J(916) / J(D))`` (same axle torsional stiffness, axle inertia neglected as for the mass).
    * ``ambiguous``: the classifier's flag at the nearer sweep node.

    At a sweep node (e.g. D = 0.916) the result is the FE of that node (the 916 mm model to round-off).

    Parameters
    ----------
    diameter : float
        Tread diameter [m], within the in-service range of Sec. 5.1 and the sweep's range.
    frequencies : str
        ``measured``, ``fe`` or ``paper_fe`` (:func:`build_wheel_modes`).
    sweep : xarray.Dataset, optional
        The FE diameter sweep (default :func:`default_sweep` of ``fe``).
    mode_0C_mass : float, optional
        Modal mass [kg] of the (0,C) torsion (default: the wheelset FE's at each diameter, or ``2 J(D) / R(D)^2``
        for the clamped wheel).
    fe : {"wheelset", "wheel"}, optional
        The FE of the default sweep (``DEFAULT_FE``); ignored when ``sweep`` is given (its attrs say).
    unobserved : {"include", "downweight", "exclude"}
        Wheelset sweeps: the unobserved-mode option of the 916 mm model (:func:`build_wheel_modes`).

    Returns
    -------
    xarray.Dataset
        The wheel modal model at ``diameter``; raises ModelError (argument ``diameter``) outside the range.
    """
    try:
        D = float(diameter)
    except (TypeError, ValueError):
        raise ModelError("diameter", f"must be a number in [{D_MIN}, {D_MAX}] m, got {diameter!r}") from None
    tol = 1e-9
    if not (D_MIN - tol <= D <= D_MAX + tol):
        raise ModelError("diameter", f"{D!r} m is outside the in-service range [{D_MIN}, {D_MAX}] m of wheel type A "
                                     "(paper Sec. 5.1)")
    if frequencies not in FREQUENCY_SOURCES:
        raise ModelError("frequencies", f"one of {FREQUENCY_SOURCES}, got {frequencies!r}")
    sweep = default_sweep(fe or DEFAULT_FE) if sweep is None else sweep
    d_nodes = sweep["diameter"].values.astype(float)
    if not (d_nodes.min() - tol <= D <= d_nodes.max() + tol):
        raise ModelError("diameter", f"{D!r} m is outside the sweep's range [{d_nodes.min()}, {d_nodes.max()}] m")
    if _sweep_fe(sweep) == "wheelset":
        return _wheelset_at(D, frequencies, sweep, mode_0C_mass, unobserved)
    geometry = _sweep_geometry(sweep)
    if abs(d_nodes[0] - geometry.diameter) > 1e-12:
        raise ModelError("sweep", "the sweep's first diameter must be the geometry's (unworn) diameter")
    base = _base_model(frequencies, geometry)

    order = np.argsort(d_nodes)
    ds_sorted = d_nodes[order]
    k = int(np.clip(np.searchsorted(ds_sorted, D), 1, len(ds_sorted) - 1)) if len(ds_sorted) > 1 else 0
    if len(ds_sorted) == 1:
        ia = ib = int(order[0])
        w = 0.0
    else:
        ia, ib = int(order[k - 1]), int(order[k])
        w = float(np.clip((D - d_nodes[ia]) / (d_nodes[ib] - d_nodes[ia]), 0.0, 1.0))
        if abs(D - d_nodes[ia]) <= tol:
            w = 0.0
        elif abs(D - d_nodes[ib]) <= tol:
            w = 1.0
    i_near = ia if w <= 0.5 else ib

    def lin(a, b):
        return a if w == 0.0 else (b if w == 1.0 else (1 - w) * a + w * b)

    sw_labels = [str(x) for x in sweep["mode"].values]
    f_sw = sweep["frequency"].values
    out = base.copy(deep=True)
    labels = [str(x) for x in out["mode"].values]
    freq = out["frequency"].values.astype(float).copy()
    f_fe = out["frequency_fe"].values.astype(float).copy()
    mass = out["modal_mass"].values.astype(float).copy()
    psi = out["psi"].transpose("mode", "direction").values.astype(float).copy()
    amb = out["ambiguous"].values.astype(str).copy()
    missing = []
    for r, lab in enumerate(labels):
        if lab == "(0,C)":
            continue
        if lab not in sw_labels:
            missing.append(lab)
            continue
        j = sw_labels.index(lab)
        fa, fb, f0 = f_sw[ia, j], f_sw[ib, j], f_sw[0, j]
        if not (np.isfinite(fa) and np.isfinite(fb) and np.isfinite(f0)):
            missing.append(lab)
            continue
        delta = lin(fa, fb) - f0
        freq[r] += delta
        f_fe[r] += delta
        pa = sweep["psi"].values[ia, j].astype(float)
        pb = sweep["psi"].values[ib, j].astype(float)
        if pa @ pb < 0:
            pb = -pb
        p = lin(pa, pb)
        m = lin(float(sweep["modal_mass"].values[ia, j]), float(sweep["modal_mass"].values[ib, j]))
        c = p[int(np.argmax(np.abs(p)))]
        if c != 1.0 and c != 0.0:
            p, m = p / c, m / c**2
        psi[r], mass[r] = p, m
        amb[r] = str(bool(sweep["ambiguous"].values[i_near, j]))
    if missing:
        raise ModelError("sweep", f"modes of the 916 mm model not tracked over the sweep at {D} m: {missing}")
    J = lin(float(sweep["polar_inertia"].values[ia]), float(sweep["polar_inertia"].values[ib]))
    R = lin(float(sweep["contact_r"].values[ia]), float(sweep["contact_r"].values[ib]))
    J0 = float(sweep["polar_inertia"].values[0])
    r0 = labels.index("(0,C)")
    torsion_mass = 2.0 * J / R**2 if mode_0C_mass is None else float(mode_0C_mass)
    if not torsion_mass > 0:
        raise ModelError("mode_0C_mass", f"must be > 0 kg, got {mode_0C_mass!r}")
    mass[r0] = torsion_mass
    freq[r0] = float(base["frequency"].sel(mode="(0,C)")) * np.sqrt(J0 / J)
    j0c = sw_labels.index("(0,C)") if "(0,C)" in sw_labels else None
    clamped_0C = float(base.attrs["mode_0C_clamped_fe_frequency"])
    if j0c is not None and np.isfinite(f_sw[[0, ia, ib], j0c]).all():
        clamped_0C += lin(f_sw[ia, j0c], f_sw[ib, j0c]) - f_sw[0, j0c]
    f_fe[r0] = clamped_0C

    out["frequency"] = ("mode", freq, base["frequency"].attrs)
    out["frequency_fe"] = ("mode", f_fe, base["frequency_fe"].attrs)
    out["modal_mass"] = ("mode", mass, base["modal_mass"].attrs)
    out["psi"] = (("mode", "direction"), psi, base["psi"].attrs)
    out["ambiguous"] = ("mode", amb, base["ambiguous"].attrs)
    out = out.sortby("frequency")
    out.attrs.update(
        title=f"wheel modal model of wheel type A at {D * 1e3:.1f} mm (worn from 916 mm) from the workbench's "
              "axisymmetric FE diameter sweep",
        diameter=D, polar_inertia=J, contact_radius=R, mode_0C_mass=torsion_mass,
        mode_0C_clamped_fe_frequency=clamped_0C,
        interpolation=f"linear between sweep nodes {d_nodes[ia]:.4f} m and {d_nodes[ib]:.4f} m, weight {w:.4f}",
        frequency_rule="f(D) = f_916 + f_FE(D) - f_FE(916) (see workbench.wheel_model.wheel_modes_at)",
        wear_model=str(sweep.attrs.get("wear_model", "")))
    return out


@dataclass(frozen=True, eq=False)
class SweepModes:
    """The wheel modal model at any diameters of the sweep range as arrays, by the rules of :func:`wheel_modes_at`
    on arrays precomputed once (microseconds per diameter instead of a Dataset per call); build it with
    :func:`sweep_modes`.  Modes in the order of the 916 mm model (``labels``), not sorted by frequency.

    Parameters
    ----------
    labels : tuple of str
        The M mode labels (the 916 mm model's).
    n : numpy.ndarray
        Nodal diameters (M,).
    damping_ratio : numpy.ndarray
        Damping ratios [1] (M,) (the Sec. 4.2 rules follow the label, so they do not change with diameter).
    nodes : numpy.ndarray
        The sweep's diameters [m] (K,).
    base : dict
        The 916 mm model: ``frequency``, ``frequency_fe`` [Hz], ``frequency_0C`` [Hz], ``clamped_0C`` [Hz].
    sweep : dict
        The sweep on the model's labels: ``frequency`` [Hz] (K, M), ``modal_mass`` [kg] (K, M), ``psi`` (K, M, 3),
        ``polar_inertia`` [kg m^2] (K,), ``contact_r`` [m] (K,), ``clamped_0C`` [Hz] (K,) (NaN if untracked).
    torsion : int
        Index of the (0,C) wheelset torsion in ``labels``.
    mode_0C_mass : float or None
        Fixed (0,C) modal mass [kg] (None: the FE's, see ``torsion_fe``).
    torsion_fe : bool
        True (wheelset sweeps): the (0,C) torsion is a FE mode of the sweep like the others (frequency shifted by
        the FE change, modal mass and psi from the FE at D); False (clamped wheel): the single-degree-of-freedom
        torsion, ``f_0C(916) sqrt(J(916) / J(D))`` and modal mass ``2 J(D) / R(D)^2``.
    """

    labels: tuple
    n: np.ndarray
    damping_ratio: np.ndarray
    nodes: np.ndarray
    base: dict
    sweep: dict
    torsion: int
    mode_0C_mass: float | None = None
    torsion_fe: bool = False

    def weights(self, diameter):
        """The bracketing sweep nodes and the interpolation weight of each diameter (as :func:`wheel_modes_at`).

        Parameters
        ----------
        diameter : array_like
            Tread diameters [m] (D,), within the sweep's range.

        Returns
        -------
        tuple of numpy.ndarray
            (ia, ib, w): node indices and weights [1], shape (D,) each.
        """
        D = np.atleast_1d(np.asarray(diameter, dtype=float))
        tol = 1e-9
        lo, hi = max(D_MIN, self.nodes.min()), min(D_MAX, self.nodes.max())
        bad = ~np.isfinite(D) | (D < lo - tol) | (D > hi + tol)
        if np.any(bad):
            raise ModelError("diameter", f"{D[bad][:5].tolist()} m outside the sweep's in-service range "
                                         f"[{lo}, {hi}] m of wheel type A (paper Sec. 5.1)")
        order = np.argsort(self.nodes)
        ds = self.nodes[order]
        if ds.size == 1:
            z = np.full(D.size, int(order[0]))
            return z, z, np.zeros(D.size)
        k = np.clip(np.searchsorted(ds, D), 1, ds.size - 1)
        ia, ib = order[k - 1], order[k]
        w = np.clip((D - self.nodes[ia]) / (self.nodes[ib] - self.nodes[ia]), 0.0, 1.0)
        w = np.where(np.abs(D - self.nodes[ia]) <= tol, 0.0, np.where(np.abs(D - self.nodes[ib]) <= tol, 1.0, w))
        return ia, ib, w

    def at(self, diameter) -> dict:
        """The modal model at some diameters (:func:`wheel_modes_at`'s values to round-off).

        Parameters
        ----------
        diameter : array_like
            Tread diameters [m] (D,).

        Returns
        -------
        dict
            ``frequency``, ``frequency_fe`` [Hz] (D, M), ``damping_ratio`` [1] (D, M), ``modal_mass`` [kg] (D, M),
            ``psi`` [1] (D, M, 3), ``polar_inertia`` [kg m^2] (D,), ``contact_radius`` [m] (D,).
        """
        ia, ib, w = self.weights(diameter)
        sw = self.sweep

        def lin(a, b):
            ww = w.reshape(w.shape + (1,) * (a.ndim - 1))
            return np.where(ww == 0.0, a, np.where(ww == 1.0, b, (1 - ww) * a + ww * b))
        delta = lin(sw["frequency"][ia], sw["frequency"][ib]) - sw["frequency"][0][None, :]
        freq = self.base["frequency"][None, :] + delta
        f_fe = self.base["frequency_fe"][None, :] + delta
        pa, pb = sw["psi"][ia], sw["psi"][ib]
        pb = np.where((np.einsum("dmk,dmk->dm", pa, pb) < 0)[..., None], -pb, pb)
        psi = lin(pa, pb)
        mass = lin(sw["modal_mass"][ia], sw["modal_mass"][ib])
        c = np.take_along_axis(psi, np.argmax(np.abs(psi), axis=2)[..., None], axis=2)[..., 0]
        scale = (c != 1.0) & (c != 0.0)
        cs = np.where(scale, c, 1.0)
        psi, mass = psi / cs[..., None], mass / cs**2
        J = lin(sw["polar_inertia"][ia], sw["polar_inertia"][ib])
        R = lin(sw["contact_r"][ia], sw["contact_r"][ib])
        t = self.torsion
        if self.torsion_fe:
            if self.mode_0C_mass is not None:
                mass[:, t] = float(self.mode_0C_mass)
        else:
            mass[:, t] = 2.0 * J / R**2 if self.mode_0C_mass is None else float(self.mode_0C_mass)
            freq[:, t] = self.base["frequency_0C"] * np.sqrt(sw["polar_inertia"][0] / J)
            psi[:, t] = self.base["psi_0C"]
            clamped = sw["clamped_0C"]
            move = np.isfinite(clamped[0]) & np.isfinite(clamped[ia]) & np.isfinite(clamped[ib])
            f_fe[:, t] = self.base["clamped_0C"] + np.where(move, lin(clamped[ia], clamped[ib]) - clamped[0], 0.0)
        return {"frequency": freq, "frequency_fe": f_fe,
                "damping_ratio": np.broadcast_to(self.damping_ratio, freq.shape).copy(), "modal_mass": mass,
                "psi": psi, "polar_inertia": J, "contact_radius": R}


_SWEEP_MODES: dict = {}


def sweep_modes(frequencies: str = "measured", sweep: xr.Dataset | None = None,
                mode_0C_mass: float | None = None, fe: str | None = None,
                unobserved: str = DEFAULT_UNOBSERVED) -> SweepModes:
    """The arrays of :func:`wheel_modes_at` precomputed once (cached per process for the default sweep).

    Parameters
    ----------
    frequencies : str
        ``measured``, ``fe`` or ``paper_fe`` (:func:`build_wheel_modes`).
    sweep : xarray.Dataset, optional
        The FE diameter sweep (default :func:`default_sweep` of ``fe``).
    mode_0C_mass : float, optional
        Modal mass [kg] of the (0,C) torsion (default: the wheelset FE's at each diameter, or ``2 J(D) / R(D)^2``
        for the clamped wheel).
    fe : {"wheelset", "wheel"}, optional
        The FE of the default sweep (``DEFAULT_FE``); ignored when ``sweep`` is given.
    unobserved : {"include", "downweight", "exclude"}
        Wheelset sweeps: the unobserved-mode option of the 916 mm model.

    Returns
    -------
    SweepModes
        ``SweepModes.at(D)`` gives the modal model at diameters D.
    """
    if frequencies not in FREQUENCY_SOURCES:
        raise ModelError("frequencies", f"one of {FREQUENCY_SOURCES}, got {frequencies!r}")
    if mode_0C_mass is not None and not mode_0C_mass > 0:
        raise ModelError("mode_0C_mass", f"must be > 0 kg, got {mode_0C_mass!r}")
    fe = fe or DEFAULT_FE
    key = (frequencies, mode_0C_mass, fe, unobserved)
    if sweep is None and key in _SWEEP_MODES:
        return _SWEEP_MODES[key]
    sw = default_sweep(fe) if sweep is None else sweep
    if _sweep_fe(sw) == "wheelset":
        out = _wheelset_sweep_modes(frequencies, sw, mode_0C_mass, unobserved)
        if sweep is None:
            _SWEEP_MODES[key] = out
        return out
    geometry = _sweep_geometry(sw)
    nodes = sw["diameter"].values.astype(float)
    if abs(nodes[0] - geometry.diameter) > 1e-12:
        raise ModelError("sweep", "the sweep's first diameter must be the geometry's (unworn) diameter")
    base = _base_model(frequencies, geometry)
    labels = [str(x) for x in base["mode"].values]
    sw_labels = [str(x) for x in sw["mode"].values]
    t = labels.index("(0,C)")
    missing = [lab for lab in labels if lab != "(0,C)" and lab not in sw_labels]
    if missing:
        raise ModelError("sweep", f"modes of the 916 mm model not tracked over the sweep: {missing}")
    cols = [sw_labels.index(lab) if lab in sw_labels else 0 for lab in labels]
    f_sw = sw["frequency"].values[:, cols].astype(float)
    f_sw[:, t] = 0.0
    bad = [lab for k, lab in enumerate(labels) if k != t and not np.isfinite(f_sw[:, k]).all()]
    if bad:
        raise ModelError("sweep", f"modes of the 916 mm model not tracked over the whole sweep: {bad}")
    psi_sw = sw["psi"].transpose("diameter", "mode", "direction").values[:, cols].astype(float)
    j0c = sw_labels.index("(0,C)") if "(0,C)" in sw_labels else None
    clamped = (sw["frequency"].values[:, j0c].astype(float) if j0c is not None else np.full(nodes.size, np.nan))
    psi_base = base["psi"].transpose("mode", "direction").values.astype(float)
    out = SweepModes(
        labels=tuple(labels), n=base["n"].values.astype(int),
        damping_ratio=base["damping_ratio"].values.astype(float), nodes=nodes,
        base={"frequency": base["frequency"].values.astype(float),
              "frequency_fe": base["frequency_fe"].values.astype(float),
              "frequency_0C": float(base["frequency"].values[t]),
              "clamped_0C": float(base.attrs["mode_0C_clamped_fe_frequency"]), "psi_0C": psi_base[t]},
        sweep={"frequency": f_sw, "modal_mass": sw["modal_mass"].values[:, cols].astype(float), "psi": psi_sw,
               "polar_inertia": sw["polar_inertia"].values.astype(float),
               "contact_r": sw["contact_r"].values.astype(float), "clamped_0C": clamped},
        torsion=t, mode_0C_mass=mode_0C_mass)
    if sweep is None:
        _SWEEP_MODES[key] = out
    return out


def _wheelset_sweep_modes(frequencies, sw, mode_0C_mass, unobserved) -> SweepModes:
    """:class:`SweepModes` of a wheelset sweep: every base mode by its FE label, (0,C) included."""
    base = _wheelset_base(frequencies, sw, unobserved)
    labels = [str(x) for x in base["mode"].values]
    fe_labels = [str(x) for x in base["fe_label"].values]
    sw_labels = [str(x) for x in sw["mode"].values]
    missing = [lab for lab, f in zip(labels, fe_labels) if f not in sw_labels]
    if missing:
        raise ModelError("sweep", f"modes of the 916 mm model not tracked over the sweep: {missing}")
    cols = [sw_labels.index(f) for f in fe_labels]
    f_sw = sw["frequency"].values[:, cols].astype(float)
    bad = [lab for k, lab in enumerate(labels) if not np.isfinite(f_sw[:, k]).all()]
    if bad:
        raise ModelError("sweep", f"modes of the 916 mm model not tracked over the whole sweep: {bad}")
    mass = sw["modal_mass"].values[:, cols].astype(float)
    if base.attrs.get("unobserved_option") == "downweight":  # the 916 mm model's residue factor at every D
        w = np.where(base["unobserved"].values.astype(bool), float(base.attrs["unobserved_weight"]), 1.0)
        mass = mass / w[None, :]
    t = labels.index("(0,C)")
    nodes = sw["diameter"].values.astype(float)
    return SweepModes(
        labels=tuple(labels), n=base["n"].values.astype(int),
        damping_ratio=base["damping_ratio"].values.astype(float), nodes=nodes,
        base={"frequency": base["frequency"].values.astype(float),
              "frequency_fe": base["frequency_fe"].values.astype(float),
              "frequency_0C": float(base["frequency"].values[t]), "clamped_0C": float("nan"),
              "psi_0C": base["psi"].transpose("mode", "direction").values.astype(float)[t]},
        sweep={"frequency": f_sw, "modal_mass": mass,
               "psi": sw["psi"].transpose("diameter", "mode", "direction").values[:, cols].astype(float),
               "polar_inertia": sw["polar_inertia"].values.astype(float),
               "contact_r": sw["contact_r"].values.astype(float), "clamped_0C": np.full(nodes.size, np.nan)},
        torsion=t, mode_0C_mass=mode_0C_mass, torsion_fe=True)


def tread_amplitudes(offsets, fe: str | None = None) -> tuple[tuple, np.ndarray, np.ndarray]:
    """Mass-normalised contact amplitudes psi / sqrt(m) of the 916 mm default model across the tread.

    Parameters
    ----------
    offsets : array_like
        Lateral contact positions [m] from the back of the flange (wheelset: within the FE's 60-130 mm grid).
    fe : {"wheelset", "wheel"}, optional
        The FE (default ``DEFAULT_FE``): the tread shapes of the updated wheelset model (``psi_tread``,
        ``modal_mass_tread`` of ``wheelfe.wheelset_model.fe_modal_model``, linear between its 1 mm grid) or of the
        clamped wheel (``wheelfe.tread.tread_modes``).

    Returns
    -------
    tuple
        (labels, grid [m] = the sorted unique offsets plus the reference 105 mm, u [m/sqrt(kg)] of shape
        (modes, offsets, 3)); labels are the default model's.
    """
    grid = np.unique(np.concatenate([np.atleast_1d(np.asarray(offsets, float)),
                                     [float(paper.get("operating.contact_from_back_of_flange"))]]))
    fe = fe or DEFAULT_FE
    if fe == "wheel":
        from .wheelfe.tread import tread_modes
        modes, sol = wheel_modal_model(_sweep_geometry(cached_sweep()), return_solution=True)
        tr = tread_modes(modes, sol, grid)
        u = tr["psi"].transpose("mode", "offset", "direction").values / np.sqrt(
            tr["modal_mass"].transpose("mode", "offset").values)[..., None]
        return tuple(str(x) for x in tr["mode"].values), grid, u
    base = _wheelset_base("measured", default_sweep("wheelset"), DEFAULT_UNOBSERVED)
    y = base["offset"].values.astype(float)
    if grid.min() < y.min() - 1e-9 or grid.max() > y.max() + 1e-9:
        raise ModelError("contact_offset", f"{grid.min():.4f}-{grid.max():.4f} m outside the FE's tread grid "
                                           f"[{y.min():.3f}, {y.max():.3f}] m")
    u0 = base["psi_tread"].transpose("mode", "offset", "direction").values / np.sqrt(
        base["modal_mass_tread"].transpose("mode", "offset").values)[..., None]
    j = np.clip(np.searchsorted(y, grid) - 1, 0, y.size - 2)
    t = np.clip((grid - y[j]) / (y[j + 1] - y[j]), 0.0, 1.0)
    u = (1 - t)[None, :, None] * u0[:, j] + t[None, :, None] * u0[:, j + 1]
    return tuple(str(x) for x in base["mode"].values), grid, u


def dfdD_table(sweep: xr.Dataset | None = None, modal_test=None) -> pd.DataFrame:
    """df/dD per mode of the FE (straight-line fit over the wear sweep 916 -> 870 mm, with R^2) with Table 2.

    Parameters
    ----------
    sweep : xarray.Dataset, optional
        The FE diameter sweep (default: the cached sweep).
    modal_test : str, Path or xarray.Dataset, optional
        The modal test (default Table 2, :func:`resolve_modal_test`).

    Returns
    -------
    pandas.DataFrame
        Columns of ``wheelfe.sweep.dfdD_table`` (mode, n, family, slope_Hz_per_mm, r2, f_916mm, f_870mm, min_mac,
        n_points; the CSV-facing Hz/mm unit of that table) plus ``table2`` (the mode is in Table 2),
        ``f_measured_916mm`` (Table 2) and ``f_measured_870mm`` (the measured value shifted by the FE change, as
        :func:`wheel_modes_at` does), ``note``.
    """
    sweep = default_sweep() if sweep is None else sweep
    if _sweep_fe(sweep) == "wheelset":  # the sweep's modes by the model's labels (Table 2 matched by shape)
        base = _wheelset_base("measured", sweep, DEFAULT_UNOBSERVED)
        rename = dict(zip((str(x) for x in base["fe_label"].values), (str(x) for x in base["mode"].values)))
        keep = [str(k) for k in sweep["mode"].values if str(k) in rename]
        sweep = sweep.sel(mode=keep).assign_coords(mode=[rename[k] for k in keep])
    tab = fe_dfdD_table(sweep)
    test = resolve_modal_test(modal_test)
    tlabels = [str(x) for x in test["mode"].values]
    tab["table2"] = [lab in tlabels for lab in tab["mode"]]
    fm = np.array([float(test["frequency_measured"].sel(mode=lab)) if lab in tlabels else np.nan
                   for lab in tab["mode"]])
    tab["f_measured_916mm"] = fm
    cols = [c for c in tab.columns if c.startswith("f_") and c.endswith("mm") and not c.startswith("f_measured")]
    hi, lo = cols[0], cols[1]
    tab["f_measured_870mm"] = fm + tab[lo] - tab[hi]
    tab["note"] = ""
    if "(0,C)" in list(tab["mode"]) and _sweep_fe(sweep) == "wheel":  # clamped wheel: its (0,C) is not the torsion
        J = sweep["polar_inertia"].values.astype(float)
        k = tab.index[tab["mode"] == "(0,C)"][0]
        tab.loc[k, "f_measured_870mm"] = TORSION_FREQUENCY * np.sqrt(J[0] / J[int(np.argmin(sweep.diameter.values))])
        tab.loc[k, "note"] = (f"FE = clamped wheel; measured {TORSION_FREQUENCY:g} Hz = wheelset torsion, scaled by "
                              "sqrt(J916/J(D)) in wheel_modes_at")
    return tab
