"""The LTCA mesh cycle: loads, loaded TE and mesh stiffness over one mesh period (or revolution).

:func:`prepare_cycle` does everything that depends on the design and the resolution only (the
grid and separations, the structural flexibility blocks of every position, the contact geometry)
once; :func:`solve_cycle` then solves the QP of every position at a load. :func:`mesh_cycle` is
both in one call, :func:`load_sweep` re-uses one preparation for a list of loads (Harris maps).

Definitions (physics notes §4):
- δ(t), the loaded TE: the approach of the rigid bodies along the tooth normal [m] (the QP's
  equality multiplier); e(t), the unloaded TE: the minimum separation over the potential contact
  points (from TCA; 0 for perfect gears); k(t) = P/(δ − e), the mesh stiffness [N/m], so that a
  dynamic model with e(t) as TE excitation and k(t) reproduces δ in its quasi-static limit.
- tangent stiffness dP/dδ = 1ᵀ F_S⁻¹ 1 over the contact set S (exact for the piecewise-linear QP
  at the frozen contact compliance; for ``hertz="iterated"`` it ignores the change of the Weber
  compliance with load).
- face load factor KHβ (ISO 6336-1 §8: the ratio of the maximum to the mean load per unit face
  width): here the load per unit face width at each axial position w, summed over the teeth in
  contact and averaged over the cycle, q̄(w); KHβ = max q̄ / mean q̄ (mean q̄ = P/b).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from gearopt._lazy import pandas as pd

from gearopt.errors import InputError, SolverError
from gearopt.ltca.flexibility import (FlexibilityModel, face_spacing, hertz_half_width, hertz_point_compliance,
                                      hertz_pressure)
from gearopt.ltca.qp import make_qp, solve_positions

#: Default limit of the maximum Hertzian pressure [Pa]: the static capacity of case-hardened steel,
#: σHlim ≈ 1500 MPa times the static life factor ZNT ≈ 1.6 (ISO 6336-2 Fig. 4 / Table 2) ≈ 2.4
#: GPa, rounded up. Above it the tooth fails (pitting/plastic flow) and the elastic model is void.
PRESSURE_LIMIT = 2.5e9


@dataclass(frozen=True)
class CyclePreparation:
    """Everything of a design and resolution that does not depend on the load."""

    inp: object
    geom: object
    op: object
    grid: object
    separation: np.ndarray       # (n_pos, n_pairs, n_pts) [m], inf/NaN -> not a potential contact
    unloaded_te: np.ndarray      # (n_pos,) [m]
    potential: np.ndarray        # (n_pos, n_pairs, n_pts) bool: in mesh with a finite separation
    fraction: np.ndarray         # (n_pos, n_pairs, n_pts) share of each point's segment in the zone of action
    fm: FlexibilityModel
    k1: tuple | None             # tooth 1 stiffness (diag (n_pos, n_pairs, n_pts), off (..., n_pts−1)) [N/m]; fe: None
    k2: tuple | None             # tooth 2
    blocks: np.ndarray | None    # (n_pos, n_pairs, n_pts, n_pts) [m/N] structural K1⁻¹ + K2⁻¹; fe: None (F is dense)
    dw: float                    # axial spacing [m]
    radius: np.ndarray           # (n_pos, n_pairs, n_pts) [m] equivalent radius
    h1: np.ndarray
    h2: np.ndarray
    n_periods: int
    separation_source: str
    model_name: str
    e_star: float
    _qp: dict = field(default_factory=dict, repr=False, compare=False)
    dense: np.ndarray | None = field(default=None, repr=False)  # (n_pos, N, N) [m/N]: "fe" F_pinion + F_gear, or the body-coupled slice F
    fe_status: tuple = ()        # model "fe": cache status of the two gears' FE ("memory" / "hit" / "built ...")
    dense_compact: tuple | None = field(default=None, repr=False)  # dense F on the potential contacts (gearopt.fe.ltca_fe.compact_dense)

    @property
    def period(self) -> float:
        """Excitation period [s]: n_periods mesh periods."""
        return self.n_periods * self.op.mesh_period

    def qp(self, solver: str):
        """The compiled QP of this size (built once per preparation and solver)."""
        if solver not in self._qp:
            self._qp[solver] = make_qp(solver, *self.grid.roll.shape, hertz=self.fm.model != "iso6336")
        return self._qp[solver]


def _separations(inp, geom, n_positions, n_points, separations):
    """(grid, z, e, source) from the argument or from gearopt.tca. (No silent fallback to perfect
    gears: a TCA that cannot be imported would drop the input's modifications and errors.)"""
    if separations is None:
        from gearopt.tca import separation_grid

        separations = separation_grid(inp, geom, n_positions, n_points, n_periods=None)
        source = "tca"
    else:
        source = "given"
    if isinstance(separations, tuple):
        grid, z = separations[0], separations[1]
        e = separations[2] if len(separations) > 2 else None
    else:
        grid, z = separations.grid, separations.separation
        e = getattr(separations, "unloaded_te", None)
    z = np.asarray(z, dtype=float)
    if z.shape != grid.roll.shape:
        raise InputError("separations", z.shape, f"an array of the grid's shape {grid.roll.shape}", "m")
    return grid, z, e, source


def segment_fraction(geom, grid) -> np.ndarray:
    """Share of each point's contact-line segment that lies in the zone of action (n_pos, n_pairs,
    n_pts) [-]. A point stands for the segment of axial length Δw around it, which spans a roll
    range Δw·tan βb; at the ends of the zone of action only part of it is a potential contact.
    Weighting the boundary points by this share (in their contact length and hence their Hertz
    compliance) makes the contact length, and k(t), converge smoothly under refinement instead
    of jumping by whole segments. For a spur pair (βb = 0) it is the in-mesh mask."""
    from gearopt.ltca.flexibility import face_spacing

    ds = face_spacing(grid) * math.tan(geom.base_helix_angle)
    if ds <= 1e-9 * face_spacing(grid):  # spur, or a helix too small to shift the segments
        return grid.in_mesh.astype(float)
    lo = np.maximum(grid.roll - ds / 2, geom.roll_A)
    hi = np.minimum(grid.roll + ds / 2, geom.roll_E)
    f = np.clip((hi - lo) / ds, 0.0, 1.0)
    return np.where(f > 1e-3, f, 0.0)


#: 8-byte floats held per flexibility-block entry (n_pos × n_pairs × n_pts²) at the peak of an
#: LTCA: the two tridiagonal matrices and their inverses, their sum, the copy with the Hertz
#: diagonal, the tangent-stiffness system and the QP's dense blocks.
CYCLE_BYTES_PER_ENTRY = 8 * 8


def _check_cycle_memory(shape) -> None:
    """Refuse an LTCA whose flexibility blocks would not fit (gearopt.guards.check_memory)."""
    from gearopt.guards import check_memory

    n_pos, n_pairs, n_pts = (int(v) for v in shape)
    need = float(n_pos) * n_pairs * n_pts * n_pts * CYCLE_BYTES_PER_ENTRY
    if n_pairs > 12:  # many teeth in contact: a very wide face for the module (overlap ratio)
        key, value = "pinion.face_width_mm / pair.normal_module_mm", f"{n_pairs} tooth pairs in contact"
        advice = "a smaller face width or a larger module (fewer teeth in contact at once)"
    else:
        key, value = "--points / study.resolution.n_points", n_pts
        advice = "fewer points per contact line (or fewer positions)"
    check_memory(need, f"the LTCA ({n_pos} positions × {n_pairs} tooth pairs × {n_pts}² points)", key, value, advice)


def _check_face_resolution(geom, grid) -> None:
    """Each point stands for a segment of the contact line spanning Δw·tan βb of roll distance;
    when that exceeds half the path of contact gα, no segment lies mostly in the zone of action and
    the point loads (and the contact pressure) are not resolved: refuse, with the points needed."""
    from gearopt.ltca.flexibility import face_spacing

    ds = face_spacing(grid) * math.tan(geom.base_helix_angle)
    g_alpha = float(geom.path_of_contact)
    if ds <= 0.5 * g_alpha:
        return
    b = face_spacing(grid) * grid.face.size
    need = int(math.ceil(2 * b * math.tan(geom.base_helix_angle) / g_alpha))
    raise InputError("--points / study.resolution.n_points", int(grid.face.size), f">= {need} points per contact line "
                     "for this pair", reason=f"each point's segment spans {ds * 1e3:.3g} mm of roll distance against a "
                     f"path of contact of {g_alpha * 1e3:.3g} mm: the loads along the contact lines are not resolved")


def _warn_outside_validated(geom, model: str) -> None:
    """:class:`gearopt.ltca.flexibility.StiffnessRangeWarning` where the model is used outside
    the range it was validated in against the FE referee."""
    from gearopt.ltca.flexibility import StiffnessRangeWarning, stiffness_range_message

    msg = stiffness_range_message(geom, model)
    if msg is not None:
        import warnings

        warnings.warn(StiffnessRangeWarning(msg), stacklevel=3)


def prepare_cycle(inp, geom, op, *, n_positions: int = 24, n_points: int = 40,
                  model: str | None = None, hertz: str = "linearised",
                  coupling_length: float | None = None, separations=None,
                  load: float | None = None) -> CyclePreparation:
    """Precompute the load-independent part of the LTCA of a design (see module docstring).

    ``separations``: None (TCA's ``gearopt.tca.separation_grid`` of the input's modifications
    and errors), or (grid, z[, e]) / an object with ``grid``, ``separation`` [m] and optionally
    ``unloaded_te`` [m]. Points with a non-finite separation are not potential contacts.
    ``load`` [N] only matters for the ``iso6336`` model (its light-load factor). ``model`` None:
    the input's ``[ltca] model`` ("fe": :mod:`gearopt.fe.ltca_fe`, the FE influence from the cache).
    """
    if model is None:
        model = getattr(getattr(inp, "ltca", None), "model", "potential_energy")
    for key, v, lo in (("n_positions", n_positions, 1), ("n_points", n_points, 2)):
        if not isinstance(v, (int, np.integer)) or v < lo:
            raise InputError(key, v, f"an integer >= {lo}")
    grid, z, e, source = _separations(inp, geom, int(n_positions), int(n_points), separations)
    _check_face_resolution(geom, grid)
    _warn_outside_validated(geom, model)
    # partial boundary segments act through their Hertz compliance; the iso6336 model has none,
    # so it keeps whole segments (the grid's in-mesh mask)
    frac = segment_fraction(geom, grid) if model != "iso6336" else grid.in_mesh.astype(float)
    potential = (frac > 0) & np.isfinite(z)
    n_pos = grid.roll.shape[0]
    empty = ~potential.any(axis=(1, 2))
    if empty.any():
        i = int(np.flatnonzero(empty)[0])
        raise InputError("separations", f"position {i}", "at least one finite separation in the zone of action "
                         "at every position", reason=f"no potential contact at pinion angle {grid.pinion_angle[i]:.6g} rad")
    z = np.where(potential, z, 0.0)
    if e is None:
        e = np.where(potential & grid.in_mesh, z, np.inf).min(axis=(1, 2))
        e = np.where(np.isfinite(e), e, np.where(potential, z, np.inf).min(axis=(1, 2)))
    else:
        e = np.asarray(e, dtype=float)
        if e.shape != (n_pos,) or not np.all(np.isfinite(e)):
            raise InputError("separations.unloaded_te", e.shape, f"a finite array of shape ({n_pos},)", "m")
    # at zero load the flanks touch where the separation of a potential contact is smallest: the
    # unloaded TE cannot lie above it (with an extreme misalignment the first contact can be a
    # partial boundary segment outside the in-mesh points, 81 µm below them at 1000 µm; e above
    # it gave δ − e <= 0 under load)
    e = np.minimum(e, np.where(potential, z, np.inf).min(axis=(1, 2)))
    span = n_pos * (grid.pinion_angle[1] - grid.pinion_angle[0]) if n_pos > 1 else grid.mesh_angle
    n_periods = max(1, int(round(span / grid.mesh_angle)))
    _check_cycle_memory(grid.roll.shape)
    dense, fe_status = None, ()
    if model != "fe":
        # flexibility model, tooth stiffnesses, structural blocks (and the body-coupled dense F),
        # contact geometry: macro-geometry and grid only, kept per process for the designs that
        # share them (gearopt.ltca.structure_memo)
        from gearopt.ltca.structure_memo import structure

        fm, k1, k2, blocks, (R, h1, h2), dense = structure(inp, geom, op, grid, model, hertz, coupling_length, load)
    else:  # F is the FE's (gearopt.fe.ltca_fe); the slice model's tooth stiffness is not needed
        from gearopt.ltca.structure_memo import structure

        fm, k1, k2, _, (R, h1, h2), _ = structure(inp, geom, op, grid, model, hertz, coupling_length, load)
        import warnings

        from gearopt.fe.ltca_fe import ExperimentalModelWarning, fe_structural

        warnings.warn(ExperimentalModelWarning(
            "[ltca] model = 'fe' is experimental: per tooth it agrees with the 2-D FE referee within ~2.5 %, its "
            "single-tooth compliance changes by <= 1.5 % when the mesh is refined x2 in any direction and its LTCA "
            "figures by <= 0.5 %, but it models the blank as a solid disc to the bore (no web or rim) and has no "
            "measured referee of its own (README 'Stiffness models')"), stacklevel=2)

        # the solves take each position's potential contacts only (compact_dense below): no need to
        # decouple the other points in a copy of the kept F
        dense, fe_status = fe_structural(inp, geom, grid, mask=potential, decouple=False)
        blocks = None  # the solves take the dense F (dense_compact); no per-pair blocks
    compact = None
    if dense is not None:  # the contacts are fixed by the separations: solve on them only (every load, every pass)
        from gearopt.fe.ltca_fe import compact_dense

        compact = compact_dense(dense, potential)
    return CyclePreparation(inp=inp, geom=geom, op=op, grid=grid, separation=z, unloaded_te=e,
                            potential=potential, fraction=np.where(potential, frac, 0.0), fm=fm, k1=k1, k2=k2, blocks=blocks, dw=face_spacing(grid),
                            radius=R, h1=h1, h2=h2,
                            n_periods=n_periods, separation_source=source, model_name=model, e_star=fm.e_star,
                            dense=dense, fe_status=fe_status, dense_compact=compact)


# ----------------------------------------------------------------------------------------------
# result


@dataclass(frozen=True)
class MeshCycleResult:
    """LTCA over one excitation period (SI).

    Attributes
    ----------
    pinion_angle : (n_pos,) [rad]; time : (n_pos,) [s]; grid : ContactGrid;
    separation : (n_pos, n_pairs, n_pts) [m], the unloaded separations z used;
    point_load : (n_pos, n_pairs, n_pts) [N]; line_load : same [N/m] (per contact-line length);
    contact_pressure : same [Pa], maximum Hertz pressure (0 where not in contact);
    half_width : same [m], Hertz half-width; in_contact : same, bool;
    gap : same [m], the gap left after loading at the potential contacts (0 elsewhere);
    segment_lengths : same [m], contact-line length per point (boundary points partial);
    load_share : (n_pos, n_pairs) [-]; loaded_te : δ (n_pos,) [m]; unloaded_te : e (n_pos,) [m];
    mesh_stiffness : k = P/(δ − e) (n_pos,) [N/m]; tangent_stiffness : dP/dδ (n_pos,) [N/m];
    contact_length : (n_pos,) [m] of contact line in contact; normal_load : P [N];
    period : excitation period [s]; n_periods : mesh periods in it; model, solver : names;
    separation_source : "tca" or "given"; iterations : QP solves per position;
    solver_fallback : positions the "fast" solver did not converge at and handed to Clarabel
    (empty when it solved every position itself).
    """

    pinion_angle: np.ndarray
    time: np.ndarray
    grid: object
    separation: np.ndarray
    point_load: np.ndarray
    line_load: np.ndarray
    contact_pressure: np.ndarray
    half_width: np.ndarray
    in_contact: np.ndarray
    gap: np.ndarray
    load_share: np.ndarray
    loaded_te: np.ndarray
    unloaded_te: np.ndarray
    mesh_stiffness: np.ndarray
    tangent_stiffness: np.ndarray
    contact_length: np.ndarray
    normal_load: float
    period: float
    n_periods: int
    model: str
    solver: str
    separation_source: str
    iterations: np.ndarray
    segment_lengths: np.ndarray = None
    solver_fallback: tuple = ()

    # --- what the friction module and others read (duck-typed) ---
    @property
    def roll(self) -> np.ndarray:
        return self.grid.roll

    @property
    def segment_length(self) -> np.ndarray:
        """Contact-line length each point stands for (n_pos, n_pairs, n_pts) [m]: the grid's
        Δw/cos βb, times the share inside the zone of action at its ends
        (:func:`segment_fraction`); line load = point load / this."""
        return self.segment_lengths

    @property
    def pair_offset(self) -> np.ndarray:
        return self.grid.pair_offset

    # --- cycle figures ---
    @property
    def mean_mesh_stiffness(self) -> float:
        """Mean of k(t) [N/m], normal direction (along the flank normal, total over the face)."""
        return float(self.mesh_stiffness.mean())

    @property
    def mean_mesh_stiffness_transverse(self) -> float:
        """Mean mesh stiffness in ISO 6336-1's convention [N/m²]: along the transverse line of action
        and per unit face width, k̄_n cos²βb / b (comparable with cγα; ×1e-9 gives N/(mm·µm)).
        cos βb and b are read from the grid (Δw / segment length, n_pts Δw)."""
        dw = face_spacing(self.grid)
        cbb = dw / self.grid.segment_length
        return self.mean_mesh_stiffness * cbb**2 / (dw * self.grid.face.size)

    @property
    def max_mesh_stiffness(self) -> float:
        return float(self.mesh_stiffness.max())

    @property
    def mesh_stiffness_peak_to_peak(self) -> float:
        return float(np.ptp(self.mesh_stiffness))

    @property
    def mean_loaded_te(self) -> float:
        return float(self.loaded_te.mean())

    @property
    def loaded_te_peak_to_peak(self) -> float:
        return float(np.ptp(self.loaded_te))

    def _orders(self, samples, orders):
        from gearopt.spectrum import FourierSeries

        fs = FourierSeries.fit(samples, self.period)
        idx = np.asarray(orders, int) * self.n_periods
        if np.any(idx > fs.n_harmonics):
            raise InputError("n_positions", self.pinion_angle.size // self.n_periods,
                             f">= {2 * int(np.max(orders)) + 1} positions per mesh period for mesh orders up to {int(np.max(orders))}")
        return fs.amplitudes[idx - 1]

    def mesh_stiffness_harmonics(self, orders=(1, 2, 3, 4, 5)) -> np.ndarray:
        """Amplitudes of k(t) at the given mesh orders [N/m] (:mod:`gearopt.spectrum`)."""
        return self._orders(self.mesh_stiffness, orders)

    def loaded_te_harmonics(self, orders=(1, 2, 3, 4, 5)) -> np.ndarray:
        """Amplitudes of the loaded TE δ(t) at the given mesh orders [m]."""
        return self._orders(self.loaded_te, orders)

    @property
    def face_load_distribution(self) -> np.ndarray:
        """q̄(w): load per unit face width at each axial point, summed over the teeth and averaged
        over the cycle (n_pts,) [N/m]."""
        face = self.grid.face
        dw = float(face[1] - face[0]) if face.size > 1 else 2.0 * float(face[0])  # Δw = b / n_pts
        return self.point_load.sum(axis=1).mean(axis=0) / dw

    @property
    def face_load_factor(self) -> float:
        """KHβ = max q̄(w) / mean q̄(w) (module docstring)."""
        q = self.face_load_distribution
        return float(q.max() / q.mean())

    @property
    def max_contact_pressure(self) -> float:
        """Maximum Hertz pressure [Pa] over the points whose segment lies at least half in the zone
        of action. A boundary point with a short partial segment carries the load of a whole
        slice on a short length: a discretisation artefact at the ends of the contact lines that
        does not shrink under refinement (k(t) and the loads converge; that point's pressure does
        not), so it is left out of the maximum (``contact_pressure`` still shows it)."""
        return _max_pressure(self.contact_pressure, self.segment_lengths / self.grid.segment_length)

    def excitation(self, n_harmonics: int | None = None):
        """k(t) and e(t) as Fourier series over the period: a
        :class:`gearopt.excitation.MeshExcitation` that passes through the samples of every
        position (odd or even count, :meth:`FourierSeries.fit` with ``interpolate``)."""
        from gearopt.excitation import MeshExcitation
        from gearopt.spectrum import FourierSeries

        return MeshExcitation(FourierSeries.fit(self.mesh_stiffness, self.period, n_harmonics, interpolate=True),
                              FourierSeries.fit(self.unloaded_te, self.period, n_harmonics, interpolate=True),
                              float(self.normal_load))

    def summary(self) -> dict:
        """Scalar figures in boundary units (the CLI's JSON keys)."""
        n_ord = min(5, (self.pinion_angle.size // self.n_periods - 1) // 2)
        orders = tuple(range(1, n_ord + 1))
        return {
            "normal_load_N": float(self.normal_load),
            "mean_mesh_stiffness_N_per_m": self.mean_mesh_stiffness,
            "mean_mesh_stiffness_transverse_N_per_mm_um": self.mean_mesh_stiffness_transverse * 1e-9,
            "max_mesh_stiffness_N_per_m": self.max_mesh_stiffness,
            "mesh_stiffness_peak_to_peak_N_per_m": self.mesh_stiffness_peak_to_peak,
            "mean_loaded_te_um": self.mean_loaded_te * 1e6,
            "loaded_te_peak_to_peak_um": self.loaded_te_peak_to_peak * 1e6,
            "unloaded_te_peak_to_peak_um": float(np.ptp(self.unloaded_te)) * 1e6,
            "loaded_te_harmonics_um": (self.loaded_te_harmonics(orders) * 1e6).tolist() if orders else [],
            "mesh_stiffness_harmonics_N_per_m": self.mesh_stiffness_harmonics(orders).tolist() if orders else [],
            "max_contact_pressure_MPa": self.max_contact_pressure * 1e-6,
            "face_load_factor": self.face_load_factor,
        }

    def to_frame(self) -> pd.DataFrame:
        """One row per position (boundary units in the column names)."""
        d = {
            "pinion_angle_rad": self.pinion_angle,
            "time_s": self.time,
            "loaded_te_um": self.loaded_te * 1e6,
            "unloaded_te_um": self.unloaded_te * 1e6,
            "mesh_stiffness_N_per_m": self.mesh_stiffness,
            "tangent_stiffness_N_per_m": self.tangent_stiffness,
            "contact_length_mm": self.contact_length * 1e3,
            "max_contact_pressure_MPa": np.where(self.segment_lengths >= 0.5 * self.grid.segment_length,
                                                 self.contact_pressure, 0.0).max(axis=(1, 2)) * 1e-6,
        }
        for j, k in enumerate(self.grid.pair_offset):
            d[f"load_share_pair_{int(k)}"] = self.load_share[:, j]
        return pd.DataFrame(d)


# ----------------------------------------------------------------------------------------------
# solving


def _max_pressure(pressure, fraction) -> float:
    return float(np.where(fraction >= 0.5, pressure, 0.0).max())


def _check_load(load) -> float:
    try:
        P = float(load)
    except (TypeError, ValueError):
        raise InputError("load", load, "a normal load > 0", "N") from None
    if not (math.isfinite(P) and P > 0):
        raise InputError("load", load, "a finite normal load > 0", "N",
                         reason="LTCA needs a load (the unloaded contact is TCA's)")
    return P


def _tangent_stiffness(F_blocks, contact) -> float:
    """1ᵀ F_S⁻¹ 1 over the contact set (block by block)."""
    k = 0.0
    for b in range(F_blocks.shape[0]):
        s = contact[b]
        if s.any():
            Fs = F_blocks[b][np.ix_(s, s)]
            k += float(np.linalg.solve(Fs, np.ones(int(s.sum()))).sum())
    return k


def tangent_stiffness(F, contact) -> np.ndarray:
    """dP/dδ = Σ_blocks 1ᵀ F_S⁻¹ 1 at every position at once [N/m] (n_pos,), for F (n_pos,
    n_blocks, m, m) [m/N] and the contact sets (n_pos, n_blocks, m). Each block is solved as one
    batched system: F restricted to its contact set, the identity on the open points (right-hand
    side 0 there), so the open points drop out; equal to :func:`_tangent_stiffness` per position."""
    s = np.asarray(contact, dtype=float)
    M = F * s[..., :, None] * s[..., None, :]
    idx = np.arange(s.shape[-1])
    M[..., idx, idx] += 1.0 - s
    x = np.linalg.solve(M, s[..., None])[..., 0]
    return (x * s).sum(axis=(1, 2))


def solve_cycle(prep: CyclePreparation, load: float | None = None, *, solver: str = "fast",
                pressure_limit: float = PRESSURE_LIMIT, start=None) -> MeshCycleResult:
    """Solve the LTCA at every position of ``prep`` at normal load ``load`` [N] (default: the
    operating point's). Raises InputError when the load makes the tooth fail (Hertz pressure above
    ``pressure_limit`` [Pa], or a Hertz half-width beyond the tooth half-thickness, where Weber's
    formula loses its meaning), SolverError when a QP fails. An InputError on the load given by
    the operating point names the torque key it comes from (gearopt.guards).

    ``start``: a :class:`MeshCycleResult` of the same preparation (e.g. at another load), or
    contact sets (n_pos, n_pairs, n_pts) bool, to warm-start the "fast" solver from (only its
    number of passes depends on it, not the result)."""
    from gearopt.guards import load_errors_name_torque

    P0 = prep.op.normal_load if load is None else load
    active = None
    if start is not None:
        active = np.asarray(getattr(start, "in_contact", start), dtype=bool)
        if active.shape != prep.potential.shape:
            raise InputError("start", f"shape {active.shape}", f"contact sets of shape {prep.potential.shape}")
    with load_errors_name_torque(prep.inp, prep.op, P0):
        return _solve_cycle(prep, P0, solver, pressure_limit, active)


def _solve_cycle(prep: CyclePreparation, load, solver: str, pressure_limit: float, start=None) -> MeshCycleResult:
    P = _check_load(load)
    grid, fm = prep.grid, prep.fm
    n_pos, nb, m = grid.roll.shape
    seg = float(grid.segment_length)
    # the dense F (model "fe", body coupling) has its own QPs (gearopt.fe.ltca_fe.solve_dense_positions)
    qp_name = prep.qp(solver).name if prep.dense is None else solver
    frac = np.where(prep.potential, prep.fraction, 1.0)  # out-of-zone points: any positive value
    mean_len = float(prep.fraction.sum(axis=(1, 2)).mean() * seg)
    w0 = P / mean_len
    # the secant Weber compliance at the expected line load, every point (linearised mode), over
    # the contact-line length each point stands for
    H0 = hertz_point_compliance(fm, w0, prep.radius, prep.h1, prep.h2, seg) / frac
    if fm.model != "iso6336" and not np.all(np.isfinite(H0) & (H0 > 0)):
        raise InputError("load", P, "a load whose Hertz half-width stays below the tooth half-thickness", "N",
                         reason="the Weber contact compliance is not positive at this line load")
    idx = np.arange(m)
    mask = prep.potential

    fallback = set()
    kt_fast = []

    def solve(H, active=None):
        if prep.dense is not None:  # model "fe" or the body-coupled slice model: one dense F per position
            from gearopt.fe.ltca_fe import solve_dense_positions

            p, d, gap, F, kt_d, fb = solve_dense_positions(prep.dense, H, prep.separation, mask, P, solver,
                                                           prep._qp, active, compact=prep.dense_compact)
            fallback.update(fb)
            kt_fast[:] = [kt_d]
            return p, d, gap, F
        qp = prep.qp(solver)
        if qp.name == "fast":  # it adds the Hertz diagonal itself: no dense copy of the blocks (F not needed)
            F, kw = None, {"structural_blocks": prep.blocks}
        else:
            F = prep.blocks.copy()
            F[..., idx, idx] += H
            kw = {"F_blocks": F}
        p, d, gap, sol = solve_positions(prep.k1, prep.k2, H, prep.separation, mask, P, prep.dw, qp=qp,
                                         active=active, **kw)
        fallback.update(getattr(sol, "fallback", ()))
        kt_fast[:] = [getattr(sol, "tangent_stiffness", None)]
        return p, d, gap, F

    p_all, delta, gap_all, F = solve(H0, start)
    n_it = 1
    if fm.hertz == "iterated" and fm.model != "iso6336":
        e_ = prep.unloaded_te
        for _ in range(7):
            w = np.maximum(p_all / (seg * frac), 0.1 * w0)
            H = hertz_point_compliance(fm, w, prep.radius, prep.h1, prep.h2, seg) / frac
            if not np.all(np.isfinite(H) & (H > 0)):
                raise InputError("load", P, "a load whose Hertz half-width stays below the tooth half-thickness", "N")
            p_all, d_new, gap_all, F = solve(H, p_all > 0)  # warm start: the previous contact set
            n_it += 1
            done = np.all(np.abs(d_new - delta) <= 1e-4 * np.maximum(d_new - e_, 1e-300))
            delta = d_new
            if done:
                break
    iters = np.full(n_pos, n_it)
    # the fast solver's final linear solve gives 1ᵀF_S⁻¹1 of the contact set already
    kt = kt_fast[0] if kt_fast[0] is not None else tangent_stiffness(F, (p_all > 0).reshape(F.shape[:-1]))
    contact = p_all > 0
    seg_len = seg * prep.fraction
    line = np.where(contact, p_all / np.where(contact, seg_len, 1.0), 0.0)
    ph = np.where(contact, hertz_pressure(line, prep.radius, prep.e_star), 0.0)
    bh = np.where(contact, hertz_half_width(line, prep.radius, prep.e_star), 0.0)
    ph_max = _max_pressure(ph, prep.fraction)
    if ph_max > pressure_limit:
        raise InputError("load", P, f"a load with maximum Hertz pressure <= {pressure_limit * 1e-6:.0f} MPa", "N",
                         reason=f"the maximum contact pressure would be {ph_max * 1e-6:.0f} MPa: the flanks fail "
                                "(beyond the static capacity; the elastic LTCA no longer applies)")
    if fm.model != "iso6336" and np.any(bh > np.minimum(prep.h1, prep.h2)):
        raise InputError("load", P, "a load whose Hertz half-width stays below the tooth half-thickness", "N")
    e = prep.unloaded_te
    approach = delta - e
    if not np.all(approach > 0):
        raise SolverError(qp_name, "the LTCA mesh cycle", "non-positive deflection",
                          "δ − e <= 0 at some position (the loads carry no deflection)")
    k = P / approach
    share = p_all.sum(axis=2) / P
    if not (np.all(np.isfinite(k)) and np.all(np.isfinite(delta))):
        raise SolverError(qp_name, "the LTCA mesh cycle", "non-finite result")
    return MeshCycleResult(
        pinion_angle=grid.pinion_angle.copy(), time=grid.time(prep.op.input_speed), grid=grid,
        separation=prep.separation, point_load=p_all, line_load=line, contact_pressure=ph, half_width=bh,
        in_contact=contact, gap=gap_all, load_share=share, loaded_te=delta, unloaded_te=np.asarray(e, float),
        mesh_stiffness=k, tangent_stiffness=kt, contact_length=np.where(contact, seg_len, 0.0).sum(axis=(1, 2)),
        segment_lengths=seg_len,
        normal_load=P, period=prep.period, n_periods=prep.n_periods, model=prep.model_name, solver=solver,
        separation_source=prep.separation_source, iterations=iters, solver_fallback=tuple(sorted(fallback)),
    )


def mesh_cycle(inp, geom, op, *, n_positions: int = 24, n_points: int = 40, load: float | None = None,
               model: str | None = None, solver: str = "fast", separations=None,
               hertz: str = "linearised", coupling_length: float | None = None,
               pressure_limit: float = PRESSURE_LIMIT) -> MeshCycleResult:
    """LTCA over one mesh period (or the period of the separations, e.g. one revolution with pitch
    errors) at normal load ``load`` [N] (default ``op.normal_load``).

    ``model``: "potential_energy" | "iso6336" (:mod:`gearopt.ltca.flexibility`) | "fe"
    (:mod:`gearopt.fe.ltca_fe`) | None (the input's ``[ltca] model``); ``solver``:
    "fast" (exact active set, :mod:`gearopt.ltca.active_set`) | "clarabel" (interior point, direct)
    | "cvxpy" (the reference); ``separations``: see
    :func:`prepare_cycle`; ``hertz``: "linearised" | "iterated" (:class:`FlexibilityModel`);
    ``coupling_length`` λ [m] of the face coupling (None: the working depth 2ha*·mn).
    """
    from gearopt.ltca.qp import SOLVERS

    if solver not in SOLVERS:
        raise InputError("solver", solver, "one of " + ", ".join(repr(s) for s in SOLVERS))
    P = _check_load(op.normal_load if load is None else load)
    prep = prepare_cycle(inp, geom, op, n_positions=n_positions, n_points=n_points, model=model, hertz=hertz,
                         coupling_length=coupling_length, separations=separations, load=P)
    return solve_cycle(prep, P, solver=solver, pressure_limit=pressure_limit)


def load_sweep(inp, geom, op, loads, *, n_positions: int = 24, n_points: int = 40,
               model: str | None = None, solver: str = "fast", separations=None,
               hertz: str = "linearised", coupling_length: float | None = None,
               pressure_limit: float = PRESSURE_LIMIT) -> pd.DataFrame:
    """The mesh cycle at each normal load in ``loads`` [N], one row per load (for Harris maps:
    loaded TE peak-to-peak against load). A load at which the tooth fails or the solver fails
    gives a row with ``status`` "overload" / "solver_failure", its ``reason``, and no figures
    (the columns are left empty for that row rather than filled with numbers)."""
    loads = [_check_load(L) for L in np.atleast_1d(np.asarray(loads, dtype=float))]
    if model is None:
        model = getattr(getattr(inp, "ltca", None), "model", "potential_energy")
    prep = None
    rows = []
    for P in loads:
        if prep is None or model == "iso6336":
            prep = prepare_cycle(inp, geom, op, n_positions=n_positions, n_points=n_points, model=model, hertz=hertz,
                                 coupling_length=coupling_length, separations=separations, load=P)
        row = {"normal_load_N": P}
        try:
            r = solve_cycle(prep, P, solver=solver, pressure_limit=pressure_limit)
        except InputError as exc:
            row.update(status="overload", reason=str(exc))
        except SolverError as exc:
            row.update(status="solver_failure", reason=str(exc))
        else:
            s = r.summary()
            row.update({k: v for k, v in s.items() if not isinstance(v, list) and k != "normal_load_N"})
            row.update(status="ok", reason="")
        rows.append(row)
    return pd.DataFrame(rows)


# ----------------------------------------------------------------------------------------------
# plot


def plot_mesh_cycle(res: MeshCycleResult):
    """k(t), the loaded and unloaded TE, and the load distribution over the plane of action
    (line load at every position, roll distance against face position). Returns the Figure."""
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 3, figsize=(15, 4.2))
    x = res.pinion_angle / res.grid.mesh_angle
    ax = axs[0]
    ax.plot(x, res.mesh_stiffness * 1e-6, "o-", ms=3, label="k = P/(δ − e)")
    ax.plot(x, res.tangent_stiffness * 1e-6, "--", lw=1, label="dP/dδ")
    ax.set_xlabel("pinion rotation [mesh periods]")
    ax.set_ylabel("mesh stiffness [N/µm]")
    ax.legend()
    ax.set_title(f"mean {res.mean_mesh_stiffness * 1e-6:.1f} N/µm, p-p {res.mesh_stiffness_peak_to_peak * 1e-6:.1f} N/µm")
    ax = axs[1]
    ax.plot(x, res.loaded_te * 1e6, "o-", ms=3, label="loaded TE δ")
    ax.plot(x, res.unloaded_te * 1e6, "--", label="unloaded TE e")
    ax.set_xlabel("pinion rotation [mesh periods]")
    ax.set_ylabel("TE along the normal [µm]")
    ax.legend()
    ax.set_title(f"loaded TE p-p {res.loaded_te_peak_to_peak * 1e6:.3f} µm")
    ax = axs[2]
    c = res.in_contact
    w = np.broadcast_to(res.grid.face[None, None, :], res.grid.roll.shape)
    sc = ax.scatter(res.grid.roll[c] * 1e3, w[c] * 1e3, c=res.line_load[c] * 1e-3, s=6, cmap="viridis")
    fig.colorbar(sc, ax=ax, label="line load [N/mm]")
    ax.set_xlabel("roll distance from T1 [mm]")
    ax.set_ylabel("face position w [mm]")
    ax.set_title(f"load over the plane of action, KHβ = {res.face_load_factor:.3f}")
    fig.suptitle(f"LTCA: P = {res.normal_load:.4g} N, model {res.model}")
    fig.tight_layout()
    return fig
