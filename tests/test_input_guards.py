"""Regression tests of issue 18's cases: every hostile input gives one clear message naming the
input key (exit 2), or a flagged result, never a traceback, silent garbage or a runaway.

Each case runs the CLI in process (``gearopt.cli.main``) on the seed pair with one change."""

from __future__ import annotations

import copy
import json
import os
import tomllib
from pathlib import Path

import pytest

from _tomlw import dumps
from gearopt.cli import main
from gearopt.config import set_key

ROOT = Path(__file__).resolve().parents[1]
SEED = tomllib.loads((ROOT / "data" / "seed_pair.toml").read_text())


def run_cli(tmp_path, changes: dict, cmd: str = "geometry", args=(), raw: str | None = None, capsys=None):
    d = copy.deepcopy(SEED)
    for k, v in changes.items():
        d = set_key(d, k, v)
    p = tmp_path / "in.toml"
    p.write_text(raw if raw is not None else dumps(d))
    rc = main([cmd, str(p), *args])
    out, err = capsys.readouterr()
    return rc, out, err


def assert_rejected(rc, out, err, key, *words):
    assert rc == 2, (rc, err)
    assert out == "", "no stdout on rejection"
    assert "Traceback" not in err and "Warning" not in err, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err  # one message, no RuntimeWarnings before it
    assert key in lines[0], lines[0]
    for w in words:
        assert w in lines[0], lines[0]


GEOMETRY_CASES = {
    # name: (changes, key, words in the message)
    "401-digit integer": ({"pair.normal_module_mm": 10 ** 400}, "pair.normal_module_mm", ("401 digits",)),
    "huge int for int key": ({"pinion.teeth": 10 ** 30}, "pinion.teeth", ("2^53",)),
    "torque 1e308": ({"operating.output_torque_Nm": 1e308}, "operating.output_torque_Nm", ("mill drives",)),
    "torque 5e-324": ({"operating.output_torque_Nm": 5e-324}, "operating.output_torque_Nm", ("subnormal",)),
    "module 5e-324": ({"pair.normal_module_mm": 5e-324}, "pair.normal_module_mm", ("subnormal",)),
    "module 1e-9": ({"pair.normal_module_mm": 1e-9}, "pair.normal_module_mm", (">= 0.05",)),
    "speed subnormal": ({"operating.input_speed_rpm": 5e-324}, "operating.input_speed_rpm", ("subnormal",)),
    "bore subnormal": ({"pinion.bore_diameter_mm": 5e-324}, "pinion.bore_diameter_mm", ("subnormal",)),
    "bearing span subnormal": ({"errors.bearing_span_mm": 5e-324}, "errors.bearing_span_mm", ("subnormal",)),
    "centre distance 155": ({"pair.center_distance_mm": 155.0}, "pair.center_distance_mm", ("εα", "<= 151.6")),
    "friction law magic": ({"study.resolution.friction_law": "magic"}, "study.resolution.friction_law",
                           ("xu_kahraman",)),
    "teeth 1000/1000": ({"pinion.teeth": 1000, "gear.teeth": 1000}, "pinion.teeth", ("Sainsot",)),
    "tip relief length 1e-12": ({"modifications.pinion.tip_relief": {"amount_um": 5.0, "length_mm": 1e-12}},
                                "modifications.pinion.tip_relief.length_mm", ("grinding",)),
    "line load below range": ({"operating.output_torque_Nm": 1e-6, "pinion.teeth": 200, "gear.teeth": 400,
                               "pair.normal_module_mm": 50.0, "pinion.face_width_mm": 2000.0,
                               "gear.face_width_mm": 2000.0}, "operating.output_torque_Nm", ("N/m",)),
    "topography /etc/passwd": ({"modifications.pinion.topography": {"file": "/etc/passwd"}},
                               "modifications.pinion.topography.file", (".csv",)),
    "topography device": ({"modifications.pinion.topography": {"file": "/dev/zero"}},
                          "modifications.pinion.topography.file", (".csv",)),
}


