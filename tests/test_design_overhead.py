"""Per-design overheads removed without changing a number (issue 13): the dynamic friction terms
from the state-independent sampling kept on the friction context, the range check that skips what
it has already reported, and the guards' natural frequencies from the eigenvalues alone."""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pytest

from gearopt import friction as fr
from gearopt.friction import sampling as fs
from gearopt.config import load_input
from gearopt.geometry import contact_grid, operating_point, pair_geometry

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def seed_dist():
    inp = load_input(ROOT / "data" / "seed_pair.toml")
    g = pair_geometry(inp)
    op = operating_point(inp, g)
    dist = fr.uniform_load_distribution(g, op, contact_grid(g, 24, 20))
    return inp, g, op, dist


def _state(ctx, P, M=96):
    t = np.arange(M) * ctx.period / M
    F = P * (1 + 0.6 * np.sin(2 * np.pi * 3 * t / ctx.period))
    F[4], F[5] = -2.0, 0.0  # contact loss at two samples
    lam = 3e-6 * np.cos(2 * np.pi * t / ctx.period)
    return t, F, lam


def _arrays(ft):
    return np.stack([ft.mu, ft.chi_mu, ft.chi_mu_s1, ft.chi_mu_s2])


def _same(a, b, law):
    """To rounding, term by term (the sampled path sums μ q per time over the candidate points,
    F(t) cancelled from the load-weighted means, and for Xu–Kahraman splits the formula into a
    factor of F(t) per time and kept per-point powers; both regroup sums and products): 1e-13 of
    each term's largest magnitude (measured: <= 5e-15)."""
    scale = np.abs(b).max(axis=1, keepdims=True)
    return np.all(np.abs(a - b) <= 1e-13 * np.where(scale > 0, scale, 1.0))


@pytest.mark.parametrize("law", fr.LAWS)
def test_sampled_friction_terms_equal_the_direct_evaluation(seed_dist, law):
    """For every law, with contact loss and λ(t), over several states at one time grid (as the
    friction loop asks) and at a second grid."""
    inp, g, op, dist = seed_dist
    P = op.normal_load
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fr.FrictionRangeWarning)
        ctx = fr.friction_context(inp, g, op, dist, law=law)
        t, F, lam = _state(ctx, P)
        for scale in (1.0, 0.5, 1.7):
            a = fr.dynamic_friction_terms(ctx, t, scale * F, scale * lam)
            b = fr.dynamic_friction_terms(ctx, t, scale * F, scale * lam, sampled=False)
            assert _same(_arrays(a), _arrays(b), law)
            assert np.all(a.mu[[4, 5]] == 0.0) and np.all(a.mu[6:] > 0 if law != "constant" else a.mu[6:] >= 0)
        Fp = np.maximum(F, 0.1 * P)  # no contact loss: every candidate point carries load
        assert _same(_arrays(fr.dynamic_friction_terms(ctx, t, Fp, lam)),
                     _arrays(fr.dynamic_friction_terms(ctx, t, Fp, lam, sampled=False)), law)
        t2 = t[::2] + 0.1 * ctx.dt
        a2 = fr.dynamic_friction_terms(ctx, t2, F[::2], lam[::2])
        assert _same(_arrays(a2), _arrays(fr.dynamic_friction_terms(ctx, t2, F[::2], lam[::2], sampled=False)), law)
        assert len(ctx.__dict__["_friction_sampling"]) == 2


