"""What an update returns: :class:`UpdateResult` (values, errors, fit quality,
stage counts, its text report and its HDF5 form) and :class:`ParameterSweep`
(the objective on a parameter grid).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..frf import FRF
from .objectives import _lmfit

if TYPE_CHECKING:  # pragma: no cover
    import lmfit

__all__ = ["UpdateResult", "ParameterSweep", "SweepResult"]


@dataclass
class UpdateResult:
    """Outcome of :func:`ematk.update.update`.

    Attributes
    ----------
    params : lmfit.Parameters
        Best parameters (values, standard errors, correlations).
    values : dict
        ``{name: best value}`` of every parameter (SI units / deg for theta).
    stderr : dict
        ``{name: standard error or None}`` of the varied parameters.
    var_names : list of str
        Names of the varied parameters (order of ``correl``).
    correl : ndarray, shape (n_var, n_var)
        Correlation matrix of the varied parameters (NaN if not estimated).
    success : bool
        Whether the polish converged, the covariance was estimated and the
        fit is not poor (``not poor_fit``).
    poor_fit : bool
        The smallest FRAC of the fitted channels in the band is below
        ``frac_threshold`` of :func:`update` (default 0.9): the model does
        not reproduce the test, whatever the optimiser reports.
    message : str
        Optimiser message.
    objective : tuple of str
        Residual terms used.
    chisqr, redchi : float
        Sum of squared (weighted) residuals and its reduced value [-].
    frac : list of ndarray
        FRAC [-] per test FRF, each (n_out, n_in), in the fitted band.
    band_residuals : list of list of dict
        Normalised residual ``||H_m - H_t|| / ||H_t||`` per octave band per test FRF.
    model_frf : list of ematk.FRF
        Updated model FRFs at the test's lines, DOFs and kind (full frequency
        range; NaN at a 0 Hz line).
    modal_table : object or None
        :class:`ematk.modal.ModalTable` of the updated model (when available).
    nfev : int
        Total number of model evaluations (all stages).
    nfev_stages : dict
        Evaluations per stage (``global``, ``local``, ``polish``, ``diagnostics``,
        ``final`` and, if requested, ``conf_interval``).
    wall_time : float
        Wall-clock time of the whole update [s].
    time_stages : dict
        Wall-clock time per stage [s].
    start_values : dict
        Data-driven start values (rigid-body formulas).
    warnings : list of str
        Identifiability and convergence warnings (also issued with
        :func:`warnings.warn` as :class:`UpdateWarning`).
    sensitivity_condition : float
        Condition number of the relative sensitivity matrix at the solution [-].
    conf_intervals : dict or None
        ``{name: [(probability, value), ...]}`` from :func:`lmfit.conf_interval`.
    minimizer_result : lmfit.minimizer.MinimizerResult or None
        The lmfit result of the polish (None after :meth:`from_dict`).
    chi2_reduced : float
        Chi-square of the complex residual in units of the noise floor
        (:mod:`ematk.update.noise`) over ``2 n`` real values, divided by
        ``2 n - n_params`` [-]: about 1 when the model fits to the noise.
        (``redchi`` is lmfit's value of the relative, weighted objective,
        divided by the number of values: not in noise units.)
    chi2_dof : int
        Its degrees of freedom [-].
    chi2_total : float
        The chi-square itself [-].
    chi2_bands : list of dict
        Per octave band and test FRF: ``frf``, ``f_min``, ``f_max`` [Hz],
        ``chi2``, ``dof``, ``chi2_reduced``, ``limit``, ``ok``.
    noise_source : str
        ``"coherence"`` (coherence and averages of the file), ``"fallback"``
        (estimated from the data) or ``"mixed"``.
    adequate : bool or None
        The model is adequate for the data (:mod:`ematk.update.adequacy`);
        None when not judged.
    adequacy : dict or None
        ``adequate``, ``noise_source``, ``checks`` (``chi2``, ``band_split``,
        ``runaway``), ``reasons`` (one line per failed check) and ``noise``.
    covariance : ndarray or None
        Stated covariance of ``var_names`` (objective ``"noise"``): the
        cluster-robust sandwich with variances at least the noise-floor
        (Fisher) ones (:func:`ematk.update.covariance.honest_covariance`);
        ``stderr`` is its diagonal's square root.  None for other objectives
        (``stderr`` is then lmfit's).
    covariance_fisher, covariance_sandwich : ndarray or None
        The noise-floor (inverse Fisher) and the raw sandwich covariances.
    stderr_kind : str
        Which standard error ``stderr`` is.
    """

    params: lmfit.Parameters
    values: dict[str, float]
    stderr: dict[str, float | None]
    var_names: list[str]
    correl: np.ndarray
    success: bool
    message: str
    objective: tuple[str, ...]
    chisqr: float
    redchi: float
    frac: list[np.ndarray]
    band_residuals: list[list[dict[str, float]]]
    model_frf: list[FRF]
    modal_table: Any
    nfev: int
    nfev_stages: dict[str, int]
    wall_time: float
    time_stages: dict[str, float] = field(default_factory=dict)
    start_values: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    sensitivity_condition: float = float("nan")
    conf_intervals: dict[str, list[tuple[float, float]]] | None = None
    minimizer_result: Any = None
    poor_fit: bool = False
    chi2_reduced: float = float("nan")
    chi2_dof: int = 0
    chi2_total: float = float("nan")
    chi2_bands: list[dict[str, Any]] = field(default_factory=list)
    noise_source: str = ""
    adequate: bool | None = None
    adequacy: dict[str, Any] | None = None
    covariance: np.ndarray | None = None
    covariance_fisher: np.ndarray | None = None
    covariance_sandwich: np.ndarray | None = None
    stderr_kind: str = "lmfit"

    @property
    def redchi_relative(self) -> float:
        """lmfit's reduced chi-square of the relative objective (``redchi``; not in noise units) [-]."""
        return self.redchi

    @property
    def frac_mean(self) -> float:
        """Mean FRAC over all channels of all test FRFs [-]."""
        vals = np.concatenate([np.ravel(x) for x in self.frac]) if self.frac else np.zeros(0)
        return float(np.mean(vals)) if vals.size else float("nan")

    def fit_report(self, min_correl: float = 0.1) -> str:
        """Text report in lmfit style (returned, not printed).

        Parameters
        ----------
        min_correl : float
            Smallest |correlation| listed [-].
        """
        lines = ["[[Model update]]"]
        lines.append(f"    objective          = {' + '.join(self.objective)}")
        lines.append(f"    success            = {self.success} ({self.message})")
        if self.poor_fit:
            lines.append("    poor fit           = True (FRAC below the threshold in the fitted band; see warnings)")
        lines.append(
            f"    model evaluations  = {self.nfev} "
            + "(" + ", ".join(f"{k} {v}" for k, v in self.nfev_stages.items()) + ")"
        )
        lines.append(f"    wall time          = {self.wall_time:.3f} s")
        lines.append(f"    chi-square         = {self.chisqr:.6g}")
        if np.isfinite(self.chi2_reduced):
            lines.append(f"    chi-square / dof   = {self.chi2_reduced:.4g} (noise floor: {self.noise_source}, "
                         f"dof {self.chi2_dof}; about 1 when the model fits)")
        lines.append(f"    objective / values = {self.redchi:.6g} (lmfit redchi of the relative objective)")
        if self.adequate is not None:
            lines.append(f"    adequate           = {self.adequate}")
        lines.append(f"    sensitivity cond.  = {self.sensitivity_condition:.3g}")
        if self.start_values:
            sv = ", ".join(f"{k} = {v:.5g}" for k, v in self.start_values.items())
            lines.append(f"    start values       = {sv}")
        for i, fr in enumerate(self.frac):
            lines.append(f"    FRAC (FRF {i})       = " + " ".join(f"{v:.5f}" for v in np.ravel(fr)))
        lines.extend(variables_report(self.params, min_correl))
        if self.band_residuals:
            lines.append("[[Normalised residual per band]]")
            for i, bands in enumerate(self.band_residuals):
                for b in bands:
                    lines.append(
                        f"    FRF {i} {b['f_min']:9.1f} - {b['f_max']:9.1f} Hz: {b['residual']:.4f} "
                        f"({b['n_lines']} lines)"
                    )
        if self.chi2_bands:
            lines.append("[[Chi-square per band (noise-floor units)]]")
            for b in self.chi2_bands:
                flag = "" if b["ok"] else "  <- above the floor"
                lines.append(
                    f"    FRF {b['frf']} {b['f_min']:9.1f} - {b['f_max']:9.1f} Hz: chi2/dof = "
                    f"{b['chi2_reduced']:.4g} (dof {b['dof']}){flag}"
                )
        if self.adequacy and self.adequacy.get("reasons"):
            lines.append("[[Adequacy]]")
            lines.extend(f"    WARNING: {r}" for r in self.adequacy["reasons"])
        if self.conf_intervals:
            lines.append("[[Confidence intervals]]")
            for name, rows in self.conf_intervals.items():
                lines.append(f"    {name}: " + ", ".join(f"{p:.4f}: {v:.6g}" for p, v in rows))
        if self.warnings:
            lines.append("[[Warnings]]")
            lines.extend(f"    {w}" for w in self.warnings)
        return "\n".join(lines)

    # ---------------------------------------------------------- serialise
    def to_dict(self) -> dict[str, Any]:
        """Nested dict of arrays, numbers, strings and lists (HDF5 store)."""
        d: dict[str, Any] = {
            "type": "UpdateResult",
            "params_json": self.params.dumps(),
            "values": {k: float(v) for k, v in self.values.items()},
            "stderr": {k: (float("nan") if v is None else float(v)) for k, v in self.stderr.items()},
            "var_names": list(self.var_names),
            "correl": np.asarray(self.correl, dtype=float),
            "success": bool(self.success),
            "poor_fit": bool(self.poor_fit),
            "message": str(self.message),
            "objective": list(self.objective),
            "chisqr": float(self.chisqr),
            "redchi": float(self.redchi),
            "frac": [np.asarray(x, dtype=float) for x in self.frac],
            "band_residuals": [[dict(b) for b in bands] for bands in self.band_residuals],
            "model_frf": [m.to_dict() for m in self.model_frf],
            "nfev": int(self.nfev),
            "nfev_stages": {k: int(v) for k, v in self.nfev_stages.items()},
            "wall_time": float(self.wall_time),
            "time_stages": {k: float(v) for k, v in self.time_stages.items()},
            "start_values": {k: float(v) for k, v in self.start_values.items()},
            "warnings": list(self.warnings),
            "sensitivity_condition": float(self.sensitivity_condition),
            "chi2_reduced": float(self.chi2_reduced),
            "chi2_dof": int(self.chi2_dof),
            "chi2_total": float(self.chi2_total),
            "chi2_bands_json": json.dumps(self.chi2_bands),
            "noise_source": str(self.noise_source),
            "adequate": "" if self.adequate is None else bool(self.adequate),
            "adequacy_json": json.dumps(self.adequacy),
        }
        d["stderr_kind"] = str(self.stderr_kind)
        for key in ("covariance", "covariance_fisher", "covariance_sandwich"):
            if getattr(self, key) is not None:
                d[key] = np.asarray(getattr(self, key), dtype=float)
        if self.conf_intervals is not None:
            d["conf_intervals"] = {
                k: np.asarray(v, dtype=float).reshape(-1, 2) for k, v in self.conf_intervals.items()
            }
        if self.modal_table is not None and hasattr(self.modal_table, "to_dict"):
            d["modal_table"] = self.modal_table.to_dict()
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "UpdateResult":
        """Inverse of :meth:`to_dict` (``minimizer_result`` is not restored)."""
        params = _lmfit().Parameters().loads(d["params_json"])
        mt = None
        if "modal_table" in d:
            try:
                from ..modal import ModalTable

                mt = ModalTable.from_dict(d["modal_table"])
            except (ImportError, AttributeError):
                mt = dict(d["modal_table"])
        ci = None
        if "conf_intervals" in d:
            ci = {k: [(float(a), float(b)) for a, b in np.asarray(v).reshape(-1, 2)]
                  for k, v in d["conf_intervals"].items()}
        return cls(
            params=params,
            values={k: float(v) for k, v in d["values"].items()},
            stderr={k: (None if not np.isfinite(v) else float(v)) for k, v in d["stderr"].items()},
            var_names=[str(x) for x in d["var_names"]],
            correl=np.asarray(d["correl"], dtype=float),
            success=bool(d["success"]),
            poor_fit=bool(d.get("poor_fit", False)),
            message=str(d["message"]),
            objective=tuple(str(x) for x in d["objective"]),
            chisqr=float(d["chisqr"]),
            redchi=float(d["redchi"]),
            frac=[np.asarray(x, dtype=float) for x in d["frac"]],
            band_residuals=[[dict(b) for b in bands] for bands in d["band_residuals"]],
            model_frf=[FRF.from_dict(m) for m in d["model_frf"]],
            modal_table=mt,
            nfev=int(d["nfev"]),
            nfev_stages={k: int(v) for k, v in d["nfev_stages"].items()},
            wall_time=float(d["wall_time"]),
            time_stages={k: float(v) for k, v in d.get("time_stages", {}).items()},
            start_values={k: float(v) for k, v in d.get("start_values", {}).items()},
            warnings=[str(w) for w in d.get("warnings", [])],
            sensitivity_condition=float(d.get("sensitivity_condition", float("nan"))),
            conf_intervals=ci,
            minimizer_result=None,
            chi2_reduced=float(d.get("chi2_reduced", float("nan"))),
            chi2_dof=int(d.get("chi2_dof", 0)),
            chi2_total=float(d.get("chi2_total", float("nan"))),
            chi2_bands=json.loads(str(d.get("chi2_bands_json", "[]"))),
            noise_source=str(d.get("noise_source", "")),
            adequate=None if d.get("adequate", "") in ("", None) else bool(d["adequate"]),
            adequacy=json.loads(str(d.get("adequacy_json", "null"))),
            covariance=None if "covariance" not in d else np.asarray(d["covariance"], dtype=float),
            covariance_fisher=None if "covariance_fisher" not in d else np.asarray(d["covariance_fisher"], dtype=float),
            covariance_sandwich=(None if "covariance_sandwich" not in d
                                 else np.asarray(d["covariance_sandwich"], dtype=float)),
            stderr_kind=str(d.get("stderr_kind", "lmfit")),
        )


@dataclass
class ParameterSweep:
    """Update objective on a grid of parameter values (see :func:`ematk.update.sweep`).

    Not to be confused with :class:`ematk.beam.sweep.SweepResult` (modes
    tracked along a parameter); ``ematk.update.SweepResult`` is an alias of
    this class, kept for code and HDF5 stores written before the rename.

    Attributes
    ----------
    names : list of str
        Swept parameters (grid axes, in order).
    axes : list of ndarray
        Grid values of each swept parameter (units of the parameter).
    cost : ndarray, shape ``[len(a) for a in axes]``
        Sum of squared residuals at each grid point [-] (inf where the model
        could not be evaluated).
    nfev : int
        Model evaluations.
    wall_time : float
        Wall-clock time [s].
    """

    names: list[str]
    axes: list[np.ndarray]
    cost: np.ndarray
    nfev: int
    wall_time: float

    @property
    def best(self) -> dict[str, float]:
        """Grid point with the smallest cost ``{name: value}``."""
        idx = np.unravel_index(int(np.argmin(self.cost)), self.cost.shape)
        return {n: float(a[i]) for n, a, i in zip(self.names, self.axes, idx)}

    def to_dict(self) -> dict[str, Any]:
        """Nested dict for the HDF5 store."""
        return {
            "names": list(self.names),
            "axes": [np.asarray(a, dtype=float) for a in self.axes],
            "cost": np.asarray(self.cost, dtype=float),
            "nfev": int(self.nfev),
            "wall_time": float(self.wall_time),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "ParameterSweep":
        """Inverse of :meth:`to_dict`."""
        return cls([str(n) for n in d["names"]], [np.asarray(a, dtype=float) for a in d["axes"]],
                   np.asarray(d["cost"], dtype=float), int(d["nfev"]), float(d["wall_time"]))


# Public home of the result classes: the HDF5 store tags objects "module:qualname", so with
# this the tag of an UpdateResult stays "ematk.update:UpdateResult", as written before
# ematk.update became a package, whichever file of the package defines the class.
UpdateResult.__module__ = "ematk.update"
ParameterSweep.__module__ = "ematk.update"

#: The name of :class:`ParameterSweep` before ematk.update became a package (HDF5 stores
#: written then carry the tag ``ematk.update:SweepResult``, which resolves to this alias).
SweepResult = ParameterSweep


def variables_report(params: Any, min_correl: float = 0.1) -> list[str]:
    """lmfit-style ``[[Variables]]`` and ``[[Correlations]]`` lines of a parameter set (without lmfit).

    Parameters
    ----------
    params : ematk.update.Parameters or lmfit.Parameters
        Values, ``stderr``, ``init_value``, ``correl``.
    min_correl : float
        Smallest |correlation| listed [-].

    Returns
    -------
    list of str
    """
    lines = ["[[Variables]]"]
    width = max((len(n) for n in params), default=0) + 1
    for name, p in params.items():
        head = f"    {name + ':':<{width}s} "
        if p.expr:
            lines.append(f"{head}{p.value:.10g} == '{p.expr}'")
        elif not p.vary:
            lines.append(f"{head}{p.value:.10g} (fixed)")
        else:
            se = p.stderr
            txt = f"{head}{p.value:.10g}"
            if se is not None and np.isfinite(se):
                txt += f" +/- {se:.8g}"
                if p.value != 0:
                    txt += f" ({100 * abs(se / p.value):.2f}%)"
            else:
                txt += " +/- (not estimated)"
            if getattr(p, "init_value", None) is not None:
                txt += f" (init = {p.init_value:.10g})"
            lines.append(txt)
    pairs = {}
    names = [n for n, p in params.items() if p.vary and not p.expr]
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            c = (params[a].correl or {}).get(b)
            if c is not None and np.isfinite(c) and abs(c) >= min_correl:
                pairs[(a, b)] = float(c)
    if pairs:
        lines.append(f"[[Correlations]] (unreported correlations are < {min_correl:.3f})")
        for (a, b), c in sorted(pairs.items(), key=lambda kv: -abs(kv[1])):
            lines.append(f"    C({a}, {b}) = {c:+.4f}")
    return lines
