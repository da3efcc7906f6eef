"""Instability mechanism at the contact (paper Sec. 6, Eqs. 15/16; Sec. 5.2, Fig. 11; Figs. 17 and 18).

Functions
---------
``mechanism(mobility, creep, frequency=None, creepage=None, window=None, df=0.01)``
    Bode data of ``B = -Y31/Y33`` (the force ratio f3/f1 of Eq. 15 and the constant-friction loop gain per unit
    friction, Eq. 16), of ``-alpha31`` and of ``alpha33`` (receptances, alpha = Y / (i omega)) around an unstable
    frequency, with the phase relations and the energy-flow sign at that frequency in ``attrs``.
``term_bode(mobility, creep, creepage=None, window=(4170, 4210), df=0.01)``
    Fig. 11: Terms 1, 2, 1+2, 3 and 1+2+3 of Eq. 11 (magnitude, phase) over frequency, and their values at the
    wave resonances (maxima of |Y_w,11|) and at the anti-resonances of Y33 (contact-coupled resonances).
``unstable_frequency(mobility, creep, creepage, mode="(2,C)", wave="backward")``
    The contact-coupled instability of one travelling wave, found locally (see below).

Every frequency is attributed to a mode and wave by the one rule of :func:`workbench.squeal.features.attribute`
(the same as the stability charts' and the direction maps'), with the g, mu of the creepage.  Phases are in rad,
in (-pi, pi].

The unstable frequency, found locally
-------------------------------------
Nyquist crossings are where Im H changes sign; a crossing is unstable when Re H > 1 there (H real).  For a given
(mode, wave) the wave resonance ``f_w = f_mode -/+ n Omega / 2 pi`` (``workbench.physics.wheel``) is taken, H of
Eq. 11 at the creepage (default: the adhesion optimum, where g = 0 and H = Term 3 = mu1 B, Eq. 16) is evaluated on a
``df`` grid over ``[f_w - 5 Hz, f_w + 60 Hz]``, its Im H sign changes are refined on H recomputed from the mobility
operator (``features.refine_brackets``, to 1e-9 Hz), and among the crossings that the attribution gives to that
(mode, wave) the one with Re H > 1 closest to the first anti-resonance of |Y33| above ``f_w`` (the
contact-coupled resonance) is chosen (if none has Re H > 1, the one with the largest Re H > 0, flagged
``unstable = 0``).

Energy flow per cycle (closed phase loop of Sec. 6, constant friction)
----------------------------------------------------------------------
Round the loop of Eq. 11 at constant friction: a dynamic normal force f3 gives the friction force f1 = mu f3 in
phase (sliding; mu > 0 for positive creepage in our convention, see ``workbench.physics.wheel``); f1 produces the
normal relative displacement x3 = alpha31 f1 at the contact; a normal displacement that another force imposes
changes the normal contact force by f3' = -x3 / alpha33 (alpha33 being the receptance of the contact under f3).
The paper groups the minus sign with alpha31 ("the negative of the vertical/longitudinal receptance to correspond
with positive creepage in Fig. 3(b)") and reads the loop from a normal displacement: x3 -> f3 = x3 / alpha33 ->
f1 = mu f3 -> x3' = -alpha31 f1.  Either way the returned quantity per original one is

    x3' / x3 = f3' / f3 = mu (-alpha31) / alpha33 = -mu Y31 / Y33 = Term 3 = H (Eq. 16, constant friction)

(the i omega of alpha = Y / (i omega) cancels).  Its part in phase with x3 is ``Re(x3'/x3) |x3|``: the loop
interferes positively with the original normal vibration, i.e. the friction force feeds energy into it every
cycle, exactly when ``Re(mu (-alpha31/alpha33)) > 0`` -- for mu > 0 when the phases of -alpha31 and alpha33
differ by less than 90 deg.  ``energy_flow_sign = sign(Re Term 3)`` at the frequency.  At a Nyquist crossing
Term 3 is real: phase 0 deg (same phase of -alpha31 and alpha33, the paper's -90 deg / -90 deg at 4182.2 Hz)
means energy input, 180 deg an absorber; the vibration grows when, in addition, the gain |Term 3| exceeds 1.
With falling friction (Terms 1 and 2) the same argument applies to the whole H: ``loop_gain`` in attrs.
"""
from __future__ import annotations

