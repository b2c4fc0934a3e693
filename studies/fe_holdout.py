"""The default (slice) model against the 3-D FE referee on pairs that no fit or model choice of
issue 12 used (the hold-out check of ``studies/fe_calibration.py``'s table).

Pairs (``studies/holdout_pairs/*.toml``, line load about 300 N/mm, no micro-geometry): C mn 3,
31/59, β 20°, b 30; D spur mn 5, 25/50, b 50; E mn 2.5, 40/80, β 25°, b 25; F mn 3.5, 29/71,
β 22°, b 35 and G mn 2, 37/91, β 30°, b 20 (added by ``studies/fe_beta_decomposition.py``'s session,
used for nothing but that check); H mn 4.5, 27/61, β 18°, b 45 and I mn 2.5, 33/67, β 27°, b 30
(added by ``studies/fe_helix_candidates.py``'s session as validation pairs, before any result on them
was looked at). Per pair and model:
mean k and k p-p (N/µm, the mesh stiffness along the line of action per the whole face width,
as ``MeshCycleResult``), loaded TE p-p (µm) and KHβ under an in-plane misalignment equal to the
aligned FE run's mean loaded TE; then slice − FE in % of the FE. The issue's acceptance is
|Δ| ≤ 5 % (mean k, KHβ) and ≤ 10 % (TE p-p).

    .venv/bin/python studies/fe_holdout.py [--cache-dir DIR] [FILE.toml ...]

The FE influence of each new pair is built on first use (~1–3 min per pair) and cached.

``--acceptance`` scores the fifteen acceptance pairs of issue 23 (studies/holdout_pairs/acceptance,
P01–P15, written before any result on them; their README lists them) instead: the acceptance table
(pair, β, z, x, b/mn and the four errors against issue 23's limits, mean k and KHβ 5 %, k p-p and TE
p-p 10 %). Scored once (issue 23, model frozen; studies/fe_acceptance_table.txt): 1 of 15 pairs
within all four limits (P03, β 12°), none above β 16.5°; mean k within 5 % on 5, k p-p within 10 %
on 7, TE p-p on 7, KHβ within 5 % on 5 (default − FE from −11 to +22 % in mean k, KHβ to +38 %).

On the FE before its tip-row fix (FE cache format 5, bores 0.3 rf), default − FE (%; mean k, k p-p,
TE p-p, KHβ): C +8.9 / +22.6 / +3.3 / +8.0; D −1.3 / −1.3 / +3.3 /
−4.2; E +9.8 / +43.0 / +19.1 / +15.8; F +9.2 / +30.8 / +9.9 / +10.0; G +8.6 / +34.5 / +14.6 / +26.2;
H +6.9 / −12.0 / −22.9 / +5.1; I +13.4 / +35.6 / +5.4 / +18.3.
Where the helical bias comes from (the transverse slice, the face coupling, the body coupling):
``studies/fe_beta_decomposition.py``; candidate fixes tried against these pairs (none validated):
``studies/fe_helix_candidates.py``.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import replace
import sys
import tomllib
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
COLUMNS = ("mean_k", "k_pp", "te_pp", "khb")
LIMITS = {"mean_k": 5.0, "k_pp": 10.0, "te_pp": 10.0, "khb": 5.0}  # issue 23's acceptance, % of the FE
ACCEPTANCE = HERE / "holdout_pairs" / "acceptance"


def main(argv=None) -> int:
    from fe_calibration import fe_arguments, fe_setup
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="*", type=Path, default=None)
    ap.add_argument("--acceptance", action="store_true",
                    help="the acceptance pairs of issue 23 (studies/holdout_pairs/acceptance, P01–P15) instead")
    ap.add_argument("--model", choices=("potential_energy", "fe-loop"), default="potential_energy",
                    help="the model scored against the referee (the 3-D FE on the standard mesh): the slice "
                         "model (default, as in the tables above) or the FE on the loop mesh (the default "
                         "model since issue 23; [ltca] fe_mesh = \"loop\")")
    fe_arguments(ap)
    args = ap.parse_args(argv)
    if not args.files:
        args.files = sorted((ACCEPTANCE if args.acceptance else HERE / "holdout_pairs").glob("*.toml"))
    kw = fe_setup(args)

    import pandas as pd
    from fe_calibration import fe_reference, figures

    from gearopt.ltca.cycle import mesh_cycle
    rows = []
    for f in args.files:
        data = tomllib.loads(f.read_text())
        inp, g, op, fe, inp_m, ref = fe_reference(data, f.parent, kw)
        if args.model == "fe-loop":  # the same two runs (the referee's misalignment) on the loop mesh
            inp, inp_m = (replace(i, ltca=replace(i.ltca, fe_mesh="loop")) for i in (inp, inp_m))
        model = "fe" if args.model == "fe-loop" else args.model
        fig = figures(mesh_cycle(inp, g, op, model=model, **kw), mesh_cycle(inp_m, g, op, model=model, **kw))
        meta = {"beta": round(math.degrees(g.helix_angle), 2), "z": "/".join(str(int(z)) for z in g.teeth),
                "x": "/".join(f"{x:+.2f}" for x in g.profile_shift),
                "b/mn": round(g.effective_face_width / g.normal_module, 1)}
        rows.append({"pair": f.stem, "model": "fe", **meta, **{c: ref[c] for c in COLUMNS}})
        rows.append({"pair": f.stem, "model": args.model, **meta, **{c: fig[c] for c in COLUMNS}})
        print(f"{f.stem}: {data.get('name', '')} done", flush=True)
    df = pd.DataFrame(rows)
    pd.set_option("display.width", 200)
    print("\n" + df.to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    print(f"\n{args.model} − FE (% of the FE on the standard mesh); limits:", LIMITS)
    fe_t = df[df.model == "fe"].set_index("pair")
    ok = True
    for _, s in df[df.model == args.model].iterrows():
        d = {c: 100 * (s[c] / fe_t.loc[s.pair, c] - 1) for c in COLUMNS}
        flags = [c for c, lim in LIMITS.items() if abs(d[c]) > lim]
        ok &= not flags
        print(f"  {s.pair:>3} β {s.beta:5.1f} z {s.z:>7} x {s.x:>11} b/mn {s['b/mn']:5.1f}: "
              + "  ".join(f"{c} {d[c]:+6.1f}" for c in COLUMNS)
              + (f"   outside: {', '.join(flags)}" if flags else "   within"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
