"""Tooth friction: sliding kinematics along the path of contact, friction laws, mesh friction over
the LTCA cycle, friction power loss and efficiency, and the friction terms of the dynamic model.

Layers, top to bottom:

1. **Kinematics** (:func:`contact_kinematics`): at a transverse roll distance s = T1C′ from T1,
   rolling velocities u1 = ω1 ρ1t, u2 = ω2 ρ2t (ρ1t = s, ρ2t = T1T2 − s), sliding velocity
   vs = u1 − u2 = (ω1 + ω2)(s − T1C), entraining velocity Ve = (u1 + u2)/2, slide-to-roll ratio
   SR = vs / Ve, the normal-plane equivalent radius R = ρ1ρ2/(ρ1 + ρ2) with ρi = ρit / cos βb,
   the side of the pitch point χ (−1 approach, +1 recess) and the friction arms s1 = s − λ,
   s2 = T1T2 − s1 (physics notes §5).

   *Velocity plane.* For parallel axes the relative motion of the two bodies is a rotation about
   the pitch line, so the sliding velocity at every point of the plane of action is transverse
   and perpendicular to the plane of action, i.e. tangent to both flanks and perpendicular to
   the contact line; its magnitude is (ω1 + ω2)|s − T1C| (the transverse value). The surface
   velocities relative to the contact line are likewise ω1 ρ1t and ω2 ρ2t in that same
   direction. The flank curvature in that direction (the section perpendicular to the straight
   contact line) is ρt / cos βb. So "transverse velocities with normal-plane R" is the exact,
   consistent pair for an involute helicoid line contact, and it is the default
   (``velocity_plane="transverse"``). ``velocity_plane="normal"`` divides the velocities the
   friction *law* sees by cos βb (as some public codes do, e.g. GEARpie's ``FORCES_SPEEDS``); the
   power loss always uses the exact sliding velocity.

2. **Friction laws**, chosen by name (:data:`LAWS`): ``xu_kahraman`` (Xu, Kahraman, Anderson &
   Maddock 2007, J. Mech. Des. 129:58), ``constant``, ``benedict_kelley`` (Benedict & Kelley 1961,
   ASLE Trans. 4:59) and ``iso_tr_14179_2`` (ISO/TR 14179-2:2001, the mean tooth friction
   coefficient). All take SI inputs.

3. **Mesh friction over a cycle** (:func:`mesh_friction_arrays`, :func:`mesh_friction`): μ point
   by point from a load distribution (LTCA, or :func:`uniform_load_distribution`), the resultant
   friction force Σ μj pj χj and moments Σ μj pj χj s1j, Σ μj pj χj s2j, power loss Σ μj pj |vsj|,
   mesh efficiency, and the seed's one-point-per-tooth-pair form for comparison.

4. **Dynamics** (:func:`friction_context`, :func:`dynamic_friction_terms`): built once per
   design; given the dynamic normal mesh force F(t) and the relative displacement λ(t) at the
   time points of a period, returns :class:`gearopt.excitation.FrictionTerms`, vectorised.

Units: SI inside (m, N, s, Pa, Pa·s). The Xu–Kahraman regression is evaluated in its own units
(Ph GPa, Ve m/s, η0 mPa·s, R m, S µm), converted inside :func:`xu_kahraman`.
"""

from __future__ import annotations

import contextlib
import math
import warnings
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from gearopt._lazy import pandas as pd

from gearopt.errors import InputError
from gearopt.excitation import FrictionTerms

#: Names accepted by ``law=`` everywhere in this module and by ``gearopt friction --law``.
LAWS: tuple[str, ...] = ("xu_kahraman", "constant", "benedict_kelley", "iso_tr_14179_2")

VELOCITY_PLANES: tuple[str, ...] = ("transverse", "normal")


class FrictionRangeWarning(UserWarning):
    """An input of an empirical friction law lies outside the range the law was fitted on."""


_WARNED: set[str] = set()


def reset_range_warnings() -> None:
    """Forget which out-of-range warnings were already issued (each is issued once per process)."""
    _WARNED.clear()


def _warn_once(key: str, message: str) -> None:
    if key in _WARNED:
        return
    _WARNED.add(key)
    warnings.warn(message, FrictionRangeWarning, stacklevel=3)


def check_law(law: str) -> str:
    """``law`` if it is one of :data:`LAWS`, else :class:`InputError` listing the allowed names."""
    if law not in LAWS:
        raise InputError("--law", law, "one of " + ", ".join(LAWS))
    return law


# ================================================================================================
# 1. kinematics


@dataclass(frozen=True)
class ContactKinematics:
    """Kinematics at contact points (arrays of the shape of ``roll``; SI).

    Attributes
    ----------
    roll : transverse roll distance s = T1C′ from T1 [m].
    rho1, rho2 : normal-plane radii of curvature of pinion and gear flank [m].
    u1, u2 : rolling (surface) velocities relative to the contact line, ωi ρit [m/s].
    sliding_velocity : vs = u1 − u2 [m/s] (signed; < 0 on the approach).
    entraining_velocity : Ve = (u1 + u2)/2 [m/s].
    slide_to_roll : SR = (u1 − u2) / ((u1 + u2)/2) [-].
    equivalent_radius : R = ρ1ρ2/(ρ1 + ρ2), normal plane [m].
    chi : −1 on the approach (s < T1C), +1 on the recess, 0 at the pitch point [-].
    arm_pinion, arm_gear : friction arms s1 = s − λ, s2 = T1T2 − s1 [m].
    """

    roll: np.ndarray
    rho1: np.ndarray
    rho2: np.ndarray
    u1: np.ndarray
    u2: np.ndarray
    sliding_velocity: np.ndarray
    entraining_velocity: np.ndarray
    slide_to_roll: np.ndarray
    equivalent_radius: np.ndarray
    chi: np.ndarray
    arm_pinion: np.ndarray
    arm_gear: np.ndarray

    def to_frame(self) -> pd.DataFrame:
        return pd.DataFrame({
            "roll_mm": np.ravel(self.roll) * 1e3,
            "rho1_mm": np.ravel(self.rho1) * 1e3,
            "rho2_mm": np.ravel(self.rho2) * 1e3,
            "u1_m_per_s": np.ravel(self.u1),
            "u2_m_per_s": np.ravel(self.u2),
            "sliding_velocity_m_per_s": np.ravel(self.sliding_velocity),
            "entraining_velocity_m_per_s": np.ravel(self.entraining_velocity),
            "slide_to_roll_ratio": np.ravel(self.slide_to_roll),
            "equivalent_radius_mm": np.ravel(self.equivalent_radius) * 1e3,
            "chi": np.ravel(self.chi),
            "friction_arm_pinion_mm": np.ravel(self.arm_pinion) * 1e3,
            "friction_arm_gear_mm": np.ravel(self.arm_gear) * 1e3,
        })


