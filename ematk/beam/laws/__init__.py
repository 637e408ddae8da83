"""Support laws: complex stiffness ``k*(omega)`` of one support direction.

A *support law* is a small frozen object that gives the complex (dynamic)
stiffness of one direction of a point support as a function of the angular
frequency, ``k*(omega) = k'(omega) + i k''(omega)`` [N/m for a translation,
N m/rad for a rotation].  The convention is ematk's: time dependence
``e^{+i omega t}``, the support force is ``-k* q`` and a passive support has
``k'' >= 0`` for ``omega > 0``.  The loss factor is ``eta = k'' / k'``.

Every law

* lists its parameters with unit, physical bounds and a log-scale flag
  (:attr:`SupportLaw.params`, :meth:`SupportLaw.bounds`), validated at
  construction (a :class:`~ematk.errors.ModelError` naming the parameter);
* evaluates ``k(omega)`` vectorised for real **or complex** ``omega`` (the
  direct FRF with an exponential window evaluates at ``omega - i/tau_w``; an
  eigen-solver at the complex eigenvalue ``lambda`` with ``Im lambda > 0``);
  :meth:`SupportLaw.dk_domega` gives the derivative for Newton iterations;
* reports its singularities in the ``omega`` plane (:meth:`SupportLaw.poles`,
  :meth:`SupportLaw.branch_cuts`, :func:`singularity_distance`) so that an
  argument-principle contour can avoid them;
* round-trips through :meth:`SupportLaw.to_dict` / :func:`law_from_dict`
  and flattens to a parameter vector for identification
  (:meth:`SupportLaw.to_vector`, :meth:`SupportLaw.with_vector`).

Causality and analyticity under ``e^{+i omega t}``
-------------------------------------------------
A causal relaxation kernel ``h(t)`` (zero for ``t < 0``) has the transform
``k*(omega) = int_0^inf h(t) e^{-i omega t} dt``, which is analytic in the
*lower* half plane ``Im omega < 0``: the exponential window's
``omega - i/tau_w`` lies there, so a causal law is always regular where the
windowed FRF evaluates it.  Singularities of causal laws lie in the *upper*
half plane, the same half plane as the physical poles ``lambda_r``
(``Im lambda_r > 0``): a Maxwell arm has a pole at ``omega = i / tau_j``, the
fractional law a branch cut on the positive imaginary axis.  A real kernel
also gives ``k*(-conj(omega)) = conj(k*(omega))`` (reflection symmetry in the
imaginary axis).

Laws (registry :data:`LAWS`, :func:`get_law`, :func:`register_law`)
--------------------------------------------------------------------
``hysteretic``  ``k0 (1 + i gamma)``, constant (today's model).  Constant in
                the whole complex plane, hence trivially analytic, but *not*
                causal: a real kernel would need ``k0 (1 - i gamma)`` at
                negative frequencies, and the causal version
                ``k0 (1 + i gamma sgn omega)`` violates Kramers-Kronig (its
                Hilbert transform diverges logarithmically).
``viscous``     ``k0 + i omega c`` (spring + dashpot in parallel), entire.
``fractional``  Pritz's four-parameter fractional-derivative Zener model
                ``k0 (1 + d z) / (1 + z)``, ``z = (i omega tau)^alpha``,
                optionally times ``(1 + i gamma0)``; see :class:`FractionalLaw`.
``maxwell``     generalised Maxwell (Prony series)
                ``k0 + sum_j k_j (i omega tau_j) / (1 + i omega tau_j)``.
``bands``       non-parametric ``k'(f)``, ``eta(f)``: natural cubic splines of
                ``ln k'`` and of ``eta`` in ``log10 f``; not analytic (see
                :class:`BandsLaw`).

User-facing curves: :func:`kbar_curve` (``Re k* L^3 / EI``), :func:`eta_curve`,
:func:`k_magnitude`, the ISO 10846-style :func:`third_octave_centres` and
:func:`stiffness_levels` (``L_k = 20 lg(|k| / 1 N/m)`` dB).

Support matrices: :func:`support_matrices` turns a transverse law, a ratio
``R`` (or a longitudinal law) and an angle into the 3x3 complex matrices on
``[u, w, dw/dx]`` of :mod:`ematk.beam.system` at every ``omega``;
:class:`LawSupport` is a frequency-dependent point support built on it.
References: T. Pritz, J. Sound Vib. 195 (1996) 103-115 and 265 (2003) 935-952.
"""

from __future__ import annotations

from .base import (  # noqa: F401
    _LOSS,
    _STIFF,
    _TIME,
    LAWS,
    BranchCut,
    ParamSpec,
    SupportLaw,
    _float_tuple,
    _omega,
    get_law,
    law_from_dict,
    poles_inside,
    register_law,
    singularity_distance,
)
from .curves import (  # noqa: F401
    _omega_of,
    eta_curve,
    k_magnitude,
    kbar_curve,
    stiffness_levels,
    third_octave_centres,
    third_octave_edges,
)
from .library import (  # noqa: F401
    BandsLaw,
    FractionalLaw,
    HystereticLaw,
    MaxwellLaw,
    ViscousLaw,
    _frac_power,
    as_law,
    fractional_eta_max,
    log_knots,
    natural_spline_basis,
    second_difference_penalty,
)
from .supports import (  # noqa: F401
    LawSupport,
    law_setup,
    support_matrices,
)

__all__ = [
    "ParamSpec",
    "BranchCut",
    "SupportLaw",
    "HystereticLaw",
    "ViscousLaw",
    "FractionalLaw",
    "MaxwellLaw",
    "BandsLaw",
    "LAWS",
    "register_law",
    "get_law",
    "law_from_dict",
    "as_law",
    "singularity_distance",
    "poles_inside",
    "fractional_eta_max",
    "log_knots",
    "natural_spline_basis",
    "second_difference_penalty",
    "kbar_curve",
    "eta_curve",
    "k_magnitude",
    "third_octave_centres",
    "third_octave_edges",
    "stiffness_levels",
    "support_matrices",
    "LawSupport",
    "law_setup",
]
