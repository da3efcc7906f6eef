"""Total contact mobility at the wheel-rail contact: ``Y_ij = Y_w,ij + Y_r,ij + Y_c,ij`` (paper Sec. 4.1, below
Eq. 10), as an ``xr.Dataset`` over ``frequency`` with a ``component`` dimension (wheel, rail, contact, total) and
all nine direction pairs Y11..Y33 [m/(N s)].

Conventions (directions, signs, doublets) are those of :mod:`workbench.physics.wheel`.  The rail is a point
mobility matrix with zero cross terms (paper: Y_r,31 = 0, Sec. 4.3) and so is the contact (Y_c,31 = 0, Sec. 4.4).
FRF form conversion (mobility/receptance/accelerance) is :func:`workbench.units.convert_frf`; :func:`to_form`
applies it to a whole dataset.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import xarray as xr

from .. import units
from ..errors import ModelError
from .contact import ContactParams
from .panel_rows import wheel_mobility_panels
from .rail import TrackParams, longitudinal_point_mobility, rail_mobility, vertical_point_mobility
from .wheel import PAIRS, WheelRows, wheel_mobility, wheel_mobility_rows

__all__ = ["COMPONENTS", "contact_mobility", "mobility_matrices", "to_form", "RailTable", "total_mobility_rows"]

COMPONENTS = ("wheel", "rail", "contact", "total")
_NAMES = {1: "longitudinal", 2: "lateral", 3: "vertical"}


def mobility_matrices(frequency, wheel_modes, contact: ContactParams, track: TrackParams, *, speed=None,
                      radius=None, stationary: bool = False) -> np.ndarray:
    """The wheel, rail, contact and total mobility matrices (the numpy core of :func:`contact_mobility`).

    Parameters
    ----------
    frequency : array_like
        Frequency grid [Hz] (F,), > 0 and strictly increasing.
    wheel_modes : xarray.Dataset or WheelModes
        The wheel modal model.
    contact : ContactParams
        The contact springs.
    track : TrackParams
        The track.
    speed : float
        Rolling speed V [m/s].
    radius : float
        Rolling radius R [m].
    stationary : bool
        The non-rotating wheel (instead of speed and radius).

    Returns
    -------
    numpy.ndarray
        Complex (4, 3, 3, F) [m/(N s)]: components in the order of :data:`COMPONENTS`.
    """
    f = np.asarray(frequency, dtype=float)
    yw = wheel_mobility(f, wheel_modes, speed, radius, stationary=stationary)     # validates the grid
    yr = rail_mobility(f, track)
    yc = contact.mobility(f)
    stack = np.stack([yw, yr, yc, yw + yr + yc])
    if not np.all(np.isfinite(stack)):
        raise ModelError("mobility", "the contact mobility is not finite for these inputs")
    return stack


def contact_mobility(frequency, wheel_modes, contact: ContactParams, track: TrackParams, *, speed=None,
                     radius=None, stationary: bool = False) -> xr.Dataset:
    """Wheel (Eqs. 1-4), rail (Sec. 4.3) and contact-spring (Sec. 4.4) mobilities and their sum (Sec. 4.1).

    Parameters
    ----------
    frequency : array_like
        Frequency grid [Hz], > 0 and strictly increasing.
    wheel_modes : xarray.Dataset or WheelModes
        The wheel modal model (:func:`workbench.io.load_wheel_modes`).
    contact : ContactParams
        The contact springs.
    track : TrackParams
        The track.
    speed : float
        Rolling speed V [m/s].
    radius : float
        Rolling radius R [m]; Omega = V / R.
    stationary : bool
        The non-rotating wheel (instead of speed and radius).

    Returns
    -------
    xarray.Dataset
        Complex Y11..Y33 [m/(N s)] over (component, frequency), component = wheel, rail, contact, total.
    """
    f = np.asarray(frequency, dtype=float)
    stack = mobility_matrices(f, wheel_modes, contact, track, speed=speed, radius=radius, stationary=stationary)
    ds = xr.Dataset(
        {f"Y{i}{j}": (("component", "frequency"), stack[:, i - 1, j - 1],
                      {"units": "m/(N s)", "long_name": f"contact mobility: {_NAMES[i]} velocity per "
                                                        f"{_NAMES[j]} force"})
         for i in (1, 2, 3) for j in (1, 2, 3)},
        coords={"component": list(COMPONENTS), "frequency": ("frequency", f, {"units": "Hz",
                                                                             "long_name": "frequency"})})
    ds.attrs.update(quantity="mobility", convention="workbench.physics.wheel", kh=float(contact.kh),
                    rotation_rate=0.0 if stationary else float(speed) / float(radius),
                    speed=float("nan") if speed is None else float(speed),
                    wheel_radius=float("nan") if radius is None else float(radius))
    return ds


def to_form(ds: xr.Dataset, form: str) -> xr.Dataset:
    """Convert every Yij of a mobility dataset to another FRF form (:func:`workbench.units.convert_frf`).

    Parameters
    ----------
    ds : xarray.Dataset
        A mobility dataset (attrs ``quantity="mobility"``, e.g. from :func:`contact_mobility`).
    form : {"receptance", "mobility", "accelerance"}
        The target form.

    Returns
    -------
    xarray.Dataset
        Variables renamed Hij (receptance [m/N]), Yij (mobility [m/(N s)]) or Aij (accelerance [m/(N s^2)]).
    """
    if ds.attrs.get("quantity") != "mobility":
        raise ModelError("ds", "expected a mobility dataset (attrs quantity='mobility')")
    if form not in units.FRF_FORMS:
        raise ModelError("form", f"one of {units.FRF_FORMS}, got {form!r}")
    prefix, unit = {"receptance": ("H", "m/N"), "mobility": ("Y", "m/(N s)"),
                    "accelerance": ("A", "m/(N s^2)")}[form]
    out = xr.Dataset(coords=ds.coords, attrs={**ds.attrs, "quantity": form})
    for name in PAIRS:
        if name in ds:
            values = units.convert_frf(ds[name].values, ds["frequency"].values, "mobility", form)
            out[prefix + name[1:]] = (ds[name].dims, values, {**ds[name].attrs, "units": unit})
    return out


# ---------------------------------------------------------------------------------------------------------------
# Many operating points at once (batched kernels): the Eq. 11 pairs Y11, Y31 = -Y13, Y33 of the total mobility
# ---------------------------------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class RailTable:
    """The rail's Y11 and Y33 (Sec. 4.3) of one track tabulated on a uniform grid and interpolated by cubic splines
    (values and frequency derivatives at any points, any order); the rail is smooth on the scale of the step
    (the interpolation error is checked in the tests against :func:`workbench.physics.rail.rail_mobility`).

    Parameters
    ----------
    track : TrackParams
        The track.
    f_max : float
        Highest frequency of the table [Hz].
    step : float
        Grid step [Hz].
    """

    track: TrackParams
    f_max: float = 6500.0
    step: float = 0.25

    @cached_property
    def _splines(self):
        from scipy.interpolate import CubicSpline
        if not (self.step > 0 and self.f_max > 4 * self.step):
            raise ModelError("step", f"need 0 < step < f_max / 4, got step={self.step!r}, f_max={self.f_max!r}")
        f = np.arange(self.step / 4, self.f_max + 4 * self.step, self.step)
        s11 = CubicSpline(f, longitudinal_point_mobility(f, self.track))
        s33 = CubicSpline(f, vertical_point_mobility(f, self.track))
        # the spline's piecewise cubics (c0 s^3 + c1 s^2 + c2 s + c3, s = f - f_i) of both pairs side by side,
        # evaluated on the uniform grid by index arithmetic (no search)
        c = np.stack([s11.c, s33.c], axis=-1)                 # (4, N - 1, 2) complex
        return f, np.ascontiguousarray(np.moveaxis(c, 1, 0)).view(float).reshape(f.size - 1, 4, 4)

    @cached_property
    def _pair_tables(self) -> dict:
        c = self._splines[1]
        return {"Y11": np.ascontiguousarray(c[:, :, 0:2]), "Y33": np.ascontiguousarray(c[:, :, 2:4])}

    def _pair_table(self, name):
        return self._pair_tables[name]

    def __call__(self, frequency, derivative: bool = False, pairs=("Y11", "Y33")) -> dict:
        """The rail's point mobilities at some frequencies.

        Parameters
        ----------
        frequency : array_like
            Frequencies [Hz] within the table.
        derivative : bool
            Also the derivatives ``dY11``, ``dY33`` [m/(N s Hz)].
        pairs : sequence of str
            Which of ``Y11``, ``Y33``.

        Returns
        -------
        dict
            ``Y11``, ``Y33`` (and ``dY11``, ``dY33``) -> complex arrays like ``frequency`` [m/(N s)].
        """
        f = np.asarray(frequency, float)
        x, c = self._splines
        shape = f.shape
        f = f.ravel()
        i = np.clip(np.floor((f - x[0]) / self.step).astype(np.intp), 0, x.size - 2)
        s = (f - x[i])[:, None]
        names = [k for k in ("Y11", "Y33") if k in pairs]
        if len(names) == 2:
            ci = c[i]                                       # (P, 4 powers, [Re Y11, Im Y11, Re Y33, Im Y33])
        else:                                               # one pair: its own contiguous table (faster gather)
            ci = self._pair_table(names[0])[i]
        v = ((ci[:, 0] * s + ci[:, 1]) * s + ci[:, 2]) * s + ci[:, 3]
        out = {k: (v[:, 2 * j] + 1j * v[:, 2 * j + 1]).reshape(shape) for j, k in enumerate(names)}
        if derivative:
            d = (3.0 * ci[:, 0] * s + 2.0 * ci[:, 1]) * s + ci[:, 2]
            out.update({"d" + k: (d[:, 2 * j] + 1j * d[:, 2 * j + 1]).reshape(shape) for j, k in enumerate(names)})
        return out


def total_mobility_rows(frequency, row, wheels: WheelRows, k11, k33, rail: RailTable, *,
                        pairs=("Y11", "Y31", "Y33"), derivative: bool = False, panels=None) -> dict:
    """The Eq. 11 pairs of the total contact mobility ``Y = Y_w + Y_r + Y_c`` (Sec. 4.1) at points of many operating
    points at once: point p is evaluated with the wheel ``row[p]`` (:func:`workbench.physics.wheel.wheel_mobility_rows`,
    Eqs. 1-4), the shared rail (:class:`RailTable`, Sec. 4.3) and that row's contact springs (Sec. 4.4,
    ``Y_c = i omega / K``; the rail and the contact have no cross terms, so ``Y31 = Y_w,31``).

    Parameters
    ----------
    frequency : array_like
        Frequencies [Hz] > 0 (P,), any order.
    row : array_like of int
        The operating point of each frequency (P,).
    wheels : WheelRows
        The R wheel modal models.
    k11, k33 : array_like
        Longitudinal and normal contact stiffness of each row [N/m] (R,).
    rail : RailTable
        The track's rail mobilities.
    pairs : sequence of str
        Which of ``Y11``, ``Y31``, ``Y33``.
    derivative : bool
        Also the frequency derivatives (``dY11``, ...) [m/(N s Hz)].
    panels : workbench.physics.panel_rows.Panels, optional
        The wheel part of the points inside these panels (of ``wheels``) from the near/far split of
        :mod:`workbench.physics.panel_rows`; the exact modal sum elsewhere.

    Returns
    -------
    dict
        Pair name -> complex array (P,) [m/(N s)].
    """
    f = np.asarray(frequency, float).ravel()
    row = np.asarray(row, np.intp).ravel()
    if panels is None:
        y = wheel_mobility_rows(f, row, wheels, pairs=pairs, derivative=derivative)
    else:
        y = _wheel_on_panels(f, row, wheels, panels, pairs, derivative)
    yr = rail(f, derivative=derivative, pairs=pairs) if ("Y11" in pairs or "Y33" in pairs) else {}
    for name, k in (("Y11", k11), ("Y33", k33)):
        if name in pairs:
            inv_k = 1.0 / np.asarray(k, float)[row]
            y[name] = y[name] + yr[name] + 2j * np.pi * f * inv_k
            if derivative:
                y["d" + name] = y["d" + name] + yr["d" + name] + 2j * np.pi * inv_k
    return y


def _wheel_on_panels(f, row, wheels, panels, pairs, derivative):
    """The wheel part: panels where the points lie in one, the exact sum elsewhere."""
    pid = panels.locate(f, row)
    inside = pid >= 0
    if inside.all():
        return wheel_mobility_panels(panels, f, row, pid, pairs=pairs, derivative=derivative)
    y = wheel_mobility_rows(f[~inside], row[~inside], wheels, pairs=pairs, derivative=derivative)
    if not inside.any():
        return y
    yp = wheel_mobility_panels(panels, f[inside], row[inside], pid[inside], pairs=pairs, derivative=derivative)
    out = {}
    for k, v in y.items():
        a = np.empty(f.size, complex)
        a[~inside], a[inside] = v, yp[k]
        out[k] = a
    return out