def contact_kinematics(roll, *, line_of_action_length: float, pitch_roll: float, base_helix_angle: float,
                       input_speed: float, output_speed: float, lam=0.0) -> ContactKinematics:
    """Sliding kinematics at transverse roll distances ``roll`` [m] from T1 (physics notes §5).

    Parameters
    ----------
    roll : array_like
        s = T1C′ [m]; must lie strictly inside (0, T1T2).
    line_of_action_length : float
        T1T2 = a sin αwt [m].
    pitch_roll : float
        T1C = rb1 tan αwt [m].
    base_helix_angle : float
        βb [rad]; ρi = ρit / cos βb in the normal plane.
    input_speed, output_speed : float
        ω1, ω2 [rad/s] (magnitudes).
    lam : array_like
        Dynamic correction λ of the arm [m] (broadcast against ``roll``): s1 = s − λ.

    Rolling velocities u1 = ω1 ρ1t, u2 = ω2 ρ2t with ρ1t = s, ρ2t = T1T2 − s (the involute
    property); see the module docstring for why these transverse velocities go with the
    normal-plane R. χ = sign(s − T1C) (the seed's convention: −1 approach, +1 recess).
    """
    s = np.asarray(roll, dtype=float)
    L = float(line_of_action_length)
    if np.any(s <= 0.0) or np.any(s >= L):
        raise ValueError("contact kinematics need 0 < roll < T1T2 (points on the line of action between T1 and T2)")
    cb = math.cos(base_helix_angle)
    rho1t, rho2t = s, L - s
    u1 = input_speed * rho1t
    u2 = output_speed * rho2t
    vs = u1 - u2
    ve = 0.5 * (u1 + u2)
    rho1, rho2 = rho1t / cb, rho2t / cb
    arm1 = s - np.asarray(lam, dtype=float)
    return ContactKinematics(
        roll=s, rho1=rho1, rho2=rho2, u1=u1, u2=u2, sliding_velocity=vs, entraining_velocity=ve,
        slide_to_roll=vs / ve, equivalent_radius=rho1 * rho2 / (rho1 + rho2),
        chi=np.sign(s - pitch_roll), arm_pinion=arm1, arm_gear=L - arm1,
    )


def path_kinematics(geom, op, roll, lam=0.0) -> ContactKinematics:
    """:func:`contact_kinematics` for a :class:`~gearopt.geometry.PairGeometry` and
    :class:`~gearopt.geometry.OperatingPoint`."""
    return contact_kinematics(
        roll, line_of_action_length=geom.line_of_action_length, pitch_roll=geom.roll_C,
        base_helix_angle=geom.base_helix_angle, input_speed=op.input_speed,
        output_speed=op.output_speed, lam=lam)


def hertz_pressure(line_load, radius, youngs_modulus1: float, poisson_ratio1: float,
                   youngs_modulus2: float, poisson_ratio2: float):
    """Maximum Hertzian pressure of a line contact, Ph = √(w E′ / (2π R)) [Pa].

    ``line_load`` w [N/m] (normal load per contact-line length), ``radius`` R [m], Ei [Pa], νi [-];
    E′ = 2 / [(1 − ν1²)/E1 + (1 − ν2²)/E2]. Identical to Ph = ZE √(w/R) with
    ZE = √(1 / (π Σ (1 − νi²)/Ei)) (ISO 6336-2 eq. 17; Johnson, Contact Mechanics, eq. 4.45).
    """
    w = np.asarray(line_load, dtype=float)
    r = np.asarray(radius, dtype=float)
    e_star = 2.0 / ((1 - poisson_ratio1**2) / youngs_modulus1 + (1 - poisson_ratio2**2) / youngs_modulus2)
    return np.sqrt(np.maximum(w, 0.0) * e_star / (2 * math.pi * r))


# ================================================================================================
# 2. friction laws

#: b1..b9 of Xu, Kahraman, Anderson & Maddock (2007), eq. (6).
XU_KAHRAMAN_COEFFICIENTS: tuple[float, ...] = (
    -8.916465, 1.03303, 1.036077, -0.354068, 2.812084, -0.100601, 0.752755, -0.390958, 0.620305)

#: Ranges (in the regression's units) outside which :func:`xu_kahraman` warns.
#: CAUTION: the table of fitted ranges of Xu et al. (2007) could not be consulted for this
#: implementation; these bounds are the envelope of gear EHL conditions the paper and its
#: follow-ups discuss (moderately to heavily loaded steel gears), NOT a quotation of the paper.
#: Replace them by the paper's values when available.
XU_KAHRAMAN_RANGES: dict[str, tuple[float, float]] = {
    "hertz_pressure_GPa": (0.5, 2.5),
    "slide_to_roll": (0.0, 1.0),
    "entraining_velocity_m_per_s": (1.0, 30.0),
    "viscosity_mPas": (1.0, 100.0),
    "radius_m": (0.002, 0.05),
    "roughness_um": (0.0, 1.0),
}


def xu_kahraman(hertz_pressure, slide_to_roll, entraining_velocity, viscosity, radius, roughness,
                *, check_ranges: bool = True, weights=None):
    """EHL friction coefficient of Xu, Kahraman, Anderson & Maddock (2007, J. Mech. Des.
    129(1):58-68, eq. 6), the published form:

        μ = e^f · Ph^b2 · |SR|^b3 · Ve^b6 · η0^b7 · R^b8
        f = b1 + b4 |SR| Ph log10(η0) + b5 e^(−|SR| Ph log10(η0)) + b9 e^S

    Parameters (SI; converted here to the regression's units Ph GPa, Ve m/s, η0 mPa·s, R m,
    S µm, as in the public implementations and physics notes §5)
    ----------
    hertz_pressure : array_like
        Maximum Hertzian pressure Ph [Pa] (>= 0).
    slide_to_roll : array_like
        SR [-] (the sign is ignored).
    entraining_velocity : array_like
        Ve = (u1 + u2)/2 [m/s] (> 0).
    viscosity : float
        Dynamic viscosity η0 at the inlet temperature and ambient pressure [Pa·s] (> 0).
    radius : array_like
        Equivalent radius of curvature R [m] (> 0).
    roughness : float
        Composite surface roughness S [m] (>= 0).
    check_ranges : bool
        Warn once (:class:`FrictionRangeWarning`) for inputs outside :data:`XU_KAHRAMAN_RANGES`.
    weights : array_like, optional
        Load carried by each point (same shape as ``hertz_pressure``, e.g. the line load). The
        range check then judges the points that carry the central 90 % of the load (load-weighted
        5th..95th percentiles), so the lightly loaded points at the contact edges, where Ph -> 0,
        do not raise it; without weights every loaded point counts.

    Returns μ [-], >= 0; μ = 0 where SR = 0 or Ph = 0 (|SR|^b3 -> 0: minimal at the pitch point).
    Check value (physics notes §5): Ph = 1 GPa, Ve = 10 m/s, η0 = 10 mPa·s, R = 0.01 m,
    S = 0.3 µm, SR = 0.2 -> μ = 0.01480.
    """
    b1, b2, b3, b4, b5, b6, b7, b8, b9 = XU_KAHRAMAN_COEFFICIENTS
    ph = np.asarray(hertz_pressure, dtype=float) * 1e-9
    sr = np.abs(np.asarray(slide_to_roll, dtype=float))
    ve = np.asarray(entraining_velocity, dtype=float)
    r = np.asarray(radius, dtype=float)
    eta = float(viscosity) * 1e3
    s_um = float(roughness) * 1e6
    if eta <= 0 or s_um < 0:
        raise ValueError("xu_kahraman needs viscosity > 0 and roughness >= 0")
    if np.any(ph < 0) or np.any(ve <= 0) or np.any(r <= 0):
        raise ValueError("xu_kahraman needs Ph >= 0, Ve > 0 and R > 0")
    if check_ranges and ph.size:
        _check_xu_ranges(ph, sr, ve, eta, r, s_um, None if weights is None else np.asarray(weights, float))
    x = sr * ph * math.log10(eta)
    f = b1 + b4 * x + b5 * np.exp(-x) + b9 * math.exp(s_um)
    return np.exp(f) * ph**b2 * sr**b3 * ve**b6 * eta**b7 * r**b8


_RECORDERS: list = []


@contextlib.contextmanager
def range_record():
    """Collect, while active, every Xu-Kahraman input outside its fitted range (name ->
    [min, max] seen), on every evaluation (the FrictionRangeWarning is issued once per process);
    for reports that must say whether μ was extrapolated."""
    rec: dict = {}
    _RECORDERS.append(rec)
    try:
        yield rec
    finally:
        _RECORDERS.remove(rec)


