"""Benchmark of the FE-LTCA model on the seed pair at the default LTCA resolution (24 × 40):

1. cold build of both gears' FE influence (empty cache folder; the two gears in two processes
   at once unless ``--sequential``), with the breakdown meshing / assembly / ordering /
   factorisation / probes (load and response operators) / solves per gear and the CPU seconds of
   each build; ``--reference`` also builds the pinion with the general sparse solver (PARDISO if
   installed, else SuperLU; ``--no-pardiso`` hides PARDISO as in the default install) and prints
   the ratios; ``--spec KEY=VALUE ...`` builds a trial mesh instead of the default (and stops
   after the cache hit) (``--warm-only``: skipped, the cache folder of ``$GEAROPT_CACHE_DIR`` is used and must hold
   the seed pair's entries, else they are built there once);
2. a cache hit (both entries read from disk and checked);
3. the ``ltca`` mesh cycle (prepare + solve, what ``gearopt ltca`` runs) of a DOE of
   ``--designs`` lead-crowning designs with ``model = "fe"`` against the same cycles with the
   default model, interleaved design by design in this process, both warm (the FE cache on disk
   and the process's memo of the mapped FE flexibility, :func:`gearopt.ltca.fe_flexibility.fe_structural`);
   every FE cycle pays its design's TCA, Hertz term, mask and dense solve;
4. what the first design of a process pays: the FE cycle with the memo emptied (the two disk
   entries read, checked and mapped onto the points) against a default cycle, and a fresh
   interpreter's first cycle (imports included) for both models, and the wall time of the whole
   command ``gearopt ltca FILE --model M`` (a fresh process, the disk cache warm, the bytecode
   cached).

    .venv/bin/python studies/bench_fe_ltca.py [--points 40] [--positions 24] [--repeat 5]
        [--designs 8] [--warm-only] [--no-pardiso] [--sequential] [--reference] [--spec KEY=VALUE ...]
        [--solvers multifrontal pardiso cholespy] [--no-solvers] [--cold-solvers multifrontal pardiso]
        [--against PATH] [--cold-repeat N]

``--cold-solvers NAME ...``: the pair's cold build as ``gearopt ltca --model fe`` runs it (both
gears in two processes, the default ``block`` of right-hand sides per solve call) with each
solver as the default (``GEAROPT_FE_SOLVER=NAME``), each in a fresh process with an empty cache
folder, one after the other, with the CPU seconds of the two builds; then the rest is skipped.
``--against PATH`` interleaves every such build with the same build by another checkout's
``gearopt`` (``PYTHONPATH=PATH``, e.g. ``/work/main``: old against new in one run), ``--cold-repeat
N`` rounds of it. The column max|ΔA|/max|A| is the largest difference of each build's influence
(pinion and gear) to the first build's.

Issue 23, point 4 (PARDISO's sparse right-hand sides, ``iparm[30] = 2``; K's upper triangle from
its CSR; the sweep tile into arrays allocated once; ``mkl_rt`` without importing pypardiso):
``nice -n 5 .venv/bin/python studies/bench_fe_ltca.py --cold-solvers pardiso --against /work/main
--cold-repeat 5`` at a load of 4.6-5.9 (another session's study on one of the 2 cores): wall /
CPU seconds 26.1 / 24.4, 23.8 / 22.5, 20.9 / 19.8, 22.1 / 21.0, 21.9 / 20.8 against main's 29.5 /
27.8, 27.0 / 25.5, 26.0 / 24.9, 24.2 / 23.1, 25.5 / 24.3 (0.80-0.91x); ``--cold-solvers pardiso
pardiso-dense --against /work/main --cold-repeat 3`` at 1.3-1.9: 0.69-0.93x main's wall, 0.73-0.95x
its CPU (this tree 10.3-18.6 s wall from round to round); the influence the same to 2.8e-12 of its
largest entry (the gate: 0.1 %). The sparse right-hand sides alone (``pardiso`` against
``pardiso-dense``) are within this noise on the pair; in one process, the seed pinion's 400 solves
take 2.7-2.9 s against 4.9-5.5 s, its analysis and factorisation 0.5-1.5 s more (README, *FE
build time*, (4), with what was tried and not taken: single precision, a node-graph METIS
ordering, PARDISO's iparm variants).

``--solvers NAME ...`` (default: multifrontal and every optional solver installed, pardiso and
cholespy; superlu on request): the pinion's cold build with each FE solver of
:data:`gearopt.fe.solvers.FE_SOLVERS`, each in a fresh process one after the other (assembly,
ordering, factorisation, solves, total wall and CPU seconds, the process's peak memory, and the
largest difference of the influence matrix to the first solver's), printed as one table.

Timings on a shared machine are noisy: read the ratios, measured in the same run (medians over
the interleaved cycles; minima in brackets).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

FRESH = """
import time, warnings, sys
t0 = time.perf_counter()
from pathlib import Path
from gearopt.config import load_input
from gearopt.geometry import operating_point, pair_geometry
from gearopt.ltca.cycle import mesh_cycle
warnings.simplefilter("ignore")
inp = load_input(Path(sys.argv[1]))
from dataclasses import replace
inp = replace(inp, ltca=replace(inp.ltca, fe_mesh=sys.argv[5]))
geom = pair_geometry(inp)
op = operating_point(inp, geom)
t1 = time.perf_counter()
r = mesh_cycle(inp, geom, op, n_positions=int(sys.argv[3]), n_points=int(sys.argv[4]), model=sys.argv[2])
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


