"""Tests of gearopt.ltca: flexibility model, the QP (cvxpy vs Clarabel), the mesh cycle physics,
degenerate inputs and the CLI."""

from __future__ import annotations

import copy
import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from gearopt.config import parse_input, read_toml
from gearopt.errors import InputError
from gearopt.geometry import contact_grid, operating_point, pair_geometry
from gearopt.iso6336 import iso6336_figures
from gearopt.ltca import (PRESSURE_LIMIT, ContactPressureWarning, flexibility_model, load_sweep, make_qp, mesh_cycle,
                          prepare_cycle, solve_cycle, solve_positions)
from gearopt.ltca.blocks import tangent_stiffness, tangent_stiffness_loop
from gearopt.ltca.flexibility import (pasternak_compliance, pasternak_stiffness, tooth_compliance,
                                      tridiagonal_cholesky, tridiagonal_matrix, weber_hertz_compliance)

SEED = Path(__file__).resolve().parents[1] / "data" / "seed_pair.toml"


def make_pair(beta=16.43, z1=48, z2=96, b=20.0, mn=2.0, body_coupling=True):
    d = copy.deepcopy(read_toml(SEED))
    # the slice model (this file tests the LTCA and the slice model's physics; the default model,
    # the FE, has tests/test_fe*.py)
    d["ltca"] = {"model": "potential_energy"}
    if not body_coupling:  # independent tooth pairs: block-diagonal F (the banded QPs of gearopt.ltca.qp)
        d["ltca"]["body_coupling"] = False
    d["pair"]["helix_angle_deg"] = beta
    d["pair"]["normal_module_mm"] = mn
    d["pinion"]["teeth"], d["gear"]["teeth"] = z1, z2
    d["pinion"]["face_width_mm"] = d["gear"]["face_width_mm"] = b
    if beta == 0:
        d["pinion"].pop("hand")
        d["gear"].pop("hand")
    inp = parse_input(d)
    g = pair_geometry(inp)
    return inp, g, operating_point(inp, g)


@pytest.fixture(scope="module")
def seed():
    return make_pair()


def load_for_line_load(g, w_N_per_mm):
    """Normal load P [N] giving the tangential line load Ft/b = w [N/mm]."""
    ft = w_N_per_mm * g.effective_face_width * 1e3
    return ft / (math.cos(g.transverse_pressure_angle) * math.cos(g.base_helix_angle))


def crowned(g, n_pos, n_pts, amount):
    """Perfect grid plus a parabolic lead crowning of total ``amount`` [m] (both flanks together),
    symmetric about the face centre: z = amount (2w/b − 1)²."""
    grid = contact_grid(g, n_pos, n_pts)
    b = g.effective_face_width
    z = np.broadcast_to(amount * (2 * grid.face / b - 1) ** 2, grid.roll.shape).copy()
    return grid, z


# ------------------------------------------------------------------------------------------
# flexibility


def test_pasternak_uniform_load_gives_thin_slice_and_coupling_spreads():
    c = np.full(30, 8e-11)
    dw = 0.5e-3
    F = pasternak_compliance(c, dw, 4e-3)
    assert np.allclose(F, F.T)
    assert np.all(np.linalg.eigvalsh(F) > 0)
    # uniform line load q: point forces q·Δw give the thin-slice deflection c·q exactly
    q = 1e5
    u = F @ np.full(30, q * dw)
    assert np.allclose(u, c * q, rtol=1e-12)
    # a load at one end deflects the other end (entrywise positive influence)
    assert F[0, -1] > 0 and np.all(F > 0)
    # exponential decay with the coupling length in the interior (Green's function e^(−x/λ))
    Fl = pasternak_compliance(np.full(400, 8e-11), 0.1e-3, 4e-3)
    col = Fl[:, 200]
    assert col[240] / col[200] == pytest.approx(math.exp(-40 * 0.1e-3 / 4e-3), rel=0.03)
    # λ = 0: uncoupled thin slices
    assert np.allclose(pasternak_compliance(c, dw, 0.0), np.diag(c / dw))


