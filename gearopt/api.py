"""One-call Python entry point: :func:`run` does what ``gearopt study FILE`` does — the DOE, the
optimisation, the Pareto front when two objectives are named, the report folder — and returns
the same summary the command prints (``gearopt study FILE --json``) with the results table.

    >>> import gearopt
    >>> res = gearopt.run("data/seed_pair.toml")          # doctest: +SKIP
    >>> res.summary["best"], res.to_frame().head()        # doctest: +SKIP

The store and the report folder follow the command line's rule (default
``out/<FILE stem>/study/``, relative to the working directory; paths inside FILE are relative to
FILE), so a second call resumes from the store and ``gearopt report FILE`` regenerates the report.
"""

from __future__ import annotations

import math

import time
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from gearopt.errors import InputError


@dataclass(frozen=True)
class StudyRun:
    """What :func:`run` returns.

    Attributes
    ----------
    summary : dict
        The JSON summary ``gearopt study FILE --json`` prints: report, html, store, designs, ok,
        best (variable values of the store's best design, the report's optimum), best_merit,
        best_source, timing [s], notes.
    results : pandas.DataFrame
        One row per design of the store (all sources), scored (f_*, g_*, feasible, merit).
    optimisation : gearopt.study.optimise.OptimisationResult
    front : pandas.DataFrame or None
        The Pareto table (feasible designs, ``pareto`` = non-dominated), None without a front.
    written : dict
        Paths of the report's files.
    """

    summary: dict
    results: pd.DataFrame = field(repr=False)
    optimisation: object = field(repr=False)
    front: pd.DataFrame | None = field(repr=False, default=None)
    written: dict = field(repr=False, default_factory=dict)

    def to_frame(self) -> pd.DataFrame:
        return self.results


def run(path: str | Path, *, store: str | Path | None = None, report_dir: str | Path | None = None,
        workers: int | None = None, scheduler: str | None = None, samples: int | None = None,
        progress: bool = False, stage: int | None = None) -> StudyRun:
    """Run the design study of the input file at ``path`` (its ``[study]`` section, or the
    built-in seed study) exactly as ``gearopt study`` does; see :class:`StudyRun`.

    Parameters mirror the command's options: ``store`` (--store), ``report_dir`` (--report-dir),
    ``workers``, ``scheduler``, ``samples`` (DOE designs), ``progress`` (tqdm bars), ``stage``
    (--stage: the cylindrical stage of a REXS file).
    Raises :class:`~gearopt.errors.InputError` for bad input before anything is written.
    """
    from gearopt.report.study_report import write_study_report
    from gearopt.report.tables import store_front
    from gearopt.study.files import (build_study, open_store, report_folder, require_variables, save_optimisation_log,
                                     store_path)
    from gearopt.study.harris import study_harris_map
    from gearopt.study.optimise import optimise, pareto_front
    from gearopt.study.runner import open_executor, results_frame, run_doe

    if workers is not None and workers < 1:
        raise InputError("--workers", workers, "an integer >= 1")
    if samples is not None and samples < 1:
        raise InputError("--samples", samples, "an integer >= 1")
    spath = store_path(path, store, report_dir)
    out = report_folder(spath, report_dir)
    study, notes = build_study(path, stage)
    require_variables(study, "a study")
    t0 = time.perf_counter()
    timing = {}
    with open_executor(workers, scheduler) as ex:  # a bad scheduler fails before any output
        spath = store_path(path, store, report_dir, create=True)
        st = open_store(spath, study.key)
        run_doe(study, st, ex, samples=samples, progress=progress)
        timing["doe_s"] = time.perf_counter() - t0
        res = optimise(study, st, ex, progress=progress)
        save_optimisation_log(spath, res)
        timing["optimise_s"] = time.perf_counter() - t0 - timing["doe_s"]
        if study.config.optimise.pareto:
            pareto_front(study, st, ex, progress=progress)
        timing["pareto_s"] = time.perf_counter() - t0 - timing["doe_s"] - timing["optimise_s"]
        verification = None
        if study.config.verify is not None:  # [study.verify]: the best designs again with another model
            from gearopt.study.verify import verify_designs

            t_v = time.perf_counter()
            st.compact()
            verification = verify_designs(study, results_frame(st, study), ex, model=study.config.verify.model,
                                          n=study.config.verify.designs, progress=progress,
                                          fe_mesh=study.config.verify.fe_mesh)
            timing["verify_s"] = time.perf_counter() - t_v
    from tqdm.auto import tqdm

    with tqdm(total=2, desc="Harris map", disable=not progress, leave=False) as bar:
        harris = study_harris_map(study)
        bar.update()
        st.compact()
        df = results_frame(st, study)
        front = store_front(study, df) if study.config.optimise.pareto else None
        t1 = time.perf_counter()
        bar.set_description("report (re-runs baseline and optimum for the plots)")
        written = write_study_report(study, df, out, front=front, harris=harris, optimisation=res, notes=notes)
        if verification is not None:
            from gearopt.study.verify import write_verification

            written.update(write_verification(verification, out, written))
        bar.update()
    timing["report_s"] = time.perf_counter() - t1
    timing["total_s"] = time.perf_counter() - t0
    # the best design of the store (the report's optimum): the Pareto sweep may have found a better
    # one than the optimiser
    from gearopt.report.tables import best_designs

    best = best_designs(df, "merit", 1).iloc[0].to_dict()
    summary = {"report": str(written["summary"]), "html": str(written.get("html", "")), "store": str(spath),
               "designs": int(len(df)), "ok": int((df["status"] == "ok").sum()),
               "best": {k: _value_or_none(best.get(k)) for k in study.space.names},
               "best_merit": float(best["merit"]),
               "best_source": str(best["source"]), "timing": timing, "notes": notes}
    if verification is not None:
        summary["verify"] = {"model": verification.model, "designs": int(len(verification.ranking)),
                             "optimum_changed": verification.optimum_changed,
                             "table": str(written["verify"])}
    return StudyRun(summary, df, res, front, written)


def _value_or_none(v):
    """A variable's value in the summary, ``None`` where the design does not set it (the baseline
    when the base file leaves the key out: the record holds NaN there)."""
    try:
        return None if v is None or math.isnan(v) else v
    except TypeError:
        return v
