"""Teeth and blank apart (gearopt.blank): the blanks' torsional wind-up between bore and root,
its share of the mesh compliance, the teeth-only mesh stiffness, and the default bore."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from gearopt.cli import main
from gearopt.config import parse_input
from gearopt.geometry import operating_point, pair_geometry
from gearopt.ltca import mesh_cycle
from gearopt.blank import SHAFT_TORSIONAL_STRESS, default_bore, pair_bores
from gearopt.tomlw import dumps

ROOT = Path(__file__).resolve().parents[1]

#: a spur pair (issue 23's example: mn 2, 19/48, b 16 at 150 N/mm)
SPUR = {
    "name": "spur mn 2, 19/48, b 16",
    "pair": {"normal_module_mm": 2.0, "normal_pressure_angle_deg": 20.0, "helix_angle_deg": 0.0},
    "pinion": {"teeth": 19, "face_width_mm": 16.0},
    "gear": {"teeth": 48, "face_width_mm": 16.0},
    "operating": {"input_speed_rpm": 1500.0, "input_torque_Nm": 45.6},
}


def _with_bores(data, d1_mm, d2_mm):
    d = json.loads(json.dumps(data))
    d["pinion"]["bore_diameter_mm"] = d1_mm
    d["gear"]["bore_diameter_mm"] = d2_mm
    return d


def _cycle(data, model=None):
    inp = parse_input(data, ROOT)
    g = pair_geometry(inp)
    return g, mesh_cycle(inp, g, operating_point(inp, g), n_positions=12, n_points=8, model=model)


def test_blank_share_is_the_annulus_twist_over_the_mean_compliance():
    """The blank compliance is Timoshenko & Goodier's annulus twist (§33, τ_rθ = T/(2π r² b)),
    recomputed here from the geometry, carried to the flank normal; its share and the teeth-only
    stiffness follow from k(t) by the series rule."""
    g, r = _cycle(_with_bores(SPUR, 16.0, 40.0))
    E, nu = 206e9, 0.3
    G = E / (2 * (1 + nu))
    b = 16e-3
    c = 0.0
    for i, ri in enumerate((8e-3, 20e-3)):
        rf, rb = g.root_diameter[i] / 2, g.base_diameter[i] / 2
        # torque T = F rb twists the annulus by ∫ T/(2π r³ G b) dr from ri to rf; the tooth moves rb θ
        c += rb**2 * (1 / ri**2 - 1 / rf**2) / (4 * math.pi * G * b)
    assert r.blank_compliance == pytest.approx(c, rel=1e-12)
    share = c / np.mean(1 / r.mesh_stiffness)
    assert r.blank_compliance_share == pytest.approx(share, rel=1e-12)
    assert 0.02 < r.blank_compliance_share < 0.5
    kt = 1 / (1 / r.mesh_stiffness - c)
    assert r.mean_mesh_stiffness_teeth == pytest.approx(kt.mean(), rel=1e-12)
    assert r.mean_mesh_stiffness_teeth > r.mean_mesh_stiffness


@pytest.mark.parametrize("model", ["fe", "potential_energy"])
def test_a_larger_bore_stiffens_the_mesh_and_leaves_the_teeth(model, tmp_path, monkeypatch):
    """A thicker shaft seat (0.4 → 0.65 of the root radius) shortens the annulus that winds up: the
    mesh is stiffer and the blank's share smaller, in the default model (the FE, clamped at the bore)
    and in the slice model. The teeth-only stiffness (the annulus twist taken out by the series rule)
    moves less than the whole: far less in the slice model, whose blank is that twist and nothing
    else; about half as much in the FE, where the bore also sets the rim's shear and bending under
    the tooth loads, which the teeth figure keeps (README "Teeth and blank")."""
    monkeypatch.setenv("GEAROPT_CACHE_DIR", str(tmp_path))
    _, thin = _cycle(_with_bores(SPUR, 0.8 * 16.5, 0.8 * 45.5), model)
    _, thick = _cycle(_with_bores(SPUR, 1.3 * 16.5, 1.3 * 45.5), model)
    assert thick.mean_mesh_stiffness > 1.05 * thin.mean_mesh_stiffness
    assert thick.blank_compliance_share < thin.blank_compliance_share
    whole = thick.mean_mesh_stiffness / thin.mean_mesh_stiffness - 1
    teeth = thick.mean_mesh_stiffness_teeth / thin.mean_mesh_stiffness_teeth - 1
    assert abs(teeth) < (0.25 if model == "potential_energy" else 0.5) * whole


def test_default_bore_is_the_torque_shaft_within_its_bounds():
    """d = (16 T/(π τ))^(1/3) (elastic torsion of a round shaft), then 0.3 rf ≤ ri ≤ min(rf − 1.2 ht,
    0.7 rf)."""
    T = 1500.0
    d = (16 * T / (math.pi * SHAFT_TORSIONAL_STRESS)) ** (1 / 3)
    b = default_bore(T, 0.1, 0.11)
    assert b.rule == "shaft" and b.diameter == pytest.approx(d) and b.assumed
    assert default_bore(1.0, 0.1, 0.11).diameter == pytest.approx(0.06)  # floor 0.3 rf
    assert default_bore(1e6, 0.1, 0.13).diameter == pytest.approx(2 * (0.1 - 1.2 * 0.03))  # solid rim
    assert default_bore(1e6, 0.1, 0.101).diameter == pytest.approx(0.14)  # 0.7 rf
    inp = parse_input(SPUR, ROOT)
    g = pair_geometry(inp)
    p, q = pair_bores(inp, g)
    assert q.rule == "shaft" and q.shaft_diameter == pytest.approx(
        (16 * 45.6 * 48 / 19 / (math.pi * SHAFT_TORSIONAL_STRESS)) ** (1 / 3))


def test_ltca_json_reports_teeth_blank_and_the_assumed_bore(tmp_path, capsys):
    seed = tomllib.loads((ROOT / "data" / "seed_pair.toml").read_text())
    assert main(["ltca", str(ROOT / "data" / "seed_pair.toml"), "--json", "--positions", "12", "--points", "8"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert 0 < out["blank_compliance_share"] < 1
    assert out["mean_mesh_stiffness_teeth_N_per_m"] > out["mean_mesh_stiffness_N_per_m"]
    assert out["mean_mesh_stiffness_teeth_transverse_N_per_mm_um"] > out["mean_mesh_stiffness_transverse_N_per_mm_um"]
    assert out["bore_assumed"] == [True, True]
    assert any("bore_diameter_mm" in n for n in out["notes"])
    f = tmp_path / "bored.toml"
    f.write_text(dumps(_with_bores(seed, 40.0, 80.0)))
    assert main(["ltca", str(f), "--json", "--positions", "12", "--points", "8"]) == 0
    out2 = json.loads(capsys.readouterr().out)
    assert out2["notes"] == [] and out2["bore_assumed"] == [False, False]
    assert out2["mean_mesh_stiffness_N_per_m"] > out["mean_mesh_stiffness_N_per_m"]


def test_iso_model_does_not_split_the_blank():
    inp = parse_input(SPUR, ROOT)
    g = pair_geometry(inp)
    r = mesh_cycle(inp, g, operating_point(inp, g), n_positions=12, n_points=8, model="iso6336")
    assert r.blank_compliance is None and r.mean_mesh_stiffness_teeth is None and r.blank_compliance_share is None
