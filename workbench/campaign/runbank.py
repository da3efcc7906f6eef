"""The run bank: the squeal model run once per (event, input sample), reweighted for any hyperparameter value.

A calibration that reran the model for every proposed hyperparameter value would need thousands of campaign runs.
Instead (:func:`build_run_bank`) every event gets ``n_samples`` input vectors drawn from the BROAD proposal of the
uncertainty model (:mod:`.uncertainty`) by scrambled Sobol points (``scipy.stats.qmc.Sobol``, seeded per event),
and the batched kernel (``workbench.squeal.batch_charts``) gives the dominant squeal mode and frequency of every
(event, sample) row at every creepage of the uncertainty model's log-spaced grid.  For a hyperparameter vector
theta (:func:`predictive`):

* the importance weight of sample s of event i is ``w_is = prod_k p(x_isk | theta) / q(x_isk)`` over the
  calibrated inputs (self-normalised per event; Owen, *Monte Carlo theory, methods and examples*, 2013, Ch. 9);
* the creepage enters by quadrature: the log-normal's probability of each grid cell, ``q_c(theta)``;
* ``P(mode m | event i, theta) = sum_s w_is sum_c q_c [mode(i, s, c) = m]``; its sampling error is the
  delta-method standard error of a self-normalised estimate, ``sqrt(sum_s w_is^2 (h_ism - P_im)^2)`` with
  ``h_ism = sum_c q_c [mode(i, s, c) = m]``; the Kish effective sample size ``(sum w)^2 / sum w^2`` per event says
  how far theta is from the proposal.

Every target density is positive on the whole proposal support, so P = 0 only where no sample and no creepage of
the grid gives the mode.

The (event, sample) rows: the wheel modal model at the event's diameter (``workbench.wheel_model.sweep_modes``,
measured frequencies) with each mode's frequency times a log-normal error factor (measurement scatter for the
Table 2 modes, the FE's error for the others), damping times a log-normal factor (modes with damping >= 0.5, i.e.
(1,R) by the paper's rule, are kept), psi and modal mass moved to the sample's lateral contact position with the
FE's tread shapes (``workbench.wheelfe.tread``: the mass-normalised amplitude of the 916 mm FE shape at the
position, rescaled to the event's amplitude at the reference 105 mm), the (0,C) modal mass ``x J(D)/R(D)^2``, the
unobserved FE modes (n >= 2, not in Table 2) in or out of the model; the speed times a factor; kH from the load
law ``kH* (Q/Q*)^p`` (Q*, kH* the geometric means of the paper's two calibration points, Sec. 4.4) times
``exp(x)``; the half-axes as Q^(1/3) (Table 1); Kraft's mu0 and Polach's kS per sample.

The bank is cached on disk (``$WORKBENCH_CACHE_DIR/runbank`` or the OS cache, one ``.npz`` per key with a JSON
manifest holding its sha256; a file whose checksum does not match is recomputed, never used).  The key covers the
events' diameters, loads and speeds, the uncertainty file's sha256, ``n_samples``, ``seed``, the squeal model's
source and the FE sweep.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import datasets, paper
from ..errors import ModelError
from ..labels import STABLE, base_mode
from ..squeal import SQUEAL_BAND
from .uncertainty import CALIBRATED, UncertaintyModel

__all__ = ["RunBank", "Predictive", "build_run_bank", "predictive", "bank_batch", "draw_inputs", "kish_ess",
           "unobserved_labels", "cache_dir", "observation_bank", "unrecorded", "BANK_VERSION"]

BANK_VERSION = 1
_SCALARS = ("kh_exponent", "kh_scatter", "mu0", "contact_offset", "mode_0C_mass", "unobserved", "k_s", "speed")


def cache_dir() -> Path:
    """Directory of the run-bank cache: ``$WORKBENCH_CACHE_DIR/runbank`` or the OS cache's ``runbank``.

    Returns
    -------
    pathlib.Path
    """
    root = os.environ.get(datasets.ENV_CACHE_DIR)
    if root:
        return Path(root) / "runbank"
    import pooch
    return Path(pooch.os_cache("squeal-workbench")) / "runbank"


def kish_ess(weights, axis=-1) -> np.ndarray:
    """Kish's effective sample size ``(sum w)^2 / sum w^2`` of importance weights.

    Parameters
    ----------
    weights : array_like
        Non-negative weights.
    axis : int
        The sample axis.

    Returns
    -------
    numpy.ndarray
        ESS per row (between 1 and the number of samples).
    """
    w = np.asarray(weights, float)
    return w.sum(axis=axis) ** 2 / np.maximum((w * w).sum(axis=axis), 1e-300)


def unobserved_labels(labels, modal_test) -> tuple[str, ...]:
    """FE modes the modal test never reports: n >= 2 and not in Table 2 (``wheelfe.families``' rule, by label).

    Parameters
    ----------
    labels : sequence of str
        Mode labels of the modal model.
    modal_test : xarray.Dataset
        Table 2 (``workbench.paper.modal_test()``).

    Returns
    -------
    tuple of str
    """
    from ..labels import parse_mode_label
    table2 = {str(x) for x in modal_test["mode"].values}
    out = []
    for lab in labels:
        n = parse_mode_label(lab)[0]
        if n >= 2 and lab not in table2:
            out.append(lab)
    return tuple(out)


# ------------------------------------------------------------------------------------------------ inputs
def draw_inputs(model: UncertaintyModel, n_events: int, n_samples: int, measured, seed: int = 0) -> dict:
    """Per-event input samples from the proposal by scrambled Sobol points (one seeded sequence per event).

    Parameters
    ----------
    model : UncertaintyModel
        The uncertainty model.
    n_events : int
        Events E.
    n_samples : int
        Samples per event S (a power of 2 keeps the Sobol balance).
    measured : array_like of bool
        Per mode (M,): the frequency is measured (Table 2) or the FE's.
    seed : int
        Seed of the scrambling.

    Returns
    -------
    dict
        ``{input: (E, S)}`` for the scalar inputs (:data:`_SCALARS`), ``frequency`` and ``damping`` factors
        (E, S, M).
    """
    from scipy.stats import qmc
    measured = np.asarray(measured, bool)
    m = measured.size
    d = len(_SCALARS) + 2 * m
    U = np.empty((n_events, n_samples, d))
    for i in range(n_events):
        sob = qmc.Sobol(d, scramble=True, seed=np.random.default_rng([int(seed), i]))
        k = int(round(math.log2(n_samples)))
        U[i] = sob.random_base2(k) if 2 ** k == n_samples else sob.random(n_samples)
    U = np.clip(U, 1e-12, 1 - 1e-12)
    out = {name: model.proposal_ppf(name, U[..., j]) for j, name in enumerate(_SCALARS)}
    j0 = len(_SCALARS)
    fm = model.proposal_ppf("frequency_measured", U[..., j0:j0 + m])
    ff = model.proposal_ppf("frequency_fe", U[..., j0:j0 + m])
    out["frequency"] = np.where(measured[None, None, :], fm, ff)
    out["damping"] = model.proposal_ppf("damping", U[..., j0 + m:j0 + 2 * m])
    return out


_TREAD: dict = {}


def _tread_amplitudes(offsets: np.ndarray):
    """Mass-normalised FE amplitudes psi/sqrt(m) of the 916 mm wheel across the tread: (labels, offsets, u)."""
    key = tuple(np.round(offsets, 6))
    if key not in _TREAD:  # the tread shapes of the default modal model's FE (labels of sweep_modes)
        from ..wheel_model import tread_amplitudes
        _TREAD[key] = tread_amplitudes(offsets)
    return _TREAD[key]


def _move_contact(labels, psi, mass, offset, torsion):
    """psi at the rows' contact positions (module doc); psi (R, M, 3), mass (R, M), offset (R,) [m]."""
    e = 1e-4
    lo, hi = float(np.min(offset)) - e, float(np.max(offset)) + e
    grid = np.round(np.arange(math.floor(lo * 1e3) / 1e3, math.ceil(hi * 1e3) / 1e3 + 5e-4, 1e-3), 6)
    fe_labels, g, u = _tread_amplitudes(grid)
    ref = int(np.argmin(np.abs(g - float(paper.get("operating.contact_from_back_of_flange")))))
    pos = {lab: k for k, lab in enumerate(fe_labels)}
    j = np.clip(np.searchsorted(g, offset) - 1, 0, g.size - 2)
    t = np.clip((offset - g[j]) / (g[j + 1] - g[j]), 0.0, 1.0)
    out = psi.copy()
    for k, lab in enumerate(labels):
        if k == torsion or lab not in pos:
            continue
        uf = u[pos[lab]]                                  # (O, 3)
        at = (1 - t)[:, None] * uf[j] + t[:, None] * uf[j + 1]
        u_ref = uf[ref]
        u_row = psi[:, k] / np.sqrt(mass[:, k])[:, None]
        nref = np.linalg.norm(u_ref)
        if nref == 0:
            continue
        sign = np.where(u_row @ u_ref < 0, -1.0, 1.0)
        scale = np.linalg.norm(u_row, axis=1) / nref
        out[:, k] = (sign * scale)[:, None] * at * np.sqrt(mass[:, k])[:, None]
    return out


def _kh_law(q, p):
    """kH = kH* (Q/Q*)^p through the geometric mean of the paper's two calibration points (Sec. 4.4) [N/m]."""
    from ..physics.contact import kh_calibration
    (q1, k1), (q2, k2) = kh_calibration()
    qs, ks = math.sqrt(q1 * q2), math.sqrt(k1 * k2)
    return ks * (np.asarray(q, float) / qs) ** np.asarray(p, float)


def bank_batch(diameter, wheel_load, speed, inputs: dict, modal_test=None):
    """The (event, sample) rows as one ``ChartBatch`` (module doc), rows event-major.

    Parameters
    ----------
    diameter, wheel_load, speed : array_like
        Per event (E,): diameter [m], wheel load [N], speed [m/s].
    inputs : dict
        :func:`draw_inputs` output for E events.
    modal_test : xarray.Dataset, optional
        Table 2 (default ``workbench.paper.modal_test()``).

    Returns
    -------
    ChartBatch
        E * S rows.
    """
    from ..physics.contact import ContactParams, half_axes_from_load
    from ..physics.creep import CreepLaw
    from ..physics.rail import TrackParams
    from ..squeal.batch import ChartBatch
    from ..wheel_model import sweep_modes
    mt = paper.modal_test() if modal_test is None else modal_test
    d, q, v = (np.atleast_1d(np.asarray(x, float)) for x in (diameter, wheel_load, speed))
    E, S = inputs["mu0"].shape
    sm = sweep_modes("measured")
    labels = sm.labels
    t = sm.torsion
    at = sm.at(d)
    rep = lambda a: np.repeat(np.asarray(a), S, axis=0)  # noqa: E731
    freq = rep(at["frequency"]) * inputs["frequency"].reshape(E * S, -1)
    zeta0 = rep(at["damping_ratio"])
    zeta = np.where(zeta0 >= 0.5, zeta0, np.minimum(zeta0 * inputs["damping"].reshape(E * S, -1), 0.5))
    mass = rep(at["modal_mass"]).copy()
    psi = rep(at["psi"])
    J, R = rep(at["polar_inertia"]), rep(at["contact_radius"])
    x = {k: inputs[k].reshape(-1) for k in _SCALARS}
    mass[:, t] = x["mode_0C_mass"] * J / R ** 2
    psi = _move_contact(labels, psi, mass, x["contact_offset"], t)
    un = np.array([lab in set(unobserved_labels(labels, mt)) for lab in labels])
    active = np.ones(freq.shape, bool)
    active[:, un] = (x["unobserved"] > 0.5)[:, None]
    qq, dd = rep(q), rep(d)
    vv = rep(v) * x["speed"]
    kh = _kh_law(qq, x["kh_exponent"]) * np.exp(x["kh_scatter"])
    base_c, base_law = ContactParams(), CreepLaw()
    a0, b0 = half_axes_from_load(qq, base_c.a, base_c.b, paper.get("contact.table1.wheel_load"))
    # the rows' contacts and creep laws validated once as arrays, then split into the per-row objects
    contact = base_c.replace(kh=np.asarray(kh, float), a=np.asarray(a0, float), b=np.asarray(b0, float),
                             wheel_load=np.asarray(qq, float)).split()
    creep = base_law.replace(wheel_load=np.asarray(qq, float), speed=np.asarray(vv, float), a=np.asarray(a0, float),
                             b=np.asarray(b0, float), mu0=np.asarray(x["mu0"], float),
                             k_s=np.asarray(x["k_s"], float)).split()
    return ChartBatch(labels=labels, n=sm.n, frequency=freq, damping_ratio=zeta, modal_mass=mass, psi=psi,
                      speed=vv, radius=dd / 2.0, contact=contact, creep=creep, track=TrackParams.from_toml(),
                      active=active)


def _run_rows(batch, grid, f_max, band):
    from threadpoolctl import threadpool_limits

    from ..squeal.batch import batch_charts
    with threadpool_limits(limits=1):
        ch = batch_charts(batch, grid, method="fast", f_max=f_max, squeal_band=band)
    return (np.asarray(ch["dominant_squeal_mode"].values).astype(str),
            np.asarray(ch["dominant_squeal_frequency"].values, np.float32))


# ------------------------------------------------------------------------------------------------ the bank
@dataclass(frozen=True, eq=False)
class RunBank:
    """The model's runs of E events x S input samples x C creepages (module doc).

    Attributes
    ----------
    events : numpy.ndarray
        Event ids (E,).
    diameter, wheel_load, speed : numpy.ndarray
        Per event [m], [N], [m/s].
    modes : tuple of str
        Mode labels of the codes, ``"stable"`` last.
    code : numpy.ndarray
        (E, S, C) int16: the dominant squeal mode (index into ``modes``).
    frequency : numpy.ndarray
        (E, S, C) float32: its frequency [Hz] (NaN where stable).
    inputs : dict
        The sampled inputs (:func:`draw_inputs`).
    creepage : numpy.ndarray
        The creepage grid [1] (C,).
    elapsed_s : float
        Model run time [s] (0 when read from the cache).
    cache_file : str
        Where it is cached ("" if not).
    log_proposal : numpy.ndarray or None
        (E, S) log density of the distribution the calibrated inputs of each sample were drawn from, where it is
        not the uncertainty model's broad proposal (a targeted or combined bank, :mod:`.proposal`); None: the broad
        proposal (:meth:`UncertaintyModel.proposal_logpdf`).
    label_probability : numpy.ndarray or None
        (E, S, C, M) float32: for a bank seen through a campaign's assignment (:func:`observation_bank`), the
        probability of each label (``modes``) per run; ``code`` is then its most probable label.  None: the labels
        are ``code`` itself (one-hot).
    """

    events: np.ndarray
    diameter: np.ndarray
    wheel_load: np.ndarray
    speed: np.ndarray
    modes: tuple
    code: np.ndarray
    frequency: np.ndarray
    inputs: dict
    creepage: np.ndarray
    elapsed_s: float = 0.0
    cache_file: str = ""
    log_proposal: np.ndarray | None = None
    label_probability: np.ndarray | None = None

    @property
    def n_samples(self) -> int:
        """Samples per event."""
        return int(self.code.shape[1])

    def subset(self, rows) -> "RunBank":
        """The bank of some events.

        Parameters
        ----------
        rows : array_like of int
            Event indices.

        Returns
        -------
        RunBank
        """
        k = np.asarray(rows, int)
        return RunBank(self.events[k], self.diameter[k], self.wheel_load[k], self.speed[k], self.modes,
                       self.code[k], self.frequency[k], {n: a[k] for n, a in self.inputs.items()}, self.creepage,
                       self.elapsed_s, self.cache_file,
                       None if self.log_proposal is None else self.log_proposal[k],
                       None if self.label_probability is None else self.label_probability[k])


def unrecorded(modes) -> list[int]:
    """Indices of the outcomes a campaign does not score: ``unassigned`` (if present) and ``stable``.

    Parameters
    ----------
    modes : sequence of str
        A bank's mode labels (``stable`` last).

    Returns
    -------
    list of int
    """
    from .assignment import UNASSIGNED
    return [k for k, m in enumerate(modes) if m in (UNASSIGNED, STABLE)]


def observation_bank(bank: RunBank, assignment, frequency_sd: float = 0.0) -> RunBank:
    """The bank as the campaign would have recorded it: each run's squeal labelled by the campaign's assignment.

    The campaign's modes are labels that the mode assignment (``assignment.assign_modes``) gives to measured
    (frequency, diameter) pairs, and the modal test behind it sees only the Table 2 modes.  The model names the
    mode its loop gain attributes a crossing to, which may be a mode the modal test never reports (an unobserved
    (n,R)#2 FE mode) or a mode whose squeal frequency lies on another mode's line.  Compared label with label, a
    run whose (6,R)#2 squeals at the (2,C) frequency would count against an event recorded as (2,C) although
    the two are the same observation.  Here every run gets the probabilities of the labels its squeal would be
    recorded with (``assignment.label_probabilities``): its frequency scattered by ``frequency_sd`` (the
    recording scatter; the calibration uses the campaign's own bound, ``assignment.recording_scatter``: the
    model's frequency misfit is the likelihood's sigma_f, not a scatter of the recording) and labelled by the
    campaign's fitted assignment and its own decision rule -- the model's predictions and the campaign in one label
    space, by one rule.  The shares the rule leaves unassigned go to ``unassigned``; stable runs stay ``stable``.
    The campaign scores only its assigned events, so the likelihood and the predictions condition on a recorded
    run (squealing and assigned), as they condition on squeal (:func:`predictive`).

    Parameters
    ----------
    bank : RunBank
        The model's runs (codes of the model's modes).
    assignment : workbench.campaign.assignment.ModeAssignment
        The campaign's fitted assignment.
    frequency_sd : float
        sd [Hz] of a recorded frequency about the run's.

    Returns
    -------
    RunBank
        The same runs, frequencies and inputs; ``modes`` the assignment's candidate modes, ``unassigned`` and
        ``stable`` (last); ``label_probability`` (E, S, C, M) the label probabilities of each (event, sample,
        creepage), ``code`` the most probable label.
    """
    from .assignment import UNASSIGNED, label_probabilities
    stable = bank.code == bank.modes.index(STABLE)
    f = np.where(stable, np.nan, bank.frequency.astype(float))
    lp = label_probabilities(assignment, f, bank.diameter[:, None, None], frequency_sd)   # (E, S, C, K + 1)
    lp[~stable & ~np.isfinite(f), -1] = 1.0                           # a squeal without a frequency: unassigned
    LP = np.concatenate([lp, stable[..., None].astype(np.float32)], axis=-1)
    modes = tuple(assignment.components["mode"].astype(str)) + (UNASSIGNED, STABLE)
    code = LP.argmax(axis=-1).astype(np.int16)
    return RunBank(bank.events, bank.diameter, bank.wheel_load, bank.speed, modes, code, bank.frequency, bank.inputs,
                   bank.creepage, bank.elapsed_s, bank.cache_file, bank.log_proposal, LP)


def _key(d, q, v, model, n_samples, seed, f_max, band) -> str:
    from ..wheelfe.sweep import _code_only, _source_hash
    h = hashlib.sha256()
    for a in (d, q, v):
        h.update(np.ascontiguousarray(np.asarray(a, np.float64)).tobytes())
    h.update(f"{model.digest}|{n_samples}|{seed}|{f_max}|{tuple(band)}|{BANK_VERSION}|{_source_hash()}".encode())
    import inspect
    root = Path(__file__).resolve().parents[1]
    for p in sorted((root / "squeal").glob("*.py")) + sorted((root / "physics").glob("*.py")) + [
            root / "wheel_model.py", root / "campaign" / "uncertainty.py"]:
        h.update(_code_only(p.read_text(encoding="utf-8")).encode())   # a documentation edit keeps the cache
    for fn in (draw_inputs, _tread_amplitudes, _move_contact, _kh_law, bank_batch, _run_rows, unobserved_labels):
        h.update(_code_only(inspect.getsource(fn)).encode())           # the functions that make the runs
    h.update(repr(_SCALARS).encode())
    return h.hexdigest()[:24]


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _load_cached(path: Path, manifest: Path):
    if not (path.exists() and manifest.exists()):
        return None
    try:
        meta = json.loads(manifest.read_text())
        if meta.get("sha256") != _sha(path):
            return None
        z = np.load(path, allow_pickle=False)
        return z, meta
    except (OSError, ValueError, KeyError):
        return None


def build_run_bank(events, model: UncertaintyModel, *, n_samples: int = 64, seed: int = 0,
                   scheduler="threads", chunk_rows: int = 1024, cache: bool = True, f_max: float | None = None,
                   squeal_band=SQUEAL_BAND, modal_test=None, inputs: dict | None = None,
                   log_proposal: np.ndarray | None = None) -> RunBank:
    """Run the squeal model once per (event, input sample) over the creepage grid (module doc).

    Parameters
    ----------
    events : xarray.Dataset
        Over ``event``: ``diameter`` [m], ``wheel_load`` [N], optionally ``speed`` [m/s] (NaN: the paper's).
    model : UncertaintyModel
        The uncertainty model (its proposal and creepage grid).
    n_samples : int
        Input samples per event (>= 16; a power of 2 keeps the Sobol balance).
    seed : int
        Seed of the Sobol scrambling.
    scheduler : str or distributed.Client
        ``"threads"``, ``"processes"``, ``"sync"``, a distributed scheduler address or a ``Client``.
    chunk_rows : int
        Rows per task.
    cache : bool
        Read and write the on-disk cache.
    f_max : float, optional
        Highest frequency [Hz] (default the paper's analysed range).
    squeal_band : tuple of float
        The squeal band [Hz].
    modal_test : xarray.Dataset, optional
        Table 2 (which modes are measured, which are unobserved).
    inputs : dict, optional
        The input samples to run (the layout of :func:`draw_inputs`, ``n_samples`` per event) instead of the
        broad proposal's Sobol points (a targeted second bank, :func:`.proposal.targeted_inputs`); they enter the
        cache key.
    log_proposal : numpy.ndarray, optional
        (E, S) log density the calibrated ``inputs`` were drawn from (required with ``inputs``; stored in the
        bank for the importance weights).

    Returns
    -------
    RunBank
        The runs.
    """
    import dask

    from .runner import _client_for, _compute, _data
    if int(n_samples) < 16:
        raise ModelError("n_samples", f"need at least 16 input samples per event, got {n_samples!r}")
    f_max = float(paper.get("operating.frequency_max")) if f_max is None else float(f_max)
    ids = np.asarray(events["event"].values).astype(str)
    d = np.asarray(events["diameter"].values, float)
    q = np.asarray(events["wheel_load"].values, float)
    v = np.asarray(events["speed"].values, float) if "speed" in events else np.full(d.size, np.nan)
    v = np.where(np.isfinite(v), v, float(paper.get("operating.speed")))
    if not (np.isfinite(d).all() and np.isfinite(q).all() and (q > 0).all()):
        raise ModelError("events", "every event needs a finite diameter and a positive wheel load")
    mt = paper.modal_test() if modal_test is None else modal_test
    from ..wheel_model import sweep_modes
    labels = sweep_modes("measured").labels
    table2 = {str(x) for x in mt["mode"].values}
    measured = np.array([lab in table2 for lab in labels])
    grid = model.creepage_grid()
    key = _key(d, q, v, model, int(n_samples), int(seed), f_max, squeal_band)
    if inputs is None:
        inputs = draw_inputs(model, d.size, int(n_samples), measured, seed)
    else:
        if log_proposal is None:
            raise ModelError("log_proposal", "given inputs need the log density they were drawn from")
        h = hashlib.sha256(key.encode())
        for name in sorted(inputs):
            a = np.asarray(inputs[name], np.float64)
            if a.shape[:2] != (d.size, int(n_samples)):
                raise ModelError(f"inputs[{name!r}]", f"shape (E, S) = ({d.size}, {n_samples}) expected, got "
                                                      f"{a.shape}")
            h.update(name.encode() + np.ascontiguousarray(a).tobytes())
        key = "t" + h.hexdigest()[:23]
    path = cache_dir() / f"bank_{key}.npz"
    manifest = path.with_suffix(".json")
    if cache:
        hit = _load_cached(path, manifest)
        if hit is not None:
            z, meta = hit
            return RunBank(ids, d, q, v, tuple(meta["modes"]), z["code"], z["frequency"], inputs, grid, 0.0,
                           str(path), log_proposal)
    t0 = time.perf_counter()
    batch = bank_batch(d, q, v, inputs, mt)
    rows = batch.rows
    chunks = [np.arange(s, min(rows, s + int(chunk_rows))) for s in range(0, rows, int(chunk_rows))]
    client = _client_for(scheduler)
    tasks = [dask.delayed(_run_rows, pure=False)(_data(batch.subset(c)), grid, f_max, tuple(squeal_band))
             for c in chunks]
    try:
        results, _ = _compute(tasks, chunks, client, scheduler, None)
    finally:
        if client is not None and isinstance(scheduler, str):   # a client this call opened from an address
            client.close()
    labels_rc = np.concatenate([r[0] for r in results])
    freq = np.concatenate([r[1] for r in results])
    names, inverse = np.unique(labels_rc, return_inverse=True)      # the distinct labels, each mapped once
    base = [base_mode(x) for x in names]
    found = sorted(set(base) - {STABLE})
    modes = tuple(found) + (STABLE,)
    lookup = {m: k for k, m in enumerate(modes)}
    code = np.array([lookup[b] for b in base], np.int16)[inverse.ravel()].reshape(d.size, int(n_samples), grid.size)
    freq = freq.reshape(code.shape)
    elapsed = time.perf_counter() - t0
    if cache:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.stem + f".{os.getpid()}.tmp.npz")
        np.savez_compressed(tmp, code=code, frequency=freq)
        os.replace(tmp, path)
        manifest.write_text(json.dumps({"sha256": _sha(path), "modes": list(modes), "n_events": int(d.size),
                                        "n_samples": int(n_samples), "seed": int(seed),
                                        "uncertainty": model.file, "elapsed_s": elapsed}))
    return RunBank(ids, d, q, v, modes, code, freq, inputs, grid, elapsed, str(path) if cache else "",
                   log_proposal)


