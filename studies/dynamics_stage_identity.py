"""The results of the dynamics stage under two versions of gearopt: the same numbers?

    <python of tree A> studies/dynamics_stage_identity.py --dump a.npz
    <python of tree B> studies/dynamics_stage_identity.py --dump b.npz
    .venv/bin/python studies/dynamics_stage_identity.py --compare a.npz b.npz

``--dump`` runs the study's dynamics stage (LTCA 24 x 20, the friction fixed-point loop at
collocation N = 24, d = 3, as ``gearopt.study.evaluate`` runs it) with whichever gearopt the
Python imports, for the seed pair and the mn 8, 17/103 pair, each with the Xu-Kahraman and the
Benedict-Kelley law, and saves the nodes, the converged friction iterate, the Floquet multipliers,
the stability flag, the iteration count and the residual history. ``--compare`` prints, per case,
the largest node difference (scaled by the state scale), the largest friction-term difference
(relative to each term's largest magnitude), the largest multiplier difference and the iteration
counts and flags of both (issue 13: an optimisation must leave these unchanged to rounding).
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

import numpy as np

DATA = Path(__file__).resolve().parents[1] / "data"
CASES = [(pair, law) for pair in ("seed_pair.toml", "pair_mn8_17_103.toml") for law in ("xu_kahraman", "benedict_kelley")]


def dump(path: str) -> None:
    import gearopt
    from gearopt.config import load_input
    from gearopt.dynamics.friction_loop import friction_loop
    from gearopt.dynamics.model import build_model
    from gearopt.friction import friction_context
    from gearopt.geometry import operating_point, pair_geometry
    from gearopt.ltca import mesh_cycle

    warnings.simplefilter("ignore")
    out = {}
    for pair, law in CASES:
        inp = load_input(DATA / pair)
        geom = pair_geometry(inp)
        op = operating_point(inp, geom)
        ltca = mesh_cycle(inp, geom, op, n_positions=24, n_points=20)
        model = build_model(inp, geom, op, ltca.excitation())
        res = friction_loop(model, friction_context(inp, geom, op, ltca, law=law), n_intervals=24, degree=3)
        k = f"{pair}:{law}"
        f = res.friction
        out.update({k + ":nodes": res.solution.nodes, k + ":scale": res.solution.x_scale,
                    k + ":terms": np.stack([f.mu, f.chi_mu, f.chi_mu_s1, f.chi_mu_s2]),
                    k + ":mult": res.solution.multipliers, k + ":stable": np.array(res.solution.stable),
                    k + ":its": np.array(res.iterations), k + ":hist": np.array(res.history)})
    np.savez(path, **out)
    print(f"{path}: {len(CASES)} cases with {gearopt.__file__}")


def compare(a_path: str, b_path: str) -> None:
    a, b = np.load(a_path), np.load(b_path)
    print(f"{'case':<38}{'its':>6}{'stable':>12}{'nodes':>10}{'friction':>10}{'mult':>10}{'max|mult|':>22}")
    for pair, law in CASES:
        k = f"{pair}:{law}"
        s = b[k + ":scale"][:, None, None]
        dn = np.max(np.abs(a[k + ":nodes"] - b[k + ":nodes"]) / s)
        ta, tb = a[k + ":terms"], b[k + ":terms"]
        dt = np.max(np.abs(ta - tb).max(axis=1) / np.abs(tb).max(axis=1))
        ma, mb = np.sort_complex(a[k + ":mult"]), np.sort_complex(b[k + ":mult"])
        its = f"{int(a[k + ':its'])}/{int(b[k + ':its'])}"
        flags = f"{bool(a[k + ':stable'])}/{bool(b[k + ':stable'])}"
        print(f"{k:<38}{its:>6}{flags:>12}"
              f"{dn:>10.1e}{dt:>10.1e}{np.max(np.abs(ma - mb)):>10.1e}"
              f"  {np.abs(ma).max():.10f}/{np.abs(mb).max():.10f}")
        print(f"{'':<38}residual history {a[k + ':hist']} / {b[k + ':hist']}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dump", metavar="FILE")
    ap.add_argument("--compare", nargs=2, metavar=("A", "B"))
    a = ap.parse_args()
    if a.dump:
        dump(a.dump)
    if a.compare:
        compare(*a.compare)
    if not (a.dump or a.compare):
        ap.error("give --dump FILE and/or --compare A B")


if __name__ == "__main__":
    main()