SOLVER_RUN = """
import json, resource, sys, time
import numpy as np
from gearopt.threads import limit_blas_threads
limit_blas_threads()  # GEAROPT_BLAS_THREADS of the bench's --solvers NAME@THREADS
from gearopt.config import load_input
from gearopt.fe.influence import flank_influence
from gearopt.fe.ltca_fe import flank_grids, gear_bodies
from gearopt.fe.mesh3d import MeshSpec
from gearopt.geometry import pair_geometry
inp = load_input(sys.argv[1]); geom = pair_geometry(inp)
rhos, z = flank_grids(geom, int(sys.argv[3]))
fi = flank_influence(gear_bodies(inp, geom)[0], rhos[0], z, MeshSpec(), solver=sys.argv[2], block=10**9)
np.save(sys.argv[4], fi.A)
tm = {k: v for k, v in fi.timings.items() if isinstance(v, float)}
print(json.dumps(dict(tm, solver=fi.timings["solver"], n_dofs=fi.n_dofs,
                      peak_GB=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6)))
"""


def print_ratios(rows, name: str, wall: str, cpu: str) -> None:
    """One line: each row's wall and CPU seconds as ratios to the first row's."""
    if len(rows) > 1:
        b = rows[0]
        print(f"  ratios to {b[name]} (wall, CPU): " + ", ".join(
            f"{d[name]} {d[wall] / b[wall]:.2f} / {d[cpu] / b[cpu]:.2f}" for d in rows[1:]))


COLD_RUN = """
import json, os, sys, tempfile, time
from gearopt.threads import limit_blas_threads
limit_blas_threads()
from gearopt.config import load_input
from dataclasses import replace
from gearopt.fe.ltca_fe import pair_influence
from gearopt.geometry import contact_grid, pair_geometry
from gearopt.ltca.fe_flexibility import input_mesh_spec
inp = load_input(sys.argv[1]); inp = replace(inp, ltca=replace(inp.ltca, fe_mesh=sys.argv[4]))
geom = pair_geometry(inp)
spec = input_mesh_spec(inp, geom, contact_grid(geom, 24, int(sys.argv[2])))
with tempfile.TemporaryDirectory() as d:
    os.environ["GEAROPT_CACHE_DIR"] = d
    t0, c0 = time.perf_counter(), os.times()
    pi = pair_influence(inp, geom, int(sys.argv[2]), spec=spec)
    wall, c1 = time.perf_counter() - t0, os.times()
    cpu = sum(c1[i] - c0[i] for i in range(4))  # this process's threads and the reaped worker processes
import numpy as np
np.save(sys.argv[3], np.stack([pi.pinion.A.ravel(), pi.gear.A.ravel()]) if pi.pinion.A.size == pi.gear.A.size
        else np.concatenate([pi.pinion.A.ravel(), pi.gear.A.ravel()]))
print(json.dumps(dict(wall=wall, status=list(pi.status), solver=[pi.pinion.timings["solver"], pi.gear.timings["solver"]],
                      cpu=cpu)))
"""


