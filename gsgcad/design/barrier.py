"""The energy barrier (DESIGN.md §2) as quadrature over equilibrium states the local solve holds.

`analysis.metrics` reads it off the followed palm-centre path: the area of the negative lobe of
F(d), from the unstable equilibrium (the zero crossing after the opening) to the open stable
state, E = −∫ F dd (N·mm = mJ). A real palm follows the path that `mechanics.continuation`
follows: on the templates it leaves the symmetric path at the opening bifurcation and comes back
at the trigger bifurcation, so most of the lobe lies on the antisymmetric branch. The lobe is
therefore split where the followed path rejoins the symmetric one:

    E = −(d_tr − d₀) Σ aₖ F(d₀ + ξₖ (d_tr − d₀)) − (d_open − d_tr) Σ bₖ F(d_tr + ηₖ (d_open − d_tr))

with Gauss–Legendre nodes ξ, η and weights a, b on [0, 1]: d₀ the unstable equilibrium's travel
(on the branch), d_tr the trigger point's (the rejoining bifurcation), d_open the open state's.
When the followed path stays on the symmetric path over the whole lobe (no switch inside it),
one Gauss rule spans d₀ … d_open (none of 60 bistable arch designs surveyed, variations of the
three templates, took that form; it is checked on a primary path taken as followed). F is smooth on each piece (along a symmetry-breaking branch
the load is even in the mode's amplitude, so linear in d at the bifurcation), so a few nodes are
exact to well below the path's own trapezoid error. Every node is an equilibrium at a prescribed
palm-centre travel (full dofs on the branch, the symmetric half on the symmetric path) and the
unstable state a zero-load equilibrium: unknowns of the SAND model with their equilibrium
conditions, so casadi differentiates E exactly through them.

The warm start places the nodes on the traced followed path (its states interpolated in travel)
and corrects each by Newton on the traced model's own residual (`FrameModel`, the model the casadi
residual writes), so the warm start's E is the SAND model's E at that design. Units mm, N, mJ.
"""

from __future__ import annotations

import numpy as np

from gsgcad.design.arch_casadi import ArchLayout
from gsgcad.errors import AnalysisError

UNSTABLE = "unstable"          # the zero-load unstable equilibrium that starts the lobe
# key prefixes of the nodes: on the branch (d₀ … d_tr), on the symmetric path after it (d_tr … d_open),
# or on the symmetric path over the whole lobe (d₀ … d_open)
BRANCH, TAIL, WHOLE = "lobe_a", "lobe_s", "lobe_w"
# Gauss–Legendre nodes per piece: on the templates 3 + 2 give E to 1e-5 of 5 + 3; a whole lobe on the
# symmetric path (the primary path's, of the templates) needs 6 to converge to 0.1 %
NODES = {BRANCH: 3, TAIL: 2, WHOLE: 6}
SYMMETRIC_TOL = 1e-6           # |antisymmetric part| / |state| below this: a symmetric state
FOLLOWED_TOL = 1e-3            # the same for the traced samples (a branch's are far above it)
NEWTON_TOL = 1e-9              # residual, relative to the path's force scale (round-off: ~1e-11)
NEWTON_ITER = 30


