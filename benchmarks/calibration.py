"""Benchmark: the calibration of the shipped (SYNTHETIC) campaign.

Prints, side by side in one run with the machine load:

* the forward predictive run: the run bank of the 300 wheel-type-A events x 64 input samples (the squeal model once
  per (event, sample) over the creepage grid; target <= 2 min), and the reweighting of it to one theta;
* the calibrated validation (`validate` with calibration, bank from the cache and from scratch; target <= 10 min);
* peak memory of this process and of its children (target < 4 GB);
* optionally (--distributed) the bank on a dask LocalCluster through its scheduler ADDRESS.

    .venv/bin/python benchmarks/calibration.py [--n-samples 64] [--scheduler processes] [--distributed] [--quick]
"""
from __future__ import annotations

import argparse
import os
import resource
import tempfile
import time
import warnings


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def children_peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n-samples", type=int, default=64)
    ap.add_argument("--scheduler", default="processes")
    ap.add_argument("--distributed", action="store_true")
    ap.add_argument("--quick", action="store_true", help="60 events, no emcee")
    a = ap.parse_args()
    import numpy as np

    import workbench as wb
    from workbench.campaign.runbank import build_run_bank, predictive
    from workbench.campaign.uncertainty import load_uncertainty
    from workbench.campaign.validate import validate
    print(f"load average before: {os.getloadavg()}  cores: {os.cpu_count()}")
    ev = wb.load_events(wb.datasets.fetch("synthetic/campaign_events.csv"))
    ev = ev.isel(event=np.flatnonzero(ev["wheel_type"].values == "A"))
    if a.quick:
        ev = ev.isel(event=np.arange(60))
    model = load_uncertainty()
    with tempfile.TemporaryDirectory() as cache:
        os.environ["WORKBENCH_CACHE_DIR"] = cache          # from scratch: an empty cache
        t = time.perf_counter()
        bank = build_run_bank(ev, model, n_samples=a.n_samples, scheduler=a.scheduler)
        t_bank = time.perf_counter() - t
        t = time.perf_counter()
        p = predictive(bank, model, model.prior_median(), given_squeal=True)
        t_pred = time.perf_counter() - t
        print(f"forward predictive run: {ev.sizes['event']} events x {a.n_samples} samples = "
              f"{bank.code.shape[0] * bank.code.shape[1]} model runs over {bank.creepage.size} creepages: "
              f"{t_bank:.1f} s (target 120 s); reweighting to one theta "
              f"{1e3 * t_pred:.1f} ms; median Kish ESS {np.median(p.ess):.1f}; load {os.getloadavg()[0]:.2f}")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t = time.perf_counter()
            res = validate(ev, progress=False, scheduler=a.scheduler, n_samples=a.n_samples, mcmc=not a.quick)
            t_val = time.perf_counter() - t
        tm = ", ".join(f"{k} {v:.1f}" for k, v in res.calibration.timings.items())
        print(f"calibrated validate without writing files (bank from the cache; the figures' mode map adds a "
              f"16-sample run bank of a 12 x 10 grid): {t_val:.1f} s; calibration stages [s]: {tm}; "
              f"load {os.getloadavg()[0]:.2f}")
        print(f"calibrated validate from scratch = bank + cached validate: {t_bank + t_val:.1f} s (target 600 s)")
        if a.distributed:
            import distributed
            os.environ["WORKBENCH_CACHE_DIR"] = os.path.join(cache, "d")
            with distributed.LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as lc:
                t = time.perf_counter()
                b2 = build_run_bank(ev, model, n_samples=a.n_samples, scheduler=lc.scheduler_address)
                print(f"bank on a LocalCluster via {lc.scheduler_address}: {time.perf_counter() - t:.1f} s; "
                      f"same runs as local: {bool((b2.code == bank.code).all())}")
    print(f"peak memory: this process {peak_mb():.0f} MB, children {children_peak_mb():.0f} MB (target 4096 MB)")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
