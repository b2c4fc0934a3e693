"""Regression tests of issue 29's cases (an independent fuzz of 2,923 cases): every one gives one
clear message naming an input key or option (exit 2), a flagged result, or a solver failure
(exit 3) — never a traceback, an exception's class name, garbage at exit 0 or a runaway.

Each case runs the CLI in process (``gearopt.cli.main``) on the seed pair with one change; the
store, signal and CLI-option cases are in tests/test_store_round2.py."""

from __future__ import annotations

import copy
import json
import re
import tomllib
import zipfile
from pathlib import Path

import pytest

from _tomlw import dumps
from gearopt.cli import main
from gearopt.config import set_key
from gearopt.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
SEED_TEXT = (ROOT / "data" / "seed_pair.toml").read_text()
SEED = tomllib.loads(SEED_TEXT)
TOPOGRAPHY = ROOT / "data" / "topography_pinion_twist.csv"
REXS = ROOT / "tests" / "data" / "rexs"
#: Python's exception class names a user must never see in a message
EXCEPTION_NAMES = re.compile(r"\b(\w+Error|\w+Exception|KeyboardInterrupt|Traceback)\b")


def write(tmp_path, changes: dict | None = None, raw: str | None = None, name: str = "in.toml") -> Path:
    d = copy.deepcopy(SEED)
    for k, v in (changes or {}).items():
        d = set_key(d, k, v)
    p = tmp_path / name
    p.write_text(raw if raw is not None else dumps(d))
    return p


def cli(capsys, *argv):
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


def assert_rejected(rc, out, err, key, *words, code=2):
    assert rc == code, (rc, err)
    assert out == "", "no stdout on rejection"
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert not EXCEPTION_NAMES.search(lines[0]), lines[0]
    assert key in lines[0], lines[0]
    for w in words:
        assert w in lines[0], lines[0]


# ------------------------------------------------------------------ huge integers, deep nesting


@pytest.mark.parametrize("n", [5000, 200_000])
def test_integer_of_5000_digits_in_toml_is_refused_before_tomllib(tmp_path, capsys, n):
    """(200,000 digits: the scan is linear; a plain regex search took minutes, long fuzz run)"""
    p = write(tmp_path, raw=SEED_TEXT + "\n[study]\nseed = " + "9" * n + "\n")
    assert_rejected(*cli(capsys, "geometry", p), "FILE", f"{n} digits", "line")


@pytest.mark.parametrize("n", [20_000, 200_000])
def test_20000_deep_toml_header_is_refused_before_tomllib(tmp_path, capsys, n):
    p = write(tmp_path, raw="[" + ".".join(["a"] * n) + "]\n")
    assert_rejected(*cli(capsys, "geometry", p), "FILE", "dotted parts")


def test_deep_toml_arrays_are_refused_before_tomllib(tmp_path, capsys):
    p = write(tmp_path, raw=SEED_TEXT + "\nx = " + "[" * 20000 + "]" * 20000 + "\n")
    assert_rejected(*cli(capsys, "geometry", p), "FILE", "64 deep")


def test_digits_and_brackets_inside_strings_and_comments_are_no_reason(tmp_path, capsys):
    text = SEED_TEXT.replace('name = "', 'name = "' + "[" * 100 + "7" * 5000) + "# " + "{" * 100 + "\n"
    rc, out, err = cli(capsys, "geometry", write(tmp_path, raw=text), "--json")
    assert rc == 0, err


def _rexsj_text() -> str:
    return (REXS / "FVA-Industriegetriebe_2stufig_1-4.rexsj").read_text(encoding="utf-8-sig")


def test_integer_of_5000_digits_in_rexs_json_is_refused(tmp_path, capsys):
    p = tmp_path / "m.rexsj"
    p.write_text(_rexsj_text().replace('"id"', '"x": ' + "9" * 5000 + ', "id"', 1))
    assert_rejected(*cli(capsys, "rexs", "list", p), "FILE", "5000 digits")


def test_200000_deep_rexs_json_arrays_are_refused(tmp_path, capsys):
    t = _rexsj_text().rstrip()
    p = tmp_path / "m.rexsj"
    p.write_text(t[:-1] + ', "x": ' + "[" * 200000 + "]" * 200000 + "}")
    assert_rejected(*cli(capsys, "rexs", "list", p), "FILE", "64 deep")


def test_deep_rexs_xml_is_refused(tmp_path, capsys):
    t = (REXS / "FVA_worm_stage_1-4.rexs").read_text(encoding="utf-8-sig")
    i = t.rindex("</model>")
    p = tmp_path / "m.rexs"
    p.write_text(t[:i] + "<x>" * 100000 + "</x>" * 100000 + t[i:])
    assert_rejected(*cli(capsys, "rexs", "list", p), "FILE", "64 deep")


