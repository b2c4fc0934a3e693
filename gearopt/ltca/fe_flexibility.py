"""The LTCA's flexibility from the 3-D FE (``[ltca] model = "fe"``): the FE influence of both gears
(:mod:`gearopt.fe.ltca_fe`, cached on disk by :mod:`gearopt.fe.cache`) mapped onto the points of
an LTCA grid, with the mesh set by the ``[ltca]`` keys, and the process's memo of the mapped F.

The FE modules produce the influence coefficients; this module is their consumer on the LTCA
side (the QPs with the dense F are :func:`gearopt.ltca.qp_dense.solve_dense_positions`).
"""

from __future__ import annotations

import hashlib
import pickle
import threading
from collections import OrderedDict

import numpy as np

from gearopt.fe.cache import cache_folder, entry_hash, note_memory_hit
from gearopt.fe.ltca_fe import (DEFAULT_ROLL_POINTS, flank_grids, gear_bodies, masked_structural, neighbour_teeth,
                                pair_influence, structural_between)
from gearopt.fe.mesh3d import MeshSpec
from gearopt.ltca.flexibility import segment_fraction

#: Bytes of mapped F (:func:`fe_structural`) the process keeps, the most recently used first
#: (24 × 40 on the seed pair: 2.8 MB an entry; a larger entry than this is not kept).
MAPPED_MEMO_BYTES = 256 * 2**20
_mapped: OrderedDict = OrderedDict()
_mapped_lock = threading.Lock()
#: (bodies, flank grids, entry hashes) of the last macro-geometries (:func:`_bodies_of`)
_BODIES: "OrderedDict[str, tuple]" = OrderedDict()


def _bodies_of(inp, geom, spec, n_roll, n_face):
    """(:func:`~gearopt.fe.ltca_fe.gear_bodies`, :func:`~gearopt.fe.ltca_fe.flank_grids`, the two
    entries' :func:`gearopt.fe.cache.entry_hash`) of a design, kept per process by the SHA-256 of what they are computed from (the pair
    geometry, the pinion's and gear's input sections, the operating point's and the ``[shafts]``
    sections — the default bore is the shaft seat for the file's torque, :func:`gearopt.blank.pair_bores`
    — the mesh spec and the flank grid's size): the designs of a DOE over flank modifications share them."""
    try:
        key = hashlib.sha256(pickle.dumps((geom, inp.pinion, inp.gear, getattr(inp, "operating", None),
                                           getattr(inp, "shafts", None), spec, int(n_roll), int(n_face)),
                                          protocol=pickle.HIGHEST_PROTOCOL)).hexdigest()
    except (pickle.PicklingError, TypeError, AttributeError):  # not keyable: computed afresh
        key = None
    with _mapped_lock:
        hit = _BODIES.get(key) if key is not None else None
    if hit is not None:
        return hit
    bodies = gear_bodies(inp, geom)
    rhos, z = flank_grids(geom, n_face, n_roll)
    value = (bodies, rhos, z, tuple(entry_hash(bd, rho, z, spec) for bd, rho in zip(bodies, rhos)))
    if key is not None:
        with _mapped_lock:
            _BODIES[key] = value
            while len(_BODIES) > 8:
                _BODIES.popitem(last=False)
    return value


def _grid_digest(geom, grid, points) -> str:
    """SHA-256 of what the mapping of the FE onto the LTCA points depends on besides the FE:
    the points' roll distances, face positions and pair offsets, the face width, the length of
    the line of action and the points mapped (``points`` bool or None: all)."""
    h = hashlib.sha256()
    for a in (grid.roll, grid.face, grid.pair_offset):
        a = np.ascontiguousarray(a, dtype=np.float64)
        h.update(repr(a.shape).encode())
        h.update(a.tobytes())
    h.update(f"{float(geom.effective_face_width).hex()} {float(geom.line_of_action_length).hex()}".encode())
    h.update(b"all" if points is None else np.packbits(points).tobytes())
    return h.hexdigest()


