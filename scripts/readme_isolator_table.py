"""Markdown table for the README: identified mount curve beside the truth of measurements/.

Usage::

    ./run python scripts/readme_isolator_table.py                  # runs ematk update on the file
    ./run python scripts/readme_isolator_table.py --json-in R.json # from a saved `ematk update --json`

Runs ``ematk update measurements/beam_fig4_frf.uff --json`` and prints, per
one-third-octave centre of ``truth.json`` (``supports.curve``) inside the
identified curve's range: the true kbar and eta, the identified kbar and eta
with their 95 % intervals.  The identified curve is the JSON's
``support_curve`` {``f_hz``, ``kbar``, ``kbar_ci95``, ``eta``, ``eta_ci95``}
(interpolated in log f); a record without it (an ``ematk update`` before
issue 14) gives the constant ``params`` kbar, gamma with +-1.96 stderr over
the fitted band.  A last column says whether the interval holds the truth.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MEAS = ROOT / "measurements"


def identified_curve(rec: dict, f: np.ndarray) -> tuple[dict, str]:
    """``{kbar, kbar_lo, kbar_hi, eta, eta_lo, eta_hi}`` at ``f`` [Hz] (NaN outside), and the source."""
    sc = rec.get("support_curve")
    out = {}
    if isinstance(sc, dict) and sc.get("f_hz"):
        fs = np.asarray(sc["f_hz"], float)
        inside = (f >= fs[0]) & (f <= fs[-1])
        for key in ("kbar", "eta"):
            v = np.asarray(sc[key], float)
            ci = np.asarray(sc.get(f"{key}_ci95") or np.full((fs.size, 2), np.nan), float)
            for name, col in ((key, v), (f"{key}_lo", ci[:, 0]), (f"{key}_hi", ci[:, 1])):
                out[name] = np.where(inside, np.interp(np.log(f), np.log(fs), col), np.nan)
        return out, "support_curve of ematk update --json"
    params = rec.get("params") or {}
    band = rec.get("band_hz") or [f[0], f[-1]]
    inside = (f >= float(band[0])) & (f <= float(band[1]))
    for key, p in (("kbar", params.get("kbar")), ("eta", params.get("gamma"))):
        if p is None:
            continue
        v, s = float(p["value"]), float(p.get("stderr") or np.nan)
        out[key] = np.where(inside, v, np.nan)
        out[f"{key}_lo"] = np.where(inside, v - 1.96 * s, np.nan)
        out[f"{key}_hi"] = np.where(inside, v + 1.96 * s, np.nan)
    return out, "constant params (kbar, gamma) of ematk update --json, +-1.96 stderr"


def table(rec: dict, truth: dict) -> str:
    curve = truth["supports"]["curve"]
    f = np.asarray(curve["f_hz"], float)
    kt, et = np.asarray(curve["kbar"], float), np.asarray(curve["eta"], float)
    ident, source = identified_curve(rec, f)
    lines = ["| f [Hz] | kbar true | kbar identified (95 %) | eta true | eta identified (95 %) | truth inside |",
             "|---:|---:|---:|---:|---:|:---:|"]
    for i, fr in enumerate(f):
        if "kbar" not in ident or not np.isfinite(ident["kbar"][i]):
            continue
        kin = ident["kbar_lo"][i] <= kt[i] <= ident["kbar_hi"][i]
        ein = ident["eta_lo"][i] <= et[i] <= ident["eta_hi"][i] if "eta" in ident else False
        lines.append(
            f"| {fr:.4g} | {kt[i]:.2f} | {ident['kbar'][i]:.2f} [{ident['kbar_lo'][i]:.2f}, {ident['kbar_hi'][i]:.2f}] "
            f"| {et[i]:.3f} | {ident['eta'][i]:.3f} [{ident['eta_lo'][i]:.3f}, {ident['eta_hi'][i]:.3f}] "
            f"| {'kbar' if kin else '-'} / {'eta' if ein else '-'} |")
    law = truth["supports"]["law"]
    head = (f"Identified mount curve of `measurements/beam_fig4_frf.uff` (source: {source}; "
            f"identified law: {rec.get('support_law', 'hysteretic (constant)')}, "
            f"adequate: {rec.get('adequate')}) beside the truth "
            f"(`truth.json`: {law.get('law')} law, theory {truth['beam']['theory']['name']}), "
            "at the one-third-octave centres:\n")
    return head + "\n" + "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description="README table: identified vs true mount curve")
    p.add_argument("--file", default=str(MEAS / "beam_fig4_frf.uff"), help="FRF file (default the measurement set)")
    p.add_argument("--truth", default=str(MEAS / "truth.json"))
    p.add_argument("--json-in", default=None, help="a saved `ematk update --json` output instead of running it")
    p.add_argument("update_args", nargs="*", help="extra ematk update options (after --)")
    a = p.parse_args(argv)
    if a.json_in:
        rec = json.loads(Path(a.json_in).read_text())
    else:
        from ematk.cli import main as ematk_main

        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            code = ematk_main(["update", a.file, "--json", *a.update_args])
        if code != 0:
            sys.stderr.write(buf.getvalue())
            return code
        rec = json.loads(buf.getvalue().strip().splitlines()[-1])
    truth = json.loads(Path(a.truth).read_text())
    sys.stdout.write(table(rec, truth))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
