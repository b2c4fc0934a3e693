"""3-D FE influence coefficients (gearopt.fe) and the LTCA model "fe", on coarse meshes.

References are independent calculations in the tests: skfem's own elasticity form (the
vectorised assembly), Timoshenko beam theory (the element, assembly, supports and solver), the
shoelace area of the sector outline (the mesher), the straight generators of the involute
helicoid (the orientation mapping), the slice model (mean mesh stiffness within its accuracy) and
the dense Clarabel QP (the active-set path on the dense F).
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("skfem")

ROOT = Path(__file__).resolve().parents[1]
SEED = ROOT / "data" / "seed_pair.toml"
COARSE = dict(n_across=2, n_height=4, n_body=2, n_face=4)


@pytest.fixture(scope="module")
def seed():
    from gearopt.config import load_input
    from gearopt.geometry import operating_point, pair_geometry

    inp = load_input(SEED)
    g = pair_geometry(inp)
    return inp, g, operating_point(inp, g)


@pytest.fixture(scope="module")
def bodies(seed):
    from gearopt.fe.ltca_fe import gear_bodies

    return gear_bodies(seed[0], seed[1])


def test_vectorised_assembly_equals_skfem_linear_elasticity():
    from skfem import Basis, ElementHex1, ElementHex2, ElementVector, MeshHex, asm
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    from gearopt.fe.influence import elastic_stiffness

    m = MeshHex.init_tensor(np.linspace(0, 1, 3), np.linspace(0, 1, 3) ** 1.3, np.linspace(0, 0.5, 2))
    m = m.translated((0.1, 0.0, 0.0))
    for el in (ElementHex1(), ElementHex2()):
        sb = Basis(m, el, intorder=5)
        ref = asm(linear_elasticity(*lame_parameters(2.1e11, 0.3)), Basis(m, ElementVector(el), intorder=5))
        K = elastic_stiffness(sb, 2.1e11, 0.3)
        assert abs(K - ref).max() <= 1e-12 * abs(ref).max()


def test_one_layer_sweep_assembly_equals_the_general_assembly_in_the_node_frames(seed, bodies):
    """gearopt.fe.sweep_assembly (one layer's element matrices in node frames turned by κz, tiled
    along the face) against elastic_stiffness on the whole mesh turned into those frames (Qᵀ K Q,
    clamp removed): helical pinion and gear, quadratic and linear hexes, the ring and the sector
    with roller supports; and the whole influence build by both assemblies (solver round-off)."""
    from skfem import Basis, ElementHex1, ElementHex2

    import gearopt.fe.sweep_assembly as sa
    from gearopt.fe.influence import elastic_stiffness, flank_influence
    from gearopt.fe.ltca_fe import flank_grids
    from gearopt.fe.mesh3d import MeshSpec, sector_mesh

    small = dict(n_across=2, n_height=3, n_body=2)
    for bd in bodies:
        assert bd.twist != 0
        for spec in (MeshSpec(n_face=3, **small), MeshSpec(n_face=2, order=1, **small)):
            sm = sector_mesh(bd.outline_x, bd.outline_y, bd.teeth, bd.face_width, bd.twist, bd.inner_radius, spec)
            sb = Basis(sm.mesh, ElementHex2() if spec.order == 2 else ElementHex1(), intorder=2 * spec.order + 1)
            K = elastic_stiffness(sb, bd.youngs_modulus, bd.poisson_ratio)
            clamp = sm.mesh.facets_satisfying(lambda x: np.hypot(x[0], x[1]) < sm.inner_radius * (1 + 1e-9))
            fixed = np.unique(sb.get_dofs(clamp).all())
            st = sa.sweep_stiffness(sm, sb, bd.youngs_modulus, bd.poisson_ratio, fixed)
            assert st.K.shape[0] == 3 * (sb.N - fixed.size) and not np.isin(st.free // 3, fixed).any()
            assert abs(st.Qf.T @ K @ st.Qf - st.K).max() <= 1e-12 * abs(K).max()
            assert st.trace == pytest.approx(K.diagonal().sum(), rel=1e-12)
    rhos, z = flank_grids(seed[1], 6)
    orig = sa.supports_sweep
    for spec in (MeshSpec(n_face=3, **small), MeshSpec(n_face=3, ring=False, **small)):
        new = flank_influence(bodies[1], rhos[1], z, spec, solver="superlu")
        try:
            sa.supports_sweep = lambda sb: False  # the general assembly
            old = flank_influence(bodies[1], rhos[1], z, spec, solver="superlu")
        finally:
            sa.supports_sweep = orig
        assert abs(new.A - old.A).max() <= 1e-8 * abs(old.A).max()


def test_quadratic_hexes_reproduce_a_timoshenko_cantilever():
    """Tip deflection of a clamped steel cantilever (10 × 1 × 1, end shear load) against
    Timoshenko beam theory PL³/(3EI) + PL/(κGA), κ = 10(1+ν)/(12+11ν) (Cowper 1966)."""
    from scipy import sparse
    from skfem import Basis, ElementHex2, ElementVector, MeshHex

    from gearopt.fe.influence import elastic_stiffness
    from gearopt.fe.solvers import factorise

    L, h, E, nu, P = 10.0, 1.0, 2.0e11, 0.3, 1.0
    m = MeshHex.init_tensor(np.linspace(0, L, 11), np.linspace(0, h, 3), np.linspace(0, h, 3))
    sb = Basis(m, ElementHex2(), intorder=5)
    vb = Basis(m, ElementVector(ElementHex2()), quadrature=sb.quadrature)
    K = elastic_stiffness(sb, E, nu)
    fixed = vb.get_dofs(m.facets_satisfying(lambda x: x[0] < 1e-9)).all()
    free = np.setdiff1d(np.arange(vb.N), fixed)
    # the end load as a uniform shear traction on the end face (consistent nodal loads)
    pts = np.stack(np.meshgrid([L * (1 - 1e-9)], np.linspace(0.05, 0.95, 10) * h, np.linspace(0.05, 0.95, 10) * h,
                               indexing="ij")).reshape(3, -1)
    Pr = vb.probes(pts).tocsr()
    n = pts.shape[1]
    f = np.asarray(Pr[n:2 * n].sum(axis=0)).ravel() * (P / n)  # y component
    u = np.zeros(vb.N)
    u[free] = factorise(sparse.csr_matrix(K)[free][:, free], "sparse").solve(f[free])
    tip = float((Pr[n:2 * n] @ u).mean())
    I, A, G = h**4 / 12, h * h, E / (2 * (1 + nu))
    kappa = 10 * (1 + nu) / (12 + 11 * nu)
    ref = P * L**3 / (3 * E * I) + P * L / (kappa * G * A)
    assert tip == pytest.approx(ref, rel=0.02)


@pytest.mark.parametrize("ring", [False, True])
def test_sector_mesh_fills_the_sector_outline(bodies, ring):
    """The summed element volumes equal b × the shoelace area of the transverse sector (the
    2 n_side + 1 tooth outlines, the radial cuts, the support arc), to the mesh's sampling of the outline; with
    the ring, plus the toothless annulus outside the sector (r_in to r_f), whose chords over the
    ring's angular columns (≤ RING_MAX_COLUMN = 22.5° each) lose at most RING_MAX_COLUMN²/6 of its
    area."""
    from skfem import Basis, ElementHex1

    from gearopt.fe.mesh3d import RING_MAX_COLUMN, MeshSpec, sector_mesh

    bd = bodies[0]
    spec = MeshSpec(n_across=4, n_height=12, n_body=3, n_face=2, order=1, ring=ring)
    sm = sector_mesh(bd.outline_x, bd.outline_y, bd.teeth, bd.face_width, bd.twist, bd.inner_radius, spec)
    vol = float(Basis(sm.mesh, ElementHex1()).dx.sum())
    tau = sm.pitch_angle
    ns = spec.n_side
    xs, ys = [], []
    for mt in range(-ns, ns + 1):
        c, s = math.cos(-mt * tau), math.sin(-mt * tau)  # tooth m at +m τ clockwise from +y
        xs.append(c * bd.outline_x - s * bd.outline_y)
        ys.append(s * bd.outline_x + c * bd.outline_y)
    arc = np.linspace((ns + 0.5) * tau, -(ns + 0.5) * tau, 200)
    X = np.concatenate(xs + [sm.inner_radius * np.sin(arc)])
    Y = np.concatenate(ys + [sm.inner_radius * np.cos(arc)])
    area = 0.5 * abs(np.dot(X, np.roll(Y, -1)) - np.dot(Y, np.roll(X, -1)))
    assert sm.mesh.t.shape[1] > 0 and np.all(Basis(sm.mesh, ElementHex1()).dx > 0)  # no inverted element
    if not ring:
        assert sm.inner_radius > bd.inner_radius  # capped at 1.5 pitches below the root
        assert vol == pytest.approx(area * bd.face_width, rel=3e-3)
        return
    assert sm.inner_radius == bd.inner_radius  # the whole body down to the bore
    rf = float(np.hypot(bd.outline_x, bd.outline_y).min())
    ann = 0.5 * (2 * math.pi - (2 * ns + 1) * tau) * (rf**2 - sm.inner_radius**2)
    out = vol / bd.face_width - area  # the mesh's annulus outside the sector
    assert ann * (1 - RING_MAX_COLUMN**2 / 6) <= out <= ann * (1 + 1e-3)


def test_left_flank_generator_is_a_straight_line(seed, bodies):
    """On the FE model (counter-clockwise twist, left flank) the contact lines are the straight
    generators ρ = ρ0 + z tan βb (the orientation the LTCA mapping relies on, gearopt.fe.ltca_fe)."""
    from gearopt.fe.influence import flank_point
    from gearopt.fe.mesh3d import MeshSpec, sector_mesh

    bd = bodies[0]
    sm = sector_mesh(bd.outline_x, bd.outline_y, bd.teeth, bd.face_width, bd.twist, bd.inner_radius,
                     MeshSpec(**COARSE))
    z = np.linspace(0, bd.face_width, 9)
    tb = bd.twist * bd.base_radius
    rho0 = 0.5 * (seed[1].roll_A + seed[1].roll_E)  # on the involute (the active profile)
    for sgn, straight in ((1, True), (-1, False)):
        p, _ = flank_point(sm, bd.base_radius, rho0 + sgn * (z - z.mean()) * tb, z)
        d = p - p[:, :1]
        u = d[:, -1] / np.linalg.norm(d[:, -1])
        off = np.linalg.norm(d - np.outer(u, u @ d), axis=0).max()
        assert (off < 2e-7) == straight, off


def _involute_helicoid_normal(base_radius, twist, p):
    """Outward normal of a left flank's involute helicoid at p (3, n), constructed independently of
    the FE's outline: in the section turned by κz the normal line is tangent to the base circle (at
    polar angle θ_P + α_r), and the normal is perpendicular to the helix through p."""
    x, y, z = p
    ph = twist * z
    xs, ys = x * np.cos(ph) + y * np.sin(ph), -x * np.sin(ph) + y * np.cos(ph)
    th = np.arctan2(xs, ys)
    a = np.arccos(base_radius / np.hypot(xs, ys))
    nx, ny = xs - base_radius * np.sin(th + a), ys - base_radius * np.cos(th + a)
    nx, ny = nx * np.cos(ph) - ny * np.sin(ph), nx * np.sin(ph) + ny * np.cos(ph)
    n = np.stack([nx, ny, twist * (nx * y - ny * x)])
    return n / np.linalg.norm(n, axis=0)


@pytest.mark.parametrize("pair", ["seed", "D", "E"])
def test_every_load_normal_is_the_flank_normal_tip_row_included(pair):
    """The FE's load and read-out normals (influence.flank_point, as the build calls it) on the flank
    grid of ``--model fe`` (SAP to the tip row) of each gear, teeth −2 … 2, against the exact normal of
    the involute helicoid: < 0.5° everywhere (the clamped central difference of the outline's angle
    tilted the tip row by 11–14°). Seed (β 15°), hold-out D (spur), hold-out E (β 25°)."""
    import tomllib

    from gearopt.config import parse_input
    from gearopt.fe.influence import flank_point
    from gearopt.fe.ltca_fe import flank_grids, gear_bodies
    from gearopt.fe.mesh3d import MeshSpec, sector_mesh
    from gearopt.geometry import pair_geometry

    f = SEED if pair == "seed" else ROOT / "studies" / "holdout_pairs" / f"{pair}.toml"
    inp = parse_input(tomllib.loads(f.read_text()), f.parent)
    g = pair_geometry(inp)
    rhos, z = flank_grids(g, 6)
    for i, bd in enumerate(gear_bodies(inp, g)):
        assert bd.form_radius is not None
        sm = sector_mesh(bd.outline_x, bd.outline_y, bd.teeth, bd.face_width, bd.twist, bd.inner_radius,
                         MeshSpec(**COARSE))
        RR, ZZ = np.meshgrid(rhos[i], z, indexing="ij")
        assert abs(np.sqrt(bd.base_radius**2 + rhos[i][-1] ** 2) - np.hypot(bd.outline_x, bd.outline_y).max()) \
            < 1e-9, "the grid's last row is the tip"
        for form_radius in (bd.form_radius, None):  # the involute's tangent, and the outline's own
            for m in range(-2, 3):
                p, n = flank_point(sm, bd.base_radius, RR.ravel(), ZZ.ravel(), tooth=m, form_radius=form_radius)
                a = m * sm.pitch_angle  # tooth m sits at +m·τ (clockwise): turn it back to tooth 0
                c, s = math.cos(a), math.sin(a)
                ne = _involute_helicoid_normal(bd.base_radius, bd.twist,
                                               np.stack([c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]]))
                ne = np.stack([c * ne[0] + s * ne[1], -s * ne[0] + c * ne[1], ne[2]])
                ang = np.degrees(np.arccos(np.clip(np.sum(n * ne, axis=0), -1, 1)))
                assert ang.max() < 0.5, (pair, i, m, form_radius, ang.reshape(RR.shape).max(axis=1))


@pytest.fixture(scope="module")
def coarse_influence(seed, bodies, tmp_path_factory):
    from gearopt.fe.ltca_fe import pair_influence
    from gearopt.fe.mesh3d import MeshSpec

    d = tmp_path_factory.mktemp("fecache")
    return pair_influence(seed[0], seed[1], 6, spec=MeshSpec(**COARSE), n_roll=4, cache_dir=d), d


def test_influence_is_reciprocal_and_decays_to_the_neighbours(coarse_influence):
    pi, _ = coarse_influence
    for fi in (pi.pinion, pi.gear):
        n = fi.rho.size * fi.z.size
        ns = fi.n_side
        assert ns == 2 and fi.A.shape[0] == 2 * ns + 1
        A = fi.A.reshape(2 * ns + 1, n, n)
        # Maxwell–Betti up to the surface/depth offset of loads and responses: the loaded tooth's
        # own block, and by rotational periodicity the influence of tooth 0 on tooth +d equals that
        # of tooth −d on tooth 0 (A[+d] ≈ A[−d]ᵀ)
        for d in range(ns + 1):
            assert np.abs(A[ns + d] - A[ns - d].T).max() < 0.1 * np.abs(A[ns + d]).max(), d
        S = fi.S.reshape(2 * ns + 1, n, n)
        assert np.allclose(S[ns], S[ns].T)
        assert all(np.allclose(S[ns - d], S[ns + d].T) for d in range(1, ns + 1))
        c = np.diag(S[ns])
        assert np.all(c > 0)
        # higher on the flank is more compliant (bending), at mid face
        mid = fi.single_tooth()[:, fi.z.size // 2]
        assert np.all(np.diff(mid) > 0)
        # the neighbours deflect, by less than the loaded tooth, and the teeth ±2 less than ±1
        near = [S[ns - 1].mean(), S[ns + 1].mean()]
        far = [S[ns - 2].mean(), S[ns + 2].mean()]
        assert 0 < np.abs(S[ns + 1]).max() < 0.3 * c.max() and 0 < np.abs(S[ns - 1]).max() < 0.3 * c.max()
        assert 0 < min(far) and max(far) < min(near)


def test_fe_ltca_against_the_slice_model_and_between_solvers(seed, coarse_influence):
    from gearopt.fe.ltca_fe import structural_matrix
    from gearopt.ltca.qp_dense import solve_dense_positions
    from gearopt.ltca.cycle import prepare_cycle, solve_cycle
    from gearopt.ltca.flexibility import hertz_point_compliance

    inp, g, op = seed
    pi, d = coarse_influence
    prep_pe = prepare_cycle(inp, g, op, n_positions=12, n_points=6, model="potential_energy")
    grid = prep_pe.grid
    F = structural_matrix(pi, g, grid)
    assert F.shape == (12, grid.roll.shape[1] * 6, grid.roll.shape[1] * 6)
    assert np.allclose(F, F.transpose(0, 2, 1), rtol=0, atol=1e-12 * np.abs(F).max())
    # the two QP paths on the dense FE flexibility
    H = hertz_point_compliance(prep_pe.fm, 5e4, prep_pe.radius, prep_pe.h1, prep_pe.h2, grid.segment_length)
    a = solve_dense_positions(F, H, prep_pe.separation, prep_pe.potential, op.normal_load, "fast", {})
    b = solve_dense_positions(F, H, prep_pe.separation, prep_pe.potential, op.normal_load, "clarabel", {})
    assert a[5] == ()
    np.testing.assert_allclose(a[1], b[1], rtol=1e-7)
    np.testing.assert_allclose(a[0], b[0], atol=1e-6 * op.normal_load)
    # the mesh cycle through the input's [ltca] keys (model, cache dir, coarse refinement)
    from dataclasses import replace

    inp_fe = replace(inp, ltca=replace(inp.ltca, model="fe", fe_mesh="standard", fe_cache_dir=str(d),
                                       fe_refinement=0.45))
    prep = prepare_cycle(inp_fe, g, op, n_positions=12, n_points=6)
    r_fe = solve_cycle(prep)
    r_pe = solve_cycle(prep_pe)
    assert r_fe.model == "fe" and r_pe.model == "potential_energy"
    # independent models of the same pair: both couple the teeth through the gear bodies (the FE
    # by its shared annulus, the slice model by gearopt.ltca.body_coupling, whose in-plane part is
    # fitted to the 2-D FE referee and its plate part to the default-mesh 3-D FE of the seed pair):
    # mean k within 0.5 % at the default mesh (studies/fe_calibration.py); this coarse mesh
    # (fe_refinement 0.45, its ring columns scaled too) is stiffer: 1.028 measured; without the
    # body coupling the slice model was 1.6× the FE's
    ratio = r_fe.mean_mesh_stiffness / r_pe.mean_mesh_stiffness
    assert 0.85 < ratio < 1.2
    assert np.all(r_fe.point_load >= 0)
    np.testing.assert_allclose(r_fe.point_load.sum(axis=(1, 2)), op.normal_load, rtol=1e-9)


def test_cache_hits_rebuilds_corrupt_and_stale_entries(seed, bodies, tmp_path):
    from gearopt.fe import cache
    from gearopt.fe.mesh3d import MeshSpec

    spec = MeshSpec(n_across=2, n_height=3, n_body=1, n_face=2)
    bd = bodies[0]
    rho = np.linspace(seed[1].roll_A, seed[1].roll_E, 3)
    z = np.array([0.25, 0.75]) * bd.face_width
    fi, st = cache.cached_flank_influence(bd, rho, z, spec, cache_dir=tmp_path)
    assert st == "built"
    fi2, st2 = cache.cached_flank_influence(bd, rho, z, spec, cache_dir=tmp_path)
    assert st2 == "hit" and np.array_equal(fi.A, fi2.A)
    folder = cache.cache_folder(tmp_path)
    (entry,) = folder.glob("*.npz")
    # corrupt the bytes: detected, rebuilt, the same result
    raw = bytearray(entry.read_bytes())
    raw[len(raw) // 2: len(raw) // 2 + 64] = b"\0" * 64
    entry.write_bytes(bytes(raw))
    fi3, st3 = cache.cached_flank_influence(bd, rho, z, spec, cache_dir=tmp_path)
    assert st3.startswith("built (") and np.array_equal(fi3.A, fi.A)
    # a valid file whose matrix was changed (checksum) and one of another key (stale)
    with np.load(entry) as dd:
        arrs = {k: dd[k] for k in dd.files}
    arrs["A"] = arrs["A"] * 1.01
    np.savez(entry, **arrs)
    assert cache.cached_flank_influence(bd, rho, z, spec, cache_dir=tmp_path)[1] == "built (checksum mismatch)"
    other = cache.entry_key(bd, spec, rho, z * 0.9, float(z[1] - z[0]))
    assert cache.key_hash(other) != entry.stem
    import json

    with np.load(entry) as dd:
        arrs = {k: dd[k] for k in dd.files}
    meta = json.loads(str(arrs["meta"]))
    meta["key"] = other
    arrs["meta"] = np.array(json.dumps(meta))
    np.savez(entry, **arrs)
    assert cache.cached_flank_influence(bd, rho, z, spec, cache_dir=tmp_path)[1] == "built (stale key)"
    assert len((folder / "builds.log").read_text().splitlines()) == 4
    # the key changes with the material and the mesh, not with what it must not depend on
    from dataclasses import replace

    k0 = cache.key_hash(cache.entry_key(bd, spec, rho, z, 0.1))
    assert cache.key_hash(cache.entry_key(replace(bd, youngs_modulus=2e11), spec, rho, z, 0.1)) != k0
    assert cache.key_hash(cache.entry_key(bd, replace(spec, n_face=3), rho, z, 0.1)) != k0
    # the environment variable sets the default folder
    os.environ[cache.ENV_VAR] = str(tmp_path / "env")
    try:
        assert cache.cache_folder() == tmp_path / "env" / "fe-influence"
    finally:
        del os.environ[cache.ENV_VAR]


@pytest.fixture(scope="module")
def shared_cache(tmp_path_factory):
    """One cache folder for the DOE and CLI tests (same macro-geometry, mesh and resolution)."""
    return tmp_path_factory.mktemp("fe-shared")


def test_doe_of_16_micro_geometries_builds_the_fe_once(tmp_path, shared_cache):
    """16 lead-crowning designs (+ baseline) with [ltca] model = "fe": one FE build per gear."""
    from concurrent.futures import ThreadPoolExecutor

    from gearopt.fe.cache import cache_folder
    from gearopt.study.runner import load_study, run_doe

    cdir = shared_cache
    log = cache_folder(cdir) / "builds.log"
    before = log.read_text().splitlines() if log.exists() else []
    text = SEED.read_text() + f"""
