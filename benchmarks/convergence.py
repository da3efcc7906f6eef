"""Benchmark: convergence of the emcee posterior and the importance-sampling ESS of the run bank, on a campaign.

For the scored, assigned events of ``workbench validate`` (the calibration's likelihood; the bank from the cache
when it is there), prints side by side with the machine load:

* per emcee configuration (moves, initialisation, walkers x steps): per hyperparameter the split R-hat and bulk
  ESS (arviz, walkers as chains), the integrated autocorrelation time (emcee), the acceptance and the time;
* the Kish ESS per event at the calibrated theta on the broad bank and after the targeted second bank (balance
  heuristic, ``workbench.campaign.proposal``), with the second bank's cost.

    .venv/bin/python benchmarks/convergence.py [--events FILE] [--configs old,new] [--no-targeted]
"""
from __future__ import annotations

import argparse
import os
import time
import warnings

import numpy as np

CONFIGS = {"old": ("stretch", "jitter", 24, 1500), "new": ("de-snooker", "laplace", 24, 1500),
           "stretch-laplace": ("stretch", "laplace", 24, 1500), "de-48": ("de-snooker", "laplace", 48, 1500),
           "de-long": ("de-snooker", "laplace", 24, 3000)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--events", default=None, help="events file (default the model-generated campaign)")
    ap.add_argument("--configs", default="old,new")
    ap.add_argument("--no-targeted", action="store_true")
    ap.add_argument("--n-samples", type=int, default=64)
    ap.add_argument("--combined-steps", type=int, default=1500, help="emcee steps of the fit on the combined bank")
    a = ap.parse_args()
    from workbench import datasets
    from workbench.campaign.calibration import Likelihood, fit_map, laplace_draws, sample_posterior
    from workbench.campaign.proposal import build_targeted_bank
    from workbench.campaign.runbank import build_run_bank, kish_ess, normalised_weights
    from workbench.campaign.uncertainty import load_uncertainty
    from workbench.campaign.validate import validate
    warnings.simplefilter("ignore")
    events = a.events or datasets.path("synthetic/model_campaign_events.csv")
    print(f"events: {events}; load average {os.getloadavg()}")
    res = validate(events, progress=False, calibrate=False)
    sc = res.scored.scored
    pos = {e: i for i, e in enumerate(res.selected.ids)}
    ev = res.selected.events.isel(event=[pos[e] for e in sc["event_id"].astype(str)])
    obs = tuple(sc["assigned_mode"].astype(str))
    f = sc["frequency [Hz]"].to_numpy(float)
    um = load_uncertainty()
    t = time.perf_counter()
    bank = build_run_bank(ev, um, n_samples=a.n_samples, scheduler="processes")
    print(f"broad bank: {len(obs)} events x {bank.n_samples} samples, {time.perf_counter() - t:.1f} s "
          f"({'cache' if bank.elapsed_s == 0 else 'computed'}); load {os.getloadavg()[0]:.2f}")
    like = Likelihood(bank, um, obs, f)
    t = time.perf_counter()
    fit = fit_map(like)
    print(f"MAP: {time.perf_counter() - t:.1f} s, {fit.n_evaluations} evaluations")
    draws = None
    for name in a.configs.split(","):
        moves, init, walkers, steps = CONFIGS[name]
        t = time.perf_counter()
        post = sample_posterior(like, fit, n_walkers=walkers, n_steps=steps, moves=moves, init=init)
        dt = time.perf_counter() - t
        print(f"\n[{name}] {moves} moves, {init} init, {walkers} walkers x {steps} steps: {dt:.1f} s, acceptance "
              f"{post.acceptance:.2f}, max split R-hat {np.nanmax(post.rhat):.3f}, min bulk ESS "
              f"{np.nanmin(post.ess):.0f}; load {os.getloadavg()[0]:.2f}")
        print(f"{'parameter':18s} {'R-hat':>7s} {'ESS':>7s} {'tau':>7s} {'median':>10s} {'2.5%':>10s} {'97.5%':>10s}")
        for j, n in enumerate(um.names):
            lo, med, hi = np.percentile(post.theta[:, j], [2.5, 50, 97.5])
            print(f"{n:18s} {post.rhat[j]:7.3f} {post.ess[j]:7.0f} {post.autocorrelation[j]:7.1f} {med:10.4g} "
                  f"{lo:10.4g} {hi:10.4g}")
        draws = post.theta
    if a.no_targeted:
        return
    if draws is None:
        draws, _ = laplace_draws(like, fit, 256)
    theta = np.median(draws, axis=0)
    e1 = kish_ess(normalised_weights(bank, um, theta))
    t = time.perf_counter()
    d0, _ = laplace_draws(like, fit, 256)
    comb, _ = build_targeted_bank(ev, um, bank, d0, seed=1, scheduler="processes")
    dt = time.perf_counter() - t
    e2 = kish_ess(normalised_weights(comb, um, theta))
    q = (5, 25, 50, 75, 95)
    print(f"\ntargeted second bank ({comb.n_samples - bank.n_samples} samples per event): {dt:.1f} s "
          f"({'cache' if comb.elapsed_s == bank.elapsed_s else 'computed'}); load {os.getloadavg()[0]:.2f}")
    print("Kish ESS per event at the calibrated theta, percentiles " + "/".join(map(str, q)) + ":")
    print(f"  broad bank ({bank.n_samples}):    " + " / ".join(f"{v:.1f}" for v in np.percentile(e1, q)))
    print(f"  combined bank ({comb.n_samples}): " + " / ".join(f"{v:.1f}" for v in np.percentile(e2, q)))
    like2 = Likelihood(comb, um, obs, f)
    t = time.perf_counter()
    fit2 = fit_map(like2)
    post2 = sample_posterior(like2, fit2, n_walkers=24, n_steps=a.combined_steps)
    print(f"fit on the combined bank (MAP + emcee de-snooker 24 x {a.combined_steps}): "
          f"{time.perf_counter() - t:.1f} s, max "
          f"R-hat {np.nanmax(post2.rhat):.3f}; load {os.getloadavg()[0]:.2f}")
    for j, n in enumerate(um.names):
        lo, med, hi = np.percentile(post2.theta[:, j], [2.5, 50, 97.5])
        print(f"  {n:18s} R-hat {post2.rhat[j]:.3f} ESS {post2.ess[j]:.0f} tau {post2.autocorrelation[j]:.0f} "
              f"median {med:.4g} [{lo:.4g}, {hi:.4g}]")


if __name__ == "__main__":
    main()
