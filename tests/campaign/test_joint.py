"""Joint identification across a campaign's tests (ematk.campaign.joint): random-effects REML.

Synthetic campaigns are drawn from a known mean mu, a known between-test
(mount-to-mount) covariance T and known within-test covariances C_i; the
estimator only sees the per-test estimates and their covariances.
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
import pytest
from scipy import stats

from ematk.campaign.joint import dersimonian_laird, joint_estimate
from ematk.campaign.report import summary_html, write_joint
from ematk.errors import DataError


def _rows_1d(rng, k, tau, mu=100.0, rel_se=(0.02, 0.1)):
    se = mu * rng.uniform(*rel_se, k)
    y = mu + rng.normal(0.0, tau, k) + rng.normal(0.0, 1.0, k) * se
    return [{"file": f"t{i}.uff", "status": "ok", "support_law": "hysteretic",
             "params": {"kbar": {"value": float(v), "stderr": float(s)}}} for i, (v, s) in enumerate(zip(y, se))]


def test_equal_within_variances_closed_form():
    """Equal C_i: mu = plain mean whatever T; balanced REML and DL: tau^2 = max(0, s^2 - v)."""
    rng = np.random.default_rng(0)
    k, v = 9, 4.0
    y = 50.0 + rng.normal(0.0, 5.0, k)
    g = 0.03 + rng.normal(0.0, 0.002, k)
    rows = [{"file": f"f{i}", "status": "ok",
             "params": {"kbar": {"value": float(a), "stderr": math.sqrt(v)}, "gamma": {"value": float(b), "stderr": 1e-3}}}
            for i, (a, b) in enumerate(zip(y, g))]
    j = joint_estimate(rows)
    assert j["error"] is None and j["n_tests"] == k and j["names"] == ["kbar", "gamma"]
    assert j["mu"]["kbar"] == pytest.approx(y.mean(), rel=1e-9)
    assert j["mu"]["gamma"] == pytest.approx(g.mean(), rel=1e-7)
    tau2 = max(0.0, y.var(ddof=1) - v)
    assert tau2 > 0
    assert j["between_sd_dl"]["kbar"] ** 2 == pytest.approx(tau2, rel=1e-9)
    j1 = joint_estimate(rows, names=["kbar"])
    assert j1["between_sd"]["kbar"] ** 2 == pytest.approx(tau2, rel=2e-3)
    # mu's variance = (s^2 - v + v) / k = s^2 / k
    assert j1["mu_stderr"]["kbar"] ** 2 == pytest.approx(y.var(ddof=1) / k, rel=2e-3)
    # Cochran's Q closed form
    assert j["Q"]["kbar"] == pytest.approx(np.sum((y - y.mean()) ** 2) / v, rel=1e-9)
    assert j["Q_df"] == k - 1


def test_mu_interval_coverage_over_campaigns():
    """200 campaigns of 12 tests with mount scatter: mu's 95 % interval covers the truth >= 90 %."""
    rng = np.random.default_rng(1)
    hits, sds = 0, []
    for _ in range(200):
        j = joint_estimate(_rows_1d(rng, 12, tau=8.0))
        lo, hi = j["mu_ci95"]["kbar"]
        hits += lo <= 100.0 <= hi
        sds.append(j["between_sd"]["kbar"])
    assert hits / 200 >= 0.9
    assert np.median(sds) == pytest.approx(8.0, rel=0.2)


def test_no_mount_scatter_T_to_zero_and_uniform_Q():
    """T = 0: the between-test SD is mostly at zero, small otherwise; Q's p-value is uniform."""
    rng = np.random.default_rng(2)
    sds, ps, within = [], [], []
    for _ in range(200):
        j = joint_estimate(_rows_1d(rng, 12, tau=0.0))
        sds.append(j["between_sd"]["kbar"])
        ps.append(j["p_homogeneity"]["kbar"])
        within.append(j["within_sd_median"]["kbar"])
    sds = np.array(sds)
    assert np.mean(sds == 0.0) >= 0.4  # REML's boundary mass is about one half under T = 0
    assert np.median(sds) < 0.2 * np.median(within)
    assert stats.kstest(ps, "uniform").pvalue > 1e-3
    assert 0.4 < np.mean(ps) < 0.6


