"""The study layer on the real chain (LTCA and later stages), with small resolutions: the
physics sanity checks of the optimiser (issue 8 acceptance)."""

from __future__ import annotations

import math
import textwrap
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SEED = ROOT / "data" / "seed_pair.toml"

pytest.importorskip("gearopt.ltca.cycle")


def write(tmp_path: Path, text: str, base: str | None = None) -> Path:
    p = tmp_path / "study.toml"
    p.write_text((base or SEED.read_text()) + "\n" + textwrap.dedent(text))
    return p


@pytest.fixture
def threads():
    with ThreadPoolExecutor(2) as ex:
        yield ex


def test_helix_angle_for_loaded_te_moves_overlap_ratio_to_an_integer(tmp_path, threads):
    """Face width fixed (20 mm), helix angle alone against the loaded TE peak-to-peak: from a
    start at β = 10° (εβ = 0.55, the worst case for a half-integer) the optimum lies near εβ = 1,
    where the total length of the contact lines no longer varies over the mesh cycle."""
    from gearopt.study.optimise import optimise
    from gearopt.study.runner import ResultStore, load_study, run_doe

    base = SEED.read_text().replace("helix_angle_deg = 16.43", "helix_angle_deg = 10.0")
    # the slice model: a study over the helix angle pays one FE build per design on the default model
    # (~4 CPU s here); the TE against εβ is the contact lines' geometry, which both models hold
    st = load_study(write(tmp_path, """
        [ltca]
        model = "potential_energy"
        [study]
        seed = 4
        [study.variables.beta_deg]
        key = "pair.helix_angle_deg"
        lower = 8.0
        upper = 26.0
        [study.objectives.te]
        output = "loaded_te_peak_to_peak_um"
        scale = 0.01
        [study.doe]
        samples = 6
        [study.optimise]
        maxiter = 4
        popsize = 5
        refine_maxiter = 20
        [study.resolution]
        n_positions = 24
        n_points = 24
        """, base))
    assert "ltca" in st.settings.stages
    store = ResultStore(tmp_path / "r.parquet", st.key)
    doe = run_doe(st, store, threads, progress=False)
    baseline = doe[doe["source"] == "baseline"].iloc[0]
    assert baseline["overlap_ratio"] == pytest.approx(20 * math.sin(math.radians(10)) / (2 * math.pi), rel=1e-9)
    res = optimise(st, store, threads)
    best = res.best
    assert abs(best["overlap_ratio"] - round(best["overlap_ratio"])) < 0.15 < baseline["overlap_ratio_to_integer"]
    assert round(best["overlap_ratio"]) == 1
    assert best["loaded_te_peak_to_peak_um"] < 0.6 * baseline["loaded_te_peak_to_peak_um"]


def test_linear_tip_relief_of_a_spur_pair_is_of_the_order_of_the_pair_deflection(tmp_path, threads):
    """Spur version of the seed pair at a design load of 200 N·m (line load ~104 N/mm): one
    linear tip relief amount on both gears (ISO "short" relief length) against the loaded TE
    peak-to-peak. The optimum amount is of the order of the deflection of one tooth pair carrying
    the whole load: compared with the LTCA's own single-pair deflection (the loaded TE of the
    unmodified pair in single-tooth contact) and with ISO 6336-1 method B, Ft / (b c')."""
    pytest.importorskip("gearopt.tca")
    from gearopt.config import parse_input, read_toml
    from gearopt.geometry import operating_point, pair_geometry
    from gearopt.iso6336 import iso6336_figures
    from gearopt.ltca import mesh_cycle
    from gearopt.study.evaluate import evaluate_design
    from gearopt.study.optimise import optimise
    from gearopt.study.runner import load_study

    base = SEED.read_text().replace("helix_angle_deg = 16.43", "helix_angle_deg = 0.0").replace(
        "output_torque_Nm = 2.1", "output_torque_Nm = 200.0")
    st = load_study(write(tmp_path, """
        [study]
        seed = 3
        [study.variables.tip_relief_um]
        key = "modifications.pinion.tip_relief.amount_um"
        also = ["modifications.gear.tip_relief.amount_um"]
        lower = 0.0
        upper = 25.0
        [study.objectives.te]
        output = "loaded_te_peak_to_peak_um"
        [study.optimise]
        maxiter = 3
        popsize = 5
        refine_maxiter = 16
        from_doe = false
        [study.resolution]
        n_positions = 24
        n_points = 6
        """, base))
    res = optimise(st, None, threads)
    ca = res.x["tip_relief_um"]
    # the single-pair deflection of the unmodified pair (independent LTCA run) and ISO 6336's
    inp = parse_input(read_toml(tmp_path / "study.toml"))
    geom = pair_geometry(inp)
    op = operating_point(inp, geom)
    delta_pair = mesh_cycle(inp, geom, op, n_positions=24, n_points=6).loaded_te.max() * 1e6
    iso = iso6336_figures(geom, op, (inp.pinion.material, inp.gear.material))
    delta_iso = op.tangential_load / (geom.effective_face_width * 1e3) / iso.single_stiffness
    # independent tooth pairs put the optimum at ~1.0 δ_pair (0.6..1.4); with the teeth coupled
    # through the gear bodies (gearopt.ltca.body_coupling) the two-pair deflection is closer to the
    # single-pair one (k steps by 1.3 instead of 1.5+), so a smaller relief levels the TE: 0.52 δ_pair
    # (0.73 Ft/(b c′)) measured
    assert 0.4 * delta_pair < ca < 1.4 * delta_pair
    assert 0.5 * delta_iso < ca < 2.5 * delta_iso
    baseline = evaluate_design(st.baseline_task())  # no relief in the base file
    assert res.best["loaded_te_peak_to_peak_um"] < 0.3 * baseline["loaded_te_peak_to_peak_um"]


