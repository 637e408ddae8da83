"""Calibration of f_std / eta_std over repeated noise draws, and comparison with the Cramér-Rao bound.

One random system (:func:`ematk.modal.random_systems.random_system`, seed 7:
6 modes incl. a pair 2 % apart, 6 responses, accelerance, 1 % noise) is
fitted on ``N_DRAWS = 40`` independent noise draws.  The 95 % intervals
``f +- 1.96 f_std`` and ``eta +- 1.96 eta_std`` must hold the truth for at
least 90 % of the ~240 (mode, draw) intervals.  Sample size: with a true
coverage of 95 % the observed fraction falls below 90 % with probability
~1e-3 (binomial, n = 240; normal approximation z = 3.6); a coverage of 85 %
passes with probability ~1 %; the 38-44 % of the previous estimator fails
surely.  The reported ``f_std`` is the Cramér-Rao bound
(:func:`ematk.modal.crb.cramer_rao`, computed here from the truth) evaluated
at the estimate: the median ratio must lie within 20 % of 1, and the rms
error within 1.3 bound standard deviations (efficiency).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import beta

from ematk import modal
from ematk.modal import ModalTable
from ematk.modal.crb import cramer_rao
from ematk.modal.lscf import polymax
from ematk.modal.random_systems import match_modes, random_system

N_DRAWS = 40


def truth_table(s) -> ModalTable:
    lam2 = (2 * np.pi * s.f_hz) ** 2 * (1 + 1j * s.eta)
    return ModalTable(lambda2=lam2, residues=s.A[:, :, None],
                      response=[f"{j}Z+" for j in range(1, s.A.shape[1] + 1)], reference=["1Z+"])


def clopper_pearson_lower(k: int, n: int, conf: float = 0.95) -> float:
    """One-sided lower confidence bound of a binomial proportion."""
    return float(beta.ppf(1 - conf, k, n - k + 1)) if k > 0 else 0.0


@pytest.mark.slow
@pytest.mark.parametrize("method", ["polymax", "rfp"])
def test_intervals_cover_the_truth(method):
    base = random_system(7, "accelerance", df=1.0)
    kw = dict(response=["1Z+"], reference=["1Z+"]) if method == "rfp" else {}
    sig = base.sigma[:1, None] if method == "rfp" else base.sigma[:, None]
    bound = cramer_rao(base.f, truth_table(base), "accelerance", sig, **kw)
    zf, ze, ratio, err = [], [], [], []
    for d in range(N_DRAWS):
        s = base.redraw(10_000 + d)
        frf = s.frf()
        table = modal.rfp(frf.select(**kw)) if method == "rfp" else polymax(frf)
        hit, spurious = match_modes(s.f_hz, s.eta, table.f_hz)
        assert np.all(hit >= 0) and not spurious.any(), (d, table.f_hz, s.f_hz)
        j = hit
        zf.append((table.f_hz[j] - s.f_hz) / table.f_std[j])
        ze.append((table.eta[j] - s.eta) / table.eta_std[j])
        ratio.append(table.f_std[j] / bound.f_std)
        err.append((table.f_hz[j] - s.f_hz) / bound.f_std)
    zf, ze = np.concatenate(zf), np.concatenate(ze)
    n = zf.size
    for name, z in (("f", zf), ("eta", ze)):
        k = int(np.sum(np.abs(z) < 1.96))
        msg = f"{name}: {k}/{n} covered, 95 % lower bound {clopper_pearson_lower(k, n):.3f}"
        assert k / n >= 0.90, msg
    ratio = np.median(np.concatenate(ratio))
    assert abs(ratio - 1) < 0.2, ratio
    rms = np.sqrt(np.mean(np.concatenate(err) ** 2))
    assert rms < 1.3, rms
