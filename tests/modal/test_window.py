"""Exponential-window correction of fitted modal tables (``ematk fit``).

References: (a) the exact pole shift ``p = p' - i/tau`` inverted on tables
built from known poles; (b) a viscous synthetic system whose windowed FRF is
synthesised exactly (the window ``exp(-t/tau)`` moves every pole of the
impulse response by ``+i/tau`` and keeps the viscous residues); (c) the
simulated Fig. 4 measurement set, whose true modes are in
``measurements/truth.json`` (``modes_bare_structure``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from conftest import rel_err, separated

from ematk.cli import main
from ematk.errors import DataError
from ematk.modal import ModalTable, correct_table, synthetic_frf, window_tau_from_metadata
from ematk.windows import window_metadata

MEAS = Path(__file__).resolve().parents[2] / "measurements"


def run_json(capsys, *argv):
    code = main(["fit", *map(str, argv), "--json"])
    out = capsys.readouterr().out
    assert code == 0, out
    return json.loads(out)


@pytest.mark.parametrize(
    "meta, tau",
    [
        # the canonical form (ematk.windows.window_metadata; beam models, acquire, simulate)
        ({"window": {"type": "exponential", "exponential_tau_s": 0.05}}, 0.05),
        ({"window": {"type": "none", "exponential_tau_s": None}}, None),
        # the older forms, still read
        ({"window": {"response": "exponential", "exponential_tau_s": 0.2}}, 0.2),  # UFF reader / old acquire
        ({"window": {"response": "none", "exponential_tau_s": None}}, None),  # old acquire, no window
        ({"window": {"type": "exponential", "tau_s": 0.07}}, 0.07),
        ({"window": {"tau": 0.08}}, 0.08),
        ({"window": "exp:0.3"}, 0.3),
        ({"window": "EXP:0.3"}, 0.3),
        ({"exponential_tau_s": 0.1}, 0.1),  # old simulate.model_frf (top level)
        ({"window_tau_s": 0.11}, 0.11),
        ({"window_tau_s": None}, None),
        ({"window": {"type": "hanning"}}, None),
        ({}, None),
        (None, None),
    ],
)
def test_tau_from_metadata(meta, tau):
    assert window_tau_from_metadata(meta) == tau


def test_window_metadata_is_the_one_written_form_and_reads_back():
    assert window_metadata(0.2) == {"type": "exponential", "exponential_tau_s": 0.2}
    assert window_metadata(None) == {"type": "none", "exponential_tau_s": None}
    assert window_metadata(0.2, force="rectangular")["force"] == "rectangular"
    for tau in (None, 0.2, 1e-3):
        assert window_tau_from_metadata({"window": window_metadata(tau)}) == tau
    with pytest.raises(DataError, match="must be > 0"):
        window_metadata(-1.0)


@pytest.mark.parametrize("bad", [-0.2, 0.0, "abc", float("inf")])
def test_tau_from_metadata_rejects_bad_values(bad):
    with pytest.raises(DataError, match="exponential window time constant"):
        window_tau_from_metadata({"window": {"exponential_tau_s": bad}})


@pytest.mark.parametrize("damping", ["hysteretic", "viscous"])
def test_correct_table_inverts_exact_pole_shift(damping):
    truth = separated(damping)
    tau = 0.05
    p = truth.omega_pole
    windowed_lam2 = (p + 1j / tau) ** 2
    res = truth.residues
    if damping == "hysteretic":  # A = 2 i p R with R unchanged by the window
        res = res * ((p + 1j / tau) / p)[:, None, None]
    windowed = truth.replace(lambda2=windowed_lam2, residues=res, f_std=[0.1, 0.2, 0.3],
                             eta_std=[1e-3, 2e-3, 3e-3])
    # the window adds about 2/(omega tau) to eta: 0.064 at 100 Hz for eta 0.01
    assert np.all(windowed.eta - truth.eta > 0.8 * 2 / (2 * np.pi * truth.f_hz * tau))
    out = correct_table(windowed, tau)
    np.testing.assert_allclose(out.lambda2, truth.lambda2, rtol=1e-12)
    np.testing.assert_allclose(out.eta, truth.eta, rtol=1e-9)
    np.testing.assert_allclose(out.zeta, truth.zeta, rtol=1e-9)
    np.testing.assert_allclose(out.residues, truth.residues, rtol=1e-12)
    np.testing.assert_allclose(out.extra["eta_windowed"], windowed.eta)
    assert out.extra["window_tau_s"] == tau
    # first-order std propagation: d eta / d eta' = 1 + O(eta'/(omega tau)) here
    assert np.all(np.abs(out.eta_std / windowed.eta_std - 1) < 0.1)
    assert np.all(np.abs(out.f_std / windowed.f_std - 1) < 0.01)


def test_correct_table_rejects_bad_tau():
    with pytest.raises(DataError):
        correct_table(ModalTable([1e4 + 1e2j]), -1.0)


@pytest.fixture
def windowed_viscous_uff(tmp_path):
    """Viscous 3-mode system, FRF as estimated with an exponential window tau (exact), in UFF."""
    from ematk.io import write_frf

    truth = separated("viscous")
    tau = 0.08
    win = truth.replace(lambda2=(truth.omega_pole + 1j / tau) ** 2)
    frf = synthetic_frf(np.linspace(50.0, 400.0, 701), win, kind="accelerance", noise=0.002, seed=3)
    frf = type(frf)(frf.f, frf.data, frf.response, frf.reference, kind=frf.kind,
                    metadata={"window": {"response": "exponential", "exponential_tau_s": tau}})
    path = tmp_path / "windowed.uff"
    write_frf(path, frf)
    return path, truth, tau


def test_cli_corrects_viscous_synthetic(capsys, windowed_viscous_uff):
    path, truth, tau = windowed_viscous_uff
    out = run_json(capsys, path, "--method", "polymax", "--modes", "3", "--damping", "viscous")
    assert out["window_tau_s"] == pytest.approx(tau)
    f = np.array([m["f_hz"] for m in out["modes"]])
    zeta = np.array([m["zeta"] for m in out["modes"]])[np.argsort(f)]
    assert rel_err(np.sort(f), truth.f_hz).max() < 1e-3
    assert rel_err(zeta, truth.zeta).max() < 0.03
    raw = run_json(capsys, path, "--method", "polymax", "--modes", "3", "--damping", "viscous",
                   "--no-window-correction")
    assert raw["window_tau_s"] is None
    zeta_raw = np.array([m["zeta"] for m in raw["modes"]])[np.argsort([m["f_hz"] for m in raw["modes"]])]
    assert rel_err(zeta_raw, truth.zeta).min() > 0.2  # uncorrected: + 1/(omega tau), 26 % at 300 Hz
    # an explicit --window-tau overrides the metadata
    same = run_json(capsys, path, "--method", "polymax", "--modes", "3", "--damping", "viscous",
                    "--window-tau", str(tau))
    np.testing.assert_allclose([m["zeta"] for m in same["modes"]], [m["zeta"] for m in out["modes"]],
                               rtol=1e-12)
    half = run_json(capsys, path, "--method", "polymax", "--modes", "3", "--damping", "viscous",
                    "--window-tau", str(2 * tau))
    assert half["window_tau_s"] == pytest.approx(2 * tau)
    zeta_half = np.array([m["zeta"] for m in half["modes"]])[np.argsort([m["f_hz"] for m in half["modes"]])]
    assert np.all(zeta_half > zeta * 1.05)


def test_cli_measured_fig4_corrected_loss_factors(capsys):
    """Simulated Fig. 4 set (tau = 0.2 s): corrected eta within 5 % of the true modes.

    Modes 2..6 (79.4, 220, 279, 476, 874 Hz) are checked; mode 1 (77.3 Hz,
    2.7 % below mode 2 and much weaker in these FRFs) is not well separated.
    """
    truth = json.loads((MEAS / "truth.json").read_text())["modes_bare_structure"]
    f_true = np.array(truth["f_hz"])
    eta_true = np.array(truth["eta"])
    path = MEAS / "beam_fig4_frf.uff"
    out = run_json(capsys, path, "--method", "polymax", "--band", "20", "1000")
    assert out["window_tau_s"] == pytest.approx(0.2)
    f = np.array([m["f_hz"] for m in out["modes"]])
    eta = np.array([m["eta"] for m in out["modes"]])
    checked = []
    for j in range(1, 6):
        i = int(np.argmin(np.abs(f - f_true[j])))
        assert abs(f[i] / f_true[j] - 1) < 2e-3, (f, f_true[j])
        assert abs(eta[i] / eta_true[j] - 1) < 0.05, (j, eta[i], eta_true[j])
        checked.append(i)
    assert len(set(checked)) == 5
    raw = run_json(capsys, path, "--method", "polymax", "--band", "20", "1000", "--no-window-correction")
    eta_raw = np.array([m["eta"] for m in raw["modes"]])
    i2 = int(np.argmin(np.abs(f - f_true[1])))
    # uncorrected: + 2/(omega tau) = 0.020 on mode 2, i.e. 17 % too large
    assert eta_raw[i2] / eta_true[1] - 1 > 0.1


def test_cli_window_tau_must_be_positive(capsys, windowed_viscous_uff):
    path, _, _ = windowed_viscous_uff
    assert main(["fit", str(path), "--method", "polymax", "--modes", "3", "--window-tau", "-1"]) == 2
    assert "--window-tau" in capsys.readouterr().err
