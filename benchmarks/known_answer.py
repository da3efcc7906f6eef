"""Known-answer check of the calibration on the model-generated SYNTHETIC campaign
(data/synthetic/model_campaign_events.csv).

Calibrates the scored events on their TRUE modes (the file's column ``mode``), without the frequency-based
assignment in between, with the model at the generator's hidden true hyperparameters as a comparison row; prints the
held-out scores, the posterior table with the truth and whether each 95 % interval covers it, and how often the
assignment of ``workbench validate`` agrees with the truth.

    .venv/bin/python benchmarks/known_answer.py
"""
from __future__ import annotations

import importlib.util
import warnings

import numpy as np


def main() -> None:
    from workbench import datasets
    from workbench.campaign.calibrated import calibrate_step, calibration_summary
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
    cal = calibrate_step(ev, true_modes, sc["frequency [Hz]"].to_numpy(float), model=um, covariates=cov,
                         scheduler="processes", what_if=False, reference_theta=truth)
    print(calibration_summary(cal, True))
    t = cal.table.copy()
    t["truth"] = truth
    t["covered"] = (t["posterior_2.5%"] <= t["truth"]) & (t["truth"] <= t["posterior_97.5%"])
    print(t[["parameter", "truth", "posterior_median", "posterior_2.5%", "posterior_97.5%", "covered",
             "moved"]].to_string())


if __name__ == "__main__":
    main()