def test_tridiagonal_cholesky_reproduces_matrix():
    d, o = pasternak_stiffness(np.linspace(5e-11, 9e-11, 12), 1e-3, 3e-3)
    l, m = tridiagonal_cholesky(d, o)
    L = np.diag(l) + np.diag(m, -1)
    assert np.allclose(L @ L.T, tridiagonal_matrix(d, o), rtol=1e-12)


def test_tooth_compliance_profile_and_weber_log_law(seed):
    inp, g, op = seed
    fm = flexibility_model(inp, g, op)
    s1, s2 = fm.sections
    s = np.linspace(g.roll_A, g.roll_E, 9)
    c1 = tooth_compliance(s1, s)
    c2 = tooth_compliance(s2, g.line_of_action_length - s)
    # the pinion tooth is stiffest loaded near its root (start of contact), softest at its tip
    assert np.all(np.diff(c1) > 0) and np.all(np.diff(c2) < 0)
    # order of magnitude: ISO 6336-1 method B c'th = 1/q' of this pair (eq. 92, 19.0 N/(mm·µm))
    # -> q ~ 5e-11 m²/N; the two teeth of the PE model (with body) lie within a factor 2 of it
    cth = iso6336_figures(g, op, (inp.pinion.material, inp.gear.material)).single_stiffness_theoretical
    assert cth == pytest.approx(19.0, abs=0.1)
    qpair = (c1 + c2)[4]
    assert 0.5 / (cth * 1e9) < qpair < 2.0 / (cth * 1e9)  # N/(mm·µm) = 1e9 N/m²
    # Weber: δ/w falls by (2/π)Σ(1−ν²)/E · ½ ln 10 per decade of w (b ∝ √w)
    R, h = 0.01, 1.5e-3
    c_lo = weber_hertz_compliance(1e4, R, h, h, 206e9, 0.3, 206e9, 0.3)
    c_hi = weber_hertz_compliance(1e5, R, h, h, 206e9, 0.3, 206e9, 0.3)
    expected = 2 / math.pi * 2 * (1 - 0.3**2) / 206e9 * 0.5 * math.log(10)
    assert c_lo - c_hi == pytest.approx(expected, rel=1e-12)


# ------------------------------------------------------------------------------------------
# the QP


def _random_positions(rng, G=3, nb=2, m=15):
    c = rng.uniform(5e-11, 1e-10, (G, nb, m))
    k1 = pasternak_stiffness(c, 0.5e-3, 2e-3)
    k2 = pasternak_stiffness(c * rng.uniform(0.8, 1.2, c.shape), 0.5e-3, 2e-3)
    h = rng.uniform(1e-9, 3e-9, (G, nb, m))
    z = rng.uniform(0, 0.5e-6, (G, nb, m))
    mask = rng.uniform(size=(G, nb, m)) < 0.8
    return k1, k2, h, z, mask


def test_cvxpy_is_dpp_and_both_solvers_agree_and_satisfy_kkt():
    rng = np.random.default_rng(1)
    k1, k2, h, z, mask = _random_positions(rng)
    P = 200.0
    out = {}
    for s in ("cvxpy", "clarabel"):
        qp = make_qp(s, *z.shape)
        if s == "cvxpy":
            assert qp.problem.is_dpp()
        out[s] = solve_positions(k1, k2, h, z, mask, P, 0.5e-3, qp=qp)
    (p1, d1, g1, _), (p2, d2, g2, _) = out["cvxpy"], out["clarabel"]
    assert np.allclose(d1, d2, rtol=1e-6)
    assert np.allclose(p1, p2, atol=1e-5 * P)
    for p, d, gap in ((p1, d1, g1), (p2, d2, g2)):
        assert np.allclose(p.sum(axis=(1, 2)), P, rtol=1e-12)
        assert np.all(p >= 0) and np.all(p[~mask] == 0)
        dscale = d.max()
        assert np.all(gap[mask] >= -1e-6 * dscale)
        assert np.all(np.abs(p * gap) <= 1e-6 * P * dscale)
        # contact points close exactly: Fp + z = δ there
        assert np.all(np.abs(gap[p > 0]) <= 1e-6 * dscale)