import numpy as np
import xarray as xr
from scipy.optimize import minimize_scalar

from ..errors import ModelError
from ..physics.creep import CreepLaw
from . import features as F
from .features import attribute, mobility_at, wave_resonances
from .loopgain import creep_factors
from .system import MobilityOperator

__all__ = ["mechanism", "term_bode", "unstable_frequency", "phase", "FIG11_WINDOW"]

#: The frequency window [Hz] of the paper's Fig. 11 (around the (2,C) waves of its FE model).
FIG11_WINDOW = (4170.0, 4210.0)


def phase(z):
    """The phase of a complex quantity.

    Parameters
    ----------
    z : complex or array_like
        Complex values.

    Returns
    -------
    numpy.ndarray
        Phase [rad] in (-pi, pi].
    """
    return np.angle(z)


def _h_function(mobility, creep, creepage):
    """Array H(f) of Eq. 11 at one creepage (longitudinal), and its g, mu."""
    g, mu = creep_factors(creep, creepage)

    def h(f):
        op = F.operator_at(mobility, f)
        return op.A * g + op.B * mu
    return h, float(g), float(mu)


def _crossings(hfun, f, h):
    """Refined roots of Im H on the grid f (``features.refine_brackets`` on the analytic H, to 1e-9 Hz)
    -> (frequencies, H at them)."""
    im = h.imag
    idx = np.nonzero((im[:-1] > 0) != (im[1:] > 0))[0]
    roots, _ = F.refine_brackets(lambda x, k: hfun(x).imag, f[idx], f[idx + 1], im[idx], im[idx + 1], tol=1e-9)
    return roots, (hfun(roots) if roots.size else np.array([], dtype=complex))


def unstable_frequency(mobility: MobilityOperator, creep: CreepLaw, creepage=None, mode: str = "(2,C)",
                       wave: str = "backward", df: float = 0.01, span=(-5.0, 60.0)) -> dict:
    """The contact-coupled Nyquist crossing of one travelling wave, found locally (module doc).

    Parameters
    ----------
    mobility : MobilityOperator
        The contact.
    creep : CreepLaw
        The creep law.
    creepage : float, optional
        Creepage [1] (fraction); default the adhesion optimum.
    mode : str
        Mode label, e.g. ``(2,C)``.
    wave : str
        ``backward`` or ``forward`` (``standing`` is used for a non-rotating wheel).
    df : float
        Step [Hz] of the local grid.
    span : tuple of float
        The grid covers ``[f_w + span[0], f_w + span[1]]`` [Hz] around the wave resonance f_w.

    Returns
    -------
    dict
        ``frequency`` [Hz], ``loop_gain`` (complex H there), ``unstable`` (Re H > 1), ``mode``, ``wave``,
        ``wave_frequency`` [Hz], ``antiresonance`` [Hz] (first |Y33| minimum above the wave resonance),
        ``creepage`` [1], ``g`` [N s/m], ``mu`` [1].
    """
    if creepage is None:
        creepage = creep.optimum()[0]
    still = float(mobility.rotation_rate) == 0.0
    res = wave_resonances(mobility.modes, mobility.rotation_rate, -np.inf, np.inf, min_bandwidth=1e-3)
    sel = (res["mode"].to_numpy(str) == mode) & (res["wave"].to_numpy(str) == ("standing" if still else wave))
    if not np.any(sel):
        raise ModelError("mode", f"no wave {wave!r} of mode {mode!r} in the wheel modal model "
                                 f"(modes: {sorted(set(res['mode']))})")
    fw = float(res["frequency"].to_numpy(float)[sel][0])
    lo = max(fw + span[0], 1.0)
    f = np.arange(lo, fw + span[1], df)
    hfun, g, mu = _h_function(mobility, creep, creepage)
    h = hfun(f)
    mag = np.abs(mobility_at(mobility, f)["Y33"])
    above = np.nonzero(f > fw)[0]
    mins = above[1:-1][(mag[above[1:-1]] < mag[above[:-2]]) & (mag[above[1:-1]] <= mag[above[2:]])]
    f_anti = float(f[mins[0]]) if mins.size else fw
    roots, hr = _crossings(hfun, f, h)
    if roots.size:
        am, aw, _ = attribute(mobility, roots, g, mu)
        mine = (am == mode) & (aw == ("standing" if still else wave)) & (hr.real > 0)
        roots, hr = roots[mine], hr[mine]
    if roots.size == 0:
        hint = (" (positive creepage destabilises the backward wave, negative creepage the forward one, Sec. 5.2: "
                "try a negative creepage)") if (wave == "forward") == (creepage > 0) and not still else ""
        raise ModelError("frequency", f"the {mode} {wave} wave is not unstable at creepage {100 * creepage:.4f} %: "
                                      f"no Nyquist crossing with Re H > 0 attributed to it in {lo:.1f}-"
                                      f"{fw + span[1]:.1f} Hz{hint}; or give the frequency to analyse (--frequency "
                                      "HZ on the command line, frequency= in Python)")
    unstable = hr.real > 1
    if np.any(unstable):
        cand = np.nonzero(unstable)[0]
        k = cand[np.argmin(np.abs(roots[cand] - f_anti))]
    else:
        k = int(np.argmax(hr.real))
    return {"frequency": float(roots[k]), "loop_gain": complex(hr[k]), "unstable": bool(hr[k].real > 1),
            "mode": mode, "wave": wave, "wave_frequency": fw, "antiresonance": f_anti, "creepage": float(creepage),
            "g": g, "mu": mu}


