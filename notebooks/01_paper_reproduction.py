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
# # 01 — Reproducing Noll, Dreyer & Singh from the public API
#
# Tables 2, 3 and 4 are computed with `ematk.beam` and printed beside the
# paper's printed values; Figs. 2, 3, 5, 6, 8, 9, 10 and 11 are regenerated
# with the plot functions of `ematk.report`.  Every number below is computed
# when the notebook runs; the only literal numbers are the paper's printed
# values (for comparison) and the model inputs.
#
# **Conventions and misprints** (from `../shared/paper/NOTES.md`, confirmed by
# `ematk.beam`; they matter for the numbers below):
#
# * Support scaling `k_t = kbar EI / L^3`, `k_l = R k_t` (Eq. 30's factor
#   `EI/(2 L^3)` contradicts Eq. 34 and misses Table 2 by up to 56 Hz).
# * Opposing inclination (Eq. 34): coupling `+(R-1) k_t / 2` at x = 0,
#   `-(R-1) k_t / 2` at x = L.
# * The 25.4 mm side bends (`I = b h^3 / 12`, b = 50.8 mm, h = 25.4 mm).
# * `Beam.paper()` uses E = 30e6 psi = 206.84 GPa and L = 36 in = 0.9144 m,
#   which reproduce the printed digits; the printed E = 207 GPa, L = 0.914 m
#   (`Beam.paper(printed=True)`) put every frequency 0.08–0.15 % high.
# * Eigenvalues `lambda_r^2 = omega_r^2 (1 + i eta_r)`; tables list
#   `omega_r / 2 pi` and `eta_r`.
# * Misprints: Table 1 rows 3 and 6 (`EI beta^3` must be `EI beta^2`); Eq. 44
#   (force ratio `tan(theta)`, identical at 45 deg); Eq. 23 normalises with the
#   plain transpose; Eq. 36's `±` order is reversed relative to the mode index.
# * Table 3 counting: free–free columns list the three planar rigid-body
#   zeros; the angled roller lists one zero.

# %%
import time

import numpy as np
import pandas as pd

import ematk
from ematk import beam as bm
from ematk.report import plot_complex_plane, plot_frf_overlay, plot_mode_shapes, plot_sweep

t_start = time.perf_counter()
beam = bm.Beam.paper()
L = beam.L
print(f"ematk {ematk.__version__}; beam: E = {beam.E / 1e9:.4f} GPa, L = {L:.4f} m, A = {beam.A * 1e6:.2f} mm^2")

# %% [markdown]
# ## Table 2 — first ten eigenvalues (R = 7.2, gamma = 0.1, theta = 45 deg, kbar = 34)

# %%
table2_system = bm.paper_setup(34.0, 7.2, 0.1, theta_deg=45.0)
exact = bm.exact_modes(table2_system, n=10)
fe = bm.fe_modes(table2_system, n_elements=18, n=10)
paper_t2 = pd.DataFrame(  # printed values of Table 2 (analytical f, eta; computational f, eta)
    {"paper f [Hz]": [62, 71, 194, 294, 513, 901, 1453, 2153, 2812, 2997],
     "paper eta": [0.02, 0.10, 0.07, 0.07, 0.03, 0.01, 0.00, 0.00, 0.00, 0.00],
     "paper FE f [Hz]": [62, 71, 194, 294, 512, 901, 1453, 2154, 2816, 3000]},
    index=pd.RangeIndex(1, 11, name="r"))
t2 = paper_t2.copy()
t2.insert(1, "ematk exact f [Hz]", np.round(exact.f_hz, 2))
t2.insert(3, "ematk exact eta", np.round(exact.eta, 4))
t2["ematk FE-18 f [Hz]"] = np.round(np.asarray(fe.f_hz)[:10], 2)
t2["exact - paper [Hz]"] = np.round(exact.f_hz - paper_t2["paper f [Hz]"].to_numpy(), 2)
print("completeness of the exact root set verified:", exact.complete)
t2

