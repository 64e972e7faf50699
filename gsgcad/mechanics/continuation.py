"""Generic path following: arc-length continuation of r(u, λ) = f_int(u) − λ f_ext(u) = 0
through limit points and snap-backs, with critical points detected, classified and refined,
and a switch at each bifurcation onto the branch an imperfect real structure takes.

Any model (the frame here, the shell of revolution elsewhere) supplies a ``Problem`` and
calls ``trace(problem, max_abs=...)``. Units are the model's; every tolerance here is
dimensionless (see ``arclength``), so the answer does not depend on the unit system or on
the load scale.

Algorithm, per step: Keller pseudo-arc-length corrector from the previous point along its
tangent (sign rule: the new tangent continues the secant of the step just taken, i.e.
positive dot product in the arc metric — robust through limit points and snap-backs; next
to a bifurcation, where K⁻¹f is swamped by the near-null mode, the secant itself is used);
a step is accepted if Newton converges and the tangent turns by less than ``max_angle``;
the step then adapts to the Newton iteration count. Between accepted points a change of
the tangent's index (negative eigenvalues) flags critical points (refined in ``critical``),
a change of sign of λ a zero-load state (stable if the index there is 0).

Whole trace: (1) the perfect structure's primary path, start to end, every critical point
refined; (2) the followed path: the primary path up to its first bifurcation, the other
branch there (algebraic bifurcation equation), followed until it rejoins the primary path
at another of its bifurcations (then the primary path onwards, switching again at the next
one), or until it crosses the mirror-symmetric states (with a mirror: a symmetry-breaking
branch meeting a symmetric one off the primary path, which no index change shows), where
it switches onto that branch, or until the end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from gsgcad.mechanics.arclength import Arc, Point, Tangent
from gsgcad.mechanics.critical import (Crossing, NoEquilibrium, branch_tangent, crossings, mirror_crossing,
                                       zero_load)
from gsgcad.mechanics.kernels import next_tangent, symmetric_mode
from gsgcad.mechanics.symmetry import Mirror


def _norm(x: np.ndarray) -> float:
    """Euclidean norm of a 1-D array (np.linalg.norm's dispatch costs more on short vectors)."""
    return math.sqrt(float(np.dot(x, x)))


@dataclass(frozen=True)
class Problem:
    """Equilibrium r(u, λ) = f_int(u) − λ f_ext(u) = 0 on n free dofs.

    assemble(u, λ) -> (r, K) with K = ∂r/∂u (dense ndarray or scipy sparse), including the
        load stiffness −λ ∂f_ext/∂u of follower loads.
    load(u) -> f_ext(u) = −∂r/∂λ.
    control: index of the control dof (the path stops when |u[control]| passes max_abs).
    scale: per-dof weight of the arc-length norm, 1/length for translations, 0 for
        rotations (or for any dof to leave out of the step length).
    mirror: maps a dof vector to its mirror image (a symmetric mode has mirror(v) == v);
        None when the structure has no mirror symmetry.
    bandwidth: half-bandwidth hint of K (informative; K's type picks the solver).
    symmetric: K is symmetric (no follower loads); picks an exact-inertia factorisation.
    tol_scale: per-dof weights of the Newton convergence test (default: ``scale``, and 1
        for dofs whose scale is 0, i.e. radians for rotations).
    u0: start state at λ = 0 (default zeros); it must be an equilibrium.
    corrector(arc, base, t, h, u_guess, λ_guess, tol, max_iter, project) -> Point | None: an optional
        compiled equivalent of ``Arc.correct``'s Newton loop (it adds its factorisations to
        ``arc.factorizations``); NotImplemented hands the step back to the Python loop.
    refine: how a single eigenvalue crossing is located: "det" (Illinois on det K, with
        bisection where it stalls) or "secant" (``critical._refine_secant``: index-sided
        secant on det K, symmetric paths solved among symmetric states).
    refiner(arc, base, t, a, b, s0, project) -> (h, Point, index, refined, split) | NotImplemented:
        an optional compiled equivalent of ``critical._refine_secant``'s loop (it adds its
        factorisations to ``arc.factorizations``); NotImplemented hands it back to Python.
    stepper(arc, cursor, merge, rules, room, switch) -> (rows, got): an optional compiled
        equivalent of ``_Tracer.run``'s loop while its steps hold no event (rules: the tracer's
        thresholds and step control, see there): rows, the (s, Point) of up to `room` accepted
        steps without a critical point, zero-load state or mirror crossing (their Points carry
        only their state and index), with the cursor moved past them; got, as
        ``_Tracer._attempts`` returns, for the attempts from there (a step with an event, for
        the caller), or None if it stopped before attempting (room, or the control passed
        max_abs). It halves cursor.h and updates cursor.asym as the Python loop does, adds its
        factorisations to ``arc.factorizations``, and got NotImplemented hands the attempt it
        stopped at back to the Python loop (as it does when ``corrector`` is not the model's
        own: the compiled loops run that one's iteration).
    zero_loader(arc, base, t, h, end) -> (h, Point) | NotImplemented: an optional compiled
        equivalent of ``critical.zero_load`` (it adds its factorisations to ``arc.factorizations``);
        NotImplemented hands the search to the Python loop.
    """

    n: int
    assemble: Callable[[np.ndarray, float], tuple]
    load: Callable[[np.ndarray], np.ndarray]
    control: int
    scale: np.ndarray
    mirror: Callable[[np.ndarray], np.ndarray] | None = None
    bandwidth: int | None = None
    symmetric: bool = True
    tol_scale: np.ndarray | None = None
    u0: np.ndarray | None = None
    corrector: Callable | None = None
    refine: str = "det"
    refiner: Callable | None = None
    stepper: Callable | None = None
    zero_loader: Callable | None = None


@dataclass(frozen=True)
class CriticalPoint:
    """A refined point where the tangent K is singular.

    kind: "max" / "min" (limit point: λ extremum along the path) or "bifurcation"
        (a singular K that is not a λ extremum: another branch crosses here).
    lam, control: load factor and control dof value; u: the full state.
    mode: the critical mode (unit null vector of K, largest component positive).
    symmetry: "symmetric" / "antisymmetric" (mode vs its mirror image), None without mirror.
    index: negative eigenvalues of K just before and just after the point.
    refined: located to the solver tolerance (False: bracket only, the solver could not
        converge inside it; the values are then those of the bracket end).
    switched: the followed path left here onto another branch.
    s: arc length (dimensionless) from the start of the path where the point lies.
    """

    kind: str
    lam: float
    control: float
    u: np.ndarray
    mode: np.ndarray
    symmetry: str | None
    index: tuple[int, int]
    refined: bool
    switched: bool
    s: float


@dataclass(frozen=True)
class Equilibrium:
    """A state on the path: load factor, control value, full state, negative eigenvalues."""

    lam: float
    control: float
    u: np.ndarray
    index: int


@dataclass(frozen=True)
class Path:
    """One traced path, samples in path order (refined critical points included).

    lam, control, s (dimensionless arc length), index (negative eigenvalues) and branch
    (segment number: 0 from the start, +1 at each switch onto or back to a branch) are
    arrays of equal length m;
    states is (m, n). critical lists the refined critical points in path order.
    status "ok" (control passed max_abs) or why the path stopped ("failed", "max_steps", or
    "closed": it came back to one of its critical points, a loop); message says where.
    """

    lam: np.ndarray
    control: np.ndarray
    s: np.ndarray
    index: np.ndarray
    branch: np.ndarray
    states: np.ndarray
    critical: tuple[CriticalPoint, ...]
    zero_load: tuple[Equilibrium, ...]
    status: str
    message: str

    @property
    def limit_points(self) -> tuple[CriticalPoint, ...]:
        return tuple(c for c in self.critical if c.kind != "bifurcation")

    @property
    def bifurcations(self) -> tuple[CriticalPoint, ...]:
        return tuple(c for c in self.critical if c.kind == "bifurcation")


@dataclass(frozen=True)
class TraceResult:
    """What ``trace`` found.

    followed: the path a real (imperfect) structure takes: the primary path up to its
        first bifurcation, then the branch switched to, and so on; its critical points
        (path order) include the bifurcations where it switched (``switched=True``).
    primary: the perfect structure's primary path, traced on past every bifurcation
        (the same object as ``followed`` when no switch happened).
    stable_states: zero-load states on ``followed`` with a positive-definite tangent,
        other than the start.
    status: "ok" or "failed" / "max_steps" / "closed" (of ``followed``); message: where and why.
    tol: the dimensionless solver tolerance; steps, factorizations: the work done.
    """

    followed: Path
    primary: Path | None
    stable_states: tuple[Equilibrium, ...]
    status: str
    message: str
    tol: float
    steps: int
    factorizations: int
    options: dict = field(default_factory=dict)


@dataclass
class _Trail:
    """A path being built (mutable), converted to ``Path`` at the end."""

    rows: list = field(default_factory=list)  # (s, branch, Point)
    critical: list = field(default_factory=list)  # CriticalPoint
    zero_load: list = field(default_factory=list)  # (s, Equilibrium)
    switch_at: dict = field(default_factory=dict)  # critical index -> (Point, arrival Tangent, modes)

    def add(self, s: float, branch: int, p: Point) -> None:
        self.rows.append((s, branch, p))

    def extend(self, other: "_Trail", lo: float, hi: float, shift: float, branch: int) -> None:
        """Append other's entries with lo < s <= hi, their s shifted and branch renumbered."""
        self.rows += [(s + shift, branch, p) for s, _, p in other.rows if lo < s <= hi]
        self.critical += [replace(c, s=c.s + shift) for c in other.critical if lo < c.s <= hi]
        self.zero_load += [(s + shift, e) for s, e in other.zero_load if lo < s <= hi]

    def freeze(self, control: int, status: str, message: str) -> Path:
        states = np.array([r[2].u for r in self.rows])
        return Path(
            lam=np.array([r[2].lam for r in self.rows]),
            control=states[:, control].copy(),
            s=np.array([r[0] for r in self.rows]),
            index=np.array([r[2].neg for r in self.rows]),
            branch=np.array([r[1] for r in self.rows]),
            states=states,
            critical=tuple(self.critical),
            zero_load=tuple(e for _, e in self.zero_load),
            status=status,
            message=message,
        )


@dataclass
class _Cursor:
    """Where the tracer stands: point, tangent, step, arc length, branch number."""

    p: Point
    t: Tangent
    h: float
    s: float
    branch: int
    asym: float = 0.0  # largest asymmetry |u − mirror(u)| met on this branch (tol units)


_TANGENT_SLACK = 0.5  # rad
_COS_SLACK = math.cos(_TANGENT_SLACK)
_SAME_POINT = 1e-4  # critical points of one kind closer than this (relative arc length) are one
_ASYMMETRIC = 1e-3  # |u − mirror(u)| / |u| above which a state is not symmetric
_REVISIT = 1e-6  # critical points of one kind and index change this close (dimensionless) are the same
_CLOSED = "closed"
# A crossing that could not be refined inside an accepted step: on a fine shell mesh the step's
# hyperplanes between its ends also cut other branches, and bracket points solved there (indices
# 7-14 between states of index 1 and 0) turned into spurious minima (berry_small at 96 elements:
# three in one step of its closing lobe, -0.131 kPa among them where the lobe's own minimum is
# -0.127). The step is retried at half the length instead, down to `_MULTIPLE` of the first.
_SHORTER = "shorter"
_REJECT = 3.0  # a step whose predictor error is this many times the target is retried shorter
_MULTIPLE = 1e-3  # steps (relative to the first) below which several eigenvalues may cross at once


def _opened(trail: _Trail) -> bool:
    """The trail has passed a load maximum and, after it, a stable (index 0) unloaded state."""
    top = next((c.s for c in trail.critical if c.kind == "max"), None)
    return top is not None and any(s > top and e.index == 0 for s, e in trail.zero_load)


def _symmetry(problem: Problem, modes: np.ndarray) -> str | None:
    """Symmetry of a critical mode; for a multiple point, of each mode class its null space holds."""
    if problem.mirror is None:
        return None
    mirror = problem.mirror
    kinds = []
    for m in modes:
        if isinstance(mirror, Mirror):  # the same test compiled
            symmetric = symmetric_mode(m, mirror.perm, mirror.sgn)
        else:
            mm = mirror(m)
            symmetric = _norm(mm - m) < _norm(mm + m)
        kinds.append("symmetric" if symmetric else "antisymmetric")
    return "+".join(sorted(set(kinds), reverse=True))


def _switch_mode(problem: Problem, modes: np.ndarray) -> np.ndarray:
    """The mode to leave a bifurcation along: the only one, or at a multiple point with a
    mirror the symmetric combination (the one a load-shaped, symmetric imperfection excites)."""
    if len(modes) == 1 or problem.mirror is None:
        return modes[0]
    sym = np.array([0.5 * (m + problem.mirror(m)) for m in modes])
    best = sym[np.argmax(np.sqrt(np.einsum('ij,ij->i', sym, sym)))]
    best /= _norm(best)
    return best * np.sign(best[np.argmax(np.abs(best))])


def _where(problem: Problem, p: Point) -> str:
    return f"load factor {p.lam:.6g}, control {p.u[problem.control]:.6g}"


def _segment_distance(arc: Arc, x: Point, a: Point, b: Point) -> float:
    """Distance (arc metric) from state x to the chord a–b."""
    d = Tangent(b.u - a.u, b.lam - a.lam)
    e = Tangent(x.u - a.u, x.lam - a.lam)
    dd = arc.dot(d, d)
    w = min(max(arc.dot(e, d) / dd, 0.0), 1.0) if dd > 0 else 0.0
    r = Tangent(e.u - w * d.u, e.lam - w * d.lam)
    return float(np.sqrt(max(arc.dot(r, r), 0.0)))


def _next_tangent(arc: Arc, p: Point, q: Point) -> Tangent:
    """Tangent at q, signed along the secant p -> q. Next to a bifurcation K⁻¹f is swamped
    by the near-null mode (0/0 in exact arithmetic); a tangent more than _TANGENT_SLACK away
    from the secant (a true one is within half the step's turn) is replaced by the secant.
    Compiled (``kernels.next_tangent``: arc.unit, arc.tangent and arc.dot's operations in one
    call; in numpy they cost ~10 µs per step)."""
    tu, tlam = next_tangent(arc.w2, arc.c2, p.u, float(p.lam), q.u, float(q.lam),
                            np.ascontiguousarray(q.response(), dtype=float), _COS_SLACK)
    return Tangent(tu, float(tlam))


def _jumps_mirror(problem: Problem, arc: Arc, cur: _Cursor, q: Point) -> bool:
    """On a symmetry-breaking branch, a step that ends (nearly) symmetric, or as the mirror
    image of where it started, has jumped onto a branch that passes close ahead (the
    symmetric one, or our own mirror image near where they all meet): refuse it. A true
    crossing of the symmetric states is taken only once the asymmetry has shrunk to 1 % of
    the largest on the branch."""
    if cur.branch == 0 or problem.mirror is None or cur.h <= 4 * arc.tol:
        return False
    a_p = arc.tw * (cur.p.u - problem.mirror(cur.p.u))
    a_q = arc.tw * (q.u - problem.mirror(q.u))
    n_p, n_q = _norm(a_p), _norm(a_q)
    cur.asym = max(cur.asym, n_p)
    if n_p <= _ASYMMETRIC * _norm(arc.tw * cur.p.u):
        return False
    flipped = np.dot(a_p, a_q) < 0 and n_q > 0.5 * n_p and n_p > 1e-2 * cur.asym
    return n_q < 1e-2 * n_p or flipped


def _ahead(arc: Arc, x: Point, cur: _Cursor) -> bool:
    """Target state x lies on the way of the coming step: within its length along the
    tangent and close to the tangent line (a path of bounded turn per step)."""
    du, dlam = arc.w2 * (x.u - cur.p.u), arc.c2 * (x.lam - cur.p.lam)  # the metric's weights applied
    along = float(np.dot(du, cur.t.u)) + dlam * cur.t.lam
    if not 0.0 < along <= cur.h:
        return False
    off = Tangent(x.u - cur.p.u - along * cur.t.u, x.lam - cur.p.lam - along * cur.t.lam)
    return arc.dot(off, off) <= (0.3 * along) ** 2


def _overshoots(cur: _Cursor, q: Point, r: dict) -> bool:
    """The step may have left the path for another branch: retry it shorter.

    Past a sharp turn of the path (an imperfect bifurcation: a stiff prebuckling path that
    bends over onto a soft mode) the hyperplane far along the old tangent no longer cuts
    our path but another branch nearby, which Newton finds just as readily. Two signs
    give it away: the predictor missed by far more than the step control aims at
    (`_REJECT` times `predictor_error`), or more than one eigenvalue changed sign in one
    step (several critical points passed at once: their refinement on this step's
    hyperplanes would mix branches). A multiple eigenvalue of a symmetric structure
    cannot be split by shorter steps; below `_MULTIPLE` of the first step it is accepted.
    """
    if cur.h <= 4 * r["min_step"]:
        return False
    if q.first > r["big_first"]:
        return True
    return abs(q.neg - cur.p.neg) > 1 and cur.h > r["multiple_h"]


class _Tracer:
    def __init__(self, problem: Problem, max_abs: float, o: dict):
        self.problem, self.max_abs, self.o = problem, max_abs, o
        self.arc = Arc(problem, o["tol"], o["max_iter"])
        self.steps = 0
        self.switches = 0
        # the step refusals' thresholds (the compiled stepper gets them too)
        self.rules = dict(cos_max=float(np.cos(o["max_angle"])), cos_slack=_COS_SLACK, min_step=o["min_step"],
                          big_first=_REJECT * o["predictor_error"], multiple_h=_MULTIPLE * o["step"],
                          asymmetric=_ASYMMETRIC, control=problem.control, max_abs=max_abs,
                          predictor_error=o["predictor_error"], target_iter=o["target_iter"], max_step=o["max_step"])

    def leave(self, p: Point, modes: np.ndarray, arrival: Tangent, h: float) -> tuple[Point, Tangent, Tangent, float] | None:
        """Leave bifurcation p onto its other branch, the way a real structure goes.

        Prefer the direction that moves the control dof away from the start (a snap path is
        driven that way); if the branch leaves the control dof still (a symmetry-breaking
        mode), the one where the load falls; if both fall alike (mirror images), the one
        along +mode (deterministic). Returns the first point on the branch, its tangent,
        and the direction and length of the step taken to it.
        """
        arc, k = self.arc, self.problem.control
        phi = _switch_mode(self.problem, modes)
        T = branch_tangent(arc, p, phi, modes, arrival)
        if T is None:
            return None
        h = 0.5 * min(h, self.o["max_step"])
        travel = np.sign(p.u[k]) or np.sign(arrival.u[k]) or 1.0
        if abs(np.sqrt(arc.w2[k]) * T.u[k]) > 0.1:
            T = T if np.sign(T.u[k]) == travel else -T
            q = arc.correct(p, T, h)
            return None if q is None else (q, _next_tangent(arc, p, q), T, h)
        if np.dot(T.u, phi) < 0:
            T = -T
        trials = [(q, d) for d in (T, -T) if (q := arc.correct(p, d, h)) is not None]
        if not trials:
            return None
        fall = [np.sqrt(arc.c2) * (q.lam - p.lam) for q, _ in trials]
        pick = 0
        if len(trials) == 2 and abs(fall[0] - fall[1]) > 1e-6 * max(abs(fall[0]), abs(fall[1])) + 100 * arc.tol:
            pick = int(fall[1] < fall[0])
        q, d = trials[pick]
        return q, _next_tangent(arc, p, q), d, h

    def _depart(self, trail: _Trail, p: Point, moved: tuple, s: float, branch: int, h: float) -> _Cursor:
        """Record the first step onto a new branch (p -> moved[0], with a zero-load state
        if λ changes sign on it) and return the cursor there."""
        q, tq, d, hd = moved
        if q.lam * p.lam < 0:
            hz, z = zero_load(self.arc, p, d, hd, q)
            trail.zero_load.append((s + hz, Equilibrium(z.lam, float(z.u[self.problem.control]), z.u, z.neg)))
            trail.add(s + hz, branch, z)
        trail.add(s + hd, branch, q)
        return _Cursor(q, tq, h, s + hd, branch)

    def _events(self, cur: _Cursor, q: Point, trail: _Trail, switch: bool) -> _Cursor | str | None:
        """Record critical points and zero-load states in the accepted step cur -> q.

        Without `switch` (the primary path), a critical point met a second time means the
        path has closed on itself (a loop of the perfect structure's symmetric states, which
        the real structure leaves at a bifurcation): ``_CLOSED`` is returned, nothing recorded.

        With `switch`, the path leaves at the first bifurcation in the step; the rest of
        the step belongs to the branch not taken and is dropped; the new cursor is returned.
        """
        arc, pb = self.arc, self.problem
        found = crossings(arc, cur.p, cur.t, cur.h, q, cur.s) if q.neg != cur.p.neg else []
        if any(not c.refined for c in found) and cur.h > self.rules["multiple_h"]:
            return _SHORTER
        if switch and cur.branch > 0 and pb.mirror is not None:
            mirrored = mirror_crossing(arc, cur.p, cur.t, cur.h, q, pb.mirror, cur.s, _ASYMMETRIC)
            if mirrored:  # what lies beyond it belongs to the mirror image of this branch
                found = mirrored + [c for c in found if c.h < mirrored[-1].h and
                                    all(abs(c.h - d.h) > arc.tol for d in mirrored)]
                found.sort(key=lambda c: c.h)
        zero = []
        if cur.s > 0 and q.lam * cur.p.lam <= 0 and q.lam != cur.p.lam:
            zero = [zero_load(arc, cur.p, cur.t, cur.h, q)]
        events = sorted([(c.h, 0, c) for c in found] + [(h, 1, z) for h, z in zero], key=lambda e: e[0])
        for h, is_zero, e in events:
            s = cur.s + h
            if is_zero:
                trail.zero_load.append((s, Equilibrium(e.lam, float(e.u[pb.control]), e.u, e.neg)))
                trail.add(s, cur.branch, e)
                continue
            last = trail.critical[-1] if trail.critical else None
            if last is not None and last.kind == e.kind and s - last.s <= _SAME_POINT * s:
                continue  # the same point again: the index flickered right next to it
            if not switch and any(c.kind == e.kind and c.index == e.index and
                                  arc.distance(c, e.point) <= _REVISIT for c in trail.critical):
                return _CLOSED
            moved = None
            if switch and e.kind == "bifurcation" and self.switches < self.o["max_switches"]:
                moved = self.leave(e.point, e.modes, cur.t, cur.h)
            cp = CriticalPoint(e.kind, e.point.lam, float(e.point.u[pb.control]), e.point.u, e.modes[0],
                               _symmetry(pb, e.modes), e.index, e.refined, moved is not None, s)
            if e.kind == "bifurcation":
                trail.switch_at[len(trail.critical)] = (e.point, cur.t, e.modes)
            trail.critical.append(cp)
            trail.add(s, cur.branch, e.point)
            if moved is not None:
                self.switches += 1
                return self._depart(trail, e.point, moved, s, cur.branch + 1, cur.h)
        return None

    def run(self, cur: _Cursor, trail: _Trail, switch: bool, merge: list[tuple[int, Point]] = ()):
        """Step from cur until the control passes max_abs, the path meets one of the `merge`
        points (bifurcations of the primary path), or it cannot go on.

        Returns (status, message, index of the merge point met or None).
        """
        arc, pb, o = self.arc, self.problem, self.o
        steps = 0
        while True:
            if abs(cur.p.u[pb.control]) >= self.max_abs:
                return "ok", "", None
            if steps >= o["max_steps"]:
                return "max_steps", f"stopped after {steps} steps at {_where(pb, cur.p)}", None
            got = NotImplemented
            if pb.stepper is not None:  # compiled: the steps without events recorded on the way
                rows, got = pb.stepper(arc, cur, merge, self.rules, o["max_steps"] - steps, switch)
                for s, p in rows:
                    trail.add(s, cur.branch, p)
                steps += len(rows)
                self.steps += len(rows)
                if got is None:
                    continue
            if got is NotImplemented:
                got = self._attempts(cur, merge)
            if got[0] == "merged":
                return "merged", "", got[1]
            if got[0] == "failed":
                why = "the path turns too sharply" if got[1] else "the corrector did not converge"
                return "failed", f"{why} at the smallest step, at {_where(pb, cur.p)}", None
            _, q, tq = got
            try:
                moved = self._events(cur, q, trail, switch)
            except NoEquilibrium as e:
                return "failed", f"{e}, in the step from {_where(pb, cur.p)}", None
            if moved is _SHORTER:
                cur.h *= 0.5
                continue
            steps += 1
            self.steps += 1
            if moved is _CLOSED:
                return "closed", f"the path closes on itself (a loop, back at {_where(pb, q)}) short of max_abs", None
            if moved is not None:
                cur = moved
                continue
            trail.add(cur.s + cur.h, cur.branch, q)
            if o["until_limit"] and any(c.kind in ("max", "min") for c in trail.critical):
                return "ok", "stopped past the first limit point (until_limit)", None
            if o["until_open"] and _opened(trail):
                return "ok", "stopped past the open state (until_open)", None
            # the predictor's error grows as h²: aim it at `predictor_error`, and never
            # grow a step whose Newton needed more than `target_iter` iterations
            grow = min(max(math.sqrt(o["predictor_error"] / max(q.first, 1e-300)), 0.5), 2.0)
            grow = min(grow, 1.0) if q.iterations > o["target_iter"] else grow
            cur = _Cursor(q, tq, min(cur.h * grow, o["max_step"]), cur.s + cur.h, cur.branch, cur.asym)

    def _attempts(self, cur: _Cursor, merge) -> tuple:
        """Steps from cur, halved until one is accepted: ("step", q, its tangent), ("merged", j)
        if the step reaches merge target j, or ("failed", converged) below the smallest step
        (converged: the last attempt's corrector did converge, the step was refused)."""
        arc, pb, r = self.arc, self.problem, self.rules
        while True:
            for j, x in merge:
                if _ahead(arc, x, cur):
                    return "merged", j
            q = arc.correct(cur.p, cur.t, cur.h)
            tq = _next_tangent(arc, cur.p, q) if q is not None else None
            if q is None or (arc.dot(cur.t, tq) < r["cos_max"] and cur.h > 4 * r["min_step"]) \
                    or _jumps_mirror(pb, arc, cur, q) or _overshoots(cur, q, r):
                for j, x in merge:  # Newton fails next to a crossing branch: is it the target?
                    if q is None and _segment_distance(arc, x, cur.p, cur.p) <= 2.0 * cur.h:
                        return "merged", j
                cur.h *= 0.5
                if cur.h < r["min_step"]:
                    return "failed", q is not None
                continue
            return "step", q, tq

    def follow(self, primary: _Trail, pstatus: tuple[str, str], step: float) -> tuple[_Trail, str, str]:
        """The real structure's path: the primary path, left at each bifurcation onto the
        other branch, which is followed until it rejoins the primary path at another of its
        bifurcations (then the primary path again, onwards) or reaches the end."""
        pb = self.problem
        out = _Trail()
        out.add(0.0, 0, primary.rows[0][2])
        bifs = sorted(primary.switch_at)
        used: set[int] = set()
        pos, shift, branch = 0.0, 0.0, 0
        while True:
            nxt = next((i for i in bifs if primary.critical[i].s > pos and i not in used), None)
            end = np.inf if nxt is None or self.switches >= self.o["max_switches"] else primary.critical[nxt].s
            out.extend(primary, pos, end if np.isfinite(end) else np.inf, shift, branch)
            if not np.isfinite(end):
                return out, *pstatus
            used.add(nxt)
            p, arrival, modes = primary.switch_at[nxt]
            out.critical.pop()  # re-added below as the point switched at
            moved = self.leave(p, modes, arrival, step)
            c = primary.critical[nxt]
            out.critical.append(replace(c, s=c.s + shift, switched=moved is not None))
            if moved is None:
                pos = c.s
                continue
            self.switches += 1
            branch += 1
            try:
                cur = self._depart(out, p, moved, c.s + shift, branch, 0.5 * step)
            except NoEquilibrium as e:
                return out, "failed", f"{e}, leaving the bifurcation at {_where(pb, p)}"
            targets = [(i, primary.switch_at[i][0]) for i in bifs if i not in used]
            status, message, j = self.run(cur, out, True, targets)
            if j is None:
                return out, status, message
            used.add(j)
            cj = primary.critical[j]
            last = out.rows[-1][0]
            shift = last + _segment_distance(self.arc, primary.switch_at[j][0], out.rows[-1][2], out.rows[-1][2]) - cj.s
            out.critical.append(replace(cj, s=cj.s + shift, switched=True))
            out.add(cj.s + shift, branch, primary.switch_at[j][0])
            pos = cj.s
            branch += 1


_DEFAULTS = dict(
    tol=1e-10,  # Newton correction, dimensionless (state in units of 1/tol_scale, λ of 1/c)
    step=0.02,  # first arc-length step
    max_step=0.1,
    min_step=1e-9,
    max_steps=2000,
    max_iter=12,
    predictor_error=1e-2,  # the step adapts so that the first Newton correction is this size
    target_iter=5,  # a step needing more Newton iterations is not grown
    max_angle=0.25,  # rad: largest turn of the tangent within one step
    switch=True,  # switch onto the real structure's branch at bifurcations
    max_switches=8,
    until_limit=False,  # stop once the path has passed its first limit point
    until_open=False,  # stop once it has passed its first load maximum and then a stable unloaded state
    decreasing=False,  # leave the start with λ decreasing
)


def trace(problem: Problem, *, max_abs: float, **options) -> TraceResult:
    """Follow the equilibrium path of `problem` from u0 (λ = 0, increasing λ first unless
    `decreasing`) until
    |u[control]| passes max_abs.

    The primary path is traced first (every critical point refined, no switching); with
    `switch`, the followed path leaves it at its bifurcations (see ``_Tracer.follow``).
    Options (defaults in ``_DEFAULTS``): tol, step, max_step, min_step, max_steps, max_iter,
    predictor_error, target_iter, max_angle, switch, max_switches, until_limit (then the path ends,
    status "ok", one step past its first limit point instead of at max_abs), until_open (one step
    past the first stable unloaded state beyond its first load maximum: a snap-through's open
    state), decreasing (λ decreases first: from a loaded structure's unloaded second state, the
    load reversed).
    Raises ValueError if the start is a mechanism (singular tangent) or the load does nothing.
    """
    unknown = set(options) - set(_DEFAULTS)
    if unknown:
        raise TypeError(f"trace: unknown options {sorted(unknown)}")
    o = {**_DEFAULTS, **options}
    tr = _Tracer(problem, max_abs, o)
    u0 = np.zeros(problem.n) if problem.u0 is None else problem.u0
    p0 = tr.arc.start(u0)
    t0 = tr.arc.tangent(p0)
    t0 = t0 if (t0.lam > 0) != o["decreasing"] else -t0
    ptrail = _Trail()
    ptrail.add(0.0, 0, p0)
    pstatus = tr.run(_Cursor(p0, t0, o["step"], 0.0, 0), ptrail, switch=False)[:2]
    primary = ptrail.freeze(problem.control, *pstatus)
    if o["switch"] and ptrail.switch_at:
        ftrail, status, message = tr.follow(ptrail, pstatus, o["step"])
        followed = ftrail.freeze(problem.control, status, message)
    else:
        followed = primary
    stable = tuple(e for e in followed.zero_load if e.index == 0)
    return TraceResult(
        followed=followed,
        primary=primary,
        stable_states=stable,
        status=followed.status,
        message=followed.message,
        tol=o["tol"],
        steps=tr.steps,
        factorizations=tr.arc.factorizations,
        options=o,
    )