def _weighted_range(v, w) -> tuple[float, float]:
    """The load-weighted 5th and 95th percentiles of ``v`` (weights ``w``); min/max without weights."""
    v = np.ravel(v)
    if w is None or v.size < 2:
        return float(np.min(v)), float(np.max(v))
    w = np.ravel(np.broadcast_to(w, np.shape(v)))
    order = np.argsort(v)
    c = np.cumsum(w[order])
    if c[-1] <= 0:
        return float(np.min(v)), float(np.max(v))
    c = c / c[-1]
    lo = v[order][min(np.searchsorted(c, 0.05), v.size - 1)]
    hi = v[order][min(np.searchsorted(c, 0.95), v.size - 1)]
    return float(lo), float(hi)


def _ranges_to_check(skip=()) -> list:
    """The Xu–Kahraman range names :func:`_check_xu_ranges` still has to judge: a range already
    warned about, with no range_record() open, has nothing left to report (its load-weighted, sorted
    range is not computed again; the friction loop asks every iteration); ``skip``: names the
    caller knows every point lies inside."""
    return [n for n in XU_KAHRAMAN_RANGES if n not in skip and (_RECORDERS or f"xu_kahraman.{n}" not in _WARNED)]


def _check_xu_ranges(ph, sr, ve, eta, r, s_um, weights=None, skip=()) -> None:
    todo = _ranges_to_check(skip)
    if not todo:
        return
    loaded = ph > 0
    if not np.any(loaded):
        return
    w = None if weights is None else (np.broadcast_to(weights, ph.shape)[loaded] if ph.ndim else weights)
    values = {
        "hertz_pressure_GPa": lambda: ph[loaded] if ph.ndim else ph,
        "slide_to_roll": lambda: np.broadcast_to(sr, ph.shape)[loaded] if ph.ndim else sr,
        "entraining_velocity_m_per_s": lambda: np.broadcast_to(ve, ph.shape)[loaded] if ph.ndim else ve,
        "viscosity_mPas": lambda: np.asarray(eta),
        "radius_m": lambda: np.broadcast_to(r, ph.shape)[loaded] if ph.ndim else r,
        "roughness_um": lambda: np.asarray(s_um),
    }
    for name in todo:
        v = values[name]()
        lo, hi = XU_KAHRAMAN_RANGES[name]
        if lo <= float(np.min(v)) and float(np.max(v)) <= hi:
            continue  # every point inside: so is the load-weighted range (the cheap test first)
        vmin, vmax = _weighted_range(v, w if np.ndim(v) and np.size(v) == np.size(ph[loaded]) else None)
        if vmin < lo or vmax > hi:
            for rec in _RECORDERS:
                a, b = rec.get(name, (vmin, vmax))
                rec[name] = (min(a, vmin), max(b, vmax))
            what = "over the points carrying 90 % of the load" if w is not None and np.ndim(v) else "is"
            _warn_once(f"xu_kahraman.{name}",
                       f"xu_kahraman: {name} {what} {vmin:.4g}..{vmax:.4g}, outside the range "
                       f"{lo:g}..{hi:g} assumed for the regression (gearopt.friction.XU_KAHRAMAN_RANGES): "
                       "the friction coefficient is extrapolated; treat friction losses as estimates or "
                       "compare with another law (law = 'benedict_kelley', 'constant')")


def constant_friction(mu: float, shape=()) -> np.ndarray:
    """A constant friction coefficient μ [-] of the given shape (Coulomb friction)."""
    if not (mu >= 0 and math.isfinite(mu)):
        raise ValueError("a constant friction coefficient must be finite and >= 0")
    return np.full(shape, float(mu))


#: 1 lbf/in in N/m, and the SI constant of Benedict & Kelley's argument (see below).
_LBF_PER_IN = 4.4482216152605 / 0.0254
BENEDICT_KELLEY_SI_CONSTANT = 3.17e8 * 0.0254**3 / (_LBF_PER_IN * 1e3)  # ≈ 0.029663


def benedict_kelley(line_load, sliding_velocity, sum_velocity, viscosity, roughness,
                    *, min_sliding_velocity: float = 0.1):
    """Friction coefficient of Benedict & Kelley (1961, ASLE Trans. 4:59-70), from disc tests:

        μ = 0.0127 · C_R · log10( 3.17e8 W / (μ0 Vs Vt²) )      (US units: W lbf/in, μ0 cP,
                                                                Vs, Vt in/s, CLA in µin)
        C_R = 50 / (50 − CLA)

    converted here to SI: log10(K W / (η0 Vs Vt²)) with K = 3.17e8·0.0254³/(175.13·1e3)
    = 0.02966 for W [N/m], η0 [Pa·s], Vs, Vt [m/s] (the "29.66 with η0 in mPa·s" form quoted by
    Xu et al. 2007, Table 1). The roughness factor multiplying the coefficient follows that
    quotation (not checked against the 1961 original).

    Parameters
    ----------
    line_load : array_like
        W, normal load per unit contact-line length [N/m].
    sliding_velocity : array_like
        Vs [m/s] (magnitude used).
    sum_velocity : array_like
        Vt = u1 + u2 [m/s].
    viscosity : float
        η0 [Pa·s].
    roughness : float
        Composite roughness taken as the CLA (Ra) value [m]; must be < 50 µin = 1.27 µm.
    min_sliding_velocity : float
        The law diverges as Vs -> 0 (pure rolling); |Vs| is floored at this value [m/s]
        (a modelling choice; μ therefore has a finite MAXIMUM at the pitch point, unlike
        xu_kahraman). Negative logarithms (light loads, high speeds) give μ = 0.
    """
    w = np.asarray(line_load, dtype=float)
    vs = np.maximum(np.abs(np.asarray(sliding_velocity, dtype=float)), min_sliding_velocity)
    vt = np.asarray(sum_velocity, dtype=float)
    cla_uin = float(roughness) / 0.0254e-6
    if cla_uin >= 50.0:
        raise InputError("lubricant.composite_roughness_um", float(roughness) * 1e6,
                         "< 1.27 µm (50 µin) for the benedict_kelley law", "µm")
    c_r = 50.0 / (50.0 - cla_uin)
    arg = BENEDICT_KELLEY_SI_CONSTANT * np.maximum(w, 0.0) / (float(viscosity) * vs * vt**2)
    with np.errstate(divide="ignore"):
        log_arg = np.where(arg > 1.0, np.log10(np.where(arg > 1.0, arg, 1.0)), 0.0)
    return 0.0127 * c_r * log_arg


def iso_tr_14179_2(line_load, sum_velocity, reduced_radius, viscosity, roughness, lubricant_factor: float = 1.0):
    """Mean tooth friction coefficient of ISO/TR 14179-2:2001 (after Schlenk):

        μmz = 0.048 · (Fbt/b / (vΣC · ρredC))^0.2 · ηoil^−0.05 · Ra^0.25 · XL

    with Fbt/b [N/mm], vΣC [m/s], ρredC [mm], ηoil [mPa·s], Ra [µm] in the standard's units
    (form as in public implementations, e.g. GEARpie ``FORCES_SPEEDS``: ``0.048*(fbn/vsumc/(l*Req))
    **0.2*miu**(-0.05)*Ram**0.25*xl``). It is one coefficient for the whole mesh, evaluated at the
    pitch point C. Inputs here in SI:

    Parameters
    ----------
    line_load : array_like
        Fbt/b, transverse tangential load on the base circle per face width [N/m].
    sum_velocity : array_like
        vΣC = 2 v sin αwt (u1 + u2 at C) [m/s].
    reduced_radius : float
        ρredC at the pitch point [m] (transverse, as in the standard).
    viscosity : float
        ηoil at the oil temperature [Pa·s].
    roughness : float
        Ra = ½(Ra1 + Ra2) [m] (here: the composite roughness of ``[lubricant]``).
    lubricant_factor : float
        XL [-]: 1.0 for mineral oil (other base oils: see the standard).
    """
    w_n_per_mm = np.maximum(np.asarray(line_load, dtype=float), 0.0) * 1e-3
    v = np.asarray(sum_velocity, dtype=float)
    rho_mm = float(reduced_radius) * 1e3
    return (0.048 * (w_n_per_mm / (v * rho_mm)) ** 0.2 * (float(viscosity) * 1e3) ** -0.05
            * (float(roughness) * 1e6) ** 0.25 * float(lubricant_factor))