def gauss(count: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre nodes and weights on [0, 1]."""
    x, w = np.polynomial.legendre.leggauss(count)
    return (x + 1) / 2, w / 2


def is_lobe(key: str) -> bool:
    """Whether a warm-start key is one of the barrier's states (no critical mode)."""
    return key == UNSTABLE or key.startswith(tuple(NODES))


def node_keys(prefix: str) -> list[str]:
    return [f"{prefix}{k}" for k in range(NODES[prefix])]


def pieces(keys) -> dict[str, list[str]]:
    """The lobe's pieces present among `keys` (prefix -> its node keys in order)."""
    return {p: node_keys(p) for p in NODES if f"{p}0" in keys}


def _span(prefix: str, d0, d_tr, d_open):
    """A piece's ends (mm)."""
    return {BRANCH: (d0, d_tr), TAIL: (d_tr, d_open), WHOLE: (d0, d_open)}[prefix]


def node_travels(prefix: str, d0, d_tr, d_open) -> list:
    """Prescribed travels (mm) of a piece's nodes, floats or casadi expressions (d_tr is not used
    by the WHOLE piece)."""
    a, b = _span(prefix, d0, d_tr, d_open)
    return [a + xi * (b - a) for xi in gauss(NODES[prefix])[0]]


def energy(d0, d_tr, d_open, lam: dict[str, list]):
    """E (mJ) from the travels (mm) and each piece's node loads (N): floats or casadi expressions.
    `lam` maps a piece's prefix to its loads."""
    total = 0.0
    for prefix, loads in lam.items():
        a, b = _span(prefix, d0, d_tr, d_open)
        w = gauss(NODES[prefix])[1]
        total = total - (b - a) * sum(float(wk) * lk for wk, lk in zip(w, loads))
    return total


def symmetric(u: np.ndarray, lay: ArchLayout, tol: float = SYMMETRIC_TOL) -> bool:
    """Whether a state is mirror-symmetric: its antisymmetric part below `tol` of it."""
    anti = lay.T.T @ u
    return float(np.linalg.norm(anti)) <= tol * max(float(np.linalg.norm(u)), 1e-12)


def _newton(problem, u: np.ndarray, lam: float, travel: float | None, fscale: float) -> tuple[np.ndarray, float]:
    """The equilibrium nearest (u, λ) at a prescribed palm-centre travel (λ free), or at zero load
    (travel None, λ = 0): Newton on the point-load `continuation.Problem`'s residual, bordered by
    the travel condition."""
    try:
        return _newton_steps(problem, u, lam, travel, fscale)
    except np.linalg.LinAlgError:
        pass  # a singular tangent: the lobe's state lies on a bifurcation (a palm at the monostable border)
    raise AnalysisError("energy barrier: a lobe state does not converge (singular tangent)")


def _newton_steps(problem, u, lam, travel, fscale):
    n, c = problem.n, problem.control
    u = np.array(u, float)
    lam = 0.0 if travel is None else float(lam)
    for _ in range(NEWTON_ITER):
        r, K = problem.assemble(u, lam)
        K = K.toarray() if hasattr(K, "toarray") else np.asarray(K)
        if travel is None:
            if np.linalg.norm(r) <= NEWTON_TOL * fscale:
                return u, lam
            u -= np.linalg.solve(K, r)
            continue
        g = -u[c] - travel
        if np.linalg.norm(r) <= NEWTON_TOL * fscale and abs(g) <= NEWTON_TOL * max(abs(travel), 1.0):
            return u, lam
        J = np.zeros((n + 1, n + 1))
        J[:n, :n], J[c, n], J[n, c] = K, 1.0, -1.0   # ∂r/∂λ = e_control (1 N down at the apex)
        step = np.linalg.solve(J, -np.concatenate([r, [g]]))
        u, lam = u + step[:n], lam + step[n]
    raise AnalysisError("energy barrier: a lobe state does not converge (Newton at fixed palm-centre travel)")


def lobe_states(problem, followed, open_state, trigger, lay: ArchLayout, fscale: float):
    """The barrier's warm start from the followed path (`continuation.Path`) of the point-load
    `problem`: {key: (λ, u, symmetric)} of the unstable state and every node, each an equilibrium.
    `open_state` is the open stable state and `trigger` the trigger point with whether the followed
    path switched there, (point, switched), or None (points with `.lam` and `.u`, `warm.Guess`);
    AnalysisError when the lobe is not of the two forms the solve expresses (module docstring)."""
    c = problem.control
    travel, loads = -np.asarray(followed.control, float), np.asarray(followed.lam, float)
    d_open = -float(open_state.u[c])
    # the zero crossing before the lobe, as `analysis.metrics` finds it: back from the open state
    i = int(np.searchsorted(np.maximum.accumulate(travel), d_open)) - 1
    while i > 0 and loads[i] < 0:
        i -= 1
    if i <= 0 or i + 1 >= len(loads) or loads[i + 1] >= 0:
        raise AnalysisError("energy barrier: the followed path has no negative lobe before the open state")
    w = loads[i] / (loads[i] - loads[i + 1])
    u0, _ = _newton(problem, followed.states[i] + w * (followed.states[i + 1] - followed.states[i]), 0.0, None, fscale)
    d0 = -float(u0[c])
    h = abs(travel[i + 1] - travel[i])
    if not min(travel[i], travel[i + 1]) - h <= d0 <= min(max(travel[i], travel[i + 1]) + h, d_open - h):
        # Newton left the crossing's bracket for another zero-load state (the open one, at the border)
        raise AnalysisError("energy barrier: the unstable state does not converge at the path's zero crossing")
    on_branch = not symmetric(u0, lay)
    d_tr = None if trigger is None else -float(trigger[0].u[c])
    if on_branch and (trigger is None or not trigger[1] or not d0 < d_tr < d_open):
        raise AnalysisError("energy barrier: the followed path's lobe leaves the symmetric path but does not "
                            "rejoin it at the trigger point before the open state")
    inside = (travel > d0) & (travel < d_open)
    if np.any(np.diff(travel[inside]) < 0):
        raise AnalysisError("energy barrier: the followed path turns back in travel inside the lobe")
    out = {UNSTABLE: (0.0, u0, not on_branch)}
    ends = (d0, d_tr, d_open)
    zero = (d0, u0, 0.0)
    if not on_branch:
        return out | _nodes(problem, followed, inside, zero, (d_open, open_state.u, 0.0), WHOLE, ends, lay, fscale)
    rejoin = (d_tr, trigger[0].u, trigger[0].lam)
    return out | _nodes(problem, followed, inside & (travel < d_tr), zero, rejoin, BRANCH, ends, lay, fscale) \
        | _nodes(problem, followed, inside & (travel > d_tr), rejoin, (d_open, open_state.u, 0.0), TAIL, ends, lay, fscale)


def _nodes(problem, followed, keep, first, last, prefix, ends, lay, fscale) -> dict:
    """One piece's nodes: the followed path's samples `keep` between its end points `first`, `last`
    ((travel, u, λ) each) interpolated in travel at each node's travel (`node_travels` of `ends`)
    and corrected by Newton."""
    ts = np.concatenate([[first[0]], -np.asarray(followed.control, float)[keep], [last[0]]])
    states = np.vstack([first[1], followed.states[keep], last[1]])
    loads = np.concatenate([[first[2]], np.asarray(followed.lam, float)[keep], [last[2]]])
    if prefix != BRANCH and not all(symmetric(v, lay, FOLLOWED_TOL) for v in states[1:-1]):
        raise AnalysisError("energy barrier: the followed path leaves the symmetric path inside the lobe "
                            "other than from the opening to the trigger point")
    out = {}
    for key, d in zip(node_keys(prefix), node_travels(prefix, *ends)):
        u = np.array([np.interp(d, ts, states[:, j]) for j in range(lay.n)])
        if prefix != BRANCH:
            u = lay.S @ (lay.S.T @ u)  # the symmetric path's state (the branch meets it at d_tr)
        u, lam = _newton(problem, u, float(np.interp(d, ts, loads)), d, fscale)
        if prefix == BRANCH and symmetric(u, lay):
            raise AnalysisError("energy barrier: a node of the lobe's branch fell onto the symmetric path")
        out[key] = (lam, u, prefix != BRANCH)
    return out
