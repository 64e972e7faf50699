"""Equilibrium paths of a felupe model, with Newton's method on felupe's assembled residual and
tangent (`felupe.tools.fun`, `felupe.tools.jac`).

A path has a parameter λ: a load (the chamber pressure) or a stroke (the prescribed displacement of
a rigid sphere's centre). `follow` steps some prescribed dofs along a given path, optionally with a
load λ left unknown against one controlled dof (bordered system); `follow_arclength` then lets λ
and every displacement be unknown, each step on the plane normal to the last secant
(pseudo-arc-length), which passes limit points of λ and snap-backs of any single displacement.
Steps adapt to Newton's effort and are cut back on failure; a path that cannot be continued raises
`AnalysisError`, never returns a partial answer as a whole one. Units as the model's: mm, N, MPa.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field as dc_field
from typing import Callable, Protocol

import numpy as np
from felupe.tools import fun, jac
from scipy.sparse import csr_matrix, hstack, vstack
from scipy.sparse.linalg import MatrixRankWarning, spsolve

from gsgcad.errors import AnalysisError

MAXITER = 12          # Newton iterations before a step is cut back
GROW, SHRINK = 1.5, 0.5
MIN_STEP_FRACTION = 1e-4  # of the largest step: below it the path is declared stuck
MAX_STEPS = 600           # accepted steps of one arc-length path
BACKTRACK = 4             # halvings of a Newton step that raises the residual
MAX_TURN = np.radians(20)  # largest angle between successive arc-length secants


class _NoConvergence(Exception):
    pass


class Parameter(Protocol):
    """A path parameter λ: how to impose it and how the residual changes with it."""

    def set(self, field, lam: float) -> None: ...

    def get(self, field) -> float: ...

    def derivative(self, field, K, rows: np.ndarray) -> np.ndarray: ...


class PressureLoad:
    """λ is the pressure (MPa) of a felupe pressure item; the load is linear in it."""

    def __init__(self, item):
        self.item = item

    def set(self, field, lam: float) -> None:
        self.item.update(lam)

    def get(self, field) -> float:
        return float(self.item.results.pressure)

    def derivative(self, field, K, rows: np.ndarray) -> np.ndarray:
        lam = self.get(field)
        vec = self.item.assemble.vector(field=self.item.field, pressure=1.0).toarray()[:, 0]
        self.item.update(lam)
        full = np.zeros(int(np.sum(field.fieldsizes)))     # the item knows only the displacements
        full[: len(vec)] = vec * self.item.assemble.multiplier
        return full[rows]


class Stroke:
    """λ is the displacement (mm) of `dofs` along `direction` (per dof) from `base`."""

    def __init__(self, dofs: np.ndarray, direction: np.ndarray, base: np.ndarray):
        self.dofs, self.direction, self.base = dofs, direction, base

    def set(self, field, lam: float) -> None:
        field[0].values.reshape(-1)[self.dofs] = self.base + lam * self.direction

    def get(self, field) -> float:
        u = field[0].values.reshape(-1)[self.dofs] - self.base
        return float(u @ self.direction / (self.direction @ self.direction))

    def derivative(self, field, K, rows: np.ndarray) -> np.ndarray:
        return K[rows][:, self.dofs] @ self.direction


@dataclass
class Control:
    """A prescribed path: `dofs` are set to `values(s)` at path parameter s, `free` are unknown.
    With `load`, its λ is unknown too and the equations are those of `free` plus `dofs` (a single
    controlled dof whose reaction must vanish). `force_tol`: N, on the residual norm."""

    dofs: np.ndarray
    values: Callable[[float], np.ndarray]
    free: np.ndarray
    load: Parameter | None = None
    force_tol: float = 1e-9


@dataclass
class Path:
    """Accepted states: path parameter s and whatever `measure` returned (dicts of floats);
    `ds_max`: an arc-length path's largest step (norm of the free displacements' change, mm)."""

    s: list[float] = dc_field(default_factory=list)
    records: list[dict] = dc_field(default_factory=list)
    ds_max: float = 0.0

    def column(self, key: str) -> np.ndarray:
        return np.array([r[key] for r in self.records])


@dataclass(frozen=True)
class Secant:
    """An earlier state (all unknowns `x`, path parameter `lam`) that gives an arc-length path its
    first direction, and the path's largest step `ds_max` (mm)."""

    x: np.ndarray
    lam: float
    ds_max: float


def newton(items, field, free: np.ndarray, force_tol: float, param: Parameter | None = None,
           lam: float = 0.0, extra_rows: np.ndarray | None = None, plane: np.ndarray | None = None
           ) -> tuple[int, float]:
    """Iterate to equilibrium from the current field; returns (iterations, λ). Without `param` only
    `free` is unknown. With it λ is unknown too, closed either by the equations of `extra_rows`
    (bordered control) or by keeping the corrections of the free dofs orthogonal to `plane`
    (arc-length: the solution lies on the hyperplane through the starting point)."""
    rows = free if extra_rows is None else np.concatenate([free, extra_rows])
    u = np.zeros(int(np.sum(field.fieldsizes)))
    for it in range(MAXITER + 1):
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            # a trial iterate may invert elements: that shows as a non-finite residual, not a warning
            r = fun(items, field)
        res = r[rows]
        norm = np.linalg.norm(res)
        if not np.isfinite(norm):
            raise _NoConvergence("non-finite residual")
        if norm <= force_tol:
            return it, lam
        if it == MAXITER:
            break
        K_all = csr_matrix(jac(items, field))
        K = K_all[rows][:, free]
        if param is not None:
            K = hstack([K, csr_matrix(param.derivative(field, K_all, rows)[:, None])])
            if plane is not None:
                K = vstack([K, csr_matrix(np.append(plane, 0.0)[None, :])])
                res = np.append(res, 0.0)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", MatrixRankWarning)   # a singular tangent gives NaNs
            dx = spsolve(K.tocsc(), -res)
        if not np.all(np.isfinite(dx)):
            raise _NoConvergence("singular tangent")
        u[:] = 0.0
        u[free] = dx[: len(free)]
        lam = _damped_step(items, field, rows, u, norm, param, lam, dx[-1] if param is not None else 0.0)
    raise _NoConvergence(f"residual {norm:.3g} N after {MAXITER} iterations")


def _damped_step(items, field, rows, u, norm, param, lam, dlam) -> float:
    """Take the Newton step u (and dλ), halved up to BACKTRACK times while it raises the residual
    norm above `norm`. A rigid sphere's smoothed gap is curved over a few microns only: a full
    step can jump across it, and undamped Newton then chatters around the equilibrium (as when a
    sphere is put against the skin mid-path). Returns the new λ."""
    alpha = 1.0
    field += u
    lam += dlam
    for _ in range(BACKTRACK):
        if param is not None:
            param.set(field, lam)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            trial = np.linalg.norm(fun(items, field)[rows])
        if np.isfinite(trial) and trial < norm:
            break
        alpha /= 2
        field -= alpha * u
        lam -= alpha * dlam
    if param is not None:
        param.set(field, lam)
    return lam


def _values(field) -> np.ndarray:
    """All unknowns of a field container (displacements, then the mixed fields) as one vector."""
    return np.concatenate([f.values.ravel() for f in field.fields])


def _set_values(field, x: np.ndarray) -> None:
    for f, part in zip(field.fields, np.split(x, np.cumsum(field.fieldsizes)[:-1])):
        f.values[:] = part.reshape(f.values.shape)


def _checkpoint(items):
    return [item.checkpoint() if hasattr(item, "checkpoint") else None for item in items]


def _restore(items, checkpoints):
    for item, ckpt in zip(items, checkpoints):
        if ckpt is not None:
            item.restore(ckpt)


def _accept(items) -> None:
    for item in items:
        item.results.update_statevars()


def follow(items, field, control: Control, s_max: float, step: float,
           measure: Callable[[float], dict], done: Callable[[Path], bool], where: str,
           lam: float = 0.0) -> Path:
    """Trace the prescribed path s = 0 .. s_max in adaptive steps (largest `step`), recording
    `measure(λ)` at each accepted state, until `done(path)`. The state at s = 0 is solved first (it
    may differ from the current field). Predictor: linear extrapolation of the last two states
    (displacements and λ), which carries Newton through the curved parts of a snap-through path."""
    extra = None if control.load is None else control.dofs

    def solve(lam_try):
        return newton(items, field, control.free, control.force_tol, control.load, lam_try, extra)

    path = Path()
    ds = step / 4
    field[0].values.reshape(-1)[control.dofs] = control.values(0.0)
    try:
        _, lam = solve(lam)
    except _NoConvergence as exc:
        raise AnalysisError(f"{where}: no equilibrium at the start of the path ({exc})") from None
    _accept(items)
    path.s.append(0.0)
    path.records.append(measure(lam))
    prev = None                     # (s, unknowns, λ) of the state before the current one
    s = 0.0
    while s < s_max - 1e-12 * s_max and not done(path):
        ckpt, x_now, lam_now = _checkpoint(items), _values(field), lam
        s_new = min(s + ds, s_max)
        if prev is not None:
            k = (s_new - s) / (s - prev[0])
            _set_values(field, x_now + k * (x_now - prev[1]))
            lam = lam_now + k * (lam_now - prev[2])
        field[0].values.reshape(-1)[control.dofs] = control.values(s_new)
        if control.load is not None:
            control.load.set(field, lam)
        try:
            iters, lam = solve(lam)
        except _NoConvergence as exc:
            _restore(items, ckpt)
            _set_values(field, x_now)
            lam = lam_now
            if control.load is not None:
                control.load.set(field, lam)
            ds *= SHRINK
            if ds < MIN_STEP_FRACTION * step:
                raise AnalysisError(f"{where}: no equilibrium beyond s = {s:.4g} mm ({exc})") from None
            continue
        _accept(items)
        prev = (s, x_now, lam_now)
        s = s_new
        path.s.append(s)
        path.records.append(measure(lam))
        if iters <= 4:
            ds = min(ds * GROW, step)
    return path


def follow_arclength(items, field, start: Control, param: Parameter, free: np.ndarray, step: float,
                     measure: Callable[[float], dict], done: Callable[[Path], bool], where: str,
                     max_change: float | None = None, secant: Secant | None = None) -> Path:
    """Trace a path of `param` by pseudo-arc-length continuation in displacement space, `free`
    (all unknown dofs but λ's own) and λ unknown. It starts with `start` up to s = step/4, for a
    direction; then each step lies on the plane normal to the last secant and its length (norm of
    the change of the free displacements, mm) adapts up to what a start step of `step` changed.
    `measure(λ)` is recorded at each state; `path.s` is the start's parameter, then the
    accumulated arc length. `max_change`: the largest change of λ in one step, as a fraction of
    the largest |λ| so far; it keeps a sharp limit point of λ (a snap early on a long path)
    resolved by several samples instead of stepped over. `secant`: go on from the current field
    (first brought to equilibrium at its λ) in the direction from a given earlier state, with no
    start steps: for a path that continues another where `start`'s control could not move on
    (a snap-back in the controlled dof)."""
    states = []

    def record(lam):
        states.append((_values(field), param.get(field)))
        return measure(lam)

    if secant is None:
        path = follow(items, field, start, step / 4, step / 4, record, lambda p: False, where,
                      lam=param.get(field))
        (x_prev, lam_prev), (x_now, lam) = states[-2:]
        seg = np.linalg.norm((x_now - x_prev)[free])
        ds_max = seg * step / (path.s[-1] - path.s[-2])   # the displacement change of a `step` start
    else:
        try:
            newton(items, field, start.free, start.force_tol)
        except _NoConvergence as exc:
            raise AnalysisError(f"{where}: no equilibrium at the start of the path ({exc})") from None
        _accept(items)
        path = Path([0.0], [record(param.get(field))])
        (x_now, lam), x_prev, lam_prev, ds_max = states[-1], secant.x, secant.lam, secant.ds_max
        seg = np.linalg.norm((x_now - x_prev)[free])
    path.ds_max = ds_max
    ds = seg
    s = path.s[-1]
    lam_top = abs(lam)
    while not done(path):
        if len(path.s) > MAX_STEPS:
            raise AnalysisError(f"{where}: no end after {MAX_STEPS} steps")
        ckpt = _checkpoint(items)
        k = ds / seg
        _set_values(field, x_now + k * (x_now - x_prev))
        lam_try = lam + k * (lam - lam_prev)
        param.set(field, lam_try)
        plane = (x_now - x_prev)[free] / seg
        reason = None
        try:
            iters, lam_try = newton(items, field, free, start.force_tol, param, lam_try, plane=plane)
        except _NoConvergence as exc:
            reason = str(exc)
        else:
            # A sharp turn of the path, or a jump of λ, means a limit point is being stepped over
            # (or Newton found another branch): take a shorter step.
            x_new = _values(field)
            dx = (x_new - x_now)[free]
            if np.dot(dx, plane) < np.cos(MAX_TURN) * np.linalg.norm(dx):
                reason = "the path turns too sharply"
            elif max_change is not None and abs(lam_try - lam) > max_change * lam_top:
                reason = "the path parameter jumps"
        if reason is not None:
            _restore(items, ckpt)
            _set_values(field, x_now)
            param.set(field, lam)
            ds *= SHRINK
            if ds < MIN_STEP_FRACTION * ds_max:
                raise AnalysisError(f"{where}: no equilibrium beyond arc length {s:.4g} mm ({reason})")
            continue
        _accept(items)
        lam_top = max(lam_top, abs(lam_try))
        x_prev, lam_prev, x_now, lam = x_now, lam, x_new, lam_try
        seg = np.linalg.norm((x_now - x_prev)[free])
        s += seg
        path.s.append(s)
        path.records.append(measure(lam))
        if iters <= 4:
            ds = min(ds * GROW, ds_max)
    return path