# ================================================================================================
# lubricant / materials


@dataclass(frozen=True)
class FrictionProperties:
    """What the friction laws need from the input, SI: η0 [Pa·s], S [m], constant μ [-], XL [-],
    E1, ν1, E2, ν2 [Pa, -]."""

    viscosity: float
    roughness: float
    constant_mu: float
    lubricant_factor: float
    youngs_modulus: tuple[float, float]
    poisson_ratio: tuple[float, float]


def friction_properties(inp) -> FrictionProperties:
    """Lubricant and material constants from a :class:`~gearopt.config.GearPairInput`.

    Checks the lubricant again (a section built in code bypasses the file validation):
    non-positive viscosity or negative roughness -> :class:`InputError` naming the key.
    """
    lub = inp.lubricant
    eta = getattr(lub, "dynamic_viscosity", None)
    if eta is None or not math.isfinite(eta) or eta <= 0:
        raise InputError("lubricant.dynamic_viscosity_mPas", None if eta is None else eta * 1e3, "a number > 0", "mPa·s")
    s = getattr(lub, "composite_roughness", None)
    if s is None or not math.isfinite(s) or s < 0:
        raise InputError("lubricant.composite_roughness_um", None if s is None else s * 1e6, "a number >= 0", "µm")
    mu = float(getattr(lub, "friction_coefficient", 0.05))
    if not math.isfinite(mu) or mu < 0:
        raise InputError("lubricant.friction_coefficient", mu, "a number >= 0")
    xl = float(getattr(lub, "lubricant_factor", 1.0))
    if not math.isfinite(xl) or xl <= 0:
        raise InputError("lubricant.lubricant_factor", xl, "a number > 0")
    m1, m2 = inp.pinion.material, inp.gear.material
    return FrictionProperties(float(eta), float(s), mu, xl, (m1.youngs_modulus, m2.youngs_modulus),
                              (m1.poisson_ratio, m2.poisson_ratio))


# ================================================================================================
# load distributions


@dataclass(frozen=True)
class LoadDistribution:
    """Normal loads at the contact points over the positions of a mesh cycle (the LTCA result's
    interface; also built by :func:`uniform_load_distribution`).

    Attributes
    ----------
    roll : (n_pos, n_pairs, n_pts) [m], transverse roll distance of each point.
    point_load : (n_pos, n_pairs, n_pts) [N], normal load of each point.
    in_contact : (n_pos, n_pairs, n_pts) bool.
    segment_length : float or array broadcastable to ``roll`` [m], contact-line length per point.
    normal_load : (n_pos,) [N], total normal load P at each position.
    time : (n_pos,) [s], uniform, endpoint excluded.
    pinion_angle : (n_pos,) [rad].
    pair_offset : (n_pairs,) int or None.
    """

    roll: np.ndarray
    point_load: np.ndarray
    in_contact: np.ndarray
    segment_length: Any
    normal_load: np.ndarray
    time: np.ndarray
    pinion_angle: np.ndarray
    pair_offset: np.ndarray | None = None


def uniform_load_distribution(geom, op, grid) -> LoadDistribution:
    """Quasi-static load distribution with a uniform line load: at each position the normal load
    P is shared by the in-mesh points of the :class:`~gearopt.geometry.ContactGrid` in proportion
    to their segment length (rigid, perfect teeth; a test and fallback input, not an LTCA)."""
    n_in = grid.in_mesh.sum(axis=(1, 2))
    if np.any(n_in == 0):
        raise ValueError("a position of the contact grid has no point in mesh")
    p = np.where(grid.in_mesh, op.normal_load / n_in[:, None, None], 0.0)
    return LoadDistribution(
        roll=grid.roll, point_load=p, in_contact=grid.in_mesh.copy(), segment_length=grid.segment_length,
        normal_load=np.full(len(grid.pinion_angle), op.normal_load), time=grid.time(op.input_speed),
        pinion_angle=grid.pinion_angle, pair_offset=grid.pair_offset)


def _arrays(dist) -> dict:
    """Pull the arrays out of an LTCA result, a :class:`LoadDistribution` or a dict with the same
    keys (duck-typed: roll, point_load, segment_length, time; optional in_contact, normal_load,
    pinion_angle, pair_offset)."""
    if isinstance(dist, dict):
        missing = {"roll", "point_load", "segment_length", "time"} - set(dist)
        if missing:
            raise ValueError(f"load distribution dict lacks {sorted(missing)}")
        dist = LoadDistribution(**{"in_contact": None, "normal_load": None, "pinion_angle": None, **dist})
    roll = np.asarray(dist.roll, dtype=float)
    p = np.asarray(dist.point_load, dtype=float)
    if p.shape != roll.shape:
        raise ValueError(f"point_load {p.shape} and roll {roll.shape} differ in shape")
    ic = getattr(dist, "in_contact", None)
    ic = np.ones(roll.shape, bool) if ic is None else np.asarray(ic, bool)
    active = ic & (p > 0)
    seg = np.broadcast_to(np.asarray(dist.segment_length, dtype=float), roll.shape)
    n_pos = roll.shape[0]
    total = p.sum(axis=(1, 2))
    P = getattr(dist, "normal_load", None)
    P = total if P is None else np.broadcast_to(np.asarray(P, dtype=float), (n_pos,)).copy()
    t = np.asarray(dist.time, dtype=float)
    phi = getattr(dist, "pinion_angle", None)
    off = getattr(dist, "pair_offset", None)
    return dict(roll=roll, p=np.where(active, p, 0.0), active=active, seg=seg, P=P, time=t,
                phi=None if phi is None else np.asarray(phi, float), pair_offset=None if off is None else np.asarray(off))


# ================================================================================================
# point evaluation (shared by the quasi-static cycle and the dynamic terms)


def _point_mu(law: str, props: FrictionProperties, geom, kin_ve, kin_vs, kin_sr, radius, line_load,
              sum_velocity_pitch: float, velocity_scale: float, bt_line_load=None):
    """μ at loaded points (1-D arrays of the loaded points only). ``bt_line_load``: for the ISO
    law, Fbt/b per point's time (same shape)."""
    if law == "xu_kahraman":
        ph = hertz_pressure(line_load, radius, props.youngs_modulus[0], props.poisson_ratio[0],
                            props.youngs_modulus[1], props.poisson_ratio[1])
        return xu_kahraman(ph, kin_sr, kin_ve * velocity_scale, props.viscosity, radius, props.roughness,
                           weights=line_load)
    if law == "constant":
        return constant_friction(props.constant_mu, np.shape(line_load))
    if law == "benedict_kelley":
        return benedict_kelley(line_load, kin_vs * velocity_scale, 2 * kin_ve * velocity_scale,
                               props.viscosity, props.roughness)
    if law == "iso_tr_14179_2":
        rho1c = geom.roll_C
        rho2c = geom.line_of_action_length - geom.roll_C
        return iso_tr_14179_2(bt_line_load, sum_velocity_pitch * velocity_scale, rho1c * rho2c / (rho1c + rho2c),
                              props.viscosity, props.roughness, props.lubricant_factor)
    raise InputError("--law", law, "one of " + ", ".join(LAWS))


