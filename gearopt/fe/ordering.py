"""Fill-reducing ordering of the FE stiffness: geometric nested dissection on the node graph.

scipy's SuperLU offers only minimum-degree orderings (MMD on AᵀA + A, COLAMD), which on a 3-D
mesh of ~10⁵ DOFs leave several times the fill of a nested dissection (the ordering of METIS,
which PARDISO uses). This module computes a nested dissection from the node coordinates of the
mesh (no extra dependency): a set of nodes is split by a plane x_i = c (i = x, y or z) into the
nodes at or below c and those above; the separator is the part of the first set adjacent to the
second (a vertex separator of the graph: removing it disconnects the two); among a few cut
positions around the median of each axis the one with the smallest separator for its balance is
taken; the two parts are ordered recursively, then the separator (George 1973, "Nested dissection
of a regular finite element mesh"; the one-sided boundary separator as in Liu 1989). On a
structured hexahedral mesh the best cuts fall on planes of element faces, whose nodes are exactly
a separator.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def node_graph(K, block: int = 3):
    """The symmetric node graph (CSR, pattern only, no diagonal) of the stiffness ``K`` whose DOFs
    come in consecutive groups of ``block`` per node."""
    from scipy import sparse

    C = K.tocoo()
    n = K.shape[0] // block
    G = sparse.csr_matrix((np.ones(C.nnz, dtype=np.int8), (C.row // block, C.col // block)), shape=(n, n))
    G.sum_duplicates()
    G.setdiag(0)
    G.eliminate_zeros()
    G.data[:] = 1
    return G


@dataclass(frozen=True)
class Dissection:
    """A nested-dissection ordering and its separator tree (node units).

    perm : (n,) node perm[k] is eliminated k-th; start, end : (n_blocks,) each block (a separator or
    a leaf) is the positions [start, end) of the order, blocks sorted by start (a postorder of the
    tree: a block comes after all its descendants); parent : (n_blocks,) index of the parent block
    (−1 for the root)."""

    perm: np.ndarray
    start: np.ndarray
    end: np.ndarray
    parent: np.ndarray

    def expanded(self, block: int) -> "Dissection":
        """The same ordering of ``block`` DOFs per node (DOF block·i + c for node i)."""
        p = (block * self.perm[:, None] + np.arange(block)).ravel()
        return Dissection(p, block * self.start, block * self.end, self.parent)


def nested_dissection(G, coords, *, first_separator=None, leaf: int = 64, candidates: int = 15) -> Dissection:
    """A nested-dissection ordering (:class:`Dissection`) of the nodes of graph ``G`` (n × n CSR)
    with coordinates ``coords`` (d, n) (module docstring). ``first_separator``: nodes ordered last,
    before any cut (the seam that opens a closed ring)."""
    n = G.shape[0]
    out = np.empty(n, dtype=np.int64)
    pos = n  # the order is written from the end: separators last
    blocks = []  # (start, end, parent block id)
    rest = np.ones(n, bool)
    root = -1
    if first_separator is not None and len(first_separator):
        s = np.asarray(first_separator, dtype=np.int64)
        out[n - s.size:] = s
        pos -= s.size
        rest[s] = False
        blocks.append((pos, n, -1))
        root = 0
    stack = [(np.flatnonzero(rest), root)]
    # depth first, the later part first: every separator and leaf is written from the end at the
    # time it is popped, which gives order(below), order(above), separator for every split
    while stack:
        nodes, par = stack.pop()
        if nodes.size == 0:
            continue
        best = None
        if nodes.size > leaf:
            sub = G[nodes][:, nodes]
            for ax in range(coords.shape[0]):
                f = coords[ax, nodes]
                fs = np.sort(f)
                qs = fs[(np.linspace(0.3, 0.7, candidates) * (nodes.size - 1)).astype(np.int64)]
                for c in np.unique(qs):
                    below = f <= c
                    nb = int(below.sum())
                    if nb == nodes.size:
                        continue
                    touch = sub @ (~below).astype(np.float64)
                    sep = below & (touch > 0)
                    ns = int(sep.sum())
                    n_lo, n_hi = nb - ns, nodes.size - nb
                    if n_lo == 0:
                        continue
                    score = ns * nodes.size / (2.0 * min(n_lo, n_hi))
                    if best is None or score < best[0]:
                        best = (score, below, sep)
        if best is None:  # small, or cannot be split: a leaf
            out[pos - nodes.size: pos] = nodes
            blocks.append((pos - nodes.size, pos, par))
            pos -= nodes.size
            continue
        _, below, sep = best
        s = nodes[sep]
        if s.size == 0:  # the two parts are not connected: no separator block (an empty block
            # would sort before or after its parent by the tie of their starts), both under ``par``
            stack.append((nodes[below], par))
            stack.append((nodes[~below], par))
            continue
        out[pos - s.size: pos] = s
        blocks.append((pos - s.size, pos, par))
        pos -= s.size
        me = len(blocks) - 1
        stack.append((nodes[below & ~sep], me))
        stack.append((nodes[~below], me))
    assert pos == 0
    b = np.array(blocks, dtype=np.int64).reshape(-1, 3)
    order = np.argsort(b[:, 0], kind="stable")
    new = np.empty(order.size, dtype=np.int64)
    new[order] = np.arange(order.size)
    b = b[order]
    parent = np.where(b[:, 2] >= 0, new[np.maximum(b[:, 2], 0)], -1)
    return Dissection(out, b[:, 0].copy(), b[:, 1].copy(), parent)


def sweep_dissection(sm, K, node_xyz, *, leaf: int = 32) -> Dissection:
    """The nested dissection (:class:`Dissection`, in DOF units: 3 per node) of the stiffness ``K``
    of the sweep mesh ``sm`` (:class:`gearopt.fe.mesh3d.SectorMesh`) whose DOFs are the 3
    components of the nodes at ``node_xyz`` (3, n) [m], in that order. The cuts are planes of the
    untwisted sweep — angle (as arc length on the mean radius), radius, z — on which the
    elements' faces lie; a closed ring is first opened at its seam (the node column at θ = π,
    opposite the loaded tooth)."""
    x, y, z = node_xyz
    ph = sm.twist * z
    X = x * np.cos(ph) + y * np.sin(ph)
    Y = -x * np.sin(ph) + y * np.cos(ph)
    r = np.hypot(X, Y)
    th = np.arctan2(X, Y)
    seam = np.flatnonzero(np.abs(np.abs(th) - np.pi) < 1e-9) if sm.spec.ring else None
    G = node_graph(K)
    return nested_dissection(G, np.stack([th * r.mean(), r, z]), first_separator=seam, leaf=leaf).expanded(3)
