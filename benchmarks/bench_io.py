"""Benchmark: read a 200 FRF x 4097 line universal file with ematk and with pyuff.

Writes the file (ASCII 58 and binary 58b, complex double precision, even
abscissa) to a temporary folder with ematk's writer, then in the same run:

* reads it with ``ematk.io.read_uff`` and with ``pyuff.UFF(...).read_sets()``
  and checks both give the same values,
* measures the wall time of each (best of ``--repeat``, the two readers
  interleaved so that load from other processes hits both alike),
* measures ematk's peak traced memory (tracemalloc) against the decoded data
  size (x and y arrays),
* times a headers-only read,
* times how fast bad inputs are refused (issue 16): ``/dev/zero``,
  ``/dev/urandom``, a 3 GiB sparse ``.csv`` (input-size limit), a CSV row of
  300,000 fields, a FIFO without a writer, and a pipe read against the file
  read (``--no-reliability`` leaves this out).

Usage::

    python benchmarks/bench_io.py [--n-frf 200] [--n-lines 4097] [--repeat 3] [--json]

``--json`` prints one JSON object with the figures (seconds, ratios, bytes).
"""

from __future__ import annotations

import argparse
import gc
import json
import sys
import tempfile
import time
import tracemalloc
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from ematk.io import UFFRecord, read_uff, write_uff  # noqa: E402


def make_records(n_frf: int, n_lines: int, seed: int = 0, ord_data_type: int = 6) -> list[UFFRecord]:
    rng = np.random.default_rng(seed)
    f = np.arange(n_lines) * 0.78125  # 0 .. 3200 Hz
    recs = []
    for k in range(n_frf):
        y = rng.standard_normal(n_lines) + 1j * rng.standard_normal(n_lines)
        h = {
            "func_type": 4,
            "rsp_node": k + 1,
            "rsp_dir": 3,
            "ref_node": 1,
            "ref_dir": 3,
            "ord_data_type": ord_data_type,
            "abscissa_spec_data_type": 18,
            "abscissa_axis_lab": "Frequency",
            "abscissa_axis_units_lab": "Hz",
            "ordinate_spec_data_type": 12,
            "ordinate_axis_units_lab": "m/s^2",
            "orddenom_spec_data_type": 13,
            "orddenom_axis_units_lab": "N",
        }
        recs.append(UFFRecord(58, h, x=f, y=y))
    return recs


#: ascii: E20.12 complex double (the headline figure); ascii_single: E13.5 complex single;
#: binary: 58b little-endian complex double
MODES = ("ascii", "ascii_single", "binary")


def _best(fn, repeat: int) -> tuple[float, object]:
    best, out = np.inf, None
    for _ in range(repeat):
        gc.collect()
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def _peak(fn) -> int:
    gc.collect()
    tracemalloc.start()
    out = fn()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    del out
    return peak


def run(n_frf: int, n_lines: int, repeat: int) -> dict:
    import pyuff

    results: dict = {"n_frf": n_frf, "n_lines": n_lines, "repeat": repeat}
    with tempfile.TemporaryDirectory() as tmp:
        recs = make_records(n_frf, n_lines)
        single = make_records(n_frf, n_lines, ord_data_type=5)
        for mode in MODES:
            path = Path(tmp) / f"bench_{mode}.uff"
            t0 = time.perf_counter()
            write_uff(path, single if mode == "ascii_single" else recs, binary=(mode == "binary"))
            t_write = time.perf_counter() - t0
            # interleave the two readers so that a busy machine slows both alike
            t_ematk = t_pyuff = np.inf
            for _ in range(repeat):
                t, ours = _best(lambda p=path: read_uff(p), 1)
                t_ematk = min(t_ematk, t)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    t, theirs = _best(lambda p=path: pyuff.UFF(str(p)).read_sets(), 1)
                t_pyuff = min(t_pyuff, t)
            decoded = sum(r.x.nbytes + r.y.nbytes for r in ours)
            peak = _peak(lambda p=path: read_uff(p))
            t_hdr, _ = _best(lambda p=path: read_uff(p, headers_only=True), repeat)
            same = all(
                np.array_equal(a.y, b["data"]) and np.array_equal(a.x, b["x"])
                for a, b in zip(ours, theirs)
            ) and len(ours) == len(theirs)
            results[mode] = {
                "file_bytes": path.stat().st_size,
                "write_s": t_write,
                "ematk_read_s": t_ematk,
                "pyuff_read_s": t_pyuff,
                "speedup_vs_pyuff": t_pyuff / t_ematk,
                "headers_only_s": t_hdr,
                "decoded_bytes": decoded,
                "peak_traced_bytes": peak,
                "peak_over_decoded": peak / decoded,
                "values_equal_pyuff": bool(same),
            }
    return results


