"""How many neighbour teeth the FE referee (gearopt.fe) needs: the sector with n_side = 1, 2, 3
teeth on each side of the loaded tooth, on the three pairs of studies/fe_calibration.py.

The helical pairs have total contact ratios up to ~3, so teeth two or three pitches apart carry
load at once, and the FE-LTCA couples two points of a gear through the FE influence of the loaded
tooth 0 on tooth d = the difference of their teeth (rotational periodicity), up to |d| = n_side
(beyond: uncoupled). Printed per pair and n_side:

1. per gear, the mean FE response of tooth d (d = −n_side … n_side) to a load spread uniformly
   over the loaded tooth's flank grid (the mean of the symmetric block S[d]), as a fraction of the
   loaded tooth's own (d = 0); and the largest relative change of the self block S[0] and of the
   ±1 blocks from the next smaller sector (does the sector boundary / the toothless ring beyond
   it change the values the smaller sector already had?);
2. the symmetry of the assembled structural F of a position (max |F − Fᵀ| / max |F|);
3. the figures the acceptance compares (FE mean k, k p-p, loaded TE p-p, KHβ under the
   misalignment of studies/fe_calibration.py), with ``[ltca] fe_neighbour_teeth = n_side``, and
   their change from the next smaller sector.

    .venv/bin/python studies/fe_neighbours.py [--cache-dir DIR] [--pairs seed A B] [--sides 1 2 3]
        [--points 20] [--positions 24]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "studies"))


def main(argv=None) -> int:
    from fe_calibration import fe_arguments, fe_setup
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    fe_arguments(ap)
    ap.add_argument("--pairs", nargs="+", default=["seed", "A", "B"], choices=["seed", "A", "B"])
    ap.add_argument("--sides", nargs="+", type=int, default=[1, 2, 3])
    ap.add_argument("--spec", nargs="+", default=[], metavar="KEY=VALUE",
                    help="other MeshSpec defaults (e.g. n_face=20): the LTCA figures on a refined mesh")
    args = ap.parse_args(argv)
    kw = fe_setup(args)

    from fe_calibration import figures, pairs, with_keys

    from gearopt.config import parse_input
    from gearopt.fe.ltca_fe import pair_influence, structural_matrix
    from gearopt.fe.mesh3d import MeshSpec
    from gearopt.geometry import contact_grid, operating_point, pair_geometry
    from gearopt.ltca.cycle import mesh_cycle

    import gearopt.fe.ltca_fe as ltca_fe

    # the study sizes the sector itself: bypass the raise to the grid's n_pairs − 1
    ltca_fe.neighbour_teeth = lambda geom, grid, n_side: n_side
    if args.spec:  # a MeshSpec with other defaults, for the FE-LTCA's own spec (fe_structural) too
        base = MeshSpec
        over = {k: type(getattr(base(), k))(v) for k, v in (a.split("=", 1) for a in args.spec)}

        def MeshSpec(**kw):  # noqa: N802 - stands in for the class (plain MeshSpec instances: picklable)
            return base(**{**over, **kw})

        MeshSpec.n_side = over.get("n_side", base.n_side)
        ltca_fe.MeshSpec = MeshSpec
        print(f"mesh: {MeshSpec()}", flush=True)
    table = []
    for name in args.pairs:
        data = pairs()[name]
        inp = parse_input(data, ROOT)
        g = pair_geometry(inp)
        op = operating_point(inp, g)
        prev = None
        prev_fig = None
        for ns in args.sides:
            spec = MeshSpec(n_side=ns)
            t = time.perf_counter()
            pi = pair_influence(inp, g, args.points, spec=spec)
            t_fe = time.perf_counter() - t
            print(f"\n{name}, n_side {ns}: FE {pi.status} {t_fe:.1f} s; dofs {pi.pinion.n_dofs} / {pi.gear.n_dofs}",
                  flush=True)
            for gi, fi in enumerate((pi.pinion, pi.gear)):
                S = fi.S
                s0 = S[ns].mean()
                ratios = " ".join(f"{d:+d}: {S[ns + d].mean() / s0:.4f}" for d in range(-ns, ns + 1) if d)
                line = f"  {('pinion', 'gear')[gi]:>6} z {int(g.teeth[gi]):3d}: self mean {s0:.4e} m/N; d/self {ratios}"
                if prev is not None:
                    P = prev[gi].S
                    pn = prev[gi].n_side
                    ch = [np.max(np.abs(S[ns + d] - P[pn + d])) / np.max(np.abs(P[pn])) for d in (0, -1, 1)]
                    chm = [S[ns + d].mean() / P[pn + d].mean() - 1 for d in (0, -1, 1)]
                    line += (f"; vs n_side {pn}: max |ΔS[d]|/max S[0] (d 0, −1, +1) "
                             + " ".join(f"{100 * c:.2f}" for c in ch) + " %, mean ΔS[d]/S[d] "
                             + " ".join(f"{100 * c:+.2f}" for c in chm) + " %")
                print(line, flush=True)
            grid = contact_grid(g, args.positions, args.points)
            F = structural_matrix(pi, g, grid)
            asym = float(np.max(np.abs(F - np.transpose(F, (0, 2, 1)))) / np.max(np.abs(F)))
            print(f"  assembled F {F.shape}: max |F − Fᵀ| / max |F| = {asym:.1e}", flush=True)
            d_ns = with_keys(data, ltca={"fe_neighbour_teeth": ns})
            i1 = parse_input(d_ns, ROOT)
            fe = mesh_cycle(i1, g, op, model="fe", **kw)
            mis = fe.mean_loaded_te * 1e6
            i1m = parse_input(with_keys(d_ns, errors={"misalignment_in_plane_um": mis}), ROOT)
            fig = figures(fe, mesh_cycle(i1m, g, op, model="fe", **kw))
            msg = (f"  FE-LTCA: mean k {fig['mean_k']:.2f} N/µm, k p-p {fig['k_pp']:.3f} N/µm, "
                   f"TE p-p {fig['te_pp']:.5f} µm, KHβ {fig['khb']:.4f} (misalignment {mis:.3f} µm)")
            if prev_fig is not None:
                msg += "; change from n_side %d: " % args.sides[args.sides.index(ns) - 1] + ", ".join(
                    f"{c} {100 * (fig[c] / prev_fig[c] - 1):+.2f} %" for c in ("mean_k", "k_pp", "te_pp", "khb"))
            print(msg, flush=True)
            table.append(dict(pair=name, n_side=ns, **{c: fig[c] for c in ("mean_k", "k_pp", "te_pp", "khb")}))
            prev, prev_fig = (pi.pinion, pi.gear), fig
    import pandas as pd

    print("\n" + pd.DataFrame(table).to_string(index=False, float_format=lambda v: f"{v:.5g}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
