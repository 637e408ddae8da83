"""Regenerate ``measurements/`` (the committed virtual Fig. 4 test), deterministically.

Usage::

    ./run python scripts/make_measurements.py            # writes measurements/
    ./run python scripts/make_measurements.py --out DIR  # elsewhere
    ./run python scripts/make_measurements.py --preset paper --out DIR   # the earlier set

The same as ``ematk simulate --seed 2026 --out measurements`` (seed 2026,
exponential window tau = 0.2 s, 0-3600 Hz): Timoshenko beam, fractional
mounts 1.6 / 1.2 mm off their declared positions, the independent
continuous-beam solver (see measurements/README.md).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    from ematk.cli import main as ematk_main

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=str(ROOT / "measurements"), help="output directory (default measurements/)")
    p.add_argument("--seed", type=int, default=2026)
    p.add_argument("--preset", choices=("measurements", "paper"), default="measurements")
    a = p.parse_args(argv)
    return ematk_main(["simulate", "--seed", str(a.seed), "--out", a.out, "--preset", a.preset])


if __name__ == "__main__":
    sys.exit(main())
