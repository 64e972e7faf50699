"""Global start: monomial scaling laws of the metrics over the design box, fitted to a small
sample of traced arch paths (or of another level's: `measure`), and the geometric program they make
(cvxpy, disciplined GP).

Each metric m the run uses is fitted as m ≈ c · Π xᵢ^aᵢ by least squares in log space (a power law
per dimension: the way forces of shells and arches scale with thickness, rise and span). With
monomial metrics, every target (m ≥ min, m ≤ max), the box and the objective are GP-compatible,
so the GP's optimum is the global optimum of the fitted model; the local solve starts there.
Samples whose design is not bistable or not a valid spec carry no metric and are left out (the
summary says how many). The fit's error is reported per metric: relative RMS and largest.
"""

from __future__ import annotations

from collections.abc import Callable

import cvxpy as cp
import numpy as np
from scipy.stats import qmc

from gsgcad.design.arch_casadi import layout
from gsgcad.design.run import Run, apply, spec_value
from gsgcad.design.sand import grasped, needed, scales_with_modulus
from gsgcad.design.warm import guess_metrics, warm_start
from gsgcad.errors import AnalysisError, InputError
from gsgcad.spec import GripperSpec

SEED = 0          # the sample is deterministic
SIGN = {"closing_pressure_kPa": -1.0}  # metrics that are negative where defined: the fit is of −m
ELEMENTS = 16     # a fit needs trends, not the last digit


def sample(run: Run, count: int, measure: Callable[[GripperSpec], dict] | None = None) -> tuple[np.ndarray, list[dict]]:
    """Latin-hypercube points of the box (count, nv) and the metrics at each ({} if none): the
    arch's warm start traced at ELEMENTS elements, or `measure(spec)`."""
    names = list(run.variables)
    lo, hi = run.box()
    pts = qmc.scale(qmc.LatinHypercube(len(names), seed=SEED).random(count), lo, hi)
    measure = measure or arch_measure(run)
    out = []
    for p in pts:
        try:
            out.append(measure(apply(run.base, dict(zip(names, map(float, p))), "sample")))
        except (InputError, AnalysisError):
            out.append({})
    return pts, out


def arch_measure(run: Run) -> Callable[[GripperSpec], dict]:
    """The metrics of a design by the arch's warm start traced at ELEMENTS elements."""
    paths, objects = needed(run), grasped(run)
    lay = layout(run.base, ELEMENTS)  # its dof numbering is the same in every design
    return lambda spec: guess_metrics(warm_start(spec, lay, paths, objects), lay)


def fit_monomial(X: np.ndarray, y: np.ndarray) -> tuple[float, np.ndarray, float, float]:
    """Least-squares m = c Π x^a in log space; returns c, a, relative RMS error, largest error."""
    A = np.column_stack([np.ones(len(y)), np.log(X)])
    coef, *_ = np.linalg.lstsq(A, np.log(y), rcond=None)
    rel = np.exp(A @ coef) / y - 1.0
    return float(np.exp(coef[0])), coef[1:], float(np.sqrt(np.mean(rel**2))), float(np.max(np.abs(rel)))


