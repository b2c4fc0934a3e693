"""Flexibility (compliance) matrix F of the potential contact points of an LTCA position.

The model is built in layers, each a pure vectorised function of arrays:

1. **Tooth compliance of a thin transverse slice** (per unit face width, along the transverse line
   of action), for a load at roll distance ``s`` from the gear's base-circle tangency point:
   bending, shear and axial compression by the potential-energy method of Yang & Lin (1987,
   J. Mech. Trans. Autom. Des. 109:189) in the form of Tian (2004, M.Sc. thesis, Univ. of Alberta)
   and Chaari, Fakhfakh & Haddar (2009, Eur. J. Mech. A 28:461), integrated over the *generated*
   tooth (trochoid fillet + involute, :mod:`gearopt.toothform`) as Ma et al. (2014) do,
   :func:`tooth_slice_compliance`; plus the fillet/foundation (gear body) compliance of Sainsot,
   Velex & Duverger (2004, J. Mech. Des. 126:748) with θf of the generated fillet,
   :func:`fillet_foundation_compliance` (both in :mod:`gearopt.ltca.slice_compliance`). Plane
   strain by default (:func:`tooth_compliance`).
2. **Local Hertzian approach of a line contact** by Weber (1949; Weber & Banaschek 1953),
   :func:`weber_hertz_compliance`. It is nonlinear (logarithmic) in the line load; see
   :class:`FlexibilityModel` for how it enters the QP.
3. **Coupling along the face width**: each tooth is a Pasternak foundation along the face (Winkler
   springs = the slice compliances, coupled by a shear layer with decay length λ, free ends), so a
   point load at one end deflects the whole tooth with an exp(−|Δw|/λ) influence, in the spirit of
   the exponential influence of Ajmi & Velex (2005, Mech. Mach. Theory 40:173). The chain of each
   tooth runs over the whole face, also where an inclined contact line has left that tooth over its
   tip: the tooth is there at those face positions (the line passes above its tip edge), and its
   slice is taken at the nearest point of the active flank, the tip (:func:`structural_compliance`
   clips the roll distance into the zone of action). Checked against the 3-D FE referee
   (:mod:`gearopt.fe`) on the seed pair, mn 4 23/67 and mn 8 17/103 by the stiffness of each tooth
   pair's contact line under a uniform approach (1ᵀB⁻¹1 of its block, 24 positions × 20 points):
   slice/FE 0.97–1.23 on the short lines at the tooth corners (1–5 points) and 0.96–1.08 on the
   others (λ = 2ha*·mn). The model of issues 11–12 cut the chain there instead (:func:`tooth_material`,
   ``FlexibilityModel.tip_cut``): the short lines then read 0.33–0.70 of the FE, and that model
   (with the nearest neighbours' body coupling for all teeth) had a loaded TE p-p +16 / +26 / +38 %
   off the FE's with teeth ±2 coupled, against −0.9 / +3.0 / −5.8 % now
   (``studies/fe_calibration.py`` prints both). The block of one
   tooth pair is F = K1⁻¹ + K2⁻¹ + H, with Ki the (SPD, tridiagonal) stiffness matrix of tooth i and
   H the diagonal Hertz compliance, so F is symmetric positive definite, and a uniform line load
   gives exactly the thin-slice deflection (the coupling only redistributes non-uniform loads).

Two stiffness models (``model=``):

- ``"potential_energy"`` (default): layers 1 + 2 + 3.
- ``"iso6336"``: a coarse constant stiffness per unit face width, cγα/(εα cos²βb) in the normal
  direction (ISO 6336-1 method B, with its light-load factor evaluated at the line load being
  solved; ISO's cγα is transverse, :mod:`gearopt.iso6336`), so that the mean mesh stiffness of an
  unmodified pair equals cγα·b in ISO's transverse convention (cγα·b/cos²βb normal); no face coupling by default (with coupling the
  parts of a helical tooth outside the zone of action stiffen the loaded part and the mean rises
  above cγα·b), no separate Hertz term.

Units: SI throughout. A "slice compliance per unit face width" c [m²/N] is the deflection [m] per
line load [N/m]. Normal-direction compliances (along the flank normal, where the LTCA separations
and loads live) follow from the transverse ones by c_n = c_t cos²βb (force and deflection each
project with cos βb onto the transverse line of action).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gearopt.errors import InputError
from gearopt.ltca.helical_terms import HelicalTerms, corner_factor  # noqa: F401
from gearopt.ltca.hertz import hertz_half_width, hertz_pressure, reduced_modulus, weber_hertz_compliance  # noqa: F401
from gearopt.ltca.slice_compliance import (SAINSOT_COEFFICIENTS, SAINSOT_HFI_RANGE, SliceTables,  # noqa: F401
                                           cantilever_compliance, point_compliance,
                                           sainsot_foundation_compliance, slice_tables)
from gearopt.toothform import load_point, tooth_form

MODELS = ("potential_energy", "iso6336")
HERTZ_MODES = ("linearised", "iterated")

#: the largest helix angle [deg] of the slice model's FE calibration pairs (seed 16.43°, mn 8 17/103
#: 15.8°, mn 4 23/67 12°, spur D: studies/fe_calibration.py). It is no longer a validity bound: on
#: issue 23's 28 pre-registered hold-out pairs (studies/fe_acceptance_table.txt P01–P15,
#: studies/fe_fresh_table.txt Q01–Q13) the slice model is within the limits on 1 (P03, β 12°) and
#: :func:`stiffness_range_message` warns at every helix angle, with the errors of the pair's band.
VALIDATED_HELIX_DEG = 16.5

#: the slice model's errors against the 3-D FE referee on the 28 hold-out pairs (model − FE, % of the
#: FE; P01–P15 on FE cache format 7, Q01–Q13), by helix-angle band: (upper β of the band [deg],
#: pairs, mean k, KHβ under a misalignment, k p-p, loaded TE p-p (lo, hi))
HOLDOUT_ERRORS = ((15.0, 10, (-9.1, 0.8), (-5.0, 11.1), (-9.9, 1.5), (-10.2, 16.6)),
                  (35.0, 18, (-11.8, 22.1), (2.5, 37.8), (-63.8, 110.8), (-54.0, 64.6)))


#: the helical terms of the default model
DEFAULT_TERMS = HelicalTerms()


class StiffnessRangeWarning(UserWarning):
    """The slice model (``[ltca] model = "potential_energy"``, the default until issue 23) used:
    it is not validated against the 3-D FE referee at any helix angle (:data:`HOLDOUT_ERRORS`);
    shown once per run by the CLI and counted in the study report's validity section."""


