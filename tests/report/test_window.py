"""The report's windowed model against the virtual hammer test's own windowed model.

``ematk.simulate.model_frf(setup, f, tau)`` windows the exact impulse
response in the time domain (pole terms shifted and truncated at the record
end exactly); the report's builder evaluates the exact model at
``omega - i / tau`` (:class:`ematk.update.PaperBeamBuilder` ``window_tau``).
Two independent routes to the same quantity.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

MEAS = Path(__file__).resolve().parents[2] / "measurements"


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
    win = base.with_window(tau)(values, f)
    plain = base(values, f)
    for j in range(ref.shape[1]):
        err_w = np.linalg.norm(win[:, j, 0] - ref[:, j, 0]) / np.linalg.norm(ref[:, j, 0])
        err_0 = np.linalg.norm(plain[:, j, 0] - ref[:, j, 0]) / np.linalg.norm(ref[:, j, 0])
        # measured: 0.008-0.21 % with the exact window (the rest is model_frf's record truncation,
        # exp(-T/tau) = e^-5), 10-46 % without it; the former modal correction gave 0.01-0.2 %
        assert err_w < 5e-3, (j, err_w)
        assert err_0 > 20 * err_w


class _Captured(Exception):
    pass


@pytest.mark.parametrize("given, expected", [(None, 0.2), (0.3, 0.3)])
def test_report_uses_the_files_window_unless_overridden(monkeypatch, tmp_path, given, expected):
    """The update inside ``run_report`` gets the exact-window builder: tau from the file, or the override."""
    import ematk.update
    from ematk.io import read_frf
    from ematk.report.pipeline import run_report

    if read_frf(MEAS / "beam_fig4_frf.uff").metadata.get("window", {}).get("exponential_tau_s") is None:
        pytest.fail("measurements/beam_fig4_frf.uff should record its exponential window (ID line 4)")

    def fake_update(test, builder, *args, **kwargs):
        raise _Captured(builder)

    monkeypatch.setattr(ematk.update, "update", fake_update)
    with pytest.raises(_Captured) as info:
        run_report(MEAS / "beam_fig4_frf.uff", out_dir=tmp_path, window_tau=given, band=(5.0, 1000.0))
    builder = info.value.args[0]
    assert builder.window_tau == pytest.approx(expected)
