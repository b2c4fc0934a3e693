"""Structured hexahedral mesh of a gear sector: the transverse tooth form swept along the helix.

The sector holds the loaded tooth (tooth 0, centreline on +y at z = 0) and ``n_side`` neighbours
on each side (tooth m at polar angle m·τ, τ = 2π/z, measured from +y towards +x), the body
below the root circle down to the support radius r_in, and the face width 0 <= z <= b. By default
(``MeshSpec.ring``) the body is the whole annulus from the bore up to the root circle, toothless
outside the sector, clamped at the bore; otherwise the sector alone, clamped at r_in and held
circumferentially (roller supports) on its two radial cut faces
(:func:`gearopt.fe.influence.side_rollers`) — that suppresses the torsion of the body and made
the model 2–3× too stiff near the root (studies/fe_3d_vs_2d.py). It is a tensor of one transverse quadrilateral
mesh and ``n_face`` layers along z, each transverse layer rotated by κ·z (κ = tan βb / rb, counter-clockwise in the x–y plane with z out of it: the
transverse section of a helical gear turns about the axis at the rate of the lead).

Transverse topology (per tooth, mirror-symmetric about its centreline):

- tooth block: rows at radii r_0 = r_s < r_1 < ... < r_nh = r_a (r_s the radius where the left
  flank leaves the root circle), each row an arc from the left flank θ_L(r_k) to the right flank
  −θ_L(r_k) with ``n_across`` equal angular intervals; the rows are spaced half by arc length
  along the flank and half by radius (arc-length spacing alone would stack thin rows where the
  fillet runs tangent to the root circle, radius spacing alone would leave the fillet coarse);
- body: radial columns at every angle of the tooth bases (plus a root land between the fillets
  of neighbouring teeth when the fillets do not meet at the space middle), rows graded from r_in
  to r_s so that the top body row matches the height of the tooth rows.

The flank θ_L(r) must rise monotonically in radius (no undercut): an undercut flank is refused
with an InputError (the radial-row topology cannot follow it).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from gearopt.errors import InputError


RING_MAX_COLUMN = math.pi / 8  # the widest angular column of the ring outside the sector [rad]
FE_MESHES = ("loop", "standard", "fine")  # the names of MeshSpec.preset ([ltca] fe_mesh)


@dataclass(frozen=True)
class MeshSpec:
    """Mesh density and extent of the sector model (all counts are element counts).

    n_side : neighbour teeth on each side of the loaded tooth (>= 1), and the tooth distance up to
        which the FE-LTCA couples the teeth of a gear (:func:`gearopt.fe.ltca_fe.gear_matrix`). 2:
        the helical pairs have up to 3 tooth pairs in contact, and a load on one tooth moves the
        teeth ±2 by 0.49–0.61 of its own deflection (±1: 0.55–0.66); with 1 the seed pair's FE
        loaded TE p-p was 55 % too large, with 3 instead of 2 the three pairs' mean k, k p-p,
        TE p-p and KHβ change by < 0.5 % (studies/fe_neighbours.py).
    n_across : elements across the tooth thickness (even).
    n_height : elements up the tooth, from the root circle to the tip.
    n_body : elements from the support radius to the root circle (5; 6 until issue 23: the seed
        pair's FE-LTCA figures move by ≤ 0.26 % with ``ring_growth`` 3 instead of 2 as well, the
        DOFs −17 %; studies/fe_mesh_cost.py).
    n_face : elements along the face width (the direction the point compliance converges slowest
        in — the load patches are narrower than an element: +2.4 % at the tip from ×2 — while the
        LTCA results do not move: seed mean k −0.005 % at n_face 15; studies/fe_convergence.py).
    order : 1 (trilinear, 8 nodes) or 2 (triquadratic, 27 nodes) displacement interpolation.
    body_depth : depth of the body below the root circle, in transverse pitches [-], used only
        when ``ring`` is False: the support (clamped) radius is then r_in = max(bore radius,
        r_f − body_depth·p_t) (the material further down is taken as rigid).
    ring : True (default): the body is the whole annulus from the bore (support) radius up to the
        root circle, 360° round, toothless outside the sector (angular columns growing
        geometrically away from it), clamped at the bore — the gear body of the 2-D referee
        :mod:`gearopt.fe.tooth2d` and of Sainsot's foundation term, including the torsion of the
        body. False: the sector alone down to r_in with roller supports on its radial cut faces
        (stiffer: it suppresses the body's wind-up; studies/fe_3d_vs_2d.py).
    ring_growth : growth factor of the angular columns of the ring outside the sector [-] (3; 2
        until issue 23, see ``n_body``).
    ring_max_column : the widest angular column of the ring outside the sector [rad].
    serendipity : with ``order`` 2, the 20-node serendipity hexahedron (vertices and edge
        midpoints; skfem's ElementHexS2) instead of the 27-node triquadratic one (False).
    """

    n_side: int = 2
    n_across: int = 4
    n_height: int = 8
    n_body: int = 5
    n_face: int = 10
    order: int = 2
    body_depth: float = 1.5
    ring: bool = True
    ring_growth: float = 3.0
    ring_max_column: float = RING_MAX_COLUMN
    serendipity: bool = False

    def __post_init__(self):
        for k in ("n_side", "n_across", "n_height", "n_body", "n_face"):
            v = getattr(self, k)
            if not isinstance(v, (int, np.integer)) or v < 1:
                raise InputError(f"fe.{k}", v, "an integer >= 1")
        if self.n_across % 2:
            raise InputError("fe.n_across", self.n_across, "an even integer (a node column on the tooth centreline)")
        if self.order not in (1, 2):
            raise InputError("fe.order", self.order, "1 or 2")
        if not (self.body_depth > 0 and math.isfinite(self.body_depth)):
            raise InputError("fe.body_depth", self.body_depth, "a depth > 0", "transverse pitches")
        if not (self.ring_growth >= 1 and math.isfinite(self.ring_growth)):
            raise InputError("fe.ring_growth", self.ring_growth, "a growth factor >= 1")
        if not (0 < self.ring_max_column <= math.pi / 2):
            raise InputError("fe.ring_max_column", self.ring_max_column, "an angle in (0, π/2]", "rad")

    def refined(self, factor: float) -> "MeshSpec":
        """The same mesh with every element count scaled by ``factor`` (rounded; n_across kept even)."""
        def sc(n):
            return max(1, int(round(n * factor)))
        na = max(2, 2 * int(round(self.n_across * factor / 2)))
        return MeshSpec(self.n_side, na, sc(self.n_height), sc(self.n_body), sc(self.n_face), self.order,
                        self.body_depth, self.ring, self.ring_growth, min(math.pi / 2, self.ring_max_column / factor),
                        self.serendipity)

    @classmethod
    def preset(cls, name: str, n_side: int = 2, overlap_ratio: float = 0.0, refinement: float = 1.0) -> "MeshSpec":
        """The mesh of ``[ltca] fe_mesh`` (:data:`FE_MESHES`) for a sector of ``n_side`` teeth each
        side and a pair of overlap ratio εβ, scaled by ``refinement`` (:meth:`refined`).

        - ``"standard"``: the default fields, the referee of issues 12–23 (its LTCA figures within
          0.5 % of n_face 15–20 on the seed pair, 23/67 and the β 31° b/mn 25 pair P09).
        - ``"loop"``: the optimisation loop's mesh, about 0.4× the DOFs: 2 elements across the tooth,
          6 up it, the standard body (5 rows: 3 made the large-gear pairs P08, P11 +5 % stiff), and
          n_face = clip(⌈2.5 εβ⌉, 6, 12) elements along the face — a face element no longer than
          0.4 of the axial pitch where εβ > 2.4 (on P09, εβ 4.1, n_face 6 and 8 put k p-p −9 / +25 %
          and TE p-p −13 / +21 % off the standard mesh, n_face 10 and 15 within 0.5 %:
          studies/fe_mesh_cost.py). Measured against the standard mesh on hold-out pairs: README
          "Stiffness models" (studies/fe_holdout.py --model fe-loop).
        - ``"fine"``: the standard mesh with 20 elements along the face and 12 up the tooth (~2.5×
          its DOFs), on which the point and contact-line compliances agree with an independent FE
          (NGSolve, converged to ~0.3 %) within 3 %, the tip row included, where the standard mesh's
          point compliances are 1.5–7.3 % stiff (studies/fe_ngsolve_check.py --go-face 20 --go-height 12)."""
        if name not in FE_MESHES:
            raise InputError("ltca.fe_mesh", name, "one of " + ", ".join(f'"{m}"' for m in FE_MESHES))
        spec = cls(n_side=int(n_side))
        if name == "loop":
            n_face = int(min(12, max(6, math.ceil(2.5 * float(overlap_ratio) - 1e-9))))
            spec = cls(n_side=int(n_side), n_across=2, n_height=6, n_face=n_face)
        elif name == "fine":
            spec = cls(n_side=int(n_side), n_height=12, n_face=20)
        return spec if refinement == 1.0 else spec.refined(refinement)

    def key(self) -> dict:
        k = asdict(self)
        if not self.serendipity:  # the cache keys of the meshes from before the field
            del k["serendipity"]
        return k


def left_flank(outline_x, outline_y):
    """The left flank of a tooth outline (gear frame, centreline on +y; ordered from the middle of
    the left space over the tip to the middle of the right space): arc length s [m], radius r [m]
    and angle θ = atan2(x, y) [rad] (negative on the left) of the outline points from the last
    point on the root circle (where the flank leaves it) to the first point on the tip circle.
    Raises InputError when the radius does not rise monotonically (an undercut)."""
    x = np.asarray(outline_x, float)
    y = np.asarray(outline_y, float)
    if x.shape != y.shape or x.ndim != 1 or x.size < 8 or not np.all(np.isfinite(x) & np.isfinite(y)):
        raise InputError("outline", x.shape, "two finite 1-D arrays x, y of the same length (>= 8 points)", "m")
    r = np.hypot(x, y)
    th = np.arctan2(x, y)
    ra, rf = r.max(), r.min()
    tol = 1e-7 * ra
    i_tip = int(np.flatnonzero(r >= ra - tol)[0])
    i_root = int(np.flatnonzero(r[: i_tip + 1] <= rf + tol)[-1])
    r, th = r[i_root: i_tip + 1], th[i_root: i_tip + 1]
    if np.any(np.diff(r) < -tol):
        raise InputError("outline", "undercut", "a flank whose radius rises monotonically from root to tip",
                         reason="the left flank turns back towards the centre (undercut); the sector mesher "
                                "needs radial rows")
    if th[0] > 0 or th[-1] > 0:
        raise InputError("outline", "orientation", "a tooth with its centreline on +y, left flank at x < 0")
    ds = np.hypot(np.diff(r * np.sin(th)), np.diff(r * np.cos(th)))
    s = np.concatenate([[0.0], np.cumsum(ds)])
    keep = np.concatenate([[True], ds > 1e-12 * ra])
    return s[keep], np.maximum.accumulate(r[keep]), th[keep]


@dataclass(frozen=True)
class SectorMesh:
    """The hexahedral sector mesh and what the load cases need to find the flanks.

    mesh : skfem.MeshHex; spec : MeshSpec;
    rows_r : (n_height + 1,) radii of the tooth rows [m]; rows_theta : (n_height + 1,) θ_L of the
        rows [rad]; layers_z : (n_face + 1,) [m]; twist : κ [rad/m];
    flank_nodes : (2 n_side + 1, n_height + 1, n_face + 1) node indices of the left flank of each
        tooth (tooth m = index m + n_side); inner_radius [m]; pitch_angle τ [rad];
    flank_s, flank_r, flank_theta : the outline's left flank (:func:`left_flank`).

    The structure of the sweep (what :mod:`gearopt.fe.locate` uses to find points): hexahedron
    e = l · n_quads + q joins the transverse quadrilateral q at layers l and l + 1;
    quads : (n_quads, 4) 2-D node ids (a, b) = (0,0), (1,0), (0,1), (1,1) (a angular / across,
        b radial / up the tooth); body quads first, row-major (body row, angular column), then
        per tooth (tooth, row, column); body_r : (n_body + 1,) radii of the body rows [m];
    body_angles : angles of the body's node columns [rad] (the ring closes from the last back to
        the first + 2π).
    """

    mesh: object
    spec: MeshSpec
    rows_r: np.ndarray
    rows_theta: np.ndarray
    layers_z: np.ndarray
    twist: float
    flank_nodes: np.ndarray
    inner_radius: float
    pitch_angle: float
    flank_s: np.ndarray
    flank_r: np.ndarray
    flank_theta: np.ndarray
    quads: np.ndarray = None
    body_r: np.ndarray = None
    body_angles: np.ndarray = None

    def flank_theta_at(self, r):
        """θ_L at radius r [m] on the outline's flank (linear in the outline points)."""
        return np.interp(r, self.flank_r, self.flank_theta)

    def flank_direction_at(self, r):
        """The unit tangent of the outline's left flank at radius r [m], pointing up the flank, as
        its components (along e_r, along e_θ) in the polar basis of the point (e_θ towards +θ,
        i.e. towards the tooth centreline on the left flank): the outline's own tangent, second-order
        differences in arc length at its points (one-sided at the root and the tip point), linear
        between them. ``r`` is clamped to the flank's radii: the tip point's tangent is the
        flank's, not a chord towards the tip land."""
        s, rr, th = self.flank_s, self.flank_r, self.flank_theta
        x, y = rr * np.sin(th), rr * np.cos(th)
        dx, dy = np.gradient(x, s, edge_order=2), np.gradient(y, s, edge_order=2)
        cr, ct = (x * dx + y * dy) / rr, (y * dx - x * dy) / rr
        sq = np.interp(np.clip(r, rr[0], rr[-1]), rr, s)
        cr, ct = np.interp(sq, s, cr), np.interp(sq, s, ct)
        nrm = np.hypot(cr, ct)
        return cr / nrm, ct / nrm


def _grading(depth: float, n: int, top: float) -> np.ndarray:
    """n + 1 distances below the top, 0 .. depth, with the first interval ≈ ``top`` when the
    uniform spacing would be coarser (a power law, exponent clipped to [1, 3])."""
    u = np.linspace(0.0, 1.0, n + 1)
    if n == 1 or depth / n <= top:
        return depth * u
    gam = float(np.clip(math.log(top / depth) / math.log(1.0 / n), 1.0, 3.0))
    return depth * u**gam


def _angular_columns(th0: float, tau: float, spec: MeshSpec):
    """The angles of the body's node columns [rad] (the sector's teeth −n_side … n_side, each pitch
    land | tooth base | land, then with ``spec.ring`` the annulus closed by columns growing to
    ``ring_max_column``; the last column closes onto the first + 2π, not repeated), and the
    left land's, the tooth base's and one pitch's local angles."""
    na = spec.n_across
    # angular node list of one pitch at the top of the body (local angles), land | tooth base | land
    land = th0 + tau / 2
    base = np.linspace(th0, -th0, na + 1)
    if land < 1e-9 * tau:
        base = np.linspace(-tau / 2, tau / 2, na + 1)
        left = np.empty(0)
    else:
        n_land = max(1, int(round(land / ((-2 * th0) / na))))
        left = np.linspace(-tau / 2, th0, n_land + 1)[:-1]
    pitch = np.concatenate([left, base, -left[::-1]])  # from −τ/2 to +τ/2 inclusive
    teeth_idx = np.arange(-spec.n_side, spec.n_side + 1)
    ang = np.concatenate([m * tau + (pitch if j == 0 else pitch[1:]) for j, m in enumerate(teeth_idx)])
    if spec.ring:  # close the annulus: angular columns growing from the sector's spacing to ≤ 22.5°
        a_end, d = float(ang[-1]), float(ang[-1] - ang[-2])
        d_max = max(spec.ring_max_column, d)
        half = []
        a = a_end
        while True:
            d = min(d * spec.ring_growth, d_max)
            if a + d >= math.pi - 0.5 * d:
                break
            a += d
            half.append(a)
        half = np.array(half)
        ang = np.concatenate([ang, half, [math.pi], 2 * math.pi - half[::-1]])
    return ang, left, base, pitch


def _quads(body_id, tooth_id, n_ang: int, ring: bool) -> np.ndarray:
    """(n_quads, 4) corner ids (a, b) = (0,0), (1,0), (0,1), (1,1) (a angular, b radial) of the
    body grid's quadrilaterals (row-major; closed round with ``ring``), then each tooth's."""
    quads = []
    nb = body_id.shape[0] - 1
    for jb in range(nb):
        for a in range(n_ang if ring else n_ang - 1):
            a1 = (a + 1) % n_ang
            quads.append((body_id[jb, a], body_id[jb, a1], body_id[jb + 1, a], body_id[jb + 1, a1]))
    for ids in tooth_id:
        nh, na = ids.shape[0] - 1, ids.shape[1] - 1
        for k in range(nh):
            for a in range(na):
                quads.append((ids[k, a], ids[k, a + 1], ids[k + 1, a], ids[k + 1, a + 1]))
    return np.array(quads, dtype=np.int64)


def _sweep(X, Y, q, face_width: float, twist: float, nf: int):
    """The 3-D nodes (3, (nf + 1) n2) and hexahedra (8, nf n_quads) of the transverse mesh (X, Y, quads
    q) swept over 0 … b in ``nf`` layers, each layer turned by κz."""
    n2 = X.size
    zl = np.linspace(0.0, face_width, nf + 1)
    phi = twist * zl
    c, sn = np.cos(phi), np.sin(phi)
    P = np.empty((3, (nf + 1) * n2))
    for l in range(nf + 1):
        sl = slice(l * n2, (l + 1) * n2)
        P[0, sl] = X * c[l] - Y * sn[l]
        P[1, sl] = X * sn[l] + Y * c[l]
        P[2, sl] = zl[l]
    # skfem's hexahedron vertex order in (a, b, c) bits: 000, 001, 010, 100, 011, 101, 110, 111
    q00, q10, q01, q11 = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    T = []
    for l in range(nf):
        o0, o1 = l * n2, (l + 1) * n2
        T.append(np.stack([q00 + o0, q00 + o1, q01 + o0, q10 + o0, q01 + o1, q10 + o1, q11 + o0, q11 + o1]))
    return P, np.concatenate(T, axis=1), zl


def sector_mesh(outline_x, outline_y, teeth: int, face_width: float, twist: float, inner_radius: float,
                spec: MeshSpec = MeshSpec()) -> SectorMesh:
    """Build the :class:`SectorMesh` of a gear (module docstring).

    Parameters
    ----------
    outline_x, outline_y : closed outline of one tooth [m] (:func:`left_flank` for the ordering).
    teeth : z; face_width : b [m]; twist : κ = tan βb / rb [rad/m] (0 for spur gears);
    inner_radius : the support radius before the ``spec.body_depth`` cap [m] (the bore radius, or
        the shaft radius of a solid blank); spec : :class:`MeshSpec`.
    """
    from skfem import MeshHex

    z = int(teeth)
    if z < 2 * spec.n_side + 2:
        raise InputError("teeth", z, f"at least {2 * spec.n_side + 2} teeth for a sector with {spec.n_side} neighbours each side")
    if not (face_width > 0):
        raise InputError("face_width", face_width, "a face width > 0", "m")
    s, r, th = left_flank(outline_x, outline_y)
    tau = 2 * math.pi / z
    rs, ra = float(r[0]), float(r[-1])
    r_in = float(inner_radius) if spec.ring else max(float(inner_radius), rs - spec.body_depth * tau * rs)
    if not (0 <= r_in < rs):
        raise InputError("inner_radius", inner_radius, "a support radius below the root circle", "m")
    # tooth rows: half arc-length, half radius spacing
    nh = spec.n_height
    u = np.linspace(0.0, 1.0, nh + 1)
    s_of_r = np.interp(rs + u * (ra - rs), r, s)
    s_rows = 0.5 * (u * s[-1] + s_of_r)
    s_rows[0], s_rows[-1] = 0.0, s[-1]
    rows_r = np.interp(s_rows, s, r)
    rows_th = np.interp(s_rows, s, th)
    if np.any(np.diff(rows_r) <= 0):
        raise InputError("outline", "flat flank", "a flank whose radius rises strictly between mesh rows")
    na = spec.n_across
    ang, left, base, pitch = _angular_columns(float(rows_th[0]), tau, spec)
    n_t = 2 * spec.n_side + 1
    teeth_idx = np.arange(-spec.n_side, spec.n_side + 1)
    n_ang = ang.size
    per = pitch.size - 1
    base_cols = [j * per + left.size + np.arange(na + 1) for j in range(n_t)]
    # body rows (from r_in up to rs), top row height ≈ the first tooth row
    depth = rs - r_in
    d = _grading(depth, spec.n_body, float(rows_r[1] - rows_r[0]))
    body_r = rs - d[::-1]
    nb = spec.n_body
    # 2-D nodes: body grid (nb+1) × n_ang, then per tooth rows 1..nh × (na+1)
    X = [np.outer(body_r, np.sin(ang)).ravel()]
    Y = [np.outer(body_r, np.cos(ang)).ravel()]
    body_id = np.arange((nb + 1) * n_ang).reshape(nb + 1, n_ang)
    nxt = body_id.size
    tooth_id = []
    xi = np.linspace(0.0, 1.0, na + 1)
    for j, m in enumerate(teeth_idx):
        ids = np.empty((nh + 1, na + 1), dtype=np.int64)
        ids[0] = body_id[nb, base_cols[j]]
        tha = m * tau + rows_th[1:, None] * (1 - 2 * xi[None, :])
        X.append((rows_r[1:, None] * np.sin(tha)).ravel())
        Y.append((rows_r[1:, None] * np.cos(tha)).ravel())
        ids[1:] = nxt + np.arange(nh * (na + 1)).reshape(nh, na + 1)
        nxt += nh * (na + 1)
        tooth_id.append(ids)
    X, Y = np.concatenate(X), np.concatenate(Y)
    q = _quads(body_id, tooth_id, n_ang, spec.ring)  # columns: (0,0), (1,0), (0,1), (1,1) in (a, b)
    nf = spec.n_face
    n2 = X.size
    P, T, zl = _sweep(X, Y, q, face_width, twist, nf)
    mesh = MeshHex(P, T)
    flank = np.stack([ids[:, 0] for ids in tooth_id])  # (n_t, nh + 1) 2-D ids of the left flank
    flank_nodes = flank[:, :, None] + (np.arange(nf + 1) * n2)[None, None, :]
    return SectorMesh(mesh=mesh, spec=spec, rows_r=rows_r, rows_theta=rows_th, layers_z=zl, twist=float(twist),
                      flank_nodes=flank_nodes, inner_radius=r_in, pitch_angle=tau, flank_s=s, flank_r=r,
                      flank_theta=th, quads=q, body_r=body_r, body_angles=ang)