# ------------------------------------------------------------------------------------------------ reweighting
@dataclass(frozen=True, eq=False)
class Predictive:
    """Predictive mode probabilities of the bank's events at one hyperparameter vector.

    Attributes
    ----------
    modes : tuple of str
        Mode labels, ``"stable"`` last.
    probability : numpy.ndarray
        (E, M) P(mode | event, theta) [1]; rows sum to 1.
    se : numpy.ndarray
        (E, M) its sampling (importance-sampling) standard error [1].
    ess : numpy.ndarray
        (E,) Kish effective sample size of the importance weights (given squeal: of the recorded outcome's
        weights, :func:`predictive`).
    mode_frequency : numpy.ndarray
        (E, M) predicted frequency [Hz] of each mode where it dominates (NaN: never).
    theta : numpy.ndarray
        The hyperparameters.
    """

    modes: tuple
    probability: np.ndarray
    se: np.ndarray
    ess: np.ndarray
    mode_frequency: np.ndarray
    theta: np.ndarray

    def subset(self, rows) -> "Predictive":
        """The predictions of some events.

        Parameters
        ----------
        rows : array_like of int
            Event indices.

        Returns
        -------
        Predictive
        """
        k = np.asarray(rows, int)
        return Predictive(self.modes, self.probability[k], self.se[k], self.ess[k], self.mode_frequency[k],
                          self.theta)