def _velocity_scale(geom, velocity_plane: str) -> float:
    if velocity_plane not in VELOCITY_PLANES:
        raise InputError("velocity_plane", velocity_plane, "one of " + ", ".join(VELOCITY_PLANES))
    return 1.0 if velocity_plane == "transverse" else 1.0 / math.cos(geom.base_helix_angle)


def _sum_velocity_pitch(geom, op) -> float:
    """u1 + u2 at the pitch point, 2 ω1 T1C [m/s]."""
    return 2 * op.input_speed * geom.roll_C


# ================================================================================================
# 3. mesh friction over a cycle


@dataclass(frozen=True)
class MeshFrictionResult:
    """Friction over the positions of a mesh cycle (SI). Point arrays have shape
    (n_pos, n_pairs, n_pts) and are 0 where a point carries no load; per-position arrays (n_pos,).

    Attributes
    ----------
    law : str
    time, pinion_angle : (n_pos,) [s], [rad].
    roll, point_load, in_contact : the load distribution [m], [N], bool.
    mu : point friction coefficient [-].
    slide_to_roll, sliding_velocity, entraining_velocity, equivalent_radius, hertz_pressure,
    chi, arm_pinion, arm_gear : point kinematics and contact [-], [m/s], [m/s], [m], [Pa], [-], [m], [m].
    normal_load : Σ p [N].
    friction_force : Σ μ p χ [N] (signed, the seed's χ convention).
    friction_moment_pinion, friction_moment_gear : Σ μ p χ s1, Σ μ p χ s2 [N·m].
    mean_mu : load-weighted Σ μ p / Σ p [-].
    power_loss : Σ μ p |vs| [W].
    seed_mu, seed_friction_force, seed_moment_pinion, seed_moment_gear, seed_power_loss : the
        seed's form, one contact point per tooth pair (the pair's load-weighted centroid roll,
        line load = pair load / its loaded contact length): seed_mu (n_pos, n_pairs), the others
        (n_pos,) [-, N, N·m, N·m, W].
    input_power : T1 ω1 [W].
    mesh_period : [s].
    velocity_plane : "transverse" or "normal" (what the law saw).
    """

    law: str
    time: np.ndarray
    pinion_angle: np.ndarray
    roll: np.ndarray
    point_load: np.ndarray
    in_contact: np.ndarray
    mu: np.ndarray
    slide_to_roll: np.ndarray
    sliding_velocity: np.ndarray
    entraining_velocity: np.ndarray
    equivalent_radius: np.ndarray
    hertz_pressure: np.ndarray
    chi: np.ndarray
    arm_pinion: np.ndarray
    arm_gear: np.ndarray
    normal_load: np.ndarray
    friction_force: np.ndarray
    friction_moment_pinion: np.ndarray
    friction_moment_gear: np.ndarray
    mean_mu: np.ndarray
    power_loss: np.ndarray
    seed_mu: np.ndarray
    seed_friction_force: np.ndarray
    seed_moment_pinion: np.ndarray
    seed_moment_gear: np.ndarray
    seed_power_loss: np.ndarray
    input_power: float
    mesh_period: float
    velocity_plane: str = "transverse"

    @property
    def mean_friction_coefficient(self) -> float:
        """Load-weighted mean μ over the cycle, ΣΣ μ p / ΣΣ p [-]."""
        return float(np.sum(self.mu * self.point_load) / np.sum(self.point_load))

    @property
    def max_friction_coefficient(self) -> float:
        """Largest point μ over the cycle (loaded points) [-]."""
        return float(np.max(np.where(self.in_contact, self.mu, 0.0)))

    @property
    def mean_power_loss(self) -> float:
        """Friction power loss averaged over the cycle [W] (uniform positions)."""
        return float(np.mean(self.power_loss))

    @property
    def mesh_efficiency(self) -> float:
        """η = 1 − P̄loss / (T1 ω1) [-] (sliding friction only)."""
        return 1.0 - self.mean_power_loss / self.input_power

    def _weighted(self, v, weights) -> np.ndarray:
        ws = weights.sum(axis=(1, 2))
        safe = np.where(ws > 0, ws, 1.0)
        return np.where(ws > 0, (v * weights).sum(axis=(1, 2)) / safe, 0.0)

    @property
    def mean_arm_pinion(self) -> np.ndarray:
        """Friction-force-weighted mean arm Σ μ p s1 / Σ μ p per position [m] (load-weighted where μ = 0)."""
        w = self.mu * self.point_load
        w = np.where(w.sum(axis=(1, 2))[:, None, None] > 0, w, self.point_load)
        return self._weighted(self.arm_pinion, w)

    @property
    def mean_arm_gear(self) -> np.ndarray:
        """Friction-force-weighted mean arm Σ μ p s2 / Σ μ p per position [m]."""
        w = self.mu * self.point_load
        w = np.where(w.sum(axis=(1, 2))[:, None, None] > 0, w, self.point_load)
        return self._weighted(self.arm_gear, w)

    @property
    def mean_sliding_speed(self) -> np.ndarray:
        """Load-weighted mean |vs| per position [m/s]."""
        return self._weighted(np.abs(self.sliding_velocity), self.point_load)

    @property
    def mean_abs_slide_to_roll(self) -> np.ndarray:
        """Load-weighted mean |SR| per position [-]."""
        return self._weighted(np.abs(self.slide_to_roll), self.point_load)

    def to_frame(self) -> pd.DataFrame:
        """One row per position of the cycle."""
        return pd.DataFrame({
            "time_s": self.time,
            "pinion_angle_deg": np.degrees(self.pinion_angle),
            "normal_load_N": self.normal_load,
            "mean_mu": self.mean_mu,
            "friction_force_N": self.friction_force,
            "friction_moment_pinion_Nm": self.friction_moment_pinion,
            "friction_moment_gear_Nm": self.friction_moment_gear,
            "power_loss_W": self.power_loss,
            "friction_arm_pinion_mm": self.mean_arm_pinion * 1e3,
            "friction_arm_gear_mm": self.mean_arm_gear * 1e3,
            "mean_abs_slide_to_roll": self.mean_abs_slide_to_roll,
            "mean_sliding_speed_m_per_s": self.mean_sliding_speed,
            "seed_friction_force_N": self.seed_friction_force,
            "seed_moment_pinion_Nm": self.seed_moment_pinion,
            "seed_power_loss_W": self.seed_power_loss,
        })

    def points_frame(self) -> pd.DataFrame:
        """One row per loaded point (all positions), sorted by roll distance."""
        m = self.in_contact
        pos = np.broadcast_to(np.arange(self.roll.shape[0])[:, None, None], self.roll.shape)[m]
        df = pd.DataFrame({
            "position": pos,
            "roll_mm": self.roll[m] * 1e3,
            "point_load_N": self.point_load[m],
            "mu": self.mu[m],
            "slide_to_roll_ratio": self.slide_to_roll[m],
            "sliding_velocity_m_per_s": self.sliding_velocity[m],
            "entraining_velocity_m_per_s": self.entraining_velocity[m],
            "hertz_pressure_MPa": self.hertz_pressure[m] * 1e-6,
            "equivalent_radius_mm": self.equivalent_radius[m] * 1e3,
            "chi": self.chi[m],
            "friction_arm_pinion_mm": self.arm_pinion[m] * 1e3,
            "friction_arm_gear_mm": self.arm_gear[m] * 1e3,
        })
        return df.sort_values("roll_mm", kind="stable").reset_index(drop=True)

    def path_profile(self, n_bins: int = 40) -> pd.DataFrame:
        """μ (load-weighted), SR, |vs| and the arms binned along the path of contact (by roll)."""
        df = self.points_frame()
        edges = np.linspace(df.roll_mm.min(), df.roll_mm.max(), n_bins + 1)
        idx = np.clip(np.digitize(df.roll_mm, edges) - 1, 0, n_bins - 1)
        df = df.assign(bin=idx, mu_p=df.mu * df.point_load_N)
        g = df.groupby("bin")
        out = pd.DataFrame({
            "roll_mm": g.roll_mm.mean(),
            "mu": g.mu_p.sum() / g.point_load_N.sum(),
            "max_mu": g.mu.max(),
            "slide_to_roll_ratio": g.slide_to_roll_ratio.mean(),
            "sliding_velocity_m_per_s": g.sliding_velocity_m_per_s.mean(),
            "hertz_pressure_MPa": g.hertz_pressure_MPa.mean(),
            "friction_arm_pinion_mm": g.friction_arm_pinion_mm.mean(),
            "friction_arm_gear_mm": g.friction_arm_gear_mm.mean(),
        })
        return out.reset_index(drop=True)