@pytest.mark.parametrize("case", sorted(GEOMETRY_CASES))
def test_geometry_rejections_name_the_key(case, tmp_path, capsys):
    changes, key, words = GEOMETRY_CASES[case]
    # the line-load and 1000-teeth cases only fail in the LTCA (the geometry meshes); 1000 teeth are
    # outside the slice model's body term (Sainsot's fit), not the default FE's
    cmd = "ltca" if case in ("teeth 1000/1000",) else "geometry"
    extra = ["--model", "potential_energy"] if case == "teeth 1000/1000" else []
    rc, out, err = run_cli(tmp_path, changes, cmd, ["--json", *extra], capsys=capsys)
    assert_rejected(rc, out, err, key, *words)


def test_deeply_nested_arrays_and_long_file_names_exit_2(tmp_path, capsys):
    rc, out, err = run_cli(tmp_path, {}, raw="a = " + "[" * 900 + "]" * 900 + "\n", capsys=capsys)
    assert_rejected(rc, out, err, "FILE", "nested")
    rc = main(["geometry", str(tmp_path / ("x" * 300 + ".toml"))])
    out, err = capsys.readouterr()
    assert_rejected(rc, out, err, "FILE")


def test_topography_symlink_to_a_system_file_echoes_no_content(tmp_path, capsys):
    link = tmp_path / "grid.csv"
    os.symlink("/etc/passwd", link)
    rc, out, err = run_cli(tmp_path, {"modifications.pinion.topography": {"file": "grid.csv"}}, capsys=capsys)
    assert_rejected(rc, out, err, "modifications.pinion.topography.file", "header")
    first = Path("/etc/passwd").read_text().splitlines()[0]
    assert first[:8] not in err  # not even the start of the line
    big = tmp_path / "big.csv"
    with big.open("wb") as fh:
        fh.truncate(65 * 2 ** 20)  # sparse: a 65 MiB file
    rc, out, err = run_cli(tmp_path, {"modifications.pinion.topography": {"file": "big.csv"}}, capsys=capsys)
    assert_rejected(rc, out, err, "modifications.pinion.topography.file", "MiB")
    (tmp_path / "folder.csv").mkdir()
    rc, out, err = run_cli(tmp_path, {"modifications.pinion.topography": {"file": "folder.csv"}}, capsys=capsys)
    assert_rejected(rc, out, err, "modifications.pinion.topography.file", "regular file")


def test_ltca_input_problems_are_not_solver_failures(tmp_path, capsys):
    rc, out, err = run_cli(tmp_path, {"pinion.face_width_mm": 1e-6, "gear.face_width_mm": 1e-6}, "ltca",
                           capsys=capsys)
    assert_rejected(rc, out, err, "pinion.face_width_mm")
    # a torque that crushes the flanks is reported on the torque, not on an internal "load"
    rc, out, err = run_cli(tmp_path, {"operating.output_torque_Nm": 5000.0}, "ltca", ["--positions", "11",
                           "--points", "8"], capsys=capsys)
    assert_rejected(rc, out, err, "operating.output_torque_Nm", "normal load")
    assert not err.split(":", 2)[2].lstrip().startswith("load")


def test_ltca_memory_estimate_refuses_before_allocating(tmp_path, capsys, monkeypatch):
    """--positions 11 --points 18000 asked numpy for ~80 GiB: refused with the estimate."""
    monkeypatch.setenv("GEAROPT_MEMORY_LIMIT_GB", "2")
    rc, out, err = run_cli(tmp_path, {}, "ltca", ["--positions", "11", "--points", "18000"], capsys=capsys)
    assert_rejected(rc, out, err, "--points", "GiB", "GEAROPT_MEMORY_LIMIT_GB")