def stiffness_range_message(geom, model: str) -> str | None:
    """The :class:`StiffnessRangeWarning` text for ``model`` on the pair ``geom``: the slice model's
    measured errors in the pair's helix-angle band (:data:`HOLDOUT_ERRORS`); None for the FE and
    ISO models."""
    if model != "potential_energy":
        return None
    beta = abs(math.degrees(geom.helix_angle))
    i = 0 if beta <= HOLDOUT_ERRORS[0][0] + 0.5 else 1  # the lower band's pairs reach 15°, the upper's start at 17°
    top, n, k, khb, kpp, te = HOLDOUT_ERRORS[i]
    band = f"0-{top:g}" if i == 0 else f"{HOLDOUT_ERRORS[0][0]:g}-{top:g}"

    def r(v):
        return f"{v[0]:+.0f} to {v[1]:+.0f} %"

    return (f"[ltca] model = 'potential_energy' (the slice model) at a helix angle of {beta:.4g} deg: against the "
            f"3-D FE referee it is within 5 % in mean mesh stiffness and KHβ and 10 % in k p-p and loaded TE p-p on "
            f"1 of 28 hold-out pairs; on the {n} at {band} deg it is off by {r(k)} in mean mesh stiffness, {r(khb)} "
            f"in KHβ under a misalignment, {r(kpp)} in k p-p and {r(te)} in loaded TE p-p "
            "(studies/fe_acceptance_table.txt, studies/fe_fresh_table.txt): the default model, model = 'fe', is "
            "within those limits on all of them")

# ----------------------------------------------------------------------------------------------
# tooth section of one gear


