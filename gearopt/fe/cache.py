"""On-disk cache of FE influence coefficients, keyed by exactly what they depend on.

An entry is one gear's :class:`gearopt.fe.influence.FlankInfluence`, stored as ``<hash>.npz`` in
the cache folder, the hash being the SHA-256 of the canonical JSON of its key (the tooth
outline's bytes, teeth, base radius, face width, twist, support radius, material, the depth
factor, the mesh spec, the flank grid, the patch size and :data:`FORMAT_VERSION`); micro-geometry,
errors and load are not in it (the FE model does not depend on them).

- folder: ``cache_dir`` argument, else the ``GEAROPT_CACHE_DIR`` environment variable, else
  ``$XDG_CACHE_HOME/gearopt`` (``~/.cache/gearopt``), sub-folder ``fe-influence``;
- writes are atomic (a temporary file in the same folder, then ``os.replace``) and a build holds
  an exclusive ``fcntl`` lock on ``<hash>.lock``, so concurrent workers that need the same entry
  build it once (the others wait and then read it);
- an entry is used only if it loads, its stored key equals the expected key, the arrays have the
  expected shapes and are finite, and the SHA-256 of the matrix matches the stored checksum;
  anything else (truncated, corrupted, stale) is rebuilt and overwritten, never used.

Every build appends a line to ``builds.log`` in the folder (how tests and studies count builds
across processes).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np

#: Bump when the FE model or the stored layout changes: old entries then miss.
FORMAT_VERSION = 7  # 2: roller supports on the sector's cut faces; 3: the whole annular body; 4: its columns ≤ 22.5°;
# 5: the sector holds the teeth ±2 by default (MeshSpec.n_side), the axial patch profile (influence.PATCH_PROFILE)
# 6: the exact flank normal at the tip row (influence.flank_point; it was tilted by 11–14°)
# 7: the clamp on the bore's facets only (influence.bore_facets; a coarse ring clamped more)
ENV_VAR = "GEAROPT_CACHE_DIR"
#: Tooth elements (n_across · n_height · n_face) from which a cold pair is built in two processes.
PARALLEL_MIN_ELEMENTS = 100


def cache_folder(cache_dir=None) -> Path:
    """The folder of the FE entries (module docstring); created if missing."""
    if cache_dir is None:
        cache_dir = os.environ.get(ENV_VAR) or None
    if cache_dir is None:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        cache_dir = os.path.join(base, "gearopt")
    p = Path(cache_dir) / "fe-influence"
    p.mkdir(parents=True, exist_ok=True)
    return p


def _canon(v):
    if isinstance(v, np.ndarray):
        a = np.ascontiguousarray(v, dtype=np.float64)
        return {"sha256": hashlib.sha256(a.tobytes()).hexdigest(), "shape": list(a.shape)}
    if isinstance(v, (np.floating, float)):
        return float(v).hex()
    if isinstance(v, (np.integer, int)):
        return int(v)
    if isinstance(v, dict):
        return {str(k): _canon(x) for k, x in sorted(v.items())}
    if isinstance(v, (list, tuple)):
        return [_canon(x) for x in v]
    return v


def entry_key(body, spec, rho, z, patch) -> dict:
    """The canonical key of one gear's influence entry (module docstring)."""
    from dataclasses import asdict

    return _canon({"format": FORMAT_VERSION, "body": asdict(body), "spec": spec.key(), "rho": np.asarray(rho),
                   "z": np.asarray(z), "patch": patch})


def key_hash(key: dict) -> str:
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()


def default_patch(body, z) -> float:
    """The side Δ of the square load patch [m]: the axial spacing of the flank grid."""
    return float(z[1] - z[0]) if z.size > 1 else body.face_width / 8


def entry_hash(body, rho, z, spec, patch=None) -> str:
    """The key hash (the entry's file stem) :func:`cached_flank_influence` uses for these inputs."""
    z = np.asarray(z, float)
    return key_hash(entry_key(body, spec, np.asarray(rho, float), z, default_patch(body, z) if patch is None else patch))


def _checksum(A) -> str:
    return hashlib.sha256(np.ascontiguousarray(A, dtype=np.float64).tobytes()).hexdigest()