def test_many_tests_law_vector_full_covariance():
    """Hysteretic law vector (ln k0, gamma) with correlated C_i from law_cov: mu and T recovered."""
    rng = np.random.default_rng(3)
    k = 250
    mu = np.array([math.log(2.0e5), 0.05])
    T = np.array([[0.1 ** 2, 0.5 * 0.1 * 0.004], [0.5 * 0.1 * 0.004, 0.004 ** 2]])
    rows = []
    for i in range(k):
        s = np.array([rng.uniform(0.02, 0.08), rng.uniform(0.001, 0.004)])
        r = rng.uniform(-0.7, 0.7)
        Cu = np.outer(s, s) * np.array([[1, r], [r, 1]])
        u = mu + rng.multivariate_normal(np.zeros(2), T) + rng.multivariate_normal(np.zeros(2), Cu)
        k0 = math.exp(u[0])
        J = np.diag([k0, 1.0])  # natural space of the law vector: d k0 = k0 d ln k0
        rows.append({"file": f"m{i}", "status": "ok", "support_law": "hysteretic",
                     "law": {"law": "hysteretic", "k0": k0, "gamma": float(u[1])},
                     "law_vector_names": ["k0", "gamma"], "law_cov": (J @ Cu @ J).tolist(),
                     "params": {"kbar": {"value": 1.0, "stderr": 0.1}}})
    j = joint_estimate(rows)
    assert j["source"] == "law" and j["space"] == {"k0": "log", "gamma": "natural"}
    for n, m in zip(["k0", "gamma"], mu):
        assert abs(j["mu"][n] - m) < 3.5 * j["mu_stderr"][n]
    assert j["mu_natural"]["k0"] == pytest.approx(math.exp(j["mu"]["k0"]))
    Th = np.array(j["between_cov"])
    assert np.sqrt(np.diag(Th)) == pytest.approx(np.sqrt(np.diag(T)), rel=0.15)
    corr = Th[0, 1] / math.sqrt(Th[0, 0] * Th[1, 1])
    assert corr == pytest.approx(0.5, abs=0.25)
    assert j["p_homogeneity"]["k0"] < 1e-6 and j["I2"]["k0"] > 0.5
    # offsets: BLUPs shrink the raw deviations, and their SD is below the between-test SD
    off = j["offsets"][0]
    assert off["shrunk"]["k0"] == pytest.approx(j["mu"]["k0"] + off["offset"]["k0"])
    assert 0 < off["offset_stderr"]["k0"] < j["between_sd"]["k0"]
    b = np.array([o["offset"]["k0"] for o in j["offsets"]])
    raw = np.array([o["estimate"]["k0"] for o in j["offsets"]]) - j["mu"]["k0"]
    assert np.std(b) < np.std(raw)


def test_excluded_rows_and_reasons():
    rng = np.random.default_rng(4)
    rows = _rows_1d(rng, 4, tau=5.0)
    rows += [
        {"file": "bad.uff", "status": "error", "error": "cannot read 'bad.uff'"},
        {"file": "poor.uff", "status": "inadequate", "support_law": "hysteretic",
         "params": {"kbar": {"value": 90.0, "stderr": 1.0}}},
        {"file": "visc.uff", "status": "ok", "support_law": "viscous", "params": {"kbar": {"value": 90.0, "stderr": 1.0}}},
        {"file": "nose.uff", "status": "ok", "support_law": "hysteretic",
         "params": {"kbar": {"value": 90.0, "stderr": None}}},
        {"file": "inad.uff", "status": "ok", "adequate": False, "support_law": "hysteretic",
         "params": {"kbar": {"value": 90.0, "stderr": 1.0}}},
    ]
    j = joint_estimate(rows, names=["kbar"])
    assert j["included"] == [f"t{i}.uff" for i in range(4)]
    reasons = {x["file"]: x["reason"] for x in j["excluded"]}
    assert set(reasons) == {"bad.uff", "poor.uff", "visc.uff", "nose.uff", "inad.uff"}
    assert "not adequate" in reasons["inad.uff"]
    assert "error" in reasons["bad.uff"] and "cannot read" in reasons["bad.uff"]
    assert "inadequate" in reasons["poor.uff"]
    assert "viscous" in reasons["visc.uff"]
    assert "standard error" in reasons["nose.uff"]
    # one usable test: no estimate, a reason
    one = joint_estimate(rows[:1] + rows[4:])
    assert one["error"] and "at least 2" in one["error"] and one["n_tests"] == 1


def test_dersimonian_laird_matches_hand_computation():
    y = np.array([1.0, 2.0, 4.0])
    v = np.array([1.0, 0.5, 2.0])
    w = 1 / v
    ybar = np.sum(w * y) / w.sum()
    Q = np.sum(w * (y - ybar) ** 2)
    tau2 = max(0.0, (Q - 2) / (w.sum() - np.sum(w ** 2) / w.sum()))
    d = dersimonian_laird(y, v)
    assert d["Q"] == pytest.approx(Q) and d["tau2"] == pytest.approx(tau2)
    assert d["p"] == pytest.approx(stats.chi2.sf(Q, 2))


def test_write_joint_and_report_section(tmp_path):
    """What ``ematk batch --joint`` writes after the campaign: joint.json and the report section."""
    from ematk.commands.batch import add_arguments

    p = argparse.ArgumentParser()
    add_arguments(p)
    assert p.parse_args(["a.uff", "--out", "d", "--joint"]).joint is True
    rows = [{"file": f"t{i}.uff", "status": "ok", "support_law": "hysteretic",
             "params": {"kbar": {"value": v, "stderr": 2.0}, "gamma": {"value": g, "stderr": 0.002}}}
            for i, (v, g) in enumerate([(100.0, 0.05), (110.0, 0.052), (95.0, 0.049)])]
    rows.append({"file": "x<bad>.uff", "status": "error", "error": "boom"})
    res = write_joint(rows, tmp_path)
    on_disk = json.loads((tmp_path / "joint.json").read_text())
    assert res["joint_json"] == str(tmp_path / "joint.json")
    assert on_disk["mu"] == res["mu"] and on_disk["included"] == ["t0.uff", "t1.uff", "t2.uff"]
    assert on_disk["mu"]["kbar"] == pytest.approx(np.mean([100.0, 110.0, 95.0]), rel=1e-9)  # equal stderrs
    page = summary_html(rows, joint=res)
    assert "<h2>Joint identification</h2>" in page and "x&lt;bad&gt;.uff (status error: boom)" in page
    assert list(tmp_path.iterdir()) == [tmp_path / "joint.json"]  # no temporary left behind


