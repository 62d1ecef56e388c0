"""Small dense products written as loops: at 3x3 and 6x6 they beat a BLAS call in numba.

Also a band LU (with partial pivoting) and its solve, for the assembled iteration matrix.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_JIT = {"cache": True}


@njit(**_JIT)
def small_matmul(a, b):
    """Small dense product a b by loops (cheaper than a BLAS call at these sizes)."""
    out = np.empty((a.shape[0], b.shape[1]))
    matmul_into(a, b, out)
    return out


@njit(**_JIT)
def matmul_into(a, b, out):
    """out = a b by loops, without allocating (out must not overlap a or b).

    3x3 products are written out (constant indices compile to a quarter of the loop's
    time); the sums run in the loop's order, so both give the same bits.
    """
    n, m, p = a.shape[0], a.shape[1], b.shape[1]
    if n == 3 and m == 3 and p == 3:
        for i in range(3):
            a0, a1, a2 = a[i, 0], a[i, 1], a[i, 2]
            out[i, 0] = 0.0 + a0 * b[0, 0] + a1 * b[1, 0] + a2 * b[2, 0]
            out[i, 1] = 0.0 + a0 * b[0, 1] + a1 * b[1, 1] + a2 * b[2, 1]
            out[i, 2] = 0.0 + a0 * b[0, 2] + a1 * b[1, 2] + a2 * b[2, 2]
        return
    for i in range(n):
        for j in range(p):
            acc = 0.0
            for k in range(m):
                acc += a[i, k] * b[k, j]
            out[i, j] = acc


@njit(**_JIT)
def small_matvec(a, x):
    """Small dense product a x by loops."""
    out = np.empty(a.shape[0])
    matvec_into(a, x, out)
    return out


@njit(**_JIT)
def matvec_into(a, x, out):
    """out = a x by loops, without allocating (out must not overlap x); 3x3 written out."""
    if a.shape[0] == 3 and a.shape[1] == 3:
        x0, x1, x2 = x[0], x[1], x[2]
        for i in range(3):
            out[i] = 0.0 + a[i, 0] * x0 + a[i, 1] * x1 + a[i, 2] * x2
        return
    for i in range(a.shape[0]):
        acc = 0.0
        for k in range(a.shape[1]):
            acc += a[i, k] * x[k]
        out[i] = acc


@njit(**_JIT)
def cross_into(a, b, out):
    """out = a x b of 3-vectors (out must not overlap a or b)."""
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(**_JIT)
def transform_rotation_columns(blocks, transform):
    """In place: columns 6b+3..6b+5 of each block times transform[e, b] (3x3).

    blocks (ne, nd, 6 nb), transform (ne, nb, 3, 3): the per-node column transform of the
    rotation unknowns (e.g. the integrator's T on the velocity and acceleration terms).
    """
    ne, nd = blocks.shape[0], blocks.shape[1]
    nb = transform.shape[1]
    row = np.empty(3)
    for e in range(ne):
        for b in range(nb):
            c0 = 6 * b + 3
            for i in range(nd):
                for k in range(3):
                    row[k] = blocks[e, i, c0 + k]
                for j in range(3):
                    blocks[e, i, c0 + j] = (
                        row[0] * transform[e, b, 0, j]
                        + row[1] * transform[e, b, 1, j]
                        + row[2] * transform[e, b, 2, j]
                    )


# ---------------------------------------------------------------------------
# Band LU with partial pivoting (the scheme of LAPACK dgbtf2, written as loops)


@njit(**_JIT)
def band_lu(band, kl, ku, pivots, lower, extent):
    """In place: LU factors with row interchanges of a band matrix; False if singular.

    ``band`` (n, 2 kl + ku + 1) holds row i's entries of columns i - kl .. i + kl + ku at
    positions 0 .. 2 kl + ku (column j at j - i + kl); the kl extra upper diagonals start
    zero and take the fill of the interchanges. On return the rows of ``band`` hold U,
    ``lower`` (n, kl) the multipliers of each elimination step (row k + 1 + i at step k),
    ``pivots`` (n,) the row chosen at each step and ``extent`` (n,) the last column of each
    row of U (Gaussian elimination with partial pivoting, as LAPACK dgbtf2).
    """
    n = band.shape[0]
    pivot_row = np.empty(band.shape[1])
    last = 0  # last column that interchanges and eliminations can have reached
    for k in range(n):
        bottom = min(k + kl, n - 1)
        best, p = abs(band[k, kl]), k
        for r in range(k + 1, bottom + 1):
            v = abs(band[r, k - r + kl])
            if v > best:
                best, p = v, r
        pivots[k] = p
        if best == 0.0:
            return False
        last = max(last, min(p + ku, n - 1))
        extent[k] = last
        span = last - k
        if p != k:
            for j in range(kl, kl + span + 1):
                a, b = band[k, j], band[p, j + k - p]
                band[k, j], band[p, j + k - p] = b, a
        pivot = band[k, kl]
        for j in range(span):
            pivot_row[j] = band[k, kl + 1 + j]
        for r in range(k + 1, bottom + 1):
            row = band[r]
            at = k - r + kl
            factor = row[at] / pivot
            lower[k, r - k - 1] = factor
            if factor != 0.0:
                for j in range(span):
                    row[at + 1 + j] -= factor * pivot_row[j]
    return True


@njit(**_JIT)
def band_from_entries(data, take, positions, n, width):
    """Band storage (n, width) for :func:`band_lu`: zeros with data[take[i]] at the flat
    position positions[i]."""
    band = np.zeros((n, width))  # written through .flat: a reshape's error path compiles slowly
    flat = band.flat
    for i in range(take.shape[0]):
        flat[positions[i]] = data[take[i]]
    return band


@njit(**_JIT)
def band_solve(band, kl, pivots, lower, extent, rhs):
    """Solve with the factors of :func:`band_lu`, in place on ``rhs`` (n,)."""
    n = band.shape[0]
    for k in range(n):
        p = pivots[k]
        if p != k:
            rhs[k], rhs[p] = rhs[p], rhs[k]
        b = rhs[k]
        if b != 0.0:
            multipliers = lower[k]
            for i in range(min(kl, n - 1 - k)):
                rhs[k + 1 + i] -= multipliers[i] * b
    for k in range(n - 1, -1, -1):
        row = band[k]
        acc = rhs[k]
        for j in range(k + 1, extent[k] + 1):
            acc -= row[j - k + kl] * rhs[j]
        rhs[k] = acc / row[kl]


# ---------------------------------------------------------------------------
# Scatter of element blocks into assembled storage (slot maps precomputed by the caller)


@njit(**_JIT)
def scatter_vector(out, dofs, blocks):
    """In place: out[dofs[e, i]] += blocks[e, i] for blocks (ne, nd), dofs (ne, nd)."""
    for e in range(blocks.shape[0]):
        for i in range(blocks.shape[1]):
            out[dofs[e, i]] += blocks[e, i]


@njit(**_JIT)
def scatter_matrix(data, slots, blocks):
    """In place: data[slots[e, i, j]] += blocks[e, i, j] for blocks and slots (ne, nd, nd)."""
    for e in range(blocks.shape[0]):
        for i in range(blocks.shape[1]):
            for j in range(blocks.shape[2]):
                data[slots[e, i, j]] += blocks[e, i, j]


@njit(**_JIT)
def diagonal_magnitude(blocks):
    """(sum, count) of the nonzero |diagonal entries| of square blocks (ne, nd, nd)."""
    total, count = 0.0, 0
    for e in range(blocks.shape[0]):
        for i in range(min(blocks.shape[1], blocks.shape[2])):
            v = abs(blocks[e, i, i])
            if v > 0.0:
                total += v
                count += 1
    return total, count
