"""The facade: one configured squeal case (wheel modal model, creep law, contact springs, track, operating point)
whose methods call the functions of :mod:`workbench.squeal`.

:func:`paper_case` returns the paper's case (Tables 1-2, Secs. 3.1, 4.2-4.4: 916 mm wheel type A, 60 km/h,
contact 105 mm from the back of flange, kH = 8e8 N/m) as a frozen :class:`SquealCase` whose parts are replaceable::

    case = paper_case(wheel_modes=wb.load_wheel_modes("modes.csv"))
    case.creep.optimum()                    # adhesion optimum (creepage, mu1)
    case.mobility(frequency)                # xr.Dataset Y11..Y33 over (component, frequency)
    case.stability_chart(creepage)          # = stability_chart(case.mobility_operator, case.creep, creepage)
    paper_case(kh=6e8, speed=50 / 3.6)      # another case

The functions below the facade never see a case: a case hands them its :attr:`SquealCase.mobility_operator` (a
:class:`workbench.squeal.ContactMobility`) and its creep law, and builds whatever modified case a study needs (the
non-rotating wheel of a direction map, the scaled parameters of a sensitivity study) itself.

The speed and the wheel load live in the creep law (Eqs. 8, 9 and the F3/V of Eq. 11 use them); ``case.speed``
and ``case.wheel_load`` read them from there, so there is one source for each.  ``kh`` is set independently of
the wheel load, as the paper does (Sec. 5.2/5.3 vary kH with Table 1's creep parameters); per-event runs use
``ContactParams.at_load`` to set kH and the half-axes from a load.
"""
from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass
from functools import cached_property
from typing import Callable

import numpy as np
import xarray as xr

from . import datasets, paper
from .errors import ModelError
from .io import load_wheel_modes
from .physics.contact import ContactParams
from .physics.creep import CreepLaw
from .physics.rail import TrackParams
from .physics.wheel import WheelModes
from .squeal.directions import direction_crossings, direction_map
from .squeal.features import FeatureGrid, feature_grid
from .squeal.loopgain import loop_gain_dataset, operator_from_mobility
from .squeal.mechanism import mechanism, term_bode, unstable_frequency
from .squeal.sensitivity import (
    DEFAULT_CREEPAGE,
    DEFAULT_FACTORS,
    TRACK,
    Parameter,
    SensitivityResult,
    modal_value,
    scale_modes,
    sensitivity,
)
from .squeal.stability import stability_chart
from .squeal.system import ContactMobility

__all__ = ["SquealCase", "paper_case", "default_wheel_modes", "DEFAULT_WHEEL_MODES", "PAPER_DIAMETER"]

# The default wheel modal model: produced by the wheel FE with `workbench wheel-modes --out FILE`.
WHEEL_MODES_NAME = "wheel/wheel_modes_type_A_916mm.csv"     # its registry name
DEFAULT_WHEEL_MODES = datasets.path(WHEEL_MODES_NAME)   # shipped data, hash-checked (again at every read)
_SHIPPED_WHEEL_MODES = DEFAULT_WHEEL_MODES
#: The wheel diameter of the paper's case [m] (Sec. 4.2), from data/paper/wheel.toml.
PAPER_DIAMETER = float(paper.get("wheel.diameter"))
_SHORTCUTS = ("kh", "speed", "wheel_load")


def _check_bool(argument: str, value) -> None:
    """A flag must be True or False (a ``numpy.bool_`` too): ``stationary="no"`` is not truthy-accepted."""
    if not isinstance(value, (bool, np.bool_)):
        raise ModelError(argument, f"must be True or False, got {value!r}")


