"""Known-answer check of the calibration on the model-generated SYNTHETIC campaign
(data/synthetic/model_campaign_events.csv).

Calibrates the scored events on their TRUE modes (the file's column ``mode``), without the frequency-based
assignment in between (default), or with ``--labels assigned`` as ``workbench validate`` does (the modes the
assignment gives the events, and the runs labelled by the same assignment: the observation model), with the model at
the generator's hidden true hyperparameters as a comparison row; prints the
held-out scores, the posterior table with the truth and whether each 95 % interval covers it, how far the
campaign's log likelihood moves along each parameter's prior 95 % range with the others at the posterior median (a
parameter that moves it by less than about 2 nats is not informed by the campaign: its interval is the prior's, and
"covered" says nothing), and how often the assignment of ``workbench validate`` agrees with the truth.

    .venv/bin/python benchmarks/known_answer.py [--targeted] [--n-samples 64] [--labels true|assigned]
"""
from __future__ import annotations

import argparse
import importlib.util
import os
import time
import warnings

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--targeted", action="store_true", help="add the targeted second run bank")
    ap.add_argument("--n-samples", type=int, default=64)
    ap.add_argument("--labels", choices=("true", "assigned"), default="true",
                    help="score the true modes (default) or the assigned ones through the observation model")
    a = ap.parse_args()
    from workbench import datasets
    from workbench.campaign.calibrated import calibrate_step, calibration_summary
    from workbench.campaign.calibration import Likelihood
    from workbench.campaign.uncertainty import load_uncertainty
    from workbench.campaign.validate import validate
    warnings.simplefilter("ignore")
    spec = importlib.util.spec_from_file_location("gen", datasets.DATA_DIR / "synthetic" / "generate_model_campaign.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    um = load_uncertainty()
    truth = np.array([gen.TRUTH[n] for n in um.names])
    res = validate(datasets.path("synthetic/model_campaign_events.csv"), progress=False, calibrate=False)
    sc = res.scored.scored
    pos = {e: i for i, e in enumerate(res.selected.ids)}
    ev = res.selected.events.isel(event=[pos[e] for e in sc["event_id"].astype(str)])
    true_modes = sc["mode_in_file"].astype(str).tolist()
    agree = np.mean(np.array(true_modes) == sc["assigned_mode"].astype(str).to_numpy())
    print(f"assignment agrees with the truth for {agree:.3f} of the {len(sc)} scored events")
    cov = sc[["diameter [m]", "wheel_load [N]"]].reset_index(drop=True)
    print(f"load average {os.getloadavg()}")
    t0 = time.perf_counter()
    if a.labels == "true":
        labels = true_modes
        cal = calibrate_step(ev, labels, sc["frequency [Hz]"].to_numpy(float), model=um, covariates=cov,
                             scheduler="processes", what_if=False, reference_theta=truth, n_samples=a.n_samples,
                             targeted=a.targeted)
    else:                                       # exactly the calibration step of `workbench validate`
        from workbench.campaign.validate import calibration_step
        labels = sc["assigned_mode"].astype(str).tolist()
        cal = calibration_step(res.selected, res.scored, assigned=res.assigned, uncertainty=um,
                               n_samples=a.n_samples, scheduler="processes", targeted=a.targeted,
                               reference_theta=truth)
    print(f"calibration {time.perf_counter() - t0:.1f} s; load average {os.getloadavg()}")
    print(calibration_summary(cal, True))
    t = cal.table.copy()
    t["truth"] = truth
    t["covered"] = (t["posterior_2.5%"] <= t["truth"]) & (t["truth"] <= t["posterior_97.5%"])
    like = Likelihood(cal.bank, um, tuple(labels), sc["frequency [Hz]"].to_numpy(float))
    med = cal.theta
    span = []
    for j, h in enumerate(um.hyper):
        th = np.tile(med, (9, 1))
        th[:, j] = h.ppf(np.linspace(0.025, 0.975, 9))
        ll = like.per_event_many(th).sum(axis=1)
        span.append(float(ll.max() - ll.min()))
    t["dlogL_prior_range"] = span
    t["informed"] = t["dlogL_prior_range"] > 2.0
    from workbench.campaign.calibration import class_matrix, shrink_to_campaign
    from workbench.campaign.runbank import predictive
    cls = list(cal.classes)
    y = np.array([cls.index(m) for m in labels])
    rows = np.arange(len(y))
    print("\nwhere the held-out log-loss comes from (raw estimates: events whose mode no weighted sample of their bank "
          "produces get the 1e-15 floor, 34.5 nats each; the scores above are of the shrunk estimates, a = 1):")
    at_truth = predictive(cal.bank, um, truth, given_squeal=True)
    for name, pred in (("calibrated (held-out, shrunk: as scored)", cal.held_out),
                       ("true hyperparameters, raw", at_truth),
                       ("true hyperparameters, shrunk (a = 1): as scored", shrink_to_campaign(at_truth, 1.0))):
        P = class_matrix(pred, cls)
        p = np.clip(P[rows, y], 1e-15, 1)
        z = p < 1e-6
        print(f"  {name}: {z.sum()} events at P < 1e-6 contribute {-np.log(p[z]).sum() / len(p):.3f} of the mean "
              f"log-loss {-np.log(p).mean():.3f}; the other {len(p) - z.sum()} events average "
              f"{-np.log(p[~z]).mean():.3f} nats; modes at P < 1e-6: "
              f"{sorted(set(np.array(labels)[z]))}; accuracy {np.mean(P.argmax(axis=1) == y):.3f}")
    # can the model at the truth itself beat the baselines significantly on this campaign? (paired bootstrap)
    P_truth = class_matrix(shrink_to_campaign(at_truth, 1.0), cls)
    l_truth = -np.log(np.clip(P_truth[rows, y], 1e-15, 1))
    l_cal = -np.log(np.clip(class_matrix(cal.held_out, cls)[rows, y], 1e-15, 1))
    rng = np.random.default_rng(0)
    idx = rng.integers(0, len(y), size=(2000, len(y)))
    for name, b in cal.report.baselines.items():
        l_b = -np.log(np.clip(np.asarray(b.probabilities)[rows, y], 1e-15, 1))
        for who, l_m in (("calibrated", l_cal), ("truth", l_truth)):
            d = (l_m - l_b)[idx].mean(axis=1)
            print(f"  log-loss {who} - {name}: {np.mean(l_m - l_b):+.3f} [{np.percentile(d, 2.5):+.3f}, "
                  f"{np.percentile(d, 97.5):+.3f}] (paired bootstrap, 2000)")
    print(t[["parameter", "truth", "posterior_median", "posterior_2.5%", "posterior_97.5%", "covered",
             "moved", "dlogL_prior_range", "informed"]].to_string())


if __name__ == "__main__":
    main()
