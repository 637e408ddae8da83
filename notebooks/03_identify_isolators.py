# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 03 — Identify the isolators: support law, curves with bands, model adequacy
#
# The two inclined isolators of the (simulated) Fig. 4 hammer test in
# `../measurements/` are identified from its FRF file with `ematk`'s defaults:
# Timoshenko beam, the support law chosen from the data (BIC against the
# noise floor of the file's coherence), support positions fitted within
# ±5 mm of the declared ones, a band-split adequacy check and cluster-robust
# uncertainties.  The data come from an independent model (continuous
# Timoshenko solver, fractional Zener mounts, supports 1.6 / 1.2 mm off the
# positions the file declares, full time-domain acquisition chain), so this is
# not the identification model fitting its own output.  `truth.json` is used
# only to check the result.
#
# The same identification is `ematk update measurements/beam_fig4_frf.uff`;
# `ematk report` adds it to the HTML report.

# %%
import json
import time
from pathlib import Path

import numpy as np
import pandas as pd

from ematk.io import read_frf
from ematk.report.plots.support import plot_support_curve
from ematk.update import identify_supports

t_start = time.perf_counter()
MEAS = Path("..") / "measurements"
truth = json.loads((MEAS / "truth.json").read_text())
test = read_frf(MEAS / "beam_fig4_frf.uff")
print(test)
print("declared support positions [m]:", truth["supports"]["x_supports_nominal_m"],
      "(the truth is", truth["supports"]["x_supports_m"], ")")

# %% [markdown]
# ## Identification with the defaults
#
# Every candidate law is fitted; the table shows their chi-square against the
# noise floor and the BIC that chooses among them.

# %%
t0 = time.perf_counter()
res = identify_supports(test)
t_id = time.perf_counter() - t0
print(f"identification: {t_id:.1f} s, law {res.support_law}, theory {res.beam_theory}, "
      f"adequate {res.adequate}")
pd.DataFrame(res.law_scores).set_index("law")

# %%
pd.DataFrame({
    "identified": {**{k: v["value"] for k, v in res.params.items()}},
    "std. error": {**{k: v["stderr"] for k, v in res.params.items()}},
})

# %%
x_true = np.asarray(truth["supports"]["x_supports_m"])
x_id = np.asarray(res.x_supports_m)
print("support positions identified [m]:", np.round(x_id, 5), " error [mm]:", np.round(1e3 * (x_id - x_true), 3))

# %% [markdown]
# ## The support curve against the truth
#
# `kbar(f) = Re k_t*(2 pi f) L^3 / (EI)` and `eta(f) = Im k* / Re k*` with
# their 95 % bands, at the one-third-octave centres of `truth.json`.

# %%
curve = res.support_curve
true_curve = truth["supports"]["curve"]
fc = np.asarray(true_curve["f_hz"], float)
fs = np.asarray(curve["f_hz"], float)
inside = (fc >= fs[0]) & (fc <= fs[-1])
rows = []
for key in ("kbar", "eta"):
    v = np.interp(np.log(fc), np.log(fs), np.asarray(curve[key], float))
    ci = np.asarray(curve[f"{key}_ci95"], float)
    lo = np.interp(np.log(fc), np.log(fs), ci[:, 0])
    hi = np.interp(np.log(fc), np.log(fs), ci[:, 1])
    t = np.asarray(true_curve[key], float)
    rows.append(pd.DataFrame({"f [Hz]": fc, f"{key} true": t, f"{key} identified": v,
                              f"{key} 95 % lo": lo, f"{key} 95 % hi": hi,
                              f"{key} inside": (lo <= t) & (t <= hi)})[inside].set_index("f [Hz]"))
table = pd.concat(rows, axis=1)
n_in = int(table["kbar inside"].sum()), int(table["eta inside"].sum())
print(f"truth inside the 95 % band at {n_in[0]} (kbar) and {n_in[1]} (eta) of {len(table)} centres")
table.round(4)

# %%
plot = plot_support_curve(curve, truth=true_curve, title="identified mount curve against the truth")
plot.figure

# %% [markdown]
# ## The paper's model on the same file
#
# Euler beam, constant hysteretic supports, declared positions: the model of
# the paper, which these data do not follow.  The adequacy verdict must say so
# (chi-square above the noise floor, sub-band parameters that disagree).

# %%
t0 = time.perf_counter()
paper = identify_supports(test, theory="euler", support_law="hysteretic", fixed_positions=True)
t_paper = time.perf_counter() - t0
print(f"paper model: {t_paper:.1f} s, adequate {paper.adequate}")
for reason in paper.adequacy["reasons"]:
    print(" -", reason)
print("chi2/dof against the noise floor: paper model "
      f"{paper.adequacy['checks']['chi2']['chi2_reduced']:.3g}, defaults "
      f"{res.adequacy['checks']['chi2']['chi2_reduced']:.3g}")

# %% [markdown]
# The ISO 10846-style rows (dynamic transfer stiffness level `L_k` and loss
# factor per one-third octave, with their 95 % intervals) are `res.iso10846`;
# `ematk report measurements/beam_fig4_frf.uff --out report` writes the whole
# report (curves, ISO table, adequacy, law comparison, test-against-model modes).

# %%
pd.DataFrame(res.iso10846).head(8)

# %%
print(f"notebook ran in {time.perf_counter() - t_start:.1f} s")