# %% [markdown]
# ## Table 3 — ideal boundary conditions, and Table 4 — strain-energy ratios of the angled roller
#
# The free–free system holds flexure and longitudinal modes together; they are
# separated by the bending strain-energy ratio `Pi_b / (Pi_b + Pi_l)`
# (Eqs. 47–48).

# %%
free = bm.exact_modes(bm.ideal_setup("free"), f_max=6000.0)
bend_free, _ = bm.strain_energy_ratios(free)
rigid = free.f_hz == 0
flex_ff = np.concatenate([free.f_hz[rigid], free.f_hz[~rigid & (bend_free > 0.5)]])[:9]
long_ff = np.concatenate([free.f_hz[rigid], free.f_hz[~rigid & (bend_free <= 0.5)]])[:5]
pinned = bm.exact_modes(bm.ideal_setup("pinned"), f_max=3500.0)
bend_pinned, _ = bm.strain_energy_ratios(pinned)
flex_pp = pinned.f_hz[bend_pinned > 0.5]  # the 2807 Hz rod mode (u = 0 at both ends) is not flexure
roller = bm.exact_modes(bm.ideal_setup("roller", theta_deg=45.0), n=9)


def col(values, n=9):
    v = np.full(n, np.nan)
    v[: min(n, len(values))] = np.asarray(values)[:n]
    return np.round(v, 1)


t3 = pd.DataFrame(
    {"free-free flexure": col(flex_ff), "paper": [0, 0, 0, 160, 442, 867, 1432, 2139, 2988],
     "pinned-pinned": col(flex_pp), "paper ": [71, 283, 636, 1131, 1768, 2546, 3465, np.nan, np.nan],
     "angled roller": col(roller.f_hz), "paper  ": [0, 71, 307, 633, 1154, 1724, 2551, 2644, 3568],
     "longitudinal free-free": col(long_ff), "paper   ": [0, 0, 0, 2807, 5614, np.nan, np.nan, np.nan,
                                                          np.nan]},
    index=pd.RangeIndex(1, 10, name="r"))
t3

# %%
bend_roller, long_roller = bm.strain_energy_ratios(roller)
t4 = pd.DataFrame(
    {"ematk Pi_b/Pi_total": np.round(bend_roller, 3),
     "paper Pi_b/Pi_total": [np.nan, 1.00, 1.00, 0.99, 0.99, 0.92, 0.97, 0.18, 0.90],
     "ematk Pi_l/Pi_total": np.round(long_roller, 3),
     "paper Pi_l/Pi_total": [np.nan, 0.00, 0.00, 0.01, 0.01, 0.08, 0.03, 0.82, 0.10]},
    index=pd.RangeIndex(1, 10, name="r"))
t4

# %% [markdown]
# ## Figs. 2 and 3 — rigid-body modes, coupled against coupling ignored
#
# "Coupling ignored" keeps the diagonal of each support stiffness matrix and
# drops its off-diagonal (u–w) terms.  Fig. 3 uses R = 10, theta = 45 deg;
# the paper does not state the kbar of Fig. 2, we use kbar = 1 (rigid regime).

# %%
def uncoupled(system):
    sup = [bm.Support(s.x, np.diag(np.diag(s.K)), s.C, s.name + " (diagonal)") for s in system.supports]
    return system.with_supports(sup)


x = np.linspace(0.0, L, 101)
sys_c = bm.paper_setup(1.0, 10.0, 0.0)
rb_c, rb_u = bm.rigid_body_modes(sys_c), bm.rigid_body_modes(uncoupled(sys_c))
Uc, Wc, _ = rb_c.shapes(x)
Uu, Wu, _ = rb_u.shapes(x)
fig2 = plot_mode_shapes(x / L, {"U": np.concatenate([Uu, Uc]).T, "W": np.concatenate([Wu, Wc]).T},
                        [f"uncoupled r={r + 1}" for r in range(3)] + [f"coupled r={r + 1}" for r in range(3)],
                        normalize=True, x_unit="-", title="Fig. 2: rigid-body modes (kbar = 1, R = 10)")
