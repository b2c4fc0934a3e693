"""The load cases and tolerance scenarios of one design share their work (issue 26): the input
validated once and each case's keys set on it, the pair geometry, contact grid and the flanks'
share of the separations, the LTCA preparation with each scenario's own separations, the positions
of all cases solved in one active-set call and their derivatives in one solve. Each shared result
is checked against the same case computed alone, from scratch."""

import copy
import dataclasses
import tomllib

import numpy as np
import pytest

from gearopt.config import parse_input, set_key, with_changes
from gearopt.errors import InputError
from gearopt.study.evaluate import evaluate_design
from gearopt.study.runner import Study

LTCA_OUTPUTS = ("loaded_te_peak_to_peak_um", "mean_loaded_te_um", "unloaded_te_peak_to_peak_um",
                "mean_mesh_stiffness_N_per_m", "max_contact_pressure_MPa", "face_load_factor", "loaded_te_h1_um",
                "mesh_stiffness_h2_N_per_m")


def _raw(seed_path, **study):
    raw = tomllib.load(open(seed_path, "rb"))
    raw["operating"]["output_torque_Nm"] = 40.0
    raw["modifications"] = {"pinion": {"tip_relief": {"amount_um": 3.0, "length_mm": 1.0, "shape": "parabolic"},
                                       "lead_crowning_um": 2.0},
                            "gear": {"tip_relief": {"amount_um": 5.0, "length_mm": 1.2, "shape": "parabolic"}}}
    raw["study"] = {
        "aggregate": "mean_plus_std",
        "objectives": {"te": {"output": "loaded_te_peak_to_peak_um"}},
        "load_cases": {"a": {"set": {"operating.output_torque_Nm": 30.0}},
                       "b": {"set": {"operating.output_torque_Nm": 90.0}}},
        "tolerances": {"mis": {"key": "errors.misalignment_in_plane_um", "values": [-8.0, 0.0, 8.0]}},
        "variables": {"ca1": {"key": "modifications.pinion.tip_relief.amount_um", "lower": 0.0, "upper": 12.0},
                      "cb": {"key": "modifications.gear.lead_crowning_um", "lower": 0.0, "upper": 8.0}},
        "resolution": {"n_positions": 12, "n_points": 10},
    }
    raw["study"].update(study)
    return raw


@pytest.mark.parametrize("changes", [
    (("operating.output_torque_Nm", 75.0),),
    (("operating.output_torque_Nm", 75.0), ("errors.misalignment_in_plane_um", -6.0)),
    (("modifications.gear.tip_relief.amount_um", 9.0), ("errors.axis_deviation_out_of_plane_um", 4.0)),
    (("errors.misalignment_in_plane_um", 3.0), ("errors.misalignment_in_plane_um", 5.0)),  # the last one counts
])
def test_with_changes_is_the_full_parse_of_the_changed_table(seed_path, changes):
    raw = _raw(seed_path)
    del raw["study"]
    inp = parse_input(raw, seed_path.parent, check_geometry=False)
    table = copy.deepcopy(raw)
    for k, v in changes:
        table = set_key(table, k, v)
    ref = parse_input(table, seed_path.parent, check_geometry=False)
    got = with_changes(inp, raw, changes, seed_path.parent)
    assert repr(got) == repr(ref)
    # the sections the changes do not touch are the validated input's own objects
    touched = {k.split(".")[0] for k, _v in changes}
    for f in dataclasses.fields(inp):
        if f.name not in touched:
            assert getattr(got, f.name) is getattr(inp, f.name)
    assert raw == _raw_without_study(seed_path)  # the raw table is not changed