def cold_table(names, points: int, against=None, repeat: int = 1, fe_mesh: str = "loop") -> None:
    """The pair's cold build with each solver as the default, a fresh process each (docstring);
    with ``against`` (another checkout's root) each run is interleaved with the same build by
    that tree's ``gearopt`` (on ``PYTHONPATH``), ``repeat`` rounds."""
    import json

    import numpy as np

    rows, ref = [], None
    tmp = tempfile.TemporaryDirectory(prefix="gearopt-bench-")
    out = os.path.join(tmp.name, "A.npy")
    trees = [("this", None)] + ([("against", str(Path(against).resolve()))] if against else [])
    for _ in range(repeat):
        for tree, path in trees:
            for name in names:
                env = dict(os.environ, GEAROPT_FE_SOLVER=name, PYTHONWARNINGS="ignore")
                if path:
                    env["PYTHONPATH"] = path + os.pathsep + env.get("PYTHONPATH", "")
                load0 = os.getloadavg()[0]
                t0 = time.perf_counter()
                r = subprocess.run([sys.executable, "-c", COLD_RUN, str(ROOT / "data" / "seed_pair.toml"), str(points),
                                    out, fe_mesh], capture_output=True, text=True, env=env, cwd=path or None)
                cmd = time.perf_counter() - t0
                if r.returncode:
                    print(f"  {name}: failed ({r.stderr.strip().splitlines()[-1] if r.stderr.strip() else r.returncode})")
                    continue
                d = json.loads(r.stdout.strip().splitlines()[-1])
                d.update(name=name if not path else f"{name} ({tree})", cmd=cmd, load=0.5 * (load0 + os.getloadavg()[0]))
                A = np.load(out).reshape(2, -1)  # the pinion's and the gear's influence: to the first build's
                ref = A if ref is None else ref
                d["dA"] = max(float(abs(A[i] - ref[i]).max() / abs(ref[i]).max()) for i in range(2))
                rows.append(d)
    print(f"cold build of the seed pair on the {fe_mesh} mesh (both gears at once, as `gearopt ltca`: two threads on the "
          "loop mesh, two processes on the others), one fresh "
          "process per default solver (GEAROPT_FE_SOLVER)" + (f", interleaved with {against}" if against else "") + ":")
    print(f"  {'solver':<24}{'build [s wall]':>15}{'process [s]':>12}{'CPU of 2 builds':>16}{'load':>6}"
          f"{'max|ΔA|/max|A|':>16}  status")
    for d in rows:
        print(f"  {d['name']:<24}{d['wall']:15.2f}{d['cmd']:12.2f}{d['cpu']:16.2f}{d['load']:6.1f}{d['dA']:16.1e}  "
              f"{'/'.join(d['solver'])} {d['status']}")
    print_ratios(rows, "name", "wall", "cpu")
    tmp.cleanup()


def solver_table(names, points: int, folder: str) -> None:
    """The pinion's cold build with each FE solver, one fresh process each (module docstring)."""
    import json

    import numpy as np

    rows, ref = [], None
    for label in names:
        name, _, threads = label.partition("@")
        out = os.path.join(folder, f"A_{name}_{threads}.npy")
        env = dict(os.environ, GEAROPT_BLAS_THREADS=threads or "1")
        for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            env.pop(var, None)  # set again from GEAROPT_BLAS_THREADS in the child
        load0 = os.getloadavg()[0]
        r = subprocess.run([sys.executable, "-c", SOLVER_RUN, str(ROOT / "data" / "seed_pair.toml"), name,
                            str(points), out], capture_output=True, text=True, env=env)
        if r.returncode:
            print(f"  {name}: failed ({r.stderr.strip().splitlines()[-1] if r.stderr.strip() else r.returncode})")
            continue
        d = json.loads(r.stdout.strip().splitlines()[-1])
        d["label"], d["load"] = label if threads else f"{name}@1", 0.5 * (load0 + os.getloadavg()[0])
        A = np.load(out)
        ref = A if ref is None else ref
        d["dA"] = float(abs(A - ref).max() / abs(ref).max())
        rows.append(d)
    print(f"FE solvers, the seed pinion's cold build ({rows[0]['n_dofs'] if rows else '?'} DOFs, one process each, "
          f"all {points * 10} load cases in one solve call, NAME@THREADS: the BLAS/MKL threads; wall seconds per "
          f"stage, CPU of the whole build):")
    print(f"  {'solver':<16}{'assembly':>9}{'ordering':>9}{'factor':>9}{'solves':>9}{'total':>9}{'CPU':>9}"
          f"{'peak GB':>9}{'load':>6}  max|ΔA|/max|A|")
    for d in rows:
        print(f"  {d['label']:<16}{d['assembly_s']:9.2f}{d['ordering_s']:9.2f}{d['factorisation_s']:9.2f}"
              f"{d['solves_s']:9.2f}{d['total_s']:9.2f}{d['cpu_s']:9.2f}{d['peak_GB']:9.2f}{d['load']:6.1f}  {d['dA']:.1e}")
    print_ratios(rows, "label", "total_s", "cpu_s")