fig2.figure

# %%
kbars = np.logspace(-3, 2, 60)
lam_c = np.array([bm.rigid_body_modes(bm.paper_setup(k, 10.0, 0.0)).f_hz for k in kbars])
lam_u = np.array([bm.rigid_body_modes(uncoupled(bm.paper_setup(k, 10.0, 0.0))).f_hz for k in kbars])
fig3 = plot_sweep(kbars, lam_c[:, [0, 2]], ["r = 1 coupled", "r = 3 coupled"], reference=lam_u[:, [0, 2]],
                  reference_label="coupling ignored", ylabel="f [Hz]", logy=True,
                  title="Fig. 3: rigid-beam eigenvalues, R = 10, theta = 45 deg")
print("rigid-body f at kbar = 1: coupled", np.round(lam_c[np.argmin(abs(kbars - 1))], 2),
      "uncoupled", np.round(lam_u[np.argmin(abs(kbars - 1))], 2))
fig3.figure

# %% [markdown]
# ## Fig. 5 — exact direct solution against the 18-element FE model
#
# Cross accelerance `A_ww,31`: force at x = 0, response at x = 0.1 m, supports
# at the ends, Table 2 parameters.  The exact solution has no modal truncation.

# %%
f5 = np.linspace(5.0, 3500.0, 1400)
a_exact = bm.exact_frf(table2_system, f5, 0.0, 0.1, kind="accelerance")
a_fe = bm.fe_frf(table2_system, f5, 0.0, 0.1, n_elements=18, kind="accelerance")
fig5 = plot_frf_overlay([a_fe, a_exact], ["computational (FE, 18 elements)", "analytical (exact)"],
                        title="Fig. 5: A_ww,31")
h_e, h_f = a_exact.data[:, 0, 0], a_fe.data[:, 0, 0]
below = f5 < 1000
print("relative difference exact vs FE-18 below 1 kHz:",
      f"{np.linalg.norm(h_e[below] - h_f[below]) / np.linalg.norm(h_e[below]):.3%}")
fig5.figure

# %% [markdown]
# ## Fig. 6 — rigid against elastic formulation over kbar (R = 10, theta = 45 deg, gamma = 0)
#
# Modes are tracked through the sweep by continuation and eigenfunction
# correlation (`ematk.beam.sweep_modes`), not re-sorted.  The transition
# point is where the two formulations differ by 10 % in eigenvalue.

# %%
from ematk.beam.sweep import sweep_modes

k6 = np.logspace(-3, 3, 31)
sw6 = sweep_modes(lambda k: bm.paper_setup(k, 10.0, 0.0), k6, n_modes=3, margin=2, n_samples=21)
rig6 = np.array([bm.rigid_body_modes(bm.paper_setup(k, 10.0, 0.0)).f_hz for k in k6])
fig6 = plot_sweep(k6, sw6.f_hz, [f"r = {r} elastic" for r in (1, 2, 3)], reference=rig6,
                  reference_label="rigid", ylabel="f [Hz]", logy=True, title="Fig. 6a-c")
transition = [bm.rigid_transition_kbar(r, R=10.0, n_grid=12) for r in (1, 2, 3)]
print("transition kbar (10 % eigenvalue difference), r = 1, 2, 3:", np.round(transition, 2))
fig6.figure

# %%
shapes_d = {}
for r, kt in zip((1, 2, 3), transition):
    m_lo = bm.exact_modes(bm.paper_setup(1e-3, 10.0, 0.0), n=3)
    m_tr = bm.exact_modes(bm.paper_setup(kt, 10.0, 0.0), n=3)
    shapes_d[f"r={r}"] = np.stack([m_lo.shapes(x)[1][r - 1], m_tr.shapes(x)[1][r - 1]], axis=1)
