"""Benchmark of the LTCA mesh cycle of the seed pair: the exact active-set path ("fast", the default)
against the direct Clarabel and the cvxpy (DPP) paths, the bare ``clarabel.DefaultSolver.solve()``
of the same matrices, and the dense KKT floor: one batched dense solve of every position's KKT
system at the (known) final contact set, i.e. what an oracle that knew the contact sets would pay.
Then the scaling of the fast cycle in the number of positions, and the modified pair.

    .venv/bin/python studies/bench_ltca.py [--positions 24] [--points 40] [--repeat 7]

Targets (issue 13): the fast cycle (seed, 24 x 40) <= 1.5x the dense KKT floor and >= 8x faster than
the direct Clarabel path; linear in the positions. All ratios are measured within one run, with
one BLAS thread as in the CLI and the study workers (gearopt.threads).

The headline is the default model: the slice model with the tooth pairs coupled through the gear
bodies (gearopt.ltca.body_coupling: one dense F per position, solved on each position's potential
contacts). Its floor is the same batched KKT solve on that dense F (compacted to the potential
contacts as the solver has it, the Hertz diagonal added outside the timing) at the final contact
sets. Then the same figures for the independent tooth pairs (``[ltca] body_coupling = false``, the
block-diagonal QP of the model before issue 12), the bare Clarabel solve of those matrices, the
scaling in positions and the modified pair.
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from gearopt.config import load_input
from gearopt.geometry import operating_point, pair_geometry
from gearopt.ltca import prepare_cycle, solve_cycle
from gearopt.ltca.flexibility import hertz_point_compliance
from gearopt.ltca.active_set import _solve_set, solve_fast
from gearopt.ltca.qp import ClarabelQP, scale_positions

SEED = Path(__file__).resolve().parents[1] / "data" / "seed_pair.toml"
MODIFIED = SEED.with_name("seed_pair_modified.toml")


def timed(fn, repeat):
    ts = []
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), min(ts), out


def round_robin(fns: dict, repeat):
    """Time each of ``fns`` ``repeat`` times in turn (so all see the same machine load); the
    minimum per function [s] (the least disturbed run) and the last outputs."""
    ts = {k: [] for k in fns}
    out = {}
    for _ in range(repeat):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            out[k] = fn()
            ts[k].append(time.perf_counter() - t0)
    return {k: min(v) for k, v in ts.items()}, out


def paths_table(t, res, t_floor, n_pos, P, label) -> None:
    """The solve_cycle paths' times against the floor, the targets and the solvers' agreement."""
    print(f"{'path (solve_cycle)':<22}{'cycle [ms]':>12}{'per position [ms]':>20}{'x KKT floor':>13}{'x fast':>9}")
    for sv in ("fast", "clarabel", "cvxpy"):
        print(f"{sv:<22}{t[sv] * 1e3:>12.2f}{t[sv] / n_pos * 1e3:>20.3f}{t[sv] / t_floor:>13.2f}{t[sv] / t['fast']:>9.1f}")
    print(f"targets ({label}): fast cycle <= 1.5x the KKT floor -> {t['fast'] / t_floor:.2f}x "
          f"({'met' if t['fast'] <= 1.5 * t_floor else 'NOT met'}); >= 8x faster than direct clarabel -> "
          f"{t['clarabel'] / t['fast']:.1f}x ({'met' if t['clarabel'] >= 8 * t['fast'] else 'NOT met'})")
    for sv in ("clarabel", "cvxpy"):
        r, f = res[sv], res["fast"]
        print(f"agreement fast vs {sv}: max |Δk|/k = {np.abs(r.mesh_stiffness / f.mesh_stiffness - 1).max():.1e}, "
              f"max |Δδ|/δ = {np.abs(r.loaded_te / f.loaded_te - 1).max():.1e}, "
              f"max |Δp|/P = {np.abs(r.point_load - f.point_load).max() / P:.1e}")


def scaling(inp, geom, op, a, label) -> None:
    """The fast cycle (and Clarabel's) at half, one, two and four times the positions."""
    print(f"\nscaling of {label} fast cycle in positions (same points per line):")
    print(f"{'positions':>10}{'cycle [ms]':>12}{'per position [ms]':>20}{'clarabel [ms]':>15}{'x':>7}")
    for k in (a.positions // 2, a.positions, 2 * a.positions, 4 * a.positions):
        pr = prepare_cycle(inp, geom, op, n_positions=k, n_points=a.points)
        solve_cycle(pr, solver="clarabel")
        tt, _ = round_robin({"f": lambda: solve_cycle(pr), "c": lambda: solve_cycle(pr, solver="clarabel")},
                            max(3, a.repeat // 2))
        print(f"{k:>10}{tt['f'] * 1e3:>12.2f}{tt['f'] / k * 1e3:>20.3f}{tt['c'] * 1e3:>15.1f}{tt['c'] / tt['f']:>7.1f}")


def dense_floor_system(prep, P, result):
    """The dense KKT floor's system of a body-coupled cycle ``result`` at load ``P`` [N] on ``prep``:
    (F (G, 1, n, n) with the linearised Hertz diagonal, z (G, 1, n), the final contact sets
    (G, 1, n), the Hertz diagonal (G, n)) on each position's potential contacts, as the solver
    has them (``prep.dense_compact``); the floor is ``_solve_set(F, z, contact, P)``."""
    G, nb, m = prep.grid.roll.shape
    N = nb * m
    order, valid, Fc = prep.dense_compact
    n = valid.shape[1]
    rows = np.arange(G)[:, None]
    seg = float(prep.grid.segment_length)
    frac = np.where(prep.potential, prep.fraction, 1.0)
    w0 = P / (prep.fraction.sum(axis=(1, 2)).mean() * seg)
    H = (hertz_point_compliance(prep.fm, w0, prep.radius, prep.h1, prep.h2, seg) / frac).reshape(G, N)[rows, order]
    F = Fc.copy()
    F[:, np.arange(n), np.arange(n)] += H
    contact = result.in_contact.reshape(G, N)[rows, order][:, None] & valid[:, None]
    return F[:, None], prep.separation.reshape(G, N)[rows, order][:, None], contact, H


def default_model(a) -> None:
    """The headline: the default (body-coupled, dense) model's cycle against its dense KKT floor."""
    from gearopt.ltca.active_set import active_set

    inp = load_input(SEED)
    geom = pair_geometry(inp)
    op = operating_point(inp, geom)
    P = op.normal_load
    t_prep, _, prep = timed(lambda: prepare_cycle(inp, geom, op, n_positions=a.positions, n_points=a.points), 3)
    assert prep.dense is not None, "the default model is the body-coupled one"
    for sv in ("fast", "clarabel", "cvxpy"):
        solve_cycle(prep, solver=sv)
    res = {sv: solve_cycle(prep, solver=sv) for sv in ("fast", "clarabel", "cvxpy")}
    G, nb, m = prep.grid.roll.shape
    order, valid, Fc = prep.dense_compact
    n = valid.shape[1]
    F4, zc, contact, H = dense_floor_system(prep, P, res["fast"])
    t, outs = round_robin({
        "floor": lambda: _solve_set(F4, zc, contact, P),
        "solver": lambda: active_set(Fc[:, None], zc, valid[:, None], P, diag=H[:, None]),
        "fast": lambda: solve_cycle(prep, solver="fast"),
        "clarabel": lambda: solve_cycle(prep, solver="clarabel"),
        "cvxpy": lambda: solve_cycle(prep, solver="cvxpy")}, a.repeat)
    tf, sol = t["floor"], outs["solver"]
    print(f"seed pair, default model (body-coupled: one dense F per position), {G} positions x {nb} tooth pairs x "
          f"{m} points per line ({int(valid.sum(axis=1).mean())} potential contacts per position on average, "
          f"dense blocks of {n})")
    print(f"per-design preparation (grid, TCA separations, flexibility, body coupling, compaction): {t_prep * 1e3:.1f} ms")
    print(f"dense KKT floor (one batched solve on the dense F at the final contact sets): {tf * 1e3:.2f} ms")
    print(f"fast solver alone (active set; {int(sol.passes.sum())} position solves, max {int(sol.passes.max())} "
          f"passes): {t['solver'] * 1e3:.2f} ms = {t['solver'] / tf:.2f}x the floor")
    paths_table(t, res, tf, G, P, "default model")
    scaling(inp, geom, op, a, "the default model's")
    print("\n--- independent tooth pairs ([ltca] body_coupling = false: the block-diagonal QP) ---")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--positions", type=int, default=24)
    ap.add_argument("--points", type=int, default=40)
    ap.add_argument("--repeat", type=int, default=7)
    a = ap.parse_args()
    import clarabel

    from gearopt.threads import limit_blas_threads

    limit_blas_threads()  # as the CLI and the study workers run (studies/bench_threads.py)
    default_model(a)

    inp = _uncoupled(load_input(SEED))
    geom = pair_geometry(inp)
    op = operating_point(inp, geom)
    import os

    from gearopt.ltca import structure_memo

    os.environ["GEAROPT_LTCA_MEMO"] = "off"  # a design of its own macro-geometry: the structure computed
    t_prep, _, prep = timed(lambda: prepare_cycle(inp, geom, op, n_positions=a.positions, n_points=a.points), 3)
    os.environ.pop("GEAROPT_LTCA_MEMO")
    structure_memo.clear()
    prepare_cycle(inp, geom, op, n_positions=a.positions, n_points=a.points)
    t_hit, _, _ = timed(lambda: prepare_cycle(inp, geom, op, n_positions=a.positions, n_points=a.points), 3)
    n_pos, nb, m = prep.grid.roll.shape
    print(f"seed pair, {n_pos} positions x {nb} tooth pairs x {m} points per line "
          f"({int(prep.potential.sum(axis=(1, 2)).mean())} potential contacts per position on average)")
    print(f"per-design preparation (grid, TCA separations, flexibility): {t_prep * 1e3:8.1f} ms; with the structure "
          f"kept (gearopt.ltca.structure_memo: another design of the same macro-geometry) {t_hit * 1e3:.1f} ms")

    for sv in ("fast", "clarabel", "cvxpy"):  # first call: builds the solver / compiles the DPP problem
        solve_cycle(prep, solver=sv)
    res = {sv: solve_cycle(prep, solver=sv) for sv in ("fast", "clarabel", "cvxpy")}

    seg = float(prep.grid.segment_length)
    frac = np.where(prep.potential, prep.fraction, 1.0)
    w0 = op.normal_load / (prep.fraction.sum(axis=(1, 2)).mean() * seg)
    H = hertz_point_compliance(prep.fm, w0, prep.radius, prep.h1, prep.h2, seg) / frac
    # the dense KKT floor: one batched solve at the final contact sets (F built outside the timing)
    F = prep.blocks.copy()
    i = np.arange(m)
    F[..., i, i] += H
    contact = res["fast"].in_contact
    t, outs = round_robin({
        "floor": lambda: _solve_set(F, prep.separation, contact, op.normal_load),
        "solver": lambda: solve_fast(F, prep.separation, prep.potential, op.normal_load),
        "fast": lambda: solve_cycle(prep, solver="fast"),
        "clarabel": lambda: solve_cycle(prep, solver="clarabel"),
        "cvxpy": lambda: solve_cycle(prep, solver="cvxpy")}, a.repeat)
    t_floor, t_solver, sol = t["floor"], t["solver"], outs["solver"]
    # the bare Clarabel solve of the same matrices (fresh solver, construction not timed)
    sp = scale_positions(prep.k1, prep.k2, H, prep.separation, prep.potential, op.normal_load, prep.dw)
    qp = ClarabelQP(n_pos, nb, m)
    P, q, A, b = qp.matrices(sp)
    bare = []
    for _ in range(a.repeat):
        s = clarabel.DefaultSolver(P, q, A, b, qp.cones, qp.settings)
        t0 = time.perf_counter()
        s.solve()
        bare.append(time.perf_counter() - t0)
    t_bare = statistics.median(bare)
    print(f"dense KKT floor (one batched solve at the final contact sets): {t_floor * 1e3:.2f} ms")
    print(f"fast solver alone (active set incl. warm starts; {int(sol.passes.sum())} position solves, "
          f"max {int(sol.passes.max())} passes): {t_solver * 1e3:.2f} ms = {t_solver / t_floor:.2f}x the floor")
    print(f"bare clarabel.DefaultSolver.solve() of the same matrices: {t_bare * 1e3:.1f} ms = {t_bare / t_floor:.1f}x the floor")
    print()
    print()
    paths_table(t, res, t_floor, n_pos, op.normal_load, "independent pairs")
    scaling(inp, geom, op, a, "the independent pairs'")

    inp_m = _uncoupled(load_input(MODIFIED))
    gm = pair_geometry(inp_m)
    om = operating_point(inp_m, gm)
    pm = prepare_cycle(inp_m, gm, om, n_positions=a.positions, n_points=a.points)
    for sv in ("fast", "clarabel"):
        solve_cycle(pm, solver=sv)
    rf = solve_cycle(pm)
    Fm = pm.blocks.copy()
    wm = om.normal_load / (pm.fraction.sum(axis=(1, 2)).mean() * seg)
    Fm[..., i, i] += hertz_point_compliance(pm.fm, wm, pm.radius, pm.h1, pm.h2, seg) / np.where(pm.potential, pm.fraction, 1.0)
    tt, oo = round_robin({"f": lambda: solve_cycle(pm), "c": lambda: solve_cycle(pm, solver="clarabel"),
                          "fl": lambda: _solve_set(Fm, pm.separation, rf.in_contact, om.normal_load)}, a.repeat)
    tf, tc, tfl, rc = tt["f"], tt["c"], tt["fl"], oo["c"]
    sm = solve_fast(Fm, pm.separation, pm.potential, om.normal_load)
    print(f"\nmodified pair ({MODIFIED.name}), {a.positions} x {a.points}: fast {tf * 1e3:.2f} ms "
          f"({int(sm.passes.sum())} position solves, max {int(sm.passes.max())} passes, "
          f"{int(rf.in_contact.sum())} of {int(pm.potential.sum())} potential contacts closed), "
          f"KKT floor {tfl * 1e3:.2f} ms ({tf / tfl:.2f}x), clarabel {tc * 1e3:.1f} ms ({tc / tf:.1f}x slower); "
          f"max |Δδ|/δ = {np.abs(rc.loaded_te / rf.loaded_te - 1).max():.1e}")

    print("(times: the minimum of the repeats, taken round-robin; on a shared, loaded 2-core machine: compare the ratios)")


def _uncoupled(inp):
    """The input with independent tooth pairs ([ltca] body_coupling = false)."""
    return replace(inp, ltca=replace(inp.ltca, body_coupling=False))


if __name__ == "__main__":
    main()