@dataclass(frozen=True)
class ToothSection:
    """Transverse tooth section of one gear, SI: its generated form and section integrals.

    Attributes
    ----------
    base_radius, root_radius, tip_radius : [m]
    half_angle_base : α2, half angle of the tooth on the base circle [rad]:
        α2 = (π/2 + 2 x tan αn)/z + inv αt (ISO 21771 tooth thickness on the base circle).
    root_half_angle : θf, half angle of the tooth on the root circle where the generated trochoid
        fillet leaves it [rad] (Sainsot's θf; :mod:`gearopt.toothform`).
    hfi : rf / rint, with rint the bore radius (Sainsot's body parameter) [-].
    youngs_modulus [Pa], poisson_ratio [-].
    tables : the section integrals of the generated tooth (:class:`~gearopt.ltca.slice_compliance.SliceTables`).
    """

    base_radius: float
    root_radius: float
    tip_radius: float
    half_angle_base: float
    root_half_angle: float
    hfi: float
    youngs_modulus: float
    poisson_ratio: float
    tables: SliceTables


def tooth_sections(geom, materials, bore_diameters=(None, None)) -> tuple[ToothSection, ToothSection]:
    """The :class:`ToothSection` of the pinion and the gear, on their generated forms
    (:func:`gearopt.toothform.tooth_form`, the pair's basic rack with ``root_radius_coefficient``).

    ``materials``: (pinion, gear) objects with ``youngs_modulus`` [Pa] and ``poisson_ratio``.
    ``bore_diameters`` [m], clipped into Sainsot's range (hfi = rf/ri 1.4–7); None: ri = 0.3 rf
    (hfi = 3.33, the reference proportion of the slice-compliance tests). A design's bores, given
    or by the default rule, are :func:`gearopt.blank.pair_bores` (:func:`flexibility_model`).
    """
    out = []
    for i in range(2):
        form = tooth_form(geom, i, n_fillet=200, n_involute=200)
        rf = form.root_radius
        bore = bore_diameters[i]
        rint = (bore / 2) if bore is not None else 0.3 * rf
        hfi = float(np.clip(rf / rint, *SAINSOT_HFI_RANGE))
        m = materials[i]
        out.append(ToothSection(form.base_radius, rf, form.tip_radius, form.half_angle_base, form.root_half_angle,
                                hfi, float(m.youngs_modulus), float(m.poisson_ratio), slice_tables(form)))
    return out[0], out[1]


# ----------------------------------------------------------------------------------------------
# layer 1: slice compliances


def tooth_slice_compliance(sec: ToothSection, roll):
    """Bending + shear + axial-compression compliance of a thin transverse slice of the generated
    tooth (fillet + involute) for a load along the line of action at roll distance ``roll`` [m]
    from the base tangency point (array of any shape); returns (c_b, c_s, c_a) [m²/N], per unit
    face width, along the load, plane stress E
    (:func:`gearopt.ltca.slice_compliance.cantilever_compliance`)."""
    return cantilever_compliance(sec.tables, sec.base_radius, sec.half_angle_base, roll,
                                 sec.youngs_modulus, sec.poisson_ratio)


def fillet_foundation_compliance(sec: ToothSection, roll):
    """Sainsot foundation (gear body) compliance per unit face width [m²/N], plane stress E, with
    θf of the generated fillet (:func:`gearopt.ltca.slice_compliance.sainsot_foundation_compliance`)."""
    return sainsot_foundation_compliance(sec.root_radius, sec.root_half_angle, sec.hfi, sec.base_radius,
                                         sec.half_angle_base, np.asarray(roll, dtype=float), sec.youngs_modulus)


def tooth_compliance(sec: ToothSection, roll, plane_strain: bool = True):
    """Total slice compliance of one tooth per unit face width along the transverse line of
    action [m²/N]: bending + shear + compression + fillet foundation.

    With ``plane_strain`` (the default; wide faces, b several times the tooth thickness, as in
    Cornell 1981 and Tian 2004 §3.3, and the plane-strain FE referee :mod:`gearopt.fe.tooth2d`)
    E is replaced by E/(1 − ν²) in the bending, compression and foundation terms; the shear term
    keeps G. Plane stress (``False``) is 1/(1 − ν²) = 1.099 times more compliant in those terms."""
    # the terms of tooth_slice_compliance and fillet_foundation_compliance in one pass (their load
    # point computed once), the same operations: equal bit for bit (tests/test_design_structure.py)
    return point_compliance(sec.tables, sec.base_radius, sec.half_angle_base, roll, sec.youngs_modulus,
                            sec.poisson_ratio, sec.root_radius, sec.root_half_angle, sec.hfi, plane_strain)[0]


