"""The Newton system assembled from the structure of the collocation equations
(gearopt.dynamics.colloc_jacobian) against CasADi's differentiation of the expanded residual graph
(jacobian="ad", the previous default): the same pattern and matrix to rounding, with and without
the null mode and with a fixed ε; the same periodic solutions; and the numpy modal analysis (no
scipy in `gearopt dynamics`) against scipy's generalised eigensolver, with a rigid-body basis that
depends on the subspace only."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from gearopt.dynamics import periodic as P
from gearopt.dynamics import periodic_problem


def _duffing_rhs(x, u, p, eps):
    """A forced, damped Duffing oscillator with a smoothed dead zone (2 states, 1 input)."""
    gap = p[2]
    s = x[0] / ca.sqrt(x[0] ** 2 + eps ** 2)
    spring = p[0] * (x[0] - gap * s) + p[1] * x[0] ** 3
    return [x[1], u[0] - 0.05 * x[1] - spring]


def _problems(rhs, nx, nu, n_p, n, d, **kw):
    return [P.PeriodicProblem(rhs, nx, nu, n_p, n, d, "legendre", "newton", jacobian=j, **kw)
            for j in ("structural", "ad")]


def _both_jacobians(prob_s, prob_a, z, params):
    _, jac = prob_s._newton if prob_s._newton is not None else (None, None)
    assert jac is not None  # built with the default rootfinder
    Js, Rs = jac(z, params)
    ad = prob_a.residual.expand().factory("jz", ["i0", "i1"], ["jac:o0:i0", "o0"])
    Ja, Ra = ad(z, params)
    return Js, Rs, Ja, Ra


@pytest.mark.parametrize("null", [False, True])
def test_structural_jacobian_equals_the_differentiated_graph_of_the_gear_model(null):
    from gearopt.dynamics import model as gm

    ps, pa = _problems(gm.rhs, gm.N_X, gm.N_U, gm.N_P, 6, 3, null_mode=null)
    rng = np.random.default_rng(3)
    n_z, n_par = ps._Z.numel(), ps._Pall.numel()
    for _ in range(3):
        z = rng.standard_normal(n_z)
        params = np.abs(rng.standard_normal(n_par)) + 0.5  # positive scales, ε, period
        Js, Rs, Ja, Ra = _both_jacobians(ps, pa, z, params)
        assert Js.sparsity() == Ja.sparsity()
        scale = np.abs(Ja.full()).max()
        np.testing.assert_allclose(Js.full(), Ja.full(), rtol=0, atol=1e-13 * scale)
        # the residual of the Newton functions is the problem's residual
        r = np.asarray(ps.residual(z, params)).ravel()
        np.testing.assert_allclose(np.asarray(Rs).ravel(), r, rtol=0, atol=1e-12 * np.abs(r).max())
        g = ps._newton[0]
        np.testing.assert_allclose(np.asarray(g(z, params)).ravel(), r, rtol=0, atol=1e-12 * np.abs(r).max())


def test_structural_jacobian_with_a_fixed_eps_and_a_small_model():
    ps, pa = (P.PeriodicProblem(_duffing_rhs, 2, 1, 3, 5, 2, "radau", "newton", fixed_eps=1e-3, jacobian=j)
              for j in ("structural", "ad"))
    rng = np.random.default_rng(5)
    z = rng.standard_normal(ps._Z.numel())
    params = np.abs(rng.standard_normal(ps._Pall.numel())) + 0.5
    Js, _, Ja, _ = _both_jacobians(ps, pa, z, params)
    assert Js.sparsity() == Ja.sparsity()
    np.testing.assert_allclose(Js.full(), Ja.full(), rtol=0, atol=1e-13 * np.abs(Ja.full()).max())


def test_forced_duffing_orbit_is_the_same_with_either_jacobian():
    """The rootfinder really uses the structural Jacobian (a wrong one would not converge in the
    same number of Newton steps) and lands on the same orbit."""
    N, d = 12, 3
    ps, pa = _problems(_duffing_rhs, 2, 1, 3, N, d)
    T = 2 * np.pi / 1.3
    t = ps.collocation_times(T)
    U = (0.3 * np.cos(2 * np.pi * t / T))[None, :]
    p = np.array([1.0, 0.2, 0.1])
    tn = ps.node_times(T)
    guess = np.stack([0.2 * np.cos(2 * np.pi * tn / T), -0.2 * 2 * np.pi / T * np.sin(2 * np.pi * tn / T)])
    a = ps.solve(T, p, U, 1e-2, guess, floquet=True)
    b = pa.solve(T, p, U, 1e-2, guess, floquet=True)
    assert a.iterations == b.iterations and a.residual <= 1e-9
    np.testing.assert_allclose(a.nodes, b.nodes, rtol=0, atol=1e-10 * np.abs(b.nodes).max())
    np.testing.assert_allclose(np.sort(np.abs(a.multipliers)), np.sort(np.abs(b.multipliers)), atol=1e-9)


def test_gear_orbit_with_either_jacobian(seed_path, monkeypatch):
    from gearopt.config import load_input
    from gearopt.dynamics.model import build_model
    from gearopt.excitation import MeshExcitation
    from gearopt.geometry import operating_point, pair_geometry
    from gearopt.spectrum import FourierSeries

    inp = load_input(seed_path)
    g = pair_geometry(inp)
    op = operating_point(inp, g)
    kbar, T = 2.0e8, op.mesh_period
    ex = MeshExcitation(FourierSeries(T, kbar, np.array([0.05]) * kbar, np.zeros(1)),
                        FourierSeries(T, 0.0, np.array([0.02e-6]), np.zeros(1)), op.normal_load)
    model = build_model(inp, g, op, ex)
    sols = {}
    for jac in ("structural", "ad"):
        monkeypatch.setattr(periodic_problem, "DEFAULT_JACOBIAN", jac)  # where get_problem reads it
        monkeypatch.setenv("GEAROPT_CACHE_DIR", "off")
        sols[jac] = P.periodic_solution(model, None, n_intervals=8, degree=2)
    a, b = sols["structural"], sols["ad"]
    np.testing.assert_allclose(a.nodes, b.nodes, rtol=0, atol=1e-9 * np.abs(b.nodes).max())
    np.testing.assert_allclose(np.abs(a.multipliers), np.abs(b.multipliers), atol=1e-8)


def test_unknown_jacobian_is_an_input_error():
    from gearopt.errors import InputError

    with pytest.raises(InputError, match="jacobian"):
        P.PeriodicProblem(_duffing_rhs, 2, 1, 3, 4, 2, jacobian="finite differences")


# ---------------------------------------------------------------------------------------------
# modal analysis without scipy
# ---------------------------------------------------------------------------------------------
def test_numpy_modes_against_scipy_generalised_eigh():
    import scipy.linalg as sla

    from gearopt.dynamics.linear import _undamped_modes

    rng = np.random.default_rng(11)
    for rank in (8, 7, 6):
        A = rng.standard_normal((8, rank))
        K = A @ A.T
        m = rng.uniform(0.2, 5.0, 8)
        w2, phi = _undamped_modes(K, m, True)
        w2_ref, phi_ref = sla.eigh(K, np.diag(m))
        np.testing.assert_allclose(w2, w2_ref, rtol=0, atol=1e-12 * w2_ref.max())
        np.testing.assert_allclose(phi.T @ np.diag(m) @ phi, np.eye(8), atol=1e-12)
        np.testing.assert_allclose(K @ phi, np.diag(m) @ phi * w2, atol=1e-10 * np.abs(K).max())
        # simple eigenvalues: the same shapes up to the sign, which is fixed (largest entry > 0)
        simple = slice(8 - rank, 8)
        np.testing.assert_allclose(np.abs(phi[:, simple]), np.abs(phi_ref[:, simple]), atol=1e-8)
        big = np.abs(phi).argmax(axis=0)
        assert np.all(phi[big, np.arange(8)] > 0)
    # non-symmetric K (e.g. friction terms): eig of M⁻¹K against scipy's generalised eig
    K = K + 0.01 * rng.standard_normal((8, 8)) * np.abs(K).max()
    w2, phi = _undamped_modes(K, m, False)
    ref = np.sort(sla.eig(K, np.diag(m))[0].real)
    np.testing.assert_allclose(w2, ref, rtol=0, atol=1e-10 * np.abs(ref).max())


def test_rigid_body_basis_depends_on_the_subspace_only():
    from gearopt.dynamics.linear import _subspace_basis

    rng = np.random.default_rng(2)
    m = rng.uniform(0.5, 3.0, 8)
    for r in (1, 2, 3):
        Q = rng.standard_normal((8, r))
        bases = [_subspace_basis(Q @ rng.standard_normal((r, r)), m) for _ in range(3)]
        for B in bases:
            np.testing.assert_allclose(B.T @ np.diag(m) @ B, np.eye(r), atol=1e-12)
            # the same subspace as Q
            np.testing.assert_allclose(B - Q @ np.linalg.lstsq(Q, B, rcond=None)[0], 0, atol=1e-12)
            np.testing.assert_allclose(B, bases[0], atol=1e-12)