# ------------------------------------------------------------------ archives and file sizes


def test_rexsz_bomb_is_refused_while_it_unpacks(tmp_path, capsys, monkeypatch):
    import gearopt.rexs.reader as reader

    monkeypatch.setattr(reader, "MAX_REXS_BYTES", 2 ** 20)  # a 1 MiB bound stands for 64 MiB
    model = (REXS / "FVA_worm_stage_1-4.rexs").read_bytes()
    i = model.rindex(b"</model>")
    p = tmp_path / "bomb.rexsz"
    with zipfile.ZipFile(p, "w", zipfile.ZIP_DEFLATED) as z:  # a valid model with a 3 MiB comment
        z.writestr("m.rexs", model[:i] + b"<!--" + b" " * (3 * 2 ** 20) + b"-->" + model[i:])
    assert p.stat().st_size < 100_000
    assert_rejected(*cli(capsys, "rexs", "list", p), "FILE", "unpacks to more than")


def test_rexs_file_larger_than_the_bound_is_not_read(tmp_path, capsys):
    from gearopt.rexs.reader import MAX_REXS_BYTES

    p = tmp_path / "sparse.rexs"
    with p.open("wb") as fh:  # sparse: costs no disk, and must cost no memory either
        fh.write(b'<model version="1.4"><components/>')
        fh.truncate(MAX_REXS_BYTES + 1)
    assert_rejected(*cli(capsys, "rexs", "list", p), "FILE", "at most 64 MiB")


def test_rexsz_with_too_many_members_is_refused(tmp_path, capsys, monkeypatch):
    import gearopt.rexs.reader as reader

    monkeypatch.setattr(reader, "MAX_ZIP_MEMBERS", 20)
    p = tmp_path / "many.rexsz"
    with zipfile.ZipFile(p, "w") as z:
        z.write(REXS / "FVA_worm_stage_1-4.rexs", "m.rexs")
        for i in range(30):
            z.writestr(f"a{i}.txt", b"x")
    assert_rejected(*cli(capsys, "rexs", "list", p), "FILE", "at most 20 members")


def test_duplicate_rexs_component_ids_are_refused_with_their_id(tmp_path, capsys):
    d = json.loads(_rexsj_text())
    comps = d["model"]["components"]
    comps.append(dict(comps[3]))
    p = tmp_path / "dup.rexsj"
    p.write_text(json.dumps(d))
    assert_rejected(*cli(capsys, "rexs", "list", p), "component id", f"= {comps[3]['id']}", "unique")


def test_duplicate_rexs_xml_component_ids_are_refused(tmp_path):
    from gearopt.rexs import read_model

    t = (REXS / "FVA_worm_stage_1-4.rexs").read_text(encoding="utf-8-sig")
    m = re.search(r'<component id="(\d+)"[\s\S]*?</component>', t)
    p = tmp_path / "dup.rexs"
    p.write_text(t[:m.end()] + m.group() + t[m.end():])
    with pytest.raises(InputError, match=f"two components have the id {m.group(1)}"):
        read_model(p)


# ------------------------------------------------------------------ topography files


def _topography_toml(tmp_path, file: str) -> Path:
    return write(tmp_path, raw=SEED_TEXT + f'\n[modifications.pinion.topography]\nfile = "{file}"\n')


def _grid(deviation_um) -> str:
    lines = TOPOGRAPHY.read_text().splitlines()
    i = next(j for j, ln in enumerate(lines) if ln.startswith("roll_mm"))
    rows = [ln.rsplit(",", 1)[0] + f",{deviation_um}" for ln in lines[i + 1:] if ln.strip()]
    return "\n".join(lines[:i + 1] + rows) + "\n"


def test_nul_byte_in_a_topography_file_name_names_the_key(tmp_path, capsys):
    p = _topography_toml(tmp_path, "a\\u0000b.csv")
    assert_rejected(*cli(capsys, "geometry", p), "modifications.pinion.topography.file", "NUL")


def test_latin1_topography_csv_says_utf8_without_the_exception_name(tmp_path, capsys):
    (tmp_path / "t.csv").write_bytes(("# caf\xe9\n" + TOPOGRAPHY.read_text()).encode("latin-1"))
    assert_rejected(*cli(capsys, "geometry", _topography_toml(tmp_path, "t.csv")),
                    "modifications.pinion.topography.file", "not UTF-8", "0xe9")


