"""The ``[study]`` section of the input file: design variables, objectives, constraints, load
cases and the settings of the DOE and the optimiser.

Everything here is in file units: a design variable names a key of the input file by its dotted
path (``"modifications.pinion.tip_relief.amount_um"``, ``"pair.helix_angle_deg"``) and its bounds
are in that key's unit, so a design is the base file with some values replaced and validated by
the same :func:`gearopt.config.parse_input` as any input (one validation path).

Example::

    [study]
    seed = 1
    helix_rule = "center_distance_follows"

    [study.variables.tip_relief_pinion_um]
    key = "modifications.pinion.tip_relief.amount_um"
    lower = 0.0
    upper = 20.0
    levels = 3

    [study.objectives.te]
    output = "loaded_te_peak_to_peak_um"
    sense = "min"

    [study.constraints.contact]
    output = "transverse_contact_ratio"
    ge = 1.2

    [study.load_cases.half_load]
    weight = 0.5
    set = { "operating.output_torque_Nm" = 1.05 }

This module imports only :mod:`gearopt.inputspec` and :mod:`gearopt.errors` (no import cycle
with :mod:`gearopt.config`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

from gearopt.fe.mesh3d import FE_MESHES
from gearopt.errors import InputError
from gearopt.dynamics.guards import check_collocation_size
from gearopt.inputspec import ParseContext, parse_section
from gearopt.inputspec import key as spec  # a field of VariableInput is called `key`
from gearopt.plugins import FRICTION_LAWS  # the names only: no friction module imported
from gearopt.study.budget import N_STATES
from gearopt.study.methods import DOE_PLANS, OPTIMISERS, REFINEMENTS, in_words

#: Rules for what stays fixed when the helix angle changes (see gearopt.study.variables).
HELIX_RULES = ("center_distance_follows", "center_distance_fixed_shift", "center_distance_fixed_module")

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
#: a dotted key path, a part may index a list of tables: shafts.pinion.bearings[1].radial_stiffness_N_per_m
_KEY_PATH = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\[\d+\])?(\.[A-Za-z_][A-Za-z0-9_]*(\[\d+\])?)+$")


@dataclass(frozen=True)
class VariableInput:
    """[study.variables.NAME]: one design variable, in the unit of the key it sets."""

    key: str = spec(kind=str, doc="dotted path of the input key the variable sets, e.g. 'pair.helix_angle_deg'")
    lower: float = spec(doc="lower bound, in the key's unit")
    upper: float = spec(doc="upper bound, in the key's unit")
    also: tuple = spec((), parse=lambda v, p, c: _parse_keys(v, p),
                       doc="other keys set to the same value (one relief on both gears)")
    levels: int = spec(3, kind=int, ge=2, le=101, doc="levels for a full-factorial DOE")
    integer: bool = spec(False, kind=bool, doc="round to an integer (numbers of teeth)")

    def validate(self, path: str) -> None:
        if not self.upper > self.lower:
            raise InputError(f"{path}.upper", self.upper, f"a number > lower = {self.lower:g}")
        if not _KEY_PATH.match(self.key):
            raise InputError(f"{path}.key", self.key, "a dotted key path such as 'pair.helix_angle_deg'")
        if self.key.startswith("study."):
            raise InputError(f"{path}.key", self.key, "a key outside [study]")


@dataclass(frozen=True)
class ObjectiveInput:
    """[study.objectives.NAME]: an output to minimise (or maximise)."""

    output: str = spec(kind=str, doc="name of an output column, e.g. 'loaded_te_peak_to_peak_um'")
    sense: str = spec("min", kind=str, choices=("min", "max"))
    weight: float = spec(1.0, gt=0, le=1e12, doc="weight in the scalarised objective")
    scale: float = spec(1.0, gt=0, le=1e30, doc="divisor that makes the objective O(1) in the scalarised sum")


@dataclass(frozen=True)
class ConstraintInput:
    """[study.constraints.NAME]: a bound on an output (``ge`` and/or ``le``), in its unit."""

    output: str = spec(kind=str)
    ge: float | None = spec(optional=True, doc="output >= ge")
    le: float | None = spec(optional=True, doc="output <= le")

    def validate(self, path: str) -> None:
        if self.ge is None and self.le is None:
            raise InputError(f"{path}.ge / {path}.le", None, "at least one of ge, le")
        if self.ge is not None and self.le is not None and not self.le >= self.ge:
            raise InputError(f"{path}.le", self.le, f"a number >= ge = {self.ge:g}")


@dataclass(frozen=True)
class LoadCaseInput:
    """[study.load_cases.NAME]: keys set on top of the design (a duty-cycle point) and its weight."""

    weight: float = spec(1.0, gt=0, le=1e12, doc="share of the duty cycle (normalised over the cases)")
    set: tuple = spec((), parse=lambda v, p, c: _parse_changes(v, p), doc="dotted key -> value")


@dataclass(frozen=True)
class ToleranceInput:
    """[study.tolerances.NAME]: production scenarios of an input key (a misalignment, an axis
    deviation, a pitch class, ...): every design is evaluated on the cross product of the load
    cases and the scenarios of all tolerances, each scenario with equal weight."""

    key: str = spec(kind=str, doc="dotted path of the input key the tolerance sets, e.g. "
                                  "'errors.misalignment_in_plane_um'")
    values: tuple = spec((), parse=lambda v, p, c: _parse_values(v, p), doc="the scenario values, in the key's unit")
    lower: float | None = spec(optional=True, doc="lowest value (with upper and samples, instead of values)")
    upper: float | None = spec(optional=True, doc="highest value")
    samples: int = spec(3, kind=int, ge=1, le=101, doc="evenly spaced values from lower to upper")

    def validate(self, path: str) -> None:
        if not re.match(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)+$", self.key) or self.key.startswith("study."):
            raise InputError(f"{path}.key", self.key, "a dotted key path outside [study]")
        ranged = self.lower is not None or self.upper is not None
        if bool(self.values) == ranged:
            raise InputError(f"{path}.values / {path}.lower", None, "either values = [...] or lower, upper (and samples)")
        if ranged and (self.lower is None or self.upper is None or not self.upper >= self.lower):
            raise InputError(f"{path}.upper", self.upper, f"a number >= lower = {self.lower}")

    @property
    def scenario_values(self) -> tuple:
        if self.values:
            return tuple(self.values)
        if self.samples == 1:
            return (0.5 * (self.lower + self.upper),)
        return tuple(float(self.lower + (self.upper - self.lower) * i / (self.samples - 1)) for i in range(self.samples))


def _parse_values(value: Any, path: str) -> tuple:
    ok = isinstance(value, list) and value and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)
    if not ok:
        raise InputError(path, value, "a non-empty list of finite numbers in the key's unit")
    return tuple(float(v) for v in value)


@dataclass(frozen=True)
class DoeInput:
    """[study.doe]: the design of experiments."""

    method: str = spec("lhs", kind=str, choices=DOE_PLANS.names())
    samples: int = spec(16, kind=int, ge=1, le=1_000_000, doc="number of designs (LHS, Sobol)")


@dataclass(frozen=True)
class OptimiseInput:
    """[study.optimise]: the global optimiser, its local refinement and the Pareto sweep."""

    method: str = spec("differential_evolution", kind=str,
                       parse=lambda v, p, c: _parse_method(v, p, OPTIMISERS),
                       doc="global optimiser: " + in_words(OPTIMISERS, ("gradient",)))
    maxiter: int = spec(10, kind=int, ge=1, le=100000, doc="generations (DE) or iterations")
    popsize: int = spec(5, kind=int, ge=2, le=1000, doc="DE population per variable")
    tol: float = spec(1e-3, ge=1e-12, le=1, doc="relative tolerance of the optimiser")
    refine: str = spec("nelder_mead", kind=str,
                       parse=lambda v, p, c: _parse_method(v, p, REFINEMENTS),
                       doc="local refinement from the best point found: " + in_words(REFINEMENTS, ("pattern",)))
    refine_maxiter: int = spec(40, kind=int, ge=1, le=100000)
    refine_starts: int = spec(2, kind=int, ge=1, le=64,
                              doc="Nelder-Mead runs advanced in lock-step, each step's points evaluated as one "
                                  "parallel batch: from the best point found and the next best distinct DOE/DE "
                                  "designs; each run has refine_maxiter evaluations, the best run wins")
    from_doe: bool = spec(True, kind=bool, doc="start from the best DOE design when results exist")
    pareto: tuple = spec((), parse=lambda v, p, c: _parse_pair_of_names(v, p),
                        doc="two objective names for a Pareto front; empty for none")
    pareto_method: str = spec("weighted", kind=str, choices=("weighted", "epsilon"))
    pareto_points: int = spec(5, kind=int, ge=2, le=200)
    gradient_starts: int = spec(3, kind=int, ge=1, le=64,
                                doc="method gradient: SLSQP runs in lock-step from the best distinct DOE designs")
    smoothing_um: float = spec(0.005, gt=0, le=10, doc="method gradient: log-sum-exp temperature of the maxima and "
                                                       "peak-to-peaks of the TE samples [µm] (the surrogate the "
                                                       "gradient method minimises; records keep the exact values)")


@dataclass(frozen=True)
class ResolutionInput:
    """[study.resolution]: how finely each design is computed (the cost of one evaluation)."""

    n_positions: int = spec(24, kind=int, ge=8, le=4096, doc="LTCA positions per mesh period")
    n_points: int = spec(20, kind=int, ge=2, le=400, doc="LTCA points per contact line",
                         why="k(t) converges at 20-40 points per line (studies/ltca_convergence.py); the "
                             "dense flexibility blocks cost n_points² each, so 1000 points take minutes per design")
    n_orders: int = spec(3, kind=int, ge=1, le=50,
                         doc="mesh orders in the harmonics' RMS (orders 1..3 are always reported)")
    n_intervals: int = spec(24, kind=int, ge=4, le=2000, doc="collocation intervals per period (dynamics)")
    degree: int = spec(3, kind=int, ge=1, le=9, doc="collocation degree (dynamics)")
    friction_law: str = spec("xu_kahraman", kind=str,
                             doc="friction law (gearopt.plugins.FRICTION_LAWS): " + in_words(FRICTION_LAWS))
    friction_loop: bool = spec(True, kind=bool, doc="close the friction loop in the periodic dynamics")

    def validate(self, path: str) -> None:
        check_collocation_size(N_STATES, self.n_intervals, self.degree)  # at reading, not per design
        FRICTION_LAWS.check(self.friction_law, key=f"{path}.friction_law")


@dataclass(frozen=True)
class VerifyInput:
    """[study.verify]: after the optimisation, the best distinct designs evaluated again with a
    higher-fidelity stiffness model, compared and ranked again (gearopt.study.verify)."""

    model: str = spec("fe", kind=str, choices=("fe", "potential_energy", "iso6336"),
                      doc="the [ltca] model the designs are evaluated again with")
    designs: int = spec(3, kind=int, ge=1, le=100, doc="how many of the best distinct designs (by merit)")
    fe_mesh: str = spec("standard", kind=str, choices=FE_MESHES,
                        doc="model fe: the FE mesh of the verification (standard, the referee, by default; the "
                            "study's own default model is the FE on the loop mesh)")


@dataclass(frozen=True)
class StudyInput:
    """[study]: a design study on the pair described by the rest of the file.

    ``variables``, ``objectives``, ``constraints`` and ``load_cases`` are tuples of
    ``(name, section)`` pairs in file order.
    """

    seed: int = spec(0, kind=int, ge=0, le=2 ** 32 - 1, doc="seed of the DOE and of the optimiser")
    helix_rule: str = spec("center_distance_follows", kind=str, choices=HELIX_RULES,
                          doc="what stays fixed when pair.helix_angle_deg is a variable")
    aggregate: str = spec("weighted", kind=str, choices=("weighted", "worst", "mean_plus_std"),
                         doc="combine load cases (and tolerance scenarios) by their weights, take the worst "
                             "case, or the weighted mean plus robust_k standard deviations")
    robust_k: float = spec(2.0, ge=0, le=10, doc="aggregate mean_plus_std: the number of standard deviations")
    accept_unstable: bool = spec(False, kind=bool,
                                 doc="record designs whose periodic orbit is unstable (largest |Floquet "
                                     "multiplier| > 1) as ok instead of failed")
    design_timeout_s: float | None = spec(ge=1, le=1e7, optional=True,
                                          doc="wall time one design may take before it is recorded as failed "
                                              "with reason 'timeout'; default 50 × the design's estimated cost "
                                              "(gearopt.study.budget), 120 s to 3600 s")
    max_cpu_hours: float = spec(1.0, ge=1e-3, le=1e6,
                                doc="budget of a DOE or optimisation run: refused before it starts when its new "
                                    "designs × the estimated cost per design exceed it (gearopt.study.budget)")
    variables: tuple = spec((), parse=lambda v, p, c: _parse_named(VariableInput, v, p, c))
    objectives: tuple = spec((), parse=lambda v, p, c: _parse_named(ObjectiveInput, v, p, c))
    constraints: tuple = spec((), parse=lambda v, p, c: _parse_named(ConstraintInput, v, p, c))
    load_cases: tuple = spec((), parse=lambda v, p, c: _parse_named(LoadCaseInput, v, p, c))
    tolerances: tuple = spec((), parse=lambda v, p, c: _parse_named(ToleranceInput, v, p, c))
    stages: tuple = spec((), parse=lambda v, p, c: _parse_stages(v, p),
                         doc="stages to run besides those the objectives need (for the report)")
    doe: DoeInput = spec(kind=DoeInput, default_factory=DoeInput)
    optimise: OptimiseInput = spec(kind=OptimiseInput, default_factory=OptimiseInput)
    resolution: ResolutionInput = spec(kind=ResolutionInput, default_factory=ResolutionInput)
    verify: VerifyInput = spec(kind=VerifyInput, optional=True,
                               doc="re-evaluate the best designs with another stiffness model (none when left out)")

    def validate(self, path: str) -> None:
        names = [n for n, _ in self.objectives]
        for nm in self.optimise.pareto:
            if nm not in names:
                raise InputError(f"{path}.optimise.pareto", list(self.optimise.pareto),
                                 "two names of [study.objectives] tables: " + ", ".join(names))
        keys = [k for _, v in self.variables for k in (v.key, *v.also)]
        for k in set(keys):
            if keys.count(k) > 1:
                raise InputError(f"{path}.variables", k, "each key set by one variable only")


def _parse_named(cls, value: Any, path: str, ctx: ParseContext) -> tuple:
    if not isinstance(value, dict):
        raise InputError(path, value, f"a table of named tables [{path}.NAME]")
    out = []
    for name, table in value.items():
        if not _NAME.match(name):
            raise InputError(f"{path}.{name}", name, "a name of letters, digits and '_'")
        out.append((name, parse_section(cls, table, f"{path}.{name}", ctx)))
    return tuple(out)


def _parse_changes(value: Any, path: str) -> tuple:
    if not isinstance(value, dict):
        raise InputError(path, value, "a table of dotted keys and values, e.g. "
                                      "{ \"operating.output_torque_Nm\" = 1.05 }")
    out = []
    for k, v in value.items():
        if "." not in k or k.startswith("study."):
            raise InputError(f"{path}.{k}", v, "a dotted key outside [study], e.g. 'operating.output_torque_Nm'")
        if isinstance(v, float) and not math.isfinite(v):
            raise InputError(f"{path}.{k}", v, "a finite number")
        out.append((k, v))
    return tuple(out)


def _parse_method(value: Any, path: str, registry) -> str:
    """An optimiser name of ``registry`` in its one spelling (snake_case); "nelder-mead" is read as
    "nelder_mead"; an unknown one is an InputError on ``path`` with the names and the nearest."""
    if not isinstance(value, str):
        raise InputError(path, value, registry.allowed())
    return registry.check(value, key=path)


def _parse_pair_of_names(value: Any, path: str) -> tuple:
    if not (isinstance(value, list) and len(value) == 2 and all(isinstance(v, str) for v in value)
            and value[0] != value[1]):
        raise InputError(path, value, "a list of two different objective names")
    return tuple(value)


#: The stages of the chain, in order (gearopt.study.evaluate runs them).
STAGE_NAMES = ("geometry", "tca", "ltca", "friction", "dynamics", "rating")


def _parse_stages(value: Any, path: str) -> tuple:
    if not (isinstance(value, list) and all(v in STAGE_NAMES for v in value)):
        raise InputError(path, value, "a list of stage names from " + ", ".join(STAGE_NAMES))
    return tuple(value)


def _parse_keys(value: Any, path: str) -> tuple:
    ok = isinstance(value, list) and all(
        isinstance(v, str) and _KEY_PATH.match(v)
        and not v.startswith("study.") for v in value)
    if not ok:
        raise InputError(path, value, "a list of dotted key paths outside [study]")
    return tuple(value)