@dataclass(frozen=True)
class SquealCase:
    """One wheel/track/contact set at one operating point (SI).  Build it with :func:`paper_case`.

    Parameters
    ----------
    wheel_modes : xarray.Dataset
        The wheel modal model (``load_wheel_modes`` schema), damping ratios given.
    creep : CreepLaw
        The creep law; it holds the speed V [m/s] and the wheel load F3 [N].
    contact : ContactParams
        Contact springs (kH [N/m] and the half-axes).
    track : TrackParams
        Rail and foundation.
    diameter : float
        Wheel (rolling) diameter [m], 0.3-1.5.
    stationary : bool
        True for the non-rotating wheel (Omega = 0).
    """

    wheel_modes: xr.Dataset
    creep: CreepLaw
    contact: ContactParams
    track: TrackParams
    diameter: float = PAPER_DIAMETER
    stationary: bool = False

    def __post_init__(self):
        if not isinstance(self.wheel_modes, xr.Dataset):
            raise ModelError("wheel_modes", "must be a wheel modal model (workbench.load_wheel_modes(path)); got "
                                            f"{type(self.wheel_modes).__name__} {self.wheel_modes!r:.60}")
        _check_bool("stationary", self.stationary)
        try:
            if isinstance(self.diameter, (str, bytes)):
                raise TypeError
            diameter = float(self.diameter)
        except (TypeError, ValueError):
            raise ModelError("diameter", f"must be a number [m], got {self.diameter!r}") from None
        if not (np.isfinite(diameter) and 0.3 <= diameter <= 1.5):
            raise ModelError("diameter", f"wheel diameter must be 0.3-1.5 m, got {self.diameter!r}")
        zeta = np.asarray(self.wheel_modes["damping_ratio"].values, dtype=float)
        if np.any(~np.isfinite(zeta)):
            raise ModelError("wheel_modes", "damping ratios missing (NaN): apply the paper's rules with "
                                            "workbench.physics.wheel.with_paper_rules(modes) or give them")

    # ------------------------------------------------------------------ the operating point
    @property
    def speed(self) -> float:
        """Rolling speed V [m/s] (from the creep law)."""
        return float(self.creep.speed)

    @property
    def wheel_load(self) -> float:
        """Quasi-static normal contact force F3 = Q [N] (from the creep law)."""
        return float(self.creep.wheel_load)

    @property
    def radius(self) -> float:
        """Wheel (rolling) radius R = D/2 [m]; Omega = V/R."""
        return self.diameter / 2.0

    def replace(self, **changes) -> "SquealCase":
        """A copy with parts replaced.

        Parameters
        ----------
        **changes
            Fields of the case, and the shortcuts ``speed`` [m/s] and ``wheel_load`` [N] (routed to the creep law;
            the wheel load also to the contact) and ``kh`` [N/m] (to the contact).

        Returns
        -------
        SquealCase
            The modified copy (this case is unchanged).
        """
        creep, contact = self.creep, self.contact
        if "speed" in changes:
            creep = creep.replace(speed=changes.pop("speed"))
        if "wheel_load" in changes:
            load = changes.pop("wheel_load")
            creep = creep.replace(wheel_load=load)
            contact = contact.replace(wheel_load=load)
        if "kh" in changes:
            contact = contact.replace(kh=changes.pop("kh"))
        changes.setdefault("creep", creep)
        changes.setdefault("contact", contact)
        return dataclasses.replace(self, **changes)

    def summary(self) -> dict:
        """The case in a few numbers.

        Returns
        -------
        dict
            ``diameter [m]``, ``speed [m/s]``, ``wheel_load [N]``, ``kh [N/m]``, ``kl1 [N/m]``, ``modes``,
            ``stationary``, ``wheel_modes_source``.
        """
        return {"diameter [m]": self.diameter, "speed [m/s]": self.speed, "wheel_load [N]": self.wheel_load,
                "kh [N/m]": float(self.contact.kh), "kl1 [N/m]": float(self.contact.k_longitudinal),
                "modes": int(self.wheel_modes.sizes["mode"]), "stationary": self.stationary,
                "wheel_modes_source": self.wheel_modes.attrs.get("source", "(in memory)")}

    def summary_attrs(self) -> dict:
        """The summary as dataset attributes.

        Returns
        -------
        dict
            ``case_<name>`` -> text, e.g. ``case_kh``.
        """
        return {"case_" + k.split(" ")[0]: str(v) for k, v in self.summary().items()}

    # ------------------------------------------------------------------ the mobility
    @cached_property
    def mobility_operator(self) -> ContactMobility:
        """The contact as the squeal functions see it (built once per case).

        Returns
        -------
        ContactMobility
            Wheel modal model, rotation (V, R or non-rotating), contact springs and track.
        """
        rotation = {"stationary": True} if self.stationary else {"speed": self.speed, "radius": self.radius}
        return ContactMobility(WheelModes.from_dataset(self.wheel_modes), self.contact, self.track, **rotation)

    def mobility(self, frequency) -> xr.Dataset:
        """Wheel, rail, contact and total contact mobilities (physics.assembly).

        Parameters
        ----------
        frequency : array_like
            Strictly increasing frequencies [Hz] > 0.

        Returns
        -------
        xarray.Dataset
            Complex Y11..Y33 [m/(N s)] over (component, frequency).
        """
        return self.mobility_operator.dataset(frequency)

    def mobility_matrix(self, frequency, component: str = "total") -> np.ndarray:
        """The mobility matrix of one component without the xarray wrapping.

        Parameters
        ----------
        frequency : array_like
            Strictly increasing frequencies [Hz] > 0.
        component : str
            ``wheel``, ``rail``, ``contact`` or ``total``.

        Returns
        -------
        numpy.ndarray
            Complex (3, 3, F) [m/(N s)].
        """
        return self.mobility_operator(frequency, component)

    # ------------------------------------------------------------------ the squeal model (workbench.squeal)
    def loop_gain(self, frequency, creepage, phi=None, dmu_df3: float = 0.0) -> xr.Dataset:
        """Loop gain H and Terms 1-3 (Eq. 11; Eq. 17 with ``phi``) over (creepage, frequency).

        Parameters
        ----------
        frequency : array_like
            Strictly increasing frequencies [Hz] > 0.
        creepage : float or array_like
            Creepages [1] (fraction).
        phi : float, optional
            Resultant creep-force direction [rad] (Sec. 7).
        dmu_df3 : float
            d mu1/d f3 [1/N] of Eq. 10.

        Returns
        -------
        xarray.Dataset
            :func:`workbench.squeal.loopgain.loop_gain_dataset`.
        """
        op = operator_from_mobility(self.mobility(frequency), phi)
        return loop_gain_dataset(op, self.creep, creepage, dmu_df3=dmu_df3, phi=phi)

    def feature_grid(self, **options) -> FeatureGrid:
        """The feature grid of the refined methods.

        Parameters
        ----------
        **options
            :func:`workbench.squeal.features.feature_grid` (``f_max``, ``base_step``, ...).

        Returns
        -------
        FeatureGrid
            The grid and its features.
        """
        return feature_grid(self.mobility_operator, **options)

    def stability_chart(self, creepage, method: str = "refined", **options) -> xr.Dataset:
        """The stability chart over a creepage sweep, with the case summary in its attrs.

        Parameters
        ----------
        creepage : array_like
            Distinct creepages [1] (fraction), 1-D.
        method : str
            ``refined`` or ``dense``.
        **options
            :func:`workbench.squeal.stability.stability_chart` (``f_max``, ``squeal_band``, ``progress``, ...).

        Returns
        -------
        xarray.Dataset
            Instabilities, ``dominant_mode``, ``dominant_squeal_mode`` (squeal.stability).
        """
        return stability_chart(self.mobility_operator, self.creep, creepage, method=method,
                                          attrs=self.summary_attrs(), **options)

    def mechanism(self, **options) -> xr.Dataset:
        """Sec. 6 instability mechanism (Bode data of -Y31/Y33, -alpha31, alpha33; f3/f1; energy flow).

        Parameters
        ----------
        **options
            :func:`workbench.squeal.mechanism.mechanism` (``frequency``, ``creepage``, ``mode``, ``wave``, ...).

        Returns
        -------
        xarray.Dataset
            The Bode data and the attrs of squeal.mechanism.
        """
        return mechanism(self.mobility_operator, self.creep, **options)

    def term_bode(self, **options) -> xr.Dataset:
        """Fig. 11: the Terms of Eq. 11 over frequency.

        Parameters
        ----------
        **options
            :func:`workbench.squeal.mechanism.term_bode` (``creepage``, ``window``, ``df``).

        Returns
        -------
        xarray.Dataset
            The term Bode data of squeal.mechanism.
        """
        return term_bode(self.mobility_operator, self.creep, **options)

    def unstable_frequency(self, **options) -> dict:
        """The contact-coupled Nyquist crossing of one travelling wave.

        Parameters
        ----------
        **options
            :func:`workbench.squeal.mechanism.unstable_frequency` (``creepage``, ``mode``, ``wave``, ...).

        Returns
        -------
        dict
            Frequency [Hz], loop gain, attribution (squeal.mechanism).
        """
        return unstable_frequency(self.mobility_operator, self.creep, **options)

    def _rotating(self, stationary: bool | None) -> "SquealCase":
        if stationary is not None:
            _check_bool("stationary", stationary)
        if stationary is None or bool(stationary) == bool(self.stationary):
            return self
        return self.replace(stationary=bool(stationary))

    def direction_map(self, phi=None, mu=None, stationary: bool | None = None, **options) -> xr.Dataset:
        """Fig. 21: dominant mode over resultant creep-force direction and friction (Eq. 18).

        Parameters
        ----------
        phi : array_like, optional
            Directions [rad] (default 0-359 deg in 1 deg steps).
        mu : array_like, optional
            Friction levels [1] (default 0-0.7).
        stationary : bool, optional
            None keeps the case's rotation; True/False: the non-rotating / rotating wheel.
        **options
            :func:`workbench.squeal.directions.direction_map` (``f_max``, ``method``, ...).

        Returns
        -------
        xarray.Dataset
            Over (phi [rad], mu): squeal.directions.direction_map.
        """
        kw = {k: v for k, v in (("phi", phi), ("mu", mu)) if v is not None}
        return direction_map(self._rotating(stationary).mobility_operator, **kw, **options)

    def direction_crossings(self, phi, stationary: bool | None = None, **options):
        """The Nyquist crossings of B_phi = -Y_3r/Y33 for every direction (Eq. 18).

        Parameters
        ----------
        phi : array_like
            Directions [rad].
        stationary : bool, optional
            None keeps the case's rotation; True/False: the non-rotating / rotating wheel.
        **options
            :func:`workbench.squeal.directions.direction_crossings` (``method``, ``positive_only``, ...).

        Returns
        -------
        pandas.DataFrame
            One row per crossing (squeal.directions).
        """
        return direction_crossings(self._rotating(stationary).mobility_operator, phi, **options)

    # ------------------------------------------------------------------ one-at-a-time sensitivity
    def perturbed(self, parameter, factor: float) -> "SquealCase":
        """A copy of the case with one parameter multiplied by a factor (the case itself is unchanged).

        Parameters
        ----------
        parameter : str or Parameter
            ``kh``, ``speed``, ``wheel_load``, ``damping`` or a modal parameter such as ``psi1(2,C)``
            (:class:`workbench.squeal.sensitivity.Parameter`).
        factor : float
            The factor [1].

        Returns
        -------
        SquealCase
            The modified copy.
        """
        p = parameter if isinstance(parameter, Parameter) else Parameter.parse(parameter)
        factor = float(factor)
        if p.modal:
            return self.replace(wheel_modes=scale_modes(self.wheel_modes, p, factor))
        if p.quantity == "kh":
            return self.replace(kh=float(self.contact.kh) * factor)
        if p.quantity == "speed":
            return self.replace(speed=self.speed * factor)
        return self.replace(wheel_load=self.wheel_load * factor)

    def parameter_value(self, parameter) -> tuple[float, str]:
        """The case's value of a sensitivity parameter.

        Parameters
        ----------
        parameter : str or Parameter
            As :meth:`perturbed`.

        Returns
        -------
        tuple
            (value, unit); raises :class:`workbench.squeal.sensitivity.MissingMode` when the mode is not in the
            wheel modal model.
        """
        p = parameter if isinstance(parameter, Parameter) else Parameter.parse(parameter)
        if p.modal:
            return modal_value(self.wheel_modes, p)
        return {"kh": (float(self.contact.kh), "N/m"), "speed": (self.speed, "m/s"),
                "wheel_load": (self.wheel_load, "N")}[p.quantity]

    def sensitivity(self, creepage=DEFAULT_CREEPAGE, factors=DEFAULT_FACTORS,
                    parameters=None, track=TRACK, progress: Callable | None = None,
                    **chart_options) -> SensitivityResult:
        """One-at-a-time sensitivity of the dominance regions (squeal.sensitivity).

        Parameters
        ----------
        creepage : array_like
            The sweep [1] (fraction).
        factors : sequence of float
            Positive factors [1] (factor 1, the base run, is added).
        parameters : str or sequence of str, optional
            Parameter names (default :data:`workbench.squeal.sensitivity.PARAMETERS`).
        track : sequence of str
            Labels tracked in the summary.
        progress : callable, optional
            ``progress(done, total, text)`` after every chart.
        **chart_options
            Passed to :meth:`stability_chart` (``method``, ``f_max``, ``squeal_band``, ...).

        Returns
        -------
        SensitivityResult
            Regions, summary, notes and charts.
        """
        lam = np.atleast_1d(np.asarray(creepage, dtype=float))

        def chart(p, factor):
            case = self if p is None else self.perturbed(p, factor)
            return case.stability_chart(lam, **chart_options)

        return sensitivity(chart, self.parameter_value, parameters, factors, track, progress)


