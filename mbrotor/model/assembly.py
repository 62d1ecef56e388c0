"""Sparse assembly of element blocks into a global vector and CSR matrix, and its LU.

The sparsity pattern is built once from each block family's DOF map, with each family's slot
map (where every block entry lands in the CSR data); afterwards assembling is a scatter-add
of the block values through those maps (:func:`elements.linalg.scatter_matrix`). Matrices
of that pattern are factorized as band matrices in a reverse Cuthill-McKee order of the
unknowns (computed once from the pattern, the fixed DOFs' zeroed couplings left out): a
rotor's blades held by a driven hub are chains, whose band LU costs a fraction of a general
sparse LU. A pattern without a narrow band is factorized by SuperLU (``scipy.sparse.linalg.splu``).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.sparse.csgraph import reverse_cuthill_mckee

from elements.linalg import (
    band_from_entries,
    band_lu,
    band_solve,
    scatter_matrix,
    scatter_vector,
)

# band LU when its storage, n (2 kl + ku + 1), is at most this many times the matrix's
# entries (beyond that the band holds mostly zeros and SuperLU wins)
BAND_STORAGE_RATIO = 8.0


def _same_memory(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether a is b or a view of all of b's memory in b's layout (so equal to b)."""
    if a is b:
        return True
    same_layout = a.shape == b.shape and a.strides == b.strides and a.dtype == b.dtype
    return same_layout and a.__array_interface__["data"][0] == b.__array_interface__["data"][0]


class BandLU:
    """LU factors of a band matrix in a permuted order: ``solve(b)`` as SuperLU's."""

    def __init__(self, band, kl, order):
        n = band.shape[0]
        self._band, self._kl, self._order = band, kl, order  # order: new index -> unknown
        self._pivots = np.empty(n, np.int64)
        self._lower = np.empty((n, kl))
        self._extent = np.empty(n, np.int64)

    def factorize(self, ku: int) -> bool:
        """Factorize the band in place; False where a pivot is exactly zero."""
        return band_lu(self._band, self._kl, ku, self._pivots, self._lower, self._extent)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        x = np.ascontiguousarray(rhs, dtype=float)[self._order]
        band_solve(self._band, self._kl, self._pivots, self._lower, self._extent, x)
        out = np.empty_like(x)
        out[self._order] = x
        return out