def _load(path: Path, key: dict, shape):
    from gearopt.fe.influence import FlankInfluence

    try:
        with np.load(path, allow_pickle=False) as d:
            meta = json.loads(str(d["meta"]))
            A, rho, z, depth = d["A"], d["rho"], d["z"], d["depth"]
    except Exception:
        return None, "unreadable"
    if meta.get("key") != key:
        return None, "stale key"
    if A.shape != shape or not np.all(np.isfinite(A)):
        return None, "bad shape"
    if meta.get("checksum") != _checksum(A):
        return None, "checksum mismatch"
    return FlankInfluence(rho=rho, z=z, A=A, depth=depth, n_dofs=int(meta["n_dofs"]),
                          n_elements=int(meta["n_elements"]), timings=dict(meta.get("timings", {}), cache="hit")), "hit"


def _write(path: Path, key: dict, fi) -> None:
    meta = json.dumps({"key": key, "checksum": _checksum(fi.A), "n_dofs": fi.n_dofs, "n_elements": fi.n_elements,
                       "timings": {k: v for k, v in fi.timings.items()}})
    fd, tmp = tempfile.mkstemp(prefix=path.stem + ".", suffix=".tmp.npz", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(f, A=fi.A, rho=fi.rho, z=fi.z, depth=fi.depth, meta=np.array(meta))
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def cached_flank_influence(body, rho, z, spec, *, patch=None, cache_dir=None, use_cache: bool = True,
                           label: str | None = None):
    """:func:`gearopt.fe.influence.flank_influence` through the cache. Returns (FlankInfluence,
    status) with status "hit", "built" or "built (<why the entry was rejected>)". ``label``: the
    build's progress bar (on a terminal)."""
    import fcntl

    from gearopt.fe.influence import flank_influence

    rho = np.asarray(rho, float)
    z = np.asarray(z, float)
    patch = default_patch(body, z) if patch is None else patch
    if not use_cache:
        return flank_influence(body, rho, z, spec, patch=patch, label=label), "built (cache off)"
    folder = cache_folder(cache_dir)
    key = entry_key(body, spec, rho, z, patch)
    h = key_hash(key)
    path = folder / f"{h}.npz"
    shape = (2 * spec.n_side + 1, rho.size, z.size, rho.size, z.size)
    if path.exists():
        fi, why = _load(path, key, shape)
        if fi is not None:
            return fi, why
    with open(folder / f"{h}.lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            why = "missing"
            if path.exists():  # another worker may have built it while we waited
                fi, why = _load(path, key, shape)
                if fi is not None:
                    return fi, why
            fi = flank_influence(body, rho, z, spec, patch=patch, label=label)
            _write(path, key, fi)
            with open(folder / "builds.log", "a") as log:
                log.write(f"{h} {os.getpid()} {why}\n")
            return fi, "built" if why == "missing" else f"built ({why})"
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def _parallel_ok() -> bool:
    """Two worker processes are worth starting: at least 2 CPUs for this process and it is not
    itself a daemonic worker (a pool or Dask worker process may not have children)."""
    import multiprocessing as mp

    try:
        n_cpu = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        n_cpu = os.cpu_count() or 1
    return n_cpu >= 2 and not mp.current_process().daemon


def _missing(args) -> bool:
    """No valid cache entry for one gear's build arguments (:func:`_build_entry`'s)."""
    bd, rho, zz, sp, cache_dir, _ = args
    patch = float(zz[1] - zz[0]) if zz.size > 1 else bd.face_width / 8
    key = entry_key(bd, sp, rho, zz, patch)
    path = cache_folder(cache_dir) / f"{key_hash(key)}.npz"
    shape = (2 * sp.n_side + 1, rho.size, zz.size, rho.size, zz.size)
    return not path.exists() or _load(path, key, shape)[0] is None


def _build_entry(args):
    body, rho, z, spec, cache_dir, label = args
    return cached_flank_influence(body, rho, z, spec, cache_dir=cache_dir, label=label)


#: What the last :func:`cached_pair_influence` of this process did (:func:`last_pair_report`).
_LAST_PAIR: dict = {}


def last_pair_report() -> dict:
    """``{"status": [pinion, gear], "hit": bool, "folder": str, "build_s": float}`` of the last
    pair served in this process ("hit" / "built ..." / "memory" per gear; ``hit``: nothing built;
    ``build_s``: the wall time of the call), or ``{}`` before any."""
    return dict(_LAST_PAIR)


def note_memory_hit(folder) -> None:
    """Record for :func:`last_pair_report` that the pair was served from this process's memo of
    the mapped FE flexibility (:func:`gearopt.ltca.fe_flexibility.fe_structural`), not the disk."""
    _LAST_PAIR.clear()
    _LAST_PAIR.update(status=["memory", "memory"], hit=True, folder=str(folder), build_s=0.0)


def describe_pair_report(rep: dict) -> str:
    """One line for stderr: cache hit or miss, and where the cache is."""
    if not rep:
        return "FE influence: not used"
    if rep["hit"]:
        where = "this process's memo" if rep["status"][0] == "memory" else "both gears"
        return f"FE influence: cache hit ({where}) in {rep['folder']}"
    return (f"FE influence: cache miss, built ({', '.join(rep['status'])}) in {rep['build_s']:.1f} s, "
            f"stored in {rep['folder']}")


def cached_pair_influence(bodies, rhos, z, spec, *, cache_dir=None, use_cache: bool = True, parallel=None):
    """:func:`_cached_pair_influence` (below), recorded for :func:`last_pair_report`."""
    import time

    t0 = time.perf_counter()
    res = _cached_pair_influence(bodies, rhos, z, spec, cache_dir=cache_dir, use_cache=use_cache, parallel=parallel)
    status = [str(st) for _, st in res]
    _LAST_PAIR.clear()
    _LAST_PAIR.update(status=status, hit=all(st == "hit" for st in status),
                      folder=str(cache_folder(cache_dir)) if use_cache else "(cache off)",
                      build_s=time.perf_counter() - t0)
    return res


def _cached_pair_influence(bodies, rhos, z, spec, *, cache_dir=None, use_cache: bool = True, parallel=None):
    """:func:`cached_flank_influence` of both gears of a pair: [(FlankInfluence, status)] × 2.

    When both entries must be built (a cold cache) and ``parallel`` (default: at least 2 CPUs and
    not inside a daemonic worker, and a mesh of at least :data:`PARALLEL_MIN_ELEMENTS` tooth
    elements), the two builds run at once in two worker processes (spawned; one BLAS thread each),
    each through the cache's lock; if the pool cannot be started the builds run here one after the
    other. A smaller mesh (the loop mesh), where a worker's start would cost more than it saves, is
    built in two threads of this process instead (``parallel`` None, at least 2 CPUs, not a daemonic
    worker). The two gears share no factorisation (different
    geometry), so the pair's cold build takes about the slower gear's time instead of the sum."""
    z = np.asarray(z, float)
    args = [(bd, np.asarray(rho, float), z, spec, cache_dir, lab) for bd, rho, lab in zip(bodies, rhos, ("pinion", "gear"))]
    threads = False
    if parallel is None:  # a worker's start (its imports) costs ~2 s: only for meshes that take longer
        ok = _parallel_ok()
        parallel = ok and spec.n_across * spec.n_height * spec.n_face >= PARALLEL_MIN_ELEMENTS
        # smaller meshes (the loop mesh): two threads of this process — PARDISO's analysis, factorisation
        # and solves (ctypes calls, most of a build) release the GIL; seed pair 4.2-4.4 s against
        # 6.2-7.1 s one after the other
        threads = ok and not parallel
    if (parallel or threads) and use_cache and len(args) == 2 and all(_missing(a) for a in args):
        if threads:
            from concurrent.futures import ThreadPoolExecutor

            from threadpoolctl import threadpool_limits

            from gearopt.threads import blas_threads

            # the builds' own BLAS limits (flank_influence) nest inside this one: whichever thread
            # ends first cannot lift the other's, and the process's limits are restored at the end
            with threadpool_limits(limits=blas_threads()), ThreadPoolExecutor(max_workers=2) as ex:
                return list(ex.map(_build_entry, args))
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        from concurrent.futures.process import BrokenProcessPool

        try:
            with ProcessPoolExecutor(max_workers=2, mp_context=mp.get_context("spawn")) as ex:
                return list(ex.map(_build_entry, args))
        except (OSError, BrokenProcessPool):  # no pool here (the builds' own errors pass): build below
            pass
    return [cached_flank_influence(bd, rho, zz, sp, cache_dir=cd, use_cache=use_cache, label=lab)
            for bd, rho, zz, sp, cd, lab in args]