def test_memory_limit_from_the_environment(monkeypatch):
    from gearopt.errors import InputError
    from gearopt.guards import GIB, available_memory, check_memory, memory_limit

    monkeypatch.delenv("GEAROPT_MEMORY_LIMIT_GB", raising=False)
    monkeypatch.setenv("GEAROPT_MEMORY_FRACTION", "0.25")
    assert memory_limit() == pytest.approx(0.25 * available_memory(), rel=0.05)
    monkeypatch.setenv("GEAROPT_MEMORY_LIMIT_GB", "1.5")
    assert memory_limit() == 1.5 * GIB
    check_memory(1.4 * GIB, "x", "k", 1, "less")
    with pytest.raises(InputError) as exc:
        check_memory(1.6 * GIB, "the thing", "study.resolution.n_points", 99, "fewer points")
    assert exc.value.key == "study.resolution.n_points" and "1.6 GiB" in str(exc.value)
    monkeypatch.setenv("GEAROPT_MEMORY_LIMIT_GB", "lots")
    with pytest.raises(InputError):
        memory_limit()


DYNAMICS_CASES = {
    "mass subnormal": ({"dynamics.pinion.mass_kg": 5e-324}, "dynamics.pinion.mass_kg"),
    "inertia subnormal": ({"dynamics.gear.inertia_kgm2": 5e-324}, "dynamics.gear.inertia_kgm2"),
    "support stiffness subnormal": ({"dynamics.pinion.support_stiffness_y_N_per_m": 5e-324},
                                    "dynamics.pinion.support_stiffness_y_N_per_m"),
    "speed 1e-9": ({"operating.input_speed_rpm": 1e-9}, "operating.input_speed_rpm"),
    "speed 0.001 (hung for > 300 s)": ({"operating.input_speed_rpm": 0.001}, "operating.input_speed_rpm"),
}


@pytest.mark.parametrize("case", sorted(DYNAMICS_CASES))
def test_dynamics_rejections(case, tmp_path, capsys):
    changes, key = DYNAMICS_CASES[case]
    rc, out, err = run_cli(tmp_path, changes, "dynamics", capsys=capsys)
    assert_rejected(rc, out, err, key)


def test_quasi_static_speed_is_refused_for_the_dynamics_with_the_speed_it_needs(tmp_path, capsys):
    """0.3 rpm passes the input bound (>= 0.01 rpm, any command) but the mesh frequency is below
    1e-4 of the highest natural frequency: the dynamics refuse it on the speed key, quickly."""
    import time

    t0 = time.monotonic()
    rc, out, err = run_cli(tmp_path, {"operating.input_speed_rpm": 0.3}, "dynamics", capsys=capsys)
    assert_rejected(rc, out, err, "operating.input_speed_rpm", "quasi-static", "rpm for the dynamics")
    assert time.monotonic() - t0 < 60


def test_transient_span_cap_refuses_a_runaway_integration(seed_input):
    from gearopt.dynamics.model import build_model
    from gearopt.dynamics.periodic import transient_guess
    from gearopt.errors import SolverError
    from gearopt.geometry import operating_point, pair_geometry
    from gearopt.ltca import mesh_cycle

    inp = seed_input
    geom = pair_geometry(inp)
    op = operating_point(inp, geom, input_speed=0.001 * 3.141592653589793 / 30)
    ex = mesh_cycle(inp, geom, op, n_positions=11, n_points=6).excitation()
    model = build_model(inp, geom, op, ex)
    with pytest.raises(SolverError) as exc:
        transient_guess(model, model.static_state(), n_periods=30)
    assert "cycles of the highest natural frequency" in str(exc.value)


def test_wall_time_budget():
    from gearopt.errors import SolverError
    from gearopt.guards import Budget

    b = Budget("solver", "a loop", 0.0)
    with pytest.raises(SolverError) as exc:
        b.check()
    assert "wall-time budget" in str(exc.value)
    Budget("solver", "a loop", 100.0).check()


