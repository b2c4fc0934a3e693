"""Mesh-refinement study of the LTCA mesh stiffness k(t) of the seed pair, plus the sensitivity to
the model choices that are not refinement (face-coupling length λ, Hertz linearised/iterated,
stiffness model) and the comparison with ISO 6336-1 cγα·b.

    /work/venv/bin/python studies/ltca_convergence.py [--line-load-N-per-mm 100]

Printed: for points per contact line 10..160 at 24 positions, the mean k and the largest change of
k(t) from the previous resolution (relative to the mean); for positions per mesh period 12..96,
mean, peak-to-peak and mesh-order harmonics of k(t); then the model sensitivities.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from gearopt.config import load_input
from gearopt.geometry import operating_point, pair_geometry
from gearopt.iso6336 import iso6336_figures
from gearopt.ltca import mesh_cycle

SEED = Path(__file__).resolve().parents[1] / "data" / "seed_pair.toml"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--line-load-N-per-mm", dest="w", type=float, default=100.0,
                    help="tangential line load Ft/b [N/mm] of the study (default 100; the seed's own is ~1)")
    a = ap.parse_args()
    inp = load_input(SEED)
    g = pair_geometry(inp)
    op = operating_point(inp, g)
    ft = a.w * g.effective_face_width * 1e3
    P = ft / (math.cos(g.transverse_pressure_angle) * math.cos(g.base_helix_angle))
    print(f"seed pair, Ft/b = {a.w:g} N/mm, P = {P:.1f} N (εα = {g.transverse_contact_ratio:.3f}, "
          f"εβ = {g.overlap_ratio:.3f})\n")

    print("points per contact line (24 positions):")
    print(f"{'n_points':>9}{'mean k [N/m]':>15}{'p-p k [N/m]':>14}{'max|Δk(t)|/k̄':>16}")
    prev = None
    for n in (10, 20, 40, 80, 160):
        r = mesh_cycle(inp, g, op, n_positions=24, n_points=n, load=P)
        d = "" if prev is None else f"{np.abs(r.mesh_stiffness - prev).max() / r.mean_mesh_stiffness:16.2e}"
        print(f"{n:>9}{r.mean_mesh_stiffness:>15.5e}{r.mesh_stiffness_peak_to_peak:>14.4e}{d}")
        prev = r.mesh_stiffness

    print("\npositions per mesh period (40 points):")
    print(f"{'n_pos':>7}{'mean k [N/m]':>15}{'p-p k [N/m]':>14}{'k order 1..3 [N/m]':>40}")
    for n in (12, 24, 48, 96):
        r = mesh_cycle(inp, g, op, n_positions=n, n_points=40, load=P)
        h = r.mesh_stiffness_harmonics((1, 2, 3))
        print(f"{n:>7}{r.mean_mesh_stiffness:>15.5e}{r.mesh_stiffness_peak_to_peak:>14.4e}"
              + "".join(f"{x:>13.4e}" for x in h))

    print("\nmodel sensitivity (24 positions, 40 points):")
    h_work = 2 * g.addendum_coefficient * g.normal_module
    cases = [("potential_energy, λ = 0 (thin slices)", dict(coupling_length=0.0)),
             ("potential_energy, λ = ½ working depth", dict(coupling_length=0.5 * h_work)),
             ("potential_energy, λ = working depth (default)", dict()),
             ("potential_energy, λ = 2 working depths", dict(coupling_length=2 * h_work)),
             ("potential_energy, Hertz iterated", dict(hertz="iterated")),
             ("iso6336 constant stiffness", dict(model="iso6336"))]
    print(f"{'case':<46}{'mean k [N/m]':>15}{'p-p k [N/m]':>14}{'TE p-p [µm]':>13}")
    for name, kw in cases:
        r = mesh_cycle(inp, g, op, n_positions=24, n_points=40, load=P, **kw)
        print(f"{name:<46}{r.mean_mesh_stiffness:>15.5e}{r.mesh_stiffness_peak_to_peak:>14.4e}"
              f"{r.loaded_te_peak_to_peak * 1e6:>13.4f}")
    iso = iso6336_figures(g, replace(op, tangential_load=ft, normal_load=P), (inp.pinion.material, inp.gear.material))
    print(f"\nISO 6336-1 method B at this line load: cγα·b = {iso.mesh_stiffness_N_per_m(g.effective_face_width):.4e} N/m "
          f"(light-load factor {iso.light_load_factor:.3f})")


if __name__ == "__main__":
    main()
