"""Critical points on one path step: detection, refinement, classification; zero-load
states; and the switch onto the branch a real (imperfect) structure takes at a bifurcation.

All searches run on the step's own parameterisation: the equilibrium on the hyperplane
⟨t, x − x₀⟩ = h' for h' in (0, h), where x₀ and t are the step's start and tangent.

- A critical point is where an eigenvalue of the tangent K crosses zero: the number of
  negative pivots changes. Brackets with several crossings are bisected until each holds
  one; each is then refined by the Illinois method on det K (its sign is that of the
  crossing eigenvalue, its magnitude a ratio to the step start so it stays finite) to a
  bracket narrower than the solver tolerance.
- Limit point (λ extremum) vs bifurcation: dλ/ds changes sign across the final bracket or not.
- Branch switching solves the algebraic bifurcation equation (Keller; Crisfield vol. 2 §16):
  the branches through a simple bifurcation have tangents α·(φ, 0) + β·(v, 1) with
  a11 α² + 2 a12 αβ + a22 β² = 0, aᵢⱼ = φᵀ r''[tᵢ, tⱼ] (second derivatives of the residual
  by central differences); the root away from the arrival tangent is the other branch.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from gsgcad.mechanics.arclength import Arc, Point, Tangent
from gsgcad.mechanics.kernels import mirror_turns, null_vector, symmetric_ends
from gsgcad.mechanics.symmetry import Mirror

_ORTHOGONAL = 1e-4  # |φᵀf|/|f| below which a singular point is a bifurcation, not a limit
_BRACKET_ITER = 4  # Newton iterations allowed for a bracket-narrowing point
_MAX_REFINE = 60  # Illinois/bisection evaluations per crossing (converges in ~10)
_SYMMETRIC = 1e-9  # |u − mirror(u)| / |u| below which a step's end states count as mirror-symmetric
_SECANT_REL = 1e-5  # bracket width, relative to the arc length, where a last secant step is exact


def _norm(x: np.ndarray) -> float:
    """Euclidean norm of a 1-D array (np.linalg.norm's dispatch costs more on short vectors)."""
    return math.sqrt(float(np.dot(x, x)))


@dataclass
class Crossing:
    """A refined zero of the crossing eigenvalue(s) at step parameter h."""

    h: float
    point: Point
    kind: str  # "max" | "min" | "bifurcation"
    modes: np.ndarray  # (k, n) orthonormal null vectors of K (k = multiplicity)
    index: tuple[int, int]  # negative pivots before, after
    refined: bool


def _near(solve, h: float, a, b):
    """(h, solve(h)); where the corrector cannot converge that near the root, the first point
    that converges stepping back towards the farther bracket end (None if none does)."""
    m = solve(h)
    far = b[0] if b[0] - h > h - a[0] else a[0]
    for away in (1e-3, 1e-2, 1e-1):
        if m is not None:
            break
        h = h + away * (far - h)
        m = solve(h)
    return h, m


def _illinois(a, fa, b, fb, side, new, fnew, replaces_a: bool):
    """One Illinois bracket update: `new` (with value fnew) replaces end a or b; the end kept a
    second time in a row has its value halved, so the secant does not stall on one side."""
    if replaces_a:
        return new, fnew, b, (0.5 * fb if side == -1 else fb), -1
    return a, (0.5 * fa if side == 1 else fa), new, fnew, 1


class NoEquilibrium(RuntimeError):
    """A state the path must record (a zero-load state, a crossing of the mirror-symmetric
    states) could not be solved for inside its bracket: the path cannot go on there."""


def _on_step(arc: Arc, base: Point, t: Tangent, h: float, a: tuple[float, Point], b: tuple[float, Point],
             final: bool = False, project=None, spread: float | None = None) -> Point | None:
    """The step's equilibrium at parameter h, started from the chord between brackets a and b
    (None if Newton fails).

    Points that only narrow a bracket need their index and det, not the solver tolerance:
    they converge to 1e-3 of the bracket width (the chord guess is already that close after
    one Newton step), and give up after a few iterations (next to a bifurcation Newton
    stalls; the bracket steps back instead). `final` points, the states a caller records,
    get the full tolerance, and where Newton fails from the chord, a second try from the
    step's tangent predictor on the same hyperplane (kept if it is ``_on_chord``): the chord
    can start Newton off the path where a long step bends (an everted shell dome's
    membrane-stiff directions: 5 negative pivots and a residual of 124-262 N at the chord's
    middle, large_50 at 64 elements), while the step itself converged from the predictor.
    """
    guess = _chord_point(a, b, h)
    if project is not None:  # project: keep the states in a subspace (see _symmetric_states)
        guess = (project(guess[0]), guess[1])
    if final:
        tol, max_iter = None, None
    else:
        spread = b[0] - a[0] if spread is None else spread  # how far the estimate may still be off
        tol, max_iter = max(arc.tol, 1e-3 * spread), _BRACKET_ITER
    m = arc.correct(base, t, h, guess, tol=tol, max_iter=max_iter, project=project)
    if m is None and final:
        m = arc.correct(base, t, h, tol=tol, max_iter=max_iter, project=project)
        m = m if m is not None and _on_chord(arc, m, a, b, h) else None
    return m


def _on_chord(arc: Arc, m: Point, a: tuple[float, Point], b: tuple[float, Point], h: float) -> bool:
    """Equilibrium m at step parameter h lies no farther from the chord a–b than the bracket
    is long: farther, it is another branch crossing the hyperplane (near a bifurcation there
    are several), not the one bracketed."""
    chord = _chord_point(a, b, h)
    gap = Tangent(m.u - chord[0], m.lam - chord[1])
    span = Tangent(b[1].u - a[1].u, b[1].lam - a[1].lam)
    return arc.dot(gap, gap) <= arc.dot(span, span)


def null_space(p: Point, k: int) -> np.ndarray:
    """(k, n) orthonormal basis of the k-dimensional near-null space of p's tangent, by
    block inverse iteration with its factor; each vector signed so its largest entry is > 0.
    One vector with a banded L·D·Lᵀ factor: the same iteration compiled (``kernels.null_vector``)."""
    n = p.u.size
    X = _start_block(n, k)
    if k == 1 and p.F.band is not None:
        return null_vector(*p.F.band, X).T
    for _ in range(3):
        if k == 1:  # one vector: normalising is its QR
            X = p.F.solve(X).reshape(n, 1)
            X /= np.sqrt(np.sum(X * X))
        else:
            X, _ = np.linalg.qr(p.F.solve(X).reshape(n, k))
    big = np.argmax(np.abs(X), axis=0)
    return (X * np.sign(X[big, np.arange(k)])).T


@functools.lru_cache(maxsize=8)
def _start_block(n: int, k: int) -> np.ndarray:
    """The (fixed, seeded) random start block of ``null_space``, shared: never written to (a
    generator per call costs more than the inverse iteration on a small tangent)."""
    return np.random.default_rng(0).standard_normal((n, k))


def _det(p: Point, ref: float) -> float:
    """det K relative to exp(ref) (math on scalars: np.clip's dispatch cost more than the rest)."""
    return p.F.sign * math.exp(min(max(p.F.logdet - ref, -700.0), 700.0))


def _chord_point(a: tuple[float, Point], b: tuple[float, Point], h: float) -> tuple[np.ndarray, float]:
    w = (h - a[0]) / (b[0] - a[0])
    return (1 - w) * a[1].u + w * b[1].u, (1 - w) * a[1].lam + w * b[1].lam


def _chord(arc: Arc, a: tuple[float, Point], b: tuple[float, Point], h: float) -> Point:
    """The state at h interpolated on the chord a–b, with its own tangent factorised."""
    u, lam = _chord_point(a, b, h)
    _, F, f = arc.evaluate(u, lam)
    return Point(u, float(lam), F, f)


def _refine_one(arc: Arc, base: Point, t: Tangent, a: tuple[float, Point], b: tuple[float, Point],
                s0: float) -> Crossing | tuple[float, Point]:
    """Shrink a bracket holding one crossing (or coincident ones) below the tolerance:
    Illinois on det K for a single crossing, bisection on the index for a multiple one.
    A point whose index matches neither end of a single crossing's bracket reveals more
    crossings: it is returned, as (h, point), for the caller to split the bracket there.

    Widths are relative to the arc length s from the path's start (s0 at the step base), so
    that a critical point reached along a short arc (a stiff prebuckling path, where λ grows
    at little displacement) is located as precisely in λ as any other.
    A single crossing stops once its bracket is narrower than `_SECANT_REL`·s: the final
    secant step on the smooth det K then lands within ~width² of the root. (Very near a
    bifurcation the corrector itself turns singular, two branches crossing, and may stop
    converging: the state is then taken on the chord, error ~ width²·curvature.)
    """
    ref = base.F.logdet
    fa, fb = _det(a[1], ref), _det(b[1], ref)
    single = abs(b[1].neg - a[1].neg) == 1
    side = 0
    refined = False
    slow = 0  # consecutive evaluations that did not halve the bracket
    for _ in range(_MAX_REFINE):
        width = b[0] - a[0]
        scale = s0 + 0.5 * (a[0] + b[0])
        # secant unless it stalls (det K is far from linear across a wide bracket when many
        # eigenvalues move: a fine mesh): then bisect, which halves the bracket for sure
        secant = single and np.isfinite(fb - fa) and fb != fa and slow < 2
        if width <= arc.tol * scale or (secant and width <= _SECANT_REL * scale):
            refined = True  # a last secant step below lands within ~width² of the root
            break
        h = 0.5 * (a[0] + b[0])
        if secant:
            h = min(max((a[0] * fb - b[0] * fa) / (fb - fa), a[0] + 1e-3 * width), b[0] - 1e-3 * width)
        h, m = _near(lambda x: _on_step(arc, base, t, x, a, b), h, a, b)
        if m is None:
            refined = width <= _SECANT_REL * scale  # secant: error ~ width²; coincident: ~ width
            break
        if single and m.neg not in (a[1].neg, b[1].neg):
            return h, m
        a, fa, b, fb, side = _illinois(a, fa, b, fb, side, (h, m), _det(m, ref), m.neg == a[1].neg)
    fa, fb = _det(a[1], ref), _det(b[1], ref)  # true values (Illinois scaled them)
    secant = single and np.isfinite(fb - fa) and fb != fa
    hc = (a[0] * fb - b[0] * fa) / (fb - fa) if secant else 0.5 * (a[0] + b[0])
    pc = _on_step(arc, base, t, hc, a, b, final=True) or _chord(arc, a, b, hc)
    modes = null_space(pc, max(abs(b[1].neg - a[1].neg), 1))
    return Crossing(hc, pc, _kind(base, t, pc, modes), modes, (a[1].neg, b[1].neg), bool(refined))


def _symmetric_states(arc: Arc, a: Point, b: Point):
    """The projection onto mirror-symmetric states if the step's ends a and b are symmetric
    (the primary path of a symmetric structure), else None. The corrector restricted to
    symmetric states stays regular at a symmetry-breaking bifurcation, where the full one
    turns singular (two branches cross the hyperplane there) and converges slowly or onto
    the other branch."""
    mirror = arc.p.mirror
    if mirror is None:
        return None
    if isinstance(mirror, Mirror):  # the same test compiled
        return SymmetricPart(mirror) if symmetric_ends(arc.tw, a.u, b.u, mirror.perm, mirror.sgn, _SYMMETRIC) else None
    size = max(_norm(arc.tw * a.u), _norm(arc.tw * b.u))
    if all(_norm(arc.tw * (q.u - mirror(q.u))) <= _SYMMETRIC * size for q in (a, b)):
        return SymmetricPart(mirror)
    return None


class SymmetricPart:
    """v -> ½(v + mirror(v)), the projection onto mirror-symmetric states (a model's compiled
    corrector recognises it by its type and applies its own copy of the mirror)."""

    def __init__(self, mirror):
        self.mirror = mirror

    def __call__(self, v: np.ndarray) -> np.ndarray:
        return 0.5 * (v + self.mirror(v))


def _refine_secant(arc: Arc, base: Point, t: Tangent, a: tuple[float, Point], b: tuple[float, Point],
                   s0: float) -> Crossing | tuple[float, Point]:
    """Locate one eigenvalue crossing (index change of one) between brackets a and b to the
    solver tolerance: the secant method on det K, safeguarded by the bracket (Illinois).
    Every point is a corrector solution on the step's hyperplane family; on a symmetric path
    it is solved among symmetric states (``_symmetric_states``), so Newton converges
    quadratically up to a symmetry-breaking bifurcation itself instead of stalling (or
    jumping onto the crossing branch) next to it. Which side of the crossing a point lies on
    is read off its index (exact for a symmetric K); det K gives the secant its magnitudes.
    A point need only be as precise as the estimate it tests is likely to be (the secant's
    last move), so each gains about three digits. Stops when the bracket or the secant's move
    is below the tolerance relative to the arc length, and solves that last point to full
    tolerance. Returns (h, point) instead if a point shows a hidden second crossing (as
    _refine_one does)."""
    keep = _symmetric_states(arc, a[1], b[1])
    if arc.p.refiner is not None:  # the same loop, compiled
        out = arc.p.refiner(arc, base, t, a, b, s0, keep)
        if out is not NotImplemented:
            hc, pc, index, refined, split = out
            if split:
                return hc, pc
            modes = null_space(pc, 1)  # the compiled loop returns only a converged (regular) pc
            return Crossing(hc, pc, _kind(base, t, pc, modes), modes, index, bool(refined))
    ref = base.F.logdet
    fa, fb = abs(_det(a[1], ref)), -abs(_det(b[1], ref))
    side = 0
    last = hc = None
    refined = False
    slow, moved = 0, np.inf  # consecutive secant moves that did not halve; the last move
    for _ in range(_MAX_REFINE):
        width = b[0] - a[0]
        scale = s0 + 0.5 * (a[0] + b[0])
        # secant unless it stalls (det K is far from linear across a wide bracket when many
        # eigenvalues move: a fine mesh): then bisect, which halves the bracket for sure
        secant = np.isfinite(fb - fa) and fb != fa and slow < 2
        h = (a[0] * fb - b[0] * fa) / (fb - fa) if secant else 0.5 * (a[0] + b[0])
        h = min(max(h, a[0] + 1e-3 * width), b[0] - 1e-3 * width)
        if width <= arc.tol * scale or (secant and last is not None and abs(h - last) <= arc.tol * scale):
            hc, refined = h, True
            break
        spread = width if last is None or not secant else min(width, abs(h - last))
        # stalling: a secant move that is not under half the one before
        slow = slow + 1 if secant and spread > 0.5 * moved else 0
        moved = spread if secant else np.inf
        last = h if secant else None
        h, m = _near(lambda x: _on_step(arc, base, t, x, a, b, project=keep, spread=spread), h, a, b)
        if m is None:
            break
        if m.neg not in (a[1].neg, b[1].neg):
            return h, m
        first = m.neg == a[1].neg
        fm = abs(_det(m, ref))
        a, fa, b, fb, side = _illinois(a, fa, b, fb, side, (h, m), fm if first else -fm, first)
    if hc is None:  # the corrector gave up inside the bracket: its secant root, on the chord
        fa, fb = abs(_det(a[1], ref)), -abs(_det(b[1], ref))
        hc = (a[0] * fb - b[0] * fa) / (fb - fa)
        refined = b[0] - a[0] <= _SECANT_REL * (s0 + hc)
    pc = _on_step(arc, base, t, hc, a, b, final=True, project=keep) or _chord(arc, a, b, hc)
    # an exactly singular K (the chord point hit the root): its mode from the nearer bracket end
    modes = null_space(pc if not pc.F.singular else (a if hc - a[0] < b[0] - hc else b)[1], 1)
    return Crossing(hc, pc, _kind(base, t, pc, modes), modes, (a[1].neg, b[1].neg), bool(refined))


def _kind(base: Point, t: Tangent, pc: Point, modes: np.ndarray) -> str:
    """Limit point if the load does work on a critical mode (φᵀf ≠ 0: λ cannot grow
    through the point), else bifurcation. A limit point is a max if λ was rising."""
    work = max(abs(w) for w in (modes @ pc.f).tolist()) / _norm(pc.f)  # np.max's value, without its dispatch
    if work <= _ORTHOGONAL:
        return "bifurcation"
    return "max" if t.lam > 0 else "min"


def crossings(arc: Arc, base: Point, t: Tangent, h: float, end: Point, s0: float) -> list[Crossing]:
    """All eigenvalue crossings between base (h' = 0, arc length s0 from the path's start)
    and end (h' = h), in path order."""
    found: list[Crossing] = []
    todo = [((0.0, base), (h, end))]
    while todo:
        a, b = todo.pop()
        jumps = abs(b[1].neg - a[1].neg)
        if jumps == 0:
            continue
        hm = 0.5 * (a[0] + b[0])
        m = None
        if jumps > 1 and b[0] - a[0] > 1e3 * arc.tol * (s0 + hm):
            m = _on_step(arc, base, t, hm, a, b)
        if jumps == 1 or m is None or m.neg in (a[1].neg, b[1].neg) and b[0] - a[0] < 1e-3 * h:
            if jumps == 1 and arc.p.refine == "secant":
                c = _refine_secant(arc, base, t, a, b, s0)
            else:
                c = _refine_one(arc, base, t, a, b, s0)  # one crossing, or coincident ones
            if isinstance(c, Crossing):
                found.append(c)
                continue
            hm, m = c
        todo += [(a, (hm, m)), ((hm, m), b)]
    return _merged(sorted(found, key=lambda c: c.h), 1e-6 * (s0 + h))


def _merged(found: list[Crossing], gap: float) -> list[Crossing]:
    """One crossing per location. Next to a singular point a pivot-free factorisation may
    count a flickering index, so one root can be bracketed several times: a cluster closer
    than `gap` is one point with the cluster's net index change (none: no point)."""
    out: list[Crossing] = []
    group: list[Crossing] = []
    for c in found + [None]:
        if c is not None and group and c.h - group[-1].h <= gap:
            group.append(c)
            continue
        if group:
            first, last = group[0], group[-1]
            if last.index[1] != first.index[0]:
                first.index = (first.index[0], last.index[1])
                out.append(first)
        group = [c]
    return out


def step_root(arc: Arc, base: Point, t: Tangent, h: float, end: Point, fun, what: str) -> tuple[float, Point]:
    """The state between base and end where the dimensionless fun(point) vanishes (it
    changes sign across the step), by the Illinois method on the step parameter. Where the
    corrector cannot converge (next to a bifurcation) it steps back from the root; if it
    cannot converge there either, the last bracket's secant root is taken on the chord only
    if the bracket is narrower than the tolerance (the chord point is then an equilibrium to
    it), else NoEquilibrium is raised, saying `what` was sought."""
    a, b = (0.0, base), (h, end)
    fa, fb = fun(base), fun(end)
    side = 0

    def solve(hm: float) -> Point | None:
        m = _on_step(arc, base, t, hm, a, b, final=True)
        return m if m is not None and _on_chord(arc, m, a, b, hm) else None

    for _ in range(_MAX_REFINE):
        width = b[0] - a[0]
        hm = min(max((a[0] * fb - b[0] * fa) / (fb - fa), a[0] + 1e-3 * width), b[0] - 1e-3 * width)
        hm, m = _near(solve, hm, a, b)
        if m is None:
            break
        fm = fun(m)
        if abs(fm) <= arc.tol or width <= arc.tol:
            return hm, m
        a, fa, b, fb, side = _illinois(a, fa, b, fb, side, (hm, m), fm, fm * fa > 0)
    if b[0] - a[0] > arc.tol:
        raise NoEquilibrium(f"no equilibrium found for {what}: the corrector failed inside the bracket"
                            f" [{a[0]:.6g}, {b[0]:.6g}] of the step's arc length, wider than the tolerance")
    fa, fb = fun(a[1]), fun(b[1])
    hm = (a[0] * fb - b[0] * fa) / (fb - fa)
    return hm, _chord(arc, a, b, hm)


def zero_load(arc: Arc, base: Point, t: Tangent, h: float, end: Point) -> tuple[float, Point]:
    """The state with λ = 0 between base and end (λ changes sign across the step)."""
    if arc.p.zero_loader is not None:  # the same search, compiled
        out = arc.p.zero_loader(arc, base, t, h, end)
        if out is not NotImplemented:
            return out
    return step_root(arc, base, t, h, end, lambda p: np.sqrt(arc.c2) * p.lam, "the zero-load state")


def mirror_crossing(arc: Arc, base: Point, t: Tangent, h: float, end: Point, mirror, s0: float,
                    asymmetric: float) -> list[Crossing]:
    """A branch crossing the mirror-symmetric states within the step (its antisymmetric part
    turns over), with the crossings before it, or []. Such a branch grew out of a symmetric
    one at a symmetry-breaking bifurcation and meets a symmetric branch again here, at
    another one; its index is the same on both sides (the branch goes on as its own mirror
    image, whose own critical points cancel the index changes of ours), so only this test
    sees it, and the index is compared just before it for the crossings on the way.
    asymmetric: |u − mirror(u)|/|u| below which the base counts as symmetric (no test)."""
    tw = arc.tw
    if isinstance(mirror, Mirror) and not mirror_turns(tw, base.u, end.u, mirror.perm, mirror.sgn, asymmetric):
        return []  # the common case, by the same test compiled
    ab = tw * (base.u - mirror(base.u))
    ae = tw * (end.u - mirror(end.u))
    size = _norm(tw * base.u)
    if _norm(ab) <= asymmetric * size or np.dot(ab, ae) >= 0.0:
        return []
    ref = ab / _norm(ab)
    hc, pc = step_root(arc, base, t, h, end, lambda p: float(np.dot(tw * (p.u - mirror(p.u)), ref)),
                       "the crossing of the mirror-symmetric states")
    hb = (1.0 - 1e-3) * hc
    pre = _on_step(arc, base, t, hb, (0.0, base), (hc, pc), final=True)
    before = crossings(arc, base, t, hb, pre, s0) if pre is not None and pre.neg != base.neg else []
    return before + [Crossing(hc, pc, "bifurcation", null_space(pc, 1), (base.neg, end.neg), True)]


def _second_difference(arc: Arc, p: Point, d: Tangent, eps: float) -> np.ndarray:
    """r''[d, d] at p by central differences (d unit in the arc metric)."""
    R = lambda s: arc.p.assemble(p.u + s * d.u, p.lam + s * d.lam)[0]  # noqa: E731
    return (R(eps) + R(-eps) - 2.0 * R(0.0)) / (eps * eps)


def branch_tangent(arc: Arc, p: Point, phi: np.ndarray, modes: np.ndarray, arrival: Tangent) -> Tangent | None:
    """Tangent of the branch through bifurcation p along mode phi (unit, in the span of
    the null basis `modes`) other than the branch arrived on (unsigned)."""
    w_phi = np.dot(arc.w2 * phi, phi)
    if w_phi <= 0.0:
        return None  # the mode has no displacement in the metric: cannot be followed
    v = p.response()
    v = v - modes.T @ (modes @ v)  # the particular solution, free of the (ill-determined) null part
    t1, t0 = arc.unit(phi, 0.0), arc.unit(v, 1.0)
    eps = 1e-4
    a11 = phi @ _second_difference(arc, p, t1, eps)
    a22 = phi @ _second_difference(arc, p, t0, eps)
    plus = Tangent(t1.u + t0.u, t1.lam + t0.lam)
    minus = Tangent(t1.u - t0.u, t1.lam - t0.lam)
    a12 = 0.25 * (phi @ _second_difference(arc, p, plus, eps) - phi @ _second_difference(arc, p, minus, eps))
    # a11 cos² + 2 a12 cos sin + a22 sin² = 0  <=>  R cos(2θ − δ) = −(a11 + a22)/2
    half_sum, half_diff = 0.5 * (a11 + a22), 0.5 * (a11 - a22)
    R, delta = np.hypot(half_diff, a12), np.arctan2(a12, half_diff)
    if R == 0.0 or abs(half_sum) > R:
        candidates = [t1]  # no real pair of branches: fall back to the pure mode
    else:
        acos = np.arccos(-half_sum / R)
        candidates = []
        for th in (0.5 * (delta + acos), 0.5 * (delta - acos)):
            candidates.append(arc.unit(np.cos(th) * t1.u + np.sin(th) * t0.u, np.cos(th) * t1.lam + np.sin(th) * t0.lam))
    return min(candidates, key=lambda c: abs(arc.dot(c, arrival)))