def half_thickness(sec: ToothSection, roll):
    """Half tooth thickness at the load point, transverse [m]."""
    return load_point(sec.base_radius, sec.half_angle_base, np.asarray(roll, dtype=float))[1]


# ----------------------------------------------------------------------------------------------
# layer 2: Hertz


# reduced_modulus, hertz_half_width, hertz_pressure, weber_hertz_compliance: gearopt.ltca.hertz


# ----------------------------------------------------------------------------------------------
# layer 3: coupling along the face


def pasternak_stiffness(slice_compliance, dw: float, coupling_length: float, link_weight=None,
                        material=None, local: bool = False):
    """Tridiagonal stiffness matrices of teeth modelled as Pasternak foundations along the face.

    ``slice_compliance`` (..., n) [m²/N]: thin-slice compliance per unit face width at each of n
    equally spaced points (spacing ``dw`` [m]); ``coupling_length`` λ [m]. Discretised energy
    Π = Σ ½ kᵢ uᵢ² Δw + Σ ½ aᵢ G (uᵢ₊₁ − uᵢ)²/Δw with kᵢ = 1/cᵢ and G = λ² k̄ (k̄ the mean of kᵢ
    along the tooth), free (Neumann) ends: a point load decays as exp(−|Δw|/λ) along the face and a
    uniform load q gives u = c·q exactly. ``link_weight`` (..., n−1) in [0, 1], optional (default
    1): weights of the shear links between neighbouring points; 0 cuts the layer (a free end where
    the line leaves the tooth past its tip, :func:`tooth_material`). ``material`` (..., n) bool,
    optional: the points where the tooth is; k̄ is then the mean over those only. Returns
    (diag (..., n), off (..., n−1)) [N/m] of K (point forces = K · point deflections); K is SPD
    and an M-matrix, so K⁻¹ is entrywise ≥ 0.
    """
    c = np.asarray(slice_compliance, dtype=float)
    n = c.shape[-1]
    k = 1.0 / c
    diag = k * dw
    off = np.zeros(c.shape[:-1] + (max(n - 1, 0),))
    if local and coupling_length > 0 and n > 1:  # G of each link from its two points: λ² √(k_i k_i+1)
        gl = coupling_length**2 * np.sqrt(k[..., 1:] * k[..., :-1]) / dw
        diag = diag.copy()
        diag[..., 1:] += gl
        diag[..., :-1] += gl
        return diag, -gl
    if coupling_length > 0 and n > 1:
        if material is None:
            kbar = k.mean(axis=-1)
        else:
            mat = np.broadcast_to(np.asarray(material, dtype=bool), k.shape)
            kbar = np.where(mat, k, 0.0).sum(axis=-1) / np.maximum(mat.sum(axis=-1), 1)
        g = (coupling_length**2 * kbar / dw)[..., None]  # G/Δw
        a = np.ones(off.shape) if link_weight is None else np.broadcast_to(link_weight, off.shape)
        gl = g * a
        deg = np.zeros(c.shape)
        deg[..., 1:] += gl
        deg[..., :-1] += gl
        diag = diag + deg
        off = off - gl
    return diag, off


def tridiagonal_matrix(diag, off):
    """Dense (..., n, n) matrix from its diagonal (..., n) and off-diagonal (..., n−1)."""
    n = diag.shape[-1]
    K = np.zeros(diag.shape + (n,))
    i = np.arange(n)
    K[..., i, i] = diag
    K[..., i[:-1], i[1:]] = off
    K[..., i[1:], i[:-1]] = off
    return K


def tridiagonal_cholesky(diag, off):
    """Bidiagonal Cholesky factor K = L Lᵀ of SPD tridiagonal matrices (batched over leading
    axes): returns (l (..., n) the diagonal of L, m (..., n−1) its subdiagonal)."""
    n = diag.shape[-1]
    ld = np.empty_like(diag)
    lo = np.empty_like(off)
    ld[..., 0] = np.sqrt(diag[..., 0])
    for i in range(n - 1):
        lo[..., i] = off[..., i] / ld[..., i]
        ld[..., i + 1] = np.sqrt(diag[..., i + 1] - lo[..., i] ** 2)
    return ld, lo