def test_friction_sampling_is_kept_per_exact_time_grid_and_cannot_go_stale(seed_dist):
    inp, g, op, dist = seed_dist
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fr.FrictionRangeWarning)
        ctx = fr.friction_context(inp, g, op, dist)
    t, F, lam = _state(ctx, op.normal_load)
    s = fs.sampling(ctx, t)
    assert fs.sampling(ctx, t.copy()) is s  # the same grid: kept
    t_b = t.copy()
    t_b[7] = np.nextafter(t_b[7], np.inf)
    assert fs.sampling(ctx, t_b) is not s  # one time one ulp off: a grid of its own
    # the sampling is read-only, and so is every context array it was derived from
    for a in (s.fraction, s.cand_roll, s.cand_segment, s.chi, s.weights, ctx.roll, ctx.fraction, ctx.next_roll,
              ctx.next_fraction, ctx.segment_length, ctx.next_segment_length):
        with pytest.raises(ValueError):
            a[(0,) * a.ndim] = 1.0
    # a context made from it (another speed, replace) starts afresh and matches the direct path
    fast = ctx.with_speed(2 * op.input_speed)
    assert "_friction_sampling" not in fast.__dict__
    t2 = t * 0.5
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fr.FrictionRangeWarning)
        a = fr.dynamic_friction_terms(fast, t2, F, lam)
        b = fr.dynamic_friction_terms(fast, t2, F, lam, sampled=False)
    assert _same(_arrays(a), _arrays(b), "xu_kahraman")
    assert "_friction_sampling" not in dataclasses.replace(ctx, law="constant").__dict__
    # the LTCA's / distribution's arrays are not frozen by the context (copies)
    assert dist.roll.flags.writeable


def test_range_check_reports_every_evaluation_to_a_record_and_warns_once(seed_dist):
    """The seed pair's Hertz pressure leaves the Xu–Kahraman range at the light end: the warning
    is issued once; a range_record() sees the weighted range of every evaluation (so skipping the
    computation after the warning, with no record open, loses nothing)."""
    inp, g, op, dist = seed_dist
    P = op.normal_load
    fr.reset_range_warnings()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ctx = fr.friction_context(inp, g, op, dist)
        t, F, lam = _state(ctx, P)
        fr.dynamic_friction_terms(ctx, t, 0.3 * F, lam)
        with fr.range_record() as rec:
            fr.dynamic_friction_terms(ctx, t, 0.3 * F, lam)
            first = dict(rec)
            fr.dynamic_friction_terms(ctx, t, 0.1 * F, lam)  # lower pressures: the recorded minimum drops
    names = [str(w.message).split()[1] for w in caught if issubclass(w.category, fr.FrictionRangeWarning)]
    assert "hertz_pressure_GPa" in first and len(names) == len(set(names))
    assert rec["hertz_pressure_GPa"][0] < first["hertz_pressure_GPa"][0]
    # the direct evaluation records the same minimum for the same state
    with fr.range_record() as rec2:
        fr.dynamic_friction_terms(ctx, t, 0.1 * F, lam, sampled=False)
    assert rec2["hertz_pressure_GPa"][0] == rec["hertz_pressure_GPa"][0]
    fr.reset_range_warnings()


def test_natural_frequencies_equal_the_modal_analysis(seed_dist):
    """Eigenvalues only (symmetric K, and the non-symmetric K with friction) against modes()."""
    from gearopt.commands.dynamics import prepare_case
    from gearopt.dynamics import linear

    inp, g, op, dist = seed_dist
    model = prepare_case(inp)["model"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fr.FrictionRangeWarning)
        ctx = fr.friction_context(inp, g, op, dist)
        terms = fr.quasi_static_friction_terms(ctx, 64, op.normal_load)
    for friction in (None, terms):
        lin = linear.linearise(model, friction)
        sym = np.allclose(lin.K, lin.K.T, rtol=0, atol=1e-9 * np.max(np.abs(lin.K)))
        assert sym == (friction is None)
        f = linear.natural_frequencies(model, linear=lin)
        ref = linear.modes(model, linear=lin).frequencies
        assert f.shape == ref.shape and np.allclose(f, ref, rtol=1e-12, atol=0)
        # without a linear system the guards difference the displacement columns only: the same K
        M, K = linear._mass_stiffness(model, friction)
        assert np.array_equal(K, lin.K) and np.array_equal(M, lin.M)
        assert np.array_equal(linear.natural_frequencies(model, friction), f)