def default_wheel_modes() -> xr.Dataset:
    """The shipped FE-derived wheel modal model of wheel type A, 916 mm.

    Returns
    -------
    xarray.Dataset
        ``data/wheel/wheel_modes_type_A_916mm.csv`` (``load_wheel_modes``).
    """
    if not DEFAULT_WHEEL_MODES.exists():
        raise ModelError("wheel_modes", "no default wheel modal model is shipped (the FE-derived model is expected "
                                        f"at {DEFAULT_WHEEL_MODES}); pass "
                                        "wheel_modes=workbench.load_wheel_modes(path) explicitly")
    if DEFAULT_WHEEL_MODES == _SHIPPED_WHEEL_MODES:
        # read by its registry name at every call: hash-checked now, WORKBENCH_DATA_DIR as it is set now
        return load_wheel_modes(datasets.fetch(WHEEL_MODES_NAME))
    return load_wheel_modes(DEFAULT_WHEEL_MODES)


def paper_case(**overrides) -> SquealCase:
    """The paper's case (Tables 1-2, Secs. 3.1, 4.2-4.4) with any part replaced.

    Parameters
    ----------
    **overrides
        ``wheel_modes`` (a ``load_wheel_modes`` dataset or the path of such a CSV file; default: the shipped FE
        model), ``creep`` (CreepLaw),
        ``contact`` (ContactParams), ``track`` (TrackParams), ``diameter`` [m], ``stationary``, and the shortcuts
        ``kh`` [N/m], ``speed`` [m/s], ``wheel_load`` [N].

    Returns
    -------
    SquealCase
        The case.
    """
    unknown = set(overrides) - {f.name for f in dataclasses.fields(SquealCase)} - set(_SHORTCUTS)
    if unknown:
        raise ModelError(sorted(unknown)[0], "unknown part of the case; known: wheel_modes, creep, contact, track, "
                                             "diameter, stationary, kh, speed, wheel_load")
    modes = overrides.pop("wheel_modes", None)
    if isinstance(modes, (str, os.PathLike)):
        modes = load_wheel_modes(modes)        # a path: loaded (and validated) here
    base = SquealCase(wheel_modes=modes if modes is not None else default_wheel_modes(),
                      creep=overrides.pop("creep", None) or CreepLaw.from_toml(),
                      contact=overrides.pop("contact", None) or ContactParams.from_toml(case="high"),
                      track=overrides.pop("track", None) or TrackParams.from_toml(),
                      diameter=overrides.pop("diameter", PAPER_DIAMETER),
                      stationary=overrides.pop("stationary", False))
    return base.replace(**overrides) if overrides else base
