"""The three LTCA solvers on every kind of LTCA case: the exact active-set path ("fast", the
default) against Clarabel direct and cvxpy (interior point, independent implementations of the
same QP), the fast path's KKT conditions checked from F directly, and its Clarabel fallback."""

from __future__ import annotations

import json
from dataclasses import replace
from functools import partial
from pathlib import Path

import numpy as np
import pytest

from gearopt.config import load_input
from gearopt.geometry import operating_point, pair_geometry
from gearopt.ltca import make_qp, prepare_cycle, solve_cycle, solve_positions
from gearopt.ltca import active_set as act
from gearopt.ltca.flexibility import hertz_point_compliance, pasternak_stiffness, tridiagonal_matrix

from test_ltca import crowned, load_for_line_load
from test_ltca import make_pair as _make_pair

DATA = Path(__file__).resolve().parents[1] / "data"
SOLVERS = ("fast", "clarabel", "cvxpy")
REL = 1e-6
#: Tolerance of the interior-point references here. At their default 1e-9 the loads of a few
#: lightly loaded points at the edge of a contact patch (modified pair) differ from the active-set
#: solution by ~2e-6 P; at 1e-10 by ~3e-8 P and at 1e-12 by ~3e-10 P, while the active-set
#: solution (a KKT point to rounding) stays put: the difference is the interior point's.
REF_TOL = 1e-10


def _modified():
    inp = load_input(DATA / "seed_pair_modified.toml")
    inp = replace(inp, ltca=replace(inp.ltca, body_coupling=False, model="potential_energy"))
    g = pair_geometry(inp)
    return inp, g, operating_point(inp, g)


def _case(name, body_coupling=False):
    """(prep, load, hertz mode) of the named case (small grids: the physics tests use the same
    kinds of case in tests/test_ltca.py). Independent tooth pairs (``[ltca] body_coupling =
    false``: block-diagonal F, the banded QPs of gearopt.ltca.qp) unless asked; with
    ``body_coupling`` the default slice model's dense F per position (gearopt.ltca.body_coupling,
    the dense QPs of gearopt.ltca.qp_dense)."""
    make_pair = partial(_make_pair, body_coupling=body_coupling)
    if name == "modified":  # TCA separations of tip/end relief, crowning, topography, misalignment
        inp, g, op = _modified() if not body_coupling else load_modified_coupled()
        return prepare_cycle(inp, g, op, n_positions=12, n_points=20), op.normal_load, "linearised"
    if name == "spur_crowned":
        inp, g, op = make_pair(beta=0.0)
        seps = crowned(g, 12, 21, 5e-6)
        return prepare_cycle(inp, g, op, n_positions=12, n_points=21, separations=seps), load_for_line_load(g, 50), None
    if name == "helical_crowned_light":  # a small contact patch: most potential contacts open
        inp, g, op = make_pair()
        seps = crowned(g, 13, 24, 20e-6)
        return prepare_cycle(inp, g, op, n_positions=13, n_points=24, separations=seps), 0.2 * op.normal_load, None
    if name == "iso6336":  # no Hertz term
        inp, g, op = make_pair()
        P = load_for_line_load(g, 200)
        return prepare_cycle(inp, g, op, n_positions=12, n_points=16, model="iso6336", load=P), P, None
    inp, g, op = make_pair(beta=0.0) if name == "spur" else make_pair()
    if name == "iterated":
        seps = crowned(g, 12, 16, 5e-6)
        return prepare_cycle(inp, g, op, n_positions=12, n_points=16, separations=seps, hertz="iterated"), op.normal_load, None
    return prepare_cycle(inp, g, op, n_positions=13, n_points=16), op.normal_load, None


def load_modified_coupled():
    inp = load_input(DATA / "seed_pair_modified.toml")
    inp = replace(inp, ltca=replace(inp.ltca, model="potential_energy"))  # the slice model's dense F
    g = pair_geometry(inp)
    return inp, g, operating_point(inp, g)