class BlockAssembler:
    """Scatter element blocks with fixed DOF maps into a CSR matrix of fixed pattern.

    ``dof_maps`` is a list of integer arrays (n_blocks, n_block_dof); blocks of family i have
    shape (n_blocks, n_block_dof, n_block_dof) in that order. ``fixed`` DOFs get identity rows
    and columns (their residual entries are zeroed), which is how clamps are eliminated.
    """

    def __init__(self, n_dof: int, dof_maps: list[np.ndarray], fixed: np.ndarray | None = None):
        self.n_dof = n_dof
        self.dof_maps = [np.asarray(m, dtype=np.int64) for m in dof_maps]
        fixed = np.zeros(0, np.int64) if fixed is None else np.asarray(fixed, np.int64)
        rows = [np.repeat(m[:, :, None], m.shape[1], axis=2).ravel() for m in self.dof_maps]
        cols = [np.repeat(m[:, None, :], m.shape[1], axis=1).ravel() for m in self.dof_maps]
        diag = np.arange(n_dof)
        rows = np.concatenate([*rows, diag])
        cols = np.concatenate([*cols, diag])
        key = rows * n_dof + cols
        unique, slot = np.unique(key, return_inverse=True)
        ends = np.cumsum([0] + [m.size * m.shape[1] for m in self.dof_maps])
        self._slots = [
            slot[lo:hi].reshape(m.shape[0], m.shape[1], m.shape[1])
            for m, lo, hi in zip(self.dof_maps, ends[:-1], ends[1:], strict=True)
        ]
        self._rows = unique // n_dof
        self._cols = unique % n_dof
        mask = np.zeros(n_dof, bool)
        mask[fixed] = True
        self.fixed = fixed
        self.free = np.flatnonzero(~mask)
        self._fixed_entries = mask[self._rows] | mask[self._cols]
        self._fixed_diag = self._fixed_entries & (self._rows == self._cols)
        self._zeroed = np.flatnonzero(self._fixed_entries & ~self._fixed_diag)
        self._ones = np.flatnonzero(self._fixed_diag)
        index = np.int32 if unique.size < np.iinfo(np.int32).max else np.int64
        self._indptr = np.searchsorted(self._rows, np.arange(n_dof + 1)).astype(index)
        self._indices = self._cols.astype(index)
        self._band = None  # band layout, built at the first factorization

    def _band_layout(self):
        """(order, kl, ku, band positions of the kept entries, kept and dropped entries)
        or None where the band would be too wide."""
        keep = ~self._fixed_entries | (self._rows == self._cols)
        rows, cols, n = self._rows[keep], self._cols[keep], self.n_dof
        graph = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(n, n))
        order = reverse_cuthill_mckee((graph + graph.T).tocsr(), symmetric_mode=True)
        order = order.astype(np.int64)
        new = np.empty(n, np.int64)
        new[order] = np.arange(n)
        r, c = new[rows], new[cols]
        kl, ku = int(np.max(r - c, initial=0)), int(np.max(c - r, initial=0))
        width = 2 * kl + ku + 1
        if n * width > BAND_STORAGE_RATIO * self._rows.size:
            return None
        positions = (r * width + (c - r + kl)).astype(np.int64)
        return order, kl, ku, positions, np.flatnonzero(keep), np.flatnonzero(~keep)

    def factorize(self, matrix: sp.spmatrix):
        """LU factors of ``matrix`` with a ``solve(b)`` method; RuntimeError if singular.

        A matrix from :meth:`matrix` is factorized in band form (see the module
        docstring); any other goes to SuperLU.
        """
        if self._band is None:
            self._band = self._band_layout() or ()
        data = self._own_data(matrix)
        if not self._band or data is None:
            return spla.splu(sp.csc_matrix(matrix))
        order, kl, ku, positions, keep, _ = self._band
        band = band_from_entries(data, keep, positions, self.n_dof, 2 * kl + ku + 1)
        factors = BandLU(band, kl, order)
        if not factors.factorize(ku):
            raise RuntimeError("Factor is exactly singular")
        return factors

    def _own_data(self, matrix):
        """The values of a CSR matrix of this pattern (zero where the band drops), or None."""
        if not sp.issparse(matrix) or matrix.format != "csr" or matrix.nnz != self._rows.size:
            return None
        same = (
            _same_memory(matrix.indices, self._indices)
            and _same_memory(matrix.indptr, self._indptr)
        ) or (
            np.array_equal(matrix.indptr, self._indptr)
            and np.array_equal(matrix.indices, self._indices)
        )
        if not same:
            return None
        data = np.asarray(matrix.data, dtype=float)
        if self._band and np.any(data[self._band[5]]):
            return None
        return data

    @property
    def n_entries(self) -> int:
        """Stored entries of the pattern (the length of :meth:`csr`'s data)."""
        return self._rows.size

    def slots(self, family: int) -> np.ndarray:
        """Slot map (n_blocks, n_block_dof, n_block_dof) of a family's blocks into the data of
        :meth:`csr` (where :meth:`matrix` adds each block entry)."""
        return self._slots[family]

    def vector(self, blocks: list[np.ndarray]) -> np.ndarray:
        """Global vector from residual blocks (n_blocks, n_block_dof) of each family."""
        out = np.zeros(self.n_dof)
        for m, b in zip(self.dof_maps, blocks, strict=True):
            scatter_vector(out, m, np.ascontiguousarray(b, dtype=float))
        out[self.fixed] = 0.0
        return out

    def matrix(self, blocks: list[np.ndarray]) -> sp.csr_matrix:
        """Global CSR matrix from square blocks of each family (fixed DOFs made identity)."""
        if len(blocks) != len(self._slots):
            raise ValueError(f"expected {len(self._slots)} block families, got {len(blocks)}")
        data = np.zeros(self._rows.size)
        for slots, b in zip(self._slots, blocks, strict=True):
            scatter_matrix(data, slots, np.ascontiguousarray(b, dtype=float))
        return self.csr(data)

    def csr(self, data: np.ndarray) -> sp.csr_matrix:
        """The CSR matrix of this pattern with values ``data`` (summed blocks, e.g. through
        :meth:`slots`); in place, the fixed DOFs' rows and columns are made identity."""
        data[self._zeroed] = 0.0
        data[self._ones] = 1.0
        return sp.csr_matrix((data, self._indices, self._indptr), shape=(self.n_dof, self.n_dof))
