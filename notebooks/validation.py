# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Field campaign against the squeal model
#
# The pipeline of `workbench validate` step by step on the shipped campaign: select, assign, regress, model,
# score, hypotheses, write (`workbench.campaign.validate`; each step returns a frozen dataclass, `validate`
# composes them). **The shipped campaign is SYNTHETIC** (`data/synthetic/generate.py`): the scores below validate
# the pipeline, not the model against measurements. The parameter `full` gives the settings of `workbench validate`
# (41 creepages of the prior, 1000 bootstrap replicates, 999 permutations); without it a reduced version runs (the
# test suite's, `tests/test_notebooks.py`). Tables in memory are SI (m, N, Hz/m); the files in `out_dir` show mm,
# kN and Hz/mm.

# %% tags=["parameters"]
import os

out_dir = os.environ.get("WORKBENCH_NOTEBOOK_OUT", "out/notebooks/validation")
full = os.environ.get("WORKBENCH_NOTEBOOK_FULL") == "1"
events = None          # an events file of your own (None: the shipped SYNTHETIC campaign)
wheel_type = "A"

# %%
# %matplotlib inline
from pathlib import Path

import pandas as pd
from IPython.display import HTML, Image, display

from workbench.campaign.validate import DEFAULT_MODAL_TEST, DEFAULT_WHEEL_LOADS, validate
from workbench.notebook_report import headline_html, record_inputs

OUT = Path(out_dir)
result = validate(events, wheel_type=wheel_type, out=OUT, n_creepage=41 if full else 11,
                  n_boot=1000 if full else 200, n_permutations=999 if full else 199, progress=False,
                  calibrate=full)      # the calibration (run bank of 64 samples per event) in the full report only
inputs = record_inputs({"events": result.selected.source, "modal test": DEFAULT_MODAL_TEST,
               "wheel loads (Fig. 7)": DEFAULT_WHEEL_LOADS})
print("synthetic campaign:", result.synthetic)
print("settings:", "full (as workbench validate)" if full else "reduced (11 creepages, 200 bootstrap replicates, "
      "199 permutations)")
print("\n".join(result.warnings) or "no warnings")

# %% [markdown]
# ## Headline scores
#
# The model's mode probabilities against the observed (assigned) modes, next to two baselines cross-validated on
# the same events: the majority class and a logistic regression on diameter and wheel load. The same numbers are
# in `scores.csv`.

# %%
display(HTML(headline_html(result.scored.report.scores)))
display(result.scored.report.confusion)

# %% [markdown]
# ## Mode assignment (EM mixture of frequency-diameter lines)

# %%
display(result.assigned.counts.to_frame("events"))
display(result.assigned.assignment.components)

# %% [markdown]
# ## Regression per mode (Fig. 8) and the modal-test check at 916 mm (Fig. 9)

# %%
for key in ("fits", "modal_test_check", "slope_test"):
    if key in result.regressed.analysis:
        display(HTML(f"<h4>{key}</h4>"), pd.DataFrame(result.regressed.analysis[key]))
display(Image(filename=str(OUT / "fig8_frequency_diameter.png")))

# %% [markdown]
# ## Scores against the baselines: every row

# %%
display(result.scored.report.scores)
for name in ("confusion.png", "reliability.png", "frequency_prediction.png"):
    display(Image(filename=str(OUT / name)))

# %% [markdown]
# ## The paper's hypotheses as tests on the data, next to the model

# %%
display(result.tested.table)
display(Image(filename=str(OUT / "fig7_wheel_loads.png")))
print(sorted(p.name for p in OUT.glob("*.png")))

# %% [markdown]
# ## The calibrated model: the uncertainty model fitted to the campaign, scored on held-out events
#
# `data/campaign/uncertainty.toml` declares every uncertain input with its prior and range; the model runs once per
# (event, Sobol sample) and is reweighted for each hyperparameter value (`workbench.campaign.runbank`); the fit is
# MAP + Laplace and, where run, an emcee posterior (`workbench.campaign.calibration`). Held-out scores come from
# K-fold cross-validation on the baselines' folds. Only in the full report (`full = true`).

# %%
cal = result.calibration
if cal is None:
    print("calibration not run (quick report: full = false; `workbench validate` runs it by default)")
else:
    from workbench.campaign.calibrated import calibration_headline
    print(calibration_headline(cal))
    display(HTML("<h4>posterior</h4>"), cal.table)
    if cal.report is not None:
        display(HTML("<h4>held-out scores</h4>"), cal.report.scores)
    display(HTML("<h4>what the calibrated model cannot explain</h4>"), cal.cannot_explain)
    for png in sorted((OUT / "calibration").glob("*.png")):
        display(Image(filename=str(png)))