def _flexibility(prep, P):
    """F = K1⁻¹ + K2⁻¹ + H of the linearised Hertz mode, rebuilt here from the preparation (as
    physics notes §4 define it: the secant Weber compliance at the mean line load); with the body
    coupling the dense F_struct + H of each position, (G, 1, N, N) with N = n_pairs · n_pts."""
    seg = float(prep.grid.segment_length)
    frac = np.where(prep.potential, prep.fraction, 1.0)
    w0 = P / (prep.fraction.sum(axis=(1, 2)).mean() * seg)
    H = (hertz_point_compliance(prep.fm, w0, prep.radius, prep.h1, prep.h2, seg) / frac
         if prep.fm.model != "iso6336" else np.zeros(prep.separation.shape))
    if prep.dense is not None:
        G = H.shape[0]
        F = prep.dense.copy()
        i = np.arange(F.shape[-1])
        F[:, i, i] += H.reshape(G, -1)
        return F[:, None]
    F = prep.blocks.copy()
    i = np.arange(F.shape[-1])
    F[..., i, i] += H
    return F


def _kkt_shape(prep, a):
    """(G, n_pairs, n_pts) data in the block shape of :func:`_flexibility`'s F."""
    return a if prep.dense is None else a.reshape(a.shape[0], 1, -1)


def _reference_qps(prep):
    """The interior-point references of ``prep`` at REF_TOL: the banded QPs (gearopt.ltca.qp) or,
    with a dense F, the dense ones (gearopt.ltca.qp_dense, cached by solver and size)."""
    if prep.dense is None:
        for s in ("clarabel", "cvxpy"):
            prep._qp[s] = make_qp(s, *prep.grid.roll.shape, hertz=prep.fm.model != "iso6336", tol=REF_TOL)
        return
    from gearopt.ltca.qp_dense import DENSE_QPS

    G = prep.potential.shape[0]
    n = int(prep.potential.reshape(G, -1).sum(axis=1).max())
    prep._qp["dense"] = {(s, G, n): DENSE_QPS[s](G, n, tol=REF_TOL) for s in ("clarabel", "cvxpy")}


def relative_differences(res, P):
    """Max relative differences of each reference against the fast path: δ, k(t), point loads
    (against P) and the tangent stiffness (for the note: ``python tests/test_ltca_solvers.py``)."""
    f = res["fast"]
    rel = lambda a, b: float(np.max(np.abs(a - b) / np.abs(b)))  # noqa: E731
    return {s: {"delta": rel(r.loaded_te, f.loaded_te), "k": rel(r.mesh_stiffness, f.mesh_stiffness),
                "p/P": float(np.max(np.abs(r.point_load - f.point_load)) / P),
                "kt": rel(r.tangent_stiffness, f.tangent_stiffness)}
            for s, r in res.items() if s != "fast"}


def _assert_kkt(F, z, mask, P, p, delta):
    """KKT of min ½pᵀFp + zᵀp s.t. Σp = P, p ≥ 0 from F itself: λ = Fp + z − δ vanishes on the
    contact set and is ≥ 0 elsewhere, p ≥ 0 with Σp = P, pᵢλᵢ = 0."""
    stat, prim, dual, comp = act.kkt_residuals(F, z, mask, P, p, delta)
    scale = float(np.max(delta - np.where(mask, z, np.inf).min(axis=(1, 2))))  # the approach [m]
    assert stat <= 1e-9 * scale
    assert prim <= 1e-12 * P
    assert dual <= 1e-9 * scale
    assert comp <= 1e-9 * P * scale
    assert np.all(p[~mask] == 0)


CASES = ("seed", "spur", "modified", "spur_crowned", "helical_crowned_light", "iso6336", "iterated")
#: Every case with independent tooth pairs, and with the body coupling (the default slice model:
#: a dense F per position) where the model has it (iso6336 has no body term: the same QP).
SOLVER_CASES = [(c, False) for c in CASES] + [(c, True) for c in CASES if c != "iso6336"]


