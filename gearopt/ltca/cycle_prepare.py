"""The load-independent preparation of the LTCA mesh cycle (:func:`prepare_cycle`).

:func:`prepare_cycle` does once, per design and resolution, everything that does not depend on the
load: the contact grid and the unloaded separations z [m] (TCA's, or given), the unloaded TE e [m],
the potential contacts and each point's share of its segment in the zone of action
(:func:`~gearopt.ltca.flexibility.segment_fraction`), the flexibility model with the structural flexibility blocks of every
position [m/N] (or the dense F of the body-coupled slice model / the FE), and the contact geometry
(equivalent radii, tooth half-thicknesses [m]); held in a :class:`CyclePreparation`. Also the
checks that refuse a preparation before it is built: the memory of the flexibility blocks
(:data:`CYCLE_BYTES_PER_ENTRY`, :mod:`gearopt.guards`), the face resolution of a helical pair, and
the warning outside the stiffness models' validated range.

Part of :mod:`gearopt.ltca.cycle` (the public entry point, definitions of δ, e, k there); the
solve at a load is :mod:`gearopt.ltca.cycle_solve`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from gearopt.errors import InputError
from gearopt.ltca.flexibility import FlexibilityModel, face_spacing, segment_fraction
from gearopt.ltca.qp import make_qp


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
    dense_compact: tuple | None = field(default=None, repr=False)  # dense F on the potential contacts (gearopt.ltca.qp_dense.compact_dense)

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


def _unloaded_te(grid, z, e, potential) -> np.ndarray:
    """e (n_pos,) [m]: the given one, or the smallest separation of the potential contacts in mesh
    (of all potential contacts where none is in mesh), at most the smallest of all of them."""
    n_pos = grid.roll.shape[0]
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
    return np.minimum(e, np.where(potential, z, np.inf).min(axis=(1, 2)))


def with_separations(prep: CyclePreparation, separations, inp=None, op=None,
                     source: str = "given") -> CyclePreparation | None:
    """``prep`` with other separations on the same grid (another tolerance scenario of the design:
    an axis error changes the separations only), everything else shared (the flexibility, the
    contact geometry, the compacted dense F; an empty QP cache of its own), with ``inp`` and ``op``
    of the scenario when given and ``source`` as its ``separation_source``. ``separations`` as for
    :func:`prepare_cycle` (not None), on ``prep.grid`` itself (the same object) and finite at every
    point, as the TCA's are; ``prep`` from finite separations on that grid (its potential contacts
    are then the zone of action's, which the new ones share). None when that does not hold (the
    caller prepares afresh)."""
    import dataclasses

    grid, z, e, _source = _separations(inp or prep.inp, prep.geom, 0, 0, separations)
    if grid is not prep.grid or not np.all(np.isfinite(z)) or prep.model_name == "iso6336":
        return None
    potential = prep.potential
    z = np.where(potential, z, 0.0)
    return dataclasses.replace(prep, inp=inp or prep.inp, op=op or prep.op, separation=z,
                               unloaded_te=_unloaded_te(grid, z, e, potential), separation_source=source, _qp={})


def prepare_cycle(inp, geom, op, *, n_positions: int = 24, n_points: int = 40,
                  model: str | None = None, hertz: str = "linearised",
                  coupling_length: float | None = None, separations=None,
                  load: float | None = None, source: str | None = None) -> CyclePreparation:
    """Precompute the load-independent part of the LTCA of a design (see module docstring).

    ``separations``: None (TCA's ``gearopt.tca.separation_grid`` of the input's modifications
    and errors), or (grid, z[, e]) / an object with ``grid``, ``separation`` [m] and optionally
    ``unloaded_te`` [m]. Points with a non-finite separation are not potential contacts.
    ``load`` [N] only matters for the ``iso6336`` model (its light-load factor). ``model`` None:
    the input's ``[ltca] model`` ("fe": :mod:`gearopt.ltca.fe_flexibility`, the FE influence from the cache).
    ``source``: the ``separation_source`` recorded (default "tca" when computed here, else "given").
    """
    if model is None:
        model = getattr(getattr(inp, "ltca", None), "model", "potential_energy")
    for key, v, lo in (("n_positions", n_positions, 1), ("n_points", n_points, 2)):
        if not isinstance(v, (int, np.integer)) or v < lo:
            raise InputError(key, v, f"an integer >= {lo}")
    grid, z, e, computed = _separations(inp, geom, int(n_positions), int(n_points), separations)
    source = source or computed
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
    e = _unloaded_te(grid, z, e, potential)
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
        from gearopt.ltca.fe_flexibility import fe_structural

        # the solves take each position's potential contacts only (compact_dense below): no need to
        # decouple the other points in a copy of the kept F
        dense, fe_status = fe_structural(inp, geom, grid, mask=potential, decouple=False)
        blocks = None  # the solves take the dense F (dense_compact); no per-pair blocks
    compact = None
    if dense is not None:  # the contacts are fixed by the separations: solve on them only (every load, every pass)
        from gearopt.ltca.qp_dense import compact_dense

        compact = compact_dense(dense, potential)
    return CyclePreparation(inp=inp, geom=geom, op=op, grid=grid, separation=z, unloaded_te=e,
                            potential=potential, fraction=np.where(potential, frac, 0.0), fm=fm, k1=k1, k2=k2, blocks=blocks, dw=face_spacing(grid),
                            radius=R, h1=h1, h2=h2,
                            n_periods=n_periods, separation_source=source, model_name=model, e_star=fm.e_star,
                            dense=dense, fe_status=fe_status, dense_compact=compact)