def pasternak_compliance(slice_compliance, dw: float, coupling_length: float):
    """F = K⁻¹ (..., n, n) [m/N] of :func:`pasternak_stiffness` (point forces -> deflections)."""
    return np.linalg.inv(tridiagonal_matrix(*pasternak_stiffness(slice_compliance, dw, coupling_length)))


# ----------------------------------------------------------------------------------------------
# the model of a design


@dataclass(frozen=True)
class FlexibilityModel:
    """Everything per design that the flexibility matrix needs.

    Parameters
    ----------
    model : "potential_energy" or "iso6336" (module docstring).
    hertz : how the nonlinear Weber contact compliance enters the (linear-complementarity) QP:
        ``"linearised"`` (default): the secant compliance at the expected mean line load
        w0 = P / (mean contact-line length), the same at every point; one QP per position.
        ``"iterated"``: fixed-point iteration per position: solve, update each point's secant
        compliance with its own line load (floored at 0.1 w0 so unloaded points stay finite),
        re-solve, until the loaded TE changes by less than 1e-4 relative (at most 8 QPs).
        Ignored by the ``"iso6336"`` model.
    body : the :class:`gearopt.ltca.body_coupling.BodyCoupling` of the teeth through the gear
        bodies (``"potential_energy"``, ``[ltca] body_coupling = true``, the default), or None
        (independent tooth pairs: F is block diagonal over the pairs).
    coupling_length : λ of the face coupling [m]; None -> ``[ltca] face_coupling_length_mm`` of the
        input if given, else for "potential_energy" the working depth 2ha*·mn, for "iso6336" 0
        (ISO's uncoupled constant stiffness). Its scale comes from the deflection profile of a
        cantilever plate under a point load at its free edge (it falls to ~½ at one plate length
        from the load); the value was fitted to the 3-D FE (:mod:`gearopt.fe`) on KHβ under a
        misalignment of the mn 4, 23/67 pair (λ/mn 1.5 … 3 scanned: best 2.0) and checked on the seed
        pair and mn 8 17/103, which it was not fitted to (KHβ +1.1 % and +1.2 % of the FE's;
        ``studies/fe_calibration.py``); 2ha*·mn is 2.0 mn on all three (ha* = 1; other ha* are
        not checked). The rule before issue 12 was the whole tooth depth (2ha* + c*)·mn.
        0 -> uncoupled thin slices.
    tip_cut : cut the face coupling of a tooth where a contact line leaves it over its tip
        (:func:`tooth_material`; the model of issues 11–12, kept for the comparison with the FE in
        ``studies/fe_calibration.py``). False (default): the chain runs over the whole face (module
        docstring, layer 3).
    """

    geom: object
    sections: tuple
    model: str = "potential_energy"
    hertz: str = "linearised"
    coupling_length: float = 0.0
    iso_line_stiffness: float = 0.0  # [N/m²], iso6336 model only
    body: object = None  # BodyCoupling (gearopt.ltca.body_coupling) of the potential_energy model, None = uncoupled
    tip_cut: bool = False
    bores: tuple = ()  # (pinion, gear) gearopt.blank.Bore: given, or the default shaft seat
    terms: HelicalTerms = HelicalTerms()
    normal: tuple = ()  # (pinion, gear) gearopt.ltca.normal_section.NormalSection with terms.section "normal"

    @property
    def e_star(self) -> float:
        s1, s2 = self.sections
        return reduced_modulus(s1.youngs_modulus, s1.poisson_ratio, s2.youngs_modulus, s2.poisson_ratio)


