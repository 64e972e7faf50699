"""The palm's snap-through metrics at a chosen model level and resolution, and the tolerance
ladder that picks the cheapest level and resolution whose estimated error meets a tolerance.

Error estimate of a result = discretisation error (Richardson extrapolation between resolution n
and n/2, convergence order 2) + the level's model-form error (its measured discrepancy against the
reference level, from `gsgcad bench`, stored in `level_errors.json`). The tolerance concerns the
forces and pressures; the finger opening, the open stroke and the energy barrier carry their own
estimates, made the same way (`model_form.OWN_ERRORS`), each relative to its own value.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from importlib import resources

from gsgcad.analysis.metrics import palm_centre_metrics, pressure_metrics, vacuum_metrics
from gsgcad.analysis.model_form import OWN_ERRORS, OwnError, design_error
from gsgcad.analysis.palm_arch import arch_case
from gsgcad.analysis.palm_shell import open_state, shell_case
from gsgcad.errors import AnalysisError
from gsgcad.mechanics import analyze_frame
from gsgcad.mechanics.shell import ShellTrace, shell_answer, trace_shell
from gsgcad.spec import GripperSpec

# Each level's case maker and solver. A solver gives the answer (a dict), or the traced path itself
# (the shell's ShellTrace), which the run keeps for checks on the same path (asymmetry.py).
LEVELS = {
    "arch": (arch_case, analyze_frame),
    "shell": (shell_case, trace_shell),
}
RESOLUTIONS = {"arch": (8, 16, 32, 64, 128), "shell": (8, 16, 32, 64)}
FORCE_KEYS = ("opening_force_N", "trigger_force_N")
PRESSURE_KEYS = ("opening_pressure_kPa", "closing_pressure_kPa")
ORDER = 2  # both levels' elements converge as h² in these loads
# the trough's and the closing pressure's errors are relative to the opening force and pressure (as
# the bench measures the model-form error): near the monostable border they are themselves near 0
SCALES = {"trigger_force_N": "opening_force_N", "closing_pressure_kPa": "opening_pressure_kPa"}


def level_errors(spec: GripperSpec) -> dict:
    """Measured model-form relative error of each reduced level against the reference level, for
    `spec`'s rim (`model_form.design_error`). Unmeasured is infinite: no claim of accuracy can be
    made there."""
    table = json.loads(resources.files("gsgcad.analysis").joinpath("level_errors.json").read_text())
    table = {k: design_error(v, spec) for k, v in table.items()}
    unknown = lambda x: float("inf") if x is None else x  # noqa: E731
    return {k: v | {key: unknown(v.get(key)) for key in ("rel_error", *(own.key for own in OWN_ERRORS))}
            for k, v in table.items()}


@dataclass(frozen=True)
class LevelRun:
    """One level at one resolution: metrics and the answers they were read from (and, where
    the solver kept them, the traced paths by load: 'point', 'pressure', 'vacuum')."""

    level: str
    resolution: int
    metrics: dict
    point: dict
    pressure: dict | None
    wall_time_s: float
    traced: dict = field(default_factory=dict, compare=False, repr=False)
    vacuum: dict | None = None  # the shell's vacuum path from the open state (the closing pressure's)


def run_level(spec: GripperSpec, level: str, resolution: int, pressure: bool = True) -> LevelRun:
    """Trace the palm-centre path (and the pressure path) with `level` at `resolution` elements.
    Where the level's solver gives traced paths (the shell), the pressure path stops past the
    opening pressure and the closing pressure comes from a vacuum path traced from the palm-centre
    path's open state; the arch's pressure path runs on to the open state and gives both."""
    make, solve = LEVELS[level]
    t0 = time.perf_counter()
    answers, traced = {}, {}

    def run(load, what, **start):
        out = solve(make(spec, resolution, load), **start)
        if isinstance(out, ShellTrace):
            traced[load], out = out, shell_answer(out)
        if out["status"] != "ok":
            raise AnalysisError(f"{level} level, {resolution} elements, {what}: {out.get('message') or out['status']}")
        answers[load] = out

    for load, what in (("point", "palm-centre path"), ("pressure", "pressure path"))[:2 if pressure else 1]:
        run(load, what)
    metrics = palm_centre_metrics(answers["point"]) | (pressure_metrics(answers["pressure"]) if pressure else {})
    if pressure and "point" in traced and metrics["bistable"]:
        run("vacuum", "vacuum path from the open state", start=open_state(traced["point"]).u)
        metrics["closing_pressure_kPa"] = vacuum_metrics(answers["vacuum"])["closing_pressure_kPa"]
    return LevelRun(level, resolution, metrics, answers["point"], answers.get("pressure"), time.perf_counter() - t0,
                    traced, answers.get("vacuum"))


def richardson(coarse: dict, fine: dict, keys, scales: dict[str, str] | None = None) -> float:
    """Largest relative change between two resolutions scaled to the fine one's error, (f − c)/(2^p − 1),
    each relative to the fine value of the metric `scales` names for it (default: itself)."""
    worst = 0.0
    for k in keys:
        a, b = coarse.get(k), fine.get(k)
        if a is None and b is None:
            continue
        if a is None or b is None:
            return float("inf")  # a metric appears or vanishes between resolutions: not converged
        scale = fine.get((scales or {}).get(k, k))
        worst = max(worst, abs(b - a) / (2**ORDER - 1) / max(abs(scale if scale is not None else b), 1e-300))
    return worst


def analyze_palm(spec: GripperSpec, level: str | None = None, tolerance: float | None = None,
                 pressure: bool = True) -> tuple[LevelRun, dict]:
    """Metrics of the palm at the cheapest level/resolution meeting `tolerance` (or the forced
    `level`); returns the run and its `model` record (DESIGN.md §5). When no level can meet the
    tolerance, the most accurate one answers and `model.tolerance_met` is false."""
    tol = spec.analysis.tolerance if tolerance is None else tolerance
    keys = FORCE_KEYS + (PRESSURE_KEYS if pressure else ())
    form = level_errors(spec)
    levels = [level] if level else list(LEVELS)
    for lv in levels:
        model_err = form[lv]["rel_error"]
        if model_err >= tol and lv != levels[-1]:
            continue  # this level cannot meet the tolerance at any resolution
        # A level that cannot meet the tolerance anyway is refined until its discretisation error
        # is a tenth of its model-form error (or half the tolerance, if that is looser): resolving
        # it further costs time and buys no accuracy. With no measured model-form error, to half the
        # tolerance.
        if model_err < tol:
            target = tol - model_err
        elif math.isinf(model_err):
            target = tol / 2
        else:
            target = max(tol / 2, model_err / 10)
        prev = None
        for n in RESOLUTIONS[lv]:
            run = run_level(spec, lv, n, pressure)
            if prev is not None:
                disc = richardson(prev.metrics, run.metrics, keys, SCALES)
                if disc <= target or n == RESOLUTIONS[lv][-1]:
                    return run, _model(run, disc, form[lv], tol, prev)
            prev = run
    raise AssertionError("unreachable: the last level always answers")


def _model(run: LevelRun, disc: float, form: dict, tol: float, prev: LevelRun) -> dict:
    model_err = form["rel_error"]
    est = disc + model_err
    known = lambda x: x if x != float("inf") else None  # noqa: E731 - JSON has no infinity: unknown
    own = {o.name: known(_own_error(prev.metrics, run.metrics, o, form[o.key])) for o in OWN_ERRORS}
    return {"level": run.level, "resolution": run.resolution, "estimated_rel_error": known(est),
            "tolerance": tol, "tolerance_met": est <= tol,
            "discretisation_rel_error": known(disc), "model_form_rel_error": known(model_err), **own,
            "model_form_source": form["source"], "compared_with_resolution": prev.resolution,
            "wall_time_s": run.wall_time_s + prev.wall_time_s}


def _own_error(coarse: dict, fine: dict, own: OwnError, form: float) -> float:
    """A metric's own estimated error relative to its value: Richardson between the resolutions plus
    the level's measured model-form error. Where the bench measures it against a scale (the energy
    barrier's: F_open x open stroke), both are on that scale and turned into the metric's own
    relative error here: near the monostable border, where the barrier vanishes, it grows without
    bound."""
    if own.scale is None:
        return richardson(coarse, fine, (own.metric,)) + form
    scale, value = own.scale(fine), fine.get(own.metric)
    if scale is None or not value or own.scale(coarse) is None:
        return float("inf")  # no such state (or none at the coarser resolution): nothing to estimate
    return (abs(value - coarse[own.metric]) / (2**ORDER - 1) / scale + form) * scale / abs(value)