def test_implausible_load_path_is_flagged_in_text_and_json(tmp_path, capsys):
    """Torsional restraints of 1e9 N·m/rad take the torque: Kv = 1.5e-5, the mesh carries almost
    nothing. The numbers are right for that model, but they come with warnings."""
    ch = {"dynamics.pinion.torsional_stiffness_Nm_per_rad": 1e9, "dynamics.gear.torsional_stiffness_Nm_per_rad": 1e9}
    rc, out, err = run_cli(tmp_path, ch, "dynamics", ["--json"], capsys=capsys)
    assert rc == 0, err
    rep = json.loads(out)
    assert rep["dynamic_factor"] < 0.5
    assert any("load path bypasses the mesh" in w for w in rep["warnings"])
    assert any("dynamic factor" in w for w in rep["warnings"])
    rc, out, err = run_cli(tmp_path, ch, "dynamics", capsys=capsys)
    assert rc == 0 and "warnings (the result may not be meaningful)" in out and "bypasses the mesh" in out


def test_seed_dynamics_has_no_warnings(tmp_path, capsys):
    rc, out, err = run_cli(tmp_path, {}, "dynamics", ["--json"], capsys=capsys)
    assert rc == 0 and json.loads(out)["warnings"] == []


def test_response_warnings_on_an_unstable_orbit():
    """The Floquet criterion (|μ| > 1: unstable) as the warning reads it."""
    import numpy as np

    from gearopt.dynamics.plausibility import response_warnings

    class R:
        static_load = 10.0
        mesh_force = np.array([9.0, 11.0])
        dynamic_factor = 1.1
        info = {"stable": False, "floquet_max_abs": 1.09}

    w = response_warnings(R())
    assert len(w) == 1 and "unstable" in w[0] and "1.09" in w[0]
    R.info = {"stable": True, "floquet_max_abs": 0.8}
    assert response_warnings(R()) == []


def test_study_stage_tca_as_documented(tmp_path):
    from gearopt.study.evaluate import evaluate_design
    from gearopt.study.runner import Study

    d = set_key(copy.deepcopy(SEED), "study.stages", ["tca"])
    st = Study.from_dict(d, ROOT / "data")
    assert st.settings.stages == ("geometry", "tca")
    rec = evaluate_design(st.baseline_task())
    assert rec["status"] == "ok", rec["reason"]
    # the seed pair is unmodified and aligned: its unloaded TE is flat (independent: perfect involutes)
    assert abs(rec["tca_unloaded_te_peak_to_peak_um"]) < 1e-3


def test_accept_unstable_is_a_study_key_outside_the_default_study_key():
    from gearopt.study.runner import Study

    a = Study.from_dict(copy.deepcopy(SEED), ROOT / "data")
    b = Study.from_dict(set_key(copy.deepcopy(SEED), "study.accept_unstable", False), ROOT / "data")
    c = Study.from_dict(set_key(copy.deepcopy(SEED), "study.accept_unstable", True), ROOT / "data")
    assert a.key == b.key != c.key  # existing stores keep their key
    assert c.settings.accept_unstable is True and not a.settings.accept_unstable


def _dynamics_study(accept: bool):
    from gearopt.study.runner import Study

    d = copy.deepcopy(SEED)
    d["study"] = {"objectives": {"kv": {"output": "dynamic_factor"}},
                  "resolution": {"n_positions": 12, "n_points": 6, "n_intervals": 16, "friction_loop": False}}
    if accept:
        d["study"]["accept_unstable"] = True
    return Study.from_dict(d, ROOT / "data")