def flexibility_model(inp, geom, op=None, *, model: str = "potential_energy", hertz: str = "linearised",
                      coupling_length: float | None = None, load: float | None = None,
                      body_coupling: bool | None = None) -> FlexibilityModel:
    """Build the :class:`FlexibilityModel` of a design (``op`` and ``load`` [N] only matter for the
    ``"iso6336"`` model's light-load factor). ``body_coupling`` None: the input's ``[ltca]
    body_coupling`` (default true); only the ``"potential_energy"`` model has it."""
    if model not in MODELS:
        raise InputError("model", model, "one of " + ", ".join(repr(m) for m in MODELS))
    if hertz not in HERTZ_MODES:
        raise InputError("hertz", hertz, "one of " + ", ".join(repr(m) for m in HERTZ_MODES))
    from gearopt.blank import pair_bores

    mats = (inp.pinion.material, inp.gear.material)
    bores = pair_bores(inp, geom)  # the shaft for the input file's torque, whatever load is solved
    secs = tooth_sections(geom, mats, tuple(b.diameter for b in bores))
    if coupling_length is None and model != "iso6336":
        coupling_length = getattr(getattr(inp, "ltca", None), "face_coupling_length", None)  # [ltca] key
    terms = DEFAULT_TERMS if model == "potential_energy" else HelicalTerms()
    if coupling_length is None and terms.coupling_factor is not None:
        coupling_length = terms.coupling_factor * 2 * geom.addendum_coefficient * geom.normal_module * math.cos(
            geom.helix_angle)
    if coupling_length is None:
        # the ISO model is ISO's own assumption, a constant stiffness per unit face width, uncoupled
        coupling_length = 0.0 if model == "iso6336" else (
            2 * geom.addendum_coefficient * geom.normal_module)
    if not (coupling_length >= 0 and math.isfinite(coupling_length)):
        raise InputError("coupling_length", coupling_length, "a length >= 0", "m")
    iso_k = 0.0
    if model == "iso6336":
        from dataclasses import replace

        from gearopt.iso6336 import iso6336_figures

        if op is None:
            raise InputError("op", None, "an OperatingPoint (the iso6336 model needs the line load)")
        if load is not None:
            ft = load * math.cos(geom.transverse_pressure_angle) * math.cos(geom.base_helix_angle)
            op = replace(op, tangential_load=ft, normal_load=load)
        iso = iso6336_figures(geom, op, mats)
        # N/(mm·µm) -> N/m², spread over the mean axial length in contact εα·b; ISO's cγα is
        # transverse (gearopt.iso6336), the slices are normal: k_n = k_t / cos²βb
        iso_k = iso.mesh_stiffness_alpha * 1e9 / geom.transverse_contact_ratio / math.cos(geom.base_helix_angle) ** 2
    if body_coupling is None:
        body_coupling = getattr(getattr(inp, "ltca", None), "body_coupling", True)
    body = None
    if model == "potential_energy" and body_coupling:
        from gearopt.ltca.body_coupling import body_coupling as _body

        body = _body(geom, secs, local_normal=terms.local_normal, antiplane=terms.antiplane)
    normal = ()
    if terms.section == "normal" and abs(math.tan(geom.base_helix_angle)) > 1e-12:
        from gearopt.ltca.normal_section import normal_sections

        normal = normal_sections(geom, secs)
    return FlexibilityModel(geom=geom, sections=secs, model=model, hertz=hertz,
                            coupling_length=float(coupling_length), iso_line_stiffness=float(iso_k), body=body,
                            bores=tuple(bores), terms=terms, normal=normal)


def structural_compliance(fm: FlexibilityModel, roll, parts=None):
    """Normal-direction thin-slice compliance per unit face width of tooth 1 and tooth 2 at the
    roll distances ``roll`` [m] from T1 (any shape); points outside the zone of action are
    evaluated at the nearest end of it (they carry no load; the value only sets the tooth's
    stiffness there for the face coupling). Returns (c1, c2) [m²/N]. ``parts``: the
    :func:`structural_parts` at ``roll`` if already computed."""
    g = fm.geom
    s = np.clip(np.asarray(roll, dtype=float), g.roll_A, g.roll_E)
    cb2 = math.cos(g.base_helix_angle) ** 2
    if fm.model == "iso6336":
        # the pair's constant compliance split equally over the two teeth (K1 = K2 = 2 K_iso, so
        # K1⁻¹ + K2⁻¹ = K_iso⁻¹ with the same Pasternak coupling)
        c = np.full(s.shape, 0.5 / fm.iso_line_stiffness)
        return c, c.copy()
    if fm.normal or parts is not None:
        (t1, f1), (t2, f2) = structural_parts(fm, roll) if parts is None else parts
        c1, c2 = t1 + f1, t2 + f2
    else:
        s1, s2 = fm.sections
        c1 = tooth_compliance(s1, s) * cb2
        c2 = tooth_compliance(s2, g.line_of_action_length - s) * cb2
    for name, c, z in (("pinion", c1, g.teeth[0]), ("gear", c2, g.teeth[1])):
        if not np.all(np.isfinite(c) & (c > 0)):
            # the fillet-foundation fit (Sainsot et al. 2004) is fitted over common tooth
            # proportions; far outside them its polynomial turns negative
            raise InputError(f"{name}.teeth", int(z), "a tooth inside the range of the potential-energy stiffness "
                             "model (or the ltca model 'iso6336')",
                             reason="the tooth compliance of the potential-energy model (Sainsot, Velex & "
                                    "Duverger 2004 fillet fit) is not positive for this tooth")
    return c1, c2