def _three_solvers(name, coupled):
    prep, P, _ = _case(name, body_coupling=coupled)
    assert (prep.dense is not None) == coupled
    _reference_qps(prep)
    return prep, P, {s: solve_cycle(prep, P, solver=s) for s in SOLVERS}


@pytest.mark.parametrize("name, coupled", SOLVER_CASES,
                         ids=[f"{c}-{'coupled' if b else 'independent'}" for c, b in SOLVER_CASES])
def test_three_solvers_agree_and_fast_path_meets_kkt(name, coupled):
    """The fast path against Clarabel direct and cvxpy (independent interior-point
    implementations of the same QP: banded for independent tooth pairs, dense with the body
    coupling) on loads, δ and k(t) to 1e-6 relative, and its KKT conditions from F itself."""
    prep, P, res = _three_solvers(name, coupled)
    f = res["fast"]
    assert f.solver == "fast" and f.solver_fallback == ()
    for s in ("clarabel", "cvxpy"):
        r = res[s]
        assert r.solver == s
        assert np.allclose(r.loaded_te, f.loaded_te, rtol=REL, atol=0)
        assert np.allclose(r.mesh_stiffness, f.mesh_stiffness, rtol=REL, atol=0)
        assert np.max(np.abs(r.point_load - f.point_load)) <= REL * P
        assert np.allclose(r.tangent_stiffness, f.tangent_stiffness, rtol=1e-5, atol=0)
    if name == "iterated":
        assert np.all(f.iterations >= 2) and np.array_equal(f.iterations, res["clarabel"].iterations)
        assert np.array_equal(f.iterations, res["cvxpy"].iterations)
        return
    _assert_kkt(_flexibility(prep, P), _kkt_shape(prep, prep.separation), _kkt_shape(prep, prep.potential), P,
                _kkt_shape(prep, f.point_load), f.loaded_te)
    if name in ("helical_crowned_light", "spur_crowned", "modified"):
        assert (f.in_contact < prep.potential).any()  # a case where the active set does work


def test_random_positions_all_solvers_and_kkt():
    """Random SPD blocks and separations (tests/test_ltca.py's generator) through solve_positions."""
    rng = np.random.default_rng(7)
    G, nb, m = 5, 3, 15
    c = rng.uniform(5e-11, 1e-10, (G, nb, m))
    k1 = pasternak_stiffness(c, 0.5e-3, 2e-3)
    k2 = pasternak_stiffness(c * rng.uniform(0.8, 1.2, c.shape), 0.5e-3, 2e-3)
    h = rng.uniform(1e-9, 3e-9, (G, nb, m))
    z = rng.uniform(0, 1e-6, (G, nb, m))
    mask = rng.uniform(size=(G, nb, m)) < 0.8
    P = 150.0
    out = {s: solve_positions(k1, k2, h, z, mask, P, 0.5e-3, qp=make_qp(s, G, nb, m, tol=None if s == "fast" else REF_TOL))
           for s in SOLVERS}
    pf, df, gf, sf = out["fast"]
    for s in ("clarabel", "cvxpy"):
        p, d, gap, _ = out[s]
        assert np.allclose(d, df, rtol=REL, atol=0)
        assert np.max(np.abs(p - pf)) <= REL * P
    F = (np.linalg.inv(tridiagonal_matrix(*k1)) + np.linalg.inv(tridiagonal_matrix(*k2))
         + np.einsum("gki,ij->gkij", h, np.eye(m)))
    _assert_kkt(F, z, mask, P, pf, df)
    assert sf.converged.all() and sf.fallback == ()
    assert (pf[mask] == 0).any()  # some potential contacts stay open
    # the returned gaps are λ, and the returned tangent stiffness is 1ᵀF_S⁻¹1 of the contact set
    from gearopt.ltca.cycle import tangent_stiffness

    assert np.allclose(gf, np.where(mask, np.einsum("gkij,gkj->gki", F, pf) + z - df[:, None, None], 0), rtol=0,
                       atol=1e-12 * df.max())
    assert np.allclose(sf.tangent_stiffness, tangent_stiffness(F, pf > 0), rtol=1e-10)