def test_tangent_stiffness_matches_finite_difference():
    rng = np.random.default_rng(2)
    k1, k2, h, z, mask = _random_positions(rng, G=2)
    P, dP = 300.0, 0.3
    pa, da, _, _ = solve_positions(k1, k2, h, z, mask, P, 0.5e-3)
    pb, db, _, _ = solve_positions(k1, k2, h, z, mask, P + dP, 0.5e-3)
    F = (np.linalg.inv(tridiagonal_matrix(*k1)) + np.linalg.inv(tridiagonal_matrix(*k2))
         + np.einsum("gki,ij->gkij", h, np.eye(z.shape[2])))
    for i in range(2):
        if np.array_equal(pa[i] > 0, pb[i] > 0):  # same contact set: piecewise-linear exact
            assert dP / (db[i] - da[i]) == pytest.approx(tangent_stiffness_loop(F[i], pa[i] > 0), rel=1e-4)
    # the batched form solve_cycle uses equals the block-by-block one, also with an empty block
    contact = pa > 0
    contact[0, 1] = False
    loop = [tangent_stiffness_loop(F[i], contact[i]) for i in range(2)]
    assert tangent_stiffness(F, contact) == pytest.approx(loop, rel=1e-10)


# ------------------------------------------------------------------------------------------
# mesh cycle physics


def test_seed_cycle_cvxpy_equals_clarabel_and_loads_sum():
    inp, g, op = make_pair(body_coupling=False)
    prep = prepare_cycle(inp, g, op, n_positions=13, n_points=16)  # odd: the Fourier fit interpolates
    r1 = solve_cycle(prep, solver="clarabel")
    r2 = solve_cycle(prep, solver="cvxpy")
    assert np.allclose(r1.mesh_stiffness, r2.mesh_stiffness, rtol=1e-6)
    assert np.allclose(r1.loaded_te, r2.loaded_te, rtol=1e-6)
    assert np.allclose(r1.point_load.sum(axis=(1, 2)), op.normal_load, rtol=1e-12)
    assert np.allclose(r1.load_share.sum(axis=1), 1.0)
    for a in (r1.point_load, r1.contact_pressure, r1.mesh_stiffness, r1.tangent_stiffness, r1.gap):
        assert np.all(np.isfinite(a))
    # perfect gears carry the load over the whole zone of action
    assert np.array_equal(r1.in_contact, prep.potential)
    ex = r1.excitation()
    assert ex.stiffness(r1.time).tolist() == pytest.approx(r1.mesh_stiffness.tolist(), rel=1e-9)
    assert ex.static_load == op.normal_load
    df = r1.to_frame()
    assert len(df) == 13 and "mesh_stiffness_N_per_m" in df


def test_spur_shows_tooth_contact_steps_helical_with_unit_overlap_does_not():
    b, mn = 20.0, 2.0
    beta1 = math.degrees(math.asin(math.pi * mn / b))  # εβ = 1
    res = {}
    for name, beta in (("spur", 0.0), ("helical", beta1)):
        inp, g, op = make_pair(beta=beta, b=b, mn=mn)
        res[name] = (g, mesh_cycle(inp, g, op, n_positions=24, n_points=12, load=load_for_line_load(g, 100)))
    g, spur = res["spur"]
    gh, hel = res["helical"]
    assert gh.overlap_ratio == pytest.approx(1.0, abs=1e-9)
    k = spur.mesh_stiffness
    # double contact (two pairs) vs single contact: two plateaus, the single-contact share of the
    # period 2 − εα
    n_single = np.sum(spur.load_share.max(axis=1) > 0.999)
    assert n_single / k.size == pytest.approx(2 - g.transverse_contact_ratio, abs=1.5 / k.size)
    single = k[spur.load_share.max(axis=1) > 0.999]
    double = k[spur.load_share.max(axis=1) < 0.999]
    # two pairs in contact share the deflection of the gear bodies (gearopt.ltca.body_coupling):
    # k_double ≈ 2 / (c_s + c_x) against k_single = 1 / c_s, with c_x / c_s ≈ 0.5 on this pair
    # (1.31 measured); independent pairs (body_coupling = false) step by more than 1.4
    assert double.min() > 1.2 * single.max()
    inp0, g0, op0 = make_pair(beta=0.0, b=b, mn=mn, body_coupling=False)
    r0 = mesh_cycle(inp0, g0, op0, n_positions=24, n_points=12, load=load_for_line_load(g0, 100))
    k0 = r0.mesh_stiffness
    assert k0[r0.load_share.max(axis=1) < 0.999].min() > 1.4 * k0[r0.load_share.max(axis=1) > 0.999].max()
    assert np.allclose(k0[r0.load_share.max(axis=1) > 0.999], single, rtol=1e-9)  # one pair: no coupling
    assert spur.mesh_stiffness_peak_to_peak / spur.mean_mesh_stiffness > 0.2  # 0.27 (0.4+ uncoupled)
    assert r0.mesh_stiffness_peak_to_peak / r0.mean_mesh_stiffness > 0.4
    # εβ = 1: constant contact length, much smaller fluctuation
    assert hel.mesh_stiffness_peak_to_peak < 0.2 * spur.mesh_stiffness_peak_to_peak
    assert hel.loaded_te_peak_to_peak < 0.2 * spur.loaded_te_peak_to_peak


