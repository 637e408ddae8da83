"""ematk.update.leastsq_fit is lmfit's leastsq without lmfit: the same optimum, errors and covariance.

Reference: lmfit.minimize(method="leastsq") itself, on a problem that is not ematk's model (a damped
two-exponential decay with noise), with every kind of bound lmfit transforms.
"""

import lmfit
import numpy as np
import pytest

from ematk.update import Parameters
from ematk.update.leastsq import leastsq_fit
from ematk.update.parallel import ForkWorker

T = np.linspace(0.0, 5.0, 120)
RNG = np.random.default_rng(3)
Y = 3.0 * np.exp(-1.3 * T) + 0.8 * np.exp(-0.2 * T) * np.cos(2.1 * T) + 0.02 * RNG.standard_normal(T.size)


def _model(v):
    return v["a"] * np.exp(-v["b"] * T) + v["c"] * np.exp(-v["d"] * T) * np.cos(v["w"] * T) - Y


def _params(kind):
    p = kind()
    p.add("a", value=2.0, min=0.0, max=10.0)  # both bounds
    p.add("b", value=1.0, min=0.01)  # lower only
    p.add("c", value=0.5, max=5.0)  # upper only
    p.add("d", value=0.3)  # none
    p.add("w", value=2.0, min=1.0, max=3.0)
    p.add("scale", value=1.0, vary=False)
    p.add("c2", expr="c")
    return p


def _lmfit_fit(max_nfev=None):
    return lmfit.minimize(lambda p: _model(p.valuesdict()), _params(lmfit.Parameters), method="leastsq",
                          max_nfev=max_nfev)


@pytest.mark.parametrize("batch", [None, "sequential", "fork"])
def test_same_optimum_errors_and_covariance_as_lmfit(batch, monkeypatch):
    monkeypatch.setenv("EMATK_WORKERS", "2")  # the forked case forks even on a busy machine
    ref = _lmfit_fit()
    fn = None
    worker = ForkWorker(_model) if batch == "fork" else None
    if batch == "sequential":
        fn = lambda vals: [_model(v) for v in vals]  # noqa: E731
    elif batch == "fork":
        fn = worker.map
    try:
        res = leastsq_fit(lambda p: _model(p.valuesdict()), _params(Parameters), batch=fn)
    finally:
        if worker is not None:
            worker.close()
    assert res.success and ref.success and res.errorbars and ref.errorbars
    assert res.var_names == ref.var_names
    for n in ref.params:
        assert res.params[n].value == pytest.approx(ref.params[n].value, rel=1e-12, abs=1e-14), n
    np.testing.assert_allclose(res.covar, ref.covar, rtol=1e-9)
    for n in ref.var_names:
        assert res.params[n].stderr == pytest.approx(ref.params[n].stderr, rel=1e-9), n
        for m, c in ref.params[n].correl.items():
            assert res.params[n].correl[m] == pytest.approx(c, rel=1e-8, abs=1e-12)
    assert res.chisqr == pytest.approx(ref.chisqr, rel=1e-12)
    assert res.redchi == pytest.approx(ref.redchi, rel=1e-12)
    assert res.nfev == ref.nfev and res.ier == ref.ier


@pytest.mark.parametrize("max_nfev", [3, 7, 12])
def test_evaluation_limit_as_lmfit(max_nfev):
    ref = _lmfit_fit(max_nfev)
    res = leastsq_fit(lambda p: _model(p.valuesdict()), _params(Parameters), max_nfev=max_nfev,
                      batch=lambda vals: [_model(v) for v in vals])
    assert ref.aborted and res.aborted and not res.success and not res.errorbars
    assert res.ier == ref.ier == -1
    for n in ref.params:  # the last point evaluated, as lmfit returns it
        assert res.params[n].value == pytest.approx(ref.params[n].value, rel=1e-12, abs=1e-14), n
    assert res.chisqr == pytest.approx(ref.chisqr, rel=1e-12)


def test_input_not_modified():
    p = _params(Parameters)
    before = p.valuesdict()
    leastsq_fit(lambda q: _model(q.valuesdict()), p)
    assert p.valuesdict() == before
