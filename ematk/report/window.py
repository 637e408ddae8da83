"""The model as an exponential window sees it, for comparing with windowed test FRFs.

Hammer-test FRFs of lightly damped structures are estimated with an
exponential window ``exp(-t / tau)`` on force and response; the windowed
impulse response ``h(t) exp(-t / tau)`` has the transform
``H(omega - i / tau)`` (time dependence ``e^{+i omega t}``): every pole moves
up by ``1 / tau`` in the omega plane, i.e. the window adds about
``2 / (omega_r tau)`` to each mode's loss factor.  Comparing or updating a
model against such data without the same window biases the identified loss
factor.

:class:`ExponentialWindowBuilder` wraps a model builder (e.g.
:class:`ematk.update.PaperBeamBuilder`) and returns

    H_w(omega) = H(omega) + sum_r [T_r(omega - i / tau) - T_r(omega)],

with ``T_r`` the modal terms ``(i omega)^p A_r / (lambda_r^2 - omega^2)`` of
the exact model's modes up to ``f_modes_factor * max(f)`` (``A_r`` from the
Eq. 23 eigenfunctions at the force and response points).  The exact direct
solution ``H`` keeps the smooth remainder (modes far above the band, static
terms), whose change under the window is negligible; the record truncation
(``exp(-T / tau)`` at the record end T) is neglected.  Accuracy against the
virtual hammer test's own windowed model (:func:`ematk.simulate.model_frf`)
is stated in ``tests/report/test_window.py``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..errors import DataError

__all__ = ["ExponentialWindowBuilder", "window_tau_from_metadata"]

_POWER = {"receptance": 0, "mobility": 1, "accelerance": 2}


def window_tau_from_metadata(metadata: Mapping) -> float | None:
    """Exponential-window time constant [s] recorded in an FRF's metadata, if any.

    Looks for ``exponential_tau_s``, ``window_tau_s``, ``tau`` or a
    ``window`` entry such as ``{"type": "exponential", "tau": 0.2}`` or the
    string ``"exp:0.2"``.
    """
    for key in ("exponential_tau_s", "window_tau_s", "tau"):
        if key in metadata:
            try:
                return float(metadata[key])
            except (TypeError, ValueError):
                return None
    win = metadata.get("window")
    if isinstance(win, Mapping):
        for key in ("tau", "tau_s", "exponential_tau_s"):
            if key in win:
                return float(win[key])
    if isinstance(win, str) and win.lower().startswith("exp:"):
        try:
            return float(win.split(":", 1)[1])
        except ValueError:
            return None
    return None


class ExponentialWindowBuilder:
    """A model builder whose FRFs carry the same exponential window as the test.

    Parameters
    ----------
    base : model builder
        Builder with ``system(values)``, ``x_force``, ``x_response``,
        ``force_dir``, ``response_dir``, ``force_sign``, ``response_sign`` and
        ``kind`` (as :class:`ematk.update.PaperBeamBuilder`).
    tau : float
        Exponential window time constant [s] used on force and response.
    f_modes_factor : float
        Modes up to ``f_modes_factor * max(f)`` are shifted [-].

    Notes
    -----
    Every other attribute (``default_params``, ``start_values``, ``modes``,
    ``modal_table``, ``system`` ...) is the base builder's: the modes stay
    those of the structure, only the FRFs are windowed.
    """

    def __init__(self, base: Any, tau: float, f_modes_factor: float = 1.5) -> None:
        if not (tau is not None and np.isfinite(tau) and tau > 0):
            raise DataError(f"exponential window time constant must be > 0 s, got {tau!r}")
        self.base = base
        self.tau = float(tau)
        self.f_modes_factor = float(f_modes_factor)

    def __repr__(self) -> str:
        return f"ExponentialWindowBuilder({self.base!r}, tau={self.tau:g})"

    def __getattr__(self, name: str) -> Any:
        if name in ("base", "tau", "f_modes_factor") or name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.base, name)

    def modal_constants(self, values: Mapping[str, float], f_max: float) -> tuple[np.ndarray, np.ndarray]:
        """``(lambda2 (n_m,), A (n_m, n_out, n_in))`` of the model's modes up to f_max [Hz].

        ``A_r = Psi_r(x_response) Psi_r(x_force)`` with the DOF signs
        (receptance residues [1/kg]); rigid-body zeros are left out.
        """
        from ..beam import exact_modes

        b = self.base
        md = exact_modes(b.system(values), f_max=float(f_max))
        lam2 = np.asarray(md.lambda2)
        keep = np.abs(lam2) > 0
        comp = {"u": 0, "w": 1, "slope": 2}
        right = md.shapes(np.asarray(b.x_response, float))
        try:
            left = md.shapes(np.asarray(b.x_force, float), side="left")
        except TypeError:
            left = md.shapes(np.asarray(b.x_force, float))
        pr = np.stack([right[comp[d]][:, o] for o, d in enumerate(b.response_dir)], axis=1)
        pf = np.stack([left[comp[d]][:, i] for i, d in enumerate(b.force_dir)], axis=1)
        pr = pr * np.asarray(b.response_sign, float)[None, :]
        pf = pf * np.asarray(b.force_sign, float)[None, :]
        A = pr[:, :, None] * pf[:, None, :]
        return lam2[keep], A[keep]

    def window_correction(self, values: Mapping[str, float], f: Any) -> np.ndarray:
        """``sum_r T_r(omega - i/tau) - T_r(omega)``, shape (n_f, n_out, n_in)."""
        f = np.asarray(f, dtype=float).reshape(-1)
        lam2, A = self.modal_constants(values, self.f_modes_factor * float(np.max(f)))
        p = _POWER[str(self.base.kind)]
        w = 2 * np.pi * f

        def terms(om: np.ndarray) -> np.ndarray:
            g = ((1j * om) ** p)[:, None] / (lam2[None, :] - om[:, None] ** 2)  # (n_f, n_m)
            return np.einsum("fm,moi->foi", g, A)

        return terms(w - 1j / self.tau) - terms(w)

    def __call__(self, values: Mapping[str, float], f: np.ndarray) -> np.ndarray:
        """Windowed model FRF ``(n_f, n_out, n_in)`` of ``kind`` at lines f [Hz]."""
        return np.asarray(self.base(values, f)) + self.window_correction(values, f)
