"""Mirror symmetry of a frame case, found from the case itself.

A case is mirror-symmetric about a vertical line x = x_m (or, failing that, a horizontal
line y = y_m) through the middle of its nodes' extent if the reflection maps nodes onto
nodes, elements onto elements of equal E, A, I, supports and springs onto equal ones,
loads onto reflected loads and pressures onto pressures (a reflection swaps left and
right, so a pressure keeps its sign on an element of reversed node order). The mirror of
a dof vector then reflects its translations and reverses its rotations; critical modes are
classified symmetric or antisymmetric against it.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def _node_map(X: np.ndarray, axis: int, at: float, tol: float) -> np.ndarray | None:
    """img[i]: the node at node i's mirror image, or None if some image is not a node."""
    Y = X.copy()
    Y[:, axis] = 2.0 * at - Y[:, axis]
    dist, img = cKDTree(X).query(Y)
    return img if np.all(dist <= tol) and np.array_equal(np.sort(img), np.arange(img.size)) else None  # a permutation


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    # np.allclose(a, b, rtol=1e-9, atol=0) for finite data (parse_case refuses the rest),
    # without its inf/nan machinery, which costs more than the test on small arrays
    return bool(np.all(np.abs(a - b) <= 1e-9 * np.abs(b)))


def _matches(case, img: np.ndarray, axis: int) -> bool:
    """All case data maps onto itself under the reflection with node map img."""
    if not np.array_equal(case.fixed[img], case.fixed):
        return False
    nn = len(case.nodes)
    lo, hi = case.conn.min(axis=1), case.conn.max(axis=1)
    ia, ib = img[case.conn[:, 0]], img[case.conn[:, 1]]
    keys, want = lo * nn + hi, np.minimum(ia, ib) * nn + np.maximum(ia, ib)
    order = np.argsort(keys, kind="stable")
    at = np.searchsorted(keys[order], want, side="right") - 1  # of equal node pairs the last element
    if np.any(at < 0) or np.any(keys[order[at]] != want):
        return False
    emap = order[at]
    flip = case.conn[emap, 0] == ia  # same node order: the image's left is our right
    if not (_same(case.E[emap], case.E) and _same(case.A[emap], case.A) and _same(case.I[emap], case.I)):
        return False
    q_img = np.zeros_like(case.q)
    q_img[emap] = np.where(flip, -case.q, case.q)
    if not _same(q_img, case.q):
        return False
    sign = np.array([1.0, 1.0, -1.0])
    sign[axis] = -1.0
    return _spread(case.spring_node, case.spring_dof, case.spring_k, img) and _loads_match(case, img, sign)


def _spread(node, dof, k, img) -> bool:
    a = sorted(zip(node.tolist(), dof.tolist(), k.tolist()))
    b = sorted(zip(img[node].tolist(), dof.tolist(), k.tolist()))
    return len(a) == len(b) and all(x[:2] == y[:2] and np.isclose(x[2], y[2], rtol=1e-9) for x, y in zip(a, b))


def _loads_match(case, img: np.ndarray, sign: np.ndarray) -> bool:
    nn = len(case.nodes)
    tot = np.zeros((2, nn, 3))  # dead, follower load totals per node
    np.add.at(tot, (case.load_follower.astype(int), case.load_node), case.load_f)
    ref = np.abs(tot).max()
    # np.allclose(..., rtol=0, atol=1e-9 ref) for finite data, without its inf/nan machinery (see _same)
    return bool(np.all(np.abs(tot[:, img] * sign - tot) <= 1e-9 * ref))


def mirror_map(case, dof: np.ndarray):
    """The ``Mirror`` of a free-dof vector, or None if the case has no mirror symmetry.

    dof: (nn, 3) free-dof index of each node's x, y, r (−1 fixed).
    """
    X = case.nodes
    size = float(np.ptp(X, axis=0).max())
    for axis in (0, 1):
        at = 0.5 * (X[:, axis].min() + X[:, axis].max())
        img = _node_map(X, axis, at, 1e-9 * size)
        if img is None or not _matches(case, img, axis):
            continue
        sign = np.array([1.0, 1.0, -1.0])
        sign[axis] = -1.0
        free = dof >= 0
        src = dof[free]
        dst = dof[img][free]
        s = np.broadcast_to(sign, dof.shape)[free]
        perm = np.empty(src.size, dtype=int)
        perm[dst] = src
        sgn = np.empty(src.size)
        sgn[dst] = s
        return Mirror(perm, sgn)
    return None


class Mirror:
    """The mirror image of a free-dof vector: mirror(v)[i] = sgn[i]·v[perm[i]] (sgn ±1); perm and
    sgn are what compiled code needs to apply it (kernels)."""

    def __init__(self, perm: np.ndarray, sgn: np.ndarray):
        self.perm, self.sgn = perm, sgn

    def __call__(self, v: np.ndarray) -> np.ndarray:
        return self.sgn * v[self.perm]
