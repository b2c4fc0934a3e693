"""The 8-DOF bending-torsion-axial model of a helical gear pair (physics notes §6, the seed).

Degrees of freedom δ = [x1, y1, z1, θ1, x2, y2, z2, θ2]: translations of the gear centres [m] and
rotations [rad] about the nominal rigid-body rotation; y along the transverse line of action (LOA),
positive in the direction the pinion pushes the gear; z along the axes; x completes the frame,
along the pinion's surface velocity at the contact (the direction of the friction force). θ1 > 0
advances the pinion in its driving direction, θ2 > 0 advances the gear in its driven direction, so
a rotation θi moves the contact point of gear i by rb_i θi along +y. The state is
x = [δ, δ̇] (N_X = 16).

Mesh (normal force F [N] in the tooth normal, split with the angle βs = βb by default or the
seed's β as an option, ``force_split``):

    λ  = y1 + rb1 θ1 − y2 − rb2 θ2                  relative displacement along the LOA [m]
    ξ  = λ + h tan βs (z1 − z2)                      mesh approach, transverse-LOA measure [m]
    F  = k(t) fh(ξ − e(t)) + c (ξ̇ − ė(t))            normal mesh force [N]
    Fy = cos βs F  (on gear 2, −Fy on gear 1),     Fz = h sin βs F  (on gear 2, −Fz on gear 1)

with h = +1 for a right-hand pinion, −1 for a left-hand one. The projections are the gradient of
the mesh potential V = ½ cos βs k (ξ − e)² (a conservative, symmetric coupling; the energy balance
of the tests relies on it). Where the seed writes the axial force as sin β k[z1 − z2 − λ tan β − e]
it is not the gradient of any potential and makes the axial force depend on the unloaded TE itself;
the form above is used instead. The normal-force normalisation follows the LTCA split
k = P/(δ − e) (physics notes §4): at rest F = P = T1 / (rb1 cos βs), the nominal normal load.

fh is the mesh dead-zone referenced to the drive flank: fh(u) = max(u, 0) + min(u + 2 bξ, 0)
(drive-flank contact for u > 0, free flight for −2bξ ≤ u ≤ 0, back-flank contact below), the
seed's backlash function shifted by its half width bξ so that the mesh deflection is zero at first
drive-flank contact and the dynamic TE compares directly with the LTCA loaded TE.

Mesh damping (``[dynamics] mesh_damping``, parameter P_GATE). ``"always"``: F = k fh(ξ − e) + c (ξ̇ − ė),
the damper acts at all times (the seed's and Kahraman & Singh's 1991 form), so while the flanks are
apart, or separating faster than the spring relaxes, F < 0: the tooth "pulls". ``"contact"``
(default): each flank is a unilateral Kelvin-Voigt contact, damped only while it touches and never
pulling,

    Fd = H(u) max(k u + c v, 0),   Fb = H(w) max(k w − c v, 0),   F = Fd − Fb,

with u = ξ − e, w = −u − 2bξ (back-flank penetration), v = ξ̇ − ė and H the Heaviside step; the
usual remedy of the sticking Kelvin-Voigt contact (e.g. Hunt & Crossley 1975, J. Appl. Mech.
42:440, whose force also vanishes with the penetration; Gilardi & Sharf 2002, Mech. Mach. Theory
37:1213). For the collocation H(u) is σ(u/ε) = ½(1 + tanh(u/2ε)) (the derivative of the
softplus below) and max(·, 0) the softplus of width k ε [N]. The friction χμ acts on the
drive-flank force Fn = Fd ("contact") or on F ("always", as before). Support springs have the symmetric
dead-zone f(u) = max(u − g, 0) + min(u + g, 0) of half clearance g. With ``eps`` > 0 each max/min
is the softplus of physics notes §7, ε·log(1 + e^(u/ε)) = max(u, 0) + ε·log1p(e^(−|u|/ε)).

Equations of motion (the seed's, with base radii, the friction terms χμ, χμ s1, χμ s2 of
:class:`gearopt.excitation.FrictionTerms` multiplying the normal force F, and the friction moments
signed so that friction dissipates, see below):

    m1 ẍ1 + c1x ẋ1 + k1x f(x1) =  χμ F          m2 ẍ2 + c2x ẋ2 + k2x f(x2) = −χμ F
    m1 ÿ1 + c1y ẏ1 + k1y f(y1) = −Fy            m2 ÿ2 + c2y ẏ2 + k2y f(y2) =  Fy
    m1 z̈1 + c1z ż1 + k1z f(z1) = −Fz            m2 z̈2 + c2z ż2 + k2z f(z2) =  Fz
    I1 θ̈1 + kt1 θ1 + ct1 θ̇1 = T1 − rb1 Fy − χμs1 F
    I2 θ̈2 + kt2 θ2 + ct2 θ̇2 = −T2 + rb2 Fy + χμs2 F

With kt1 = kt2 = 0 (default, the seed) the rotation (θ1, θ2) = (1/rb1, 1/rb2)·φ is a rigid-body
mode: it leaves λ and every force unchanged, so it is ignorable (see :attr:`DynamicModel.rigid_mode`).

Friction sign. χ is the seed's and :mod:`gearopt.friction`'s: −1 on the approach, +1 on the recess
(χ = sign(s − T1C) = sign(v1 − v2), v_i = ω_i s_i the rolling speeds). The friction force on the
pinion opposes its sliding relative to the gear, so its moment about the pinion axis is
−χ μ s1 F (on the approach the faster gear flank drags the pinion forward) and on the gear +χ μ s2 F;
then the friction power at the nominal speeds, −χμF(ω1 s1 − ω2 s2) = −μF|v1 − v2|, is a loss.
The seed prints the opposite moment signs (+s1χμF on the pinion, −s2χμF on the gear), which with
its own χ would make friction a source of power; the signs are corrected here. The friction force
χμF on x1 is the seed's, with x = y × z and z along the pinion's angular velocity.

Excitation values u (N_U = 6), evaluated outside the right-hand side (exact Fourier series):
u = [k (N/m), e (m), ė (m/s), χμ (-), χμ s1 (m), χμ s2 (m)] at indices U_K, U_E, U_EDOT, U_CHI_MU,
U_CHI_MU_S1, U_CHI_MU_S2.

Parameters p (N_P = 36), indices P_*:
[m1, I1, m2, I2, rb1, rb2, k1x, k1y, k1z, k2x, k2y, k2z, c1x, c1y, c1z, c2x, c2y, c2z,
 g1x, g1y, g1z, g2x, g2y, g2z (half clearances), kt1, kt2, ct1, ct2, c (mesh damping), bξ (half
 backlash), T1, T2, cos βs, h sin βs, h tan βs, gate (1 = mesh damping "contact", 0 = "always")].

``rhs``, ``mesh_force`` and ``relative_displacement`` accept numpy arrays (x of shape (16,) or
(16, n)) and CasADi SX/MX (column (16, 1) or matrix (16, n)) alike; ``eps=None`` is the exact
dead-zone (numpy only).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from gearopt.errors import InputError, SolverError
from gearopt.excitation import FrictionTerms, MeshExcitation

# ---------------------------------------------------------------------------------------------
# layout of the vectors
N_DOF = 8
N_X = 16
DOF_NAMES = ("x1", "y1", "z1", "theta1", "x2", "y2", "z2", "theta2")
DOF_UNITS = ("m", "m", "m", "rad", "m", "m", "m", "rad")
X1, Y1, Z1, TH1, X2, Y2, Z2, TH2 = range(8)

N_U = 6
U_K, U_E, U_EDOT, U_CHI_MU, U_CHI_MU_S1, U_CHI_MU_S2 = range(6)
U_NAMES = ("k", "e", "edot", "chi_mu", "chi_mu_s1", "chi_mu_s2")

P_M1, P_I1, P_M2, P_I2, P_RB1, P_RB2 = range(6)
P_KS = 6     # 6 support stiffnesses [k1x, k1y, k1z, k2x, k2y, k2z]
P_CS = 12    # 6 support dampings
P_GS = 18    # 6 half clearances
P_KT1, P_KT2, P_CT1, P_CT2 = 24, 25, 26, 27
P_CMESH, P_BHALF, P_T1, P_T2, P_COS, P_SIN, P_TAN = 28, 29, 30, 31, 32, 33, 34
P_GATE = 35  # mesh damping: 1 = "contact" (gated, unilateral), 0 = "always"
N_P = 36
MESH_DAMPING = {"contact": 1.0, "always": 0.0}

_TRANSLATIONS = (X1, Y1, Z1, X2, Y2, Z2)


# ---------------------------------------------------------------------------------------------
# backend: the same code for numpy and CasADi
_CASADI_TYPES: tuple = ()  # (SX, MX, DM), set on first use (CasADi imported lazily)


def _casadi_types() -> tuple:
    global _CASADI_TYPES
    if not _CASADI_TYPES:
        import casadi as ca

        _CASADI_TYPES = (ca.SX, ca.MX, ca.DM)
    return _CASADI_TYPES


def _is_casadi(*args) -> bool:
    types = _CASADI_TYPES or _casadi_types()
    for a in args:
        if isinstance(a, types):
            return True
    return False


class _Numpy:
    @staticmethod
    def row(a, i):
        return a[i]

    @staticmethod
    def stack(rows):
        return np.stack(np.broadcast_arrays(*rows))

    maximum = staticmethod(np.maximum)
    minimum = staticmethod(np.minimum)
    abs = staticmethod(np.abs)
    exp = staticmethod(np.exp)
    log1p = staticmethod(np.log1p)
    tanh = staticmethod(np.tanh)

    @staticmethod
    def where_pos(a):
        return np.where(np.asarray(a) > 0, 1.0, 0.0)


class _Casadi:
    @staticmethod
    def row(a, i):
        import casadi as ca

        if isinstance(a, (ca.SX, ca.MX, ca.DM)):
            return a[i, :]
        a = np.asarray(a)
        if a.ndim == 2:  # numpy values next to a CasADi matrix: keep them a row
            return ca.DM(a[i:i + 1, :])
        return a[i]

    @staticmethod
    def stack(rows):
        import casadi as ca

        return ca.vertcat(*rows)

    @staticmethod
    def maximum(a, b):
        import casadi as ca

        return ca.fmax(a, b)

    @staticmethod
    def minimum(a, b):
        import casadi as ca

        return ca.fmin(a, b)

    @staticmethod
    def abs(a):
        import casadi as ca

        return ca.fabs(a)

    @staticmethod
    def exp(a):
        import casadi as ca

        return ca.exp(a)

    @staticmethod
    def log1p(a):
        import casadi as ca

        return ca.log1p(a)

    @staticmethod
    def tanh(a):
        import casadi as ca

        return ca.tanh(a)

    @staticmethod
    def where_pos(a):
        import casadi as ca

        return ca.if_else(a > 0, 1.0, 0.0)


def _backend(*args):
    return _Casadi if _is_casadi(*args) else _Numpy


def _pos(B, u, eps):
    """max(u, 0), or its softplus ε·log(1 + e^(u/ε)) written stably (physics notes §7)."""
    if eps is None:
        return B.maximum(u, 0.0)
    return B.maximum(u, 0.0) + eps * B.log1p(B.exp(-B.abs(u) / eps))


def mesh_dead_zone(u, half_backlash, eps=None):
    """Drive-flank referenced backlash function fh(u) = max(u, 0) + min(u + 2bξ, 0) [m].

    ``u`` mesh deflection ξ − e [m]; ``half_backlash`` bξ [m] ≥ 0; ``eps`` smoothing width [m] or
    None (exact). The smooth form is softplus(u) − softplus(−u − 2bξ); for bξ = 0 both forms are
    exactly u (no backlash: the back flank closes at once).
    """
    B = _backend(u, half_backlash, eps)
    return _pos(B, u, eps) - _pos(B, -u - 2.0 * half_backlash, eps)


def support_dead_zone(u, half_clearance, eps=None):
    """Symmetric clearance function f(u) = max(u − g, 0) + min(u + g, 0) [m] (the seed's
    backlash function for the supports). ``u`` [m], ``half_clearance`` g [m] ≥ 0; exactly u for
    g = 0 in both the exact and the smooth form."""
    B = _backend(u, half_clearance, eps)
    return _pos(B, u - half_clearance, eps) - _pos(B, -u - half_clearance, eps)


def mesh_potential(u, half_backlash):
    """Φ(u) = ∫ fh du = ½ max(u, 0)² + ½ min(u + 2bξ, 0)² [m²] (exact dead-zone; for energy checks)."""
    u = np.asarray(u, dtype=float)
    return 0.5 * np.maximum(u, 0.0) ** 2 + 0.5 * np.minimum(u + 2.0 * half_backlash, 0.0) ** 2


def support_potential(u, half_clearance):
    """∫ f du = ½ max(u − g, 0)² + ½ min(u + g, 0)² [m²] (exact dead-zone)."""
    u = np.asarray(u, dtype=float)
    return 0.5 * np.maximum(u - half_clearance, 0.0) ** 2 + 0.5 * np.minimum(u + half_clearance, 0.0) ** 2


# ---------------------------------------------------------------------------------------------
# the right-hand side (one for every solver)
def relative_displacement(x, p):
    """λ = y1 + rb1 θ1 − y2 − rb2 θ2 [m], the seed's relative displacement along the LOA
    (the dynamic transmission error). ``x`` state (16,) / (16, n) or CasADi; ``p`` parameters."""
    B = _backend(x, p)
    r = B.row
    return r(x, Y1) + p[P_RB1] * r(x, TH1) - r(x, Y2) - p[P_RB2] * r(x, TH2)


def _step(B, u, eps):
    """Heaviside H(u) (exact, H(0) = 0), or its smooth twin σ(u/ε) = ½(1 + tanh(u/(2ε))), the
    derivative of the softplus of :func:`_pos` (the same smoothing as the dead-zone)."""
    if eps is None:
        return B.where_pos(u)
    return 0.5 * (1.0 + B.tanh(u / (2.0 * eps)))


def _mesh_terms(B, x, u, p, eps):
    """(F, ξ − e, Fn): the normal mesh force [N], the mesh deflection [m] and the normal force
    of the drive-flank contact that carries the friction [N] (module docstring, "Mesh damping")."""
    r = B.row
    lam = r(x, Y1) + p[P_RB1] * r(x, TH1) - r(x, Y2) - p[P_RB2] * r(x, TH2)
    dlam = r(x, 8 + Y1) + p[P_RB1] * r(x, 8 + TH1) - r(x, 8 + Y2) - p[P_RB2] * r(x, 8 + TH2)
    xi = lam + p[P_TAN] * (r(x, Z1) - r(x, Z2))
    dxi = dlam + p[P_TAN] * (r(x, 8 + Z1) - r(x, 8 + Z2))
    defl = xi - r(u, U_E)
    k, c, b2 = r(u, U_K), p[P_CMESH], 2.0 * p[P_BHALF]
    vel = dxi - r(u, U_EDOT)
    gate = p[P_GATE]
    numeric = not _is_symbolic(gate)
    if numeric and float(gate) == 0.0:  # "always": the seed's / Kahraman & Singh's damper
        F = k * mesh_dead_zone(defl, p[P_BHALF], eps) + c * vel
        return F, defl, F
    # "contact": unilateral Kelvin-Voigt contacts on the drive and on the back flank, each
    # damped only while its flank is in contact and never pulling (clamped at zero force)
    epsf = None if eps is None else k * eps  # the same smoothing width, as a force [N]
    back = -defl - b2
    Fd = _step(B, defl, eps) * _pos(B, k * defl + c * vel, epsf)
    Fb = _step(B, back, eps) * _pos(B, k * back - c * vel, epsf)
    Fc = Fd - Fb
    if numeric:
        return Fc, defl, Fd
    Fa = k * mesh_dead_zone(defl, p[P_BHALF], eps) + c * vel  # symbolic gate: blend (gate 0 or 1)
    return gate * Fc + (1.0 - gate) * Fa, defl, gate * Fd + (1.0 - gate) * Fa


def _is_symbolic(v) -> bool:
    return isinstance(v, (_CASADI_TYPES or _casadi_types())[:2])


def mesh_force(x, u, p, eps=None):
    """Normal dynamic mesh force F [N] (module docstring): k fh(ξ − e) + c (ξ̇ − ė) with
    ``mesh_damping = "always"``; the contact force of the drive flank minus that of the back flank
    with ``"contact"`` (≥ 0 while the drive flank carries the load, 0 in free flight)."""
    B = _backend(x, u, p, eps)
    return _mesh_terms(B, x, u, p, eps)[0]


def friction_normal_force(x, u, p, eps=None):
    """Normal force that carries the mesh friction χμFn [N]: the drive-flank contact force (≥ 0)
    with ``mesh_damping = "contact"``, the mesh force F with ``"always"`` (today's form)."""
    B = _backend(x, u, p, eps)
    return _mesh_terms(B, x, u, p, eps)[2]


def mesh_deflection(x, u, p):
    """ξ − e [m]: mesh approach minus the unloaded TE; < 0 means the drive flanks have separated."""
    B = _backend(x, u, p)
    return _mesh_terms(B, x, u, p, None if B is _Numpy else 1.0)[1]


def rhs(x, u, p, eps=None):
    """ẋ of the 8-DOF model (module docstring for the equations and the vector layouts).

    Parameters
    ----------
    x : numpy.ndarray (16,) or (16, n), or casadi SX/MX
        State [δ (m, rad), δ̇ (m/s, rad/s)].
    u : numpy.ndarray (N_U,) or (N_U, n), or casadi
        Excitation values [k (N/m), e (m), ė (m/s), χμ (-), χμ s1 (m), χμ s2 (m)].
    p : numpy.ndarray (N_P,) or casadi
        Parameters (SI, layout in the module docstring).
    eps : float or casadi, optional
        Smooth dead-zone width [m]; None = exact dead-zones (numpy arguments only).

    Returns
    -------
    ẋ with the shape of ``x`` (numpy) or a CasADi column/matrix (16, n).
    """
    B = _backend(x, u, p, eps)
    if eps is None and B is _Casadi:
        raise InputError("eps", None, "a positive smoothing width for CasADi arguments")
    r = B.row
    F, _, Fn = _mesh_terms(B, x, u, p, eps)
    Fy = p[P_COS] * F
    Fz = p[P_SIN] * F
    Ff = r(u, U_CHI_MU) * Fn
    ext = {X1: Ff, Y1: -Fy, Z1: -Fz, X2: -Ff, Y2: Fy, Z2: Fz}
    acc = [None] * 8
    for j, dof in enumerate(_TRANSLATIONS):
        mass = p[P_M1] if dof < 4 else p[P_M2]
        spring = p[P_KS + j] * support_dead_zone(r(x, dof), p[P_GS + j], eps)
        acc[dof] = (ext[dof] - p[P_CS + j] * r(x, 8 + dof) - spring) / mass
    acc[TH1] = (p[P_T1] - p[P_RB1] * Fy - r(u, U_CHI_MU_S1) * Fn
                - p[P_KT1] * r(x, TH1) - p[P_CT1] * r(x, 8 + TH1)) / p[P_I1]
    acc[TH2] = (-p[P_T2] + p[P_RB2] * Fy + r(u, U_CHI_MU_S2) * Fn
                - p[P_KT2] * r(x, TH2) - p[P_CT2] * r(x, 8 + TH2)) / p[P_I2]
    rows = [r(x, 8 + i) for i in range(8)] + acc
    return B.stack(rows)


def _slope(u):
    """Slope of max(u, 0): 1 for u > 0, 0 for u < 0 and ½ at the kink (the central difference
    there, so that max(u, 0) − max(−u, 0) = u has slope 1 everywhere)."""
    if np.ndim(u) == 0:  # the static Jacobian's scalars (the same values, without two np.where)
        return 1.0 if u > 0 else 0.0 if u < 0 else 0.5
    return np.where(u > 0, 1.0, np.where(u < 0, 0.0, 0.5))


def static_acceleration_jacobian(d, u, p) -> np.ndarray:
    """∂a/∂δ (8, 8): the exact Jacobian of the accelerations ``rhs(x, u, p)[8:]`` with respect to
    the displacements δ = ``d`` (8,) at zero velocities (δ̇ = 0) and ė = ``u[U_EDOT]`` = 0, exact
    dead-zones (eps None); ``u`` (N_U,) one excitation sample, ``p`` (N_P,) [units of rhs].

    The static forces are piecewise linear in δ, so this is the derivative of :func:`rhs`
    term by term (module docstring): the mesh deflection ξ − e has the gradient
    g = ∂(ξ − e)/∂δ (y1: 1, θ1: rb1, y2: −1, θ2: −rb2, z1: tan βb, z2: −tan βb); the mesh force
    F = k fh(ξ − e) ("always") or the drive- minus the back-flank contact force ("contact") has
    ∂F/∂δ = k [H(ξ − e) + H(−(ξ − e) − 2bξ)] g and the friction normal force ∂Fn/∂δ = ∂F/∂δ
    ("always") or k H(ξ − e) g ("contact"); each support spring k_s f(δ_j) has the slope
    k_s [H(δ_j − g_j) + H(−δ_j − g_j)]. H is :func:`_slope` (½ at a kink).
    """
    d = np.asarray(d, dtype=float)
    u = np.asarray(u, dtype=float)
    p = np.asarray(p, dtype=float)
    g = np.zeros(N_DOF)
    g[Y1], g[TH1], g[Y2], g[TH2] = 1.0, p[P_RB1], -1.0, -p[P_RB2]
    g[Z1], g[Z2] = p[P_TAN], -p[P_TAN]
    defl = g @ d - u[U_E]
    k = u[U_K]
    if float(p[P_GATE]) == 0.0:  # "always"
        dF = k * (_slope(defl) + _slope(-defl - 2.0 * p[P_BHALF])) * g
        dFn = dF
    else:  # "contact": Fd = H(defl) max(k defl, 0), Fb = H(back) max(k back, 0), back = −defl − 2bξ
        back = -defl - 2.0 * p[P_BHALF]
        dFn = k * _slope(defl) * g
        dF = dFn + k * _slope(back) * g
    A = np.zeros((N_DOF, N_DOF))
    force_dir = {X1: (0.0, 1.0), Y1: (-p[P_COS], 0.0), Z1: (-p[P_SIN], 0.0),
                 X2: (0.0, -1.0), Y2: (p[P_COS], 0.0), Z2: (p[P_SIN], 0.0)}
    for j, dof in enumerate(_TRANSLATIONS):
        mass = p[P_M1] if dof < 4 else p[P_M2]
        cf, cn = force_dir[dof]
        A[dof] = cf * dF + cn * u[U_CHI_MU] * dFn
        A[dof, dof] -= p[P_KS + j] * (_slope(d[dof] - p[P_GS + j]) + _slope(-d[dof] - p[P_GS + j]))
        A[dof] /= mass
    A[TH1] = -p[P_RB1] * p[P_COS] * dF - u[U_CHI_MU_S1] * dFn
    A[TH1, TH1] -= p[P_KT1]
    A[TH1] /= p[P_I1]
    A[TH2] = p[P_RB2] * p[P_COS] * dF + u[U_CHI_MU_S2] * dFn
    A[TH2, TH2] -= p[P_KT2]
    A[TH2] /= p[P_I2]
    return A


# ---------------------------------------------------------------------------------------------
# inertia of the blanks
def blank_inertia(pitch_diameter, face_width, bore_diameter, density):
    """Mass [kg] and polar moment of inertia [kg·m²] of a gear blank taken as a hollow cylinder of
    outer diameter the pitch diameter ``pitch_diameter`` [m], length ``face_width`` [m], bore
    ``bore_diameter`` [m] (0 for solid) and ``density`` [kg/m³]:
    m = ρ π (d² − d_b²) b / 4, I = m (d² + d_b²) / 8 (thick-walled cylinder about its axis)."""
    d = np.asarray(pitch_diameter, dtype=float)
    db = np.asarray(bore_diameter, dtype=float)
    m = density * math.pi * (d**2 - db**2) * face_width / 4.0
    return m, m * (d**2 + db**2) / 8.0


# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DynamicModel:
    """The 8-DOF model of one design at one speed: SI parameters and the mesh excitation.

    Attributes
    ----------
    p : numpy.ndarray (N_P,)
        Parameter vector of :func:`rhs`.
    excitation : MeshExcitation
        k(t) [N/m], e(t) [m] as Fourier series over :attr:`period` [s].
    input_speed : float
        ω1 [rad/s].
    teeth : tuple[int, int]
        z1, z2.
    static_load : float
        Nominal normal load at rest, T1 / (rb1 cos βs) [N] (= P of the operating point for βb).
    smoothing : float
        ε of the smooth dead-zone [m] (for the collocation solver).
    force_split : str
        "base_helix" or "helix".
    hand_sign : int
        h = +1 (right-hand pinion) or −1.
    roll_A, roll_E, line_of_action_length, transverse_base_pitch : float
        Plane-of-action geometry [m] (for the friction arms).
    settings : dict
        Integration settings from the input ([dynamics] integrator, tolerances, ...).
    backlash_source : str
        Where the backlash 2bξ came from: "input" ([dynamics] backlash_um), "geometry"
        (:func:`gearopt.dynamics.backlash.dynamics_backlash`) or the fallback default.
    """

    p: np.ndarray = field(repr=False)
    excitation: MeshExcitation = field(repr=False)
    input_speed: float
    teeth: tuple
    static_load: float
    smoothing: float
    force_split: str = "base_helix"
    hand_sign: int = 1
    roll_A: float = 0.0
    roll_E: float = 0.0
    line_of_action_length: float = 0.0
    transverse_base_pitch: float = 0.0
    settings: dict = field(default_factory=dict, repr=False, compare=False)
    backlash_source: str = "input"

    # -- basic figures
    @property
    def period(self) -> float:
        """Excitation period T [s]."""
        return self.excitation.period

    @property
    def mesh_period(self) -> float:
        """2π / (z1 ω1) [s]."""
        return 2.0 * math.pi / (self.teeth[0] * self.input_speed)

    @property
    def mesh_frequency(self) -> float:
        return 1.0 / self.mesh_period

    @property
    def mesh_damping(self) -> str:
        """"contact" (gated, unilateral mesh damper) or "always" (module docstring)."""
        return "contact" if self.p[P_GATE] == MESH_DAMPING["contact"] else "always"

    @property
    def backlash(self) -> float:
        """Total backlash along the transverse line of action 2bξ [m]."""
        return 2.0 * float(self.p[P_BHALF])

    @property
    def masses(self) -> np.ndarray:
        """Diagonal of the mass matrix [m1, m1, m1, I1, m2, m2, m2, I2] [kg, kg·m²]."""
        p = self.p
        return np.array([p[P_M1]] * 3 + [p[P_I1]] + [p[P_M2]] * 3 + [p[P_I2]])

    @property
    def equivalent_mass(self) -> float:
        """me = I1 I2 / (I1 rb2² + I2 rb1²) [kg] (physics notes §6)."""
        p = self.p
        return p[P_I1] * p[P_I2] / (p[P_I1] * p[P_RB2] ** 2 + p[P_I2] * p[P_RB1] ** 2)

    @property
    def mean_stiffness(self) -> float:
        return float(self.excitation.stiffness.mean)

    @property
    def torsionally_free(self) -> bool:
        return self.p[P_KT1] == 0.0 and self.p[P_KT2] == 0.0

    @property
    def rigid_mode(self) -> np.ndarray | None:
        """The rigid-body rotation δ = [0,0,0,1/rb1, 0,0,0,1/rb2] (per metre along the LOA) when
        both shafts are free in torsion, else None. It leaves λ and every force unchanged."""
        if not self.torsionally_free:
            return None
        v = np.zeros(N_DOF)
        v[TH1], v[TH2] = 1.0 / self.p[P_RB1], 1.0 / self.p[P_RB2]
        return v

    def remove_rigid_motion(self, state) -> np.ndarray:
        """The state (16, n) with its rigid-body rotation (displacement and velocity components
        along :attr:`rigid_mode`, M-orthogonal projection) removed; unchanged if restrained."""
        x = np.array(state, dtype=float, copy=True)
        v = self.rigid_mode
        if v is None:
            return x
        mv = self.masses * v
        den = mv @ v
        for off in (0, 8):
            blk = x[off:off + 8]
            a = np.tensordot(mv, blk, axes=(0, 0)) / den
            x[off:off + 8] = blk - np.multiply.outer(v, a)
        return x

    def params(self) -> np.ndarray:
        """The parameter vector (N_P,) of :func:`rhs` (a copy)."""
        return np.array(self.p, dtype=float)

    # -- excitation
    def excitation_values(self, t, friction: FrictionTerms | None = None) -> np.ndarray:
        """u (N_U, n) at times ``t`` [s]: k, e, ė from the Fourier series (exact derivative) and the
        friction terms interpolated from ``friction`` (zero if None)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        ex = self.excitation
        u = np.zeros((N_U, t.size))
        # k, e, ė at the same times are asked for again and again (the collocation points and the
        # friction samples of every friction iteration): kept per model for a few time grids
        cache = self.__dict__.get("_mesh_values")
        if cache is None:
            cache = {}
            object.__setattr__(self, "_mesh_values", cache)  # not a field: replace() starts afresh
        key = t.tobytes() if t.size <= 4096 else None
        kee = cache.get(key) if key is not None else None
        if kee is None:
            from gearopt.spectrum import evaluate_series  # k and e share their trigonometric matrices

            kee = np.stack(evaluate_series([(ex.stiffness, 0), (ex.transmission_error, 0),
                                            (ex.transmission_error, 1)], t))
            if key is not None and len(cache) < 8:
                kee.setflags(write=False)
                cache[key] = kee
        u[[U_K, U_E, U_EDOT]] = kee
        if friction is not None:
            self.check_friction(friction)
            u[U_CHI_MU], u[U_CHI_MU_S1], u[U_CHI_MU_S2] = friction(t)
        return u

    def check_friction(self, friction: FrictionTerms) -> None:
        if not math.isclose(friction.period, self.period, rel_tol=1e-9):
            raise InputError("friction.period", friction.period, f"the model's period {self.period:.6g} s",
                             unit="s", reason="friction terms computed at another speed")

    # -- derived models
    def at_speed(self, input_speed: float) -> "DynamicModel":
        """The same design at pinion speed ``input_speed`` [rad/s]: the excitation keeps its shape
        over a period scaled by ω_old/ω_new; torques, stiffness and damping are unchanged."""
        w = float(input_speed)
        if not (w > 0 and math.isfinite(w)):
            raise InputError("input_speed", w, "a positive speed", unit="rad/s")
        period = self.period * self.input_speed / w
        return replace(self, excitation=self.excitation.at_period(period), input_speed=w)

    def at_speed_rpm(self, speed_rpm: float) -> "DynamicModel":
        """:meth:`at_speed` with the pinion speed in rpm (the input file's unit); InputError outside
        1..100 000 rpm (a unit slip: rad/s or Hz given as rpm)."""
        from gearopt.dynamics.plots_nvh import check_speeds_rpm

        n = float(check_speeds_rpm(speed_rpm, "speed_rpm")[0])
        return self.at_speed(n * math.pi / 30.0)

    def with_params(self, **changes) -> "DynamicModel":
        """A copy with entries of p replaced, by index name without the ``P_`` (e.g. ``T1=0.5``);
        the new vector is checked by :func:`check_params`."""
        p = self.params()
        g = globals()
        for k, v in changes.items():
            name = "P_" + k.upper()
            if name not in g or not isinstance(g[name], int):
                raise InputError(k, v, "a parameter name of gearopt.dynamics.model (P_* without the prefix)")
            p[g[name]] = float(v)
        check_params(p)
        return replace(self, p=p)

    # -- static deflection
    def static_state(self, t: float | None = None, friction: FrictionTerms | None = None,
                     *, tol: float = 1e-10, max_iter: int = 50, jacobian: str = "exact") -> np.ndarray:
        """Static equilibrium state (16,) (velocities zero) under the torques, with k and e at their
        mean (``t`` None) or at time ``t`` [s], ė = 0 and the friction terms at t (or their mean).

        Newton iteration on the exact (piecewise linear) forces. For a torsionally free model the
        rigid-body coordinate is set to zero and any net torque on the rigid-body mode (friction)
        is left out, since it only accelerates that mode. ``jacobian``: "exact" (the analytic
        Jacobian of the piecewise linear static forces, :func:`static_acceleration_jacobian`) or
        "fd" (central finite differences, the cross-check; the same Newton steps to rounding,
        since central differences of a linear piece are exact).
        """
        if jacobian not in ("exact", "fd"):
            raise InputError("jacobian", jacobian, "'exact' or 'fd'")
        if t is None and friction is None:  # the mean static state: asked for by the linear analysis
            # (modes, the regime guard) and the harmonic guess of the same model; kept per model
            key = (float(tol), int(max_iter), jacobian)
            kept = self.__dict__.get("_static_states")
            if kept is None:
                kept = {}
                object.__setattr__(self, "_static_states", kept)  # not a field: replace() starts afresh
            if key not in kept:
                kept[key] = self._static_state(None, None, tol, max_iter, jacobian)
            return kept[key].copy()
        return self._static_state(t, friction, tol, max_iter, jacobian)

    def _static_state(self, t, friction, tol, max_iter, jacobian) -> np.ndarray:
        p = self.p
        if t is None:
            u = np.zeros(N_U)
            u[U_K] = self.excitation.stiffness.mean
            u[U_E] = self.excitation.transmission_error.mean
            if friction is not None:
                self.check_friction(friction)
                u[U_CHI_MU] = np.mean(friction.chi_mu)
                u[U_CHI_MU_S1] = np.mean(friction.chi_mu_s1)
                u[U_CHI_MU_S2] = np.mean(friction.chi_mu_s2)
        else:
            u = self.excitation_values([t], friction)[:, 0]
            u[U_EDOT] = 0.0
        mass = self.masses
        v = self.rigid_mode
        # normalise forces by the static load and moments by load × base radius
        fnorm = self.static_load * np.where(np.array(DOF_UNITS) == "rad", p[P_RB1], 1.0)
        fnorm[TH2] = self.static_load * p[P_RB2]

        def residual(d):
            a = rhs(np.concatenate([d, np.zeros(8)]), u, p)[8:]
            f = mass * a  # generalised forces [N, N·m]
            if v is not None:
                mv = mass * v
                f = f - mv * (v @ f) / (v @ mv)
            f = f / fnorm
            if v is None:
                return f
            return np.concatenate([f, [(mv @ d) / (v @ mv) * u[U_K] / self.static_load]])

        # the residual is T·a(d) (+ a rigid-mode row): its Jacobian is T·∂a/∂d (+ that row)
        T = np.diag(mass / fnorm)
        if v is not None:
            mv = mass * v
            T = (np.eye(N_DOF) - np.outer(mv, v) / (v @ mv)) * mass
            T = T / fnorm[:, None]
            rigid_row = mv / (v @ mv) * u[U_K] / self.static_load

        def jac_exact(d, r0):
            J = T @ static_acceleration_jacobian(d, u, p)
            return J if v is None else np.vstack([J, rigid_row])

        # initial guess: drive flanks in contact, supports loaded (beyond their clearance) by the
        # static normal force, so that Newton starts on the right linear piece
        d = np.zeros(N_DOF)
        P0 = self.static_load
        defl0 = P0 / u[U_K]
        for j, dof in enumerate(_TRANSLATIONS):
            sgn = {Y1: -p[P_COS], Z1: -p[P_SIN], Y2: p[P_COS], Z2: p[P_SIN]}.get(dof, 0.0)
            if sgn != 0.0:
                d[dof] = np.sign(sgn) * p[P_GS + j] + sgn * P0 / p[P_KS + j]
        lam_needed = u[U_E] + defl0 - p[P_TAN] * (d[Z1] - d[Z2])
        d[TH1] = (lam_needed - d[Y1] + d[Y2]) / p[P_RB1]
        scale = np.where(np.array(DOF_UNITS) == "rad", 1.0 / p[P_RB1], 1.0) * max(defl0, 1e-12)
        res = np.inf
        r0 = residual(d)
        for _ in range(max_iter):
            res = float(np.max(np.abs(r0)))
            if res <= tol:
                return np.concatenate([d, np.zeros(8)])
            if jacobian == "exact":
                J = jac_exact(d, r0)
            else:
                J = np.empty((r0.size, N_DOF))
                for j in range(N_DOF):
                    hj = 1e-4 * scale[j]
                    dp = d.copy()
                    dp[j] += hj
                    dm = d.copy()
                    dm[j] -= hj
                    J[:, j] = (residual(dp) - residual(dm)) / (2 * hj)
            step = np.linalg.lstsq(J, -r0, rcond=None)[0]
            # backtracking on the residual norm (the forces are only piecewise linear)
            a = 1.0
            while True:
                r1 = residual(d + a * step)
                if np.linalg.norm(r1) < np.linalg.norm(r0) or a < 1e-6:
                    break
                a *= 0.5
            d = d + a * step
            r0 = r1
        raise SolverError("Newton (numpy)", "static deflection of the 8-DOF model", "not converged",
                          f"relative force residual {res:.3g} after {max_iter} iterations")


# the parameter checks, the builder from the input and the constant-μ friction terms live in
# gearopt.dynamics.build (this module stays the equations and the model type); re-exported here
from gearopt.dynamics.build import build_model, check_params, constant_friction  # noqa: E402,F401
