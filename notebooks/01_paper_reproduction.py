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
from ematk.report import plot_complex_plane, plot_frf_overlay, plot_mode_shapes, plot_sweep, plot_sweep_panels

t_start = time.perf_counter()
beam = bm.Beam.paper()
L = beam.L
print(f"ematk {ematk.__version__}; beam: E = {beam.E / 1e9:.4f} GPa, L = {L:.4f} m, A = {beam.A * 1e6:.2f} mm^2")

# %% [markdown]
# ## Table 2 — first ten eigenvalues (R = 7.2, gamma = 0.1, theta = 45 deg, kbar = 34)

# %%
table2_system = bm.paper_setup(34.0, 7.2, 0.1, theta_deg=45.0)
exact = bm.exact_modes(table2_system, n_modes=10)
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
roller = bm.exact_modes(bm.ideal_setup("roller", theta_deg=45.0), n_modes=9)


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
sh_c, sh_u = rb_c.shapes(x), rb_u.shapes(x)  # ModeShapes (u, w, slope), each (n_modes, n_x)
fig2 = plot_mode_shapes(x / L, {"U": np.concatenate([sh_u.u, sh_c.u]), "W": np.concatenate([sh_u.w, sh_c.w])},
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
fig6 = plot_sweep_panels(k6, sw6.f_hz, [(0,), (1,), (2,)], [f"r = {r}" for r in (1, 2, 3)],
                         panel_titles=["(a) r = 1", "(b) r = 2", "(c) r = 3"], reference=rig6,
                         reference_label="rigid body", ylabel="f [Hz]", logy=True,
                         title="Fig. 6a-c: undamped eigenvalues, elastic (solid) vs rigid-body (dashed) formulation")
transition = [bm.rigid_transition_kbar(r, R=10.0, n_grid=12) for r in (1, 2, 3)]
print("transition kbar (10 % eigenvalue difference), r = 1, 2, 3:", np.round(transition, 2))
fig6.figure

# %%
shapes_d = {}
for r, kt in zip((1, 2, 3), transition):
    m_lo = bm.exact_modes(bm.paper_setup(1e-3, 10.0, 0.0), n_modes=3)
    m_tr = bm.exact_modes(bm.paper_setup(kt, 10.0, 0.0), n_modes=3)
    shapes_d[f"r={r}"] = np.stack([m_lo.shapes(x).w[r - 1], m_tr.shapes(x).w[r - 1]])  # (2 cases, n_x)
fig6d = plot_mode_shapes(x / L, shapes_d, ["kbar = 1e-3", "kbar at transition"], normalize=True, x_unit="-",
                         title="Fig. 6d-f: W_r at kbar = 1e-3 and at the transition point")
fig6d.figure

# %% [markdown]
# ## Fig. 8 — eigenfunctions of the angled-roller limit (theta = 45 deg)

# %%
U8, W8, _ = roller.shapes(x)
el = roller.f_hz > 0
labels8 = [f"r = {r + 1}, {roller.f_hz[r]:.0f} Hz" for r in np.flatnonzero(el)[:5]]
fig8 = plot_mode_shapes(x / L, {"U": U8[el][:5], "W": W8[el][:5]}, labels8, normalize=True, x_unit="-",
                        title="Fig. 8: angled roller eigenfunctions")
fig8.figure

# %% [markdown]
# ## Figs. 9 and 10 — modal loss factor, natural frequency and non-proportionality over kbar
#
# The paper does not state R and gamma for Figs. 9–11; we use **R = 10 (as
# Fig. 6) and gamma = 0.1 (as Table 2)** — an assumption, so peak heights are
# not expected to match the printed ones exactly.
#
# **Mode tracking.** One sweep (`ematk.beam.sweep_modes`) follows the nine
# lowest modes at the smallest kbar through every crossing and veering by
# eigenfunction correlation (MAC), with step bisection where a link is weak;
# mode r is the same physical branch over the whole kbar axis of Figs. 9 and
# 10, not the r-th frequency at each kbar (NOTES.md: ordering by frequency
# changes the peaks of modes 4–5).  The `order` array of the sweep shows where
# tracked modes swap frequency rank.
#
# **Fig. 9 normalisations.** `eta_bar_r = eta_r / gamma` (Section 8).  The
# paper only says "all values are normalized" for the natural frequency; we
# plot `omega_bar_r(kbar) = omega_r(kbar) / omega_r(kbar_max)`, each tracked
# mode's `omega_r = sqrt(Re lambda_r^2)` divided by its own value at the
# stiffest support of the sweep (kbar_max = 1e5), so `omega_bar_r = 1` at
# kbar_max by construction.  The frequencies at kbar_max are printed beside
# the ideal pinned–pinned limit (u = w = 0 at both ends, same frequency rank)
# to show how far kbar_max still is from rigid supports for each mode.

# %%
k9 = np.logspace(-2, 5, 43)
sw9 = bm.sweep_modes(lambda k: bm.paper_setup(k, 10.0, 0.1), k9, n_modes=9, margin=2, n_samples=21)
labels9 = [f"r = {r}" for r in range(1, 10)]
omega_bar = sw9.f_hz / sw9.f_hz[-1]
# the paper's panels: (a) rigid-body modes r = 1-3, (b) r = 4-6, (c) r = 7-9
groups9 = [(0, 1, 2), (3, 4, 5), (6, 7, 8)]
panels9 = ["(a) r = 1-3 (rigid-body modes)", "(b) r = 4-6", "(c) r = 7-9"]
fig9 = plot_sweep_panels(k9, sw9.eta_norm, groups9, labels9, panel_titles=panels9, ylabel="eta_r / gamma [-]",
                         title="Fig. 9: eta_r / gamma, tracked modes (R = 10, gamma = 0.1)")
fig9_omega = plot_sweep_panels(k9, omega_bar, groups9, labels9, panel_titles=panels9, logy=True,
                               ylabel=f"omega_r(kbar) / omega_r(kbar = {k9[-1]:g}) [-]",
                               title="Fig. 9: normalised natural frequency, tracked modes")
pinned9 = bm.exact_modes(bm.ideal_setup("pinned"), n_modes=int(sw9.order[-1].max()) + 1)


def sig3(v):
    """Round to 3 significant digits (for printing kbar values)."""
    return np.array([float(f"{a:.3g}") for a in np.ravel(v)])


i_peak9 = np.nanargmax(sw9.eta_norm, axis=0)
t9 = pd.DataFrame(
    {"peak eta/gamma": np.round(sw9.eta_norm[i_peak9, np.arange(9)], 3),
     "at kbar": sig3(k9[i_peak9]),
     "f at kbar_max [Hz]": np.round(sw9.f_hz[-1], 1),
     "freq. rank at kbar_max": sw9.order[-1] + 1,
     "pinned-pinned f (same rank) [Hz]": np.round(pinned9.f_hz[sw9.order[-1]], 1)},
    index=pd.RangeIndex(1, 10, name="r"))
print("tracked modes whose frequency rank changes over the sweep:",
      [r + 1 for r in range(9) if np.any(sw9.order[:, r] != sw9.order[0, r])])
print("paper (Section 8): peak eta/gamma 0.4-0.6 for r = 4-6, 0.1-0.4 for r = 7-9; computed:",
      f"r = 4-6: {t9['peak eta/gamma'].iloc[3:6].min():.2f}-{t9['peak eta/gamma'].iloc[3:6].max():.2f},",
      f"r = 7-9: {t9['peak eta/gamma'].iloc[6:9].min():.2f}-{t9['peak eta/gamma'].iloc[6:9].max():.2f}")
t9

# %%
fig9.figure

# %%
fig9_omega.figure

# %% [markdown]
# **Fig. 10 phase convention.** `delta_r` (Eqs. 49–51) depends on how each
# complex eigenfunction's phase is fixed before Re and Im are taken, which the
# paper does not state (NOTES.md: with the Eq. 23 normalisation the per-mode
# peaks are about 0.01–0.15, not the printed 0.18–0.45; fixing `W_r(0)` real
# reaches the printed range, but the convention is not known).  **The figure
# plots `phase="max_real"`**: each mode is rotated so that its largest-modulus
# sample of `[U_r; W_r]` is real.  This is robust: "W(0) real" takes the phase
# from a single sample, which is meaningless where `W_r(0)` is near zero (a
# mode with a node near the support) or where `W` itself is negligible (the
# first longitudinal mode, tracked as r = 9 from small kbar, has `|W| ~ 1e-5 |U|`
# and takes `W`'s small support-loss phase, so its `delta` does not go to 0 as
# kbar -> 0 although the rigid-body/proportional limit is `delta = 0`, as the
# paper states).  The table gives each convention's peak per mode and, for
# "W(0) real", `|W_r(0)| / max|W_r|` at its peak (small = the peak comes from
# the phase of a near-zero sample).  `delta` is evaluated every 5 mm (as Fig.
# 11) on the modes of the same tracked sweep.

# %%
phases = {"max_real": "max. |[U;W]| real", "w0_real": "W(0) real", "eq23": "Eq. 23"}
x10 = np.linspace(0.0, L, int(round(L / 0.005)) + 1)
delta = {p: np.full(sw9.lambda2.shape, np.nan) for p in phases}
w0_ratio = np.full(sw9.lambda2.shape, np.nan)
n_solve = int(sw9.order.max()) + 3  # every tracked mode is among the lowest n_solve
for i, k in enumerate(k9):
    m = bm.exact_modes(bm.paper_setup(k, 10.0, 0.1), n_modes=n_solve)
    lam = np.asarray(m.lambda2)
    rel = np.abs(sw9.lambda2[i][:, None] - lam[None, :]) / np.abs(sw9.lambda2[i])[:, None]
    j = np.argmin(rel, axis=1)  # the solved mode of each tracked eigenvalue
    if rel[np.arange(9), j].max() > 1e-6 or np.unique(j).size != 9:
        raise RuntimeError(f"kbar = {k:g}: tracked eigenvalues not found among the solved modes")
    for p in phases:
        delta[p][i] = bm.nonproportionality(m, phase=p, x=x10)[j]
    W_abs = np.abs(m.shapes(x10).w)
    w0_ratio[i] = (W_abs[:, 0] / W_abs.max(axis=1))[j]

fig10 = plot_sweep_panels(k9, delta["max_real"], groups9, labels9, panel_titles=panels9, markers=True,
                          ylabel="delta_r [-]", title="Fig. 10: delta_r, tracked modes (phase: max |[U;W]| real)")
cols, r9 = {}, np.arange(9)
for p, name in phases.items():
    ip = np.nanargmax(delta[p], axis=0)
    cols[f"peak delta ({name})"] = np.round(delta[p][ip, r9], 3)
    cols[f"at kbar ({name})"] = sig3(k9[ip])
    if p == "w0_real":
        cols["|W(0)|/max|W| at that peak"] = np.round(w0_ratio[ip, r9], 3)
for p in ("max_real", "w0_real"):
    cols[f"delta at kbar = {k9[0]:g} ({phases[p]})"] = np.round(delta[p][0], 3)
t10 = pd.DataFrame(cols, index=pd.RangeIndex(1, 10, name="r"))
for p, name in phases.items():
    pk = np.nanmax(delta[p], axis=0)
    print(f"per-mode peak delta_r, {name:>17}: range {pk.min():.3f}-{pk.max():.3f} over r = 1-9, "
          f"{pk[3:].min():.3f}-{pk[3:].max():.3f} over the elastic modes r = 4-9")
print("paper (Section 8): peaks 0.18-0.45; delta_r = 0 for small kbar")
t10

# %%
fig10.figure

# %% [markdown]
# ## Fig. 11 — eigenfunctions in the complex plane at kbar = 500 (5 mm resolution)
#
# Same phase convention as Fig. 10 (largest-modulus sample of `[U_r; W_r]`
# real), equal axis scales: a nearly real mode is a straight line along the
# real axis, a complex one an ellipse.  Shown: the least, the median and the
# most complex of the nine lowest modes at kbar = 500 (by `delta_r`),
# numbered in frequency order at kbar = 500.

# %%
x11 = np.linspace(0.0, L, int(round(L / 0.005)) + 1)
m11 = bm.exact_modes(bm.paper_setup(500.0, 10.0, 0.1), n_modes=9)
U11, W11, _ = m11.shapes(x11)
V11 = np.concatenate([U11, W11], axis=1)
rot11 = np.exp(-1j * np.angle(V11[np.arange(V11.shape[0]), np.argmax(np.abs(V11), axis=1)]))
d11 = bm.nonproportionality(m11, phase="max_real", x=x11)
rank11 = np.argsort(d11)
sel = sorted({int(rank11[0]), int(rank11[d11.size // 2]), int(rank11[-1])})  # least, median, most complex
fig11 = plot_complex_plane({"w": (W11 * rot11[:, None])[sel], "u": (U11 * rot11[:, None])[sel]},
                           [f"r = {r + 1}, {m11.f_hz[r]:.0f} Hz, delta = {d11[r]:.3f}" for r in sel],
                           title="Fig. 11: Im against Re of the eigenfunctions, kbar = 500")
fig11.figure

# %%
print(f"notebook ran in {time.perf_counter() - t_start:.1f} s")