@pytest.mark.parametrize("speed_factor", (1.0, 0.02))
def test_sampled_xu_kahraman_records_the_same_ranges_as_the_direct_path(seed_dist, speed_factor):
    """The names the sampled path skips (every candidate inside) cannot hide an extrapolation: at
    2 % of the seed speed the entraining velocity leaves the range, and both paths record the same
    ranges of every input, with the same warnings."""
    inp, g, op, dist = seed_dist
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fr.FrictionRangeWarning)
        ctx = fr.friction_context(inp, g, op, dist).with_speed(speed_factor * op.input_speed)
    t, F, lam = _state(ctx, op.normal_load)
    recs, msgs = [], []
    for sampled in (True, False):
        fr.reset_range_warnings()
        with warnings.catch_warnings(record=True) as caught, fr.range_record() as rec:
            warnings.simplefilter("always")
            ft = fr.dynamic_friction_terms(ctx, t, F, lam, sampled=sampled)
        recs.append(dict(rec))
        msgs.append(sorted(str(w.message) for w in caught))
    assert recs[0] == recs[1] and msgs[0] == msgs[1]
    assert ("entraining_velocity_m_per_s" in recs[0]) == (speed_factor < 1)
    assert np.all(ft.mu[6:] > 0)
    fr.reset_range_warnings()


def test_available_memory_is_the_meminfo_value():
    from gearopt.guards import available_memory

    meminfo = Path("/proc/meminfo")
    if not meminfo.exists():
        pytest.skip("no /proc/meminfo")
    line = next(ln for ln in meminfo.read_text().splitlines() if ln.startswith("MemAvailable:"))
    assert available_memory() == pytest.approx(float(line.split()[1]) * 1024.0, rel=0.05)  # it moves meanwhile


# ------------------------------------------------------------------ the LTCA structure memo


def _prep_of(changes=(), **kw):
    import copy

    from gearopt.config import parse_input, read_toml, set_key_inplace
    from gearopt.ltca.cycle import prepare_cycle

    raw = copy.deepcopy(read_toml(ROOT / "data" / "seed_pair.toml"))
    for k, v in changes:
        set_key_inplace(raw, k, v)
    inp = parse_input(raw, str(ROOT / "data"))
    g = pair_geometry(inp)
    op = operating_point(inp, g)
    kw = {"n_positions": 12, "n_points": 10, "model": "potential_energy", **kw}  # the slice model's structure memo
    return prepare_cycle(inp, g, op, load=op.normal_load, **kw)


_STRUCT = ("blocks", "radius", "h1", "h2")


def _same_structure(a, b) -> bool:
    dense = (a.dense is None and b.dense is None) or (a.dense is not None and b.dense is not None
                                                      and np.array_equal(a.dense, b.dense))
    return dense and all(np.array_equal(getattr(a, n), getattr(b, n)) for n in _STRUCT) and all(
        np.array_equal(x, y) for x, y in zip((*a.k1, *a.k2), (*b.k1, *b.k2)))


def test_ltca_structure_is_kept_across_flank_modifications_and_equals_a_fresh_one(monkeypatch):
    from gearopt.ltca import structure_memo as sm

    calls = []
    real = sm.compute
    monkeypatch.setattr(sm, "compute", lambda *a, **k: calls.append(1) or real(*a, **k))
    a = _prep_of()
    b = _prep_of((("modifications.pinion.tip_relief.amount_um", 8.0), ("modifications.gear.lead_crowning_um", 3.0)))
    assert len(calls) == 1  # the modified design reuses the structure
    assert not np.array_equal(a.separation, b.separation)  # ... not its separations
    monkeypatch.setenv("GEAROPT_LTCA_MEMO", "off")
    fresh = _prep_of((("modifications.pinion.tip_relief.amount_um", 8.0), ("modifications.gear.lead_crowning_um", 3.0)))
    assert len(calls) == 2 and _same_structure(b, fresh)
    assert b.dense is not None  # the slice model: the body-coupled dense F is kept too
    assert np.array_equal(b.separation, fresh.separation)
    for arr in (b.blocks, b.radius, b.k1[0], b.dense):  # what the next design receives cannot be changed
        with pytest.raises(ValueError):
            arr[(0,) * arr.ndim] = 0.0