def gp_start(run: Run, count: int | None = None, measure: Callable[[GripperSpec], dict] | None = None,
             label: str = f"{ELEMENTS}-element arch") -> dict:
    """The GP start from `count` samples (default: the run's `solver.gp_samples`) measured by
    `measure` (default: the arch, `sample`; `label` names it in the summary): {"x": {path:
    value}, or None if too few samples had a metric to fit it, "fits": {metric: (c, exponents, rms, max)},
    "status", "summary": str, "samples": the sampled designs that had every metric, as {path: value}
    dicts, those nearest to meeting the targets first}."""
    names = list(run.variables)
    measure = measure or arch_measure(run)
    pts, mets = sample(run, count or run.model.solver.gp_samples, measure)
    used = sorted(set(run.targets) | ({run.model.objective.name} if run.model.objective else set()) - set(names))
    complete = sorted((i for i, d in enumerate(mets) if d and all(d.get(m) is not None for m in used)),
                      key=lambda i: _shortfall(run, mets[i]))
    samples = [dict(zip(names, map(float, pts[i]))) for i in complete]
    fits = {}
    for m in used:
        sg = SIGN.get(m, 1.0)
        rows = [i for i, d in enumerate(mets) if d.get(m) is not None and sg * d[m] > 0]
        if len(rows) < len(names) + 2:
            # no fit: the sampled designs themselves, best first, are the starts left
            why = (f"only {len(rows)} of {len(pts)} samples ({label}) have a {'positive' if sg > 0 else 'negative'} {m}: "
                   f"too few to fit {len(names) + 1} coefficients")
            return {"x": None, "fits": fits, "status": why, "summary": f"No geometric program: {why}.", "samples": samples}
        fits[m] = fit_monomial(pts[rows], np.array([sg * mets[i][m] for i in rows]))
    x = cp.Variable(len(names), pos=True)
    mono = {m: c * cp.prod(cp.hstack([x[i] ** float(a[i]) for i in range(len(names))]))
            for m, (c, a, _, _) in fits.items()}
    lo, hi = run.box()
    cons = [x >= lo, x <= hi]
    e_rel = run.model.robust.get("E_rel", 0.0)
    for m, b in run.targets.items():
        f_lo, f_hi = ((1 - e_rel), (1 + e_rel)) if scales_with_modulus(m) else (1.0, 1.0)
        lower, upper = b.min, b.max
        if SIGN.get(m, 1.0) < 0:
            # the fit is of |m| = −m: m >= min is |m| <= −min at its largest spread, and so on
            lower, upper = (None if b.max is None else -b.max), (None if b.min is None else -b.min)
        if lower is not None and lower > 0:
            cons.append(lower / (f_lo * mono[m]) <= 1)
        if upper is not None:
            if upper <= 0:
                continue  # no positive |m| meets it: the GP cannot say more than the local solve will
            cons.append(f_hi * mono[m] / upper <= 1)
    ob = run.model.objective
    x0 = np.array([spec_value(run.base, n) for n in names])
    if ob is None:  # the nearest design, in ratios, to the base
        objective = cp.sum(cp.hstack([x[i] / x0[i] + x0[i] / x[i] for i in range(len(names))]))
    else:
        term = x[names.index(ob.name)] if ob.name in names else mono[ob.name]
        objective = term if ob.sign * SIGN.get(ob.name, 1.0) > 0 else 1 / term
    prob = cp.Problem(cp.Minimize(objective), cons)
    try:
        prob.solve(gp=True)
    except cp.SolverError:
        pass
    ok = prob.status in ("optimal", "optimal_inaccurate")
    start = np.clip(np.asarray(x.value, float), lo, hi) if ok else np.clip(x0, lo, hi)
    if ok:
        # the GP's start takes its place among the samples by its own metrics (the fits can be poor)
        try:
            got = measure(apply(run.base, dict(zip(names, map(float, start))), "GP start"))
        except (InputError, AnalysisError):
            got = {}
        if got and all(got.get(m) is not None for m in used):
            samples.append(dict(zip(names, map(float, start))))
            mets_of = [mets[i] for i in complete] + [got]
            order = sorted(range(len(samples)), key=lambda k: _shortfall(run, mets_of[k]))
            samples = [samples[k] for k in order]
    lines = [f"{sum(all(d.get(m) is not None for m in used) for d in mets)} of {len(pts)} Latin-hypercube samples "
             f"of the box traced ({label}) had the metrics; monomial fits m = c · Π xᵢ^aᵢ:", "",
             "| metric | c | exponents (" + ", ".join(f"`{n}`" for n in names) + ") | RMS rel. error | max rel. error |",
             "|---|---|---|---|---|"]
    for m, (c, a, rms, mx) in fits.items():
        lines.append(f"| `{m}` | {c:.4g} | {', '.join(f'{v:.3g}' for v in a)} | {rms:.3g} | {mx:.3g} |")
    lines += ["", f"Geometric program: {prob.status}; start " +
              ", ".join(f"`{n}` = {v:.4g}" for n, v in zip(names, start)) +
              ("" if ok else " (the base design: the fitted targets admit no design in the box)")]
    return {"x": dict(zip(names, map(float, start))), "fits": fits, "status": prob.status,
            "summary": "\n".join(lines), "samples": samples}


def _shortfall(run: Run, metrics: dict) -> tuple[float, float]:
    """A sample's order as a start: its targets' normalised shortfalls summed, then its objective."""
    short = 0.0
    for m, b in run.targets.items():
        v = metrics[m]
        if b.min is not None:
            short += max(b.min - v, 0.0) / max(abs(b.min), 1e-9)
        if b.max is not None:
            short += max(v - b.max, 0.0) / max(abs(b.max), 1e-9)
    ob = run.model.objective
    return short, 0.0 if ob is None or ob.name in run.variables else ob.sign * metrics[ob.name]
