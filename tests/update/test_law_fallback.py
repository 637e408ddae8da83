"""Law choice when a candidate is not identifiable (issue 14): it is dropped with its reason, a simpler
law is chosen and ``ematk update`` succeeds; exit 1 only when no candidate works.

The data are a virtual test (:func:`ematk.virtual_test.virtual_fig4_frf`: time records, hammer, noise,
window, H1 of 8 impacts, solved by the independent continuous-beam solver) with fractional mounts on a
Timoshenko beam, not the identification model's own data.  On 100-400 Hz of one channel (one
resonance pair) the three fractional parameters are not determined by the data.
"""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from ematk.cli import main
from ematk.update.identification import REL_STDERR_MAX, band_centre, candidate_problem


def _result(success=True, errorbars=True, values=None, stderr=None, message="Fit succeeded."):
    values = values or {"kbar": 34.0, "d": 3.0, "tau": 6e-5, "alpha": 0.45, "R": 5.0}
    stderr = stderr or {n: 0.01 * abs(v) for n, v in values.items()}
    return SimpleNamespace(minimizer_result=SimpleNamespace(success=success, errorbars=errorbars),
                           message=message, var_names=list(values), values=values, stderr=stderr)


def test_candidate_problem_names_the_reason():
    assert candidate_problem(_result(), "fractional") is None
    why = candidate_problem(_result(errorbars=False, message="Could not estimate error-bars."), "fractional")
    assert why.startswith("no convergence") and "error-bars" in why
    assert candidate_problem(_result(success=False), "hysteretic").startswith("no convergence")
    # stopped at the evaluation limit (lmfit: aborted, ier -1, no error bars): judged by the stated errors
    stopped = _result(success=False, errorbars=False, message="Fit aborted")
    stopped.minimizer_result.aborted = True
    assert candidate_problem(stopped, "fractional") is None
    stopped.stderr = dict(stopped.stderr, tau=2 * stopped.values["tau"])
    assert candidate_problem(stopped, "fractional").startswith("not identifiable")
    vals = {"kbar": 34.0, "d": 3.0, "tau": 6e-5, "alpha": 0.45, "R": 5.0}
    se = {n: 0.01 * abs(v) for n, v in vals.items()}
    se["tau"] = 1.01 * REL_STDERR_MAX * vals["tau"]
    why = candidate_problem(_result(values=vals, stderr=se), "fractional")
    assert why.startswith("not identifiable") and "tau" in why
    se["tau"] = 0.99 * REL_STDERR_MAX * vals["tau"]
    assert candidate_problem(_result(values=vals, stderr=se), "fractional") is None
    # R and the positions are not law parameters: a poorly known R does not drop the law
    se["tau"], se["R"] = 0.01 * vals["tau"], 10.0
    assert candidate_problem(_result(values=vals, stderr=se), "fractional") is None
    se["R"] = 0.01
    se["d"] = None
    assert "no finite standard error of d" in candidate_problem(_result(values=vals, stderr=se), "fractional")


def test_band_centre_is_the_geometric_mean_of_the_resonances():
    f = np.arange(1.0, 2001.0)
    h = sum(1.0 / (fr**2 - f**2 + 1j * 0.02 * fr**2) for fr in (100.0, 900.0))
    assert band_centre(f, h[:, None, None]) == pytest.approx(300.0, rel=0.01)


@pytest.fixture(scope="module")
def vt_file(tmp_path_factory):
    from ematk.io import write_frf
    from ematk.simulate import MEASUREMENT_LAW
    from ematk.virtual_test import virtual_fig4_frf

    frf = virtual_fig4_frf(theory="timoshenko", law=dict(MEASUREMENT_LAW), R=5.0, offsets_m=(0.0015, -0.001),
                           seed=7, f_max=1000.0)
    path = tmp_path_factory.mktemp("vt") / "vt_frac.uff"
    write_frf(str(path), frf)
    return str(path)


MEASUREMENTS = str(Path(__file__).resolve().parents[2] / "measurements" / "beam_fig4_frf.uff")


@pytest.mark.parametrize("which", ["virtual_test", "measurements"])
def test_narrow_band_drops_the_unidentifiable_fractional_law_and_succeeds(which, request, capsys):
    # measurements/ is a virtual test too (independent continuous-beam solver, fractional mounts); on it the
    # chosen law's short adequacy re-run used to stop at its evaluation limit (exit 1)
    path = request.getfixturevalue("vt_file") if which == "virtual_test" else MEASUREMENTS
    rc = main(["update", path, "--band", "100", "400", "--response", "3Z+", "--reference", "1Z+",
               "--json", "--no-progress"])
    out = json.loads(capsys.readouterr().out)
    scores = {s["law"]: s for s in out["law_scores"]}
    assert scores["fractional"]["dropped"] and not scores["fractional"]["chosen"]
    assert scores["fractional"]["dropped"].startswith(("no convergence", "not identifiable"))
    chosen = [s for s in out["law_scores"] if s["chosen"]]
    # the non-parametric bands law is fitted when the remaining parametric winner is not adequate (hysteretic here)
    assert len(chosen) == 1 and chosen[0]["dropped"] is None and chosen[0]["law"] in ("hysteretic", "viscous", "bands")
    assert out["support_law"] == chosen[0]["law"]
    assert out["success"] is True and rc == 0
    # the chosen law's parameters are determined: finite errors below the identifiability limit
    for n in ("kbar", "gamma", "c"):
        if n in out["params"]:
            p = out["params"][n]
            assert p["stderr"] is not None and p["stderr"] < REL_STDERR_MAX * abs(p["value"])