[ltca]
model = "fe"
fe_cache_dir = "{cdir}"
fe_refinement = 0.45

[study]
seed = 5
[study.variables.crowning_um]
key = "modifications.pinion.lead_crowning_um"
lower = 0.0
upper = 0.02
[study.objectives.te]
output = "loaded_te_peak_to_peak_um"
[study.doe]
method = "lhs"
samples = 16
[study.resolution]
n_positions = 12
n_points = 6
"""
    p = tmp_path / "study.toml"
    p.write_text(text)
    st = load_study(p)
    with ThreadPoolExecutor(2) as ex:
        df = run_doe(st, None, ex, progress=False)
    assert len(df) == 17 and (df["status"] == "ok").all(), df.get("reason")
    builds = log.read_text().splitlines()[len(before):]
    assert len(builds) == (0 if before else 2)  # pinion and gear, once each (none if already cached)
    assert df["loaded_te_peak_to_peak_um"].nunique() == 17  # the designs differ


def test_cli_ltca_model_fe_and_bad_model(tmp_path, capsys, shared_cache):
    import json

    from gearopt.cli import main

    p = tmp_path / "pair.toml"
    p.write_text(SEED.read_text() + f'\n[ltca]\nfe_cache_dir = "{shared_cache}"\nfe_refinement = 0.45\n')
    assert main(["ltca", str(p), "--model", "fe", "--positions", "12", "--points", "6", "--json"]) == 0
    res = capsys.readouterr()
    out = json.loads(res.out)
    assert out["model"] == "fe" and out["mean_mesh_stiffness_N_per_m"] > 0
    assert "experimental" not in res.err  # validated since issue 23 (README "Stiffness models"): no warning
    p2 = tmp_path / "pair2.toml"  # a new cache folder: a miss, then a hit, each said so with the folder
    c2 = tmp_path / "c2"
    p2.write_text(SEED.read_text() + f'\n[ltca]\nfe_cache_dir = "{c2}"\nfe_refinement = 0.45\n')
    folder = str(c2 / "fe-influence")
    for hit in (False, True):
        assert main(["ltca", str(p2), "--model", "fe", "--positions", "12", "--points", "6", "--json"]) == 0
        res = capsys.readouterr()
        fc = json.loads(res.out)["fe_cache"]
        # in this process the second run is served by the memo of the mapped FE (a new process: the disk)
        assert fc["hit"] == hit and fc["status"] == (["memory"] * 2 if hit else ["built"] * 2), fc
        assert fc["folder"] == folder
        line = f"FE influence: cache hit (this process's memo) in {folder}" if hit else "FE influence: cache miss, built"
        assert line in res.err and folder in res.err
    assert main(["ltca", str(p), "--model", "finite"]) == 2
    assert "--model" in capsys.readouterr().err


def test_coarse_mesh_convergence_of_the_single_tooth_compliance(seed, bodies):
    """Displacement FE is too stiff on a coarse mesh: under refinement the single-tooth compliance
    at three flank points rises (at these coarse levels the rounded element counts do not refine
    uniformly, so the size of the steps is not compared; the study at the default mesh, with its
    changes, is studies/fe_convergence.py)."""
    from gearopt.fe.influence import flank_influence
    from gearopt.fe.mesh3d import MeshSpec

    g = seed[1]
    rho = np.linspace(g.roll_A, g.roll_E, 3)
    z = np.array([0.5]) * g.effective_face_width
    c = [flank_influence(bodies[0], rho, z, MeshSpec(n_across=2, n_height=n, n_body=2, n_face=n),
                         patch=g.effective_face_width / 40).single_tooth()[:, 0] for n in (3, 5, 8)]
    d1, d2 = c[1] / c[0] - 1, c[2] / c[1] - 1
    assert np.all(d1 > 0) and np.all(d2 > 0) and np.all(d2 < 0.25)


def test_3d_model_in_plane_strain_matches_the_2d_referee_per_unit_face_width():
    """The 3-D model (ring body clamped at the bore, spur, u_z ≡ 0, a uniform line load over the
    whole face width) against the independent 2-D plane-strain FE referee gearopt.fe.tooth2d
    (P2 triangles, the whole disc with ±1 neighbours clamped at the bore 0.3 rf, the same
    centreline read-out) on a spur z 23 tooth, compliance per unit face width along the load.
    Tolerance 6 %: the 3-D model converges from below (stiffer when coarse); on this coarse mesh
    it is 3–4 % below the referee, at the default mesh 1.3–2.4 %, at 1.5× the default 0.5–1 %
    (studies/fe_3d_vs_2d.py). The old sector with roller-supported cut faces, clamped 1.5
    pitches below the root, is 2–3× too stiff near the root and must fail the same check."""
    from gearopt.fe.mesh3d import MeshSpec
    from gearopt.fe.plane_strain import plane_strain_compliance
    from gearopt.fe.tooth2d import fe_tooth_compliance
    from gearopt.toothform import generated_tooth_form

    E, nu, mn = 206e9, 0.3, 2e-3
    f = generated_tooth_form(23, mn, math.radians(20), 0.0, 0.0, 1.0, 0.25, n_fillet=60, n_involute=60)
    rint = 0.3 * f.root_radius
    u_a = math.sqrt(f.tip_radius**2 - f.base_radius**2)
    roll = np.linspace(max(f.form_roll, 0.0) + 0.15 * mn, u_a - 0.1 * mn, 3)
    ref = fe_tooth_compliance(f, roll, youngs_modulus=E, poisson_ratio=nu, bore_radius=rint, h=mn / 5,
                              neighbours=1).compliance
    spec = MeshSpec(n_across=4, n_height=6, n_body=4, n_face=1)
    ps = plane_strain_compliance(f, roll, youngs_modulus=E, poisson_ratio=nu, inner_radius=rint, spec=spec)
    assert ps.inner_radius == rint and ps.to_frame().shape == (3, 3)
    np.testing.assert_allclose(ps.centreline / ref, 1.0, atol=0.06)
    # the LTCA read-out at the Weber depth: a few % less (part of the flattening left to Hertz)
    np.testing.assert_allclose(ps.depth / ref, 1.0, atol=0.08)
    old = plane_strain_compliance(f, roll, youngs_modulus=E, poisson_ratio=nu, inner_radius=rint,
                                  spec=MeshSpec(n_across=4, n_height=6, n_body=4, n_face=1, ring=False))
    assert old.centreline[0] / ref[0] < 0.6


PAIR_ISO_TR = Path(__file__).resolve().parents[1] / "data" / "pair_mn8_17_103.toml"  # the ISO/TR 6336-30 size


def test_17_tooth_helical_pinion_locates_points_and_its_fe_ltca_is_sane(tmp_path):
    """mn 8, 17/103, β 15.8°, b 100: the twisted elements of the 17-tooth pinion's sweep, where
    skfem's generic point finder failed. (a) The structured locator returns the cell and the
    reference coordinates of points made by skfem's own forward map from random cells and
    coordinates (an independent calculation). (b) The FE-LTCA of the pair builds on a coarse mesh
    and its mean mesh stiffness is near the independent slice model's (body-coupled; not fitted to
    this pair): 1.047 of it measured at fe_refinement 0.45 (the coarse FE is stiff); 0.70 before
    the slice model had the body coupling, which this FE has through its shared annulus."""
    import tomllib
    from dataclasses import replace

    from skfem import Basis, ElementHex2, ElementVector

    from gearopt.config import parse_input
    from gearopt.fe.locate import locate
    from gearopt.fe.ltca_fe import gear_bodies
    from gearopt.fe.mesh3d import MeshSpec, sector_mesh
    from gearopt.geometry import operating_point, pair_geometry
    from gearopt.ltca.cycle import prepare_cycle, solve_cycle

    inp = parse_input(tomllib.loads(PAIR_ISO_TR.read_text()))
    g = pair_geometry(inp)
    op = operating_point(inp, g)
    bd = gear_bodies(inp, g)[0]
    sm = sector_mesh(bd.outline_x, bd.outline_y, bd.teeth, bd.face_width, bd.twist, bd.inner_radius,
                     MeshSpec(**COARSE))
    vb = Basis(sm.mesh, ElementVector(ElementHex2()), intorder=3)
    rng = np.random.default_rng(12)
    cells = rng.integers(0, sm.mesh.t.shape[1], 400)
    X = rng.uniform(0.01, 0.99, (3, 400))
    pts = vb.mapping.F(X[:, :, None], tind=cells)[:, :, 0]
    c, Xf = locate(sm, pts)
    assert np.array_equal(c, cells)
    np.testing.assert_allclose(Xf, X, atol=1e-9)
    from gearopt.errors import SolverError

    with pytest.raises(SolverError, match="outside the mesh"):
        locate(sm, np.array([[0.0], [2.0 * float(np.max(sm.rows_r))], [0.5 * bd.face_width]]))
    inp_fe = replace(inp, ltca=replace(inp.ltca, model="fe", fe_mesh="standard", fe_cache_dir=str(tmp_path),
                                       fe_refinement=0.45))
    r_fe = solve_cycle(prepare_cycle(inp_fe, g, op, n_positions=12, n_points=6))
    r_pe = solve_cycle(prepare_cycle(inp, g, op, n_positions=12, n_points=6, model="potential_energy"))
    assert 0.8 < r_fe.mean_mesh_stiffness / r_pe.mean_mesh_stiffness < 1.25
    np.testing.assert_allclose(r_fe.point_load.sum(axis=(1, 2)), op.normal_load, rtol=1e-9)


def test_multifrontal_cholesky_on_the_sweep_dissection_equals_a_general_sparse_solve(seed, bodies):
    """The multifrontal Cholesky (gearopt.fe.multifrontal) on the sweep's nested dissection
    (gearopt.fe.ordering) against scipy's SuperLU on the same clamped ring stiffness; its restricted
    solve (skipped subtrees) on the rows it was asked for; a non-separator tree and an indefinite
    matrix are refused; and the whole influence build with it against the general sparse path."""
    from scipy import sparse
    from scipy.sparse.linalg import splu
    from skfem import Basis, ElementHex2, ElementVector

    from gearopt.fe.influence import elastic_stiffness, flank_influence
    from gearopt.fe.mesh3d import MeshSpec, sector_mesh
    from gearopt.fe.multifrontal import MultifrontalCholesky
    from gearopt.fe.ordering import Dissection, sweep_dissection

    bd = bodies[0]
    sm = sector_mesh(bd.outline_x, bd.outline_y, bd.teeth, bd.face_width, bd.twist, bd.inner_radius,
                     MeshSpec(n_across=2, n_height=3, n_body=2, n_face=3))
    sb = Basis(sm.mesh, ElementHex2(), intorder=5)
    vb = Basis(sm.mesh, ElementVector(ElementHex2()), intorder=1)
    K = elastic_stiffness(sb, bd.youngs_modulus, bd.poisson_ratio)
    fixed = vb.get_dofs(sm.mesh.facets_satisfying(lambda x: np.hypot(x[0], x[1]) < sm.inner_radius * (1 + 1e-9))).all()
    free = np.setdiff1d(np.arange(vb.N), fixed)
    Kff = sparse.csr_matrix(K[free][:, free])
    d = sweep_dissection(sm, Kff, vb.doflocs[:, free[0::3]], leaf=16)
    assert np.array_equal(np.sort(d.perm), np.arange(free.size)) and d.start.size > 10
    mf = MultifrontalCholesky(Kff, d)
    rng = np.random.default_rng(3)
    B = rng.standard_normal((free.size, 5))
    lu = splu(Kff.tocsc())
    ref = lu.solve(B)
    np.testing.assert_allclose(mf.solve(B), ref, rtol=0, atol=1e-9 * np.abs(ref).max())
    # a sparse right-hand side and a few rows read: the skipped parts do not change those rows
    Bs = np.zeros_like(B)
    Bs[:30] = B[:30]
    read = rng.choice(free.size, 40, replace=False)
    np.testing.assert_allclose(mf.solve(Bs, read=read)[read], lu.solve(Bs)[read], rtol=0, atol=1e-9 * np.abs(ref).max())
    K3 = Kff[:300][:, :300]
    with pytest.raises(ValueError, match="separator tree"):  # two coupled halves as two roots: not a tree
        MultifrontalCholesky(K3, Dissection(np.arange(300), np.array([0, 150]), np.array([150, 300]), np.array([-1, -1])))
    with pytest.raises(np.linalg.LinAlgError, match="not positive definite"):
        MultifrontalCholesky(-K3, Dissection(np.arange(300), np.array([0]), np.array([300]), np.array([-1])))
    g = seed[1]
    rho, z = np.linspace(g.roll_A, g.roll_E, 3), np.array([0.3, 0.7]) * g.effective_face_width
    spec = MeshSpec(n_across=2, n_height=3, n_body=2, n_face=3)
    a = flank_influence(bd, rho, z, spec, solver="multifrontal")
    b = flank_influence(bd, rho, z, spec, solver="sparse")
    assert a.timings["solver"] == "multifrontal" and b.timings["solver"] in ("superlu", "pardiso")
    np.testing.assert_allclose(a.A, b.A, rtol=0, atol=1e-9 * np.abs(b.A).max())


def test_default_fe_solver_and_pardiso_give_one_influence(seed, bodies, monkeypatch):
    """The default FE solver (gearopt.fe.solvers.default_solver) is PARDISO where MKL loads, else
    the multifrontal Cholesky; GEAROPT_FE_SOLVER names another for every build and a wrong name is an InputError on that
    variable. PARDISO (MKL's own ordering, all load cases in one call, told the loads' rows), the
    same with dense right-hand sides and the multifrontal (the sweep's nested dissection, pruned
    solves) give the same influence matrix to 1e-9 of its largest entry (round-off: 2e-13 measured on the seed pinion's default mesh,
    studies/bench_fe_ltca.py --solvers)."""
    from gearopt.errors import InputError
    from gearopt.fe import pardiso
    from gearopt.fe.influence import flank_influence
    from gearopt.fe.mesh3d import MeshSpec
    from gearopt.fe.solvers import ENV, default_solver

    monkeypatch.delenv(ENV, raising=False)
    bd = bodies[0]
    g = seed[1]
    rho, z = np.linspace(g.roll_A, g.roll_E, 3), np.array([0.3, 0.7]) * g.effective_face_width
    spec = MeshSpec(n_across=2, n_height=3, n_body=2, n_face=3)
    try:
        pardiso.mkl_library()
        have_mkl = True
    except (ImportError, OSError):
        have_mkl = False
    assert default_solver() == ("pardiso" if have_mkl else "multifrontal")
    monkeypatch.setenv(ENV, "multifrontal")
    mf = flank_influence(bd, rho, z, spec)
    assert mf.timings["solver"] == "multifrontal"
    monkeypatch.setenv(ENV, "superlu")
    assert default_solver() == "superlu"
    monkeypatch.setenv(ENV, "pardizo")
    with pytest.raises(InputError, match=ENV):
        default_solver()
    if not have_mkl:
        pytest.skip("pypardiso/MKL not installed (not a dependency on this platform)")
    monkeypatch.delenv(ENV)
    pa = flank_influence(bd, rho, z, spec, block=10**9)  # the default; all load cases in one phase-33 call
    assert pa.timings["solver"] == "pardiso"
    np.testing.assert_allclose(pa.A, mf.A, rtol=0, atol=1e-9 * np.abs(mf.A).max())
    pd = flank_influence(bd, rho, z, spec, solver="pardiso-dense")  # the default until issue 23
    assert pd.timings["solver"] == "pardiso-dense"
    np.testing.assert_allclose(pa.A, pd.A, rtol=0, atol=1e-9 * np.abs(pd.A).max())


def test_cold_pair_builds_in_two_processes_once_each_and_equals_the_in_process_build(seed, bodies, tmp_path):
    from gearopt.fe.cache import cached_pair_influence
    from gearopt.fe.ltca_fe import flank_grids
    from gearopt.fe.mesh3d import MeshSpec

    spec = MeshSpec(n_across=2, n_height=3, n_body=1, n_face=2)
    rhos, z = flank_grids(seed[1], 3, 3)
    par = cached_pair_influence(bodies, rhos, z, spec, cache_dir=tmp_path, parallel=True)
    assert [s for _, s in par] == ["built", "built"]
    assert len((tmp_path / "fe-influence" / "builds.log").read_text().splitlines()) == 2
    seq = cached_pair_influence(bodies, rhos, z, spec, use_cache=False, parallel=False)
    for (a, _), (b, _) in zip(par, seq):
        np.testing.assert_allclose(a.A, b.A, rtol=1e-12, atol=0)
    again = cached_pair_influence(bodies, rhos, z, spec, cache_dir=tmp_path, parallel=True)
    assert [s for _, s in again] == ["hit", "hit"]


def test_nested_dissection_of_a_graph_in_unconnected_parts_has_no_empty_block():
    """A part of the graph that falls apart at a cut (the sector with the teeth ±3 of a β 30° pair,
    mn 2 37/91 b 24, did) gets no empty separator block: an empty block tied on its start with its
    parent and sorted after it, and the multifrontal factorisation met the child after the parent
    (TypeError). Two unconnected 2-D lattices: every block non-empty, children before parents, and
    the multifrontal solve equals a dense one."""
    from scipy import sparse

    from gearopt.fe.multifrontal import MultifrontalCholesky
    from gearopt.fe.ordering import nested_dissection

    nx, ny = 12, 6
    lat = sparse.kron(sparse.eye(ny), sparse.diags([1, 1], [-1, 1], (nx, nx))) + \
        sparse.kron(sparse.diags([1, 1], [-1, 1], (ny, ny)), sparse.eye(nx))
    G = sparse.block_diag([lat, lat]).tocsr()  # two lattices, side by side along x, not connected
    x, y = np.meshgrid(np.arange(nx, dtype=float), np.arange(ny, dtype=float))
    coords = np.stack([np.r_[x.ravel(), x.ravel() + nx + 0.5], np.r_[y.ravel(), y.ravel()]])
    d = nested_dissection(G, coords, leaf=8)
    assert np.array_equal(np.sort(d.perm), np.arange(G.shape[0]))
    assert np.all(d.end > d.start)
    for t, p in enumerate(d.parent):
        assert p < 0 or (p > t and d.start[p] >= d.end[t])
    K = (sparse.diags(np.asarray(G.sum(axis=1)).ravel()) - G + 0.1 * sparse.eye(G.shape[0])).tocsr()
    rhs = np.random.default_rng(5).standard_normal((G.shape[0], 3))
    ref = np.linalg.solve(K.toarray(), rhs)
    np.testing.assert_allclose(MultifrontalCholesky(K, d).solve(rhs), ref, rtol=0, atol=1e-10 * np.abs(ref).max())


def test_pardiso_sparse_right_hand_sides_equal_the_dense_solve():
    """PARDISO's sparse-right-hand-side solve (gearopt.fe.pardiso, ``rhs_rows``: iparm[30] = 2, the
    FE's default since issue 23) gives the dense solve's K⁻¹B to round-off on a 3-D Laplacian
    (every component of the solution, not only the loaded ones), and a right-hand side nonzero
    outside the rows given to the analysis is refused (PARDISO would ignore those entries)."""
    from scipy import sparse

    from gearopt.fe import pardiso

    try:
        pardiso.mkl_library()
    except (ImportError, OSError):
        pytest.skip("pypardiso/MKL not installed (not a dependency on this platform)")
    m = 12
    T = sparse.diags([-np.ones(m - 1), 2.0 * np.ones(m), -np.ones(m - 1)], [-1, 0, 1])
    eye = sparse.identity(m)
    K = (sparse.kron(sparse.kron(T, eye), eye) + sparse.kron(sparse.kron(eye, T), eye)
         + sparse.kron(sparse.kron(eye, eye), T) + 1e-3 * sparse.identity(m**3)).tocsr()
    rng = np.random.default_rng(23)
    rows = np.sort(rng.choice(m**3, 40, replace=False))
    B = np.zeros((m**3, 7))
    B[rows] = rng.standard_normal((rows.size, 7))
    dense = pardiso.Pardiso(K).solve(B)
    sp = pardiso.Pardiso(K, rhs_rows=rows)
    x = sp.solve(B)
    np.testing.assert_allclose(K @ dense, B, atol=1e-10 * np.abs(B).max())  # the reference is a solve
    np.testing.assert_allclose(x, dense, rtol=0, atol=1e-12 * np.abs(dense).max())
    np.testing.assert_allclose(sp.solve(B[:, 2]), dense[:, 2], rtol=0, atol=1e-12 * np.abs(dense).max())
    B[np.setdiff1d(np.arange(m**3), rows)[0], 0] = 1.0
    with pytest.raises(ValueError, match="rhs_rows"):
        sp.solve(B)
