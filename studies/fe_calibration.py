"""The default (slice) model against the 3-D FE referee (gearopt.fe) on three helical pairs,
before and after the body coupling of issue 12 (gearopt.ltca.body_coupling), and a scan of the
slice model's face-coupling length λ.

Pairs: the seed pair (data/seed_pair.toml, its own torque); mn 4, 23/67, β 12°, b 40; and
mn 8, 17/103, β 15.8°, b 100 (the size of the ISO/TR 6336-30 example; profile shifts 0 here,
not the example's), both at a line load of about 300 N/mm. Figures per model: mean k, k p-p,
k harmonics 1–3 (N/µm), loaded TE p-p (µm), and KHβ with an in-plane misalignment equal to the
mean loaded approach of the aligned FE run (a misalignment of the size of the deflections).

Printed:
1. the neighbour coupling: per gear, the FE's mean response of the teeth ±1 to a load spread over
   the loaded tooth's flank grid [m/N] against the rule of gearopt.ltca.body_coupling (rigid
   twist + local + plate);
2. the table: FE; "before" (``[ltca] body_coupling = false`` with the face coupling cut where a
   contact line leaves a tooth over its tip: the model before issue 12); "d1, cut" (the body
   coupling of the last session, main bfc8ee2: every pair of teeth coupled with the nearest
   neighbours' value, the tip cut kept); "after" (the default: the cross term by tooth distance,
   no tip cut); "after, FE sector" (the default with the teeth further apart than the FE sector's
   neighbours (n_side) uncoupled, as the referee is: a diagnostic of the model's parts, not the
   acceptance); and the default with λ/mn of the scan;
3. the differences to the FE (slice − FE, % of the FE) before and after, and the λ/mn that
   minimises the squared relative difference of KHβ (the figure λ acts on: the face coupling)
   over the ``--fit`` pairs, with its differences on the others (the pairs it was not fitted to).

``--body-2d`` prints instead the in-plane rule against the plane-strain 2-D FE referee
(gearopt.fe.tooth2d.fe_neighbour_compliance; spur, the rule's fit and check sets; ~1 min).

    .venv/bin/python studies/fe_calibration.py [--cache-dir DIR] [--points 20] [--positions 24]
        [--pairs seed A B] [--fit A] [--lambdas 1.5 2 2.35 3] [--body-2d]

The FE influence of a pair is built on first use (one gear ~30–300 s cold under load) and cached
in ``DIR/fe-influence`` (default: $GEAROPT_CACHE_DIR, else ~/.cache/gearopt); a re-run on a warm
cache takes ~1 min.
"""

from __future__ import annotations

import argparse
import copy
import os
import sys
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

PAIR_A = """name = "mn 4, 23/67, beta 12 deg, b 40"
[pair]
normal_module_mm = 4.0
normal_pressure_angle_deg = 20.0
helix_angle_deg = 12.0
[pinion]
teeth = 23
face_width_mm = 40.0
hand = "right"
[gear]
teeth = 67
face_width_mm = 40.0
hand = "left"
[operating]
input_speed_rpm = 1500.0
input_torque_Nm = 564.0
"""
PAIR_B = Path(__file__).resolve().parents[1] / "data" / "pair_mn8_17_103.toml"  # the ISO/TR 6336-30 size
LAMBDAS = (1.5, 2.0, 2.25, 2.5, 3.0)  # λ/mn of the scan (the default rule, the working depth 2ha*·mn: 2.0 on all three;
# the rule before, the tooth depth: 2.35 seed, 2.25 A and B)
COLUMNS = ("mean_k", "k_pp", "k_h1", "k_h2", "k_h3", "te_pp", "khb")


def pairs():
    import tomllib

    return {"seed": tomllib.loads((ROOT / "data" / "seed_pair.toml").read_text()),
            "A": tomllib.loads(PAIR_A), "B": tomllib.loads(PAIR_B.read_text())}


def figures(r, r_mis):
    h = r.mesh_stiffness_harmonics((1, 2, 3)) * 1e-6
    return {"mean_k": r.mean_mesh_stiffness * 1e-6, "k_pp": r.mesh_stiffness_peak_to_peak * 1e-6,
            "k_h1": h[0], "k_h2": h[1], "k_h3": h[2], "te_pp": r.loaded_te_peak_to_peak * 1e6,
            "khb": r_mis.face_load_factor}