def input_mesh_spec(inp, geom, grid) -> MeshSpec:
    """The FE mesh of the input's ``[ltca]`` keys for an LTCA grid: ``fe_mesh``'s
    :meth:`~gearopt.fe.mesh3d.MeshSpec.preset` with :func:`~gearopt.fe.ltca_fe.neighbour_teeth` of
    ``fe_neighbour_teeth`` teeth each side, scaled by ``fe_refinement``."""
    lt = getattr(inp, "ltca", None)
    ref = float(getattr(lt, "fe_refinement", 1.0) or 1.0)
    ns = neighbour_teeth(geom, grid, int(getattr(lt, "fe_neighbour_teeth", MeshSpec.n_side)))
    return MeshSpec.preset(str(getattr(lt, "fe_mesh", "loop")), ns, geom.overlap_ratio, ref)


def fe_structural(inp, geom, grid, *, spec: MeshSpec | None = None, n_roll: int = DEFAULT_ROLL_POINTS,
                  cache_dir=None, mask=None, decouple: bool = True):
    """(F_struct (n_pos, N, N) [m/N], cache status) of the LTCA grid for the input's design: the
    mesh is ``[ltca] fe_mesh``'s :meth:`~gearopt.fe.mesh3d.MeshSpec.preset` with
    :func:`~gearopt.fe.ltca_fe.neighbour_teeth` of ``[ltca] fe_neighbour_teeth``
    teeth on each side, scaled by ``[ltca] fe_refinement``, the cache folder
    ``[ltca] fe_cache_dir`` (else :func:`gearopt.fe.cache.cache_folder`'s default). With ``mask``
    (n_pos, n_pairs, n_pts) the points that are not potential contacts are decoupled
    (:func:`~gearopt.fe.ltca_fe.masked_structural`) unless ``decouple`` is False (then F is mapped
    on those points as well but returned as kept, read-only: the dense solvers take the potential contacts only).

    The mapped F depends only on the two FE entries and the grid, not on the micro-geometry,
    errors or load: it is computed between the points in the zone of action
    (:func:`gearopt.ltca.flexibility.segment_fraction` > 0, which holds every design's potential
    contacts) and the process keeps the last ones (up to :data:`MAPPED_MEMO_BYTES`), keyed by
    the cache folder, the two entries' key hashes (:func:`gearopt.fe.cache.entry_hash`: macro-geometry,
    material, mesh, flank grid, format) and :func:`_grid_digest`. The designs of a DOE after the
    first in a process therefore neither read the cache entries nor interpolate again (status
    "memory"); only each design's mask is applied (with ``decouple``, in a copy)."""
    lt = getattr(inp, "ltca", None)
    if spec is None:
        spec = input_mesh_spec(inp, geom, grid)
    if cache_dir is None:
        cache_dir = getattr(lt, "fe_cache_dir", None)
    points = None
    if mask is not None:
        mask = np.asarray(mask, bool)
        points = segment_fraction(geom, grid) > 0
        points = points if not np.any(mask & ~points) else points | mask
    bodies, rhos, z, hashes = _bodies_of(inp, geom, spec, n_roll, grid.face.size)
    key = (str(cache_folder(cache_dir).resolve()), hashes, _grid_digest(geom, grid, points))
    with _mapped_lock:
        F = _mapped.get(key)
        if F is not None:
            _mapped.move_to_end(key)
    if F is not None:
        status = ("memory", "memory")
        note_memory_hit(key[0])  # for the CLI's cache line (gearopt.fe.cache.last_pair_report)
    else:
        pi = pair_influence(inp, geom, grid.face.size, spec=spec, n_roll=n_roll, cache_dir=cache_dir, bodies=bodies)
        F = structural_between(pi, geom, grid, points)
        F.setflags(write=False)
        status = pi.status
        with _mapped_lock:
            _mapped[key] = F
            while sum(a.nbytes for a in _mapped.values()) > MAPPED_MEMO_BYTES:
                _mapped.popitem(last=False)
    return (F if mask is None or not decouple else masked_structural(F, mask)), status


def clear_memo() -> None:
    """Forget the mapped F this process keeps (:data:`MAPPED_MEMO_BYTES`; for benchmarks and tests
    that time or check the mapping itself)."""
    with _mapped_lock:
        _mapped.clear()