@pytest.mark.parametrize("amount", ["5000", "1e300"])
def test_topography_amounts_are_bounded_like_the_other_modifications(tmp_path, capsys, amount):
    (tmp_path / "t.csv").write_text(_grid(amount))
    for cmd in ("geometry", "ltca", "rating"):
        assert_rejected(*cli(capsys, cmd, _topography_toml(tmp_path, "t.csv")),
                        "modifications.pinion.topography.file", "<= 200 µm (0.1 × normal_module_mm)")


# ------------------------------------------------------------------ bounds on what a result depends on


@pytest.mark.parametrize("key,value,words", [
    ("rating.application_factor", 1e-300, (">= 1",)),
    ("rating.minimum_safety_contact", 1e-9, (">= 0.5",)),
    ("rating.minimum_safety_root", 1e-9, (">= 0.5",)),
    ("rating.kinematic_viscosity_40C_mm2_s", 1e-300, (">= 2", "VG 2")),
    ("dynamics.pinion.torsional_stiffness_Nm_per_rad", 1e-300, ("0 (no restraint)",)),
])
def test_factors_that_divide_have_lower_bounds(tmp_path, capsys, key, value, words):
    assert_rejected(*cli(capsys, "rating", write(tmp_path, {key: value})), key, *words)


def test_friction_law_overflow_is_refused_naming_the_lubricant(tmp_path, capsys):
    p = write(tmp_path, {"lubricant.dynamic_viscosity_mPas": 0.1, "lubricant.composite_roughness_um": 100})
    for extra in (["--json"], []):
        rc, out, err = cli(capsys, "friction", p, *extra)
        assert_rejected(rc, out, err, "lubricant.dynamic_viscosity_mPas / lubricant.composite_roughness_um",
                        "finite μ")
        assert "inf" not in out


def test_friction_law_beyond_its_physical_bound_is_clipped_with_a_warning(tmp_path, capsys):
    from gearopt.friction.laws import reset_range_warnings

    reset_range_warnings()
    p = write(tmp_path, {"lubricant.dynamic_viscosity_mPas": 1e5, "lubricant.composite_roughness_um": 0})
    rc, out, err = cli(capsys, "friction", p, "--json")
    assert rc == 0, err
    rep = json.loads(out)
    mu = [v for k, v in rep.items() if "friction_coefficient" in k and isinstance(v, float)]
    assert mu and max(mu) <= 0.3 + 1e-12, rep.keys()
    # μ's peak depends on the LTCA's pressures (2.17 on the slice model, 2.19 on the default FE)
    assert "clipped to 0.3" in err and re.search(r"μ up to 2\.\d\d ", err), err


def test_nonfinite_json_output_is_a_solver_failure_naming_the_output(capsys):
    from gearopt.cli import to_json
    from gearopt.errors import SolverError

    with pytest.raises(SolverError, match=r"the output a\.b\[1\]"):
        to_json({"a": {"b": [1.0, float("inf")]}})


# ------------------------------------------------------------------ one input, one kind of failure


def test_a_misalignment_of_1000_um_is_named_on_its_key_in_rating_and_dynamics(tmp_path, capsys):
    """rating named the internal 'excitation.stiffness = -737672.755 N/m' and dynamics
    'modifications / errors = the flank deviations of this file' (issue 29)."""
    p = write(tmp_path, {"errors.misalignment_in_plane_um": 1000.0, "rating.load_factors": "ltca"})
    for cmd in ("rating", "dynamics"):
        rc, out, err = cli(capsys, cmd, p)
        assert_rejected(rc, out, err, "errors.misalignment_in_plane_um = 1000.0", "k(t)")
        assert "excitation" not in err.split(":")[2]


def test_a_speed_of_001_rpm_fails_the_same_way_in_rating_and_dynamics(tmp_path, capsys):
    """0.01 rpm: rating exited 3 (a transient too long) where dynamics exited 2 (issue 29)."""
    p = write(tmp_path, {"operating.input_speed_rpm": 0.01, "rating.load_factors": "ltca"})
    for cmd in ("rating", "dynamics"):
        assert_rejected(*cli(capsys, cmd, p), "operating.input_speed_rpm = 0.01 rpm", "quasi-static")


def test_an_os_error_no_check_caught_is_told_in_words(capsys, monkeypatch):
    import gearopt.commands.geometry as geo

    def boom(args):
        raise PermissionError(13, "Permission denied", "/some/file")

    monkeypatch.setattr(geo, "run", boom)
    rc, out, err = cli(capsys, "geometry", ROOT / "data" / "seed_pair.toml")
    assert_rejected(rc, out, err, "FILE", "Permission denied", "/some/file")
