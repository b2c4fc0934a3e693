"""The interfaces between the quasi-static mesh (TCA/LTCA/friction) and the dynamics.

These two small containers are what the dynamic model consumes; the LTCA and friction modules
produce them. They are defined here, away from both, so neither side imports the other.

Sign conventions (shared by TCA, LTCA and the dynamics):
- displacements along the line of action are positive in the direction the pinion pushes the
  gear; the transmission error e is the lag of the driven gear behind its ideal (rigid, perfect)
  position, expressed as a displacement along the line of action [m], so e > 0 means the gear lags;
- the mesh stiffness k and the mesh force act along the tooth normal; the dynamic model projects
  them onto the transverse line of action and the axis with the base helix angle βb.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from gearopt._lazy import pandas as pd

from gearopt.spectrum import FourierSeries


@dataclass(frozen=True)
class MeshExcitation:
    """Time-varying mesh stiffness and unloaded transmission error over one excitation period.

    Attributes
    ----------
    stiffness : FourierSeries
        k(t) [N/m], period = one mesh period (or one revolution with pitch errors) [s].
    transmission_error : FourierSeries
        e(t) [m], the unloaded TE from TCA, same period. With k = P/(δ − e) the quasi-static limit
        of the dynamics reproduces the LTCA loaded TE δ (physics notes §4).
    static_load : float
        Normal load P [N] at which k(t) was computed.
    """

    stiffness: FourierSeries
    transmission_error: FourierSeries
    static_load: float

    @property
    def period(self) -> float:
        return self.stiffness.period

    def at_period(self, period: float) -> "MeshExcitation":
        """The same excitation shape over another period (another speed) [s]."""
        return MeshExcitation(
            self.stiffness.with_period(period), self.transmission_error.with_period(period), self.static_load
        )


@dataclass(frozen=True)
class FrictionTerms:
    """Friction terms sampled uniformly over one excitation period (endpoint excluded).

    The dynamic model needs only the load-weighted combinations: the friction force on the pinion
    is ``chi_mu * F`` (F the normal mesh force), and its moments about the pinion and gear axes
    are ``chi_mu_s1 * F`` and ``chi_mu_s2 * F``. For one contact point these are χμ, χμ s1,
    χμ s2 (the seed's form); for a load distribution they are Σ χj μj pj / Σ pj,
    Σ χj μj pj s1j / Σ pj, Σ χj μj pj s2j / Σ pj.

    Attributes
    ----------
    time : numpy.ndarray
        Sample times t_j = j T / M [s].
    period : float
        T [s].
    mu : numpy.ndarray
        Load-weighted mean friction coefficient [-] (for reporting).
    chi_mu : numpy.ndarray
        Signed effective friction coefficient [-].
    chi_mu_s1 : numpy.ndarray
        Signed friction moment arm on the pinion, times μ [m].
    chi_mu_s2 : numpy.ndarray
        Signed friction moment arm on the gear, times μ [m].
    """

    time: np.ndarray
    period: float
    mu: np.ndarray
    chi_mu: np.ndarray
    chi_mu_s1: np.ndarray
    chi_mu_s2: np.ndarray

    @classmethod
    def none(cls, period: float, n_samples: int = 8) -> "FrictionTerms":
        """No friction."""
        t = np.arange(n_samples) * period / n_samples
        z = np.zeros(n_samples)
        return cls(t, float(period), z, z, z, z)

    def __call__(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(χμ, χμ s1, χμ s2) at times ``t`` by periodic linear interpolation."""
        t = np.asarray(t, dtype=float)
        if t.shape == self.time.shape and np.array_equal(t, self.time) and (
                t.size == 0 or 0.0 <= t.min() and t.max() < self.period):
            # at the sample times themselves (the friction loop asks there): the interpolation's
            # own values, slope · 0 + v_j = v_j, without interpolating
            return self.chi_mu.copy(), self.chi_mu_s1.copy(), self.chi_mu_s2.copy()
        tp = np.mod(t, self.period)
        xp = np.append(self.time, self.period)

        def interp(v):
            return np.interp(tp, xp, np.append(v, v[0]))

        return interp(self.chi_mu), interp(self.chi_mu_s1), interp(self.chi_mu_s2)

    def to_frame(self) -> pd.DataFrame:
        return pd.DataFrame(
            {
                "time_s": self.time,
                "mu": self.mu,
                "chi_mu": self.chi_mu,
                "chi_mu_s1_m": self.chi_mu_s1,
                "chi_mu_s2_m": self.chi_mu_s2,
            }
        )