def test_with_changes_reads_a_section_once_per_distinct_changes(seed_path):
    """With a ``parsed`` memo the scenarios that set a section alike get the same section object (the
    key of the shared flank model, separations and preparation), each equal to the full parse."""
    raw = _raw_without_study(seed_path)
    inp = parse_input(raw, seed_path.parent, check_geometry=False)
    parsed: dict = {}
    cases = [(("operating.output_torque_Nm", t), ("errors.misalignment_in_plane_um", m))
             for t in (30.0, 60.0) for m in (-8.0, 8.0)]
    got = [with_changes(inp, raw, c, seed_path.parent, parsed) for c in cases]
    for c, g in zip(cases, got):
        ref = parse_input(set_key(set_key(raw, *c[0]), *c[1]), seed_path.parent, check_geometry=False)
        assert repr(g) == repr(ref)
        assert g.modifications is inp.modifications
    assert got[0].operating is got[1].operating and got[2].operating is got[3].operating
    assert got[0].errors is got[2].errors and got[1].errors is got[3].errors
    assert got[0].operating is not got[2].operating and got[0].errors is not got[1].errors
    assert len(parsed) == 4  # 2 [operating] + 2 [errors] sections read for the 4 scenarios


def test_the_robust_study_scenarios_together_equal_each_alone(seed_path):
    """data/robust_microgeometry.toml (12 variables, 3 loads × 3 misalignments): every study column
    of the 9 scenarios evaluated together (the sections, flank models, separations, preparation,
    start compliances, contact arrays and record figures shared or batched) equals the scenario
    evaluated alone, from scratch; with the exact gradients too."""
    from gearopt.study.runner import load_study

    st = load_study(seed_path.parent / "robust_microgeometry.toml")
    x = st.space.from_unit(np.random.default_rng(4).uniform(size=len(st.space)))
    task = dataclasses.replace(st.task_at(x, 0, "t"), gradient=("loaded_te_peak_to_peak_um", "face_load_factor"))
    rec = evaluate_design(task)
    assert rec["status"] == "ok", rec["reason"]
    names = [c[0] for c in st.settings.load_cases]
    assert len(names) == 9
    skip = {"design_id", "index", "source", "status", "reason", "failed_stage", "warnings"}
    skip.update(n_ for n_, _k, _v in task.values)  # the variables: one column for all scenarios
    n = 0
    for i, name in enumerate(names):
        alone = _alone(st, task, i)
        assert alone["status"] == "ok", alone["reason"]
        for col, v in alone.items():
            if col in skip or col.startswith("time_"):
                continue
            kind, _, rest = col.partition(".")
            # "d.<output>.<var>" -> "d.<case>.<output>.<var>"; "<output>" -> "<case>.<output>"
            got = rec[f"{kind}.{name}.{rest}" if kind in ("d", "ds", "s") and rest else f"{name}.{col}"]
            n += 1
            if isinstance(v, float):
                rel = 1e-9 if kind in ("d", "ds") else 1e-12
                assert got == pytest.approx(v, rel=rel, abs=1e-12 * max(1.0, abs(v))), (name, col)
            else:
                assert got == v, (name, col)
    assert n == 9 * (len(alone) - len(skip) - sum(c.startswith("time_") for c in alone))
    assert n > 9 * 60  # the geometry, LTCA and gradient columns of every scenario
    # the scenarios are not copies of one another
    assert len({rec[f"{nm}.loaded_te_peak_to_peak_um"] for nm in names}) == 9


def _raw_without_study(seed_path):
    raw = _raw(seed_path)
    del raw["study"]
    return raw


def test_with_changes_refuses_a_bad_value_as_the_full_parse_does(seed_path):
    raw = _raw_without_study(seed_path)
    inp = parse_input(raw, seed_path.parent, check_geometry=False)
    for changes in ((("operating.output_torque_Nm", -3.0),), (("errors.misalignment_in_plane_umm", 1.0),),
                    (("modifications.pinion.tip_relief.shape", "cubic"),)):
        with pytest.raises(InputError) as full:
            parse_input(set_key(raw, *changes[0]), seed_path.parent, check_geometry=False)
        with pytest.raises(InputError) as mine:
            with_changes(inp, raw, changes, seed_path.parent)
        assert mine.value.key == full.value.key and str(mine.value) == str(full.value)