@pytest.mark.parametrize("changes, kw", [
    ((("pair.helix_angle_deg", 15.0),), {}),
    ((("pinion.material", {"youngs_modulus_GPa": 190.0, "poisson_ratio": 0.3, "density_kg_m3": 7850.0}),), {}),
    ((("gear.bore_diameter_mm", 60.0),), {}),
    ((("ltca.face_coupling_length_mm", 1.0),), {}),
    ((), {"n_points": 12}),
    ((), {"hertz": "iterated"}),
    ((), {"model": "iso6336"}),
    ((("ltca.body_coupling", False),), {}),
    ((("operating.output_torque_Nm", 4.2),), {"model": "iso6336"}),
])
def test_any_structural_input_gives_a_structure_of_its_own(monkeypatch, changes, kw):
    """Each input the structure is computed from changes the key: a fresh computation, equal to one
    without the memo (so a stale structure cannot be served)."""
    from gearopt.ltca import structure_memo as sm

    if kw.get("model") == "iso6336" and changes:
        _prep_of(**kw)  # the iso6336 model at the nominal torque first: the torque must not hit it
    else:
        _prep_of()
    calls = []
    real = sm.compute
    monkeypatch.setattr(sm, "compute", lambda *a, **k: calls.append(1) or real(*a, **k))
    got = _prep_of(changes, **kw)
    assert len(calls) == 1
    monkeypatch.setenv("GEAROPT_LTCA_MEMO", "off")
    assert _same_structure(got, _prep_of(changes, **kw))


def test_ltca_structure_memo_is_bounded():
    from gearopt.ltca import structure_memo as sm

    for n in range(sm.MAX_ENTRIES + 2):
        _prep_of(n_points=6 + n)
    assert len(sm._MEMO) == sm.MAX_ENTRIES


def test_fourier_series_by_matrix_products_equals_the_term_by_term_sum():
    """FourierSeries values and derivatives (one harmonic sum as a matrix-vector product) against
    the series summed term by term here; evaluate_series (shared trigonometric matrices) equals the
    single evaluations bit for bit."""
    from gearopt.spectrum import FourierSeries, evaluate_series

    rng = np.random.default_rng(5)
    T = 4.1e-4
    k = FourierSeries(T, 3e8, rng.normal(size=11) * 1e7, rng.normal(size=11) * 1e7)
    e = FourierSeries(T, 1e-6, rng.normal(size=11) * 1e-7, rng.normal(size=11) * 1e-7)
    t = rng.uniform(-T, 3 * T, 97)
    W = 2 * np.pi / T
    for fs in (k, e):
        for d in (0, 1, 2):
            ref = sum((W * n) ** d * (a * np.cos(W * n * t + d * np.pi / 2) + b * np.sin(W * n * t + d * np.pi / 2))
                      for n, a, b in zip(range(1, 12), fs.cos, fs.sin)) + (fs.mean if d == 0 else 0.0)
            assert np.allclose(fs(t, d), ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
    together = evaluate_series([(k, 0), (e, 0), (e, 1)], t)
    for got, single in zip(together, (k(t), e(t), e(t, 1))):
        assert np.array_equal(got, single)
    assert np.shape(k(0.1 * T)) == () and k(np.zeros((2, 3))).shape == (2, 3)
    assert np.array_equal(FourierSeries(T, 2.0, np.zeros(0), np.zeros(0))(t), np.full(t.shape, 2.0))


def test_harmonic_solve_by_second_order_elimination_equals_the_full_systems():
    """(s I − A) X = G: the half-size elimination for A = [[0, I], [A21, A22]] against the full
    complex systems solved one by one here; any other A goes through the full batched solve."""
    from gearopt.dynamics.periodic_guess import _harmonic_solve

    rng = np.random.default_rng(11)
    h, n = 8, 40
    s = 1j * np.arange(1, n + 1) * 2 * np.pi * 2432.0
    G = rng.normal(size=(2 * h, n)) + 1j * rng.normal(size=(2 * h, n))
    comp = np.block([[np.zeros((h, h)), np.eye(h)], [-rng.uniform(1e6, 1e9, (h, h)), -rng.uniform(10, 1e3, (h, h))]])
    general = comp + 1e-3 * rng.normal(size=comp.shape)
    for A in (comp, general):
        X = _harmonic_solve(A, s, G)
        ref = np.stack([np.linalg.solve(sk * np.eye(2 * h) - A, G[:, k]) for k, sk in enumerate(s)], axis=1)
        assert np.allclose(X, ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max())


def test_collocation_grid_is_kept_and_read_only():
    from gearopt.dynamics.periodic import CollocationGrid

    g = CollocationGrid.make(24, 3)
    assert CollocationGrid.make(24, 3, "legendre") is g and CollocationGrid.make(24, 2) is not g
    with pytest.raises(ValueError):
        g.C[0, 0] = 1.0


def test_spd_tridiagonal_inverse_equals_the_dense_inverse():
    """Against numpy.linalg.inv on Pasternak tooth stiffnesses (the LTCA's K1, K2, free ends, a cut
    link) and random SPD M-matrices; a matrix that is not positive definite is refused."""
    from gearopt.ltca.flexibility import pasternak_stiffness, tridiagonal_matrix
    from gearopt.ltca.tridiagonal import spd_tridiagonal_inverse

    rng = np.random.default_rng(4)
    c = rng.uniform(5e-11, 1e-10, (6, 3, 17))
    link = np.ones((6, 3, 16))
    link[0, 0, 5] = 0.0
    cases = [pasternak_stiffness(c, 0.5e-3, 2e-3, link), pasternak_stiffness(c, 0.5e-3, 0.0),
             (rng.uniform(2, 3, (4, 40)), -rng.uniform(0.2, 0.95, (4, 39))), (np.array([2.0]), np.zeros(0))]
    for d, o in cases:
        ref = np.linalg.inv(tridiagonal_matrix(d, o))
        got = spd_tridiagonal_inverse(d, o)
        assert np.allclose(got, ref, rtol=0, atol=1e-13 * np.abs(ref).max())
    with pytest.raises(np.linalg.LinAlgError):
        spd_tridiagonal_inverse(np.array([1.0, 1.0]), np.array([-2.0]))


def test_friction_terms_at_their_own_sample_times_equal_the_interpolation(seed_dist):
    """FrictionTerms(t) at exactly its sample times returns the samples (np.interp's value there,
    slope · 0 + v_j); elsewhere it interpolates periodically. Both against np.interp called here."""
    inp, g, op, dist = seed_dist
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fr.FrictionRangeWarning)
        ctx = fr.friction_context(inp, g, op, dist)
        t, F, lam = _state(ctx, op.normal_load)
        ft = fr.dynamic_friction_terms(ctx, t, F, lam)
    xp = np.append(ft.time, ft.period)

    def ref(tt):
        return [np.interp(np.mod(tt, ft.period), xp, np.append(v, v[0])) for v in (ft.chi_mu, ft.chi_mu_s1, ft.chi_mu_s2)]

    for tt in (t.copy(), t + 0.3 * ctx.dt, t[::3], t + ft.period):
        got = ft(tt)
        assert all(np.array_equal(a, b) for a, b in zip(got, ref(tt)))
    before = ft.chi_mu.copy()
    ft(t)[0][:] += 1.0  # a copy: the terms are not changed through the result
    assert np.array_equal(ft.chi_mu, before)