def mesh_friction_arrays(inp, geom, op, roll, point_load, segment_length, *, time=None, in_contact=None,
                         normal_load=None, pinion_angle=None, law: str = "xu_kahraman",
                         velocity_plane: str = "transverse") -> MeshFrictionResult:
    """Friction over a mesh cycle from arrays of a load distribution.

    Parameters
    ----------
    inp : GearPairInput (lubricant, materials); geom : PairGeometry; op : OperatingPoint.
    roll : (n_pos, n_pairs, n_pts) [m]; point_load : same shape [N]; segment_length : [m]
        (scalar or broadcastable); time : (n_pos,) [s] (default: uniform over one mesh period);
        in_contact : bool mask (default: point_load > 0); normal_load : (n_pos,) [N]
        (default Σ point_load); pinion_angle : (n_pos,) [rad].
    law : one of :data:`LAWS`; velocity_plane : "transverse" (default, exact) or "normal".
    """
    roll = np.asarray(roll, dtype=float)
    n_pos = roll.shape[0]
    t = np.arange(n_pos) * op.mesh_period / n_pos if time is None else np.asarray(time, float)
    phi = t * op.input_speed if pinion_angle is None else np.asarray(pinion_angle, float)
    dist = LoadDistribution(roll=roll, point_load=np.asarray(point_load, float),
                            in_contact=None if in_contact is None else np.asarray(in_contact, bool),
                            segment_length=segment_length, normal_load=normal_load, time=t, pinion_angle=phi)
    return mesh_friction(inp, geom, op, dist, law=law, velocity_plane=velocity_plane)


def mesh_friction(inp, geom, op, ltca_result, law: str = "xu_kahraman", *,
                  velocity_plane: str = "transverse") -> MeshFrictionResult:
    """Friction over the mesh cycle of an LTCA result (``gearopt.ltca.mesh_cycle``) or a
    :class:`LoadDistribution`: μ point by point from the point loads (line load = point load /
    segment length, Hertz pressure from it), resultant friction force and moments, power loss
    and efficiency, and the seed's one-point-per-pair form. See :class:`MeshFrictionResult`."""
    check_law(law)
    props = friction_properties(inp)
    vscale = _velocity_scale(geom, velocity_plane)
    a = _arrays(ltca_result)
    roll, p, act, seg = a["roll"], a["p"], a["active"], a["seg"]
    shape = roll.shape
    n_pos = shape[0]
    # kinematics at loaded points only (points outside the path have no meaningful kinematics)
    kin = path_kinematics(geom, op, roll[act])
    w = p[act] / seg[act]
    ph = hertz_pressure(w, kin.equivalent_radius, props.youngs_modulus[0], props.poisson_ratio[0],
                        props.youngs_modulus[1], props.poisson_ratio[1])
    P = a["P"]
    bt = (P * math.cos(geom.base_helix_angle) / geom.effective_face_width)
    bt_pts = np.broadcast_to(bt[:, None, None], shape)[act]
    mu_act = _point_mu(law, props, geom, kin.entraining_velocity, kin.sliding_velocity, kin.slide_to_roll,
                       kin.equivalent_radius, w, _sum_velocity_pitch(geom, op), vscale, bt_pts)

    def full(v, fill=0.0):
        out = np.full(shape, fill, dtype=float)
        out[act] = v
        return out

    mu = full(mu_act)
    chi = full(kin.chi)
    s1, s2 = full(kin.arm_pinion), full(kin.arm_gear)
    vs = full(kin.sliding_velocity)
    mpc = mu * p * chi
    ff = mpc.sum(axis=(1, 2))
    m1 = (mpc * s1).sum(axis=(1, 2))
    m2 = (mpc * s2).sum(axis=(1, 2))
    ptot = p.sum(axis=(1, 2))
    mean_mu = np.where(ptot > 0, (mu * p).sum(axis=(1, 2)) / np.where(ptot > 0, ptot, 1.0), 0.0)
    loss = (mu * p * np.abs(vs)).sum(axis=(1, 2))

    # the seed's form: one point per tooth pair (load-weighted centroid), line load over the pair
    pk = p.sum(axis=2)
    lk = (act * seg).sum(axis=2)
    has = pk > 0
    sbar = np.where(has, (p * roll).sum(axis=2) / np.where(has, pk, 1.0), 0.0)
    seed_mu = np.zeros(pk.shape)
    seed_ff = np.zeros(n_pos)
    seed_m1 = np.zeros(n_pos)
    seed_m2 = np.zeros(n_pos)
    seed_loss = np.zeros(n_pos)
    if np.any(has):
        kk = path_kinematics(geom, op, sbar[has])
        wk = pk[has] / lk[has]
        btk = np.broadcast_to(bt[:, None], pk.shape)[has]
        muk = _point_mu(law, props, geom, kk.entraining_velocity, kk.sliding_velocity, kk.slide_to_roll,
                        kk.equivalent_radius, wk, _sum_velocity_pitch(geom, op), vscale, btk)
        seed_mu[has] = muk
        fk = np.zeros(pk.shape)
        fk[has] = kk.chi * muk * pk[has]
        a1 = np.zeros(pk.shape)
        a1[has] = kk.arm_pinion
        a2 = np.zeros(pk.shape)
        a2[has] = kk.arm_gear
        lossk = np.zeros(pk.shape)
        lossk[has] = muk * pk[has] * np.abs(kk.sliding_velocity)
        seed_ff, seed_m1, seed_m2 = fk.sum(axis=1), (fk * a1).sum(axis=1), (fk * a2).sum(axis=1)
        seed_loss = lossk.sum(axis=1)

    phi = a["phi"] if a["phi"] is not None else a["time"] * op.input_speed
    return MeshFrictionResult(
        law=law, time=a["time"], pinion_angle=phi, roll=roll, point_load=p, in_contact=act, mu=mu,
        slide_to_roll=full(kin.slide_to_roll), sliding_velocity=vs, entraining_velocity=full(kin.entraining_velocity),
        equivalent_radius=full(kin.equivalent_radius), hertz_pressure=full(ph), chi=chi, arm_pinion=s1, arm_gear=s2,
        normal_load=ptot, friction_force=ff, friction_moment_pinion=m1, friction_moment_gear=m2, mean_mu=mean_mu,
        power_loss=loss, seed_mu=seed_mu, seed_friction_force=seed_ff, seed_moment_pinion=seed_m1,
        seed_moment_gear=seed_m2, seed_power_loss=seed_loss, input_power=op.input_torque * op.input_speed,
        mesh_period=op.mesh_period, velocity_plane=velocity_plane,
    )