def structural_parts(fm: FlexibilityModel, roll):
    """((tooth, foundation) of tooth 1, (tooth, foundation) of tooth 2) [m²/N], normal direction,
    per unit face width at the roll distances ``roll`` from T1 (clipped into the zone of action):
    the tooth part (bending, shear, compression) and the fillet foundation of the slice, in the
    section of ``fm.terms.section``."""
    from gearopt.ltca.normal_section import normal_section_parts
    from gearopt.ltca.slice_compliance import point_parts

    g = fm.geom
    s = np.clip(np.asarray(roll, dtype=float), g.roll_A, g.roll_E)
    rolls = (s, g.line_of_action_length - s)
    out = []
    for i, sec in enumerate(fm.sections):
        if fm.normal:
            out.append(normal_section_parts(fm.normal[i], rolls[i]))
        else:
            cb2 = math.cos(g.base_helix_angle) ** 2
            t, f = point_parts(sec.tables, sec.base_radius, sec.half_angle_base, rolls[i], sec.youngs_modulus,
                               sec.poisson_ratio, sec.root_radius, sec.root_half_angle, sec.hfi)
            out.append((t * cb2, f * cb2))
    return tuple(out)


def own_blocks(fm: FlexibilityModel, grid, k1, k2, parts=None):
    """The own-tooth structural blocks (n_pos, n_pairs, n_pts, n_pts) [m/N] of every tooth pair:
    K1⁻¹ + K2⁻¹ of the one-chain stiffnesses ``k1``, ``k2`` (:func:`structural_stiffness`), or with
    ``fm.terms.chains`` the tooth part and the foundation of each tooth on their own chains
    (:class:`HelicalTerms`; ``parts`` the :func:`structural_parts` at the grid if already computed)."""
    from gearopt.ltca.tridiagonal import compliance_blocks, spd_tridiagonal_inverse

    if not fm.terms.chains:
        return compliance_blocks(k1, k2)
    g = fm.geom
    dw = face_spacing(grid)
    ax = g.normal_module * math.cos(g.helix_angle)
    lt, lf = (float(v) * ax for v in fm.terms.chains)
    diag, off = [], []
    for i, (t, f) in enumerate(structural_parts(fm, grid.roll) if parts is None else parts):
        if fm.terms.corner:
            cf = corner_factor(fm, grid, i)
            t = t * cf
            if len(fm.terms.corner) > 2 and fm.terms.corner[2]:  # the foundation too
                f = f * cf
        for c, lam, loc in ((t, lt, fm.terms.local_links), (f, lf, False)):
            d_, o_ = pasternak_stiffness(c, dw, lam, local=loc)
            diag.append(d_)
            off.append(o_)
    return spd_tridiagonal_inverse(np.stack(diag), np.stack(off)).sum(axis=0)


def face_spacing(grid) -> float:
    """Axial spacing Δw = b / n_pts of the grid's points [m]."""
    return float(grid.face[1] - grid.face[0]) if grid.face.size > 1 else 2.0 * float(grid.face[0])


def segment_fraction(geom, grid) -> np.ndarray:
    """Share of each point's contact-line segment that lies in the zone of action (n_pos, n_pairs,
    n_pts) [-]. A point stands for the segment of axial length Δw around it, which spans a roll
    range Δw·tan βb; at the ends of the zone of action only part of it is a potential contact.
    Weighting the boundary points by this share (in their contact length and hence their Hertz
    compliance) makes the contact length, and k(t), converge smoothly under refinement instead
    of jumping by whole segments. For a spur pair (βb = 0) it is the in-mesh mask."""
    ds = face_spacing(grid) * math.tan(geom.base_helix_angle)
    if ds <= 1e-9 * face_spacing(grid):  # spur, or a helix too small to shift the segments
        return grid.in_mesh.astype(float)
    lo = np.maximum(grid.roll - ds / 2, geom.roll_A)
    hi = np.minimum(grid.roll + ds / 2, geom.roll_E)
    f = np.clip((hi - lo) / ds, 0.0, 1.0)
    return np.where(f > 1e-3, f, 0.0)


