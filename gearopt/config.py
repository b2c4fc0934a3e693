"""The gear-pair input file: TOML -> validated, frozen input dataclasses in SI units.

The file is read with :mod:`tomllib`; each section is a frozen dataclass declared with
:func:`gearopt.inputspec.key` (key name with its unit, factor to SI, bounds). Units are converted
once, here. Geometry that cannot mesh is rejected by :func:`gearopt.geometry.pair_geometry`,
which :func:`load_input` calls, so a loaded input is always a pair that meshes.

Adding a section is one field on :class:`GearPairInput`.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gearopt.errors import InputError
from gearopt.fe.mesh3d import FE_MESHES
from gearopt.inputspec import ParseContext, key, parse_section
from gearopt.study.inputs import StudyInput
from gearopt.dynamics.inputs import DynamicsInput
from gearopt.flank import ErrorsInput, ModificationsInput
from gearopt.rating.inputs import RatingInput
from gearopt.materials import MATERIALS, Material, parse_material
from gearopt.shafts.inputs import ShaftsInput, check_face_on_shafts

DEG = math.pi / 180.0
MM = 1e-3
UM = 1e-6


@dataclass(frozen=True)
class PairInput:
    """[pair]: the basic rack and the helix shared by both gears (SI: m, rad)."""

    normal_module: float = key(toml="normal_module_mm", unit="mm", scale=MM, ge=0.05, le=100,
                               doc="normal module mn",
                               why="fine-pitch gears start at 0.05 mm and no cylindrical gear has mn > 100 mm "
                                   "(ISO 54 lists 1..50 mm)")
    normal_pressure_angle: float = key(toml="normal_pressure_angle_deg", unit="deg", scale=DEG,
                                       ge=10, le=35, doc="normal pressure angle αn of the basic rack")
    helix_angle: float = key(toml="helix_angle_deg", unit="deg", scale=DEG, ge=0, lt=45,
                             doc="reference helix angle β")
    center_distance: float | None = key(toml="center_distance_mm", unit="mm", scale=MM, gt=0, le=50000,
                                        optional=True, doc="centre distance a; default from the profile shifts")
    addendum_coefficient: float = key(1.0, gt=0, le=2, doc="ha* (addendum / mn)")
    tip_clearance_coefficient: float = key(0.25, ge=0, le=1,
                                           doc="c*; the dedendum coefficient is ha* + c*")
    tip_alteration_coefficient: float = key(0.0, ge=-1, le=0,
                                            doc="k (ISO 21771 §5.2.4): da = d + 2 mn (ha* + x + k), both gears; "
                                                "the tip shortening that restores the tip clearance of profile-shifted pairs")
    root_radius_coefficient: float = key(0.38, ge=0, le=1,
                                         doc="ρfP* (tip radius of the basic rack / mn, ISO 53 profile A 0.38): "
                                             "the radius that generates the trochoid root fillet")


@dataclass(frozen=True)
class GearInput:
    """[pinion] / [gear]: one gear of the pair (SI: m)."""

    teeth: int = key(kind=int, ge=5, le=1000, doc="number of teeth z")
    face_width: float = key(toml="face_width_mm", unit="mm", scale=MM, ge=0.01, le=2000,
                            why="from watch gears (~0.01 mm) to mill drives (~2 m)")
    profile_shift: float = key(0.0, ge=-1.5, le=2.5, doc="profile shift coefficient x")
    hand: str | None = key(kind=str, choices=("right", "left"), optional=True,
                           doc="hand of helix; may be left out when β = 0")
    bore_diameter: float | None = key(toml="bore_diameter_mm", unit="mm", scale=MM, ge=0.01, le=50000, optional=True,
                                      doc="bore (shaft seat) of the solid blank, where the stiffness models clamp it; "
                                          "left out: with [shafts.<gear>] the outer diameter of its section at "
                                          "gear_position_mm (capped at a rim of 1.2 tooth depths and 0.7 of the root "
                                          "radius), else the shaft for the gear's torque at 20 MPa nominal torsional "
                                          "stress, kept within 0.3-0.7 of the root radius and a rim of 1.2 tooth "
                                          "depths (gearopt.blank), with a note in the output",
                                      why="a bore below 0.01 mm is no bore: leave the key out for a solid blank")
    tooth_thickness_allowance: float = key(0.0, toml="tooth_thickness_allowance_um", unit="µm", scale=1e-6,
                                           ge=-2000, le=0,
                                           doc="allowance Asn of the normal tooth thickness (DIN 3967, <= 0: a "
                                               "thinner tooth); gives backlash, used by the dynamics")
    material: Material = key(MATERIALS["steel"], kind=Material, parse=parse_material)


@dataclass(frozen=True)
class OperatingInput:
    """[operating]: speed and torque (SI: rad/s, N·m). Exactly one of the torques is given."""

    input_speed: float = key(toml="input_speed_rpm", unit="rpm", scale=2 * math.pi / 60, ge=0.01, le=200000,
                             why="below 0.01 rpm the mesh is quasi-static (use ltca); above 200000 rpm "
                                 "no gear runs")
    input_torque: float | None = key(toml="input_torque_Nm", unit="N·m", ge=1e-6, le=1e8, optional=True,
                                     why="from instrument gears (µN·m) to the largest mill drives (~10 MN·m)")
    output_torque: float | None = key(toml="output_torque_Nm", unit="N·m", ge=1e-6, le=1e8, optional=True,
                                      why="from instrument gears (µN·m) to the largest mill drives (~10 MN·m)")

    def validate(self, path: str) -> None:
        given = [k for k, v in (("input_torque_Nm", self.input_torque),
                                ("output_torque_Nm", self.output_torque)) if v is not None]
        if len(given) != 1:
            shown = None if not given else {k: getattr(self, k.replace("_Nm", "")) for k in given}
            raise InputError(f"{path}.input_torque_Nm / {path}.output_torque_Nm", shown,
                             "exactly one of input_torque_Nm and output_torque_Nm", "N·m",
                             reason="both given" if len(given) == 2 else "neither given")


@dataclass(frozen=True)
class LubricantInput:
    """[lubricant]: oil properties used by the friction laws (SI: Pa·s, m)."""

    dynamic_viscosity: float = key(toml="dynamic_viscosity_mPas", unit="mPa·s", scale=1e-3, ge=0.1, le=1e5,
                                   why="from light fluids (water 1 mPa·s) to the heaviest open-gear greases",
                                   doc="dynamic viscosity η0 at the inlet temperature, ambient pressure")
    composite_roughness: float = key(toml="composite_roughness_um", unit="µm", scale=UM, ge=0, le=100,
                                     doc="composite surface roughness S (Xu-Kahraman's S)")
    friction_coefficient: float = key(0.05, ge=0, le=1,
                                      doc="μ of the 'constant' friction law (gearopt.friction)")
    lubricant_factor: float = key(1.0, gt=0, le=5,
                                  doc="XL of ISO/TR 14179-2 (1.0 for mineral oil)")


@dataclass(frozen=True)
class LtcaInput:
    """[ltca]: options of the loaded tooth contact analysis model (gearopt.ltca.flexibility)."""

    face_coupling_length: float | None = key(toml="face_coupling_length_mm", unit="mm", scale=MM, ge=0, le=1000,
                                             optional=True,
                                             doc="λ of the Pasternak coupling along the face (a point load's "
                                                 "influence decays as exp(−Δw/λ)); default the working depth "
                                                 "2ha*·mn (fitted to the FE, issue 12); 0 = independent thin slices")
    model: str = key("fe", kind=str, choices=("fe", "potential_energy", "iso6336"),
                     doc="tooth stiffness model of the LTCA: fe (default: 3-D finite-element influence "
                         "coefficients on the fe_mesh, built once per macro-geometry and cached; gearopt.fe), "
                         "potential_energy (the slice model: far cheaper to set up per macro-geometry, but within "
                         "issue 23's limits against the FE on 1 of 28 hold-out pairs; it warns with its errors), "
                         "or iso6336")
    fe_mesh: str = key("loop", kind=str, choices=FE_MESHES,
                       doc="model fe: the mesh, loop (default, the optimisation loop's: ~0.4x the DOFs of "
                           "standard and within 2.5 % of it in mean mesh stiffness on the hold-out pairs) or "
                           "standard (the referee) or fine (validated against an independent FE; "
                           "gearopt.fe.mesh3d.MeshSpec.preset)")
    fe_cache_dir: str | None = key(kind=str, optional=True,
                                   doc="folder of the FE influence cache (default $GEAROPT_CACHE_DIR, else "
                                       "~/.cache/gearopt)")
    fe_refinement: float = key(1.0, gt=0, le=4,
                               doc="scale factor of the FE element counts (1 = the default mesh)")
    fe_neighbour_teeth: int = key(2, kind=int, ge=1, le=4,
                                  doc="model fe: teeth of the FE sector on each side of the loaded tooth, the tooth "
                                      "distance up to which the FE couples the teeth of a gear; raised to the "
                                      "LTCA grid's n_pairs − 1 (every two teeth in contact at once coupled; "
                                      "studies/fe_neighbours.py)")
    body_coupling: bool = key(True, kind=bool,
                              doc="potential_energy model: couple the teeth of each gear through its body "
                                  "(blank twist, local body deformation, plate bending; gearopt.ltca.body_coupling); "
                                  "false = independent tooth pairs (no body coupling)")


@dataclass(frozen=True)
class GearPairInput:
    """The whole input file. One field per section; adding a section is one field here."""

    name: str = key(kind=str)
    pair: PairInput = key(kind=PairInput)
    pinion: GearInput = key(kind=GearInput)
    gear: GearInput = key(kind=GearInput)
    operating: OperatingInput = key(kind=OperatingInput)
    # no default oil: a file without [lubricant] is refused by what needs it (friction, rating's Rz)
    lubricant: LubricantInput | None = key(kind=LubricantInput, optional=True)
    study: StudyInput = key(kind=StudyInput, default_factory=StudyInput)
    dynamics: DynamicsInput = key(kind=DynamicsInput, default_factory=DynamicsInput)
    modifications: ModificationsInput = key(kind=ModificationsInput, default_factory=ModificationsInput)
    errors: ErrorsInput = key(kind=ErrorsInput, default_factory=ErrorsInput)
    ltca: LtcaInput = key(kind=LtcaInput, default_factory=LtcaInput)
    rating: RatingInput = key(kind=RatingInput, default_factory=RatingInput)
    shafts: ShaftsInput = key(kind=ShaftsInput, default_factory=ShaftsInput)

    @property
    def gears(self) -> tuple[GearInput, GearInput]:
        return (self.pinion, self.gear)

    def validate(self, path: str) -> None:
        check_face_on_shafts(self.shafts, (self.pinion.face_width, self.gear.face_width))
        if self.shafts.given and self.rating.shaft_arrangement_k_prime is not None:
            raise InputError("rating.shaft_arrangement_k_prime / shafts", self.rating.shaft_arrangement_k_prime,
                             "one source of method C's fsh: [rating] shaft_arrangement_k_prime (with shaft_span_mm, "
                             "shaft_offset_mm, shaft_diameter_mm) or [shafts]",
                             reason="ISO's shaft arrangement and the shaft model would both set fsh")
        if self.pair.helix_angle == 0.0:
            return
        for nm, g in (("pinion", self.pinion), ("gear", self.gear)):
            if g.hand is None:
                raise InputError(f"{nm}.hand", None, "'right' or 'left'",
                                 reason="a helical gear (helix_angle_deg > 0) needs a hand")
        if self.pinion.hand == self.gear.hand:
            raise InputError("gear.hand", self.gear.hand,
                             f"{'left' if self.pinion.hand == 'right' else 'right'} (the opposite of pinion.hand)",
                             reason="an external helical pair needs opposite hands")


#: the sections that have defaults for all of their keys (a file may leave them out)
DEFAULTED_SECTIONS = ("study", "dynamics", "modifications", "errors", "ltca")


def defaulted_sections(inp: GearPairInput, sections=DEFAULTED_SECTIONS) -> tuple[str, ...]:
    """The ``sections`` of ``inp`` that hold their defaults only (left out of the file, or given
    without a key that changes them): the commands say so in their output."""
    fields = GearPairInput.__dataclass_fields__
    return tuple(s for s in sections if getattr(inp, s) == fields[s].default_factory())


def parse_input(data: dict, base_dir: str | Path = ".", *, check_geometry: bool = True) -> GearPairInput:
    """Validate a dict (as from ``tomllib``) into a :class:`GearPairInput`.

    With ``check_geometry`` the pair is also checked to mesh (undercut, pointed tips, contact
    ratio, interference, centre distance) by building its geometry.
    """
    inp = parse_section(GearPairInput, data, "", ParseContext(Path(base_dir)))
    if check_geometry:
        from gearopt.flank import check_flank_input
        from gearopt.geometry import pair_geometry

        check_flank_input(inp, pair_geometry(inp))  # modifications/errors against the geometry
    return inp


def with_changes(inp: GearPairInput, data: dict, changes, base_dir: str | Path = ".",
                 parsed: dict | None = None) -> GearPairInput:
    """The validated input of ``data`` with ``changes`` ((dotted key, value), ... in file units)
    set, from ``inp`` = ``parse_input(data, check_geometry=False)``: only the top-level sections
    the changes touch are read again (from a copy of their table in ``data`` with the changes set,
    so each is validated exactly as :func:`parse_input` would), the others are ``inp``'s; then the
    cross-section check. Equal to ``parse_input(data with the changes, check_geometry=False)``
    (tests/test_scenario_sharing.py) at the cost of the changed sections only: the load cases and
    tolerance scenarios of one design differ in a few keys.

    ``parsed``: a dict the caller keeps over calls with the same ``inp``, ``data`` and
    ``base_dir`` (the scenarios of one design): a section is read once per distinct set of its
    changes and the calls that set it alike get the same object (3 loads × 3 misalignments: 3
    ``[operating]`` and 3 ``[errors]`` sections, not 9 of each)."""
    if not changes:
        return inp
    from gearopt.inputspec import field_name, parse_field

    mine: dict[str, list] = {}
    for k, v in changes:
        mine.setdefault(k.split(".", 1)[0], []).append((k, v))
    ctx = None
    new = {}
    for top, sets in mine.items():
        memo = (top, repr(sets))
        if parsed is not None and memo in parsed:
            new[field_name(GearPairInput, top)] = parsed[memo]
            continue
        table = {top: copy.deepcopy(data.get(top, {}))}
        for k, v in sets:
            set_key_inplace(table, k, v)  # a top-level key (name) replaces its value
        ctx = ctx or ParseContext(Path(base_dir))
        section = new[field_name(GearPairInput, top)] = parse_field(GearPairInput, top, table[top], top, ctx)
        if parsed is not None:
            parsed[memo] = section
    out = dataclasses.replace(inp, **new)
    out.validate("")
    return out


#: Largest input file read (a gear pair with its study fits in a few kB).
MAX_INPUT_BYTES = 4 * 2 ** 20


def read_toml(path: str | Path) -> dict:
    """The raw TOML dict; a file that is missing or not TOML is an InputError."""
    from gearopt.intake import check_text, shown_path

    shown = shown_path(path)
    if "\x00" in str(path):
        raise InputError("FILE", shown, "an existing TOML file", reason="the path has a NUL byte")
    p = Path(path)
    try:
        if not p.is_file():
            raise InputError("FILE", shown, "an existing TOML file",
                             reason="it is a folder" if p.is_dir() else "file not found")
        if p.stat().st_size > MAX_INPUT_BYTES:
            raise InputError("FILE", shown, f"a TOML file of at most {MAX_INPUT_BYTES // 2 ** 20} MiB",
                             reason=f"it has {p.stat().st_size} bytes")
        with p.open("rb") as fh:
            text = fh.read(MAX_INPUT_BYTES + 1).decode("utf-8")
        check_text(text, "toml", "FILE", shown, MAX_INPUT_BYTES)  # depth, key parts, digits: before tomllib
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError("FILE", shown, "a valid TOML file", reason=str(exc)) from None
    except RecursionError:
        raise InputError("FILE", shown, "a TOML file with arrays and tables nested at most a few hundred deep",
                         reason="nesting too deep to read") from None
    except (OSError, UnicodeDecodeError) as exc:  # unreadable, a name too long, or not UTF-8 text
        raise InputError("FILE", shown, "a readable UTF-8 TOML file",
                         reason=exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)) from None


def load_input(path: str | Path, *, check_geometry: bool = True) -> GearPairInput:
    """Read and validate the input file at ``path``."""
    return parse_input(read_toml(path), Path(path).parent, check_geometry=check_geometry)


#: a path component that indexes a list of the file: ``bearings[1]`` (from 0, as the messages name them)
INDEXED = re.compile(r"^(.+)\[(\d+)\]$")


def set_key_inplace(data: dict, dotted: str, value: Any) -> None:
    """Set the key at ``dotted`` (file units, e.g. ``"pair.helix_angle_deg"``, or into a list of tables
    ``"shafts.pinion.bearings[1].radial_stiffness_N_per_m"``) of the raw TOML dict ``data`` to ``value``
    in place; intermediate tables are created (list entries must exist)."""
    parts = dotted.split(".")
    node = data
    for p in parts:
        m = INDEXED.match(p)
        if m is None:
            parent, slot = node, p
        else:
            lst = node.get(m.group(1)) if isinstance(node, dict) else None
            n = len(lst) if isinstance(lst, list) else 0
            if int(m.group(2)) >= n:
                raise InputError(dotted, value, f"an index below {n} (the entries of {m.group(1)})",
                                 reason=f"{m.group(1)} has no entry {m.group(2)}")
            parent, slot = lst, int(m.group(2))
        if p is parts[-1]:
            parent[slot] = value
            return
        if isinstance(parent, dict):
            parent.setdefault(slot, {})
        node = parent[slot]
        if not isinstance(node, dict):
            raise InputError(dotted, value, "a key inside a table", reason=f"{p} is not a table")


def set_key(data: dict, dotted: str, value: Any) -> dict:
    """A deep copy of the raw TOML dict with the key at ``dotted`` set to ``value``
    (:func:`set_key_inplace` on the copy)."""
    out = copy.deepcopy(data)
    set_key_inplace(out, dotted, value)
    return out


def replace_input(data: dict, changes: dict[str, Any], base_dir: str | Path = ".",
                  *, check_geometry: bool = True) -> GearPairInput:
    """Apply ``changes`` (dotted key -> value, in file units) to the raw dict and validate."""
    for k, v in changes.items():
        data = set_key(data, k, v)
    return parse_input(data, base_dir, check_geometry=check_geometry)