@pytest.mark.parametrize("beta", [0.0, 16.43])
def test_mean_mesh_stiffness_within_band_of_iso6336(beta):
    """ISO 6336-1 method B, cγα·b, at line loads Ft/b = 100 and 400 N/mm (where ISO's c′ needs no
    light-load reduction), for independent tooth pairs (``[ltca] body_coupling = false``: ISO's
    cγα = c′(0.75 εα + 0.25) adds the pairs in contact as parallel springs). Band ±30 %: method B
    is an empirical fit (CM = 0.8 alone is a 20 % correction between theory and measurement,
    0.75 εα + 0.25 an approximate mean), and analytic potential-energy models with a body term are
    reported 10–30 % off it. The body-coupled default: test_single_pair_stiffness_of_iso6336."""
    inp, g, op = make_pair(beta=beta, body_coupling=False)
    mats = (inp.pinion.material, inp.gear.material)
    for w in (100.0, 400.0):
        P = load_for_line_load(g, w)
        r = mesh_cycle(inp, g, op, n_positions=12, n_points=12, load=P)
        ft = w * g.effective_face_width * 1e3
        iso = iso6336_figures(g, replace(op, tangential_load=ft, normal_load=P), mats)
        assert iso.light_load_factor == 1.0
        # ISO's cγα is transverse per unit face width (gearopt.iso6336): compare like with like
        assert r.mean_mesh_stiffness_transverse == pytest.approx(
            r.mean_mesh_stiffness * math.cos(g.base_helix_angle) ** 2 / g.effective_face_width, rel=1e-12)
        assert 0.7 < r.mean_mesh_stiffness_transverse * 1e-9 / iso.mesh_stiffness_alpha < 1.3


def test_single_pair_stiffness_of_iso6336():
    """The default (body-coupled) model against ISO 6336-1 method B's single stiffness c′ (one
    tooth pair in contact, where the coupling of the pairs through the bodies does not act): the
    spur seed-size pair's k in single contact, transverse per unit face width, within the ±30 %
    band of the test above; its mean k̄ against cγα falls below that band's lower end because two
    pairs in contact share the bodies' deflection (0.75 εα + 0.25 counts them as parallel springs;
    the ratio is printed by studies/stiffness_acceptance.py)."""
    inp, g, op = make_pair(beta=0.0)
    w = 200.0
    P = load_for_line_load(g, w)
    r = mesh_cycle(inp, g, op, n_positions=24, n_points=12, load=P)
    ft = w * g.effective_face_width * 1e3
    iso = iso6336_figures(g, replace(op, tangential_load=ft, normal_load=P), (inp.pinion.material, inp.gear.material))
    single = r.mesh_stiffness[r.load_share.max(axis=1) > 0.999]
    assert single.size >= 3
    c_single = single.max() / g.effective_face_width * 1e-9  # N/(mm·µm), spur: normal = transverse
    assert 0.7 < c_single / iso.single_stiffness < 1.3
    assert r.mean_mesh_stiffness_transverse * 1e-9 / iso.mesh_stiffness_alpha < 0.75