def log_weights(bank: RunBank, model: UncertaintyModel, theta) -> np.ndarray:
    """Log importance weights (unnormalised) of the bank's samples at theta.

    Parameters
    ----------
    bank : RunBank
        The runs.
    model : UncertaintyModel
        The uncertainty model.
    theta : array_like
        (k,) hyperparameters.

    Returns
    -------
    numpy.ndarray
        (E, S) log weights.
    """
    theta = np.asarray(theta, float)
    lw = -proposal_log_density(bank, model)
    for inp, hyp in CALIBRATED.items():
        lw = lw + model.input_logpdf(inp, bank.inputs[inp], theta[model.index(hyp)])
    return lw


def proposal_log_density(bank: RunBank, model: UncertaintyModel) -> np.ndarray:
    """(E, S) log density the bank's calibrated inputs were drawn from (independent of theta): the bank's own
    ``log_proposal`` (a pooled bank) or the uncertainty model's proposal.

    Parameters
    ----------
    bank : RunBank
        The runs.
    model : UncertaintyModel
        The uncertainty model.

    Returns
    -------
    numpy.ndarray
        (E, S) log densities.
    """
    if bank.log_proposal is not None:
        return np.asarray(bank.log_proposal, float)
    return sum(model.proposal_logpdf(inp, bank.inputs[inp]) for inp in CALIBRATED)


