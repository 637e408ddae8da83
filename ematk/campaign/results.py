"""Campaign results: row status, input and option hashes, and the ``results.jsonl`` log.

``results.jsonl`` holds one JSON object per line and per file: the ``ematk
update --json`` object plus ``file``, ``path``, ``status``, ``input_sha256``
and ``options_sha256`` (see :func:`make_row`).

Crash safety (append + fsync, torn-line-tolerant reader, atomic compaction):

* during a campaign each finished file is *appended* as one line, then the
  file is flushed and ``fsync``-ed, so a completed identification survives a
  crash, an interrupt or a power cut right after it;
* :func:`read_results` skips a line that is not a complete JSON object (the
  torn last line of a write cut short), so the log is always readable;
* at the start and at the end of every campaign the log is *compacted*: the
  latest row of every file is rewritten with :func:`ematk.io._atomic.write_text`
  (temporary file + ``fsync`` + rename), which also removes a torn tail
  before anything is appended to it.

Only the client process (the one running ``ematk batch``) writes the log;
workers return rows.  A lock file (``DIR/.batch.lock``) keeps two campaigns
from writing the same folder at once.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from statistics import NormalDist
from typing import Any

from ..errors import DataError
from ..io._atomic import make_dir, write_text

__all__ = [
    "LK_CENTRES_HZ",
    "RESULTS_NAME",
    "STATUSES",
    "ResultsLog",
    "campaign_lock",
    "error_row",
    "fit_status",
    "flat_row",
    "iso_levels",
    "lk_key",
    "quantity",
    "make_row",
    "options_sha256",
    "read_results",
    "sha256_file",
]

RESULTS_NAME = "results.jsonl"
#: Row statuses: identified and adequate / identified but the fit is not adequate / no result.
STATUSES = ("ok", "inadequate", "error")


def sha256_file(path: str | os.PathLike, chunk: int = 1 << 20) -> str:
    """SHA-256 of a file's bytes (hex).

    Raises
    ------
    DataError
        When the file cannot be read (the message names it and the reason).
    """
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            while block := fh.read(chunk):
                h.update(block)
    except OSError as exc:
        raise DataError(f"cannot read {os.fspath(path)!r}: {exc.strerror or exc}") from exc
    return h.hexdigest()


def options_sha256(options: Mapping[str, Any]) -> str:
    """SHA-256 (hex) of the identification options in a canonical JSON form (sorted keys)."""
    text = json.dumps(dict(options), sort_keys=True, separators=(",", ":"), allow_nan=False, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def fit_status(record: Mapping[str, Any]) -> str:
    """``"ok"`` or ``"inadequate"`` for an ``ematk update --json`` object.

    The fit is inadequate when the object says so by any of the keys in use:
    ``adequate`` false (model-adequacy verdict), ``fit_ok`` false or
    ``poor_fit`` true (smallest FRAC below the poor-fit threshold).
    """
    if record.get("adequate") is False or record.get("fit_ok") is False or record.get("poor_fit") is True:
        return "inadequate"
    return "ok"


def _one_line(text: str) -> str:
    """The message on one line (line breaks become spaces; a one-line message is kept as it is)."""
    return " ".join(line.strip() for line in str(text).splitlines() if line.strip())


def make_row(file: str, path: str, record: Mapping[str, Any], *, input_sha256: str, options_hash: str,
             extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """A results row: ``file``, ``status``, the update object, then the campaign keys.

    Parameters
    ----------
    file : str
        The file name as given on the command line (after glob expansion).
    path : str
        Its absolute path (the resume key).
    record : mapping
        The ``ematk update --json`` object.
    input_sha256, options_hash : str
        Hashes of the input bytes and of the identification options.
    extra : mapping, optional
        Further keys (``band_hz``, ``worker``, ``elapsed_s`` ...).
    """
    row: dict[str, Any] = {"file": file, "status": fit_status(record)}
    row.update(record)
    row.update({"path": path, "input_sha256": input_sha256, "options_sha256": options_hash})
    if extra:
        row.update(extra)
    return row


def error_row(file: str, path: str, message: str, *, error_type: str = "EmatkError",
              input_sha256: str | None = None, options_hash: str | None = None,
              extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """A results row for a file that gave no result (``status`` ``"error"``, one-line ``error``)."""
    row: dict[str, Any] = {"file": file, "status": "error", "error": _one_line(message), "error_type": error_type,
                           "path": path, "input_sha256": input_sha256, "options_sha256": options_hash}
    if extra:
        row.update(extra)
    return row


# ------------------------------------------------------------------------ flat rows (summary.csv)
#: Nominal one-third-octave centres [Hz] whose stiffness level L_k goes into ``summary.csv`` and the
#: control chart (octave steps over the usual isolator range; a centre no file has is left out).
LK_CENTRES_HZ = (63.0, 125.0, 250.0, 500.0, 1000.0, 2000.0)


def lk_key(nominal_hz: float) -> str:
    """Column name of the level at a nominal centre: ``L_k_1000Hz_db``, ``L_k_31.5Hz_db``."""
    return f"L_k_{float(nominal_hz):g}Hz_db"


def _finite(x: Any) -> float | None:
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def iso_levels(row: Mapping[str, Any]) -> dict[float, tuple[float, float | None]]:
    """``{nominal centre [Hz]: (L_k [dB], standard error [dB] or None)}`` of a row's ``iso10846`` rows.

    The standard error is the half-width of ``L_k_ci95`` divided by the normal quantile of the
    curve's ``level`` (``support_curve["level"]``, default 0.95).  Rows without an ``iso10846``
    list (older update objects, errors) give ``{}``.
    """
    rows = row.get("iso10846")
    if not isinstance(rows, list):
        return {}
    sc = row.get("support_curve") if isinstance(row.get("support_curve"), Mapping) else {}
    level = _finite(sc.get("level")) or 0.95
    z = NormalDist().inv_cdf(0.5 + 0.5 * level) if 0 < level < 1 else NormalDist().inv_cdf(0.975)
    out: dict[float, tuple[float, float | None]] = {}
    for r in rows:
        if not isinstance(r, Mapping):
            continue
        f, L = _finite(r.get("f_nominal_hz")), _finite(r.get("L_k_db"))
        if f is None or L is None:
            continue
        ci = r.get("L_k_ci95") or [None, None]
        lo, hi = (_finite(ci[0]), _finite(ci[1])) if len(ci) == 2 else (None, None)
        out[f] = (L, None if lo is None or hi is None else 0.5 * (hi - lo) / z)
    return out


def quantity(row: Mapping[str, Any], name: str, key: str = "value") -> float | None:
    """A row's value (``key="value"``) or standard error (``"stderr"``) of a parameter or an ``L_k`` column.

    ``name`` is an identified parameter (``kbar`` ...: ``row["params"][name]``) or a level column
    of :func:`lk_key` (from :func:`iso_levels`).  None when absent or not finite.
    """
    if name.startswith("L_k_") and name.endswith("Hz_db"):
        for f, (L, se) in iso_levels(row).items():
            if lk_key(f) == name:
                return L if key == "value" else se
        return None
    p = (row.get("params") or {}).get(name) or {}
    return _finite(p.get(key)) if isinstance(p, Mapping) else None


def flat_row(row: Mapping[str, Any], names: Iterable[str], lk_names: Iterable[str] = (),
             outliers: Iterable[str] = ()) -> dict[str, Any]:
    """One ``summary.csv`` row: plain values (None = empty cell) in column order.

    Columns: ``file, status, success, fit_ok, adequate, <p>, <p>_stderr`` for every ``names``,
    ``<L_k column>, <L_k column>_stderr`` for every ``lk_names`` (:func:`lk_key`), then
    ``frac, frac_min, redchi, chi2_reduced, nfev, wall_time_s, band_min_hz, band_max_hz,
    window_tau_s, accelerometer_mass_kg, x1_m, x2_m, support_law, beam_theory, n_warnings,
    outlier, error, input_sha256, options_sha256, path``.
    """
    band = row.get("band_hz") or [None, None]
    xs = row.get("x_supports_m") or [None, None]
    law = row.get("support_law")
    out: dict[str, Any] = {k: row.get(k) for k in ("file", "status", "success", "fit_ok", "adequate")}
    for n in list(names) + list(lk_names):
        out[n] = quantity(row, n)
        out[f"{n}_stderr"] = quantity(row, n, "stderr")
    out.update({
        "frac": _finite(row.get("frac")), "frac_min": _finite(row.get("frac_min")),
        "redchi": _finite(row.get("redchi")), "chi2_reduced": _finite(row.get("chi2_reduced")),
        "nfev": row.get("nfev"), "wall_time_s": _finite(row.get("wall_time")),
        "band_min_hz": _finite(band[0]), "band_max_hz": _finite(band[1]),
        "window_tau_s": _finite(row.get("window_tau_s")), "accelerometer_mass_kg": _finite(row.get("accelerometer_mass_kg")),
        "x1_m": _finite(xs[0]) if len(xs) > 0 else None, "x2_m": _finite(xs[1]) if len(xs) > 1 else None,
        "support_law": law.get("law") if isinstance(law, Mapping) else law,
        "beam_theory": row.get("beam_theory"),
        "n_warnings": len(row.get("warnings") or []) if row.get("status") != "error" else None,
        "outlier": ";".join(outliers), "error": row.get("error"), "input_sha256": row.get("input_sha256"),
        "options_sha256": row.get("options_sha256"), "path": row.get("path"),
    })
    return out


def read_results(path: str | os.PathLike) -> list[dict[str, Any]]:
    """Rows of a ``results.jsonl`` file in file order; torn or foreign lines are skipped.

    A missing file gives an empty list.  Lines that are not a JSON object
    with a ``path`` key (e.g. the half-written last line of an interrupted
    append) are ignored.
    """
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        return []
    except OSError as exc:
        raise DataError(f"cannot read {os.fspath(path)!r}: {exc.strerror or exc}") from exc
    rows = []
    for line in data.split(b"\n"):
        line = line.strip()
        if not line:
            continue
        try:
            row = json.loads(line.decode("utf-8"))
        except (UnicodeDecodeError, ValueError):
            continue
        if isinstance(row, dict) and isinstance(row.get("path"), str):
            rows.append(row)
    return rows


def latest_by_path(rows: Iterable[Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """``{path: latest row}`` (a later line supersedes an earlier one of the same file)."""
    out: dict[str, dict[str, Any]] = {}
    for r in rows:
        out[r["path"]] = dict(r)
    return out


def _dumps(row: Mapping[str, Any]) -> str:
    return json.dumps(row, allow_nan=False, separators=(", ", ": "))


class ResultsLog:
    """The ``results.jsonl`` of a campaign folder: compacted atomically, appended with fsync.

    Parameters
    ----------
    directory : path-like
        Campaign output folder (created if missing).
    """

    def __init__(self, directory: str | os.PathLike):
        self.directory = make_dir(directory)
        self.path = self.directory / RESULTS_NAME
        self.rows = latest_by_path(read_results(self.path))

    def compact(self, order: Iterable[str] = ()) -> None:
        """Rewrite the log atomically with the latest row per file.

        Parameters
        ----------
        order : iterable of str
            Paths to write first, in this order (the campaign's files); the
            rows of other files follow in their previous order.
        """
        first = [p for p in dict.fromkeys(order) if p in self.rows]
        rest = [p for p in self.rows if p not in set(first)]
        text = "".join(_dumps(self.rows[p]) + "\n" for p in first + rest)
        write_text(self.path, text)

    def append(self, row: Mapping[str, Any]) -> None:
        """Append one row and ``fsync`` it (call :meth:`compact` once before the first append)."""
        line = (_dumps(row) + "\n").encode("utf-8")
        try:
            with open(self.path, "ab") as fh:
                fh.write(line)
                fh.flush()
                os.fsync(fh.fileno())
        except OSError as exc:
            raise DataError(f"cannot write {os.fspath(self.path)!r}: {exc.strerror or exc}") from exc
        self.rows[row["path"]] = dict(row)


@contextlib.contextmanager
def campaign_lock(directory: str | os.PathLike) -> Iterator[Path]:
    """Hold an exclusive lock on ``DIR/.batch.lock`` (DataError if another campaign holds it)."""
    lock = Path(make_dir(directory)) / ".batch.lock"
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows: no advisory lock
        yield lock
        return
    try:
        fh = open(lock, "a+b")  # noqa: SIM115 - held for the whole block
    except OSError as exc:
        raise DataError(f"cannot create {os.fspath(lock)!r}: {exc.strerror or exc}") from exc
    try:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            raise DataError(f"another ematk batch is writing {os.fspath(directory)!r} "
                            f"(lock {os.fspath(lock)!r} is held)") from exc
        yield lock
    finally:
        fh.close()