def test_iso_model_reproduces_c_gamma_alpha(seed):
    inp, g, op = seed
    P = load_for_line_load(g, 200)
    r = mesh_cycle(inp, g, op, n_positions=24, n_points=20, load=P, model="iso6336")
    ft = 200 * g.effective_face_width * 1e3
    iso = iso6336_figures(g, replace(op, tangential_load=ft, normal_load=P), (inp.pinion.material, inp.gear.material))
    # constant stiffness per unit face width cγα/εα over a mean axial contact length εα·b, in ISO's
    # transverse convention: cγα·b = k̄_n cos²βb (the seed is helical, βb = 15.4°: the two
    # conventions differ by 7.6 %, well outside the 2 % of the discretisation)
    assert r.mean_mesh_stiffness_transverse * 1e-9 == pytest.approx(iso.mesh_stiffness_alpha, rel=0.02)
    assert r.mean_mesh_stiffness == pytest.approx(
        iso.normal_mesh_stiffness_N_per_m(g.effective_face_width, g.base_helix_angle), rel=0.02)
    assert 1 / math.cos(g.base_helix_angle) ** 2 > 1.07
    assert r.summary()["mean_mesh_stiffness_transverse_N_per_mm_um"] == pytest.approx(iso.mesh_stiffness_alpha, rel=0.02)


def test_symmetric_crowning_gives_symmetric_load_and_te_tends_to_unloaded():
    inp, g, op = make_pair(beta=0.0)
    grid, z = crowned(g, 12, 21, 5e-6)
    P = load_for_line_load(g, 50)
    r = mesh_cycle(inp, g, op, load=P, n_positions=12, n_points=21, separations=(grid, z))
    assert np.allclose(r.point_load, r.point_load[:, :, ::-1], atol=1e-6 * P)
    assert r.face_load_factor > 1.2  # crowning concentrates the load at the face centre
    assert np.allclose(r.unloaded_te, 0.0)
    # loaded TE -> unloaded TE as the load -> 0 (δ − e shrinks with P, sublinearly: Hertz)
    prep = prepare_cycle(inp, g, op, n_positions=12, n_points=21, separations=(grid, z))
    approach = [np.max(solve_cycle(prep, L).loaded_te - prep.unloaded_te) for L in (P, P * 1e-2, P * 1e-4)]
    assert approach[0] > approach[1] > approach[2] > 0
    # two decades of load shrink the approach by well over one decade each time (the Hertz log and
    # the growing contact zone make it sublinear, but it vanishes with the load)
    assert approach[1] < 0.1 * approach[0] and approach[2] < 0.1 * approach[1]


def test_mesh_refinement_converges(seed):
    """k(t) under refinement of the points per contact line (the full study is
    studies/ltca_convergence.py): the change halves or better per doubling and is below 0.5 %."""
    inp, g, op = seed
    P = load_for_line_load(g, 100)
    ks = [mesh_cycle(inp, g, op, n_positions=12, n_points=n, load=P).mesh_stiffness for n in (40, 80, 160)]
    d1 = np.abs(ks[1] - ks[0]).max() / ks[2].mean()
    d2 = np.abs(ks[2] - ks[1]).max() / ks[2].mean()
    assert d2 < 0.7 * d1 and d2 < 0.005


def test_iterated_hertz_close_to_linearised_for_uniform_load(seed):
    inp, g, op = seed
    r1 = mesh_cycle(inp, g, op, n_positions=12, n_points=12)
    r2 = mesh_cycle(inp, g, op, n_positions=12, n_points=12, hertz="iterated")
    assert np.all(r2.iterations >= 2)
    assert r2.mean_mesh_stiffness == pytest.approx(r1.mean_mesh_stiffness, rel=0.03)


# ------------------------------------------------------------------------------------------
# degenerate input


