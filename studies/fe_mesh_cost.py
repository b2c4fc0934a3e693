"""What coarser FE meshes cost in accuracy and save in build time, measured on the LTCA figures.

For each pair (default: the seed pair and the β 25° hold-out E) and each mesh variant (a set of
:class:`gearopt.fe.mesh3d.MeshSpec` fields changed from the default; ``--variants NAME:K=V,K=V``),
both gears' FE influence is built (or read from the cache: the entry keeps its build's timings)
and the FE-LTCA's figures of :func:`fe_calibration.fe_reference` are computed — mean k, k p-p and
its first harmonic, loaded TE p-p (aligned), KHβ under an in-plane misalignment equal to the
mean loaded TE — at the LTCA resolution of ``gearopt ltca`` (24 positions × 40 face points).
Printed per pair and variant: the DOFs and the CPU seconds of each gear's build (assembly,
ordering, factorisation, solves, total; from the build, so a cached entry shows the CPU of the
process that built it — with ``--cache-dir`` a fresh folder measures them in this run), and the
change of every figure from the default mesh [%].

    .venv/bin/python studies/fe_mesh_cost.py [--pairs seed E] [--variants NAME:K=V,...]
        [--cache-dir DIR] [--points 40] [--positions 24]
"""

from __future__ import annotations

import argparse
import os
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "studies"))

PAIRS = {"seed": ROOT / "data" / "seed_pair.toml", "D": ROOT / "studies" / "holdout_pairs" / "D.toml",
         "E": ROOT / "studies" / "holdout_pairs" / "E.toml"}
VARIANTS = ["default:", "face7:n_face=7", "face6:n_face=6", "body4:n_body=4", "across2:n_across=2",
            "s20:serendipity=True", "s20face7:serendipity=True,n_face=7"]
FIGURES = ("mean_k", "k_pp", "k_h1", "te_pp", "khb")


def parse_variant(text: str):
    from gearopt.fe.mesh3d import MeshSpec

    name, _, rest = text.partition(":")
    kv = {}
    for item in filter(None, rest.split(",")):
        k, v = item.split("=", 1)
        t = type(getattr(MeshSpec(), k))
        kv[k] = (v.lower() in ("1", "true", "yes")) if t is bool else t(v)
    return name, kv


def run_variant(data, base, kw, over: dict):
    """The FE figures and both gears' build timings of the pair with the MeshSpec fields ``over``."""
    from fe_calibration import fe_reference

    import gearopt.ltca.fe_flexibility as fef
    from gearopt.fe.mesh3d import MeshSpec

    def spec_factory(**k):  # stands in for the class in fe_structural (plain MeshSpec instances)
        return MeshSpec(**{**over, **k})

    def preset(name, n_side=2, overlap_ratio=0.0, refinement=1.0):  # the variant for the referee's "standard"
        return MeshSpec(**{**over, "n_side": n_side})

    spec_factory.n_side = MeshSpec.n_side
    spec_factory.preset = preset
    fef.MeshSpec = spec_factory
    fef.clear_memo()
    try:
        inp, g, op, fe, inp_m, fig = fe_reference(data, base, kw)
        from gearopt.fe.ltca_fe import neighbour_teeth, pair_influence
        from gearopt.geometry import contact_grid

        grid = contact_grid(g, kw["n_positions"], kw["n_points"])
        ns = neighbour_teeth(g, grid, int(inp.ltca.fe_neighbour_teeth))
        pi = pair_influence(inp, g, kw["n_points"], spec=spec_factory(n_side=ns))
    finally:
        fef.MeshSpec = MeshSpec
    return fig, (pi.pinion, pi.gear)


def main(argv=None) -> int:
    from fe_calibration import fe_arguments, fe_setup

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    fe_arguments(ap)
    ap.set_defaults(points=40)
    ap.add_argument("--pairs", nargs="+", default=["seed", "E"],
                    help=f"names ({', '.join(sorted(PAIRS))}) or paths of pair files (.toml)")
    ap.add_argument("--variants", nargs="+", default=VARIANTS)
    args = ap.parse_args(argv)
    kw = fe_setup(args)
    variants = [parse_variant(v) for v in args.variants]
    print(f"load average at start: {os.getloadavg()[0]:.2f}", flush=True)
    rows = []
    for pname in args.pairs:
        path = PAIRS.get(pname) or Path(pname)
        pname = path.stem if pname not in PAIRS else pname
        data = tomllib.loads(path.read_text())
        ref = None
        for vname, over in variants:
            fig, fis = run_variant(data, path.parent, kw, over)
            ref = fig if ref is None else ref
            cpu = []
            for fi in fis:
                t = fi.timings
                cpu.append(f"{fi.n_dofs} DOFs, asm {t.get('assembly_s', float('nan')):.1f} ord "
                           f"{t.get('ordering_s', float('nan')):.1f} fac {t.get('factorisation_s', float('nan')):.1f} "
                           f"sol {t.get('solves_s', float('nan')):.1f} wall, CPU {t.get('cpu_s', float('nan')):.1f} s")
            d = {c: 100 * (fig[c] / ref[c] - 1) for c in FIGURES}
            print(f"{pname} {vname} {over}: " + ", ".join(f"{c} {fig[c]:.5g} ({d[c]:+.2f} %)" for c in FIGURES)
                  + f"\n    pinion: {cpu[0]}\n    gear:   {cpu[1]}", flush=True)
            rows.append(dict(pair=pname, mesh=vname, dofs_pinion=fis[0].n_dofs, dofs_gear=fis[1].n_dofs,
                             cpu_pinion_s=fis[0].timings.get("cpu_s"), cpu_gear_s=fis[1].timings.get("cpu_s"),
                             **{f"d_{c}_pct": d[c] for c in FIGURES}))
    import pandas as pd

    pd.set_option("display.width", 220)
    print("\n" + pd.DataFrame(rows).to_string(index=False, float_format=lambda v: f"{v:.3g}"))
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
