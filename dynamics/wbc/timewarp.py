"""The reference's phase advanced by the capture point: a body that falls behind its keys is not
asked to keep walking at the keyed speed.

A whole-body controller that tracks a walk on the clock asks a lagging body for the keyed
joint angles, footsteps and centre of mass *now*; the capture-point feedback and the foot
placement then fight a reference that walks away (on ``data/scenes/walk.yaml`` the steps shrink
from 0.73 to 0.27 m against the keyed 0.88 m). :class:`PhaseClock` keeps a reference phase
``r`` (a sample index, fractional) instead: per control step of ``dt`` seconds it advances by
``s dt / h`` samples, at the rate

``s = clip(1 + lag / (|v_ref| tau), s_min, s_max)``, ``lag = (xi - xi_ref(r)) . v_ref / |v_ref|``

(``xi = c + c_dot / omega0`` the capture point, ``v_ref`` the planned horizontal CoM velocity at
the phase): a capture point behind the planned one by ``lag`` metres is ``lag / |v_ref|``
seconds late, and the clock slows so as to wait for it within ``tau`` seconds (a body ahead
makes it run faster, up to ``s_max``). Below ``v_min`` of planned speed (standing, turning on
the spot) there is no direction to lag along and the clock runs at 1. The reference's
velocities are scaled by ``s`` and its accelerations by ``s**2`` (the rate's own derivative is
neglected: ``s`` changes by little within a control step).
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import LimitError
from kinematics.validate import check_finite

__all__ = ["PhaseClock"]


class PhaseClock:
    """The reference phase of a run, advanced by the capture point's progress.

    Parameters
    ----------
    xi_ref : ndarray, shape (N, 2)
        Planned horizontal capture point per reference sample, m.
    v_ref : ndarray, shape (N, 2)
        Planned horizontal CoM velocity per sample, m/s.
    h : float
        Reference sample spacing, s.
    tau : float
        Catch-up time constant, s (> 0).
    s_min, s_max : float
        Bounds of the phase rate (0 <= s_min <= 1 <= s_max).
    v_min : float
        Planned speeds below this (m/s) run the clock at 1.
    """

    def __init__(self, xi_ref: np.ndarray, v_ref: np.ndarray, h: float, tau: float, *, s_min: float = 0.0,
                 s_max: float = 1.5, v_min: float = 0.1):
        self.xi_ref = check_finite(np.asarray(xi_ref, float), "time warp: xi_ref")
        self.v_ref = check_finite(np.asarray(v_ref, float), "time warp: v_ref")
        if self.xi_ref.ndim != 2 or self.xi_ref.shape[1] != 2 or self.v_ref.shape != self.xi_ref.shape:
            raise LimitError(f"time warp: xi_ref {self.xi_ref.shape} and v_ref {self.v_ref.shape} must both be (N, 2)")
        if not (tau > 0 and h > 0 and 0 <= s_min <= 1 <= s_max and v_min >= 0):
            raise LimitError(f"time warp: tau={tau!r}, h={h!r} must be > 0, 0 <= s_min={s_min!r} <= 1 <= "
                             f"s_max={s_max!r}, v_min={v_min!r} >= 0")
        self.h, self.tau, self.s_min, self.s_max, self.v_min = float(h), float(tau), s_min, s_max, v_min
        self.phase = 0.0
        self.rate = 1.0

    @property
    def index(self) -> int:
        """The reference sample nearest the phase (clipped to the reference)."""
        return min(int(round(self.phase)), len(self.xi_ref) - 1)

    def rate_for(self, xi: np.ndarray) -> float:
        """The phase rate ``s`` for capture point ``xi`` (2,) at the current phase."""
        k = self.index
        v = self.v_ref[k]
        speed = float(np.hypot(v[0], v[1]))
        if speed < self.v_min:
            return 1.0
        lag = float((np.asarray(xi, float) - self.xi_ref[k]) @ v) / speed
        return float(np.clip(1.0 + lag / (speed * self.tau), self.s_min, self.s_max))

    def advance(self, xi: np.ndarray, dt: float) -> tuple[int, float]:
        """Set the rate from ``xi`` and move the phase on by ``dt`` seconds of run time.

        Returns
        -------
        (int, float)
            The reference sample to track in this control step (the phase before the advance)
            and the rate ``s``.
        """
        k = self.index
        self.rate = self.rate_for(xi)
        self.phase = min(self.phase + self.rate * dt / self.h, float(len(self.xi_ref) - 1))
        return k, self.rate