def test_next_pair_index_equals_the_offset_lookup():
    """friction_context's pair matching from one position to the next, vectorised, against the
    dictionary lookup it replaced (offset -> its last index), on random offsets with repeats."""
    from gearopt.friction.dynamics import _next_pair_index

    rng = np.random.default_rng(3)
    for _ in range(500):
        offsets = rng.integers(-3, 4, rng.integers(0, 6))
        shift = rng.integers(-2, 3, rng.integers(1, 30))
        pos_of = {int(k): j for j, k in enumerate(offsets)}
        ref = np.array([[pos_of.get(int(o) + int(sh), -1) for o in offsets] for sh in shift],
                       dtype=int).reshape(shift.size, offsets.size)
        assert np.array_equal(_next_pair_index(offsets, shift), ref)


def test_kept_results_are_bounded_read_only_and_exact_keyed():
    from gearopt.kept import Kept

    k = Kept(2)
    calls = []

    def make(v):
        def f():
            calls.append(v)
            return np.full(3, float(v)), np.arange(2.0)
        return f

    a = k.get(("a",), make(1))
    assert k.get(("a",), make(9)) is a and calls == [1]  # a hit: no recomputation
    with pytest.raises(ValueError):
        a[0][0] = 5.0  # read-only
    k.get(("b",), make(2))
    k.get(("c",), make(3))  # the oldest ("a") goes
    assert len(k) == 2 and k.get(("a",), make(4))[0][0] == 4.0 and calls == [1, 2, 3, 4]
    assert k.get(None, make(5))[0].flags.writeable and len(k) == 2  # no key: computed, not kept
