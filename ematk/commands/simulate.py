"""``ematk simulate --seed N --out DIR``: the virtual Fig. 4 hammer test as lab files.

Runs :func:`ematk.simulate.simulate_hammer_test` (roving accelerometer, ten
impacts per point with one double hit and one overload each) on the
structure of ``--preset``: ``measurements`` (default; the committed set:
Timoshenko beam, fractional-derivative mounts 1-2 mm off their declared
positions, the independent continuous-beam solver, see
:func:`ematk.simulate.measurement_setup`) or ``paper`` (the paper's model:
Euler beam, constant hysteretic mounts kbar = 45, R = 7, gamma = 0.12 at the
declared positions, ematk's exact solver -- the output of ``ematk simulate``
before issue 14).  ``--theory``, ``--support-law``, ``--R`` and
``--support-offsets`` change single settings of the preset.  Writes, into ``DIR``:

* ``beam_fig4_time.uff`` -- raw time records (58b, 4-byte) with header 151,
  units 164 and geometry 15;
* ``beam_fig4_frf.uff`` -- averaged accelerances (H1) and coherences (58),
  estimated from those records exactly as ``ematk frf beam_fig4_time.uff -o
  beam_fig4_frf.uff --window exp:TAU --f-max F_MAX`` does;
* ``beam_fig4_frf.csv`` / ``beam_fig4_coherence.csv`` -- the same FRFs and
  coherences as CSV (frequency, then real/imaginary column pairs);
* ``truth.json`` -- the true support and beam parameters, seed and settings.

The same seed reproduces every file: byte for byte on one machine, and to within the
quantisation step and the printed digits on another (floating-point rounding differs between
CPUs; see tests/acquire/test_measurements.py).
"""

from __future__ import annotations

import argparse
import json
import os

from ..errors import DataError
from ._options import MAX_F_HZ, MAX_SEED, check_float, check_int

HELP = "virtual hammer test of the paper's Fig. 4 set-up"