def structural_stiffness(fm: FlexibilityModel, grid, parts=None):
    """Tridiagonal stiffness of tooth 1 and tooth 2 at every position and pair:
    ((diag1, off1), (diag2, off2)), shapes (n_pos, n_pairs, n_pts) and (..., n_pts − 1) [N/m]
    (``parts`` as :func:`structural_compliance`'s)."""
    dw = face_spacing(grid)
    c1, c2 = structural_compliance(fm, grid.roll, parts)
    if not fm.tip_cut:  # the chain of each tooth over the whole face (module docstring, layer 3)
        return (pasternak_stiffness(c1, dw, fm.coupling_length), pasternak_stiffness(c2, dw, fm.coupling_length))
    (a1, b1), (a2, b2) = tooth_material(fm, grid.roll)
    return (pasternak_stiffness(c1, dw, fm.coupling_length, a1, b1),
            pasternak_stiffness(c2, dw, fm.coupling_length, a2, b2))


def tooth_material(fm: FlexibilityModel, roll):
    """Where each tooth has material along a potential contact line: for the pinion and the gear,
    (link weights (..., n−1), material (..., n) bool) at the points with roll distances ``roll``
    (..., n) [m] from T1: a link weighs 1 when both of its points are in the material, else 0.

    Past point E the line has left the pinion over its tip (E is the pinion's tip on the line of
    action), before point A the gear over its tip; below the active profile (s < A for the pinion,
    s > E for the gear) the tooth continues into its root and keeps its material. Used only with
    ``FlexibilityModel.tip_cut`` (the model of issues 11–12): the cut assumed no tooth beyond the
    line's tip crossing, which the 3-D FE contradicts (module docstring, layer 3). The cut falls
    on the grid points, so k(t) converges to first order in the point spacing."""
    g = fm.geom
    s = np.asarray(roll, dtype=float)
    tol = 1e-9 * g.line_of_action_length
    out = []
    for mat in (s <= g.roll_E + tol, s >= g.roll_A - tol):
        out.append(((mat[..., 1:] & mat[..., :-1]).astype(float), mat))
    return tuple(out)


def structural_blocks(fm: FlexibilityModel, grid):
    """Structural compliance blocks K1⁻¹ + K2⁻¹ of every tooth pair at every position,
    shape (n_pos, n_pairs, n_pts, n_pts) [m/N] (normal point force -> normal deflection)."""
    (d1, o1), (d2, o2) = structural_stiffness(fm, grid)
    return np.linalg.inv(tridiagonal_matrix(d1, o1)) + np.linalg.inv(tridiagonal_matrix(d2, o2))


def contact_geometry(fm: FlexibilityModel, roll):
    """Equivalent radius R [m] (normal plane) and the distances h1, h2 [m] of the contact point
    from the two tooth centrelines (normal section ≈ transverse half thickness × cos βb) at the
    roll distances ``roll`` (clipped into the zone of action)."""
    from gearopt.geometry import curvature_radii, equivalent_radius

    g = fm.geom
    s = np.clip(np.asarray(roll, dtype=float), g.roll_A, g.roll_E)
    r1, r2 = curvature_radii(g, s)
    cbb = math.cos(g.base_helix_angle)
    s1, s2 = fm.sections
    return equivalent_radius(r1, r2), half_thickness(s1, s) * cbb, half_thickness(s2, g.line_of_action_length - s) * cbb


def hertz_point_compliance(fm: FlexibilityModel, line_load, radius, h1, h2, segment_length: float):
    """Diagonal Hertz compliance of each point [m/N]: secant Weber compliance at ``line_load``
    [N/m] divided by the contact-line length a point stands for [m]. Zero for ``"iso6336"``.
    The full flexibility block of a tooth pair is F = K1⁻¹ + K2⁻¹ + diag(this)."""
    if fm.model == "iso6336":
        return np.zeros(np.broadcast(line_load, radius).shape)
    s1, s2 = fm.sections
    c = weber_hertz_compliance(line_load, radius, h1, h2, s1.youngs_modulus, s1.poisson_ratio,
                               s2.youngs_modulus, s2.poisson_ratio)
    return c / segment_length
