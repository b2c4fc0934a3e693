"""The FE flexibility of an LTCA grid: both gears' FE influence (cached) mapped onto the points.

F_struct = F_pinion + F_gear (dense over all the points of a position, the tooth pairs coupled
through the neighbouring-tooth influence); the QP adds the Weber (Hertz) diagonal as for the slice
model (:mod:`gearopt.ltca.cycle`).

Why a fixed flank grid and interpolation: the contact lines move over the flank with the roll
position, so the LTCA points of the positions cover the whole active flank at the grid's face
positions. The FE is solved once on a fixed tensor grid of each gear's loaded flank: ``n_roll``
roll distances over its active profile (SAP to tip) × the LTCA face positions, and the influence
between two LTCA points is interpolated linearly in roll (exact in face position: the LTCA
points of every position sit at the same face positions w_i, mapped to the FE axial coordinate).
The load cases then do not depend on the number of positions (one FE per macro-geometry and
resolution serves any n_positions, load and micro-geometry), and the influence, with the contact
singularity excluded (:mod:`gearopt.fe.influence`), is smooth in roll over the spacing of the grid
(a few Hertz widths); the bilinear form W S Wᵀ keeps F symmetric.

Orientation. The FE model of each gear is built with a counter-clockwise twist and loaded on its
left flank, where a contact line (a generator of the involute helicoid) runs with
dρ/dz = +tan βb; on the LTCA grid s = roll_A + ... − w tan βb, so ρ1 = s falls and ρ2 = L − s
rises with w: the pinion's face position maps to z = b − w, the gear's to z = w (mirror symmetry
of the tooth). Pair offset k (larger roll on the line of action) is the tooth ahead in rotation:
for the driving pinion that is the neighbour the loaded flank faces (FE tooth −k), for the driven
gear the other side (FE tooth +k). The influence between points on teeth a and b of a gear is the
FE's influence of a load on tooth 0 on tooth a − b (rotational periodicity; by reciprocity that of
tooth b − a on tooth 0, transposed, which the symmetric part S makes exact). Teeth further apart
than the sector's ``n_side`` are uncoupled; :func:`neighbour_teeth` sizes the sector so that no two
teeth in contact at once are.

This module produces the influence coefficients between the points of an LTCA grid
(:func:`structural_matrix`, :func:`structural_between`); the LTCA consumes them
(:mod:`gearopt.ltca.fe_flexibility`: the mesh from the ``[ltca]`` keys and the process's memo of
the mapped F; :mod:`gearopt.ltca.qp_dense`: the QPs with a dense F).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gearopt.errors import InputError, SolverError
from gearopt.fe.influence import FlankInfluence, GearBody
from gearopt.fe.mesh3d import MeshSpec

#: Default number of FE flank points along the active profile of each gear.
DEFAULT_ROLL_POINTS = 10


@dataclass(frozen=True)
class PairInfluence:
    """The FE influence of both gears and how they were obtained ("hit"/"built ...")."""

    pinion: FlankInfluence
    gear: FlankInfluence
    status: tuple



def gear_bodies(inp, geom) -> tuple[GearBody, GearBody]:
    """The :class:`GearBody` of the pinion and the gear: the generated tooth form of
    :func:`gearopt.toothform.tooth_form`, the bore radius (given, or the slice model's default
    shaft seat, :func:`gearopt.blank.pair_bores`), the material."""
    from gearopt.blank import pair_bores
    from gearopt.toothform import tooth_form

    bores = pair_bores(inp, geom)
    out = []
    cb = math.cos(geom.base_helix_angle)
    for i, g in enumerate((inp.pinion, inp.gear)):
        tf = tooth_form(geom, i)
        rb = float(geom.base_radius[i])
        r_in = bores[i].diameter / 2
        out.append(GearBody(outline_x=np.asarray(tf.x, float), outline_y=np.asarray(tf.y, float),
                            teeth=int(geom.teeth[i]), base_radius=rb, face_width=float(geom.effective_face_width),
                            twist=math.tan(geom.base_helix_angle) / rb, inner_radius=float(r_in),
                            youngs_modulus=float(g.material.youngs_modulus),
                            poisson_ratio=float(g.material.poisson_ratio), depth_factor=cb,
                            form_radius=float(tf.form_radius)))
    return out[0], out[1]


def flank_grids(geom, n_points: int, n_roll: int = DEFAULT_ROLL_POINTS):
    """((ρ_pinion, ρ_gear) (n_roll,) [m] over each gear's active profile, z (n_points,) [m])."""
    if not isinstance(n_roll, (int, np.integer)) or n_roll < 2:
        raise InputError("fe_roll_points", n_roll, "an integer >= 2")
    L = geom.line_of_action_length
    b = geom.effective_face_width
    z = (np.arange(n_points) + 0.5) * b / n_points
    return (np.linspace(geom.roll_A, geom.roll_E, n_roll), np.linspace(L - geom.roll_E, L - geom.roll_A, n_roll)), z


def pair_influence(inp, geom, n_points: int, *, spec: MeshSpec = MeshSpec(), n_roll: int = DEFAULT_ROLL_POINTS,
                   cache_dir=None, use_cache: bool = True, bodies=None) -> PairInfluence:
    """Both gears' FE influence on their flank grids, through :mod:`gearopt.fe.cache`.
    ``bodies``: (pinion, gear) :class:`GearBody` to use instead of :func:`gear_bodies`."""
    from gearopt.fe.cache import cached_pair_influence

    bodies = gear_bodies(inp, geom) if bodies is None else bodies
    rhos, z = flank_grids(geom, n_points, n_roll)
    res = cached_pair_influence(bodies, rhos, z, spec, cache_dir=cache_dir, use_cache=use_cache)
    return PairInfluence(pinion=res[0][0], gear=res[1][0], status=(res[0][1], res[1][1]))


def _linear(x, grid):
    x = np.clip(x, grid[0], grid[-1])
    l = np.clip(np.searchsorted(grid, x) - 1, 0, grid.size - 2)
    return l, (x - grid[l]) / (grid[l + 1] - grid[l])


def gear_matrix(fi: FlankInfluence, rho, zf, fe_tooth) -> np.ndarray:
    """The influence of one gear between the listed points of each position, (G, n, n) [m/N].

    rho (G, n) roll distances of the points on this gear [m]; zf (G, n) their FE axial positions
    [m]; fe_tooth (G, n) int, the FE tooth index of each point's pair (module docstring). Linear
    in roll (and in z when the points are not on the FE grid's z), teeth more than n_side apart
    uncoupled: F = W S Wᵀ with W the interpolation weights (2 roll × 1 or 2 z corners per point),
    evaluated as one gather of S per pair of corners."""
    S = fi.S
    ns = fi.n_side
    nr, nz = fi.rho.size, fi.z.size
    P = nr * nz
    lr, tr = _linear(rho, fi.rho)
    lz, tz = _linear(zf, fi.z)
    up = tz > 1 - 1e-9                 # on a grid face position up to rounding: one z corner
    lz, tz = np.where(up, lz + 1, lz), np.where(up | (tz < 1e-9), 0.0, tz)
    rows = [(np.minimum(lr, nr - 1), 1 - tr), (np.minimum(lr + 1, nr - 1), tr)]
    cols = [(lz, 1 - tz), (np.minimum(lz + 1, nz - 1), tz)] if np.any(tz > 0) else [(lz, None)]
    corners = [(r * nz + c, wr if wc is None else wr * wc) for r, wr in rows for c, wc in cols]
    D = fe_tooth[:, :, None] - fe_tooth[:, None, :]
    base = (np.clip(D, -ns, ns) + ns) * (P * P)          # the flat offset of tooth block S[m]
    Sf = np.ascontiguousarray(S).reshape(-1)
    out = np.zeros(D.shape)
    ix = np.empty(D.shape, dtype=np.intp)
    v = np.empty(D.shape)
    for ia, wa in corners:
        ra = base + (ia * P)[:, :, None]
        for ib, wb in corners:
            np.add(ra, ib[:, None, :], out=ix)
            Sf.take(ix, out=v, mode="clip")  # (indices in range; "raise" would buffer)
            v *= wa[:, :, None]
            v *= wb[:, None, :]
            out += v
    out[np.abs(D) > ns] = 0.0
    return out


def structural_between(pi: PairInfluence, geom, grid, points=None) -> np.ndarray:
    """F_pinion + F_gear between the points of each position (n_pos, N, N) [m/N]; with ``points``
    (n_pos, n_pairs, n_pts) bool only between those (the other entries 0)."""
    b = geom.effective_face_width
    w = np.asarray(grid.face, float)
    k = np.asarray(grid.pair_offset, int)
    G, nb, m = grid.roll.shape
    N = nb * m
    if pi.pinion.z.size != w.size:
        raise InputError("n_points", w.size, f"{pi.pinion.z.size} (the FE influence's face resolution)")
    s = grid.roll.reshape(G, N)
    wf = np.broadcast_to(w[None, None, :], (G, nb, m)).reshape(G, N)
    kk = np.broadcast_to(k[None, :, None], (G, nb, m)).reshape(G, N)
    if points is not None:  # compact each position to its listed points (first), padded
        mk = np.asarray(points, bool).reshape(G, N)
        order = np.argsort(~mk, axis=1, kind="stable")[:, :max(int(mk.sum(axis=1).max()), 1)]
        valid = np.take_along_axis(mk, order, axis=1)
        s, wf, kk = (np.take_along_axis(a, order, axis=1) for a in (s, wf, kk))
    F = gear_matrix(pi.pinion, s, b - wf, -kk) + gear_matrix(pi.gear, geom.line_of_action_length - s, wf, kk)
    if not np.all(np.isfinite(F)):
        raise SolverError("fe", "the FE flexibility matrix", "non-finite entries")
    if points is None:
        return F
    out = np.zeros((G, N, N))
    out[np.arange(G)[:, None, None], order[:, :, None], order[:, None, :]] = np.where(
        valid[:, :, None] & valid[:, None, :], F, 0.0)
    return out


def masked_structural(F, mask) -> np.ndarray:
    """F with the points that are not potential contacts (mask (n_pos, n_pairs, n_pts) False)
    decoupled: their rows and columns zero, their diagonal the mean point compliance of the
    potential contacts (they carry no load; F stays SPD). A new array."""
    G, N = F.shape[:2]
    mk = np.asarray(mask, bool).reshape(G, N)
    v = mk.astype(float)
    Fm = F * v[:, :, None]
    Fm *= v[:, None, :]
    dg = np.einsum("gii->gi", F)
    mean = np.where(mk, dg, 0.0).sum() / mk.sum()
    idx = np.arange(N)
    Fm[:, idx, idx] = np.where(mk, dg, mean)
    return Fm


def structural_matrix(pi: PairInfluence, geom, grid, mask=None) -> np.ndarray:
    """F_pinion + F_gear on the LTCA grid, (n_pos, N, N) [m/N], N = n_pairs · n_pts, ordered
    pair-major like ``grid.roll.reshape(n_pos, -1)``. With ``mask`` (n_pos, n_pairs, n_pts) the
    points that are not potential contacts are decoupled (:func:`masked_structural`)."""
    F = structural_between(pi, geom, grid, mask)
    return F if mask is None else masked_structural(F, mask)


def neighbour_teeth(geom, grid, n_side: int) -> int:
    """The FE sector's teeth on each side of the loaded tooth for an LTCA grid: ``n_side`` (``[ltca]
    fe_neighbour_teeth``), raised to the largest tooth distance between the grid's tooth pairs
    (``grid.pair_offset``: n_pairs − 1, 2 for a total contact ratio up to 3) so that every two
    teeth of a gear in contact at once are coupled (:func:`gear_matrix` uncouples teeth more than
    n_side apart; a load on one tooth moves the teeth ±3 still by ~0.4 of its own deflection,
    studies/fe_neighbours.py), and capped at (z − 2) // 2 of the smaller gear (the sector mesh
    needs 2 n_side + 2 teeth)."""
    k = np.asarray(grid.pair_offset, int)
    need = int(k.max() - k.min()) if k.size else 0
    cap = max(1, (int(min(geom.teeth)) - 2) // 2)
    return int(min(max(int(n_side), need), cap))
