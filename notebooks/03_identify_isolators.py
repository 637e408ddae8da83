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
# # 03 — Identify the isolators: model update and the comparison report
#
# The support stiffness `kbar = k_t L^3 / (EI)`, stiffness ratio `R = k_l / k_t`
# and loss factor `gamma` of the two inclined isolators are identified from the
# (simulated) Fig. 4 hammer test in `../measurements/` by updating the exact
# beam model, then the test-versus-model report is written.  The true values
# of the simulation are in `truth.json`; they are used only to check the
# result at the end.

# %%
import json
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from ematk import beam as bm
from ematk.io import read_frf
from ematk.report import plot_frf_overlay, run_report
from ematk.update import PaperBeamBuilder, UpdateWarning, update

t_start = time.perf_counter()
MEAS = Path("..") / "measurements"
truth = json.loads((MEAS / "truth.json").read_text())
TAU = truth["frf_processing"]["exponential_tau_s"]  # exponential window the FRFs were estimated with, s
test = read_frf(MEAS / "beam_fig4_frf.uff").band(5.0, 3600.0)
print(test)
print("node x [m]:", {n: xyz[0] for n, xyz in test.metadata["nodes"].items()})

# %% [markdown]
# ## The model
#
# The paper's beam on two opposing inclined supports 0.05 m inside each end
# (Fig. 4a), exact direct solution, at the test's DOFs (positions from the
# file's geometry: Z transverse, X axial).  The test FRFs carry the
# exponential window (`tau` = 0.2 s, recorded in the file's metadata), so the
# model FRFs are windowed alike: `PaperBeamBuilder.from_frf` takes `tau` from
# the file and evaluates the exact model at the complex frequency
# `omega - i / tau` (the transform of `h(t) exp(-t / tau)`).  For the
# comparison, `use_file_window=False` gives the same model without the window.

# %%
L = bm.Beam.paper().L
windowed = PaperBeamBuilder.from_frf(test, x_supports=(0.05, L - 0.05), window_tau=TAU)
base = PaperBeamBuilder.from_frf(test, x_supports=(0.05, L - 0.05), use_file_window=False)
print("window of the file:", PaperBeamBuilder.from_frf(test).window_tau, "s")
params = base.default_params(vary=("kbar", "R", "gamma"))
band = (5.0, 1000.0)

with warnings.catch_warnings():
    warnings.simplefilter("ignore", UpdateWarning)
    t0 = time.perf_counter()
    res = update(test, windowed, params, band=band, progress=False)
    t_win = time.perf_counter() - t0
    t0 = time.perf_counter()
    res_plain = update(test, base, params, band=band, progress=False)
    t_plain = time.perf_counter() - t0
print(res.fit_report())

# %% [markdown]
# ## Identified values against the truth of the simulation
#
# The second column shows what happens when the window is ignored: the extra
# decay it adds is attributed to the isolators.

# %%
rows = []
for name in ("kbar", "R", "gamma"):
    true = truth["supports"][name]
    rows.append({
        "parameter": name, "true": true,
        "identified (window modelled)": res.values[name], "std. error": res.stderr[name],
        "error [%]": 100 * (res.values[name] - true) / true,
        "identified (window ignored)": res_plain.values[name],
        "error ignored [%]": 100 * (res_plain.values[name] - true) / true,
    })
print(f"update wall time: {t_win:.1f} s (window modelled), {t_plain:.1f} s (ignored); "
      f"model evaluations {res.nfev} / {res_plain.nfev}")
pd.DataFrame(rows).set_index("parameter").round(4)

# %%
print("correlation of the varied parameters", res.var_names)
print(np.round(res.correl, 3))
print("warnings:", res.warnings or "none")

# %%
f = test.f
chan = test.select(["3Z+"], ["1Z+"])
init_values = {k: params[k].value for k in params}
init_values.update(res.start_values)
init_values["gamma2"] = init_values["gamma"]
h_init = test.replace(data=windowed(init_values, f), coherence=None).select(["3Z+"], ["1Z+"])
h_upd = res.model_frf[0].select(["3Z+"], ["1Z+"])
fig = plot_frf_overlay([chan, h_init, h_upd], ["test", "initial model", "updated model"], f_range=(5, 1000),
                       title="A_ww,31: test against the initial and updated model (Fig. 4b,c style)")
fig.figure

# %% [markdown]
# ## The report
#
# `run_report` is what `ematk report` runs: import, PolyMAX fit of the test,
# this update, comparison, and a self-contained HTML file (figures embedded,
# PNGs next to it; `pdf=True` adds a PDF).  Here it runs on the raw impact
# records, so the rejected impacts are listed too.

# %%
out = Path(tempfile.mkdtemp(prefix="ematk-report-"))
t0 = time.perf_counter()
run = run_report(MEAS / "beam_fig4_time.uff", window_tau=TAU, out_dir=out, pdf=True)
print(f"report chain: {time.perf_counter() - t0:.1f} s")
print(run.summary())
print("stages [s]:", {k: round(v, 2) for k, v in run.timings.items()})

# %% [markdown]
# The Table 2-style comparison of the report: test modes (loss factors
# corrected for the window) beside the updated model's, paired by MAC and
# frequency.

# %%
from ematk.report.compare import pair_modes, percent_difference

t_m, m_m, mac = run.inputs.test_modes, run.inputs.model_modes, run.inputs.mac
pd.DataFrame([
    {"test f [Hz]": t_m.f_hz[i], "model f [Hz]": m_m.f_hz[j],
     "df [%]": float(percent_difference(m_m.f_hz[j], t_m.f_hz[i])),
     "test eta": t_m.eta[i], "model eta": m_m.eta[j], "MAC": mac[i, j]}
    for i, j in pair_modes(t_m.f_hz, m_m.f_hz, mac)
]).round(4)

# %%
print("files:", run.files.html, run.files.pdf, f"and {len(run.files.pngs)} PNGs")

# %%
print(f"notebook ran in {time.perf_counter() - t_start:.1f} s")