def _alone(study, task, case_index):
    """The task's record with only one case (no sharing between cases: a single case's stages)."""
    s = study.settings
    one = dataclasses.replace(s, load_cases=(s.load_cases[case_index],))
    return evaluate_design(dataclasses.replace(task, settings=one))


def test_shared_scenarios_equal_each_scenario_alone(seed_path, monkeypatch):
    """The 6 scenarios of one design (2 loads × 3 misalignments) evaluated together — one TCA
    grid, one flank share of the separations, one LTCA preparation (the other five with their own
    separations), one active-set call — against each scenario evaluated alone from scratch."""
    from gearopt.ltca import active_set, cycle

    st = Study.from_dict(_raw(seed_path), seed_path.parent)
    task = st.task_at(st.space.from_unit([0.6, 0.3]), 0, "t")
    preps, calls = [], []
    real_prep, real_as = cycle.prepare_cycle, active_set.active_set
    monkeypatch.setattr(cycle, "prepare_cycle", lambda *a, **k: preps.append(1) or real_prep(*a, **k))
    import gearopt.ltca.qp_dense as qd

    monkeypatch.setattr(qd, "active_set", lambda F, *a, **k: calls.append(F.shape[0]) or real_as(F, *a, **k))
    rec = evaluate_design(task)
    assert rec["status"] == "ok", rec["reason"]
    assert len(preps) == 1  # one preparation for the six scenarios
    assert calls == [6 * 12]  # every position of the six scenarios in one call
    monkeypatch.undo()
    names = [c[0] for c in st.settings.load_cases]
    assert len(names) == 6
    for i, name in enumerate(names):
        alone = _alone(st, task, i)
        assert alone["status"] == "ok"
        for o in LTCA_OUTPUTS:
            assert rec[f"{name}.{o}"] == pytest.approx(alone[o], rel=1e-11, abs=1e-12), (name, o)
    # the misalignment moves the figures (the scenarios are not copies of one another)
    assert rec["a__mis0.loaded_te_peak_to_peak_um"] != pytest.approx(rec["a__mis2.loaded_te_peak_to_peak_um"],
                                                                     rel=1e-3)


def test_shared_gradients_equal_each_scenario_alone(seed_path):
    """The exact gradients of the six scenarios from one batched solve equal each scenario's alone."""
    st = Study.from_dict(_raw(seed_path), seed_path.parent)
    x = st.space.from_unit([0.4, 0.7])
    task = dataclasses.replace(st.task_at(x, 0, "t"), gradient=("loaded_te_peak_to_peak_um", "face_load_factor"))
    rec = evaluate_design(task)
    assert rec["status"] == "ok", rec["reason"]
    for i, (name, _w, _c) in enumerate(st.settings.load_cases):
        alone = _alone(st, task, i)
        for o in ("loaded_te_peak_to_peak_um", "face_load_factor"):
            for v in ("ca1", "cb"):
                a, b = rec[f"d.{name}.{o}.{v}"], alone[f"d.{o}.{v}"]
                assert a == pytest.approx(b, rel=1e-9, abs=1e-12 * max(1.0, abs(b))), (name, o, v)
                assert rec[f"ds.{name}.{o}.{v}"] == pytest.approx(alone[f"ds.{o}.{v}"], rel=1e-9, abs=1e-12)
        assert rec[f"{name}.ltca_active_set_margin"] == pytest.approx(alone["ltca_active_set_margin"], rel=1e-9)