def test_degenerate_inputs(seed):
    inp, g, op = seed
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(InputError) as exc:
            mesh_cycle(inp, g, op, n_positions=12, n_points=8, load=bad)
        assert exc.value.key == "load" and exc.value.unit == "N"
    # a peak pressure above the capacity is a result with a warning (issue 24), not a refusal: 1.7 GPa at
    # 20 kN on the seed pair against a limit of 1 GPa (tests/test_peak_pressure.py: 2.8 GPa on ISO/TR 6336-30's pair)
    with pytest.warns(ContactPressureWarning, match="static capacity 1000 MPa"):
        hot = mesh_cycle(inp, g, op, n_positions=12, n_points=8, load=2e4, pressure_limit=1e9)
    assert 1e9 < hot.max_contact_pressure < PRESSURE_LIMIT and hot.warnings
    with pytest.raises(InputError, match="void"):  # 40 kN: the Hertz band wider than the tooth near its tip
        mesh_cycle(inp, g, op, n_positions=12, n_points=8, load=4e4)
    with pytest.raises(InputError, match="half-width"):  # contact wider than the tooth
        mesh_cycle(inp, g, op, n_positions=12, n_points=8, load=5e6)
    grid = contact_grid(g, 12, 8)
    z = np.zeros(grid.roll.shape)
    z[3] = np.inf  # a position without any flank: no contact possible
    with pytest.raises(InputError, match="no potential contact"):
        mesh_cycle(inp, g, op, n_positions=12, n_points=8, separations=(grid, z))
    with pytest.raises(InputError) as exc:
        mesh_cycle(inp, g, op, n_positions=12, n_points=8, model="fem")
    assert exc.value.key == "model" and "potential_energy" in exc.value.allowed
    with pytest.raises(InputError) as exc:
        mesh_cycle(inp, g, op, n_positions=12, n_points=8, solver="osqp")
    assert exc.value.key == "solver" and "clarabel" in exc.value.allowed


def test_load_sweep_flags_overload(seed):
    inp, g, op = seed
    df = load_sweep(inp, g, op, [10.0, 100.0, 5e6], n_positions=12, n_points=8)
    assert list(df["status"]) == ["ok", "ok", "overload"]
    ok = df[df.status == "ok"]
    assert np.all(np.isfinite(ok["loaded_te_peak_to_peak_um"]))
    assert ok["mean_loaded_te_um"].iloc[1] > ok["mean_loaded_te_um"].iloc[0]


# ------------------------------------------------------------------------------------------
# CLI