def _bode_vars(name, z, long_name, units):
    return {name: ("frequency", z, {"long_name": long_name, "units": units}),
            f"{name}_magnitude": ("frequency", np.abs(z), {"long_name": f"|{long_name}|", "units": units}),
            f"{name}_phase": ("frequency", phase(z), {"long_name": f"phase of {long_name}", "units": "rad"})}


def mechanism(mobility: MobilityOperator, creep: CreepLaw, frequency=None, creepage=None, window=None,
              df: float = 0.01, mode: str = "(2,C)", wave: str = "backward") -> xr.Dataset:
    """Sec. 6 / Figs. 17-18: Bode data of B = -Y31/Y33, -alpha31 and alpha33 around an unstable frequency.

    Parameters
    ----------
    mobility : MobilityOperator
        The contact.
    creep : CreepLaw
        The creep law.
    frequency : float, optional
        Frequency [Hz]; refined to the nearest Im H = 0 crossing within +-1 Hz if there is one (else used as
        given).  None finds the contact-coupled instability of ``mode``/``wave`` with :func:`unstable_frequency`.
    creepage : float, optional
        Creepage [1] (fraction); default the adhesion optimum.
    window : tuple of float, optional
        (lo, hi) [Hz] of the Bode data; default f0 -/+ 20 Hz.
    df : float
        Step [Hz] of the Bode data.
    mode : str
        Mode label of the instability searched when ``frequency`` is None.
    wave : str
        ``backward`` or ``forward``, likewise.

    Returns
    -------
    xarray.Dataset
        Over ``frequency``: complex ``B``, ``neg_alpha31`` [m/N], ``alpha33`` [m/N] and ``H`` and their
        ``_magnitude`` / ``_phase`` [rad].  ``attrs``: ``frequency_unstable`` [Hz], ``creepage``, ``mu``, ``g``,
        ``loop_gain`` (Re H), ``loop_gain_imag``, ``unstable`` (0/1), ``phase_B``, ``phase_neg_alpha31``,
        ``phase_alpha33``, ``phase_difference`` (phase(-alpha31) - phase(alpha33), wrapped) [rad],
        ``force_ratio`` (|f3/f1| = |-Y31/Y33|, Eq. 15), ``term3`` (Re Term 3 = Re(-mu1 Y31/Y33)),
        ``energy_flow_sign`` (+1 energy into the normal vibration per cycle, -1 out; module doc), ``mode``,
        ``wave`` (attribution of the frequency).
    """
    if creepage is None:
        creepage = creep.optimum()[0]
    hfun, g, mu = _h_function(mobility, creep, creepage)
    info = {"frequency_requested": float("nan")}
    if frequency is None:
        found = unstable_frequency(mobility, creep, creepage, mode=mode, wave=wave, df=df)
        f0 = found["frequency"]
        info.update(search="unstable_frequency", wave_frequency=found["wave_frequency"],
                    antiresonance=found["antiresonance"])
    else:
        info["frequency_requested"] = float(frequency)
        fl = np.arange(frequency - 1.0, frequency + 1.0 + df / 2, df)
        roots, _ = _crossings(hfun, fl, hfun(fl))
        f0 = float(roots[np.argmin(np.abs(roots - frequency))]) if roots.size else float(frequency)
        info["search"] = "nearest Im H = 0 within 1 Hz" if roots.size else "as given"
    lo, hi = window if window is not None else (f0 - 20.0, f0 + 20.0)
    f = np.arange(max(lo, df), hi + df / 2, df)
    f = np.unique(np.concatenate([f, [f0]]))
    y = mobility_at(mobility, f)
    iw = 2j * np.pi * f
    b = -y["Y31"] / y["Y33"]
    na31 = -y["Y31"] / iw
    a33 = y["Y33"] / iw
    h = -(y["Y11"] - y["Y13"] * y["Y31"] / y["Y33"]) * g + mu * b
    data = {}
    data.update(_bode_vars("B", b, "-Y31/Y33 (f3/f1 of Eq. 15)", "1"))
    data.update(_bode_vars("neg_alpha31", na31, "-alpha31 (vertical/longitudinal receptance)", "m/N"))
    data.update(_bode_vars("alpha33", a33, "alpha33 (vertical point receptance)", "m/N"))
    data.update(_bode_vars("H", h, "loop gain H (Eq. 11)", "1"))
    ds = xr.Dataset(data, coords={"frequency": ("frequency", f, {"units": "Hz", "long_name": "frequency"})})
    k = int(np.argmin(np.abs(f - f0)))
    y0 = mobility_at(mobility, np.array([f0]))
    b0 = complex(-y0["Y31"][0] / y0["Y33"][0])
    iw0 = 2j * np.pi * f0
    na0, a0 = complex(-y0["Y31"][0] / iw0), complex(y0["Y33"][0] / iw0)
    h0 = complex(hfun(np.array([f0]))[0])
    t3 = mu * b0
    am, aw, _ = attribute(mobility, [f0], g, mu)
    dphi = (phase(na0) - phase(a0) + np.pi) % (2 * np.pi) - np.pi
    ds.attrs.update(info)
    ds.attrs.update(frequency_unstable=f0, index_unstable=k, creepage=float(creepage), mu=mu, g=g,
                    loop_gain=h0.real, loop_gain_imag=h0.imag, unstable=int(h0.real > 1 and abs(h0.imag) < 1e-6),
                    phase_B=float(phase(b0)), phase_neg_alpha31=float(phase(na0)),
                    phase_alpha33=float(phase(a0)), phase_difference=float(dphi),
                    force_ratio=abs(b0), term3=t3.real, energy_flow_sign=int(np.sign(t3.real)),
                    mode=str(am[0]), wave=str(aw[0]), stationary=int(float(mobility.rotation_rate) == 0.0),
                    description="Sec. 6 mechanism: Bode data of -Y31/Y33, -alpha31, alpha33 (Figs. 17, 18)")
    return ds