# ================================================================================================
# 4. the function the dynamics calls


@dataclass(frozen=True)
class FrictionContext:
    """Everything of the friction terms that does not depend on the dynamic state (built once per
    design by :func:`friction_context`).

    The quasi-static load distribution is stored as load fractions q = p / P at the LTCA positions,
    together with, for each interval between position i and the next (periodically), the state
    the same physical point has at the next position (``next_roll``, ``next_fraction``: the
    tooth-pair labels of the contact grid advance by one at every mesh-period boundary).
    """

    law: str
    props: FrictionProperties
    period: float
    dt: float
    roll: np.ndarray
    fraction: np.ndarray
    next_roll: np.ndarray
    next_fraction: np.ndarray
    segment_length: np.ndarray
    next_segment_length: np.ndarray
    line_of_action_length: float
    pitch_roll: float
    base_helix_angle: float
    input_speed: float
    output_speed: float
    velocity_scale: float
    sum_velocity_pitch: float
    bt_per_force: float
    geom: Any = field(repr=False)

    def with_speed(self, input_speed: float) -> "FrictionContext":
        """The same load shapes at another pinion speed ω1 [rad/s] (period scales as 1/ω1)."""
        k = self.input_speed / float(input_speed)
        return replace(self, input_speed=float(input_speed), output_speed=self.output_speed / k,
                       period=self.period * k, dt=self.dt * k, sum_velocity_pitch=self.sum_velocity_pitch / k)


def friction_context(inp, geom, op, ltca_result_or_arrays, law: str = "xu_kahraman", *,
                     velocity_plane: str = "transverse") -> FrictionContext:
    """Build the state-independent part of the friction terms from a quasi-static load
    distribution (an LTCA result, or a :class:`LoadDistribution`) with uniform positions over
    one excitation period (endpoint excluded)."""
    check_law(law)
    props = friction_properties(inp)
    vscale = _velocity_scale(geom, velocity_plane)
    a = _arrays(ltca_result_or_arrays)
    roll, p, seg, P = a["roll"], a["p"], a["seg"], a["P"]
    n_pos = roll.shape[0]
    t = a["time"]
    if n_pos >= 2:
        dts = np.diff(t)
        dt = float(dts[0])
        if dt <= 0 or not float(np.max(np.abs(dts - dt))) <= 1e-9 * dt:  # np.allclose(rtol=1e-9), 20x cheaper
            raise ValueError("the load distribution's positions must be uniform in time")
    else:
        dt = op.mesh_period
    if np.any(P <= 0):
        raise ValueError("the quasi-static load distribution has a position without load")
    q = p / P[:, None, None]
    pbt = geom.transverse_base_pitch
    ds = geom.base_radius[0] * op.input_speed * dt
    # pair label shift from position i to i+1 (cyclic): the same physical contact line has roll
    # roll[i] + ds; at a mesh-period boundary it carries the next pair offset.
    offsets = a["pair_offset"]
    if offsets is None:
        offsets = np.rint((roll[0, :, 0] - roll[0, 0, 0]) / pbt).astype(int)
    offsets = np.asarray(offsets, int)
    nxt = np.roll(np.arange(n_pos), -1)
    shift = np.rint((roll[:, 0, 0] + ds - roll[nxt, 0, 0]) / pbt).astype(int)  # (n_pos,)
    seg = np.array(np.broadcast_to(np.asarray(seg, dtype=float), roll.shape))
    jj = _next_pair_index(offsets, shift)  # (n_pos, n_pairs)
    found = (jj >= 0)[..., None]
    rows, cols = nxt[:, None], np.maximum(jj, 0)
    next_roll = np.where(found, roll[rows, cols], roll + ds)
    next_q = np.where(found, q[rows, cols], 0.0)
    next_seg = np.where(found, seg[rows, cols], seg)
    if not float(np.max(np.abs(next_roll - (roll + ds)))) <= 1e-9 * geom.line_of_action_length + 1e-12:  # (NaN fails)
        raise ValueError("could not match the contact points of consecutive positions "
                         "(positions not uniform in pinion angle, or pair offsets not consecutive)")
    # read-only copies: the sampled terms (gearopt.friction_sampling) are kept on the context
    roll, q, next_roll, next_q, seg, next_seg = (_read_only(v) for v in (roll, q, next_roll, next_q, seg, next_seg))
    return FrictionContext(
        law=law, props=props, period=n_pos * dt, dt=dt, roll=roll, fraction=q, next_roll=next_roll,
        next_fraction=next_q, segment_length=seg, next_segment_length=next_seg, line_of_action_length=geom.line_of_action_length,
        pitch_roll=geom.roll_C, base_helix_angle=geom.base_helix_angle, input_speed=op.input_speed,
        output_speed=op.output_speed, velocity_scale=vscale, sum_velocity_pitch=_sum_velocity_pitch(geom, op),
        bt_per_force=math.cos(geom.base_helix_angle) / geom.effective_face_width, geom=geom,
    )


def _next_pair_index(offsets: np.ndarray, shift: np.ndarray) -> np.ndarray:
    """(n_pos, n_pairs): the pair index at position i + 1 of pair j at position i, that is the index
    of the offset ``offsets[j] + shift[i]`` among ``offsets`` (the last, if one repeats), −1 where
    there is none (the pair has left the zone); integer arrays."""
    want = offsets[None, :] + shift[:, None]
    if not offsets.size:
        return np.full(want.shape, -1)
    order = np.argsort(offsets, kind="stable")
    srt = offsets[order]
    at = np.searchsorted(srt, want, side="right") - 1  # the last offset <= want
    ok = at >= 0
    at = np.maximum(at, 0)
    return np.where(ok & (srt[at] == want), order[at], -1)