def test_gradients_without_point_loads_equal_those_with(seed_path):
    """A task asking only for figures of δ, e and k (the TE p-p, a harmonic, the mean stiffness) skips
    the point loads' derivatives (gearopt.study.gradient.needs_point_loads: 2 right-hand sides, not
    2 + n_var); its columns equal those of the task that also asks for KHβ (which needs them)."""
    from gearopt.study.gradient import needs_point_loads

    st = Study.from_dict(_raw(seed_path), seed_path.parent)
    lean_outs = ("loaded_te_peak_to_peak_um", "loaded_te_h1_um", "mean_mesh_stiffness_N_per_m")
    assert not needs_point_loads(lean_outs) and needs_point_loads(lean_outs + ("face_load_factor",))
    assert needs_point_loads(("power_loss_W",)) and needs_point_loads(("dynamic_factor",))
    base = st.task_at(st.space.from_unit([0.3, 0.8]), 0, "t")
    lean = evaluate_design(dataclasses.replace(base, gradient=lean_outs))
    full = evaluate_design(dataclasses.replace(base, gradient=lean_outs + ("face_load_factor",), design_id="u"))
    assert lean["status"] == full["status"] == "ok"
    cols = [c for c in lean if c.startswith(("d.", "ds.", "s.")) or c.endswith("ltca_active_set_margin")]
    assert len(cols) == 6 * (3 * (1 + 2 * 2) + 1)  # 6 scenarios × (3 outputs × (s + 2 × 2 variables) + margin)
    for c in cols:
        assert lean[c] == pytest.approx(full[c], rel=1e-12, abs=1e-15), c


def test_solve_cycles_equals_solve_cycle_and_mixes_models(seed_path):
    """solve_cycles: the batched preparations (one dense F, different loads and separations) equal
    solve_cycle one by one; a preparation of another model in the list is solved on its own."""
    from gearopt.geometry import operating_point, pair_geometry
    from gearopt.ltca.cycle import prepare_cycle, solve_cycle, solve_cycles, with_separations
    from gearopt.tca import separation_grid

    raw = _raw_without_study(seed_path)
    inp = parse_input(raw, seed_path.parent)
    geom = pair_geometry(inp)
    op = operating_point(inp, geom)
    sep = separation_grid(inp, geom, 12, 10)
    base = prepare_cycle(inp, geom, op, n_positions=12, n_points=10, separations=sep, source="tca")
    assert base.dense is not None  # the body-coupled slice model: the batched path
    preps, loads = [base], [op.normal_load]
    for mis, factor in ((-8.0, 0.5), (8.0, 2.0), (4.0, 1.0)):
        inp_m = with_changes(inp, raw, (("errors.misalignment_in_plane_um", mis),), seed_path.parent)
        s_m = separation_grid(inp_m, geom, 12, 10, grid=sep.grid)
        p = with_separations(base, s_m, inp_m, op, source="tca")
        ref = prepare_cycle(inp_m, geom, op, n_positions=12, n_points=10)
        np.testing.assert_array_equal(p.separation, ref.separation)
        np.testing.assert_array_equal(p.unloaded_te, ref.unloaded_te)
        assert p.separation_source == ref.separation_source == "tca"
        preps.append(p)
        loads.append(op.normal_load * factor)
    iso = dataclasses.replace(inp, ltca=dataclasses.replace(inp.ltca, model="iso6336"))
    preps.insert(2, prepare_cycle(iso, geom, op, n_positions=12, n_points=10, load=op.normal_load))
    loads.insert(2, op.normal_load)
    together = solve_cycles(preps, loads)
    for prep, P, r in zip(preps, loads, together):
        alone = solve_cycle(prep, P)
        np.testing.assert_allclose(r.loaded_te, alone.loaded_te, rtol=1e-12, atol=0)
        np.testing.assert_allclose(r.point_load, alone.point_load, rtol=1e-10, atol=1e-12 * P)
        np.testing.assert_array_equal(r.in_contact, alone.in_contact)
        np.testing.assert_allclose(r.tangent_stiffness, alone.tangent_stiffness, rtol=1e-11)
        assert r.normal_load == P and r.model == alone.model
    # a grid that is not the preparation's own: no sharing
    other = separation_grid(inp, geom, 12, 10)
    assert with_separations(base, other, inp, op) is None


