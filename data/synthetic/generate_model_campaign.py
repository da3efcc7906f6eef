"""Generate the SYNTHETIC model-generated campaign (the known answer of the calibration), seeded and reproducible.

    python data/synthetic/generate_model_campaign.py      # rewrites model_campaign_events.csv

The squeal model itself makes the events: wheel type A at diameters uniform on 870-916 mm (the in-service range,
Sec. 5.1), wheel loads drawn from the Fig. 7 sample ``wheel_loads.csv`` restricted to the squealing range 13-24 kN
(Sec. 4.4), speed 60 km/h times the uncertainty model's speed factor; the per-event inputs drawn from the shipped
uncertainty model (``data/campaign/uncertainty.toml``) at the HIDDEN TRUE hyperparameters ``TRUTH`` below (the
calibrated inputs from their target distributions given TRUTH, the fixed ones from their declared distributions, the
creepage from the log-normal given TRUTH on the model's creepage grid); the event's mode is the model's dominant
squeal mode (travelling-wave suffix dropped) and its frequency the model's frequency plus 3 Hz normal measurement
scatter.  Draws that do not squeal are discarded (a campaign records squeal events only) until ``N_EVENTS`` events
are made (at TRUTH about 37 % of the draws squeal).  Column ``mode`` is the generator's truth (``workbench
validate`` does not use it).

Requires the installed workbench (it runs the model: ``workbench.campaign.runbank.bank_batch`` and
``workbench.squeal.batch_charts``).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
SEED = 20261224
N_EVENTS = 300
SCATTER_HZ = 3.0
#: The hidden true hyperparameters (inside every declared range; not the prior medians).  Chosen so that the campaign
#: discriminates: a creepage median near the squeal threshold (0.52 %, narrow scatter), so that which mode squeals
#: first depends on the event, and the unobserved FE modes in three events of four, so that they take over from (2,C)
#: in some; the model then makes (2,C) about 65 % of the squeal events, (6,R)#2 about 9 %, (4,1), (5,1), (3,C) about
#: 5 % each (run-bank estimate at TRUTH over 160 events of this design).  The (0,C) mode never dominates at any
#: input of the declared ranges (not one of 160 x 64 x 48 runs), so ``mode_0C_mass`` is not informed by any campaign.
#: It discriminates in the model's own modes only: through the campaign's frequency-based assignment (most (6,R)#2
#: and (5,1) squeal lies on the (2,C) line) the labels carry almost no information about diameter and load, at this
#: truth and at the eleven others that ``benchmarks/known_answer_headroom.py --scan`` tries.
TRUTH = {"creepage_median": 0.0052, "creepage_sigma": 0.12, "kh_exponent": 0.40, "kh_scatter": 0.12,
         "mu0": 0.62, "contact_offset": 0.108, "mode_0C_mass": 1.6, "p_unobserved": 0.75}
OUT = HERE / "model_campaign_events.csv"


def _target_draws(model, rng, n, theta):
    """The calibrated per-event inputs drawn from their target distributions given theta."""
    from scipy import stats
    out = {}
    for name, hyp in (("kh_exponent", "kh_exponent"), ("mu0", "mu0"), ("contact_offset", "contact_offset"),
                      ("mode_0C_mass", "mode_0C_mass")):
        e = model.inputs[name]
        m, s = theta[model.index(hyp)], float(e["sd"])
        out[name] = stats.truncnorm.rvs((e["low"] - m) / s, (e["high"] - m) / s, loc=m, scale=s, size=n,
                                        random_state=rng)
    e = model.inputs["kh_scatter"]
    s = theta[model.index("kh_scatter")]
    out["kh_scatter"] = stats.truncnorm.rvs(e["low"] / s, e["high"] / s, loc=0, scale=s, size=n, random_state=rng)
    out["unobserved"] = (rng.random(n) < theta[model.index("p_unobserved")]).astype(float)
    return out


def campaign(seed: int = SEED, n_events: int = N_EVENTS) -> pd.DataFrame:
    """The model-generated events (module doc).

    Parameters
    ----------
    seed : int
        Seed.
    n_events : int
        Squeal events to make.

    Returns
    -------
    pandas.DataFrame
        The events table as written (mm, kN, km/h).
    """
    from workbench import datasets, paper
    from workbench.campaign.runbank import bank_batch, draw_inputs
    from workbench.campaign.uncertainty import load_uncertainty
    from workbench.io import load_wheel_loads
    from workbench.labels import STABLE, base_mode
    from workbench.squeal.batch import batch_charts
    from workbench.wheel_model import sweep_modes
    rng = np.random.default_rng(seed)
    model = load_uncertainty()
    theta = np.array([TRUTH[n] for n in model.names])
    loads = load_wheel_loads(datasets.path("synthetic/wheel_loads.csv"))["wheel_load"].values
    loads = loads[(loads >= 13e3) & (loads <= 24e3)]
    labels = sweep_modes("measured").labels
    table2 = {str(x) for x in paper.modal_test()["mode"].values}
    measured = np.array([lab in table2 for lab in labels])
    grid = model.creepage_grid()
    q = model.creepage_weights(theta)
    rows = []
    batch_no = 0
    drawn = 0
    while len(rows) < n_events:
        n = 320
        d = np.round(rng.uniform(0.870, 0.916, n), 4)
        w = rng.choice(loads, size=n)
        v = np.full(n, float(paper.get("operating.speed")))
        inputs = draw_inputs(model, n, 1, measured, seed=seed + 1000 * batch_no)
        for k, x in _target_draws(model, rng, n, theta).items():
            inputs[k] = x[:, None]
        batch_no += 1
        drawn += n
        ch = batch_charts(bank_batch(d, w, v, inputs), grid)
        c = rng.choice(grid.size, size=n, p=q / q.sum())
        mode = ch["dominant_squeal_mode"].values[np.arange(n), c].astype(str)
        freq = ch["dominant_squeal_frequency"].values[np.arange(n), c]
        for i in range(n):
            if len(rows) >= n_events:
                drawn -= n - i
                break
            if mode[i] == STABLE:
                continue
            rows.append({"diameter [mm]": round(1e3 * d[i], 1), "wheel_load [kN]": round(1e-3 * w[i], 2),
                         "frequency [Hz]": round(float(freq[i]) + SCATTER_HZ * rng.standard_normal(), 1),
                         "speed [km/h]": round(3.6 * float(inputs["speed"][i, 0]) * v[i], 1),
                         "mode": base_mode(mode[i])})
    df = pd.DataFrame(rows)
    df.insert(0, "wheel_type", "A")
    df.insert(0, "event_id", [f"M{i + 1:04d}" for i in range(len(df))])
    df["site"] = "model-generated"
    df.attrs["draws"] = drawn
    return df


def main() -> None:
    """Write ``model_campaign_events.csv``."""
    df = campaign()
    truth = "; ".join(f"{k}={v:g}" for k, v in TRUTH.items())
    counts = ", ".join(f"{m} {n}" for m, n in df["mode"].value_counts().items())
    head = ["SYNTHETIC DATA - squeal campaign GENERATED BY THE SQUEAL MODEL (the known answer of the calibration)",
            f"made by data/synthetic/generate_model_campaign.py (seed {SEED}); not measured",
            f"hidden true hyperparameters (data/campaign/uncertainty.toml names): {truth}",
            f"column 'mode' is the model's dominant squeal mode (the truth); modes: {counts}",
            f"frequency = the model's dominant squeal frequency + {SCATTER_HZ:g} Hz normal scatter",
            f"{len(df)} squeal events out of {df.attrs['draws']} draws "
            "(the others did not squeal and are not recorded)"]
    with open(OUT, "w", encoding="utf-8", newline="") as fh:
        for line in head:
            fh.write(f"# {line}\n")
        df.to_csv(fh, index=False, lineterminator="\n")


if __name__ == "__main__":
    main()
