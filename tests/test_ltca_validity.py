"""The default LTCA model flags its use outside the range it was validated in against the 3-D FE
referee (gearopt.ltca.flexibility.VALIDATED_HELIX_DEG: the pairs of studies/fe_calibration.py
and studies/fe_holdout.py), where the user reads it: a warning from the API, one line on the
command line, the study record's warnings column."""

from __future__ import annotations

import tomllib
import warnings
from pathlib import Path

import pytest

from gearopt.config import parse_input
from gearopt.geometry import operating_point, pair_geometry
from gearopt.ltca import mesh_cycle
from gearopt.ltca.flexibility import VALIDATED_HELIX_DEG, StiffnessRangeWarning

ROOT = Path(__file__).resolve().parents[1]
HOLDOUT_E = ROOT / "studies" / "holdout_pairs" / "E.toml"  # β 25°: outside (studies/fe_holdout.py)


def _case(path):
    inp = parse_input(tomllib.loads(path.read_text()), path.parent)
    g = pair_geometry(inp)
    return inp, g, operating_point(inp, g)


def _range_warnings(path, model):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mesh_cycle(*_case(path), model=model, n_positions=8, n_points=8)
    return [w for w in caught if issubclass(w.category, StiffnessRangeWarning)]


def test_default_model_warns_outside_its_validated_helix_angles():
    ws = _range_warnings(HOLDOUT_E, "potential_energy")
    assert len(ws) == 1
    msg = str(ws[0].message)
    assert "helix angle of 25 deg" in msg and f"0-{VALIDATED_HELIX_DEG:g} deg" in msg and "model = 'fe'" in msg


def test_no_warning_inside_the_range_or_for_the_other_models():
    assert _range_warnings(ROOT / "data" / "seed_pair.toml", "potential_energy") == []  # β 16.43°
    assert _range_warnings(ROOT / "data" / "pair_mn8_17_103.toml", "potential_energy") == []  # β 15.8°
    assert _range_warnings(HOLDOUT_E, "iso6336") == []


def test_cli_prints_the_range_warning_once(capsys):
    from gearopt.cli import main

    assert main(["ltca", str(HOLDOUT_E), "--positions", "12", "--points", "8", "--json"]) == 0
    err = capsys.readouterr().err
    assert err.count("gearopt: warning: [ltca] model = 'potential_energy' at a helix angle of 25 deg") == 1


def test_study_record_keeps_the_range_warning(tmp_path):
    from gearopt.study.evaluate import evaluate_design
    from gearopt.study.runner import load_study

    p = tmp_path / "study.toml"
    p.write_text(HOLDOUT_E.read_text() + '\n[study.objectives.te]\noutput = "loaded_te_peak_to_peak_um"\n'
                 '[study.resolution]\nn_positions = 12\nn_points = 8\n')
    rec = evaluate_design(load_study(p).baseline_task())
    assert rec["status"] == "ok", rec.get("reason")
    assert "StiffnessRangeWarning: [ltca] model = 'potential_energy' at a helix angle of 25 deg" in rec["warnings"]
