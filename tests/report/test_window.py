"""The windowed model builder against the virtual hammer test's own windowed model.

``ematk.simulate.model_frf(setup, f, tau)`` windows the exact impulse
response in the time domain (pole terms shifted and truncated exactly);
:class:`ExponentialWindowBuilder` shifts the modal terms of the exact
model's modes.  Two independent routes to the same quantity.
"""

from __future__ import annotations

import numpy as np
import pytest

from ematk.report.window import ExponentialWindowBuilder


@pytest.fixture(scope="module")
def setup_and_builders():
    from ematk.simulate import HammerTestSetup
    from ematk.update import PaperBeamBuilder

    setup = HammerTestSetup()
    L = 0.9144
    xr = [p.x for p in setup.points]
    rd = [p.direction for p in setup.points]
    base = PaperBeamBuilder(x_force=0.0, x_response=xr, response_dir=rd, kind="accelerance",
                            x_supports=(setup.support_inset, L - setup.support_inset))
    values = {"kbar": setup.kbar, "R": setup.R, "gamma": setup.gamma, "theta": setup.theta_deg,
              "gamma2": setup.gamma}
    return setup, base, values


def test_windowed_builder_matches_simulator(setup_and_builders):
    from ematk.simulate import model_frf

    setup, base, values = setup_and_builders
    tau = 0.2
    f = np.arange(5.0, 1001.0)
    ref = model_frf(setup, f, tau=tau, mass_loaded=False).data
    win = ExponentialWindowBuilder(base, tau)(values, f)
    plain = base(values, f)
    for j in range(ref.shape[1]):
        err_w = np.linalg.norm(win[:, j, 0] - ref[:, j, 0]) / np.linalg.norm(ref[:, j, 0])
        err_0 = np.linalg.norm(plain[:, j, 0] - ref[:, j, 0]) / np.linalg.norm(ref[:, j, 0])
        # measured: 0.01-0.2 % with the window model, 10-46 % without it
        assert err_w < 5e-3, (j, err_w)
        assert err_0 > 20 * err_w


def test_delegation_and_validation(setup_and_builders):
    _, base, values = setup_and_builders
    win = ExponentialWindowBuilder(base, 0.5)
    assert win.kind == base.kind and win.x_supports == base.x_supports
    assert list(win.default_params()) == list(base.default_params())
    import pickle

    back = pickle.loads(pickle.dumps(win))
    np.testing.assert_allclose(back(values, [100.0]), win(values, [100.0]))
    with pytest.raises(Exception, match="> 0 s"):
        ExponentialWindowBuilder(base, 0.0)
