"""``ematk update`` does not import lmfit nor scipy.stats (1.5-2.5 s and 1 s of imports; issue 14 item 8).

A subprocess runs the command line on the measured file (a short fit: one law, 80 lines, fixed positions,
with the multi-start, the polish, the sandwich covariance, the adequacy checks and the support curve), then
reports which heavy modules the run imported.  No timing is asserted.
"""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

CODE = """
import contextlib, io, json, sys
from ematk.cli import main
buf = io.StringIO()
with contextlib.redirect_stdout(buf):
    rc = main(sys.argv[1:])
rec = json.loads(buf.getvalue())
heavy = ["lmfit", "scipy.stats", "pandas", "matplotlib"]
print(json.dumps({"rc": rc, "law": rec["support_law"], "adequate": rec["adequate"], "params": rec["params"],
                  "curve": len(rec["support_curve"]["f_hz"]), "loaded": [m for m in heavy if m in sys.modules]}))
"""


def test_update_cli_imports_neither_lmfit_nor_scipy_stats():
    args = [str(ROOT / "measurements" / "beam_fig4_frf.uff"), "--json", "--support-law", "hysteretic",
            "--fit-lines", "80", "--fixed-positions", "--band", "20", "600"]
    r = subprocess.run([sys.executable, "-c", CODE, "update", *args], capture_output=True, text=True, cwd=ROOT,
                       timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    # the run did the identification (a parameter with an error bar, a support curve, an adequacy verdict)
    assert out["law"] == "hysteretic" and out["curve"] > 10 and out["adequate"] in (True, False)
    assert out["params"]["kbar"]["stderr"] > 0
    assert out["loaded"] == [], out["loaded"]
