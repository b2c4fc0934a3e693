"""The slice model (``[ltca] model = "potential_energy"``, the default until issue 23) flags its
use with its measured errors against the 3-D FE referee (gearopt.ltca.flexibility.HOLDOUT_ERRORS:
the 28 hold-out pairs of studies/fe_acceptance_table.txt and studies/fe_fresh_table.txt, within the
limits on 1), where the user reads it: a warning from the API, one line on the command line, the
study record's warnings column. The default model (the FE) and ISO's do not warn."""

from __future__ import annotations

import tomllib
import warnings
from pathlib import Path

import pytest

from gearopt.config import parse_input
from gearopt.geometry import operating_point, pair_geometry
from gearopt.ltca import mesh_cycle
from gearopt.ltca.flexibility import HOLDOUT_ERRORS, StiffnessRangeWarning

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


def test_slice_model_warns_at_every_helix_angle_with_the_errors_of_its_band():
    ws = _range_warnings(HOLDOUT_E, "potential_energy")
    assert len(ws) == 1
    msg = str(ws[0].message)
    lo, hi = HOLDOUT_ERRORS[1][2]  # β 25°: the upper band's mean-k range
    assert "helix angle of 25 deg" in msg and "15-35 deg" in msg and f"{lo:+.0f} to {hi:+.0f} %" in msg
    assert "model = 'fe'" in msg
    spur = _range_warnings(ROOT / "studies" / "holdout_pairs" / "D.toml", "potential_energy")  # β 0°
    assert len(spur) == 1 and "0-15 deg" in str(spur[0].message)
    lo, hi = HOLDOUT_ERRORS[0][5]  # the lower band's TE p-p range
    assert f"{lo:+.0f} to {hi:+.0f} % in loaded TE p-p" in str(spur[0].message)


def test_no_warning_for_the_fe_and_iso_models(tmp_path, monkeypatch):
    monkeypatch.setenv("GEAROPT_CACHE_DIR", str(tmp_path))
    assert _range_warnings(ROOT / "data" / "seed_pair.toml", "fe") == []  # the default model
    assert _range_warnings(HOLDOUT_E, "iso6336") == []


def test_cli_prints_the_range_warning_once(capsys):
    from gearopt.cli import main

    assert main(["ltca", str(HOLDOUT_E), "--model", "potential_energy", "--positions", "12", "--points", "8",
                 "--json"]) == 0
    err = capsys.readouterr().err
    assert err.count("gearopt: warning: [ltca] model = 'potential_energy' (the slice model) at a helix angle of 25 deg") == 1


def test_study_record_keeps_the_range_warning(tmp_path):
    from gearopt.study.evaluate import evaluate_design
    from gearopt.study.runner import load_study

    p = tmp_path / "study.toml"
    p.write_text(HOLDOUT_E.read_text() + '\n[ltca]\nmodel = "potential_energy"\n[study.objectives.te]\noutput = "loaded_te_peak_to_peak_um"\n'
                 '[study.resolution]\nn_positions = 12\nn_points = 8\n')
    rec = evaluate_design(load_study(p).baseline_task())
    assert rec["status"] == "ok", rec.get("reason")
    assert "StiffnessRangeWarning: [ltca] model = 'potential_energy' (the slice model) at a helix angle of 25 deg" in rec["warnings"]
