"""[study.verify]: the best designs of a study (the default model, the FE on the loop mesh) evaluated
again with the FE on the standard mesh (both scaled down by fe_refinement 0.45).

Reference: an independent FE-LTCA run of the same design (gearopt.ltca.cycle.mesh_cycle with
model "fe", fe_mesh "standard", on the same coarse mesh and resolution), and the study's own records
for the study column."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("skfem")

ROOT = Path(__file__).resolve().parents[1]
SEED = ROOT / "data" / "seed_pair.toml"


def _study_text(cache: Path, designs: int) -> str:
    return SEED.read_text() + f"""
[ltca]
fe_cache_dir = "{cache}"
fe_refinement = 0.45

[study]
seed = 3
[study.variables.crowning_um]
key = "modifications.pinion.lead_crowning_um"
lower = 0.0
upper = 4.0
[study.objectives.te]
output = "loaded_te_peak_to_peak_um"
[study.constraints.pressure]
output = "max_contact_pressure_MPa"
le = 5000.0
[study.doe]
method = "lhs"
samples = 4
[study.optimise]
method = "none"
refine = "none"
[study.resolution]
n_positions = 12
n_points = 6
[study.verify]
model = "fe"
designs = {designs}
"""


def test_verify_re_evaluates_the_best_designs_with_the_fe_and_ranks_them_again(tmp_path):
    from gearopt.api import run
    from gearopt.config import parse_input
    from gearopt.geometry import operating_point, pair_geometry
    from gearopt.ltca.cycle import mesh_cycle
    from gearopt.study.variables import apply_design

    import tomllib

    cache = tmp_path / "fe"
    p = tmp_path / "study.toml"
    p.write_text(_study_text(cache, 2))
    out = run(p, store=tmp_path / "store", report_dir=tmp_path / "report", workers=1)
    ver = out.summary["verify"]
    assert ver["model"] == "fe-standard" and ver["designs"] == 2
    t = pd.read_csv(ver["table"])
    assert set(t["quantity"]) == {"te", "pressure", "merit"} and len(t) == 2 * 3
    # the study column is the study's own record of each design (default model)
    df = out.results.set_index("design_id")
    best = df[df["status"] == "ok"].sort_values("merit").head(2)
    assert list(t[t.quantity == "te"]["design_id"]) == list(best.index)
    for did, row in t[t.quantity == "te"].set_index("design_id").iterrows():
        assert row["study"] == pytest.approx(df.loc[did, "loaded_te_peak_to_peak_um"], rel=1e-12)
    # the fe column is an FE-LTCA of that design, computed here independently
    base = tomllib.loads(SEED.read_text())
    base["ltca"] = {"model": "fe", "fe_mesh": "standard", "fe_cache_dir": str(cache), "fe_refinement": 0.45}
    for did, row in t[t.quantity == "te"].set_index("design_id").iterrows():
        c = float(df.loc[did, "crowning_um"])  # NaN: the baseline, which sets no variable
        change = {} if math.isnan(c) else {"modifications.pinion.lead_crowning_um": c}
        inp = parse_input(apply_design(base, change, str(SEED.parent)), str(SEED.parent))
        g = pair_geometry(inp)
        r = mesh_cycle(inp, g, operating_point(inp, g), n_positions=12, n_points=6)
        assert r.model == "fe"
        assert row["fe-standard"] == pytest.approx(r.loaded_te_peak_to_peak * 1e6, rel=1e-9)
        assert row["difference"] == pytest.approx(row["fe-standard"] - row["study"], rel=1e-12)
        assert row["fe-standard"] != pytest.approx(row["study"], rel=1e-3)  # the two meshes differ
    # ranked again by the FE merit; the report says whether the optimum changed
    m = t[t.quantity == "merit"].reset_index(drop=True)
    order = np.argsort(m["fe-standard"].to_numpy(), kind="stable")
    assert list(m["rank_verified"]) == list(np.argsort(order) + 1)
    assert ver["optimum_changed"] == bool(order[0] != 0)
    text = Path(out.summary["report"]).read_text()
    assert "## Verification with the `fe-standard` model" in text and "`fe-loop` model)" in text
    assert ("The optimum changed" in text) == ver["optimum_changed"]
    assert not math.isnan(m["fe-standard"].iloc[0])


def test_verify_keys_are_checked():
    import tomllib

    from gearopt.config import parse_input
    from gearopt.errors import InputError

    d = tomllib.loads(_study_text(Path("/tmp/x"), 2))
    assert parse_input(d, str(SEED.parent)).study.verify.designs == 2
    d["study"]["verify"] = {"model": "fem"}
    with pytest.raises(InputError, match="study.verify.model"):
        parse_input(d, str(SEED.parent))
    d["study"]["verify"] = {"designs": 0}
    with pytest.raises(InputError, match="study.verify.designs"):
        parse_input(d, str(SEED.parent))
    d["study"].pop("verify")
    assert parse_input(d, str(SEED.parent)).study.verify is None
