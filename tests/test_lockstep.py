"""The parallel local refinement: Nelder–Mead runs advanced in lock-step (gearopt.study.lockstep),
each step's points one batch on the executor. Each run takes the same steps as scipy's Nelder–Mead
alone; in a study the first run is the serial refinement of before, so the merit is never worse;
1 and 2 workers write the same table; a restart replays from the store; the optimiser's records
reach the store in a few large parts, also when it fails."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd
import pytest
from scipy.optimize import minimize
from test_study import STUDY, strip_times, write_study

from gearopt.study.lockstep import lockstep


def _nm(f, x0):
    return minimize(f, x0, method="Nelder-Mead", bounds=[(0, 1)] * len(x0),
                    options={"maxfev": 40, "xatol": 1e-4, "fatol": 1e-9})


def _quadratic(c):
    return lambda x: float(np.sum((np.asarray(x) - c) ** 2 * np.arange(1, len(c) + 1)))


def test_lockstep_runs_take_the_same_steps_as_alone():
    f = _quadratic(np.array([0.3, 0.7, 0.55]))
    starts = [np.array([0.5, 0.5, 0.5]), np.array([0.1, 0.9, 0.2]), np.array([0.95, 0.05, 0.5])]
    alone, seen_alone = [], []
    for x0 in starts:
        pts = []
        alone.append(_nm(lambda x, pts=pts: (pts.append(np.array(x)), f(x))[1], x0))
        seen_alone.append(pts)
    batches = []

    def evaluate(xs):
        batches.append(len(xs))
        return [f(x) for x in xs]

    runs = [lambda func, x0=x0: _nm(func, x0) for x0 in starts]
    results, nb = lockstep(evaluate, runs)
    for a, b in zip(alone, results):
        np.testing.assert_array_equal(a.x, b.x)
        assert a.nfev == b.nfev and a.fun == b.fun
    # one batch per round: as many rounds as the longest run, one point per active run
    assert nb == len(batches) == max(r.nfev for r in results)
    assert batches[0] == len(starts) and sum(batches) == sum(r.nfev for r in results)


def test_lockstep_propagates_an_error_and_stops_every_run():
    calls = []

    def evaluate(xs):
        calls.append(len(xs))
        if len(calls) == 3:
            raise RuntimeError("executor failed")
        return [0.0 for _ in xs]

    runs = [lambda func, x0=x0: _nm(func, np.array([x0, 0.5])) for x0 in (0.2, 0.8)]
    with pytest.raises(RuntimeError, match="executor failed"):
        lockstep(evaluate, runs)
    assert len(calls) == 3

    def bad_run(func):
        func([0.5])
        raise ValueError("a run failed")

    with pytest.raises(ValueError, match="a run failed"):
        lockstep(lambda xs: [1.0] * len(xs), [bad_run, lambda func: _nm(func, np.array([0.5]))])


OPTIMISE = """
[study.optimise]
method = "differential_evolution"
maxiter = 2
popsize = 3
refine = "nelder_mead"
refine_maxiter = 12
"""


@pytest.fixture
def study(tmp_path):
    from gearopt.study.runner import load_study

    # two geometry variables, objectives overlap and contact, 12 LHS designs (tests/test_study.py)
    return load_study(write_study(tmp_path, STUDY + OPTIMISE))


def _strip(df):
    df = strip_times(df)
    return df[sorted(df.columns)]


def test_parallel_refinement_in_a_study(study, tmp_path, monkeypatch):
    from gearopt.study import optimise as opt
    from gearopt.study.runner import ResultStore, run_doe

    assert study.config.optimise.refine_starts == 2  # the default refinement is the parallel one
    calls = []
    real = opt.run_tasks

    def counting(tasks, *a, **k):
        calls.append(tasks[0].source if tasks else "")
        return real(tasks, *a, **k)

    monkeypatch.setattr(opt, "run_tasks", counting)
    out = {}
    for name, starts, workers in (("serial", 1, 1), ("lock1", 2, 1), ("lock2", 2, 2)):
        store = ResultStore(tmp_path / name, study.key)
        with ThreadPoolExecutor(workers) as ex:
            run_doe(study, store, ex, progress=False)
            parts0 = len(store.parts())
            calls.clear()
            res = opt.optimise(study, store, ex, refine_starts=starts)
        out[name] = (res, store, len(store.parts()) - parts0, calls.count("nelder_mead"))
    serial, lock1, lock2 = (out[k][0] for k in ("serial", "lock1", "lock2"))
    # the first run is the serial refinement: never a worse merit
    assert lock1.merit <= serial.merit
    nm_serial = serial.history[serial.history["source"] == "nelder_mead"]
    nm_lock = lock1.history[lock1.history["source"] == "nelder_mead"]
    assert len(nm_lock) > len(nm_serial)  # two runs' evaluations ...
    assert out["lock1"][3] <= out["serial"][3]  # ... in no more batches than one run alone
    assert any("2 runs in lock-step" in m for m in lock1.messages)
    # the optimiser's records in one or two Parquet parts (DE + refinement), not one per step
    assert out["lock1"][2] <= 2 < out["serial"][3]
    # workers do not change the points asked for
    pd.testing.assert_frame_equal(_strip(out["lock1"][1].read()), _strip(out["lock2"][1].read()))
    assert lock1.x == lock2.x
    # a restart replays everything from the store
    with ThreadPoolExecutor(2) as ex:
        again = opt.optimise(study, ResultStore(tmp_path / "lock2", study.key), ex, refine_starts=2)
    assert again.n_new == 0 and again.x == lock2.x and again.merit == lock2.merit


def test_optimiser_records_are_written_when_it_fails(study, tmp_path, monkeypatch):
    from gearopt.study import optimise as opt
    from gearopt.study.runner import ResultStore, run_doe

    store = ResultStore(tmp_path / "s", study.key)
    with ThreadPoolExecutor(1) as ex:
        run_doe(study, store, ex, progress=False)
        n0 = len(store.read())
        real = opt.Evaluator.merits
        count = [0]

        def failing(self, U):
            count[0] += 1
            if count[0] == 4:
                raise KeyboardInterrupt
            return real(self, U)

        monkeypatch.setattr(opt.Evaluator, "merits", failing)
        with pytest.raises(KeyboardInterrupt):
            opt.optimise(study, store, ex)
    assert len(store.read()) > n0  # the DE generations evaluated before the interrupt are kept


def test_pareto_sweep_in_lockstep_asks_for_the_same_points_as_one_by_one(study, tmp_path, monkeypatch):
    from gearopt.study import optimise as opt
    from gearopt.study.runner import ResultStore, run_doe

    def one_by_one(study, store, executor, sets, maxiter, cache, source, progress=False):
        return [opt.optimise(study, store, executor, method="none", refine="nelder_mead", refine_maxiter=maxiter,
                             from_doe=True, objectives=oset, source=source, cache=cache, refine_starts=1).best
                for _lev, oset in sets]

    calls = []
    real = opt.run_tasks

    def counting(tasks, *a, **k):
        calls.append(len(tasks))
        return real(tasks, *a, **k)

    fronts, stores, batches = {}, {}, {}
    for name in ("lockstep", "one_by_one"):
        store = ResultStore(tmp_path / name, study.key)
        with ThreadPoolExecutor(2) as ex:
            run_doe(study, store, ex, progress=False)
            with monkeypatch.context() as m:
                m.setattr(opt, "run_tasks", counting)
                if name == "one_by_one":
                    m.setattr(opt, "_sweep_nelder_mead", one_by_one)
                calls.clear()
                fronts[name] = opt.pareto_front(study, store, ex, ["overlap", "contact"], points=3,
                                                refine="nelder_mead", refine_maxiter=10)
                batches[name] = len(calls)
        stores[name] = store.read()
    a, b = stores["lockstep"], stores["one_by_one"]
    assert set(a["design_id"]) == set(b["design_id"]) and len(a) == len(b)
    cols = ["design_id", "f_overlap", "f_contact", "pareto", "sweep"]
    fa, fb = (fronts[k][cols].sort_values("design_id").reset_index(drop=True) for k in ("lockstep", "one_by_one"))
    pd.testing.assert_frame_equal(fa, fb)
    assert fronts["lockstep"]["sweep"].notna().sum() >= 1
    assert batches["lockstep"] < batches["one_by_one"]


def test_extra_starts_two_copies_of_one_design_tie_on_the_design_id(study):
    """Two copies of one design (a DOE point met again by DE, 1 ulp apart) whose merits differ by
    rounding noise: the extra start is the same whichever copy the noise favours (the design id
    decides), so a rounding-level change of the chain cannot change the refinement's points."""
    from types import SimpleNamespace

    from gearopt.study.optimise import extra_starts

    space = study.space
    u_far = np.full(len(space.names), 0.9)
    u_copy = np.full(len(space.names), 0.2)
    x_doe, x_de = (np.asarray(space.from_unit(u), float) for u in (u_copy, u_copy + 1e-12))

    class Merit:  # the ObjectiveSet interface extra_starts uses: score(record)
        def score(self, r):
            return {"feasible": True, "merit": r["m"]}

    def pick(m_doe, m_de):
        cache = {}
        for did, src, m, x in (("b-doe", "doe", m_doe, x_doe), ("a-de", "de", m_de, x_de)):
            cache[did] = {"design_id": did, "source": src, "status": "ok", "m": m, **dict(zip(space.names, x))}
        ev = SimpleNamespace(study=study, cache=cache)
        (u,) = extra_starts(ev, Merit(), u_far, 1)
        return u

    a, b = pick(1.0, 1.0 + 5e-14), pick(1.0 + 5e-14, 1.0)
    np.testing.assert_array_equal(a, b)  # the same copy ("a-de", the lower id) both times
    # a real difference in merit still decides
    c = pick(1.0, 1.0 + 1e-6)
    assert not np.array_equal(c, a)
