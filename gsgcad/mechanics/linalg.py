"""Factorisations of a tangent stiffness that also count its negative eigenvalues.

Path following needs, at every converged point, both solves with the tangent K and its
*index*: the number of negative eigenvalues (Sylvester's law of inertia: the number of
negative pivots of any symmetric L·D·Lᵀ factorisation). A change of index between two
path points is how limit points and bifurcations are detected.

- dense symmetric K: LAPACK Bunch–Kaufman (``dsytrf``), stable and exact in its inertia;
- sparse (or non-symmetric) K: banded LU (LAPACK dgbtrf) for solves and det; the index,
  needed only at converged points, on demand from SuperLU in the given order without
  pivoting (the caller numbers its dofs so that this order is banded; a K assembled as a
  ``Band`` gets the same pivot-free LU compiled, ``kernels.band_negative_pivots``). For a
  non-symmetric K (follower loads) the negative-pivot count is not an inertia, but it
  still changes by one whenever a real eigenvalue crosses zero, which is what detection
  needs.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.linalg import lapack
from scipy.sparse.linalg import splu

from gsgcad.mechanics.kernels import band_negative_pivots, ldl_band, ldl_solve

_SUPERLU = {"Equil": False, "SymmetricMode": True}


class Factor:
    """A factorised tangent: ``solve(b)`` for one or more right-hand sides (columns).

    negative: number of negative pivots (= negative eigenvalues if K is symmetric); for a
        banded LU it is computed on first use (a second, pivot-free factorisation), since
        Newton iterations only solve and only converged points need it.
    sign: sign of det K; logdet: log |det K|; singular: an exactly zero pivot was met.
    band: (lu, kl) of a banded L·D·Lᵀ (``kernels.ldl_band``) that ``solve`` uses, for compiled
        callers (``critical.null_space``); None for other factorisations.
    """

    def __init__(self, solve, logdet: float, singular: bool, sign: float, negative=None, inertia=None, band=None):
        self.solve, self.logdet, self.singular, self.sign = solve, logdet, singular, sign
        self._negative, self._inertia = negative, inertia
        self.band = band

    @property
    def negative(self) -> int:
        if self._negative is None:
            self._negative = self._inertia()
        return self._negative


def _logabs(d: np.ndarray) -> float:
    """Σ log|d|, −inf if some d is exactly zero (without numpy's divide warning machinery,
    which costs more than the sum for small matrices)."""
    a = np.abs(d)
    return float(np.sum(np.log(a))) if np.all(a > 0.0) else -np.inf


def _dense_inertia(ldu: np.ndarray, ipiv: np.ndarray) -> tuple[int, float]:
    """Negative eigenvalues and log|det| from Bunch–Kaufman's block-diagonal D (lower storage)."""
    d = np.diagonal(ldu)
    one = ipiv > 0
    neg = int(np.count_nonzero(d[one] < 0.0))
    logdet = _logabs(d[one])
    pairs = np.flatnonzero(~one)[::2]  # 2x2 blocks occupy rows k, k+1
    if pairs.size:
        a, b, c = d[pairs], ldu[pairs + 1, pairs], d[pairs + 1]
        det = a * c - b * b
        neg += int(np.count_nonzero(det < 0.0) + 2 * np.count_nonzero((det > 0.0) & (a + c < 0.0)))
        logdet += _logabs(det)
    return neg, logdet


def _factor_dense(K: np.ndarray) -> Factor:
    ldu, ipiv, info = lapack.dsytrf(K, lower=1)
    neg, logdet = _dense_inertia(ldu, ipiv)

    def solve(b: np.ndarray) -> np.ndarray:
        x, _ = lapack.dsytrs(ldu, ipiv, b, lower=1)
        return x

    return Factor(solve, logdet, info > 0 or not np.isfinite(logdet), (-1.0) ** neg, negative=neg)


def _superlu(K):
    """K's LU in the given order without pivoting (SuperLU), or None if exactly singular."""
    try:
        lu = splu(K, permc_spec="NATURAL", diag_pivot_thresh=0.0, options=_SUPERLU)
    except RuntimeError:  # "Factor is exactly singular"
        return None
    if not np.array_equal(lu.perm_r, np.arange(K.shape[0])):
        raise AssertionError("SuperLU pivoted despite diag_pivot_thresh=0: inertia would be wrong")
    return lu


def _negative_pivots(K) -> int:
    lu = _superlu(K)
    return -1 if lu is None else int(np.count_nonzero(lu.U.diagonal() < 0.0))


def _factor_sparse(K) -> Factor:
    """SuperLU without pivoting for everything (a K too wide for band storage)."""
    lu = _superlu(K)
    if lu is None:
        return Factor(None, -np.inf, True, 0.0, negative=-1)
    d = lu.U.diagonal()
    logdet = _logabs(d)
    return Factor(lu.solve, logdet, not np.isfinite(logdet), float(np.prod(np.sign(d))),
                  negative=int(np.count_nonzero(d < 0.0)))


class Band:
    """A square matrix assembled straight into LAPACK general-band storage (no sparse matrix
    per evaluation): ``ab[2·kl + i − j, j] = K[i, j]`` for |i − j| <= kl, the top kl rows
    left for dgbtrf's fill-in. ``indices``/``indptr``: the CSC pattern of the stored entries,
    ``at``: their positions in ``ab`` (Fortran order), to rebuild the sparse matrix for the
    pivot-free index (needed only at converged points) or for a caller."""

    def __init__(self, ab: np.ndarray, kl: int, indices: np.ndarray, indptr: np.ndarray, at: np.ndarray):
        self.ab, self.kl, self.indices, self.indptr, self.at = ab, kl, indices, indptr, at
        self.shape = (ab.shape[1], ab.shape[1])

    def tocsc(self):
        return sp.csc_matrix((self.ab.ravel(order="F")[self.at], self.indices, self.indptr), shape=self.shape)

    def toarray(self) -> np.ndarray:
        return self.tocsc().toarray()