def fe_arguments(ap) -> None:
    """The arguments every FE comparison study takes: the cache folder and the LTCA resolution."""
    ap.add_argument("--cache-dir", help="FE cache folder (its fe-influence sub-folder holds the entries; "
                    "default $GEAROPT_CACHE_DIR, else ~/.cache/gearopt)")
    ap.add_argument("--points", type=int, default=20)
    ap.add_argument("--positions", type=int, default=24)


def fe_setup(args) -> dict:
    """Apply :func:`fe_arguments`' values (the cache folder through $GEAROPT_CACHE_DIR; the FE
    slice model's range warning silenced: the comparison is
    the study's output) and return mesh_cycle's resolution keywords."""
    from gearopt.ltca.flexibility import StiffnessRangeWarning

    if args.cache_dir:
        os.environ["GEAROPT_CACHE_DIR"] = args.cache_dir
    warnings.simplefilter("ignore", StiffnessRangeWarning)
    return dict(n_positions=args.positions, n_points=args.points)


def fe_reference(data, base, kw):
    """The FE referee's runs of the pair ``data`` (a TOML dict; relative paths against ``base``) at
    the resolution ``kw`` (mesh_cycle's n_positions, n_points), on the standard FE mesh (``[ltca]
    fe_mesh = "standard"`` whatever ``data`` says): (inp, geom, op, the aligned FE
    cycle, the input with an in-plane misalignment equal to that cycle's mean loaded TE, the FE's
    :func:`figures` of the two runs). Every comparison with the FE in studies/ uses this pair of runs."""
    from gearopt.config import parse_input
    from gearopt.geometry import operating_point, pair_geometry
    from gearopt.ltca.cycle import mesh_cycle

    data = with_keys(data, ltca={"fe_mesh": "standard"})  # the referee's mesh (the default is the loop's)
    inp = parse_input(data, base)
    g = pair_geometry(inp)
    op = operating_point(inp, g)
    fe = mesh_cycle(inp, g, op, model="fe", **kw)
    inp_m = parse_input(with_keys(data, errors={"misalignment_in_plane_um": fe.mean_loaded_te * 1e6}), base)
    return inp, g, op, fe, inp_m, figures(fe, mesh_cycle(inp_m, g, op, model="fe", **kw))


def with_keys(data, **sections):
    d = copy.deepcopy(data)
    for sec, kv in sections.items():
        d.setdefault(sec, {}).update(kv)
    return d


def variant_cycle(inp, g, op, kw, *, tip_cut=False, body="model", max_distance=None, coupling_length=None):
    """The slice model's LTCA with the older variants of its structure (module docstring, 2):
    ``tip_cut`` (FlexibilityModel.tip_cut), ``body`` "model" (the default body coupling), "d1" (the
    nearest neighbours' cross term for every pair of teeth) or None (independent tooth pairs),
    ``max_distance`` (body_flexibility's). Same QP and separations as the default."""
    from dataclasses import replace

    from gearopt.ltca.qp_dense import compact_dense
    from gearopt.ltca.body_coupling import body_flexibility
    from gearopt.ltca.cycle import prepare_cycle, solve_cycle
    from gearopt.ltca.flexibility import structural_stiffness
    from gearopt.ltca.tridiagonal import spd_tridiagonal_inverse

    prep = prepare_cycle(inp, g, op, model="potential_energy", coupling_length=coupling_length, **kw)
    fm = replace(prep.fm, tip_cut=tip_cut)
    k1, k2 = structural_stiffness(fm, prep.grid)
    blocks = spd_tridiagonal_inverse(*k1) + spd_tridiagonal_inverse(*k2)
    dense = compact = None
    if body is not None:
        bc = prep.fm.body if body == "model" else replace(prep.fm.body, decay=())
        dense = body_flexibility(blocks, prep.grid.pair_offset, bc, max_distance)
        compact = compact_dense(dense, prep.potential)
    return solve_cycle(replace(prep, fm=fm, k1=k1, k2=k2, blocks=blocks, dense=dense, dense_compact=compact))


def neighbour_table(inp, geom, n_points):
    """Rows per gear: FE neighbour response vs the rule's parts [m/N]."""
    from gearopt.fe.ltca_fe import pair_influence
    from gearopt.ltca.body_coupling import IN_PLANE_3D, body_coupling
    from gearopt.ltca.flexibility import tooth_sections

    pi = pair_influence(inp, geom, n_points)
    bc = body_coupling(geom, tooth_sections(geom, (inp.pinion.material, inp.gear.material),
                                            (inp.pinion.bore_diameter, inp.gear.bore_diameter)))
    rows = []
    for i, fi in enumerate((pi.pinion, pi.gear)):
        S = fi.S
        fe = 0.5 * (S[fi.n_side - 1].mean() + S[fi.n_side + 1].mean())
        tw, lo, pl = bc.parts[i]
        rule = IN_PLANE_3D * (tw + lo) + pl
        rows.append({"gear": ("pinion", "gear")[i], "z": int(geom.teeth[i]), "fe_nb": fe, "twist": tw, "local": lo,
                     "plate": pl, "rule": rule, "rule/fe": rule / fe, "fe_self_uniform": S[fi.n_side].mean()})
    return rows