def _read_only(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def dynamic_friction_terms(ctx: FrictionContext, time, force, lam, *, sampled: bool = True) -> FrictionTerms:
    """Friction terms at the dynamic state: μ(t) and the combinations χμ, χμ s1, χμ s2.

    Parameters
    ----------
    ctx : FrictionContext
    time : (M,) [s], uniform over one period ``ctx.period``, endpoint excluded (taken modulo the
        period).
    force : (M,) [N], dynamic normal mesh force F(t).
    lam : (M,) or scalar [m], relative displacement λ(t) = y1 + θ1 rb1 − y2 − θ2 rb2 − ry; shifts
        the arm s1 by −λ (physics notes §5).
    sampled : bool
        Take the state-independent part (the interpolated quasi-static distribution and the
        kinematics at the times ``time``) from :func:`gearopt.friction_sampling.sampling`, kept on
        ``ctx`` per time grid (the friction loop asks at the same times in every iteration);
        False evaluates everything afresh (the reference). Both give the same numbers to rounding.

    The quasi-static load distribution at the mesh phase of each t (linear interpolation between
    LTCA positions, periodic) is scaled by F(t)/P; line loads, Hertz pressures and μ are evaluated
    point by point; then μ(t) = Σ μ p / Σ p, χμ = Σ χ μ p / Σ p, χμ s1 = Σ χ μ p (s − λ) / Σ p,
    χμ s2 = Σ χ μ p (T1T2 − s + λ) / Σ p. Where F(t) <= 0 (contact loss) all terms are 0.
    Vectorised over time points and contact points.
    """
    from gearopt import friction_sampling as fs

    t = np.asarray(time, dtype=float)
    F = np.broadcast_to(np.asarray(force, dtype=float), t.shape)
    lam = np.broadcast_to(np.asarray(lam, dtype=float), t.shape)
    if t.ndim != 1:
        raise ValueError("time must be one-dimensional")
    Fpos = np.maximum(F, 0.0)
    if sampled:
        try:
            smp = fs.sampling(ctx, t)
        except ValueError:  # a point that can carry load off the line of action: the direct path decides
            sampled = False
    if sampled:  # on the candidate points (q > 0) only; per-time sums over them
        return _sampled_terms(ctx, smp, t, Fpos, lam)
    roll, q, seg = fs.interpolate(ctx, t)
    p = q * Fpos[:, None, None]
    act = p > 0
    mu = np.zeros(p.shape)
    chi = np.zeros(p.shape)
    s_pts = roll[act]
    if s_pts.size:
        kin = contact_kinematics(s_pts, line_of_action_length=ctx.line_of_action_length,
                                 pitch_roll=ctx.pitch_roll, base_helix_angle=ctx.base_helix_angle,
                                 input_speed=ctx.input_speed, output_speed=ctx.output_speed)
        w = p[act] / seg[act]
        bt = np.broadcast_to((Fpos * ctx.bt_per_force)[:, None, None], p.shape)[act]
        mu[act] = _point_mu(ctx.law, ctx.props, ctx.geom, kin.entraining_velocity, kin.sliding_velocity,
                            kin.slide_to_roll, kin.equivalent_radius, w, ctx.sum_velocity_pitch,
                            ctx.velocity_scale, bt)
        chi[act] = kin.chi
    ptot = p.sum(axis=(1, 2))
    ok = ptot > 0
    den = np.where(ok, ptot, 1.0)
    mp = mu * p
    s1 = roll - lam[:, None, None]
    s2 = ctx.line_of_action_length - s1
    chi_mp = chi * mp
    mean_mu = np.where(ok, mp.sum(axis=(1, 2)) / den, 0.0)
    chi_mu = np.where(ok, chi_mp.sum(axis=(1, 2)) / den, 0.0)
    chi_mu_s1 = np.where(ok, (chi_mp * s1).sum(axis=(1, 2)) / den, 0.0)
    chi_mu_s2 = np.where(ok, (chi_mp * s2).sum(axis=(1, 2)) / den, 0.0)
    return FrictionTerms(time=t.copy(), period=float(ctx.period), mu=mean_mu, chi_mu=chi_mu,
                         chi_mu_s1=chi_mu_s1, chi_mu_s2=chi_mu_s2)


def _sampled_terms(ctx: FrictionContext, smp, t, Fpos, lam) -> FrictionTerms:
    """The sampled path of :func:`dynamic_friction_terms`: μ at the candidate points of ``smp``
    (q > 0, in time order; :mod:`gearopt.friction_sampling`) where p = q F⁺ > 0, and the per-time
    sums as contiguous sums over the candidates (the points with q = 0 add exact zeros to the
    direct path's sums). F(t) cancels from the load-weighted means, Σ μ p / Σ p = Σ μ q / Σ q, so
    the sums are of μ times the kept weights q, q χ, q χ s:
    Σ χμp s1 / Σ p = (Σ μqχ s − λ Σ μqχ) / Σ q, Σ χμp s2 / Σ p = ((T1T2 + λ) Σ μqχ − Σ μqχ s) / Σ q.
    Xu–Kahraman takes its load-independent factors from the sampling
    (:func:`gearopt.friction_sampling.xu_kahraman_mu`); its range check, when one is left to do,
    sees the Hertz pressures of the direct evaluation."""
    from gearopt import friction_sampling as fs

    F_c = Fpos[smp.time_index]
    act = F_c > 0  # q > 0 on the candidates
    all_act = bool(act.all())
    ia = slice(None) if all_act else np.flatnonzero(act)  # the loaded candidates
    n_loaded = F_c.size if all_act else ia.size
    xk = fs.xu_kahraman_factors(ctx, smp) if ctx.law == "xu_kahraman" else None
    if xk is not None:  # μ on every candidate, 0 where F = 0
        if n_loaded and _ranges_to_check(xk.inside):
            w = (smp.cand_fraction * F_c / smp.cand_segment)[ia]
            r = smp.equivalent_radius[ia]
            props = ctx.props
            ph = hertz_pressure(w, r, props.youngs_modulus[0], props.poisson_ratio[0], props.youngs_modulus[1],
                                props.poisson_ratio[1]) * 1e-9
            _check_xu_ranges(ph, np.abs(smp.slide_to_roll[ia]), smp.entraining_velocity[ia] * ctx.velocity_scale,
                             float(props.viscosity) * 1e3, r, float(props.roughness) * 1e6, w, skip=xk.inside)
        mu = fs.xu_kahraman_mu(smp, xk, Fpos)
    else:
        mu = np.zeros(F_c.shape)
        if n_loaded:
            w = (smp.cand_fraction * F_c / smp.cand_segment)[ia]
            bt = (Fpos * ctx.bt_per_force)[smp.time_index[ia]]
            mu[ia] = _point_mu(ctx.law, ctx.props, ctx.geom, smp.entraining_velocity[ia], smp.sliding_velocity[ia],
                               smp.slide_to_roll[ia], smp.equivalent_radius[ia], w, ctx.sum_velocity_pitch,
                               ctx.velocity_scale, bt)
    s0, s1c, s2r = smp.sums(mu)
    q_sum = smp.fraction_sum
    ok = (Fpos > 0) & (q_sum > 0)
    den = np.where(ok, q_sum, 1.0)
    L = ctx.line_of_action_length
    return FrictionTerms(time=t.copy(), period=float(ctx.period), mu=np.where(ok, s0 / den, 0.0),
                         chi_mu=np.where(ok, s1c / den, 0.0), chi_mu_s1=np.where(ok, (s2r - lam * s1c) / den, 0.0),
                         chi_mu_s2=np.where(ok, ((L + lam) * s1c - s2r) / den, 0.0))


def quasi_static_friction_terms(ctx: FrictionContext, n_samples: int, static_load: float) -> FrictionTerms:
    """:func:`dynamic_friction_terms` at the quasi-static state: F = P, λ = 0, ``n_samples``
    uniform time points over ``ctx.period`` (a starting guess for the friction loop)."""
    t = np.arange(int(n_samples)) * ctx.period / int(n_samples)
    return dynamic_friction_terms(ctx, t, np.full(t.shape, float(static_load)), 0.0)


# ================================================================================================
# plot


def plot_friction(result: MeshFrictionResult, n_bins: int = 40):
    """μ, SR and the friction arms along the path of contact; returns the Figure."""
    import matplotlib.pyplot as plt

    pts = result.points_frame()
    prof = result.path_profile(n_bins)
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    ax = axes[0]
    ax.scatter(pts.roll_mm, pts.mu, s=3, alpha=0.3, label="contact points")
    ax.plot(prof.roll_mm, prof.mu, "k-", lw=1.5, label="load-weighted mean")
    ax.set_ylabel("friction coefficient μ [-]")
    ax.set_title(f"tooth friction ({result.law}), mean μ = {result.mean_friction_coefficient:.4g}, "
                 f"η_mesh = {result.mesh_efficiency:.5f}", fontsize=9)
    ax.legend(fontsize=8)
    axes[1].plot(prof.roll_mm, prof.slide_to_roll_ratio, "C1-")
    axes[1].axhline(0.0, color="0.6", lw=0.8)
    axes[1].set_ylabel("slide-to-roll ratio SR [-]")
    axes[2].plot(prof.roll_mm, prof.friction_arm_pinion_mm, "C2-", label="s1 (pinion)")
    axes[2].plot(prof.roll_mm, prof.friction_arm_gear_mm, "C3-", label="s2 (gear)")
    axes[2].set_ylabel("friction arm [mm]")
    axes[2].set_xlabel("roll distance from T1 [mm]")
    axes[2].legend(fontsize=8)
    for a in axes:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig
