"""The arc-length metric, the corrector and the path tangent shared by path following,
critical-point refinement and branch switching.

State x = (u, λ). Lengths are made dimensionless: a displacement dof by the problem's
``scale`` (1/length; 0 drops a dof, e.g. a rotation, from the metric), the load factor by
``c`` = |S·K⁻¹f| at the start, the scaled displacement per unit load factor. A structure
whose load factors are 1e-8 therefore follows the same path, in the same steps, as one
whose load factors are 1e3.

The corrector is Keller's pseudo-arc-length (Riks' hyperplane): Newton on
r(u, λ) = 0 and ⟨t, x − x₀⟩ = h, solved by two back-substitutions with the tangent K
(bordering), so K's band or sparsity is kept.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gsgcad.mechanics.linalg import Factor, factor

_FLOOR = 1e3  # corrections this many tolerances small that stop shrinking count as converged


def _remaining(err: float, prev: float) -> float:
    """Bound on the error left in the state after a correction of size err that followed one
    of size prev: with contraction ρ = err/prev per iteration (linear convergence, the slower
    case; Newton's quadratic convergence leaves far less) the rest is err·ρ/(1 − ρ). Used
    only for ρ <= 1/2, inf otherwise."""
    rho = err / prev if 0.0 < prev < np.inf else np.inf  # no previous correction: no bound
    return err * rho / (1.0 - rho) if rho <= 0.5 else np.inf


@dataclass
class Point:
    """A converged equilibrium with the factorised tangent of its last Newton iterate."""

    u: np.ndarray
    lam: float
    F: Factor
    f: np.ndarray  # reference load f_ext(u)
    iterations: int = 0
    first: float = 0.0  # size of the first Newton correction (dimensionless): the predictor's error
    v: np.ndarray | None = None  # K⁻¹f by F, if the corrector solved it already (else None)

    @property
    def neg(self) -> int:
        return self.F.negative

    def response(self) -> np.ndarray:
        """K⁻¹f with this point's factor: the path tangent's displacement per unit load factor."""
        return self.F.solve(self.f) if self.v is None else self.v


@dataclass(frozen=True)
class Tangent:
    """A unit tangent (in the arc metric) to the path: (du/ds, dλ/ds)."""

    u: np.ndarray
    lam: float

    def __neg__(self) -> "Tangent":
        return Tangent(-self.u, -self.lam)


class Arc:
    """Metric, corrector and tangent for one problem (counts its factorisations)."""

    def __init__(self, problem, tol: float, max_iter: int):
        self.p = problem
        self.tol = tol
        self.max_iter = max_iter
        self.w2 = np.asarray(problem.scale, dtype=float) ** 2
        tw = problem.tol_scale
        self.tw = np.where(self.w2 > 0, np.sqrt(self.w2), 1.0) if tw is None else np.asarray(tw, float)
        self.factorizations = 0
        self.c2 = 1.0  # set by start()

    # -- metric -----------------------------------------------------------------------
    def dot(self, a: Tangent, b: Tangent) -> float:
        return float(np.dot(self.w2 * a.u, b.u) + self.c2 * a.lam * b.lam)

    def unit(self, du: np.ndarray, dlam: float) -> Tangent:
        n = math.sqrt(np.dot(self.w2 * du, du) + self.c2 * dlam * dlam)
        return Tangent(du / n, dlam / n)

    def distance(self, a: Point, b: Point) -> float:
        """Dimensionless distance between two states (all dofs, rotations in radians)."""
        return float(max(np.max(np.abs(self.tw * (a.u - b.u)), initial=0.0), np.sqrt(self.c2) * abs(a.lam - b.lam)))

    # -- equilibrium --------------------------------------------------------------------
    def evaluate(self, u: np.ndarray, lam: float) -> tuple[np.ndarray, Factor, np.ndarray]:
        r, K = self.p.assemble(u, lam)
        self.factorizations += 1
        return r, factor(K, self.p.symmetric), self.p.load(u)

    def start(self, u0: np.ndarray) -> Point:
        """The start state (assumed in equilibrium at λ = 0); fixes the load-factor scale c."""
        r, F, f = self.evaluate(u0, 0.0)
        if F.singular:
            raise ValueError("the tangent at the start is singular (a mechanism)")
        v = F.solve(f)
        c = np.linalg.norm(np.sqrt(self.w2) * v) or np.linalg.norm(self.tw * v)
        if not np.isfinite(c) or c == 0.0:
            raise ValueError("the reference load produces no displacement")
        self.c2 = float(c * c)
        return Point(np.array(u0, dtype=float), 0.0, F, f)

    def tangent(self, p: Point, orient: Tangent | None = None) -> Tangent:
        """Path tangent at p, signed to continue `orient` (the previous tangent's direction)."""
        t = self.unit(p.response(), 1.0)
        return -t if orient is not None and self.dot(t, orient) < 0.0 else t

    def correct(self, base: Point, t: Tangent, h: float, guess: tuple[np.ndarray, float] | None = None,
                *, tol: float | None = None, max_iter: int | None = None, project=None) -> Point | None:
        """Equilibrium on the hyperplane ⟨t, x − base⟩ = h; None if Newton fails.

        Converged when the last correction is below `tol` in dimensionless units (Newton is
        quadratic, so the state is then far more accurate than `tol`), or when the error left
        after it is (``_remaining``: bounded by the corrections' contraction, which saves the
        last factorisation of a quadratically converging step), or when it stalls
        within `_FLOOR`·tol (round-off amplified by a nearly singular K). `tol` and
        `max_iter` default to the Arc's. `project` (a linear map of dof vectors, e.g. onto the
        mirror-symmetric states) is applied to every correction, or None.
        """
        tol = self.tol if tol is None else tol
        max_iter = self.max_iter if max_iter is None else max_iter
        u, lam = (base.u + h * t.u, base.lam + h * t.lam) if guess is None else (guess[0].copy(), guess[1])
        if self.p.corrector is not None:  # the same Newton iteration, compiled
            out = self.p.corrector(self, base, t, h, u, float(lam), tol, max_iter, project)
            if out is not NotImplemented:
                return out
        wt = self.w2 * t.u
        ctl = self.c2 * t.lam
        prev = first = np.inf
        for it in range(1, max_iter + 1):
            r, F, f = self.evaluate(u, lam)
            if F.singular or not np.all(np.isfinite(r)):
                return None
            ab = F.solve(np.column_stack((-r, f)))
            a, b = ab[:, 0], ab[:, 1]
            if project is not None:
                a, b = project(a), project(b)
            g = np.dot(wt, u - base.u) + ctl * (lam - base.lam) - h
            dlam = -(g + np.dot(wt, a)) / (np.dot(wt, b) + ctl)
            du = a + dlam * b
            u = u + du
            lam = lam + dlam
            err = max(np.max(np.abs(self.tw * du)), np.sqrt(self.c2) * abs(dlam))
            if not np.isfinite(err):
                return None
            first = err if it == 1 else first
            # Converged below tol, or stalled at the round-off floor that a nearly singular
            # K (a critical point) raises to about tol: accept either, refuse divergence.
            if err <= tol or _remaining(err, prev) <= tol or (err <= _FLOOR * tol and err > 0.25 * prev):
                return Point(u, float(lam), F, f, it, float(first))
            if it > 2 and err > prev:  # diverging: let the caller cut the step
                return None
            prev = err
        return None
