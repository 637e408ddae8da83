"""The band-split model-error covariance (:func:`ematk.update.covariance.model_error_covariance`).

Reference: ordinary least squares of a straight line on two halves of the x range and on the whole,
with Gaussian noise of known sigma (closed-form covariances).  A correct model (a line) gives sub-band
estimates that differ from the full-band one by noise only: the term stays below the noise covariance
on average and the coverage of the intervals stays at its nominal level.  A wrong model (a parabola
fitted by a line) moves the sub-band slopes apart by far more than the noise: the term takes the
spread, in the parameters' own units.
"""

from __future__ import annotations

import numpy as np

from ematk.update.covariance import model_error_covariance

X = np.linspace(0.0, 1.0, 400)
SIGMA = 0.05
NAMES = ["a", "b"]


def _ols(x, y):
    A = np.stack([np.ones_like(x), x], axis=1)
    p = np.linalg.lstsq(A, y, rcond=None)[0]
    return p, SIGMA**2 * np.linalg.inv(A.T @ A)


def _fits(y):
    p, C = _ols(X, y)
    subs = []
    for sel in (X < 0.5, X >= 0.5):
        pk, Ck = _ols(X[sel], y[sel])
        subs.append({"names": NAMES, "values": dict(zip(NAMES, pk)), "cov": Ck.tolist()})
    return dict(zip(NAMES, p)), C, subs


def test_correct_model_adds_little_and_keeps_the_coverage():
    rng = np.random.default_rng(1)
    truth = np.array([0.3, 1.2])
    ratios, cov_plain, cov_me = [], 0, 0
    n = 300
    for _ in range(n):
        y = truth[0] + truth[1] * X + SIGMA * rng.standard_normal(X.size)
        v, C, subs = _fits(y)
        M = model_error_covariance(subs, NAMES, v, C)
        assert np.all(np.linalg.eigvalsh(M) >= -1e-15)
        ratios.append(np.diag(M) / np.diag(C))
        z0 = (v["b"] - truth[1]) / np.sqrt(C[1, 1])
        z1 = (v["b"] - truth[1]) / np.sqrt(C[1, 1] + M[1, 1])
        cov_plain += abs(z0) <= 1.96
        cov_me += abs(z1) <= 1.96
    # noise alone: the term is on average a fraction of the noise covariance (clipping keeps it >= 0)
    assert np.all(np.mean(ratios, axis=0) < 1.0)
    assert cov_me >= cov_plain >= 0.92 * n
    assert cov_me <= 0.995 * n  # not a blanket widening: intervals still fail now and then


def test_wrong_model_takes_the_sub_band_spread():
    rng = np.random.default_rng(2)
    y = 0.3 + 1.2 * X + 0.8 * X**2 + SIGMA * rng.standard_normal(X.size)
    v, C, subs = _fits(y)
    M = model_error_covariance(subs, NAMES, v, C)
    d = np.array([s["values"]["b"] - v["b"] for s in subs])
    # the half-range slopes differ by 0.8 (d/dx of 0.8 x^2 at 0.25 and 0.75) against a noise sd ~0.02
    assert np.sqrt(M[1, 1]) > 10 * np.sqrt(C[1, 1])
    assert 0.8 < M[1, 1] / np.mean(d**2) < 1.01  # the spread itself, less the small noise part
    # names absent from the sub-band fits (e.g. positions held there) get zero rows
    M2 = model_error_covariance(subs, ["a", "b", "x1"], {**v, "x1": 0.05},
                                np.pad(C, ((0, 1), (0, 1))) + np.diag([0, 0, 1e-8]))
    assert np.allclose(M2[:2, :2], M) and np.all(M2[2] == 0) and np.all(M2[:, 2] == 0)
    # fewer than two usable sub-bands: no term
    assert not np.any(model_error_covariance(subs[:1], NAMES, v, C))