def test_study_records_stability_and_fails_unstable_orbits(monkeypatch):
    """`stable` and `floquet_max_abs` are study columns; an orbit whose largest |Floquet
    multiplier| exceeds 1 fails the design (reason given) unless [study] accept_unstable = true.
    The seed's orbit is stable (multiplier < 1, as computed); for the unstable case the solution's
    largest multiplier is patched to 1.09 (the issue's fuzz case), the rest computed as usual."""
    import numpy as np

    from gearopt.dynamics.periodic import PeriodicSolution
    from gearopt.study.evaluate import evaluate_design

    rec = evaluate_design(_dynamics_study(False).baseline_task())
    assert rec["status"] == "ok", rec["reason"]
    assert rec["stable"] is True and 0 < rec["floquet_max_abs"] < 1
    assert rec["dynamics_warnings"] == ""
    monkeypatch.setattr(PeriodicSolution, "floquet_max_abs", property(lambda self: 1.09))
    monkeypatch.setattr(PeriodicSolution, "stable", property(lambda self: False))
    rec = evaluate_design(_dynamics_study(False).baseline_task())
    assert rec["status"] == "failed" and rec["failed_stage"] == "dynamics"
    assert "unstable periodic orbit" in rec["reason"] and "1.09" in rec["reason"] and "accept_unstable" in rec["reason"]
    rec = evaluate_design(_dynamics_study(True).baseline_task())
    assert rec["status"] == "ok" and rec["stable"] is False and rec["floquet_max_abs"] == 1.09
    assert "unstable" in rec["dynamics_warnings"]
    assert np.isfinite(rec["dynamic_factor"])


def test_report_lists_dynamics_warnings():
    """The report's validity section (gearopt.report.sections) counts the dynamics stage's flags."""
    import pandas as pd

    from gearopt.report.sections import warning_table

    df = pd.DataFrame({"status": ["ok", "ok", "failed"],
                       "dynamics_warnings": ["the dynamic factor Kv = 0.1 < 0.5: x", "", "ignored"]})
    t = warning_table(df)
    assert t["designs"].sum() == 2 and t["ok_designs"].sum() == 1
    assert any("dynamic factor" in e for e in t["example"])


def test_collocation_memory_estimate(monkeypatch):
    from gearopt.errors import InputError
    from gearopt.dynamics.guards import check_collocation_memory

    monkeypatch.setenv("GEAROPT_MEMORY_LIMIT_GB", "0.05")
    check_collocation_memory(16, 24, 3)  # the study default: ~2 MB
    with pytest.raises(InputError) as exc:
        check_collocation_memory(16, 2000, 9)  # the largest the [study.resolution] bounds allow: ~3 GB
    assert "n_intervals" in exc.value.key and "GiB" in str(exc.value)


def test_ltca_refuses_a_grid_too_coarse_for_the_path_of_contact(tmp_path, capsys):
    """mn = 0.0513 mm on a 20 mm face: a point's segment (20/6 mm · tan βb ≈ 0.9 mm of roll) is
    longer than the path of contact (0.26 mm), no point lies mostly in the zone of action, and the
    LTCA reported a contact pressure of 0 MPa. Now refused on --points with the count needed."""
    rc, out, err = run_cli(tmp_path, {"pair.normal_module_mm": 0.0513}, "ltca",
                           ["--json", "--positions", "11", "--points", "6"], capsys=capsys)
    assert_rejected(rc, out, err, "--points", "points per contact line")


def test_sweep_refuses_a_quasi_static_start_speed(tmp_path, capsys):
    """Bearings of 1e13 N/m put the highest natural frequency far up: at 1 rpm (the sweep's floor)
    the mesh frequency is below 1e-4 of it."""
    stiff = {f"dynamics.{g}.support_stiffness_{a}_N_per_m": 1e13 for g in ("pinion", "gear") for a in "xyz"}
    rc, out, err = run_cli(tmp_path, stiff, "sweep", ["--speeds", "1:100:3"], capsys=capsys)
    assert_rejected(rc, out, err, "--speeds", "quasi-static")