def _extrema(fun, f, kind):
    """Local maxima (kind='max') or minima of fun on grid f, refined by bounded minimisation over +-1 step."""
    v = fun(f)
    if kind == "max":
        v = -v
    idx = np.nonzero((v[1:-1] < v[:-2]) & (v[1:-1] <= v[2:]))[0] + 1
    out = []
    for i in idx:
        sgn = -1.0 if kind == "max" else 1.0
        r = minimize_scalar(lambda x: sgn * float(fun(np.array([x]))[0]), bounds=(f[i - 1], f[i + 1]),
                            method="bounded", options={"xatol": 1e-6})
        out.append(r.x)
    return np.asarray(out, dtype=float)


def term_bode(mobility: MobilityOperator, creep: CreepLaw, creepage=None, window=FIG11_WINDOW,
              df: float = 0.01) -> xr.Dataset:
    """Fig. 11: the Terms of Eq. 11 over frequency at one creepage, and their values at the wave resonances and
    at the contact-coupled resonances.

    Parameters
    ----------
    mobility : MobilityOperator
        The contact.
    creep : CreepLaw
        The creep law.
    creepage : float, optional
        Creepage [1] (fraction); default the steepest falling gradient of the law.
    window : tuple of float
        (lo, hi) [Hz] of the Bode data (default: Fig. 11's window).
    df : float
        Step [Hz].

    Returns
    -------
    xarray.Dataset
        Over ``frequency``: complex ``term1``, ``term2``, ``term12`` (1+2), ``term3``, ``H`` (1+2+3) and their
        ``_magnitude`` / ``_phase`` [rad].  Over dim ``resonance`` (local maxima of |Y_w,11| of the wheel in the
        window, refined): ``resonance_frequency`` [Hz] and ``<term>_phase_at_resonance`` [rad]; over dim
        ``antiresonance`` (local minima of |Y33| total, the contact-coupled resonances): ``antiresonance_frequency``
        [Hz], ``<term>_phase_at_antiresonance`` [rad] and ``<term>_at_antiresonance`` (complex); both with
        ``*_mode`` / ``*_wave`` attribution (``features.attribute``: for the resonances applied to Y_w,11, for the
        anti-resonances to H at ``creepage``).
    """
    if creepage is None:
        creepage = creep.steepest_falling_gradient()[0]
    g, mu = creep_factors(creep, creepage)
    g, mu = float(g), float(mu)
    lo, hi = window
    f = np.arange(max(lo, df), hi + df / 2, df)

    def terms(ff):
        y = mobility_at(mobility, ff)
        t1 = -y["Y11"] * g
        t2 = y["Y13"] * y["Y31"] / y["Y33"] * g
        t3 = -mu * y["Y31"] / y["Y33"]
        return {"term1": t1, "term2": t2, "term12": t1 + t2, "term3": t3, "H": t1 + t2 + t3}

    names = {"term1": "Term 1: -Y11 g (falling friction, longitudinal dynamics)",
             "term2": "Term 2: Y13 Y31/Y33 g (falling friction, cross-coupling)",
             "term12": "Terms 1 + 2", "term3": "Term 3: -mu1 Y31/Y33 (mode coupling)",
             "H": "Terms 1 + 2 + 3 (loop gain H, Eq. 11)"}
    t = terms(f)
    data = {}
    for k, z in t.items():
        data.update(_bode_vars(k, z, names[k], "1"))
    ds = xr.Dataset(data, coords={"frequency": ("frequency", f, {"units": "Hz", "long_name": "frequency"})})

    def yw11(ff):
        return np.abs(mobility_at(mobility, ff, component="wheel")["Y11"])

    def y33(ff):
        return np.abs(mobility_at(mobility, ff)["Y33"])

    # attribution (features.attribute, first-order change of the quantity): a maximum of |Y_w,11| is a feature
    # of Y_w,11 (gradient dY_w,11/dY11 = 1); an anti-resonance of Y33 is where H crosses, attributed as H
    for dim, fun, kind, grad in (("resonance", yw11, "max", {"Y11": 1.0}), ("antiresonance", y33, "min", None)):
        fr = _extrema(fun, f, kind)
        ds = ds.assign_coords({dim: np.arange(fr.size)})
        ds[f"{dim}_frequency"] = (dim, fr, {"units": "Hz", "long_name": ("maximum of |Y_w,11| (wave resonance)"
                                                                        if kind == "max" else
                                                                        "minimum of |Y33| (contact-coupled "
                                                                        "resonance)")})
        am, aw = (attribute(mobility, fr, g, mu, gradient=grad)[:2] if fr.size
                  else (np.array([], dtype=object),) * 2)
        ds[f"{dim}_mode"] = (dim, np.asarray(am, dtype=str))
        ds[f"{dim}_wave"] = (dim, np.asarray(aw, dtype=str))
        tv = terms(fr) if fr.size else {k: np.array([], dtype=complex) for k in names}
        for k, z in tv.items():
            ds[f"{k}_phase_at_{dim}"] = (dim, phase(z), {"units": "rad", "long_name": f"phase of {names[k]}"})
            ds[f"{k}_at_{dim}"] = (dim, z, {"units": "1", "long_name": names[k]})
    ds.attrs.update(creepage=float(creepage), g=g, mu=mu, stationary=int(float(mobility.rotation_rate) == 0.0),
                    gradient=float(creep.gradient(creepage)),
                    description="Fig. 11: Bode data of the terms of Eq. 11")
    return ds
