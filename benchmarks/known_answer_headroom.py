"""How much can ANY predictor of the mode from (diameter, wheel load) gain on the model-generated SYNTHETIC campaign?

The known-answer campaign (data/synthetic/model_campaign_events.csv) is scored in the assignment's labels: the
modes the frequency-based assignment gives the recorded squeal.  A predictor beats the class-frequency (majority)
baseline only by the information the labels carry about the covariates.  This script measures that headroom two
independent ways:

1. ``oracle``: the model at the generator's hidden TRUE hyperparameters, each event's inputs drawn directly from
   their true distributions (no importance weights: the effective sample size is ``--n-samples``), its squeal
   recorded with the generator's own 3 Hz scatter and labelled by the campaign's assignment (the exact observation
   model of the generator), conditioned on a recorded squeal; scored on the campaign's assigned events against the
   out-of-fold majority baseline.  It knows the truth and is fitted to nothing: what a calibrated model can reach
   from (D, Q), up to its Monte Carlo excess of about (K-1)/(2 n) nats for K labels and n recorded draws (run it at
   two ``--n-samples`` and extrapolate in 1/n).  It does not use an event's recorded speed (which carries the
   generator's speed factor): it predicts from (D, Q).
2. ``scan`` (``--scan``): large campaigns made by the generator at several true hyperparameter sets inside the
   declared ranges, assigned like ``workbench validate`` does; the 5-fold log-loss of the majority baseline and of a
   multinomial logistic on (D, Q, D^2, Q^2, DQ).  The logistic's gain is a lower bound on the covariates'
   information, free of any squeal-model Monte Carlo.

    .venv/bin/python benchmarks/known_answer_headroom.py [--n-samples 128] [--scan] [--scan-events 1000]
"""
from __future__ import annotations

import argparse
import importlib.util
import os
import time
import warnings

import numpy as np
import pandas as pd

#: True hyperparameter sets of the scan: one at a time moved from the generator's TRUTH, each inside its range.
#: (The creepage median 0.4 % needs about 55 000 draws for 1000 squeal events: some 10 minutes.)
SCAN = {"truth": {}, "p_unobserved 0.1": {"p_unobserved": 0.1}, "creepage median 0.4 %": {"creepage_median": 0.004},
        "creepage median 0.8 %": {"creepage_median": 0.008}, "creepage median 1.1 %": {"creepage_median": 0.011},
        "creepage log-sd 0.3": {"creepage_sigma": 0.3},
        "creepage log-sd 0.06, kH scatter 0.03": {"creepage_sigma": 0.06, "kh_scatter": 0.03},
        "contact 97 mm": {"contact_offset": 0.097}, "contact 114 mm": {"contact_offset": 0.114},
        "mu0 0.52": {"mu0": 0.52}, "mu0 0.74": {"mu0": 0.74}, "kH exponent 0.34": {"kh_exponent": 0.34}}