def normalised_weights(bank: RunBank, model: UncertaintyModel, theta) -> np.ndarray:
    """Self-normalised importance weights per event (rows sum to 1).

    Parameters
    ----------
    bank : RunBank
        The runs.
    model : UncertaintyModel
        The uncertainty model.
    theta : array_like
        (k,) hyperparameters.

    Returns
    -------
    numpy.ndarray
        (E, S) weights.
    """
    lw = log_weights(bank, model, theta)
    lw -= lw.max(axis=1, keepdims=True)
    w = np.exp(lw)
    return w / w.sum(axis=1, keepdims=True)


def predictive(bank: RunBank, model: UncertaintyModel, theta, given_squeal: bool = False) -> Predictive:
    """P(mode | event, theta) by importance reweighting of the bank (module doc).

    Parameters
    ----------
    bank : RunBank
        The runs.
    model : UncertaintyModel
        The uncertainty model.
    theta : array_like
        (k,) hyperparameters.
    given_squeal : bool
        Condition on the event being recorded (a campaign records squeal events only, and scores only the events
        its assignment labels): the recorded modes' probabilities divided by ``1 - P(stable) - P(unassigned)``
        (``unassigned`` exists in an observation bank, :func:`observation_bank`), those two set to 0 -- except for
        an event that no sample makes a recorded squeal, which keeps its probabilities.  The ESS is then that of
        the recorded outcome: the Kish ESS of ``w_s r_s`` with ``r_s`` the sample's recorded share, since
        ``P(m | recorded) = sum_s (w_s r_s) (h_sm / r_s) / sum_s w_s r_s`` is a self-normalised estimate with those
        weights (an event most of whose weighted runs are stable rests on few recorded draws; one that no sample
        records has ESS 0, so the Monte Carlo shrinkage gives it the campaign share).

    Returns
    -------
    Predictive
        Probabilities, their standard errors, the ESS and the per-mode frequencies.
    """
    theta = np.asarray(theta, float)
    w = normalised_weights(bank, model, theta)                   # (E, S)
    qc = model.creepage_weights(theta)                           # (C,)
    E, S, C = bank.code.shape
    M = len(bank.modes)
    f = np.nan_to_num(bank.frequency.astype(float))
    if bank.label_probability is not None:                        # labels of an observation bank
        LP = bank.label_probability
        h = np.einsum("escm,c->esm", LP, qc)
        fw = np.einsum("esc,escm->em", (w[:, :, None] * f * qc[None, None, :]).astype(np.float32), LP)
    else:
        h = np.zeros((E, S, M))
        idx_e, idx_s = np.meshgrid(np.arange(E), np.arange(S), indexing="ij")
        for c in range(C):
            np.add.at(h, (idx_e, idx_s, bank.code[:, :, c]), qc[c])
        fw = np.zeros((E, M))
        for c in range(C):
            np.add.at(fw, (idx_e, bank.code[:, :, c]), w * qc[c] * f[:, :, c])
    # h (E, S, M): creepage share of each label per sample
    P = np.einsum("es,esm->em", w, h)
    se = np.sqrt(np.einsum("es,esm->em", w * w, (h - P[:, None, :]) ** 2))
    with np.errstate(invalid="ignore", divide="ignore"):
        mf = np.where(P > 0, fw / P, np.nan)
    mf[:, -1] = np.nan
    if given_squeal:
        gone = unrecorded(bank.modes)
        keep = [k for k in range(M) if k not in gone]
        sq = P[:, keep].sum(axis=1)               # the recorded share itself, not 1 - P(gone): no cancellation
        ok = sq > 1e-12
        scale = np.where(ok, 1.0 / np.where(ok, sq, 1.0), 1.0)[:, None]
        P = np.where(ok[:, None], P * scale, P)
        se = np.where(ok[:, None], se * scale, se)
        for k in gone:
            P[ok, k] = 0.0
            se[ok, k] = 0.0
        return Predictive(bank.modes, P, se, kish_ess(w * h[:, :, keep].sum(axis=2)), mf, theta)
    return Predictive(bank.modes, P, se, kish_ess(w), mf, theta)
