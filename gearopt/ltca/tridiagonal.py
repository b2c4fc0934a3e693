"""Inverse of batched symmetric positive definite tridiagonal matrices (the tooth stiffnesses).

The structural compliance blocks of the LTCA are K1⁻¹ + K2⁻¹ with K the tridiagonal Pasternak
stiffness of a tooth along one contact line (:func:`gearopt.ltca.flexibility.pasternak_stiffness`:
SPD, an M-matrix), one per tooth pair and position. A dense LU inverse (``numpy.linalg.inv``)
costs O(n³) per matrix and ignores the band: 0.85 ms for 72 blocks of 16 points, 5.7 ms of 40
(measured). Here, for the factor K = L Lᵀ (L lower bidiagonal, Golub & Van Loan, *Matrix
Computations*, 4th ed., §4.3.6), the rows of X = L⁻¹ follow from X[i] = (e_i − l_{i,i−1} X[i−1]) / l_ii
(forward substitution of the identity, O(n²), batched over the matrices), and K⁻¹ = Xᵀ X (one
batched matrix product): 0.12 ms for the 72 blocks of 16 points, 2.0 ms for 40 (9x and 2.6x).
Equal to the dense inverse to rounding (≤ 1e-15 of the largest entry; tests/test_design_overhead.py).
"""

from __future__ import annotations

import numpy as np


def spd_tridiagonal_inverse(diag, off) -> np.ndarray:
    """K⁻¹ (..., n, n) of the SPD tridiagonal K with diagonal ``diag`` (..., n) and off-diagonal
    ``off`` (..., n − 1); raises numpy.linalg.LinAlgError when K is not positive definite."""
    d = np.asarray(diag, dtype=float)
    o = np.asarray(off, dtype=float)
    n = d.shape[-1]
    ld = np.empty_like(d)
    lo = np.empty_like(o)
    pv = np.empty_like(d)  # the pivots d_i − l_{i,i−1}², checked once after the recurrence
    pv[..., 0] = d[..., 0]
    with np.errstate(invalid="ignore", divide="ignore"):  # a pivot <= 0 propagates as NaN/inf: refused below
        for i in range(n):  # Cholesky: l_{i,i-1} = o_{i-1} / l_{i-1,i-1}, l_ii = √(d_i − l_{i,i-1}²)
            if i:
                np.divide(o[..., i - 1], ld[..., i - 1], out=lo[..., i - 1])
                np.subtract(d[..., i], lo[..., i - 1] ** 2, out=pv[..., i])
            np.sqrt(pv[..., i], out=ld[..., i])
    if not np.all(pv > 0):
        raise np.linalg.LinAlgError("tridiagonal matrix not positive definite")
    c = np.moveaxis(-lo / ld[..., 1:], -1, 0)[..., None]  # (n − 1, ..., 1): −l_{i,i−1} / l_ii
    inv_ld = 1.0 / ld
    X = np.zeros((n,) + d.shape)  # X[i] = row i of L⁻¹ (..., n): contiguous rows for the recurrence
    X[0, ..., 0] = inv_ld[..., 0]
    for i in range(1, n):
        np.multiply(X[i - 1], c[i - 1], out=X[i])
        X[i, ..., i] = inv_ld[..., i]
    Xb = np.moveaxis(X, 0, -2)  # (..., n, n) = L⁻¹
    return np.swapaxes(Xb, -1, -2) @ Xb


def compliance_blocks(k1, k2) -> np.ndarray:
    """K1⁻¹ + K2⁻¹ (..., n, n) [m/N] of the two teeth's tridiagonal stiffnesses ``k1``, ``k2``
    ((diag, off) each, the same shapes): both inverses in one batched call of
    :func:`spd_tridiagonal_inverse` (the recurrence's steps are shared)."""
    (d1, o1), (d2, o2) = k1, k2
    inv = spd_tridiagonal_inverse(np.stack([d1, d2]), np.stack([o1, o2]))
    return inv[0] + inv[1]