def test_full_chain_record_of_the_seed_pair():
    """One evaluation through geometry, TCA, LTCA, friction and the periodic dynamics with the
    friction loop: every declared output is in the flat record, and the in-process context of
    the same design (used by the report's plots) gives the same figures."""
    pytest.importorskip("gearopt.dynamics.friction_loop")
    from gearopt.config import read_toml
    from gearopt.study.evaluate import STAGE_OUTPUTS, DesignTask, EvalSettings, design_context, evaluate_design
    from gearopt.study.inputs import ResolutionInput
    from gearopt.study.stages import is_shaft_output

    stages = ("geometry", "ltca", "friction", "dynamics")
    s = EvalSettings(read_toml(SEED), str(SEED.parent), stages, (("nominal", 1.0, ()),), "center_distance_follows",
                     ResolutionInput(n_positions=16, n_points=8, n_orders=3, n_intervals=16, degree=3))
    rec = evaluate_design(DesignTask(s, (), "seed", 0, "baseline"))
    assert rec["status"] == "ok", rec["reason"]
    for st in stages:
        assert rec[f"time_{st}_s"] > 0
        for o in STAGE_OUTPUTS[st]:
            if is_shaft_output(o):  # only a pair with [shafts] has it (tests/test_study_shaft_modes.py)
                assert o not in rec, o
                continue
            assert o in rec and rec[o] == rec[o], o  # present and not NaN
    assert rec["mesh_frequency_Hz"] == pytest.approx(2432.0, rel=1e-9)  # the seed: 48 x 3040 / 60
    ctx = design_context(s, {})
    assert ctx.outputs()["acceleration_h1_m_per_s2"] == pytest.approx(rec["acceleration_h1_m_per_s2"], rel=1e-6)
    assert list(ctx.outputs()) == [o for st in stages for o in STAGE_OUTPUTS[st]  # the record's order
                                   if not is_shaft_output(o)]
    h = ctx.dynamics.response.harmonics(3)
    assert h["frequency_Hz"].tolist() == pytest.approx([2432.0, 4864.0, 7296.0])


def test_load_cases_share_the_ltca_preparation_and_match_independent_runs(monkeypatch):
    """Two load cases that differ only in torque share one LTCA preparation inside
    evaluate_design (it is load-independent); each case's figures must equal an independent
    mesh_cycle at that case's torque, and a case that changes the speed must not reuse it."""
    from gearopt.config import parse_input, read_toml
    from gearopt.geometry import operating_point, pair_geometry
    from gearopt.ltca import cycle, mesh_cycle
    from gearopt.study.evaluate import DesignTask, EvalSettings, evaluate_design
    from gearopt.study.inputs import ResolutionInput
    from gearopt.study.variables import set_key_inplace

    calls = []
    real = cycle.prepare_cycle
    monkeypatch.setattr(cycle, "prepare_cycle", lambda *a, **kw: calls.append(1) or real(*a, **kw))
    cases = (("full", 1.0, ()), ("half", 1.0, (("operating.output_torque_Nm", 1.05),)),
             ("fast", 1.0, (("operating.input_speed_rpm", 6080.0),)))
    s = EvalSettings(read_toml(SEED), str(SEED.parent), ("geometry", "ltca"), cases, "center_distance_follows",
                     ResolutionInput(n_positions=12, n_points=8, n_orders=3))
    rec = evaluate_design(DesignTask(s, (), "seed", 0, "baseline"))
    assert rec["status"] == "ok", rec["reason"]
    assert len(calls) == 2  # full and half share one; the speed change needs its own
    monkeypatch.undo()
    for name, _w, changes in cases:
        table = read_toml(SEED)
        for k, v in changes:
            set_key_inplace(table, k, v)
        inp = parse_input(table, str(SEED.parent))
        g = pair_geometry(inp)
        op = operating_point(inp, g)
        ref = mesh_cycle(inp, g, op, n_positions=12, n_points=8)
        assert rec[f"{name}.loaded_te_peak_to_peak_um"] == pytest.approx(ref.loaded_te_peak_to_peak * 1e6, rel=1e-12)
        assert rec[f"{name}.mean_mesh_stiffness_N_per_m"] == pytest.approx(ref.mean_mesh_stiffness, rel=1e-12)
    # half the torque, half the load: the mean deflection is smaller (not a copy of the full case)
    assert rec["half.mean_loaded_te_um"] < rec["full.mean_loaded_te_um"]
