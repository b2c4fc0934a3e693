"""Cold start: `gearopt geometry` imports none of the heavy libraries (cvxpy, CasADi, matplotlib,
pandas, scipy), and the pieces that made that possible give the same numbers."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np

SEED = Path(__file__).resolve().parents[1] / "data" / "seed_pair.toml"
HEAVY = ("casadi", "cvxpy", "matplotlib", "pandas", "scipy", "clarabel")

PROBE = """
import io, json, sys, contextlib
from gearopt.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    rc = main(sys.argv[2:] + [sys.argv[1]])
heavy = sorted({m.split(".")[0] for m in sys.modules} & set(%r))
print(json.dumps({"rc": rc, "heavy": heavy}))
""" % (HEAVY,)


def _imports(*args):
    out = subprocess.run([sys.executable, "-c", PROBE, str(SEED), *args], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_gearopt_geometry_imports_no_heavy_library():
    for args in (["geometry"], ["geometry", "--json"]):
        res = _imports(*args)
        assert res["rc"] == 0 and res["heavy"] == [], res


def test_friction_law_names_of_the_cli_are_the_library_s():
    from gearopt.commands.friction import LAW_NAMES
    from gearopt.friction import LAWS

    assert LAW_NAMES == LAWS


def test_inverse_involute_against_brentq():
    """Newton's method (gearopt.geometry) against scipy's brentq on inv α = tan α − α."""
    from scipy.optimize import brentq

    from gearopt.geometry import inverse_involute

    for a in np.r_[np.linspace(0.01, 1.5, 200), 1.569]:
        v = math.tan(a) - a
        ref = brentq(lambda x: math.tan(x) - x - v, 1e-12, math.pi / 2 - 1e-9, xtol=1e-15, rtol=1e-15)
        # tan α − α loses ~(α/v)·1e-16 relative to cancellation at small α; above 0.1 rad (every
        # pressure angle) both methods hit α to rounding
        tol = 1e-13 if a >= 0.1 else 1e-10
        assert abs(inverse_involute(v) - ref) <= tol * ref
        assert abs(inverse_involute(v) - a) <= tol * a
    assert inverse_involute(0.0) == 0.0


def test_gearopt_dynamics_collocation_does_not_import_pandas(tmp_path):
    """The collocation command builds no table: pandas (imported lazily, gearopt._lazy) stays out;
    the modal analysis is numpy's (gearopt.dynamics.linear), so scipy stays out too once the default
    stiffness model's FE influence is in the cache (its first build needs scipy.sparse and scikit-fem:
    the first run below)."""
    import os

    env = dict(os.environ, GEAROPT_CACHE_DIR=str(tmp_path))
    for run in range(2):
        out = subprocess.run([sys.executable, "-c", PROBE, str(SEED), "dynamics", "--json"], capture_output=True,
                             text=True, timeout=300, env=env)
        assert out.returncode == 0, out.stderr
        res = json.loads(out.stdout.strip().splitlines()[-1])
        assert res["rc"] == 0 and "casadi" in res["heavy"], res
        assert "pandas" not in res["heavy"], res
        assert ("scipy" in res["heavy"]) == (run == 0), res  # the FE build, then the cache


def test_lazy_module_imports_on_first_use():
    code = ("import sys; from gearopt._lazy import LazyModule; m = LazyModule('json'); "
            "sys.modules.pop('json', None); a = 'json' in sys.modules; d = m.dumps([1]); "
            "print(a, 'json' in sys.modules, d)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.stdout.split() == ["False", "True", "[1]"], out.stderr
