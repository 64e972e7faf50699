"""Stability of an axisymmetric state against non-axisymmetric modes cos(n theta).

As in BOSOR and AQUINAS: about each axisymmetric equilibrium the second
variation of the total potential decouples by circumferential wave number n, so
stability against harmonic n is the positive-definiteness of one banded matrix
K_n (five amplitudes per node: U, V, W, B, C, see `shell_element`).  K_n is the
exact second variation of the same discrete energy the path uses (K_0 is the
axisymmetric tangent), plus the follower pressure's load stiffness
(symmetrised: exact when the edges carrying pressure are held) and the edge
springs.  The lowest eigenvalue of K_n changing sign along the path is a
bifurcation into n waves.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import LinAlgError, cholesky_banded, eigvals_banded

from gsgcad.mechanics.arclength import Arc, Point
from gsgcad.mechanics.shell_element import N_DOF, energy_terms, pressure_terms
from gsgcad.mechanics.shell_model import ShellModel

# held harmonic amplitudes (0 U, 1 V, 2 W, 3 B, 4 C) per edge condition, n >= 2:
# an edge that holds r is a fixed ring (U and V), one that holds the rotation holds
# both director tilts (B and C); "roller" and "pinned" leave C to the shear penalty
HELD = {
    "apex": (0, 1, 2, 3, 4),  # every field of wave number n >= 2 vanishes on the axis
    "free": (),
    "clamped": (0, 1, 2, 3, 4),
    "pinned": (0, 1, 2),
    "roller": (2,),
    "guided": (2, 3, 4),
}
_SPRING_DOF = (0, 2, 3)  # radial -> U, axial -> W, rot -> B
_BAND = 2 * 5 - 1  # lower bandwidth of the node-wise numbering


def stiffness_band(model: ShellModel, state: np.ndarray, lam: float, n: int) -> np.ndarray:
    """K_n of the state (nn, 3) at load factor lam, in LAPACK lower-band storage.

    Held amplitudes keep only a diagonal entry equal to the largest one: decoupled,
    their eigenvalues sit at the top of the spectrum and never cross zero.
    """
    _, ke = energy_terms(model.mesh, state, n)
    _, kp = pressure_terms(model.mesh, state, model.pressure, n, model.skin)
    kp = 0.5 * (kp + kp.transpose(0, 2, 1))
    ke = ke - lam * kp
    nn = model.nn
    ndof = 5 * nn
    ne = ke.shape[0]
    dofs = 5 * np.arange(ne)[:, None] + np.arange(N_DOF)[None, :]
    rows = np.broadcast_to(dofs[:, :, None], ke.shape)
    cols = np.broadcast_to(dofs[:, None, :], ke.shape)
    low = rows >= cols
    band = np.zeros((_BAND + 1, ndof))
    np.add.at(band, ((rows - cols)[low], cols[low]), ke[low])
    # edge springs: their n = 0 totals 2 pi r k become pi r k for cos^2 / sin^2 modes
    for end, node in ((0, 0), (1, nn - 1)):
        for k, dof in zip(model.springs[end], _SPRING_DOF):
            band[0, 5 * node + dof] += 0.5 * k
    held = [5 * 0 + d for d in HELD[model.ends[0]]] + [5 * (nn - 1) + d for d in HELD[model.ends[1]]]
    scale = np.max(np.abs(band[0]))
    for j in held:
        band[:, j] = 0.0  # column j below the diagonal
        for off in range(1, _BAND + 1):  # row j left of the diagonal
            if j - off >= 0:
                band[off, j - off] = 0.0
        band[0, j] = scale
    return band


def lowest(model: ShellModel, state: np.ndarray, lam: float, n: int) -> float:
    """Lowest eigenvalue of K_n, relative to its largest diagonal entry (sign = stability)."""
    band = stiffness_band(model, state, lam, n)
    mu = eigvals_banded(band, lower=True, select="i", select_range=(0, 0))
    return float(mu[0] / np.max(band[0]))


def stable(model: ShellModel, state: np.ndarray, lam: float, n: int) -> bool:
    """K_n positive definite (a banded Cholesky succeeds): the cheap test of a scan."""
    try:
        cholesky_banded(stiffness_band(model, state, lam, n), lower=True)
    except LinAlgError:
        return False
    return True


def unstable_waves(model: ShellModel, u: np.ndarray, lam: float, waves: range) -> list[int]:
    """The wave numbers against which the state (free dofs u) at lam is unstable."""
    return [n for n in waves if not stable(model, model.full(u), lam, n)]


def _illinois(f, fa: float, fb: float, xtol: float, max_iter: int = 60):
    """Root of f on [0, 1] with f(0) = fa >= 0 > fb = f(1); f(x) may return None (no state).

    Returns (x, converged): the bracket's far end once it is narrower than xtol.
    """
    a, b, side = 0.0, 1.0, 0
    for _ in range(max_iter):
        if b - a <= xtol:
            return b, True
        x = (a * fb - b * fa) / (fb - fa)
        x = min(max(x, a + 0.01 * (b - a)), b - 0.01 * (b - a))  # keep the bracket shrinking
        fx = f(x)
        if fx is None:
            return b, False
        if fx >= 0:
            a, fa = x, fx
            fb, side = (0.5 * fb, -1) if side == -1 else (fb, -1)
        else:
            b, fb = x, fx
            fa, side = (0.5 * fa, 1) if side == 1 else (fa, 1)
    return b, False


def _unstable(model: ShellModel, path, i: int, live: list[int]) -> list[int]:
    return [n for n in live if not stable(model, model.full(path.states[i]), path.lam[i], n)]


def _first_max(lam: np.ndarray) -> int:
    """Index of the sample just past the path's first load maximum (its last sample if none); on a
    path whose load falls first (a vacuum from an everted state), its first minimum."""
    step = np.diff(lam)
    turn = np.flatnonzero(np.sign(step) == -np.sign(step[0])) if step.size and step[0] != 0 else np.array([])
    return int(turn[0]) + 1 if turn.size else lam.size - 1


def _bisected(model: ShellModel, path, live: list[int], last: int) -> list[int]:
    """The step (as [i]) in which stability against `live` is first lost, by bisection on the
    samples 0..last; [] when the state at `last` is stable against all of them. Assumes one loss
    of stability before `last` (what a rising branch shows: the state only loses stiffness)."""
    if not _unstable(model, path, last, live):
        return []
    lo, hi = 0, last
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if _unstable(model, path, mid, live) else (mid, hi)
    return [hi]


def first_bifurcation(model: ShellModel, problem, path, waves: range, tol: float,
                      until_first_max: bool = False) -> dict:
    """The first non-axisymmetric bifurcation along a traced path (continuation.Path).

    Every wave number is tested (banded Cholesky) at each path sample until one
    fails; inside that step the crossing is refined by Illinois on the lowest
    eigenvalue, at equilibria re-solved (continuation's corrector) on hyperplanes
    across the chord between the two samples.  The earliest crossing wins.  A
    wave number already unstable at the start (a mechanism) is not followed.
    `until_first_max`: only up to the sample past the first load maximum (minimum, where the load
    falls first), the step
    found by bisection (about log2 of the samples tested instead of all of them):
    the onset of an asymmetric opening.
    """
    none = {"n": None, "load_factor": None, "displacement": None, "refined": None,
            "checked_n": [waves.start, waves.stop - 1]}
    live = [n for n in waves if stable(model, model.full(path.states[0]), path.lam[0], n)]
    steps = _bisected(model, path, live, _first_max(path.lam)) if until_first_max else range(1, path.lam.size)
    for i in steps:
        crossed = _unstable(model, path, i, live)
        if not crossed:
            continue
        ends = [(model.full(path.states[j]), path.lam[j]) for j in (i - 1, i)]
        prev = {n: max(lowest(model, *ends[0], n), 0.0) for n in crossed}
        cur = {n: min(lowest(model, *ends[1], n), -1e-300) for n in crossed}
        arc = Arc(problem, tol, 12)
        arc.start(path.states[0])  # fixes the load-factor scale of the arc metric
        u0, l0 = path.states[i - 1], path.lam[i - 1]
        du, dl = path.states[i] - u0, path.lam[i] - l0
        chord = arc.unit(du, dl)
        length = float(np.sqrt(np.dot(arc.w2 * du, du) + arc.c2 * dl * dl))
        base = Point(u0, float(l0), None, None)
        states = {0.0: base, 1.0: Point(path.states[i], float(path.lam[i]), None, None)}

        def state_at(w: float):
            # The equilibrium on the hyperplane w * length along the chord, its guess the nearest
            # state found so far moved along the chord. From the step's start the chord's guess can
            # miss (large_50 at 64 elements: 0.3 % of the step off the path, Newton fails at w = 0.38
            # and 0.5 and holds at 0.1 and 0.9), so a failure first finds the state halfway to the
            # nearest one, then tries again from there.
            for _ in range(8):
                if w in states:
                    break
                near = min((v for v, q in states.items() if q is not None), key=lambda v: abs(v - w))
                q = states[near]
                p = arc.correct(base, chord, w * length, (q.u + (w - near) * du, q.lam + (w - near) * dl))
                if p is not None or abs(w - near) < 1e-3 or state_at(0.5 * (w + near)) is None:
                    states[w] = p
            return states.get(w)

        best = None
        for n in crossed:
            def mu(w: float, n=n):
                p = state_at(w)
                return None if p is None else lowest(model, model.full(p.u), p.lam, n)

            w, ok = _illinois(mu, prev[n], cur[n], 1e3 * tol / max(length, 1e-300))
            if best is None or w < best[0]:
                best = (w, n, ok)
        w, n, ok = best
        p = state_at(w) if w < 1.0 else None
        u, lam = (p.u, p.lam) if p is not None else (path.states[i], path.lam[i])
        return {**none, "n": n, "load_factor": float(lam), "displacement": float(u[model.control]),
                "refined": bool(ok and p is not None)}
    return none
