"""``gearopt ltca FILE [--json] [--plot PATH.png] [--positions N] [--points M] [--output-torque-Nm T]``:
the LTCA mesh cycle (load distribution, loaded TE, mesh stiffness)."""

from __future__ import annotations

import math
import sys

from gearopt.commands._shell import check_output_path, emit_json, load_pair, save_figure
from gearopt.commands._notes import defaults_line, recorded_warnings
from gearopt.config import defaulted_sections
from gearopt.errors import InputError
from gearopt.plugins import LTCA_SOLVERS


def register(sub) -> None:
    p = sub.add_parser("ltca", help="loaded tooth contact analysis: load distribution, loaded TE, mesh stiffness")
    p.add_argument("file", help="gear-pair input file (TOML)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", metavar="PATH.png", help="write k(t), the loaded TE and the load map to a PNG")
    p.add_argument("--positions", type=int, default=24, help="positions per mesh period (default 24, >= 11)")
    p.add_argument("--points", type=int, default=40, help="points per contact line (default 40, >= 2)")
    p.add_argument("--output-torque-Nm", dest="output_torque", type=float, default=None,
                   help="output torque [N·m] instead of the input file's operating point")
    p.add_argument("--model", default=None,
                   help="stiffness model: fe (3-D FE influence, cached), potential_energy (the slice model) or "
                        "iso6336; default the input's [ltca] model (fe)")
    p.add_argument("--fe-mesh", dest="fe_mesh", default=None,
                   help="model fe: the FE mesh, loop (the default, the optimisation loop's) or standard (the "
                        "referee) or fine (NGSolve-checked); default the input's [ltca] fe_mesh (loop)")
    solvers = [f"{n} ({d})" for n, d in LTCA_SOLVERS.describe().items()]
    p.add_argument("--solver", default="fast", help=", ".join(solvers[:-1]) + " or " + solvers[-1])
    p.add_argument("--hertz", default="linearised", help="Hertz contact compliance: linearised (default) or iterated")
    p.add_argument("--plot-shafts", dest="plot_shafts", metavar="PATH.png",
                   help="with [shafts]: write the deflected shafts (gear faces, bearings, reactions) to a PNG")
    p.set_defaults(run=run)


def _validate(args) -> None:
    from gearopt.ltca import HERTZ_MODES, MODELS

    if args.positions < 11:
        raise InputError("--positions", args.positions, "an integer >= 11 (mesh orders 1..5 need 11 samples)")
    if args.points < 2:
        raise InputError("--points", args.points, "an integer >= 2")
    if args.positions * args.points > 200000:
        raise InputError("--positions × --points", args.positions * args.points, "<= 200000 grid points per pair")
    t = args.output_torque
    if t is not None and not (math.isfinite(t) and t > 0):
        raise InputError("--output-torque-Nm", t, "a finite torque > 0", "N·m")
    if args.model is not None and args.model not in MODELS + ("fe",):
        raise InputError("--model", args.model, "one of " + ", ".join(MODELS + ("fe",)))
    from gearopt.fe.mesh3d import FE_MESHES

    if args.fe_mesh is not None and args.fe_mesh not in FE_MESHES:
        raise InputError("--fe-mesh", args.fe_mesh, "one of " + ", ".join(FE_MESHES))
    LTCA_SOLVERS.check(args.solver, key="--solver")
    if args.hertz not in HERTZ_MODES:
        raise InputError("--hertz", args.hertz, "one of " + ", ".join(HERTZ_MODES))
    check_output_path(args.plot, "--plot")
    check_output_path(args.plot_shafts, "--plot-shafts")