@pytest.mark.parametrize("torque, why", [(9.0e4, "contact band"), (3.0e5, "Weber contact compliance is not positive")])
def test_a_failing_scenario_fails_the_design_with_its_own_reason(seed_path, torque, why):
    """One scenario overloads the flanks: the design fails at the LTCA with the reason naming the
    torque key, as the same scenario alone does (at 9e4 N·m the contact band of the solution is
    wider than the tooth, the batched contact arrays' check; at 3e5 N·m already the start
    compliance at the expected line load, the batched start compliances' check)."""
    raw = _raw(seed_path)
    raw["study"]["load_cases"]["b"]["set"]["operating.output_torque_Nm"] = torque
    st = Study.from_dict(raw, seed_path.parent)
    task = st.task_at(st.space.from_unit([0.5, 0.5]), 0, "t")
    rec = evaluate_design(task)
    assert rec["status"] == "failed" and rec["failed_stage"] == "ltca"
    i = [c[0] for c in st.settings.load_cases].index("b__mis0")
    alone = _alone(st, task, i)
    assert alone["status"] == "failed" and rec["reason"] == alone["reason"]
    assert "output_torque_Nm" in rec["reason"] and why in rec["reason"]


def test_active_set_with_a_load_per_position_equals_the_separate_solves(seed_path):
    """active_set with (G,) loads: each position as if solved alone at its load."""
    from gearopt.geometry import operating_point, pair_geometry
    from gearopt.ltca.active_set import active_set
    from gearopt.ltca.cycle import prepare_cycle
    from gearopt.ltca.sensitivity import hertz_diagonal

    inp = parse_input(_raw_without_study(seed_path), seed_path.parent)
    geom = pair_geometry(inp)
    op = operating_point(inp, geom)
    prep = prepare_cycle(inp, geom, op, n_positions=12, n_points=10)
    order, valid, Fc = prep.dense_compact
    H = np.take_along_axis(hertz_diagonal(prep, op.normal_load).reshape(12, -1), order, axis=1)
    z = np.take_along_axis(prep.separation.reshape(12, -1), order, axis=1)
    loads = op.normal_load * np.linspace(0.3, 3.0, 12)
    sol = active_set(Fc[:, None], z[:, None], valid[:, None], loads, diag=H[:, None])
    for g in range(12):
        one = active_set(Fc[g:g + 1, None], z[g:g + 1, None], valid[g:g + 1, None], float(loads[g]),
                         diag=H[g:g + 1, None])
        np.testing.assert_allclose(sol.p[g], one.p[0], rtol=1e-12, atol=1e-12 * loads[g])
        assert sol.delta[g] == pytest.approx(one.delta[0], rel=1e-13)
        assert sol.p[g].sum() == pytest.approx(loads[g], rel=1e-12)


@pytest.mark.parametrize("body_coupling", [True, False])
def test_cycle_sensitivities_equal_cycle_sensitivity(seed_path, body_coupling):
    """The batched derivatives of three cycles (three loads and misalignments; the dense F of the
    body-coupled model, or the per-pair blocks) against cycle_sensitivity of each alone."""
    from gearopt.flank.sensitivity import separation_jacobian
    from gearopt.geometry import operating_point, pair_geometry
    from gearopt.ltca.cycle import prepare_cycle, solve_cycle
    from gearopt.ltca.sensitivity import cycle_sensitivities, cycle_sensitivity

    raw = _raw_without_study(seed_path)
    raw.setdefault("ltca", {})["body_coupling"] = body_coupling
    if not body_coupling:  # the slice model's per-pair blocks; with the coupling the default FE's dense F
        raw["ltca"]["model"] = "potential_energy"
    keys = ["modifications.pinion.tip_relief.amount_um", "modifications.gear.tip_relief.length_mm",
            "errors.misalignment_in_plane_um"]
    items = []
    for mis, torque in ((-6.0, 30.0), (0.0, 60.0), (7.0, 110.0)):
        inp = parse_input(set_key(set_key(raw, "errors.misalignment_in_plane_um", mis),
                                  "operating.output_torque_Nm", torque), seed_path.parent)
        geom = pair_geometry(inp)
        op = operating_point(inp, geom)
        prep = prepare_cycle(inp, geom, op, n_positions=12, n_points=10)
        assert (prep.dense is not None) == body_coupling
        items.append((prep, solve_cycle(prep, op.normal_load), separation_jacobian(inp, geom, prep.grid, keys), None))
    no_loads = cycle_sensitivities(items, keys, loads=False)  # dδ, de, dk from u alone (2 right-hand sides)
    for sens, lean, (prep, res, J, _z) in zip(cycle_sensitivities(items, keys), no_loads, items):
        assert lean.d_point_load is None
        for f in ("d_loaded_te", "d_unloaded_te", "d_mesh_stiffness", "margin"):
            np.testing.assert_allclose(getattr(lean, f), getattr(sens, f), rtol=1e-12, atol=0)
        assert lean.consistency == pytest.approx(sens.consistency, rel=1e-6, abs=1e-15)
        ref = cycle_sensitivity(prep, res, J, keys)
        scale = np.abs(ref.d_loaded_te).max()
        np.testing.assert_allclose(sens.d_loaded_te, ref.d_loaded_te, rtol=1e-9, atol=1e-12 * scale)
        np.testing.assert_allclose(sens.d_point_load, ref.d_point_load, rtol=1e-8,
                                   atol=1e-10 * np.abs(ref.d_point_load).max())
        np.testing.assert_allclose(sens.d_mesh_stiffness, ref.d_mesh_stiffness, rtol=1e-9,
                                   atol=1e-12 * np.abs(ref.d_mesh_stiffness).max())
        assert sens.consistency < 1e-9 and ref.consistency < 1e-9


