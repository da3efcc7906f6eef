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
# # The paper's figures, regenerated
#
# *Frequency domain model for railway wheel squeal resulting from unsteady longitudinal creepage*: the model
# figures recomputed by the workbench with its own FE-derived wheel modal model
# (`data/wheel/wheel_modes_type_A_916mm.csv`). Executed by the test suite (`tests/test_notebooks.py`) and by
# `workbench report`; the figures are shown inline and written to `out_dir` (a parameter).

# %% tags=["parameters"]
import os

out_dir = os.environ.get("WORKBENCH_NOTEBOOK_OUT", "out/notebooks/paper_figures")

# %%
# %matplotlib inline
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import workbench as wb
from workbench import datasets, paper, plots
from workbench.notebook_report import record_inputs
from workbench.report import comparison_markdown, fig11_window, paper_comparison
from workbench.squeal import dominance_regions

OUT = Path(out_dir)
OUT.mkdir(parents=True, exist_ok=True)
case = wb.paper_case()
print(case.summary())
inputs = record_inputs([datasets.path(name) for name in sorted(datasets.registry())
               if name.startswith("paper/") or name == "wheel/wheel_modes_type_A_916mm.csv"])

# %% [markdown]
# ## Fig. 2 — adhesion curve (Polach, Kraft falling friction, 60 km/h)

# %%
lam = np.linspace(1e-5, 0.03, 3000)
opt, mu_opt = case.creep.optimum()
steep, grad = case.creep.steepest_falling_gradient()
fig, ax = plt.subplots(figsize=(7, 3.5), constrained_layout=True)
ax.plot(lam * 100, case.creep.mu1(lam))
ax.axvline(opt * 100, ls=":", c="k", label=f"optimum {opt * 100:.3f} % (paper 0.62 %)")
ax.axvline(steep * 100, ls="--", c="grey", label=f"steepest gradient {grad:.2f} at {steep * 100:.3f} %")
ax.set(xlabel="longitudinal creepage [%]", ylabel="adhesion coefficient $\\mu_1$ [-]")
ax.legend()
fig.savefig(OUT / "fig02_adhesion.png", dpi=110)
assert abs(opt - paper.get("creep.claims.adhesion_optimum_creepage")) < 1e-4

# %% [markdown]
# ## Fig. 6 — contact-point mobilities of the rotating wheel

# %%
f = np.arange(1, 60001) * 0.1
mob = case.mobility(f)
plots.plot_mobility(mob, "wheel").savefig(OUT / "fig06_wheel_mobility.png", dpi=110)

# %% [markdown]
# ## Figs. 10 and 15 — stability charts at kH = 8e8 and 6e8 N/m

# %%
creepage = np.round(np.arange(0.30, 1.5001, 0.005), 4) / 100
for kh, name in ((8e8, "fig10"), (6e8, "fig15")):
    chart = case.replace(kh=kh).stability_chart(creepage)
    lo, hi = chart.attrs["squeal_band"]
    in_band = [str(m) for m, f in zip(case.wheel_modes["mode"].values, case.wheel_modes["frequency"].values)
               if lo <= f <= hi]
    fig = plots.plot_stability_chart(chart, checked=in_band)
    fig.savefig(OUT / f"{name}_stability_kh{kh:.0e}.png", dpi=110)
    print(f"kH = {kh:.0e} N/m")
    print(dominance_regions(chart).to_string(index=False))

# %% [markdown]
# ## Fig. 11 — the terms of Eq. 11 around the (2,C) waves at the steepest falling gradient

# %%
f2c = float(case.wheel_modes["frequency"].sel(mode="(2,C)"))
terms = case.term_bode(window=fig11_window(f2c))
plots.plot_terms(terms).savefig(OUT / "fig11_terms.png", dpi=110)

# %% [markdown]
# ## Figs. 17 and 18 — mechanism at the unstable frequency

# %%
mech = case.mechanism(window=fig11_window(f2c))     # both (2,C) waves, as the paper's Fig. 17
for name, fig in zip(("fig17_B", "fig18_receptances"), plots.plot_mechanism(mech)):
    fig.savefig(OUT / f"{name}.png", dpi=110)
print({k: mech.attrs[k] for k in ("frequency_unstable", "force_ratio", "energy_flow_sign")},
      {f"{k} [deg]": float(np.rad2deg(mech.attrs[k])) for k in ("phase_neg_alpha31", "phase_alpha33")})

# %% [markdown]
# ## Fig. 21 — direction of the resultant creep force and friction, non-rotating and rotating wheel

# %%
maps = {label: case.direction_map(stationary=still) for label, still in (("non-rotating", True), ("rotating", False))}
fig = plots.plot_direction_maps([maps["non-rotating"], maps["rotating"]], list(maps))
fig.savefig(OUT / "fig21_directions.png", dpi=110)

# %% [markdown]
# ## The Nyquist plot of H, Figs. 9, 12, 13, 14 and 16 (`workbench figures`)
#
# The Nyquist plot of the loop gain around the (2,C) waves at three creepages (Sec. 4.1: unstable where the curve
# crosses the real axis right of +1); Fig. 9: the receptances of the shipped (SYNTHETIC) UFF with the squeal modes
# of Sec. 5.1; Fig. 12: the wheel's Y11 with the backward and forward (2,C) wave resonances; Fig. 13: the total Y33,
# whose anti-resonances are the contact-coupled resonances; Fig. 16: Y33 at kH = 6e8 and 8e8 N/m; Fig. 14: every
# instability of the Fig. 10 chart against the creep-curve gradient.

# %%
from workbench.commands.figures import paper_figures  # noqa: E402

for name, fig in paper_figures(case).items():
    fig.savefig(OUT / name, dpi=110)
    if name == "fig02_adhesion.png":       # shown above already
        plt.close(fig)

# %% [markdown]
# ## The paper's claims against the workbench

# %%
from IPython.display import Markdown, display  # noqa: E402

table = paper_comparison(case)
display(Markdown(comparison_markdown(table[["claim", "section", "paper", "ours", "agree", "note"]])))