def test_warm_start_from_any_set_gives_the_same_solution():
    """The solution does not depend on the starting set (the KKT point is unique): the Winkler
    guess, all potential contacts closed, the exact set, its complement, a random set, the
    neighbour's set; the exact set takes one pass."""
    prep, P, _ = _case("helical_crowned_light")
    F = _flexibility(prep, P)
    z, mask = prep.separation, prep.potential
    ref = act.active_set(F, z, mask, P)
    rng = np.random.default_rng(3)
    for start in (None, mask, ref.contact, mask & ~ref.contact, rng.uniform(size=z.shape) < 0.5):
        s = act.active_set(F, z, mask, P, active=start)
        assert s.converged.all()
        assert np.array_equal(s.contact, ref.contact)
        assert np.allclose(s.delta, ref.delta, rtol=1e-12, atol=0)
    assert np.all(act.active_set(F, z, mask, P, active=ref.contact).passes == 1)
    nb = act.solve_fast(F, z, mask, P, neighbours=True)  # even positions cold, odd ones from their neighbour
    assert np.array_equal(nb.contact, ref.contact)
    assert np.allclose(nb.delta, ref.delta, rtol=1e-12, atol=0)


def test_unconverged_positions_fall_back_to_clarabel_and_are_reported(monkeypatch, tmp_path, capsys):
    prep, P, _ = _case("helical_crowned_light")
    ref = solve_cycle(prep, P, solver="clarabel")
    monkeypatch.setattr(act, "MAX_PASSES", 1)  # one pass cannot reach the patch from all-closed
    monkeypatch.setattr(act, "cold_start", lambda z, mask, *a, **k: np.asarray(mask, bool).copy())  # (the Winkler
    # guess reaches it in one pass at every position of this case)
    r = solve_cycle(prep, P)
    assert len(r.solver_fallback) > 0 and all(0 <= i < 13 for i in r.solver_fallback)
    assert np.allclose(r.loaded_te, ref.loaded_te, rtol=REL, atol=0)
    assert np.max(np.abs(r.point_load - ref.point_load)) <= REL * P
    # without the stiffness data there is no fallback: a SolverError naming the positions
    from gearopt.errors import SolverError

    with pytest.raises(SolverError, match="positions"):
        act.solve_fast(_flexibility(prep, P), prep.separation, prep.potential, P)
    # the CLI's JSON reports the list (empty when the fast path solved every position)
    monkeypatch.undo()
    from gearopt.cli import main

    assert main(["ltca", str(DATA / "seed_pair.toml"), "--json", "--positions", "12", "--points", "10"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["solver"] == "fast" and out["solver_fallback_positions"] == []
    assert main(["ltca", str(DATA / "seed_pair.toml"), "--json", "--positions", "12", "--points", "10",
                 "--solver", "clarabel"]) == 0
    assert json.loads(capsys.readouterr().out)["solver"] == "clarabel"


@pytest.mark.parametrize("name", ("modified", "helical_crowned_light", "seed"))
def test_structural_blocks_plus_hertz_diagonal_equal_the_assembled_flexibility(name):
    """The fast solver given K1⁻¹ + K2⁻¹ and the Hertz diagonal apart (as solve_cycle calls it, no
    dense copy) gives the loads and δ of the assembled F bit for bit and the gaps to rounding, in
    one batch and with the neighbour starts."""
    prep, P, _ = _case(name)
    F = _flexibility(prep, P)
    H = np.diagonal(F, axis1=-2, axis2=-1) - np.diagonal(prep.blocks, axis1=-2, axis2=-1)
    z, mask = prep.separation, prep.potential
    for kw in ({}, {"neighbours": True}):
        a = act.solve_fast(F, z, mask, P, **kw)
        b = act.solve_fast(prep.blocks, z, mask, P, diag=H, **kw)
        assert np.array_equal(a.p, b.p) and np.array_equal(a.delta, b.delta) and np.array_equal(a.passes, b.passes)
        assert np.allclose(a.gap, b.gap, rtol=0, atol=1e-13 * float(a.delta.max()))
        assert np.array_equal(a.tangent_stiffness, b.tangent_stiffness)
    assert np.array_equal(act.full_blocks(prep.blocks, H), F)


@pytest.mark.parametrize("coupled", (False, True))
def test_warm_start_from_a_result_at_another_load_gives_the_same_cycle(coupled):
    """solve_cycle(start=) (the rating's cycle at KA Kv Fn from the nominal one): the same result
    as the cold start, to rounding, independent and body-coupled pairs; a start of the wrong shape
    is refused."""
    prep, P, _ = _case("modified", body_coupling=coupled)
    nominal = solve_cycle(prep, P)
    cold = solve_cycle(prep, 1.6 * P)
    warm = solve_cycle(prep, 1.6 * P, start=nominal)
    assert np.array_equal(warm.in_contact, cold.in_contact)
    assert np.allclose(warm.loaded_te, cold.loaded_te, rtol=1e-13, atol=0)
    assert np.max(np.abs(warm.point_load - cold.point_load)) <= 1e-12 * P
    assert np.allclose(warm.mesh_stiffness, cold.mesh_stiffness, rtol=1e-12, atol=0)
    from gearopt.errors import InputError

    with pytest.raises(InputError, match="start"):
        solve_cycle(prep, P, start=np.ones((2, 2), bool))


if __name__ == "__main__":  # the figures of the solver cross-check: max relative differences per case
    import time

    for c, b in SOLVER_CASES:
        t0 = time.perf_counter()
        _prep, _P, _res = _three_solvers(c, b)
        d = relative_differences(_res, _P)
        print(f"{c:22s} {'coupled' if b else 'independent':11s} " + "  ".join(
            f"{s}: " + " ".join(f"{k} {v:.1e}" for k, v in v_.items()) for s, v_ in d.items())
            + f"  ({time.perf_counter() - t0:.2f} s)")


@pytest.mark.parametrize("name", ("modified", "helical_crowned_light", "seed"))
def test_position_loop_equals_the_block_loop_on_one_block_per_position(name, monkeypatch):
    """With one block per position (the dense F of the body-coupled model), the active set keeps
    only the positions not converged yet (``_single_block_passes``): the same exchanges as the
    general block loop, so the same loads, δ, gaps, sets and passes bit for bit; also from a warm
    start, with the single-exchange safeguard forced, and when it stops unconverged."""
    prep, P, _ = _case(name, body_coupling=True)
    F = _flexibility(prep, P)
    G = F.shape[0]
    z, mask = prep.separation.reshape(G, 1, -1), prep.potential.reshape(G, 1, -1)
    rng = np.random.default_rng(7)
    runs = [({}, 3), ({"active": rng.uniform(size=z.shape) < 0.5}, 3), ({"active": mask}, 0),
            ({"active": mask, "max_passes": 1}, 3)]
    for i, (kw, safeguard) in enumerate(runs):
        monkeypatch.setattr(act, "SAFEGUARD", safeguard)
        out = []
        for block_loop in (True, False):
            monkeypatch.setattr(act, "_BLOCK_LOOP", block_loop)
            out.append(act.active_set(F, z, mask, 1.3 * P, **kw))
        a, b = out
        for f in ("p", "delta", "gap", "contact", "tangent_stiffness", "passes", "converged"):
            assert np.array_equal(getattr(a, f), getattr(b, f)), (i, f)
        if name != "seed":  # unmodified flanks: all closed is the solution
            assert a.converged.all() == (i != 3)  # one pass from all closed does not reach every set