def test_scenarios_check_the_design_modifications_once(seed_path, monkeypatch):
    """The 6 scenarios (2 loads × 3 misalignments) with the design's modifications (the same object)
    build its flank deviations once (the geometry stage's FlankModel, which the TCA and the
    separations take) and one model per distinct [errors] section: the 2 loads of a misalignment
    share it."""
    import gearopt.flank.deviations as dev

    st = Study.from_dict(_raw(seed_path), seed_path.parent)
    fresh = []
    real = dev.flank_model
    monkeypatch.setattr(dev, "flank_model", lambda inp, geom=None, like=None:
                        fresh.append(like is None) or real(inp, geom, like=like))
    rec = evaluate_design(st.task_at(st.space.from_unit([0.6, 0.3]), 0, "t"))
    assert rec["status"] == "ok", rec["reason"]
    assert fresh.count(True) == 1 and fresh.count(False) == 2


def test_a_scenario_with_its_own_modification_is_checked_alone(seed_path):
    """A tolerance on a modification key: the scenario whose amount is above 0.1 mn (200 µm on the
    seed pair's 2 mm module) fails the design at the geometry stage with the message of the same
    scenario alone, naming the key; the scenarios' other amount is accepted."""
    raw = _raw(seed_path)
    raw["study"]["tolerances"] = {"tip": {"key": "modifications.gear.tip_relief.amount_um", "values": [5.0, 250.0]}}
    st = Study.from_dict(raw, seed_path.parent)
    task = st.task_at(st.space.from_unit([0.5, 0.5]), 0, "t")
    rec = evaluate_design(task)
    assert rec["status"] == "failed" and rec["failed_stage"] == "geometry"
    names = [c[0] for c in st.settings.load_cases]
    alone = _alone(st, task, names.index("a__tip1"))
    assert alone["status"] == "failed" and rec["reason"] == alone["reason"]
    assert "modifications.gear.tip_relief.amount_um" in rec["reason"]
    assert _alone(st, task, names.index("a__tip0"))["status"] == "ok"


