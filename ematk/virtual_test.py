"""Virtual Fig. 4 tests on demand: one call from a structure to the averaged FRF a lab would export.

:func:`virtual_fig4_frf` runs the whole chain of the committed measurement set
(:func:`ematk.simulate.simulate_hammer_test`: hammer pulses, roving
accelerometer, noise, ADC; then :func:`ematk.acquire.estimate_runs`:
exponential window, H1, coherence) for any beam theory, mount law, mount
offsets, noise level and accelerometer mass -- the data generator of
``benchmarks/bench_update.py``.  It uses the time records, not a
frequency-domain shortcut, so every draw carries the estimator's real
statistics (leakage, window, force window, averaging of 8 impacts).  The
structure is always solved by the independent continuous-beam solver
(:mod:`ematk.virtual_beam`; for the Euler beam on hysteretic mounts it
equals ematk's exact solver to 5e-12, so that case is the identification's
own model, the inverse-crime reference).

:func:`power_law_mount` is the power-law mount of issue 14's table as a
:class:`ematk.beam.laws.BandsLaw`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .errors import DataError

__all__ = ["virtual_fig4_frf", "power_law_mount", "law_dict"]


def power_law_mount(kbar_100: float = 45.0, kbar_exp: float = 0.08, eta_100: float = 0.12, eta_exp: float = 0.1,
                    f_min: float = 5.0, f_max: float = 5000.0, beam: Any = None) -> Any:
    """``kbar = kbar_100 (f/100)^kbar_exp``, ``eta = eta_100 (f/100)^eta_exp`` as a bands law.

    Knots 4 per decade from ``f_min`` to ``f_max`` [Hz]; ``ln k'`` is linear in
    ``log f`` (reproduced exactly by the natural spline), ``eta`` to about 1e-4.
    Not causal (a bands law is evaluated at ``Re omega``): a mount that follows
    no model, as issue 14's table used.

    Parameters
    ----------
    kbar_100, eta_100 : float
        ``kbar`` and loss factor at 100 Hz [-].
    kbar_exp, eta_exp : float
        Their exponents in ``f / 100 Hz`` [-].
    f_min, f_max : float
        Knot range [Hz].
    beam : ematk.beam.Beam, optional
        For ``EI / L^3`` (default :meth:`Beam.paper`).

    Returns
    -------
    ematk.beam.laws.BandsLaw
    """
    from .beam import Beam
    from .beam.laws import BandsLaw

    beam = Beam.paper() if beam is None else beam
    n = int(np.ceil(4 * np.log10(f_max / f_min))) + 1
    fk = np.geomspace(f_min, f_max, n)
    scale = beam.flexural_stiffness_scale
    return BandsLaw(tuple(fk), tuple(kbar_100 * (fk / 100.0) ** kbar_exp * scale),
                    tuple(eta_100 * (fk / 100.0) ** eta_exp))


def law_dict(law: Any) -> dict | None:
    """A law as ``HammerTestSetup.support_law`` takes it: ``None``, a dict, or a ``SupportLaw`` -> dict."""
    if law is None or isinstance(law, dict):
        return law
    if hasattr(law, "to_dict"):
        return law.to_dict()
    raise DataError(f"law must be None, a dict or a SupportLaw, got {type(law).__name__}")


def virtual_fig4_frf(
    theory: str = "timoshenko",
    law: Any = None,
    offsets_m: Sequence[float] = (0.0, 0.0),
    noise: float = 1.0,
    sensor_mass_kg: float = 0.004,
    seed: int = 0,
    *,
    R: float = 5.0,
    kbar: float = 45.0,
    gamma: float = 0.12,
    declared_sensor_mass_kg: float | None = None,
    tau: float = 0.2,
    f_max: float = 3600.0,
    faults: bool = False,
    accelerometer_dofs: str = "measured",
) -> Any:
    """The averaged Fig. 4 FRF (5 channels, 0-``f_max`` Hz in 1 Hz lines) of one virtual test.

    Parameters
    ----------
    theory : {"euler", "timoshenko"}
        Beam theory of the structure.
    law : SupportLaw, dict or None
        Transverse mount law (``k_l = R k_t``); ``None``: hysteretic ``kbar``, ``gamma``.
    offsets_m : (float, float)
        True minus declared mount positions [m] (the FRF declares 0.05 m and L - 0.05 m).
    noise : float
        Sensor noise as a multiple of the measurement set's (1e-4 of the
        force range, 2e-4 of the response range) [-].
    sensor_mass_kg : float
        True accelerometer mass loading each roving point [kg].
    seed : int
        Seed of the draw (pulses, noise) [-].
    R : float
        ``k_l / k_t`` [-].
    kbar, gamma : float
        Hysteretic mounts when ``law`` is None [-].
    declared_sensor_mass_kg : float, optional
        Mass written in the FRF metadata [kg] (default the true one): a
        different value makes a sensor-mass error.
    tau : float
        Exponential window [s].
    f_max : float
        Highest line [Hz].
    faults : bool
        Plant a double hit and an overload per point (the gates reject
        them; 8 averages either way).
    accelerometer_dofs : {"measured", "translational"}
        The sensor mass loads the measured direction only, or ``u`` and ``w``
        of its point (a rigid body; :class:`ematk.simulate.HammerTestSetup`).

    Returns
    -------
    ematk.FRF
        Accelerance H1 with coherence, reference ``1Z+``, metadata as the
        committed file (window, ``accelerometer_mass_kg``, nodes at the
        declared positions) plus ``metadata["virtual_test"]`` (the true setup).
    """
    from .acquire import estimate_runs, records_to_runs
    from .simulate import HammerTestSetup, simulate_hammer_test, time_records

    if not (np.isfinite(noise) and noise >= 0):
        raise DataError(f"noise must be a finite multiple >= 0, got {noise!r}")
    ld = law_dict(law)
    n_impacts = 10 if faults else 8
    setup = HammerTestSetup(
        kbar=kbar, gamma=gamma, R=R, theory=theory, support_law=ld,
        support_offsets=tuple(float(v) for v in offsets_m), accelerometer_mass=float(sensor_mass_kg),
        force_noise=1e-4 * noise, response_noise=2e-4 * noise, n_impacts=n_impacts,
        double_hits=1 if faults else 0, overloads=1 if faults else 0,
        engine="continuous", accelerometer_dofs=str(accelerometer_dofs))
    data = simulate_hammer_test(setup, seed=int(seed))
    runs = records_to_runs(time_records(data), "virtual_fig4")
    frf, _ = estimate_runs(runs, tau=tau, estimator="H1", f_max=f_max, pre_trigger=None)
    meta = dict(frf.metadata)
    meta["name"] = "virtual_fig4"
    meta["nodes"] = data.nodes
    meta["accelerometer_mass_kg"] = float(sensor_mass_kg if declared_sensor_mass_kg is None
                                          else declared_sensor_mass_kg)
    meta["virtual_test"] = setup.to_dict()
    return frf.replace(metadata=meta)