def test_time_limits_nest_without_extending_the_outer_one():
    import time

    from gearopt.guards import time_limit

    class Outer(BaseException):
        pass

    class Inner(Exception):
        pass

    def spin(s):
        t0 = time.monotonic()
        while time.monotonic() - t0 < s:
            pass

    t0 = time.monotonic()
    with pytest.raises(Outer):
        with time_limit(0.3, Outer):
            with time_limit(10.0, Inner):  # longer than the outer: the outer stays in charge
                spin(3)
    assert time.monotonic() - t0 < 2
    with pytest.raises(Outer):
        with time_limit(0.6, Outer):
            with pytest.raises(Inner):
                with time_limit(0.1, Inner):
                    spin(3)
            spin(3)  # the outer resumes with its remaining time
    assert time.monotonic() - t0 < 4


def test_negative_stiffness_series_names_the_flank_deviations(tmp_path, capsys):
    """A misalignment of 412 µm (long fuzz run, seed 182) made the LTCA's k(t) so abrupt that its
    interpolating Fourier series dipped below zero; that was reported on 'excitation.stiffness'.
    Since the face coupling of a tooth runs over the whole face (no tip cut, issue 12: the short
    contact lines at the tooth corners are stiffer, as in the FE) k(t) is smoother and the series
    stays positive at 412 µm; it dips from ~500 µm (600 µm here)."""
    import shutil

    base = tomllib.loads((ROOT / "data" / "seed_pair_modified.toml").read_text())
    shutil.copy(ROOT / "data" / "topography_pinion_twist.csv", tmp_path)
    d = set_key(base, "errors.misalignment_in_plane_um", 600.0)
    p = tmp_path / "in.toml"
    p.write_text(dumps(d))
    rc = main(["dynamics", str(p)])
    out, err = capsys.readouterr()
    assert_rejected(rc, out, err, "errors.misalignment_in_plane_um", "k(t)")  # the keys the file sets (issue 29)


def test_ltca_with_an_extreme_misalignment_solves(seed_input):
    """Misalignments of 190..1000 µm gave exit 3 "non-positive deflection" (long fuzz run): the
    unloaded TE was taken over the in-mesh points while the first contact was a partial boundary
    segment 81 µm lower. Now e <= min separation of the potential contacts, δ − e > 0, and the
    whole load sits at one face end (KHβ = n_points, as a rigid misaligned line contact must)."""
    import numpy as np

    from gearopt.config import parse_input
    from gearopt.geometry import operating_point, pair_geometry
    from gearopt.ltca import mesh_cycle

    inp = parse_input(set_key(copy.deepcopy(SEED), "errors.misalignment_in_plane_um", 1000.0), ROOT / "data")
    g = pair_geometry(inp)
    r = mesh_cycle(inp, g, operating_point(inp, g), n_positions=11, n_points=6)
    assert np.all(r.mesh_stiffness > 0) and np.all(r.loaded_te > r.unloaded_te)
    assert r.face_load_factor == pytest.approx(6.0, rel=1e-6)


def test_highest_natural_frequency_is_one_modal_analysis_per_model(monkeypatch):
    """The regime and transient guards share one modal analysis of a (frozen) model; a model made
    with ``replace``/``at_speed`` starts afresh."""
    from gearopt.commands.dynamics import prepare_case
    from gearopt.config import load_input
    from gearopt.dynamics import linear
    from gearopt.dynamics.guards import highest_natural_frequency

    model = prepare_case(load_input(ROOT / "data" / "seed_pair.toml"))["model"]
    other = model.at_speed(0.5 * float(model.input_speed))
    expected = float(linear.modes(model).frequencies.max())
    assert highest_natural_frequency(model) == pytest.approx(expected, rel=1e-12)
    calls = []
    real = linear.natural_frequencies  # the guards take the eigenvalues only
    monkeypatch.setattr(linear, "natural_frequencies", lambda *a, **k: calls.append(1) or real(*a, **k))
    assert highest_natural_frequency(model) == pytest.approx(expected, rel=1e-12) and not calls
    assert highest_natural_frequency(other) == pytest.approx(expected, rel=1e-12) and calls == [1]