def band_layout(rows: np.ndarray, cols: np.ndarray, n: int) -> tuple[int, int] | None:
    """(kl, rows of ab) for the band storage of a pattern, or None if the band is too wide
    to beat a sparse factorisation."""
    kl = int(np.max(np.abs(rows - cols), initial=0))
    return None if kl > max(64, n // 8) else (kl, 3 * kl + 1)


def _factor_banded(K) -> Factor:
    """Banded LU with partial pivoting (LAPACK dgbtrf) for the solves and det; the index on
    demand from a pivot-free factorisation."""
    K = K if K.format == "csc" else K.tocsc()
    n = K.shape[0]
    if K.nnz == 0:  # no entries at all: singular, and no band to read off
        return Factor(None, -np.inf, True, 0.0, negative=-1)
    cols = np.repeat(np.arange(n), np.diff(K.indptr))
    rows = K.indices
    layout = band_layout(rows, cols, n)  # from the pattern: a wrong hint would drop entries
    if layout is None:
        return _factor_sparse(K)
    kl, ld = layout
    ab = np.zeros((ld, n))
    ab[2 * kl + rows - cols, cols] = K.data
    return _band_lu(ab, kl, lambda: _negative_pivots(K))


def _band_lu(ab: np.ndarray, kl: int, inertia) -> Factor:
    n = ab.shape[1]
    lu, piv, info = lapack.dgbtrf(ab, kl, kl)
    d = lu[2 * kl]
    logdet = _logabs(d)
    swaps = np.count_nonzero(piv != np.arange(n))
    sign = float(np.prod(np.sign(d))) * (-1.0) ** swaps

    def solve(b: np.ndarray) -> np.ndarray:
        x, _ = lapack.dgbtrs(lu, kl, kl, b, piv)
        return x

    return Factor(solve, logdet, info > 0 or not np.isfinite(logdet), sign, inertia=inertia)


def factor(K, symmetric: bool = True) -> Factor:
    """Factorise a tangent (dense ndarray, ``Band`` or scipy sparse), choosing the method by its type."""
    if isinstance(K, SymBand):
        return _factor_symband(K)
    if isinstance(K, Band):  # the index by a compiled pivot-free band LU (SuperLU's, without a CSC copy)
        return _band_lu(K.ab, K.kl, lambda: band_negative_pivots(K.ab, K.kl))
    if sp.issparse(K):
        return _factor_banded(K)
    if not symmetric:
        return _factor_banded(sp.csc_matrix(K))
    return _factor_dense(np.asarray(K, dtype=float))


class SymBand:
    """A symmetric matrix in LAPACK's lower band storage, ``ab[i − j, j] = K[i, j]`` for
    0 <= i − j <= kl (assembled so by ``kernels.assemble_band``); factorised by a banded
    L·D·Lᵀ whose pivots give the inertia exactly (no second factorisation for the index)."""

    def __init__(self, ab: np.ndarray, kl: int):
        self.ab, self.kl = ab, kl
        self.shape = (ab.shape[1], ab.shape[1])

    def tocsc(self):
        n, kl = self.shape[0], self.kl
        k, j = np.nonzero(np.arange(kl + 1)[:, None] + np.arange(n)[None, :] < n)  # entries inside K
        v, i = self.ab[k, j], j + k
        off = k > 0
        return sp.csc_matrix((np.r_[v, v[off]], (np.r_[i, j[off]], np.r_[j, i[off]])), shape=self.shape)

    def toarray(self) -> np.ndarray:
        return self.tocsc().toarray()


def _general_band(K: SymBand) -> np.ndarray:
    """K's LAPACK general-band storage for dgbtrf (kl = ku, kl more rows for its fill-in)."""
    n, kl = K.shape[0], K.kl
    ab = np.zeros((3 * kl + 1, n))
    for k in range(kl + 1):
        ab[2 * kl + k, : n - k] = K.ab[k, : n - k]  # K[j + k, j]
        if k:
            ab[2 * kl - k, k:] = K.ab[k, : n - k]  # K[j, j + k]
    return ab


_GROWTH = 1e8  # largest |L| entry of a pivot-free L·D·Lᵀ beyond which its solves are not trusted


def _factor_symband(K: SymBand) -> Factor:
    lu = K.ab.copy()
    kl = K.kl
    neg, logdet, sign, zero, big = ldl_band(lu, kl)
    if zero or not np.isfinite(logdet):
        return Factor(None, -np.inf, True, 0.0, negative=-1)
    if big > _GROWTH:
        # a small pivot that is not an eigenvalue's inflated L: solve with a pivoted factorisation
        # (LAPACK), keep the inertia (Sylvester's law holds for any L·D·Lᵀ of K)
        F = _band_lu(_general_band(K), kl, None)  # banded LU with partial pivoting: O(n kl²) too
        return Factor(F.solve, F.logdet, F.singular, sign, negative=neg)
    return ldl_factor(lu, kl, neg, logdet, sign)


def ldl_factor(lu: np.ndarray, kl: int, neg: int, logdet: float, sign: float) -> Factor:
    """A Factor from a finished banded L·D·Lᵀ (``kernels.ldl_band``'s in-place result)."""
    return Factor(lambda b: ldl_solve(lu, kl, np.ascontiguousarray(b, dtype=float)), logdet, False, sign, negative=neg,
                  band=(lu, kl))