FILES = ("beam_fig4_time.uff", "beam_fig4_frf.uff", "beam_fig4_frf.csv", "beam_fig4_coherence.csv", "truth.json")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``ematk simulate``."""
    parser.add_argument("--seed", type=int, default=2026, help="random seed, 0..2**63-1 (default 2026)")
    parser.add_argument("--out", metavar="DIR", required=True, help="output directory (created if missing)")
    parser.add_argument("--tau", type=float, default=0.2,
                        help="exponential window time constant of the averaged FRFs [s] (default 0.2; 0: no window)")
    parser.add_argument("--f-max", type=float, default=3600.0, help="highest FRF line [Hz] (default 3600)")
    parser.add_argument("--preset", choices=("measurements", "paper"), default="measurements",
                        help="structure: 'measurements' (default: Timoshenko, fractional mounts, offset positions) "
                        "or 'paper' (Euler, hysteretic kbar=45 R=7 gamma=0.12, declared positions)")
    parser.add_argument("--theory", choices=("euler", "timoshenko"), default=None,
                        help="beam theory of the virtual structure (default: the preset's)")
    parser.add_argument("--support-law", metavar="LAW", default=None,
                        help="transverse mount law: 'hysteretic' (kbar=45, gamma=0.12), 'fractional' (the "
                        "measurement set's), or a JSON object as SupportLaw.to_dict() gives, e.g. "
                        "'{\"law\": \"viscous\", \"k0\": 8e5, \"c\": 60}' (default: the preset's)")
    parser.add_argument("--R", type=float, default=None, help="k_l / k_t of the mounts (default: the preset's)")
    parser.add_argument("--support-offsets", metavar="DX1,DX2", default=None,
                        help="true minus declared mount positions [m], e.g. 0.0016,0.0012 (default: the preset's)")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the summary")


def setup_from_args(args: argparse.Namespace):
    """The :class:`ematk.simulate.HammerTestSetup` of the preset and the single-setting options."""
    from ..simulate import MEASUREMENT_LAW, HammerTestSetup, measurement_setup

    setup = measurement_setup() if getattr(args, "preset", "measurements") == "measurements" else HammerTestSetup()
    changes: dict = {}
    if getattr(args, "theory", None) is not None:
        changes["theory"] = args.theory
    law = getattr(args, "support_law", None)
    if law is not None:
        text = str(law).strip()
        if text == "hysteretic":
            changes["support_law"] = None
        elif text == "fractional":
            changes["support_law"] = dict(MEASUREMENT_LAW)
        elif text.startswith("{"):
            try:
                value = json.loads(text)
            except ValueError as exc:
                raise DataError(f"--support-law: not a JSON object ({exc})") from None
            if not isinstance(value, dict):
                raise DataError("--support-law: the JSON must be an object with a 'law' key")
            changes["support_law"] = value
        else:
            raise DataError(f"--support-law must be 'hysteretic', 'fractional' or a JSON object, got {text!r}")
    if getattr(args, "R", None) is not None:
        changes["R"] = check_float(args.R, "--R", 0.0, 1e6)
    off = getattr(args, "support_offsets", None)
    if off is not None:
        parts = str(off).split(",")
        if len(parts) != 2:
            raise DataError(f"--support-offsets needs two values DX1,DX2 in m, got {off!r}")
        try:
            vals = tuple(float(p) for p in parts)
        except ValueError:
            raise DataError(f"--support-offsets needs two numbers DX1,DX2 in m, got {off!r}") from None
        changes["support_offsets"] = tuple(check_float(v, "--support-offsets", -0.049, 0.049, unit="m") for v in vals)
    if changes.get("support_law", setup.support_law) is not None and changes.get("theory", setup.theory) == "euler":
        changes.setdefault("engine", "continuous")
    return setup.with_changes(**changes) if changes else setup


def run(args: argparse.Namespace) -> int:
    """Write the measurement set; print a summary (or JSON); return 0."""
    from ..io import atomic_write, file_size, make_dir, write_uff

    check_int(args.seed, "--seed", 0, MAX_SEED)
    check_float(args.tau, "--tau", unit="s")
    check_float(args.f_max, "--f-max", 0.0, MAX_F_HZ, lo_open=True, unit="Hz")
    setup = setup_from_args(args)
    out = os.fspath(args.out)
    make_dir(out)
    tau = None if args.tau is None or args.tau <= 0 else float(args.tau)
    from ..simulate_set import build_measurement_set

    ms = build_measurement_set(int(args.seed), tau, float(args.f_max), setup)
    write_uff(os.path.join(out, FILES[0]), ms["time_records"], binary=True, byte_order="<")
    write_uff(os.path.join(out, FILES[1]), ms["frf_records"], binary=False)
    for name, key in ((FILES[2], "frf_csv"), (FILES[3], "coherence_csv"), (FILES[4], "truth")):
        with atomic_write(os.path.join(out, name)) as fh:
            fh.write(ms[key])
    sizes = {name: file_size(os.path.join(out, name)) for name in FILES}
    summary = {
        "seed": int(args.seed),
        "out": out,
        "files": sizes,
        "averages": [r.n_averages for r in ms["results"]],
        "rejected": [{str(r.frf.response[0]): r.frf.metadata["rejected_impacts"]} for r in ms["results"]],
    }
    if args.json:
        print(json.dumps(summary))
        return 0
    print(f"virtual Fig. 4 hammer test, seed {args.seed} -> {out}")
    for name, size in sizes.items():
        print(f"  {name:28s} {size / 1e6:7.3f} MB")
    for r in ms["results"]:
        rej = "; ".join(f"#{d['index']}: {', '.join(d['codes'])}" for d in r.frf.metadata["rejected_impacts"])
        print(f"  {str(r.frf.response[0]):>5}: {r.n_averages} averages, rejected {rej or '-'}")
    return 0