def default_solvers():
    import importlib.util

    have = [n for n, mod in (("pardiso", "pypardiso"), ("cholmod", "cvxopt"), ("cholespy", "cholespy"))
            if importlib.util.find_spec(mod) is not None]
    return (["multifrontal@1", "multifrontal@2"] + [f"{n}@{t}" for n in have for t in (1, 2) if n != "cholespy"]
            + (["cholespy@1"] if "cholespy" in have else []) + ["superlu-nd@1"])


def designs(n: int, fe_mesh: str = "loop"):
    """(inp, geom, op) of n lead-crowning designs of the seed pair, 0..2 µm on the pinion, with
    ``[ltca] fe_mesh = fe_mesh``."""
    import tomllib

    from gearopt.config import parse_input
    from gearopt.geometry import operating_point, pair_geometry
    from gearopt.study.variables import apply_design

    path = ROOT / "data" / "seed_pair.toml"
    base = tomllib.loads(path.read_text())
    base.setdefault("ltca", {})["fe_mesh"] = fe_mesh
    out = []
    for i in range(n):
        c = 2.0 * i / max(n - 1, 1)
        inp = parse_input(apply_design(base, {"modifications.pinion.lead_crowning_um": c}, str(path.parent)),
                          str(path.parent))
        geom = pair_geometry(inp)
        out.append((inp, geom, operating_point(inp, geom)))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=40)
    ap.add_argument("--positions", type=int, default=24)
    ap.add_argument("--repeat", type=int, default=5, help="passes over the designs")
    ap.add_argument("--designs", type=int, default=8)
    ap.add_argument("--warm-only", action="store_true", help="skip the cold build; use $GEAROPT_CACHE_DIR")
    ap.add_argument("--no-pardiso", action="store_true",
                    help="hide pypardiso (the default install has only scipy's SuperLU)")
    ap.add_argument("--sequential", action="store_true", help="build the two gears one after the other")
    ap.add_argument("--reference", action="store_true",
                    help="also build the pinion with the general sparse solver (PARDISO / SuperLU) for the ratio")
    ap.add_argument("--solvers", nargs="*", default=None, help="FE solvers to build the pinion with, side by side")
    ap.add_argument("--no-solvers", action="store_true", help="skip the solver table")
    ap.add_argument("--cold-solvers", nargs="+", default=None, metavar="NAME",
                    help="only the pair's cold build with each solver as the default, then stop")
    ap.add_argument("--against", default=None, metavar="PATH",
                    help="with --cold-solvers: interleave each build with another checkout's (e.g. main)")
    ap.add_argument("--cold-repeat", type=int, default=1, help="with --cold-solvers: rounds")
    ap.add_argument("--fe-mesh", default="loop", choices=("loop", "standard"),
                    help="the FE mesh benchmarked ([ltca] fe_mesh; default loop, the default model's)")
    ap.add_argument("--spec", nargs="*", default=[], metavar="KEY=VALUE",
                    help="MeshSpec fields to change from the default (e.g. n_face=15), for mesh trials")
    args = ap.parse_args(argv)
    if args.cold_solvers:
        print(f"load average at start: {os.getloadavg()[0]:.2f} (2 cores; timings under load include waiting)")
        cold_table(args.cold_solvers, args.points, args.against, args.cold_repeat, args.fe_mesh)
        if args.solvers:
            with tempfile.TemporaryDirectory() as d:
                solver_table(args.solvers, args.points, d)
        print(f"load average at the end: {os.getloadavg()[0]:.2f}")
        return 0
    if args.no_pardiso:
        sys.modules["pypardiso"] = None  # import pypardiso then raises ImportError
    from gearopt.fe.cache import cache_folder
    from gearopt.fe.ltca_fe import pair_influence
    from gearopt.fe.mesh3d import MeshSpec
    from gearopt.ltca import fe_flexibility
    from gearopt.ltca.cycle import mesh_cycle
    from gearopt.threads import limit_blas_threads

    limit_blas_threads()  # as the CLI does (GEAROPT_BLAS_THREADS, default 1)
    from dataclasses import replace

    from gearopt.geometry import contact_grid

    des = designs(args.designs, args.fe_mesh)
    inp, geom, op = des[0]
    spec = replace(fe_flexibility.input_mesh_spec(inp, geom, contact_grid(geom, args.positions, args.points)),
                   **{k: type(getattr(MeshSpec(), k))(v) for k, v in (a.split("=") for a in args.spec)})
    print(f"mesh ({args.fe_mesh}{', changed by --spec' if args.spec else ''}) {spec}")
    print(f"load average at start: {os.getloadavg()[0]:.2f} (2 cores; timings under load include waiting)")
    with tempfile.TemporaryDirectory() as d:
        if not args.warm_only:
            os.environ["GEAROPT_CACHE_DIR"] = d
        t0 = time.perf_counter()
        if args.sequential:
            from gearopt.fe.cache import cached_pair_influence
            from gearopt.fe.ltca_fe import PairInfluence, flank_grids, gear_bodies

            rhos, z = flank_grids(geom, args.points)
            res = cached_pair_influence(gear_bodies(inp, geom), rhos, z, spec, parallel=False)
            pi = PairInfluence(pinion=res[0][0], gear=res[1][0], status=(res[0][1], res[1][1]))
        else:
            pi = pair_influence(inp, geom, args.points, spec=spec)
        cold = time.perf_counter() - t0
        if args.warm_only:
            print(f"FE influence from {cache_folder()}: {cold:.2f} s (status {pi.status})")
        else:
            from gearopt.fe.cache import PARALLEL_MIN_ELEMENTS

            small = spec.n_across * spec.n_height * spec.n_face < PARALLEL_MIN_ELEMENTS
            mode = ("one after the other" if args.sequential else
                    "at once if cold, " + ("two threads of this process" if small else "two processes"))
            print(f"FE cold build, both gears ({mode}): {cold:.2f} s wall  (status {pi.status})")
            for name, fi in (("pinion", pi.pinion), ("gear", pi.gear)):
                tm = fi.timings
                print(f"  {name}: {fi.n_dofs} dofs, {fi.n_elements} elements, {fi.rho.size}×{fi.z.size} load cases, "
                      + ", ".join(f"{k} {v:.2f}" for k, v in tm.items() if isinstance(v, float))
                      + f", solver {tm.get('solver')}")
            cpu = sum(fi.timings.get("cpu_s", float("nan")) for fi in (pi.pinion, pi.gear))
            if small and not args.sequential:  # each build's cpu_s is the process's: both threads
                cpu = max(fi.timings.get("cpu_s", float("nan")) for fi in (pi.pinion, pi.gear))
            print(f"  CPU seconds of the two builds: {cpu:.1f} (≈ the wall time on a quiet core each; "
                  f"wall/CPU {cold / cpu:.2f})")
        if args.reference:
            from gearopt.fe.influence import flank_influence
            from gearopt.fe.ltca_fe import flank_grids, gear_bodies

            rhos, z = flank_grids(geom, args.points)
            ref = flank_influence(gear_bodies(inp, geom)[0], rhos[0], z, spec, solver="sparse")
            tm, tn = ref.timings, pi.pinion.timings
            print(f"  pinion with the general sparse solver ({tm['solver']}): factorisation {tm['factorisation_s']:.2f} s, "
                  f"solves {tm['solves_s']:.2f} s, CPU {tm['cpu_s']:.1f} s; multifrontal / {tm['solver']}: "
                  f"factorisation+ordering {(tn['factorisation_s'] + tn['ordering_s']) / tm['factorisation_s']:.3f}, "
                  f"solves {tn['solves_s'] / tm['solves_s']:.3f}, CPU {tn['cpu_s'] / tm['cpu_s']:.3f}; "
                  f"max |ΔA|/max|A| {abs(ref.A - pi.pinion.A).max() / abs(ref.A).max():.1e}")
        hits = []
        for _ in range(3):
            t0 = time.perf_counter()
            pi2 = pair_influence(inp, geom, args.points, spec=spec)
            hits.append(time.perf_counter() - t0)
            assert pi2.status == ("hit", "hit"), pi2.status
        print(f"cache hit, both gears (disk read + checks): {min(hits):.3f} s (best of 3)")
        print(f"cache folder: {cache_folder()}")
        if args.spec:  # the mesh cycles read the input's mesh (the default), not this trial mesh
            print("(--spec: the mesh-cycle comparisons are for the default mesh only; skipped)")
            return 0

        def one(model, k):
            i, g, o = des[k]
            t = time.perf_counter()
            r = mesh_cycle(i, g, o, n_positions=args.positions, n_points=args.points, model=model)
            return time.perf_counter() - t, r

        # 4a. the first FE design of a process: memo empty, disk warm (after a default cycle, so
        # that both sides have their imports done)
        one("potential_energy", 0)
        first_fe, first_pe = [], []
        for k in range(min(5, len(des))):
            fe_flexibility.clear_memo()
            dt, r = one("fe", k)
            assert r.model == "fe" and r.solver_fallback == ()
            first_fe.append(dt)
            first_pe.append(one("potential_energy", k)[0])
        t_first_fe, t_first_pe = statistics.median(first_fe), statistics.median(first_pe)
        fe_flexibility.clear_memo()
        # 3. warm cycles, interleaved design by design
        t_pe, t_fe, res = [], [], {}
        for _ in range(args.repeat):
            for k in range(len(des)):
                dt, res["potential_energy"] = one("potential_energy", k)
                t_pe.append(dt)
                dt, res["fe"] = one("fe", k)
                t_fe.append(dt)
        mp, mf = statistics.median(t_pe), statistics.median(t_fe)
        print(f"mesh cycle {args.positions}×{args.points}, {len(des)} lead-crowning designs × {args.repeat} passes, "
              f"interleaved: default model {mp * 1e3:.1f} ms [{min(t_pe) * 1e3:.1f}], fe (warm) {mf * 1e3:.1f} ms "
              f"[{min(t_fe) * 1e3:.1f}]; ratio fe/default {mf / mp:.2f} [{min(t_fe) / min(t_pe):.2f}]")
        print(f"first FE design of a process (disk warm, memo empty: read, check, map; median of {len(first_fe)}): "
              f"{t_first_fe * 1e3:.1f} ms vs a default cycle {t_first_pe * 1e3:.1f} ms, ratio {t_first_fe / t_first_pe:.2f}")
        for r in (res["potential_energy"], res["fe"]):
            print(f"  {r.model:>16}: mean k {r.mean_mesh_stiffness * 1e-6:.2f} N/µm, k p-p "
                  f"{r.mesh_stiffness_peak_to_peak * 1e-6:.2f} N/µm, loaded TE p-p {r.loaded_te_peak_to_peak * 1e6:.5f} µm, "
                  f"KHβ {r.face_load_factor:.4f}  (last design)")
        # 4b. a fresh interpreter (a new DOE worker): imports + inputs, then the first cycle
        # (with the bytecode cached, as in an installed package: this machine's environment sets
        # PYTHONDONTWRITEBYTECODE, which made every fresh process compile gearopt, ~40 ms of fe
        # modules; the .pyc files go to a temporary folder, written by an untimed first run)
        env = dict(os.environ, PYTHONWARNINGS="ignore", PYTHONPYCACHEPREFIX=os.path.join(d, "pyc"))
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        printed = set()
        for model in ("potential_energy", "fe", "potential_energy", "fe"):
            out = subprocess.run([sys.executable, "-c", FRESH, str(ROOT / "data" / "seed_pair.toml"), model,
                                  str(args.positions), str(args.points), args.fe_mesh], capture_output=True, text=True,
                                 env=env,
                                 check=True).stdout.split()
            if model in printed:
                print(f"fresh process, model {model}: imports + input {float(out[0]):.2f} s, first cycle "
                      f"{float(out[1]) * 1e3:.0f} ms")
            printed.add(model)
        # 4c. the whole command, `gearopt ltca FILE --model M` (a fresh process each), interleaved
        wall = {"potential_energy": [], "fe": []}
        for rep in range(4):  # the first pass untimed (it writes the command's .pyc files)
            for model in wall:
                t = time.perf_counter()
                subprocess.run([sys.executable, "-m", "gearopt", "ltca", str(ROOT / "data" / "seed_pair.toml"),
                                "--model", model, "--fe-mesh", args.fe_mesh, "--positions", str(args.positions),
                                "--points", str(args.points), "--json"], capture_output=True, env=env, check=True)
                if rep:
                    wall[model].append(time.perf_counter() - t)
        wp, wf = statistics.median(wall["potential_energy"]), statistics.median(wall["fe"])
        print(f"`gearopt ltca --model M` wall time (median of 3): potential_energy (the slice model) {wp:.2f} s, "
              f"fe on the {args.fe_mesh} mesh {wf:.2f} s, ratio {wf / wp:.2f}")
        if not args.no_solvers:
            solver_table(args.solvers or default_solvers(), args.points, d)
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
