"""The FE influence mapped onto the LTCA points (gearopt.fe.ltca_fe) and its per-process memo.

Reference: an independent evaluation of F = W S Wᵀ in the test, entry by entry — scipy's
bilinear RegularGridInterpolator over the FE flank grid's roll distances of each gear's tooth
block, at the orientation of the module docstring of gearopt.fe.ltca_fe (pinion: ρ = s,
z = b − w, FE tooth −k; gear: ρ = L − s, z = w, FE tooth +k) — against the vectorised gathers.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("skfem")

ROOT = Path(__file__).resolve().parents[1]
COARSE = dict(n_across=2, n_height=3, n_body=1, n_face=3)


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    from gearopt.config import load_input
    from gearopt.fe.ltca_fe import pair_influence
    from gearopt.fe.mesh3d import MeshSpec
    from gearopt.geometry import operating_point, pair_geometry
    from gearopt.ltca.cycle import prepare_cycle

    inp = load_input(ROOT / "data" / "seed_pair.toml")
    g = pair_geometry(inp)
    op = operating_point(inp, g)
    d = tmp_path_factory.mktemp("fe-map")
    spec = MeshSpec(**COARSE)
    pi = pair_influence(inp, g, 6, spec=spec, n_roll=4, cache_dir=d)
    prep = prepare_cycle(inp, g, op, n_positions=8, n_points=6, model="potential_energy")
    return inp, g, spec, pi, prep, d


def _reference_entry(pi, g, grid, gpos, p, q) -> float:
    from scipy.interpolate import RegularGridInterpolator

    G, nb, m = grid.roll.shape
    (ap, ip), (aq, iq) = divmod(p, m), divmod(q, m)
    s = grid.roll[gpos]
    w = np.asarray(grid.face, float)
    k = np.asarray(grid.pair_offset, int)
    b, L = g.effective_face_width, g.line_of_action_length
    total = 0.0
    for fi, rho, zz, tooth in ((pi.pinion, lambda a, i: s[a, i], lambda i: b - w[i], lambda a: -k[a]),
                               (pi.gear, lambda a, i: L - s[a, i], lambda i: w[i], lambda a: k[a])):
        off = tooth(ap) - tooth(aq)
        if abs(off) > fi.n_side:
            continue
        jp = int(np.argmin(np.abs(fi.z - zz(ip))))
        jq = int(np.argmin(np.abs(fi.z - zz(iq))))
        assert np.isclose(fi.z[jp], zz(ip)) and np.isclose(fi.z[jq], zz(iq))  # the LTCA faces are the FE's
        block = fi.S[off + fi.n_side][:, jp, :, jq]
        x = [np.clip(rho(ap, ip), fi.rho[0], fi.rho[-1]), np.clip(rho(aq, iq), fi.rho[0], fi.rho[-1])]
        total += float(RegularGridInterpolator((fi.rho, fi.rho), block)([x])[0])
    return total


def test_mapping_matches_an_independent_bilinear_interpolation(setup):
    from gearopt.fe.ltca_fe import masked_structural, structural_matrix

    inp, g, spec, pi, prep, d = setup
    grid = prep.grid
    F = structural_matrix(pi, g, grid)
    G, N = F.shape[:2]
    rng = np.random.default_rng(3)
    picks = [(int(a), int(b), int(c)) for a, b, c in zip(rng.integers(0, G, 40), rng.integers(0, N, 40),
                                                          rng.integers(0, N, 40))]
    picks += [(1, i, i) for i in range(0, N, 5)]  # diagonals, and across the pairs
    scale = np.abs(F).max()
    for gpos, p, q in picks:
        assert F[gpos, p, q] == pytest.approx(_reference_entry(pi, g, grid, gpos, p, q), rel=1e-9, abs=1e-12 * scale)
    # the compacted path (only between potential contacts) equals the full matrix, masked
    mask = prep.potential
    np.testing.assert_allclose(structural_matrix(pi, g, grid, mask), masked_structural(F, mask), rtol=1e-13, atol=0)
    Fm = masked_structural(F, mask)
    off = ~mask.reshape(G, N)
    assert np.all(Fm[off[:, :, None] & ~np.eye(N, dtype=bool)] == 0)  # decoupled, SPD
    assert np.all(np.linalg.eigvalsh(Fm) > 0)


def test_memo_serves_later_designs_without_the_disk_and_is_keyed_exactly(setup, tmp_path, monkeypatch):
    from gearopt.fe.ltca_fe import masked_structural, structural_matrix
    from gearopt.ltca import fe_flexibility
    from gearopt.ltca.fe_flexibility import fe_structural

    inp, g, spec, pi, prep, d = setup
    grid, mask = prep.grid, prep.potential
    kw = dict(spec=spec, n_roll=4)
    fe_flexibility.clear_memo()
    F1, st1 = fe_structural(inp, g, grid, cache_dir=d, mask=mask, **kw)
    assert st1 == ("hit", "hit")
    expect = structural_matrix(pi, g, grid, mask)
    np.testing.assert_allclose(F1, expect, rtol=1e-13, atol=0)
    # a second design (another mask: one potential contact fewer) is served from memory: it
    # reads no cache entry (they are moved away), and gets its own mask applied
    entries = sorted((d / "fe-influence").glob("*.npz"))
    assert len(entries) == 2
    away = tmp_path / "away"
    away.mkdir()
    for e in entries:
        shutil.move(e, away / e.name)
    try:
        m2 = mask.copy()
        m2[0][np.unravel_index(np.flatnonzero(m2[0])[0], m2[0].shape)] = False
        F2, st2 = fe_structural(inp, g, grid, cache_dir=d, mask=m2, **kw)
        assert st2 == ("memory", "memory")
        np.testing.assert_allclose(F2, structural_matrix(pi, g, grid, m2), rtol=1e-13, atol=0)
        assert not np.array_equal(F2, F1)
        # the memo's array is not handed out for writing
        F2[0, 0, 0] = -1.0
        F3, _ = fe_structural(inp, g, grid, cache_dir=d, mask=mask, **kw)
        np.testing.assert_array_equal(F3, F1)
        # the key holds the cache folder: the same entries in another folder are read from there
        other = tmp_path / "other"
        (other / "fe-influence").mkdir(parents=True)
        for e in entries:
            shutil.copy(away / e.name, other / "fe-influence" / e.name)
        assert fe_structural(inp, g, grid, cache_dir=other, mask=mask, **kw)[1] == ("hit", "hit")
        # ... and the points mapped: a mask reaching outside the zone of action is mapped anew
        wide = np.ones_like(mask)
        Fw, stw = fe_structural(inp, g, grid, cache_dir=other, mask=wide, **kw)
        assert stw == ("hit", "hit")
        np.testing.assert_allclose(Fw, masked_structural(structural_matrix(pi, g, grid), wide), rtol=1e-13, atol=0)
        # a memo budget smaller than one entry keeps nothing
        monkeypatch.setattr(fe_flexibility, "MAPPED_MEMO_BYTES", 0)
        fe_flexibility.clear_memo()
        for _ in range(2):
            assert fe_structural(inp, g, grid, cache_dir=other, mask=mask, **kw)[1] == ("hit", "hit")
    finally:
        for e in entries:
            if not e.exists():
                shutil.move(away / e.name, e)
        fe_flexibility.clear_memo()


def test_dense_solve_on_the_potential_contacts_equals_the_full_system(setup):
    """The compacted dense solve against the active set on the whole (uncompacted) F + H."""
    from gearopt.fe.ltca_fe import structural_matrix
    from gearopt.ltca.active_set import active_set
    from gearopt.ltca.cycle import tangent_stiffness
    from gearopt.ltca.qp_dense import solve_dense_positions
    from gearopt.ltca.flexibility import hertz_point_compliance

    inp, g, spec, pi, prep, d = setup
    G, nb, m = prep.grid.roll.shape
    N = nb * m
    P = prep.op.normal_load
    H = hertz_point_compliance(prep.fm, 5e4, prep.radius, prep.h1, prep.h2, prep.grid.segment_length)
    z = prep.separation + 1e-7 * np.linspace(0, 1, m)  # a lead slope: not every potential point in contact
    Fs = structural_matrix(pi, g, prep.grid)
    F = Fs.copy()
    F[:, np.arange(N), np.arange(N)] += H.reshape(G, N)
    ref = active_set(F[:, None], z.reshape(G, 1, N), prep.potential.reshape(G, 1, N), P)
    assert ref.converged.all()
    for solver in ("fast", "clarabel", "cvxpy"):  # the interior-point ones (dense Clarabel, cvxpy) at 1e-9
        ip = solver != "fast"
        p, delta, gap, _, kt, fb = solve_dense_positions(Fs, H, z, prep.potential, P, solver, {})
        assert fb == ()
        assert 0 < (p > 0).sum() < prep.potential.sum()
        np.testing.assert_allclose(delta, ref.delta, rtol=1e-7 if ip else 1e-12)
        np.testing.assert_allclose(p.reshape(G, 1, N), ref.p, rtol=0, atol=(1e-6 if ip else 1e-10) * P)
        assert np.all(p[~prep.potential] == 0) and np.all(gap[~prep.potential] == 0)
        np.testing.assert_allclose(kt, tangent_stiffness(F[:, None], (p > 0).reshape(G, 1, N)),
                                   rtol=1e-6 if ip else 1e-10)


def test_gear_matrix_couples_the_teeth_up_to_n_side_by_rotational_periodicity():
    """A synthetic FlankInfluence (n_side 2, 2 roll × 2 face points, A[d] decaying with |d| and
    not reciprocal): the mapped entry between points on teeth a and b is S[a − b] (the influence
    of tooth 0 on tooth a − b; S[−d] = S[d]ᵀ), teeth more than n_side apart are uncoupled, and
    the mapped matrix is symmetric."""
    from gearopt.fe.influence import FlankInfluence
    from gearopt.fe.ltca_fe import gear_matrix

    ns = 2
    rho, z = np.array([0.0, 1.0]), np.array([0.25, 0.75])
    rng = np.random.default_rng(5)
    A = np.stack([(10.0 - abs(d)) * (1 + 0.1 * rng.random((2, 2, 2, 2))) for d in range(-ns, ns + 1)])
    fi = FlankInfluence(rho=rho, z=z, A=A, depth=np.ones(2), n_dofs=1, n_elements=1)
    S = fi.S.reshape(2 * ns + 1, 4, 4)
    assert all(np.allclose(S[ns - d], S[ns + d].T) for d in range(ns + 1))
    teeth = np.array([[0, 1, 2, 3, 0, 3, -1]])
    r = np.array([[0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0]])
    zf = np.array([[0.25, 0.75, 0.25, 0.75, 0.75, 0.25, 0.25]])
    F = gear_matrix(fi, r, zf, teeth)[0]
    np.testing.assert_allclose(F, F.T, rtol=0, atol=1e-14)
    flat = (r * 2 + (zf > 0.5)).astype(int)[0]  # the grid index (roll-major) of each point
    for p in range(r.shape[1]):
        for q in range(r.shape[1]):
            d = teeth[0, p] - teeth[0, q]
            ref = 0.0 if abs(d) > ns else S[d + ns, flat[p], flat[q]]
            assert F[p, q] == pytest.approx(ref, abs=1e-12), (p, q)
    assert F[0, 2] != 0 and F[0, 3] == 0 and F[1, 6] != 0 and F[3, 6] == 0  # |Δtooth| 2 coupled, 3 and 4 not


def test_axial_load_patches_are_a_partition_of_unity_carrying_unit_force():
    """gearopt.fe.influence.patch_axial: each case carries a unit force, and the cases of a grid of
    spacing Δ together are a uniform line load, with and without the axial smoothing (the parts
    beyond the face ends mirrored back): the summed density's cosine coefficients on [0, b]
    (a complete basis there) vanish for k = 1 … 8, and its integral is 1; the cosines are even
    about both face ends, so the mirroring leaves the integrands smooth and the Gauss rule exact
    to round-off."""
    from gearopt.fe.influence import patch_axial

    b, n = 1.0, 10
    dz = b / n
    z = (np.arange(n) + 0.5) * dz
    for w in (0.0, 0.05, 0.1, 0.23):
        q, wt = patch_axial(z, dz, b, w)
        np.testing.assert_allclose(wt.sum(axis=1), 1.0, rtol=1e-13)
        assert np.all((q >= 0) & (q <= b))
        assert wt.sum() * dz == pytest.approx(1.0, rel=1e-12)
        for k in range(1, 9):
            assert abs((wt * np.cos(k * np.pi * q / b)).sum() * dz) < 1e-6, (w, k)


def test_fe_sector_holds_every_two_teeth_in_contact_at_once():
    """gearopt.fe.ltca_fe.neighbour_teeth: the [ltca] fe_neighbour_teeth default is MeshSpec's; it
    is raised to the grid's largest tooth distance (n_pairs − 1) and capped by the smaller gear's
    teeth (the sector needs 2 n_side + 2)."""
    from types import SimpleNamespace

    from gearopt.config import LtcaInput
    from gearopt.fe.ltca_fe import neighbour_teeth
    from gearopt.fe.mesh3d import MeshSpec

    assert LtcaInput().fe_neighbour_teeth == MeshSpec().n_side == 2
    g = SimpleNamespace(teeth=np.array([23, 67]))
    for offsets, ns, ref in (((0, 1, 2), 2, 2), ((0, 1), 2, 2), ((-1, 0, 1, 2), 2, 3), ((0, 1, 2, 3, 4), 1, 4),
                             ((0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11), 2, 10)):
        assert neighbour_teeth(g, SimpleNamespace(pair_offset=np.array(offsets)), ns) == ref
    assert neighbour_teeth(SimpleNamespace(teeth=np.array([7, 30])), SimpleNamespace(pair_offset=np.arange(4)), 2) == 2


def test_bodies_memo_is_keyed_by_the_torque_and_the_shafts_the_default_bore_is_sized_for():
    """The per-process memo of the FE bodies (gearopt.ltca.fe_flexibility._bodies_of) serves a design
    only the bodies computed for its own default bore: two inputs that differ only in their torque
    (no bore given: the bore is the shaft seat sized for the file's torque, gearopt.blank.pair_bores)
    get the bores gear_bodies gives each of them alone. (It was keyed by the gears' sections only:
    a study's scenarios at 9e4 N·m then read bodies of another torque, tests/test_scenario_sharing.py.)"""
    import copy

    from gearopt.config import parse_input, read_toml
    from gearopt.fe.ltca_fe import gear_bodies
    from gearopt.fe.mesh3d import MeshSpec
    from gearopt.geometry import pair_geometry
    from gearopt.ltca import fe_flexibility

    raw = read_toml(ROOT / "data" / "seed_pair.toml")
    light, heavy = copy.deepcopy(raw), copy.deepcopy(raw)
    for d, torque in ((light, 40.0), (heavy, 9.0e4)):
        d["operating"].pop("input_torque_Nm", None)
        d["operating"]["output_torque_Nm"] = torque
    spec = MeshSpec.preset("loop")
    fe_flexibility.clear_memo()
    radii = []
    for d in (light, heavy, light):
        inp = parse_input(d, str(ROOT / "data"))
        g = pair_geometry(inp)
        bodies = fe_flexibility._bodies_of(inp, g, spec, 4, 6)[0]
        alone = gear_bodies(inp, g)
        assert [b.inner_radius for b in bodies] == [b.inner_radius for b in alone]
        radii.append(bodies[0].inner_radius)
    assert radii[1] > radii[0] == radii[2]  # the heavy torque's shaft seat is larger
    fe_flexibility.clear_memo()