def reliability(tmp: str) -> dict:
    """Seconds to refuse (or read) the special inputs of issue 16, and the error each gives."""
    import os
    import threading

    from ematk.errors import EmatkError
    from ematk.io import read_csv_frf, read_frf

    def timed(fn):
        t0 = time.perf_counter()
        try:
            fn()
            outcome = "read"
        except EmatkError as exc:
            outcome = f"{type(exc).__name__}: {str(exc)[:90]}"
        return {"s": time.perf_counter() - t0, "outcome": outcome}

    out: dict = {}
    for dev in ("/dev/zero", "/dev/urandom"):
        if os.path.exists(dev):
            out[dev] = timed(lambda d=dev: read_frf(d))
    sparse = Path(tmp) / "sparse.csv"
    with open(sparse, "wb") as fh:
        fh.truncate(3 * 1024**3)
    out["sparse_3GiB_csv"] = timed(lambda: read_csv_frf(sparse))
    wide = Path(tmp) / "wide.csv"
    wide.write_text("f,re,im\n" + ",".join(["1"] * 300_000) + "\n")
    out["csv_row_300000_fields"] = timed(lambda: read_csv_frf(wide))
    fifo = Path(tmp) / "fifo.uff"
    os.mkfifo(fifo)
    out["fifo_without_writer"] = timed(lambda: read_frf(fifo))
    path = Path(tmp) / "pipe_src.uff"
    write_uff(path, make_records(20, 4097))
    out["file_read_20x4097"] = timed(lambda: read_frf(path))
    r, w = os.pipe()
    feeder = threading.Thread(target=lambda: (os.write(w, path.read_bytes()), os.close(w)), daemon=True)
    feeder.start()
    out["pipe_read_20x4097"] = timed(lambda: read_frf(f"/dev/fd/{r}"))
    feeder.join()
    os.close(r)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-frf", type=int, default=200)
    ap.add_argument("--n-lines", type=int, default=4097)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--no-reliability", action="store_true", help="skip the special-input timings")
    args = ap.parse_args(argv)
    res = run(args.n_frf, args.n_lines, args.repeat)
    if not args.no_reliability:
        with tempfile.TemporaryDirectory() as tmp:
            res["reliability"] = reliability(tmp)
    if args.json:
        print(json.dumps(res))
        return 0
    print(f"UFF read benchmark: {args.n_frf} FRFs x {args.n_lines} lines, complex")
    for mode in MODES:
        r = res[mode]
        print(
            f"  {mode:12s} file {r['file_bytes'] / 1e6:6.1f} MB | ematk {r['ematk_read_s']:.3f} s | "
            f"pyuff {r['pyuff_read_s']:.3f} s | speed-up {r['speedup_vs_pyuff']:.1f}x | "
            f"headers only {r['headers_only_s']:.4f} s | peak {r['peak_traced_bytes'] / 1e6:.1f} MB = "
            f"{r['peak_over_decoded']:.2f} x decoded ({r['decoded_bytes'] / 1e6:.1f} MB) | "
            f"same values as pyuff: {r['values_equal_pyuff']}"
        )
    for name, r in res.get("reliability", {}).items():
        print(f"  {name:22s} {r['s']:8.4f} s  {r['outcome']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