fig6d = plot_mode_shapes(x / L, shapes_d, ["kbar = 1e-3", "kbar at transition"], normalize=True, x_unit="-",
                         title="Fig. 6d-f: W_r at kbar = 1e-3 and at the transition point")
fig6d.figure

# %% [markdown]
# ## Fig. 8 — eigenfunctions of the angled-roller limit (theta = 45 deg)

# %%
U8, W8, _ = roller.shapes(x)
el = roller.f_hz > 0
labels8 = [f"r = {r + 1}, {roller.f_hz[r]:.0f} Hz" for r in np.flatnonzero(el)[:5]]
fig8 = plot_mode_shapes(x / L, {"U": U8[el][:5].T, "W": W8[el][:5].T}, labels8, normalize=True, x_unit="-",
                        title="Fig. 8: angled roller eigenfunctions")
fig8.figure

# %% [markdown]
# ## Figs. 9 and 10 — modal loss factor and non-proportionality over kbar
#
# The paper does not state R and gamma for Figs. 9–11; we use **R = 10 (as
# Fig. 6) and gamma = 0.1 (as Table 2)** — an assumption, so peak heights are
# not expected to match the printed ones exactly.  `eta / gamma` is tracked
# through crossings (NOTES.md: ordering by frequency changes the peaks of
# modes 4–5).  `delta_r` (Eqs. 49–51) depends on how each complex
# eigenfunction's phase is fixed, which the paper does not state: shown with
# the Eq. 23 normalisation and with `W_r(0)` made real.

# %%
k9 = np.logspace(-2, 5, 29)
sw9 = sweep_modes(lambda k: bm.paper_setup(k, 10.0, 0.1), k9, n_modes=9, margin=2, n_samples=21)
fig9 = plot_sweep(k9, sw9.eta_norm, [f"r = {r}" for r in range(1, 10)], ylabel="eta_r / gamma [-]",
                  title="Fig. 9: normalised modal loss factor (R = 10, gamma = 0.1)")
print("peak eta/gamma per mode:", np.round(np.nanmax(sw9.eta_norm, axis=0), 2))
fig9.figure

# %%
k10 = np.logspace(-1, 4, 13)
delta_eq23 = np.full((k10.size, 9), np.nan)
delta_w0 = np.full((k10.size, 9), np.nan)
for i, k in enumerate(k10):
    m = bm.exact_modes(bm.paper_setup(k, 10.0, 0.1), n=9)
    delta_eq23[i, : m.n_modes] = bm.nonproportionality(m, phase="eq23")[:9]
    delta_w0[i, : m.n_modes] = bm.nonproportionality(m, phase="w0_real")[:9]
fig10 = plot_sweep(k10, delta_w0, [f"r = {r}" for r in range(1, 10)], markers=True, ylabel="delta_r [-]",
                   title="Fig. 10: non-proportionality index (phase: W_r(0) real)")
print("peak delta_r, Eq. 23 phase:", np.round(np.nanmax(delta_eq23, axis=0), 3))
print("peak delta_r, W(0) real:   ", np.round(np.nanmax(delta_w0, axis=0), 3))
fig10.figure

# %% [markdown]
# ## Fig. 11 — eigenfunctions in the complex plane at kbar = 500 (5 mm resolution)

# %%
x11 = np.linspace(0.0, L, int(round(L / 0.005)) + 1)
m11 = bm.exact_modes(bm.paper_setup(500.0, 10.0, 0.1), n=9)
U11, W11, _ = m11.shapes(x11)
sel = [3, 4, 5]
fig11 = plot_complex_plane({"w": W11[sel].T, "u": U11[sel].T},
                           [f"r = {r + 1}, {m11.f_hz[r]:.0f} Hz" for r in sel],
                           title="Fig. 11: Im against Re of the eigenfunctions, kbar = 500")
fig11.figure

# %%
print(f"notebook ran in {time.perf_counter() - t_start:.1f} s")
