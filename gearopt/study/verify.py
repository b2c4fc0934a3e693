"""Multi-fidelity check of a study's optimum: the best designs evaluated again with another model.

``[study.verify]`` (``model = "fe"``, ``designs = N``, default 3): after the optimisation the N
best distinct designs of the store (by merit, successful ones only) are evaluated again with the
input's ``[ltca] model`` set to ``model`` — the same variables, load cases, stages and resolution,
a study key of their own (so the store's records are not mixed up) — and scored with the same
objectives and constraints. :func:`verify_table` lists every objective (its aggregated value)
and constraint (its margin) by model with the difference, and the merit; the designs are ranked
again by the verifying model's merit, and :class:`Verification` says whether the optimum changed
(the verifying model's best of the N is not the study's best).
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd

from gearopt.study.evaluate import DesignTask
from gearopt.study.objectives import ObjectiveSet
from gearopt.study.variables import design_id, stable_hash

__all__ = ["Verification", "best_distinct", "model_label", "verify_designs", "verify_section", "verify_table",
           "write_verification"]


@dataclass(frozen=True)
class Verification:
    """What :func:`verify_designs` found.

    table : the long table of :func:`verify_table` (one row per design and quantity);
    ranking : one row per design: design_id, rank (the study's), rank_verified, merit, merit_verified;
    model : the verifying model; base_model : the study's [ltca] model;
    optimum_changed : the verifying model ranks another of the N designs first;
    records : the verifying model's scored records (design order of ``ranking``).
    """

    table: pd.DataFrame
    ranking: pd.DataFrame
    model: str
    base_model: str
    optimum_changed: bool
    records: tuple = ()

    def to_frame(self) -> pd.DataFrame:
        return self.table


def best_distinct(df: pd.DataFrame, names, n: int) -> pd.DataFrame:
    """The ``n`` best rows of ``df`` by merit among the successful designs, one per distinct set
    of variable values ``names``."""
    ok = df[df["status"] == "ok"].sort_values("merit", kind="stable")
    cols = [c for c in names if c in ok.columns]
    return ok.drop_duplicates(subset=cols).head(n) if cols else ok.head(n)


def model_label(ltca: dict) -> str:
    """The name of an ``[ltca]`` table's stiffness model in tables and reports: the model, and for
    ``"fe"`` its mesh (``"fe-loop"``, the default since issue 23, or ``"fe-standard"``)."""
    model = str(ltca.get("model", "fe"))
    return f"fe-{ltca.get('fe_mesh', 'loop')}" if model == "fe" else model


def _verify_settings(settings, model: str, fe_mesh: str):
    base = copy.deepcopy(settings.base)
    lt = base.setdefault("ltca", {})
    lt["model"] = model
    if model == "fe":
        lt["fe_mesh"] = fe_mesh
    key = stable_hash({"study": settings.study_key, "verify_model": model_label(lt)})
    return dataclasses.replace(settings, base=base, study_key=key)


def verify_designs(study, df: pd.DataFrame, executor, *, model: str = "fe", n: int = 3,
                   progress: bool = False, fe_mesh: str = "standard") -> Verification:
    """Evaluate the ``n`` best distinct designs of ``df`` (the study's results frame) again with
    ``[ltca] model = model`` (and, for "fe", ``fe_mesh``) on ``executor`` (module docstring)."""
    from gearopt.study.runner import run_tasks

    names = list(study.space.names)
    best = best_distinct(df, names, n)
    settings = _verify_settings(study.settings, model, fe_mesh)
    model = model_label(settings.base["ltca"])
    tasks = []
    for i, (_, row) in enumerate(best.iterrows()):
        vals = {v: (row[v].item() if hasattr(row[v], "item") else row[v])  # numpy scalars: plain numbers
                for v in names if v in row.index and not _missing(row[v])}
        values = tuple((v.name, k, vals[v.name]) for v in study.space.variables for k in v.keys if v.name in vals)
        tasks.append(DesignTask(settings, values, design_id(vals, settings.study_key), i, "verify"))
    recs = run_tasks(tasks, None, executor, study.objectives, progress=progress, desc=f"verify ({model})")
    table = verify_table(best.to_dict("records"), recs, study.objectives, model)
    merit_v = np.array([r.get("merit", np.nan) for r in recs], float)
    ranking = pd.DataFrame({"design_id": list(best["design_id"]), "rank": np.arange(1, len(best) + 1),
                            "merit": list(best["merit"]), "merit_verified": merit_v})
    ranking["rank_verified"] = ranking["merit_verified"].rank(method="first").astype(int)
    changed = bool(len(ranking) and ranking["rank_verified"].iloc[0] != 1)
    base_model = model_label(study.settings.base.get("ltca") or {})
    return Verification(table, ranking, model, base_model, changed, tuple(recs))


def _missing(v) -> bool:
    try:
        return v is None or (isinstance(v, float) and np.isnan(v))
    except TypeError:
        return False


def verify_table(base_records, verified_records, objectives: ObjectiveSet, model: str) -> pd.DataFrame:
    """One row per design (rank in the study) and quantity — each objective's aggregated value,
    each constraint's margin, the merit — with the study's value, the verifying model's, their
    difference (verified − study) and the difference in % of the study's value."""
    rows = []
    for rank, (b, v) in enumerate(zip(base_records, verified_records), start=1):
        sv = objectives.score(v)
        sb = objectives.score(b) if b.get("status") == "ok" else {}
        items = [(o.name, "objective", o.output, f"f_{o.name}") for o in objectives.objectives]
        items += [(c.name, "constraint margin", c.output, f"g_{c.name}") for c in objectives.constraints]
        items += [("merit", "merit", "", "merit")]
        for name, kind, output, col in items:
            x = sb.get(col, b.get(col))
            y = sv.get(col) if v.get("status") == "ok" else None
            x = np.nan if x is None else float(x)
            y = np.nan if y is None else float(y)
            rows.append({"rank": rank, "design_id": b.get("design_id"), "quantity": name, "kind": kind,
                         "output": output, "study": x, model: y, "difference": y - x,
                         "difference_pct": 100 * (y - x) / abs(x) if x not in (0.0,) and np.isfinite(x) else np.nan,
                         "status_verified": v.get("status")})
    return pd.DataFrame(rows)


def verify_section(ver: Verification) -> str:
    """The report's section (Markdown) of a :class:`Verification`."""
    t = ver.table
    lines = [f"## Verification with the `{ver.model}` model", "",
             f"The {len(ver.ranking)} best distinct designs (by merit, `{ver.base_model}` model) evaluated again "
             f"with the `{ver.model}` model ([verify.csv](tables/verify.csv); `fe-loop` and `fe-standard` are the "
             f"3-D FE on `[ltca] fe_mesh = \"loop\"` and `\"standard\"`).", "",
             f"| rank | design | quantity | {ver.base_model} | {ver.model} | difference | % |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for _, r in t.iterrows():
        lines.append(f"| {r['rank']} | {str(r['design_id'])[:10]} | {r['quantity']} ({r['kind']}) | {r['study']:.5g} | "
                     f"{r[ver.model]:.5g} | {r['difference']:+.4g} | {r['difference_pct']:+.2f} |")
    lines += ["", "| design | rank | merit | rank by " + ver.model + " | merit by " + ver.model + " |",
              "| --- | --- | --- | --- | --- |"]
    for _, r in ver.ranking.iterrows():
        lines.append(f"| {str(r['design_id'])[:10]} | {r['rank']} | {r['merit']:.5g} | {r['rank_verified']} | "
                     f"{r['merit_verified']:.5g} |")
    best = ver.ranking.sort_values("rank_verified").iloc[0] if len(ver.ranking) else None
    if best is None:
        lines += ["", "No successful design to verify."]
    elif ver.optimum_changed:
        lines += ["", f"**The optimum changed**: the `{ver.model}` model ranks design {str(best['design_id'])[:10]} "
                      f"(rank {best['rank']} of the study) first."]
    else:
        lines += ["", f"The optimum did not change: the `{ver.model}` model ranks the study's best design first too."]
    return "\n".join(lines) + "\n"


def write_verification(ver: Verification, folder, written: dict) -> dict:
    """``tables/verify.csv`` in the report ``folder`` and the section of :func:`verify_section`
    appended to its ``summary.md`` (``written["summary"]``); returns {"verify": csv path}."""
    import os
    import tempfile
    from pathlib import Path

    folder = Path(folder)
    (folder / "tables").mkdir(parents=True, exist_ok=True)
    csv = folder / "tables" / "verify.csv"
    table = ver.table.merge(ver.ranking[["design_id", "rank_verified"]], on="design_id", how="left")
    for path, text in ((csv, table.to_csv(index=False)),
                       (Path(written["summary"]), Path(written["summary"]).read_text() + "\n" + verify_section(ver))):
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    return {"verify": csv}