def test_cli_batch_joint_on_a_finished_campaign(tmp_path, capsys):
    """``ematk batch ... --joint --json`` on files already identified (all skipped: no cluster starts)."""
    from ematk.campaign import normalise_options, options_from_args, options_sha256, sha256_file
    from ematk.campaign.results import RESULTS_NAME
    from ematk.cli import main
    from ematk.commands.batch import add_arguments

    out = tmp_path / "campaign"
    out.mkdir()
    names = [tmp_path / f"m{i}.uff" for i in range(3)]
    p = argparse.ArgumentParser()
    add_arguments(p)
    args = p.parse_args([*map(str, names), "--out", str(out), "--joint"])
    ohash = options_sha256(normalise_options(options_from_args(args)))
    lines = []
    for i, (f, v) in enumerate(zip(names, (100.0, 112.0, 93.0))):
        f.write_text(f"dummy test {i}\n")
        lines.append(json.dumps({"file": str(f), "path": str(f.resolve()), "status": "ok", "support_law": "hysteretic",
                                 "params": {"kbar": {"value": v, "stderr": 3.0}},
                                 "input_sha256": sha256_file(f), "options_sha256": ohash}))
    (out / RESULTS_NAME).write_text("\n".join(lines) + "\n")
    code = main(["batch", *map(str, names), "--out", str(out), "--joint", "--json", "--no-progress"])
    s = json.loads(capsys.readouterr().out)
    assert code == 0 and (s["skipped"], s["ran"]) == (3, 0)
    j = s["joint"]
    assert j["n_tests"] == 3 and j["mu"]["kbar"] == pytest.approx(305.0 / 3, rel=1e-9)
    assert json.loads((out / "joint.json").read_text())["mu"] == j["mu"]
    assert "<h2>Joint identification</h2>" in (out / "summary.html").read_text()
    assert main(["batch", *map(str, names), "--out", str(out), "--joint", "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "joint (3 tests, hysteretic): kbar = 101.667 +-" in text and "joint.json" in text


def test_law_vector_entry_held_fixed_is_not_pooled():
    """A law-vector entry with zero variance in law_cov (held fixed by the fit) is left out, not a reason to exclude."""
    rng = np.random.default_rng(5)
    rows = []
    for i in range(6):
        k0 = 2e5 * math.exp(rng.normal(0, 0.05))
        rows.append({"file": f"f{i}", "status": "ok", "support_law": "hysteretic",
                     "law": {"law": "hysteretic", "k0": k0, "gamma": 0.0},
                     "law_vector_names": ["k0", "gamma"], "law_cov": [[(0.03 * k0) ** 2, 0.0], [0.0, 0.0]]})
    j = joint_estimate(rows)
    assert j["names"] == ["k0"] and j["n_tests"] == 6 and not j["excluded"]
    lk = np.log([r["law"]["k0"] for r in rows])
    assert j["mu"]["k0"] == pytest.approx(lk.mean(), rel=1e-9)  # equal within variances in log space


def test_diagonal_T_factorises_into_univariate_reml():
    """Diagonal C_i and a diagonal T: the multivariate REML is the univariate one per parameter."""
    rng = np.random.default_rng(6)
    mu, tau = np.array([100.0, 2.0, 0.05]), np.array([8.0, 0.0, 0.005])
    rows = []
    for i in range(15):
        se = mu * rng.uniform(0.02, 0.1, 3)
        y = mu + rng.normal(0, 1, 3) * tau + rng.normal(0, 1, 3) * se
        rows.append({"file": f"t{i}", "status": "ok",
                     "params": {n: {"value": float(v), "stderr": float(s)} for n, v, s in zip(["kbar", "R", "gamma"], y, se)}})
    j = joint_estimate(rows, between="diagonal")
    T = np.array(j["between_cov"])
    assert np.all(T[~np.eye(3, dtype=bool)] == 0.0)
    for n in ("kbar", "R", "gamma"):
        u = joint_estimate(rows, names=[n])
        assert j["between_sd"][n] == pytest.approx(u["between_sd"][n], rel=2e-3, abs=1e-6 * abs(j["mu"][n]))
        assert j["mu"][n] == pytest.approx(u["mu"][n], rel=1e-5)
    assert j["between_sd"]["kbar"] > 0
    with pytest.raises(DataError, match="between"):
        joint_estimate(rows, between="banded")