def ltca_report(res, warnings=(), defaulted=(), system=None) -> dict:
    """The JSON of ``gearopt ltca`` (boundary units in the keys): the figures, ``warnings`` (a peak
    pressure above the static capacity, a stiffness model outside its validated range, ...),
    ``defaulted_sections`` (the sections the file leaves at their defaults) and with ``system`` (the
    shafts' :class:`~gearopt.shafts.SystemMisalignment`) its misalignments, bearing reactions and
    iterations."""
    from gearopt.outputspec import to_boundary

    out = res.summary()
    if system is not None:
        out.update(system.summary())
        out["shaft_iteration_history"] = [{"in_plane_um": a * 1e6, "out_of_plane_um": b * 1e6,
                                           "centre_of_load_mm": c * 1e3} for a, b, c in system.history]
    out.update(to_boundary(res, ("pinion_angle", "mesh_stiffness", "tangent_stiffness", "loaded_te", "unloaded_te",
                                 "contact_length")))
    out.update({
        "model": res.model,
        "solver": res.solver,
        "solver_fallback_positions": list(res.solver_fallback),
        "separation_source": res.separation_source,
        "warnings": list(dict.fromkeys([*res.warnings, *warnings])),
        "defaulted_sections": list(defaulted),
    })
    from gearopt.blank import bore_note

    note = bore_note(res.bores)
    out["notes"] = [note] if note else []
    return out


def run(args) -> int:
    _validate(args)
    from gearopt.geometry import operating_point, pair_geometry
    from gearopt.ltca import plot_mesh_cycle
    from gearopt.ltca.system import system_cycle

    inp = load_pair(args.file)
    if args.fe_mesh is not None:
        from dataclasses import replace

        inp = replace(inp, ltca=replace(inp.ltca, fe_mesh=args.fe_mesh))
    geom = pair_geometry(inp)
    if args.output_torque is not None:
        op = operating_point(inp, geom, input_torque=args.output_torque / geom.gear_ratio)
    else:
        op = operating_point(inp, geom)
    if args.plot_shafts and not inp.shafts.given:
        raise InputError("--plot-shafts", args.plot_shafts, "an input file with [shafts.pinion] or [shafts.gear]",
                         reason="there are no shafts to draw")
    with recorded_warnings() as warns:  # with [shafts]: the misalignment iterated with the load distribution
        sc = system_cycle(inp, geom, op, n_positions=args.positions, n_points=args.points, model=args.model,
                          solver=args.solver, hertz=args.hertz)
    res, system = sc.ltca, sc.system
    sections = ("modifications", "errors", "ltca")
    rep = ltca_report(res, warns, defaulted_sections(inp, sections), system)
    if res.model == "fe":  # one line on stderr: did the FE cache serve, and where is it
        from gearopt.fe.cache import describe_pair_report, last_pair_report

        fe_rep = last_pair_report()
        rep["fe_cache"] = fe_rep
        rep["fe_mesh"] = inp.ltca.fe_mesh
        print(f"gearopt ltca: {describe_pair_report(fe_rep)}", file=sys.stderr)
    if args.plot:
        save_figure(plot_mesh_cycle(res), args.plot)
    if args.plot_shafts:
        from gearopt.shafts import system_models
        from gearopt.shafts.plot import plot_shafts

        save_figure(plot_shafts(system, system_models(inp, geom), inp.shafts, title=inp.name), args.plot_shafts)
    if args.json:
        emit_json(rep)
    else:
        model = f"fe, {inp.ltca.fe_mesh} mesh" if res.model == "fe" else res.model
        print(f"gearopt ltca: {inp.name}  ({model}, {res.solver}, separations: {res.separation_source})")
        note = defaults_line(inp, sections)
        if note:
            print("  " + note)
        if system is not None:
            print(f"  shafts: misalignment in plane {system.in_plane * 1e6:.3f} µm, out of plane "
                  f"{system.out_of_plane * 1e6:.3f} µm (added to [errors]), {system.iterations} LTCA solves, centre of "
                  f"load {'settled' if system.converged else 'NOT settled'} within "
                  f"{1e-3 * system.face_width * 1e3:.3g} mm")
        if res.solver_fallback:
            print(f"  note: the fast solver handed positions {list(res.solver_fallback)} to Clarabel (not converged)")
        for note in rep["notes"]:
            print(f"  note: {note}")
        for k, v in rep.items():
            if isinstance(v, float):
                print(f"  {k:<40} {v:>14.6g}")
            elif isinstance(v, list) and v and all(isinstance(x, bool) for x in v):
                print(f"  {k:<40} " + " ".join("yes" if x else "no" for x in v))
            elif isinstance(v, list) and v and all(isinstance(x, (int, float)) for x in v):
                print(f"  {k:<40} " + " ".join(f"{x:.4g}" for x in v))
        print(res.to_frame().to_string(index=False, float_format=lambda x: f"{x:.5g}"))
    return 0
