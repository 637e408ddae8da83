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
# # 02 — From a lab file to modes
#
# The measurement set in `../measurements/` is the **simulated** Fig. 4 hammer
# test (`ematk simulate --seed 2026`; the paper's measured data are not
# public).  This notebook
#
# 1. imports the raw impact records (UFF 58b time data) and estimates averaged
#    FRFs with H1, an exponential window and the per-impact quality gates,
# 2. checks them against the averaged FRF file of the set,
# 3. fits modes with the circle fit, single-FRF RFP, global RFP and PolyMAX,
#    and compares them with each other and with the true modes of the
#    simulated structure (`truth.json`).

# %%
import json
import time
from pathlib import Path

import numpy as np
import pandas as pd

from ematk import modal
from ematk.acquire import correct_exponential_window
from ematk.commands.frf import estimate_runs, records_to_runs
from ematk.io import read_frf, read_uff
from ematk.report import plot_coherence, plot_frf_overlay, plot_stabilization
from ematk.report.compare import pair_modes

t_start = time.perf_counter()
MEAS = Path("..") / "measurements"
truth = json.loads((MEAS / "truth.json").read_text())
TAU = truth["frf_processing"]["exponential_tau_s"]  # the window the lab used, s
print("true supports:", {k: truth["supports"][k] for k in ("kbar", "R", "gamma", "theta_deg")})

# %% [markdown]
# ## 1. Raw impacts to averaged FRFs
#
# Ten impacts per accelerometer position; the quality gates reject double hits
# and overloads (with the reason), the rest are averaged.

# %%
records = read_uff(MEAS / "beam_fig4_time.uff")
runs = records_to_runs(records, "beam_fig4_time.uff")
frf_raw, results = estimate_runs(runs, tau=TAU, estimator="H1", f_max=3600.0, pre_trigger=None)
rows = []
for res in results:
    for idx, reasons in res.rejected.items():
        rows.append({"response": ", ".join(str(d) for d in res.frf.response), "impact": idx + 1,
                     "reason": "; ".join(reasons)})
print(frf_raw)
print("averages per point:", [r.n_averages for r in results])
pd.DataFrame(rows)

# %%
planted = {p["dof"]: sorted(p["double_hit_impacts"] + p["overloaded_impacts"]) for p in truth["points"]}
found = {str(res.frf.response[0]): sorted(res.rejected) for res in results}
print("planted bad impacts (0-based):", planted)
print("rejected by the gates:        ", found)

# %%
frf_file = read_frf(MEAS / "beam_fig4_frf.uff")
common = frf_file.band(frf_raw.f[0], frf_raw.f[-1])
diff = np.max(np.abs(common.data - frf_raw.band(common.f[0], common.f[-1]).data)) / np.max(np.abs(common.data))
print(f"max |FRF from raw impacts - averaged file| / max |FRF| = {diff:.2e}")
plot_coherence(frf_raw, title="Ordinary coherence (H1, 8 averages)").figure

# %% [markdown]
# ## 2. Modal parameter estimation, 5–1000 Hz
#
# The band holds the modes that the supports govern.  The exponential window
# adds `2 / (omega_r tau)` to every loss factor; all tables are corrected with
# `ematk.acquire.correct_exponential_window`.  The first two modes are only
# 2.7 % apart (77.3 and 79.4 Hz) and the first is barely excited at x = 0.
# Each method's modes are paired one-to-one with the true ones (Hungarian
# assignment on the frequency difference); an empty cell means no mode was
# found within 2 %.  PolyMAX runs here without its nonlinear refinement
# (`refine=False`); `refine=True` adds residual passes that look for weak
# modes masked by strong ones, at a much higher cost.

# %%
band = (5.0, 1000.0)
test = frf_file.band(*band)
fits = {}
t0 = time.perf_counter()
fits["circle fit"] = modal.circle_fit(test, band=band)
fits["RFP (3Z+/1Z+)"] = modal.rfp(test, band=band, response="3Z+", reference="1Z+")
fits["global RFP"] = modal.global_rfp(test, band=band)
pm_table = modal.polymax(test, band=band, refine=False)
diagram, selection = pm_table.diagram, pm_table.diagram.selection
fits["PolyMAX"] = pm_table
print(f"four fits in {time.perf_counter() - t0:.1f} s")

true_f = np.asarray(truth["modes_bare_structure"]["f_hz"])
true_eta = np.asarray(truth["modes_bare_structure"]["eta"])
in_band = (true_f >= band[0]) & (true_f <= band[1])
table = pd.DataFrame({"true f [Hz]": np.round(true_f[in_band], 2), "true eta": np.round(true_eta[in_band], 4)})
for name, t in fits.items():
    f_c, eta_c = correct_exponential_window(t.f_hz, t.eta, TAU)
    # one-to-one pairing of identified and true modes (within 2 % in frequency)
    fi = np.full(in_band.sum(), np.nan)
    ei = np.full(in_band.sum(), np.nan)
    for i, j in pair_modes(true_f[in_band], f_c, max_rel_df=0.02):
        fi[i], ei[i] = round(float(f_c[j]), 2), round(float(eta_c[j]), 4)
    table[f"{name} f"] = fi
    table[f"{name} eta"] = ei
table

# %%
errors = pd.DataFrame({
    name: [np.nanmax(np.abs(table[f"{name} f"] - table["true f [Hz]"]) / table["true f [Hz]"]) * 100,
           np.nanmax(np.abs(table[f"{name} eta"] - table["true eta"]) / table["true eta"]) * 100,
           int(table[f"{name} f"].notna().sum())]
    for name in fits}, index=["max |df| [%]", "max |d eta| [%]", "modes found"])
errors.round(3)

# %% [markdown]
# The 4 g accelerometer loads the structure in the measurement (small
# frequency shifts), the true values are those of the bare structure: the
# remaining differences mix estimator error and that mass effect.

# %%
plot_stabilization(diagram, frf=test, selected_f_hz=pm_table.f_hz, title="PolyMAX stabilization diagram").figure

# %%
synth = pm_table.synthesize(test.f, kind=test.kind, response=["3Z+"], reference=["1Z+"])
fig = plot_frf_overlay([test.select(["3Z+"], ["1Z+"]), synth], ["test", "PolyMAX synthesis"], style="magphase",
                       title="3Z+/1Z+: test and the FRF re-synthesised from the PolyMAX table")
print(f"synthesis error of the PolyMAX table: {pm_table.synthesis_error:.3%}")
fig.figure

# %%
print(f"notebook ran in {time.perf_counter() - t_start:.1f} s")