def body_2d(args) -> int:
    """The in-plane rule against the 2-D plane-strain FE (module docstring)."""
    import tomllib

    import pandas as pd

    from gearopt.config import parse_input
    from gearopt.fe.tooth2d import fe_neighbour_compliance
    from gearopt.geometry import pair_geometry
    from gearopt.ltca.body_coupling import inplane_body_coupling
    from gearopt.toothform import tooth_form

    base = tomllib.loads((ROOT / "data" / "seed_pair.toml").read_text())
    E, nu = 206e9, 0.3
    fit = [(17, 0.01, 0.3), (23, 0, 0.3), (48, 0, 0.3), (67, 0, 0.3), (96, 0, 0.3), (103, 0, 0.3)] + \
          [(40, 0, r) for r in (0.2, 0.3, 0.4, 0.5, 0.6, 0.7)]
    check = [(30, 0.3, 0.3), (60, -0.2, 0.3), (96, 0, 0.5), (20, 0.2, 0.5)]
    rows = []
    for which, cases in (("fit", fit), ("check", check)):
        for z, x, rr in cases:
            d = copy.deepcopy(base)
            d["pinion"]["teeth"], d["gear"]["teeth"] = z, 2 * z
            d["pinion"]["profile_shift"] = x
            d["pair"]["helix_angle_deg"] = 0.0
            d["pair"]["tip_clearance_coefficient"] = 0.25
            d["pinion"].pop("hand")
            d["gear"].pop("hand")
            g = pair_geometry(parse_input(d, ROOT))
            f = tooth_form(g, 0)
            roll = np.linspace(g.roll_A, g.roll_E, 5)
            ri = rr * f.root_radius
            o = fe_neighbour_compliance(f, roll, youngs_modulus=E, poisson_ratio=nu, bore_radius=ri, neighbours=3)
            fe = 0.5 * (o[2] + o[4]).mean()
            tw, lo = inplane_body_coupling(z, f.base_radius, f.root_radius, ri, 1.0, 0.0, E, nu)
            rows.append({"set": which, "z": z, "x": x, "ri/rf": rr, "fe_d1_E": fe * E,
                         "fe_d2_E": 0.5 * (o[1] + o[5]).mean() * E, "fe_d3_E": 0.5 * (o[0] + o[6]).mean() * E,
                         "fe_self_E": o[3].mean() * E, "rule_E": (tw + lo) * E, "rule/fe": (tw + lo) / fe})
    df = pd.DataFrame(rows)
    pd.set_option("display.width", 200)
    print("2-D plane strain, per unit face width, × E (mean over 5 roll distances; d = tooth distance)")
    print(df.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    for which in ("fit", "check"):
        e = 100 * (df[df.set == which]["rule/fe"] - 1)
        print(f"{which}: rule − FE {e.min():+.1f} … {e.max():+.1f} %")
    return 0


def main(argv=None) -> int:
    import pandas as pd

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    fe_arguments(ap)
    ap.add_argument("--pairs", nargs="+", default=["seed", "A", "B"], choices=["seed", "A", "B"])
    ap.add_argument("--fit", nargs="+", default=["A"], help="pairs the λ scan is fitted on")
    ap.add_argument("--lambdas", nargs="+", type=float, default=list(LAMBDAS), help="λ/mn of the scan")
    ap.add_argument("--body-2d", action="store_true", help="the in-plane rule vs the 2-D FE referee only")
    args = ap.parse_args(argv)
    kw = fe_setup(args)
    if args.body_2d:
        return body_2d(args)

    from gearopt.config import parse_input
    from gearopt.errors import SolverError
    from gearopt.fe.ltca_fe import pair_influence
    from gearopt.geometry import operating_point, pair_geometry
    from gearopt.ltca.cycle import mesh_cycle
    rows, nb_rows = [], []
    for name in args.pairs:
        data = pairs()[name]
        inp = parse_input(data, ROOT)
        g = pair_geometry(inp)
        op = operating_point(inp, g)
        try:
            fe = mesh_cycle(inp, g, op, model="fe", **kw)
        except SolverError as exc:
            print(f"{name}: FE model failed: {exc}", flush=True)
            continue
        mis = fe.mean_loaded_te * 1e6
        inp_m = parse_input(with_keys(data, errors={"misalignment_in_plane_um": mis}), ROOT)
        rows.append(dict(pair=name, model="fe", lam_mn=np.nan,
                         **figures(fe, mesh_cycle(inp_m, g, op, model="fe", **kw))))
        for row in neighbour_table(inp, g, args.points):
            nb_rows.append(dict(pair=name, **row))
        # before: independent tooth pairs with the tip cut (the model before issue 12); "d1, cut":
        # the body coupling of main bfc8ee2; "after, FE sector": the default truncated as the FE is
        lam_default = 2 * g.addendum_coefficient
        lam_old = 2 * g.addendum_coefficient + g.tip_clearance_coefficient  # the rule before issue 12's fit
        fe_side = pair_influence(inp, g, args.points).pinion.n_side
        for lab, opts in (("before", dict(tip_cut=True, body=None, coupling_length=lam_old * g.normal_module)),
                          ("d1, cut", dict(tip_cut=True, body="d1", coupling_length=lam_old * g.normal_module)),
                          ("after, FE sector", dict(max_distance=fe_side))):
            rows.append(dict(pair=name, model=lab, lam_mn=opts.get("coupling_length", lam_default * g.normal_module)
                             / g.normal_module,
                             **figures(variant_cycle(inp, g, op, kw, **opts), variant_cycle(inp_m, g, op, kw, **opts))))
        for lam in (None,) + tuple(args.lambdas):
            c = None if lam is None else lam * g.normal_module
            r = mesh_cycle(inp, g, op, model="potential_energy", coupling_length=c, **kw)
            rm = mesh_cycle(inp_m, g, op, model="potential_energy", coupling_length=c, **kw)
            rows.append(dict(pair=name, model="after" if lam is None else "after, λ scan",
                             lam_mn=lam_default if lam is None else lam, **figures(r, rm)))
        print(f"{name}: done (misalignment {mis:.4f} µm)", flush=True)
    pd.set_option("display.width", 220)
    fmt = lambda x: f"{x:.4g}"  # noqa: E731
    print("\nneighbour coupling per gear [m/N]: FE (mean response of teeth ±1 to a load spread over the loaded "
          "flank) vs gearopt.ltca.body_coupling (IN_PLANE_3D·(twist + local) + plate)")
    print(pd.DataFrame(nb_rows).to_string(index=False, float_format=fmt))
    df = pd.DataFrame(rows)
    print("\n" + df.to_string(index=False, float_format=fmt))
    fe_t = df[df.model == "fe"].set_index("pair")

    def diff(sel):
        s, f = sel, fe_t.loc[sel.pair]
        return {c: 100 * (s[c] / f[c] - 1) for c in COLUMNS}

    sc = df[df.model == "after, λ scan"]
    cost = {}
    for lam, grp in sc.groupby("lam_mn"):
        gi = grp.set_index("pair")
        fit = [p for p in args.fit if p in gi.index and p in fe_t.index]
        if fit:
            cost[lam] = float(sum((gi.loc[p, "khb"] / fe_t.loc[p, "khb"] - 1) ** 2 for p in fit))
    best = min(cost, key=cost.get) if cost else None
    print("\nslice − FE (% of the FE):")
    for name in fe_t.index:
        for lab, model, lam in (("before", "before", None), ("d1, cut", "d1, cut", None), ("after", "after", None),
                                ("FE sector", "after, FE sector", None), (f"λ={best}mn", "after, λ scan", best)):
            if model == "after, λ scan" and best is None:  # no --fit pair run: no fitted λ to show
                continue
            sel = df[(df.pair == name) & (df.model == model)]
            if lam is not None:
                sel = sel[sel.lam_mn == lam]
            if sel.empty:
                continue
            d = diff(sel.iloc[0])
            print(f"  {name:>5} {lab:>10}: " + "  ".join(f"{c} {d[c]:+6.1f}" for c in COLUMNS))
    if cost:
        print(f"\nλ scan cost (KHβ, squared relative difference, on {args.fit}; TE p-p and mean k hardly move with λ):",
              {k: round(v, 4) for k, v in cost.items()}, "-> best λ/mn =", best,
              "(the default rule: the working depth 2ha*·mn = 2.0 mn on all three pairs; the old rule, the tooth depth "
              "(2ha* + c*)·mn, is 2.35 mn on the seed and 2.25 mn on A and B)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