def test_scenarios_on_shafts_are_each_their_own_system_cycle(seed_path):
    """With [shafts] the misalignment depends on the load: the LTCA batch runs each scenario's
    system cycle alone (no preparation shared); each equals the scenario evaluated alone, and the
    gradient method refuses the study (no exact gradient through the shafts' iteration)."""
    from gearopt.study.gradient_optimise import check_gradient_study

    raw = tomllib.load(open(seed_path.parent / "pair_on_shafts.toml", "rb"))
    raw["study"] = copy.deepcopy(_raw(seed_path)["study"])
    raw["study"]["variables"] = {"cb": {"key": "modifications.pinion.lead_crowning_um", "lower": 0.0, "upper": 8.0}}
    del raw["study"]["load_cases"]  # one case, 3 misalignments
    st = Study.from_dict(raw, seed_path.parent)
    task = st.task_at(st.space.from_unit([0.5]), 0, "t")
    rec = evaluate_design(task)
    assert rec["status"] == "ok", rec["reason"]
    names = [c[0] for c in st.settings.load_cases]
    assert len(names) == 3
    from gearopt.study.stages import SHAFT_OUTPUTS

    for i, name in enumerate(names):
        alone = _alone(st, task, i)
        for o in LTCA_OUTPUTS + SHAFT_OUTPUTS:
            assert rec[f"{name}.{o}"] == pytest.approx(alone[o], rel=1e-11, abs=1e-12), (name, o)
    assert rec[f"{names[0]}.loaded_te_peak_to_peak_um"] != pytest.approx(
        rec[f"{names[2]}.loaded_te_peak_to_peak_um"], rel=1e-3)
    with pytest.raises(InputError, match="shafts"):
        check_gradient_study(st)


def test_a_designs_load_cases_share_one_assumed_shaft_seat(seed_path):
    """Without bore_diameter_mm the blank sits on the shaft gearopt.blank assumes for a torque: all
    load cases of a design take the seat of the largest torque among them (the seed pair: the
    pinion's 33.7 mm shaft seat at 300 N·m, 48.6 mm at 900 N·m by gearopt.blank.pair_bores; the gear
    58.4 / 61.2 mm), and the part-load case equals that case alone with the seat given as its bore."""
    from gearopt.blank import pair_bores
    from gearopt.geometry import pair_geometry
    from gearopt.study.evaluate import _case_contexts  # noqa: the function under test

    raw = _raw(seed_path, load_cases={"part": {"set": {"operating.output_torque_Nm": 300.0}},
                                      "peak": {"set": {"operating.output_torque_Nm": 900.0}}})
    del raw["study"]["tolerances"]
    st = Study.from_dict(raw, seed_path.parent)
    task = st.task_at(st.space.from_unit([0.5, 0.5]), 0, "t")
    from gearopt.study.variables import apply_design

    s = st.settings
    design = apply_design(s.base, {k: v for _n, k, v in task.values}, s.base_dir, s.helix_rule)
    ctxs = _case_contexts(design, s, True)
    peak = set_key(design, "operating.output_torque_Nm", 900.0)
    peak_inp = parse_input(peak, seed_path.parent, check_geometry=False)
    want = [b.diameter for b in pair_bores(peak_inp, pair_geometry(peak_inp))]
    part = parse_input(set_key(design, "operating.output_torque_Nm", 300.0), seed_path.parent, check_geometry=False)
    own = [b.diameter for b in pair_bores(part, pair_geometry(part))]
    assert own[0] < 0.8 * want[0]  # the part-load case's own seat would be another blank
    for c in ctxs:
        assert [c.inp.pinion.bore_diameter, c.inp.gear.bore_diameter] == pytest.approx(want, rel=1e-12)
    rec = evaluate_design(task)
    assert rec["status"] == "ok", rec["reason"]
    given = {"pinion.bore_diameter_mm": want[0] * 1e3, "gear.bore_diameter_mm": want[1] * 1e3}
    table = copy.deepcopy(raw)
    for k, v in given.items():
        table = set_key(table, k, v)
    st_given = Study.from_dict(table, seed_path.parent)
    alone = _alone(st_given, st_given.task_at(st_given.space.from_unit([0.5, 0.5]), 0, "t"), 0)
    assert alone["status"] == "ok", alone["reason"]
    for o in LTCA_OUTPUTS:
        assert rec[f"part.{o}"] == pytest.approx(alone[o], rel=1e-9, abs=1e-12), o
