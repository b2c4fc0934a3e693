"""A peak contact pressure above the flanks' static capacity is a result, not a refusal (issue 24,
point 2): the LTCA reports it with a warning in the text, the JSON ``warnings``, the study record
and report, and it can be a study constraint; only a contact band wider than the tooth (the elastic
model void) is refused.

Reference: ISO/TR 6336-30:2017 example 1 at its rated 9000 N·m (data/iso_tr_6336_30_example1.toml,
inputs of tests/test_rating.py's [TR30]): SH 1.02853 / 1.08696 (pinion / gear) with the TR's KHβ 1.16.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

from gearopt.cli import main
from gearopt.config import read_toml

ROOT = Path(__file__).resolve().parents[1]
TR30 = ROOT / "data" / "iso_tr_6336_30_example1.toml"
SEED = ROOT / "data" / "seed_pair.toml"


def _json(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, (json.loads(out) if rc == 0 else None), err


def test_tr30_pair_at_its_rated_torque_runs_ltca_and_rating(capsys):
    """Before issue 24 both commands exited 2 ("the maximum contact pressure would be 2800 MPa:
    the flanks fail"); now the peak is reported above 2500 MPa with a warning, and the rating
    reproduces the TR's safety factors."""
    rc, rep, err = _json(capsys, "ltca", str(TR30), "--json", "--positions", "16", "--points", "20")
    assert rc == 0, err
    assert rep["max_contact_pressure_MPa"] > 2500.0
    assert any("static capacity" in w for w in rep["warnings"])
    assert "static capacity" in err  # the text: gearopt: warning: ...
    rc, rat, err = _json(capsys, "rating", str(TR30), "--json")
    assert rc == 0, err
    for g, ref in zip((rat["safety_contact_pinion"], rat["safety_contact_gear"]), (1.02853, 1.08696)):
        assert abs(g / ref - 1) < 5e-4  # [TR30]: within 0.05 % (the TR's Kv 1.003, tests/test_rating.py)
    assert any("static capacity" in w for w in rat["warnings"])


def test_void_elastic_model_is_still_refused(capsys, tmp_path):
    """The seed pair at 5000 N·m: the Hertz band (about 1 mm) is wider than the tooth is thick near
    the tip; that is refused on the torque key, with the reason."""
    from gearopt.ltca import elastic_model_void

    assert elastic_model_void(np.array([0.5e-3, 1.2e-3]), np.array([1e-3, 1e-3]), np.array([2e-3, 0.9e-3])).tolist() \
        == [False, True]
    f = tmp_path / "hot.toml"
    f.write_text(SEED.read_text().replace("output_torque_Nm = 2.1 ", "output_torque_Nm = 5000.0 "))
    rc = main(["ltca", str(f), "--positions", "11", "--points", "8"])
    _out, err = capsys.readouterr()
    assert rc == 2
    assert "operating.output_torque_Nm" in err and "void" in err


def test_peak_pressure_is_a_study_column_warning_and_constraint():
    """A design above the static capacity is an ok design with its pressure in the record, the
    warning in its ``warnings`` column, and infeasible under ``max_contact_pressure_MPa le``."""
    from gearopt.study.evaluate import evaluate_design
    from gearopt.study.objectives import score_record
    from gearopt.study.runner import Study

    data = read_toml(TR30)
    # the slice model, whose unmodified edge peak lies above the capacity (the default FE's, 2448 MPa, below)
    data.setdefault("ltca", {})["model"] = "potential_energy"
    data["study"] = {
        "variables": {"ca": {"key": "modifications.pinion.tip_relief.amount_um", "lower": 0.0, "upper": 60.0}},
        "objectives": {"te": {"output": "loaded_te_peak_to_peak_um"}},
        "constraints": {"peak": {"output": "max_contact_pressure_MPa", "le": 2000.0}},
        "resolution": {"n_positions": 12, "n_points": 12},
    }
    study = Study.from_dict(copy.deepcopy(data), TR30.parent)
    rec = evaluate_design(study.task({"ca": 0.0}, 0, "doe"))
    assert rec["status"] == "ok", rec["reason"]
    assert rec["max_contact_pressure_MPa"] > 2500.0
    assert "ContactPressureWarning" in rec["warnings"] and "static capacity" in rec["warnings"]
    scored = score_record(rec, study.objectives)
    assert scored["g_peak"] < 0 and not scored["feasible"]