def test_cli_json_and_plot(tmp_path, capsys):
    from gearopt.cli import main

    png = tmp_path / "ltca.png"
    rc = main(["ltca", str(SEED), "--json", "--positions", "12", "--points", "10", "--plot", str(png),
               "--output-torque-Nm", "4.2"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    for k in ("mesh_stiffness_N_per_m", "loaded_te_um", "mean_mesh_stiffness_N_per_m",
              "mesh_stiffness_peak_to_peak_N_per_m", "loaded_te_peak_to_peak_um", "loaded_te_harmonics_um",
              "max_contact_pressure_MPa", "face_load_factor", "normal_load_N"):
        assert k in out
    assert len(out["mesh_stiffness_N_per_m"]) == 12 and len(out["loaded_te_harmonics_um"]) == 5
    # both conventions: normal total [N/m] and ISO's transverse per unit face width [N/(mm·µm)]
    bb = math.atan(math.tan(math.radians(16.43)) * math.cos(math.atan(math.tan(math.radians(20)) / math.cos(math.radians(16.43)))))
    assert out["mean_mesh_stiffness_transverse_N_per_mm_um"] == pytest.approx(
        out["mean_mesh_stiffness_N_per_m"] * math.cos(bb) ** 2 / 20.0 / 1e6, rel=1e-9)
    # P = 2 T1 / (d1 cos αn cos β) with T1 = T2 / u = 4.2 / 2 N·m and d1 = z1 mn / cos β (the
    # seed's formula; twice the seed's 23.28 N at twice its 2.1 N·m output torque)
    d1 = 48 * 2e-3 / math.cos(math.radians(16.43))
    p_hand = 2 * (4.2 / 2) / (d1 * math.cos(math.radians(20)) * math.cos(math.radians(16.43)))
    assert out["normal_load_N"] == pytest.approx(p_hand, rel=1e-9)
    assert png.stat().st_size > 0


def test_cli_rejects_bad_options(tmp_path, capsys):
    from gearopt.cli import main

    png = tmp_path / "x.png"
    for args in (["--positions", "5"], ["--points", "1"], ["--output-torque-Nm", "-1"], ["--plot", str(tmp_path / "x.txt")],
                 ["--model", "fem"]):
        assert main(["ltca", str(SEED), "--plot", str(png)] + args if args[0] != "--plot" else ["ltca", str(SEED)] + args) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"gearopt: error: {args[0]} = ") and "allowed is" in err, err  # key, value, allowed
        if args[0] == "--output-torque-Nm":
            assert "N·m" in err  # the unit
    assert not png.exists() and not list(tmp_path.iterdir())


def test_face_coupling_acts_only_through_the_teeth(seed):
    """The tip cut of the model of issues 11–12 (FlexibilityModel.tip_cut, kept for the comparison
    with the FE): where a contact line leaves the pinion over its tip (s > E) the cut chain makes
    the pinion's compliance on the points inside the tooth must not depend on the (fictitious)
    slice compliance assigned beyond the tip, and the points beyond it are decoupled; without the
    cut (all links kept) it does depend on it. Independent check with pasternak_stiffness."""
    from gearopt.ltca.flexibility import flexibility_model, tooth_material, tridiagonal_matrix

    inp, g, op = seed
    fm = flexibility_model(inp, g, op)
    w = np.linspace(0, g.effective_face_width, 30)
    s = g.roll_E + 2e-3 - w * math.tan(g.base_helix_angle)   # crosses the pinion tip E mid-face
    (a1, b1), _ = tooth_material(fm, s)
    inside = s <= g.roll_E
    assert 0 < inside.sum() < s.size
    assert np.array_equal(a1 > 0, inside[1:] & inside[:-1])
    dw, lam = w[1] - w[0], fm.coupling_length
    c = np.full(s.size, 8e-11)
    c_other = c.copy()
    c_other[~inside] = 3e-11   # another value beyond the tip
    F = [np.linalg.inv(tridiagonal_matrix(*pasternak_stiffness(cc, dw, lam, a1, b1))) for cc in (c, c_other)]
    assert np.allclose(F[0][np.ix_(inside, inside)], F[1][np.ix_(inside, inside)], rtol=1e-12, atol=0)
    assert np.all(F[0][np.ix_(inside, ~inside)] == 0.0)
    G = [np.linalg.inv(tridiagonal_matrix(*pasternak_stiffness(cc, dw, lam))) for cc in (c, c_other)]
    assert not np.allclose(G[0][np.ix_(inside, inside)], G[1][np.ix_(inside, inside)], rtol=1e-3, atol=0)


def test_face_coupling_length_from_the_input_file(seed):
    """``[ltca] face_coupling_length_mm`` sets λ of the face coupling (mm at the boundary, m inside):
    the LTCA of the file with λ = 0 equals mesh_cycle(..., coupling_length=0), and a negative value
    is refused naming the key."""
    inp0, g, op = seed
    d = read_toml(SEED)
    d["ltca"] = {"face_coupling_length_mm": 0.0, "model": "potential_energy"}
    inp = parse_input(d, SEED.parent)
    assert inp.ltca.face_coupling_length == 0.0
    assert flexibility_model(inp, g, op).coupling_length == 0.0
    a = mesh_cycle(inp, g, op, n_positions=12, n_points=20).mesh_stiffness
    b = mesh_cycle(inp0, g, op, n_positions=12, n_points=20, coupling_length=0.0).mesh_stiffness
    c = mesh_cycle(inp0, g, op, n_positions=12, n_points=20).mesh_stiffness
    assert np.array_equal(a, b) and not np.allclose(a, c, rtol=1e-3, atol=0)
    d["ltca"] = {"face_coupling_length_mm": -1.0}
    with pytest.raises(InputError) as exc:
        parse_input(d, SEED.parent)
    assert "ltca.face_coupling_length_mm" in str(exc.value) and "mm" in str(exc.value)


@pytest.mark.parametrize("n_positions", [24, 25])
def test_excitation_series_pass_through_every_position(seed, n_positions):
    """The dynamics' k(t), e(t) (MeshExcitation) reproduce the LTCA samples at every position, for
    an even count too (the Nyquist term of the trigonometric interpolant is kept)."""
    inp, g, op = seed
    res = mesh_cycle(inp, g, op, n_positions=n_positions, n_points=20)
    ex = res.excitation()
    k = ex.stiffness(res.time)
    assert np.max(np.abs(k - res.mesh_stiffness)) < 1e-9 * res.mesh_stiffness.mean()
    assert np.allclose(ex.transmission_error(res.time), res.unloaded_te, rtol=0, atol=1e-15)