def _generator():
    from workbench import datasets
    spec = importlib.util.spec_from_file_location("gen", datasets.DATA_DIR / "synthetic" / "generate_model_campaign.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    return gen


def _log_loss(P, y):
    return float(-np.log(np.clip(P[np.arange(len(y)), y], 1e-15, 1.0)).mean())


def _oracle_chunk(args):
    """Per event of the chunk: the label probabilities (E_c, K + 1) summed over samples and creepage, the sum of the
    squared recorded shares over the samples (E_c,; for the Kish count of the shrinkage), and the true-mode weights
    ``{mode: (E_c,)}`` summed likewise."""
    d, w, n_samples, seed, assignment, theta = args
    from workbench import paper
    from workbench.campaign.assignment import label_probabilities
    from workbench.campaign.runbank import bank_batch, draw_inputs
    from workbench.campaign.uncertainty import load_uncertainty
    from workbench.squeal.batch import batch_charts
    from workbench.wheel_model import sweep_modes
    gen = _generator()
    model = load_uncertainty()
    table2 = {str(x) for x in paper.modal_test()["mode"].values}
    measured = np.array([lab in table2 for lab in sweep_modes("measured").labels])
    E, S = d.size, n_samples
    inputs = draw_inputs(model, E, S, measured, seed=seed)
    rng = np.random.default_rng(seed)
    for k, x in gen._target_draws(model, rng, E * S, theta).items():
        inputs[k] = x.reshape(E, S)
    v = np.full(E, float(paper.get("operating.speed")))
    grid = model.creepage_grid()
    q = model.creepage_weights(theta)
    ch = batch_charts(bank_batch(d, w, v, inputs), grid)
    f = ch["dominant_squeal_frequency"].values                      # (E*S, G), NaN where stable
    lab = label_probabilities(assignment, f, np.repeat(d, S)[:, None], gen.SCATTER_HZ)   # (E*S, G, K+1)
    qn = q / q.sum()
    lab = (lab * qn[None, :, None]).sum(axis=1).reshape(E, S, -1)                 # (E, S, K+1)
    r2 = (lab[:, :, :-1].sum(axis=2) ** 2).sum(axis=1)                             # sum_s r_s^2
    lab = lab.sum(axis=1)
    from workbench.labels import STABLE, base_mode
    m = ch["dominant_squeal_mode"].values.astype(str)               # (E*S, G)
    true = {}                                                       # true base mode -> (E,) weight
    for name in np.unique(m):
        if name != STABLE:
            true.setdefault(base_mode(name), np.zeros(E))
            true[base_mode(name)] += ((m == name) * qn[None, :]).sum(axis=1).reshape(E, S).sum(axis=1)
    return lab, r2, true


def oracle(n_samples: int, chunk: int = 10) -> None:
    """Part 1 (module doc)."""
    from concurrent.futures import ProcessPoolExecutor

    from workbench import datasets
    from workbench.campaign.scoring import majority_baseline
    from workbench.campaign.uncertainty import load_uncertainty
    from workbench.campaign.validate import validate
    gen = _generator()
    um = load_uncertainty()
    theta = np.array([gen.TRUTH[n] for n in um.names])
    res = validate(datasets.path("synthetic/model_campaign_events.csv"), progress=False, calibrate=False)
    sc = res.scored.scored
    asg = res.assigned.assignment
    modes = asg.components["mode"].astype(str).tolist()
    y_lab = sc["assigned_mode"].astype(str).to_numpy()
    classes = sorted(set(y_lab))
    d = sc["diameter [m]"].to_numpy(float)
    w = sc["wheel_load [N]"].to_numpy(float)
    t0 = time.perf_counter()
    jobs = [(d[i:i + chunk], w[i:i + chunk], n_samples, 7000 + i, asg, theta) for i in range(0, d.size, chunk)]
    with ProcessPoolExecutor(max_workers=min(2, os.cpu_count() or 1)) as ex:
        parts = list(ex.map(_oracle_chunk, jobs))
    acc = np.concatenate([p[0] for p in parts])
    r2 = np.concatenate([p[1] for p in parts])
    names = sorted({k for p in parts for k in p[2]})
    true = np.concatenate([np.column_stack([p[2].get(k, np.zeros(len(p[0]))) for k in names]) for p in parts])
    true /= np.maximum(true.sum(axis=1, keepdims=True), 1e-300)
    file_modes = sc["mode_in_file"].astype(str).to_numpy()
    print("true modes (before the assignment): campaign share vs the oracle's mean P(mode | squeal)")
    for k in names:
        print(f"  {k}: {np.mean(file_modes == k):.3f} vs {true[:, names.index(k)].mean():.3f}")
    recorded = acc[:, :len(modes)].sum(axis=1)
    print(f"events with no recorded draw: {int((recorded <= 0).sum())}")
    P = np.zeros((d.size, len(classes)))
    for j, c in enumerate(classes):
        P[:, j] = acc[:, modes.index(c)] / np.maximum(recorded, 1e-300)
    y = np.array([classes.index(c) for c in y_lab])
    print("assigned labels: campaign share vs the oracle's mean P(label | recorded)")
    for j, c in enumerate(classes):
        print(f"  {c}: {np.mean(y_lab == c):.3f} vs {P[:, j].mean():.3f}")
    maj = majority_baseline(y_lab, classes).probabilities
    print(f"  raw oracle log-loss {_log_loss(P, y):.3f} (Monte Carlo zeros at the 1e-15 floor: "
          f"{int((P[np.arange(y.size), y] == 0).sum())} events)")
    n = (recorded ** 2 / np.maximum(r2, 1e-300))[:, None]   # Kish count of the recorded outcome, as the calibrated
    P = (n * P + P.mean(axis=0)[None, :]) / (n + 1.0)       # predictions shrink (a = 1 towards the campaign share)
    lo, lm = _log_loss(P, y), _log_loss(maj, y)
    li = -np.log(np.clip(P[np.arange(y.size), y], 1e-15, 1)) + np.log(np.clip(maj[np.arange(y.size), y], 1e-15, 1))
    idx = np.random.default_rng(0).integers(0, y.size, size=(2000, y.size))
    boot = li[idx].mean(axis=1)
    print(f"oracle at TRUTH, {n_samples} direct samples per event, {y.size} assigned events, "
          f"{time.perf_counter() - t0:.0f} s, load average {os.getloadavg()}")
    print(f"  log-loss oracle (shrunk, a = 1) {lo:.3f}  majority (out-of-fold) {lm:.3f}  oracle - majority "
          f"{lo - lm:+.3f} [{np.percentile(boot, 2.5):+.3f}, {np.percentile(boot, 97.5):+.3f}] (paired bootstrap)")
    sing = [c for c in classes if (y_lab == c).sum() == 1]
    keep = ~np.isin(y_lab, sing)
    print(f"  without the {len(sing)} singleton labels {sing}: oracle {_log_loss(P[keep], y[keep]):.3f}  "
          f"majority {_log_loss(maj[keep], y[keep]):.3f}")
    print(f"  accuracy oracle {np.mean(P.argmax(axis=1) == y):.3f}  majority {np.mean(maj.argmax(axis=1) == y):.3f}")
    top = P[:, classes.index(pd.Series(y_lab).mode()[0])]
    print(f"  oracle probability of the majority label: mean {top.mean():.3f}, range {top.min():.3f}-{top.max():.3f}")


def scan(n_events: int) -> None:
    """Part 2 (module doc)."""
    import tempfile

    from workbench.campaign.scoring import logistic_baseline, majority_baseline
    from workbench.campaign.validate import assign_step, select_step
    gen = _generator()
    base = dict(gen.TRUTH)
    print(f"\nscan: {n_events} generated events per true hyperparameter set; 5-fold log-loss on the assigned labels")
    print("| true hyperparameters | assigned | largest label share | majority | logistic (D, Q) | logistic (D, Q, "
          "squares, DQ) | best gain |")
    print("|---|---|---|---|---|---|---|")
    for name, change in SCAN.items():
        gen.TRUTH = dict(base, **change)
        df = gen.campaign(seed=7, n_events=n_events)
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "events.csv")
            df.drop(columns=["mode"]).to_csv(path, index=False)
            sel = select_step(path)
            tab = assign_step(sel).table
        lab = tab.set_index("event")["mode"].astype(str)
        ev = df.set_index("event_id").loc[lab.index]
        y = lab.to_numpy()
        X = pd.DataFrame({"D": ev["diameter [mm]"].to_numpy(float), "Q": ev["wheel_load [kN]"].to_numpy(float)})
        Dc, Qc = X.D - X.D.mean(), X.Q - X.Q.mean()
        X["D2"], X["Q2"], X["DQ"] = Dc ** 2, Qc ** 2, Dc * Qc
        cl = sorted(set(y))
        yi = np.array([cl.index(c) for c in y])
        lm = _log_loss(majority_baseline(y, cl).probabilities, yi)
        l1 = _log_loss(logistic_baseline(y, X[["D", "Q"]], cl).probabilities, yi)
        l2 = _log_loss(logistic_baseline(y, X, cl).probabilities, yi)
        print(f"| {name} | {y.size} | {pd.Series(y).value_counts(normalize=True).iloc[0]:.3f} | {lm:.3f} | "
              f"{l1:.3f} | {l2:.3f} | {lm - min(l1, l2):+.3f} |", flush=True)
    gen.TRUTH = base


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n-samples", type=int, default=128)
    ap.add_argument("--scan", action="store_true", help="also the logistic information scan over true sets")
    ap.add_argument("--scan-events", type=int, default=1000)
    a = ap.parse_args()
    warnings.simplefilter("ignore")
    print(f"load average {os.getloadavg()}")
    oracle(a.n_samples)
    if a.scan:
        scan(a.scan_events)


if __name__ == "__main__":
    main()
