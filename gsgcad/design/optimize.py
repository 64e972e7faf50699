"""`gsgcad optimize`: tune a spec to a run's targets (issue 7).

1. start: the base design (or the GP start of `gp_start` when `solver.gp_samples` > 0; when the
   start's path lacks a needed point, e.g. it is not bistable, a sampled start: `_start`);
2. warm start: the arch's primary paths traced at the start, their critical points read off (and,
   for an energy barrier, the followed path's negative lobe: `barrier`);
3. local solve: IPOPT on the SAND formulation (`sand`, exact derivatives from casadi), in
   trust-region steps: a step counts only if the paths traced again at its design have the points
   the solve followed and its merit improved (`_local`); when the two opening candidates meet, the
   other one is made the path's first. With a robust box, the nominal design is solved first, then
   every corner is added, each warm-started from its own trace;
   A scene object's holding force (or safety factor) is the closed form of `grasp_model` in the
   solve's states; the closure it freezes is fitted over the variables at each step's start, and
   a step is judged with its design closed on again (the real contacts and SOCP);
4. verification: the optimum (and every corner of the robust box) re-analysed with the full traced
   path (`_analysed`: arch level, refined to half the run's tolerance), and each grasped object
   by the analysis's own grasp (`palm_drive.finger_drive`, `grasp.grasp`). A target met there,
   within the verification's own discretisation error, is met; otherwise the difference between the
   verified and the casadi value is added to the solve's metric (output space mapping: the casadi
   model is the coarser arch) and it solves again, at most MAX_ROUNDS times. Still missed:
   AnalysisError naming the target and by how much at the best design found (exit 3). A grasp that
   the verification finds refused (the object does not pass the open fingers) moves the bound on
   the finger opening by the verified minus the solve's opening instead (a cliff, not an offset).
   With `verify: {level: shell}` the verification is the shell level's (`_shell_analysed`) and
   each target's correction a factor, shell over arch value (`_correct`: first order in the
   variables from the second round, by Broyden's update; an offset for a metric that changes
   sign between the levels). A target the shell level does not give (the palm is not bistable
   there) gets no correction: it stays missed and the run ends with exit 3 naming it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from gsgcad.analysis.grasp import grasp
from gsgcad.analysis.metrics import pressure_metrics
from gsgcad.analysis.palm import FORCE_KEYS, PRESSURE_KEYS, RESOLUTIONS, LevelRun, level_errors, richardson, run_level
from gsgcad.analysis.palm_arch import arch_case
from gsgcad.analysis.palm_drive import finger_drive
from gsgcad.design.arch_casadi import layout
from gsgcad.design.gp_start import gp_start
from gsgcad.design.run import WALLS, Run, apply, spec_value
from gsgcad.design.grasp_model import FIT_SPAN, HOLD_METRICS, fit, split
from gsgcad.design.sand import (FORCE_LIKE, OPEN_BIAS, SCALE, SLOPE, Sand, SolveResult, corner_bias, corner_scale,
                                corner_slope, corners,
                                grasped, needed, spread, swapped)
from gsgcad.design.warm import finger_drive as model_finger_drive, guess_metrics, warm_start
from gsgcad.errors import AnalysisError, InputError
from gsgcad.mechanics import analyze_frame
from gsgcad.spec import GripperSpec

FALLBACK_SAMPLES = 16  # designs sampled for a start when the base has no bistable path
MAX_ROUNDS = 4     # verification rounds (each: solve, verify, correct)
MAX_STEPS = 12     # trust-region steps of one local solve
TRUST = 0.25       # trust-region radius, a fraction of each variable's range
STEP_INSIDE = 0.99  # a step shorter than this fraction of the radius ended inside its region
MIN_TRUST = 1e-3   # radius below which a rejected step ends the local solve
TRACE_AGREE = 1e-3  # relative agreement of the solve's metrics and the re-trace's: the same points
                    # (the trace refines critical points only to about 1e-5)
VERIFY_FRACTION = 0.5  # the verification refines until the discretisation error is this part of its tolerance
MERIT_SLACK = 1e-9  # relative merit increase still taken as no worse (round-off of the traces)


@dataclass(frozen=True)
class Verified:
    """The verification of one design: metrics of the nominal design with the worst corner of the
    robust box per target side, and the runs behind them."""

    metrics: dict                          # nominal design, nominal modulus
    worst: dict[tuple[str, str], float]    # (target, "min"/"max") -> worst value over the box
    error: float                           # largest estimated discretisation error (relative)
    runs: list[LevelRun]
    models: list[dict]
    corners: list[dict] = field(default_factory=list)  # each analysis's metrics (nominal modulus), runs' order


@dataclass
class Outcome:
    """Everything the outputs need. `rounds` lists each solve as (round, SolveResult)."""

    run: Run
    spec: GripperSpec
    baseline: Verified
    optimum: Verified
    x_start: dict[str, float]
    x: dict[str, float]
    rounds: list[tuple[int, SolveResult]] = field(default_factory=list)
    wall_time_s: float = 0.0
    gp: dict | None = None
    # per verification round: {"round", "model" (the solve's arch values), "verified", "bias"
    # ({"factor", "shift"} of every target: the correction this round's solve used), "verify_time_s"}
    mapping: list[dict] = field(default_factory=list)


def _guesses(run: Run, spec: GripperSpec, lay) -> dict:
    """The warm start at a design: the run's critical points and its objects' grasps."""
    return warm_start(spec, lay, needed(run), grasped(run))


def _objects(run: Run, spec: GripperSpec, r: LevelRun, e_factor: float) -> dict[str, float]:
    """The grasped objects' metrics of a verified palm run, by the analysis's own grasp (`gsgcad
    analyze`): its finger drive from the traced path, its closure, its SOCP. e_factor scales the
    drive's elastic terms (rim stiffness, opening force): the modulus spread, exact here."""
    objs = grasped(run)
    m = r.metrics
    if not objs:
        return {}
    if not m["bistable"] or not m.get("finger_opening_deg"):
        # as `gsgcad analyze`: a palm that does not stay open grasps nothing
        return {f"{metric}.{o}": 0.0 for o in objs for metric in HOLD_METRICS}
    drive = finger_drive(spec, r, math.radians(m["finger_opening_deg"]))
    drive = replace(drive, rim_stiffness=drive.rim_stiffness * e_factor, escape_force=drive.escape_force * e_factor)
    out = {}
    for o in objs:
        g = grasp(spec, next(obj for obj in spec.scene.objects if obj.name == o), drive)
        out[f"holding_force_N.{o}"], out[f"safety_factor.{o}"] = g.holding_force_N, g.safety_factor
    return out


def _analysed(spec: GripperSpec, tol: float, pressure: bool, energy: bool = False) -> tuple[LevelRun, dict]:
    """The arch level's palm-centre path refined until its discretisation error (Richardson, as
    `analysis.palm`, over the forces and, with `energy`, the energy barrier too: a run that bounds
    it is verified to its accuracy) is half of `tol`, or at its finest resolution, and the model record
    (DESIGN.md §5). The ladder is the verification's own, not `analyze_palm`'s: that one stops a
    level whose model-form error exceeds the tolerance as soon as refining buys no accuracy against
    the reference (a user's question), while the verification's question is whether the arch model
    itself meets the targets, to its own tolerance. The pressure path is traced at the palm-centre
    path's converged resolution and at half of it (its Richardson error joins the record), not up the
    ladder from 8 elements: past its snap a coarse pressure trace can stop (the corrector fails at
    large vacuum on 8 elements, e.g. at wall 1.32 mm, rise 8.6 mm on the paper template) and take the
    whole verification with it although the opening pressure was read before. If the half-resolution
    trace fails, the double one (up to 128 elements) is the comparison instead."""
    form = level_errors()["arch"]
    keys = FORCE_KEYS + (("energy_barrier_mJ",) if energy else ())
    ladder, disc = [], math.inf
    for n in RESOLUTIONS["arch"]:
        ladder.append(run_level(spec, "arch", n, pressure=False))
        if len(ladder) > 1:
            disc = richardson(ladder[-2].metrics, ladder[-1].metrics, keys)
            if disc <= VERIFY_FRACTION * tol:
                break
    prev, r = ladder[-2], ladder[-1]
    known = lambda v: v if math.isfinite(v) else None  # noqa: E731 - JSON has no infinity
    model = {"level": "arch", "resolution": r.resolution, "estimated_rel_error": known(disc + form["rel_error"]),
             "tolerance": tol, "tolerance_met": disc + form["rel_error"] <= tol,
             "discretisation_rel_error": known(disc), "model_form_rel_error": known(form["rel_error"]),
             "model_form_source": form["source"], "compared_with_resolution": prev.resolution,
             "wall_time_s": r.wall_time_s + prev.wall_time_s}
    if not pressure:
        return r, model
    traced = {}
    for n in (r.resolution, r.resolution // 2, 2 * r.resolution):
        if n in traced or n < 8 or n > RESOLUTIONS["arch"][-1]:
            continue
        ans = analyze_frame(arch_case(spec, n, "pressure"))
        if ans["status"] == "ok":
            traced[n] = ans
        if len(traced) == 2:
            break
    if len(traced) < 2:
        raise AnalysisError(f"verification: the pressure path does not trace at {r.resolution} elements "
                            f"and one other resolution")
    (lo, a), (hi, b) = sorted(traced.items())
    disc = richardson(pressure_metrics(a), pressure_metrics(b), PRESSURE_KEYS)
    pm = pressure_metrics(traced[r.resolution] if r.resolution in traced else b)
    total = max(model["discretisation_rel_error"] or 0.0, disc)
    model = model | {"discretisation_rel_error": known(total),
                     "estimated_rel_error": known(total + (model["model_form_rel_error"] or math.inf)),
                     "pressure_resolutions": [lo, hi]}
    return replace(r, metrics=r.metrics | pm, pressure=traced.get(r.resolution, b)), model


def _shell_analysed(spec: GripperSpec, tol: float, pressure: bool, energy: bool = False) -> tuple[LevelRun, dict]:
    """The shell level's palm-centre (and pressure) paths refined from 16 elements (8 resolve the
    snap too coarsely to compare) until their discretisation error (Richardson over the forces,
    with `energy` the energy barrier, with `pressure` the pressures) is half of `tol`, or at the
    finest resolution, and the model record (DESIGN.md §5) with the shell's model-form error."""
    form = level_errors()["shell"]
    keys = FORCE_KEYS + (("energy_barrier_mJ",) if energy else ()) + (PRESSURE_KEYS if pressure else ())
    prev, r, disc = None, None, math.inf
    for n in (n for n in RESOLUTIONS["shell"] if n >= 16):
        prev, r = r, run_level(spec, "shell", n, pressure=pressure)
        if prev is not None:
            disc = richardson(prev.metrics, r.metrics, keys)
            if disc <= VERIFY_FRACTION * tol:
                break
    known = lambda v: v if math.isfinite(v) else None  # noqa: E731 - JSON has no infinity
    return r, {"level": "shell", "resolution": r.resolution, "estimated_rel_error": known(disc + form["rel_error"]),
               "tolerance": tol, "tolerance_met": disc + form["rel_error"] <= tol,
               "discretisation_rel_error": known(disc), "model_form_rel_error": known(form["rel_error"]),
               "model_form_source": form["source"], "compared_with_resolution": prev.resolution,
               "wall_time_s": r.wall_time_s + prev.wall_time_s}


def verify(run: Run, spec: GripperSpec, values: dict[str, float]) -> Verified:
    """Full-path analysis (at the run's `verify.level`) of the design and of every corner of its robust box (E_rel applied by
    scaling the force-like metrics, and the grasp's elastic drive terms: exact for this
    linear-elastic model), and the analysis's grasp of every object a target names."""
    tol = run.model.solver.verify_tolerance
    pressure = "pressure" in needed(run)
    energy = "barrier" in needed(run).get("point", set())
    runs, models, worst, err, per_corner = [], [], {}, 0.0, []
    e_rel = run.model.robust.get("E_rel", 0.0)
    nominal = None
    for off in [{}] + [c for c in corners(run) if c]:
        s = spec if not off else apply(spec, {p: values[p] + d for p, d in off.items()}, "robust corner")
        r, model = (_shell_analysed if run.model.verify.level == "shell" else _analysed)(s, tol, pressure, energy)
        runs.append(r)
        models.append(model)
        err = max(err, model["discretisation_rel_error"] or 0.0)
        metrics = dict(r.metrics) | _objects(run, s, r, 1.0)
        per_corner.append(metrics)
        softer_stiffer = {side: _objects(run, s, r, f) for side, f in (("min", 1 - e_rel), ("max", 1 + e_rel))} \
            if e_rel and grasped(run) else {}
        if nominal is None:
            nominal = metrics
        for name, b in run.targets.items():
            for side, bound in (("min", b.min), ("max", b.max)):
                if bound is None:
                    continue
                v = metrics.get(name)
                if v is not None and name in FORCE_LIKE:
                    v = spread(v, e_rel, side)
                elif split(name)[0] in HOLD_METRICS and softer_stiffer:
                    v = softer_stiffer[side][name]
                key = (name, side)
                if v is None:
                    worst[key] = None
                elif key not in worst or (worst[key] is not None and (v < worst[key] if side == "min" else v > worst[key])):
                    worst[key] = v
    return Verified(nominal, worst, err, runs, models, per_corner)


def misses(run: Run, ver: Verified) -> list[str]:
    """Targets missed at a verified design, each as a sentence with the shortfall."""
    out = []
    for (name, side), v in ver.worst.items():
        bound = getattr(run.targets[name], side)
        where = " (worst corner of the robust box)" if len(ver.runs) > 1 or run.model.robust.get("E_rel") else ""
        if v is None:
            out.append(f"{name}: not defined at the best design found (the palm is not bistable there){where}")
            continue
        slack = ver.error * abs(bound)
        short = bound - v if side == "min" else v - bound
        if short > slack:
            out.append(f"{name} {side} {bound:g}: the best design found gives {v:.4g}{where}, "
                       f"short by {short:.3g} ({100 * short / max(abs(bound), 1e-12):.2g} %)")
    return out


def _inside(run: Run, values: dict[str, float]) -> dict[str, float]:
    """A design moved into the run's box and its manufacturability limit: a base thinner than
    `limits.min_wall` (say) is not a design the run may return, so it cannot be its start."""
    out = {}
    for p, v in values.items():
        lo, hi = run.variables[p]
        if p in WALLS:
            lo = max(lo, run.model.limits.min_wall)
        out[p] = min(max(v, lo), hi)
    return out


def _start(run: Run, lay) -> tuple[np.ndarray, dict | None, dict]:
    """The start design, the GP start record (None without one) and the warm start traced there.

    The GP start when the run asks for one, else the base (each moved into the box and above
    limits.min_wall: `_inside`); if that design's paths lack a point the
    targets are read at (it is not bistable, say), the base, then a GP start fitted to
    FALLBACK_SAMPLES samples, then each sampled design that had every metric, in turn."""
    names = list(run.variables)
    gp = gp_start(run) if run.model.solver.gp_samples else None
    tried = ([gp["x"]] if gp else []) + [{p: spec_value(run.base, p) for p in names}]
    for values in map(lambda v: _inside(run, v), tried):
        got = _trial(run, values, None, lay)
        if got is not None:
            return np.array([values[p] for p in names]), gp, got
    gp = gp if gp is not None else gp_start(run, FALLBACK_SAMPLES)
    for values in map(lambda v: _inside(run, v), [gp["x"]] + gp["samples"]):
        got = _trial(run, values, None, lay)
        if got is not None:
            return np.array([values[p] for p in names]), gp, got
    raise AnalysisError(f"{run.source}: no start: neither the base design nor any of {FALLBACK_SAMPLES} sampled "
                        f"designs of the box has the points the targets are read at (is any of them bistable?)")


def optimize(run: Run) -> Outcome:
    """Solve, verify and correct (module docstring); AnalysisError if a target cannot be met."""
    t0 = time.perf_counter()
    n = run.model.solver.elements
    names = list(run.variables)
    lay = layout(run.base, n)
    x, gp, guesses = _start(run, lay)
    x_start = dict(zip(names, map(float, x)))
    baseline = verify(run, run.base, {p: spec_value(run.base, p) for p in names})
    bias: dict = {}  # target -> correction (verified − model), (target, corner) -> a corner's own
    first: dict[str, str] = {}
    rounds: list[tuple[int, SolveResult]] = []
    mapping: list[dict] = []
    seen = {} if run.model.verify.level == "shell" else None  # the factors' history (`_correct`)
    cache: list[Sand] = []
    if corners(run) != [{}]:
        # the nominal design first: the box's corners are traced (and followed) from a design
        # that meets the targets, where they have the points the targets are read at
        _, guesses, first, x, _ = _local(run, lay, guesses, first, x, bias, 0, rounds, cache, robust=False)
    for rnd in range(MAX_ROUNDS):
        res, guesses, first, x, at_corners = _local(run, lay, guesses, first, x, bias, rnd, rounds, cache)
        values = dict(zip(names, map(float, x)))
        try:
            spec = apply(run.base, values)
        except InputError as e:
            raise AnalysisError(f"the local solve ended on a design that breaks a spec rule: {e}") from None
        tv = time.perf_counter()
        opt = verify(run, spec, values)
        missed = misses(run, opt)
        # a grasp's model value at the optimum is its trace's (the solve's closure was the step's start)
        model = {} if res is None else res.metrics | guess_metrics(guesses, lay)
        mapping.append({"round": rnd, "verify_time_s": time.perf_counter() - tv,
                        "model": {k: model.get(k) for k in run.targets},
                        "verified": {k: opt.metrics.get(k) for k in run.targets},
                        "correction": {k: {"factor": float(corner_scale(bias, k, 0) + corner_slope(bias, k, 0, len(x)) @ x),
                                           "shift": corner_bias(bias, k, 0)} for k in run.targets}})
        if not missed:
            return Outcome(run, spec, baseline, opt, x_start, values, rounds, time.perf_counter() - t0, gp, mapping)
        if res is None or any(v > 1e-6 for v in res.violations.values()):
            break  # the arch model itself cannot meet them (or no step helped): a bias will not help
        for name in run.targets:
            if name in model and opt.metrics.get(name) is not None:
                if split(name)[0] in HOLD_METRICS and opt.metrics[name] == 0.0 < model[name]:
                    continue  # refused there (the opening bias below moves it), not a smooth offset
                _correct(bias, name, opt.metrics[name], model[name], x, seen)
        # and each corner's own (same corner order in the solve and the verification)
        if at_corners and len(res.corner_metrics) == len(opt.corners):
            for ci in range(1, len(opt.corners)):
                cm = res.corner_metrics[ci] | _grasp_part(at_corners[ci], lay)
                for name in run.targets:
                    v = opt.corners[ci].get(name)
                    if name in cm and v is not None and not (split(name)[0] in HOLD_METRICS and v == 0.0 < cm[name]):
                        _correct(bias, (name, ci), v, cm[name], x, seen)
        if grasped(run) and opt.metrics.get("finger_opening_deg") and "finger_opening_deg" in model:
            bias[OPEN_BIAS] = math.radians(opt.metrics["finger_opening_deg"] - model["finger_opening_deg"])
    level = f" at the {run.model.verify.level} level" if run.model.verify.level != "arch" else ""
    raise AnalysisError(f"{run.source}: targets cannot be met{level}: " + "; ".join(missed))


def _correct(bias: dict, key, verified: float, model: float, x: np.ndarray, seen: dict | None) -> None:
    """Set the next solve's correction of one target (key: its name, or (name, corner index)) so
    the solve's value at design x is the verified one: the offset verified − model, or, given
    `seen` (a verification at another level, whose values are about a multiple of the arch's),
    the factor verified / model, unless the two differ in sign (a metric that crosses zero there,
    as a closing pressure may: a factor would flip its bound). The factor varies over the designs
    (the shell's forces are 2.3 times the arch's at a 1.25 mm wall, 3.2 times at 0.82 mm): past
    the first round it is first order, c(x) = c + g·(x − x_k), g by Broyden's update from the
    factors of the rounds before (`seen`: key -> (x, factor, g), updated here); a zeroth-order
    factor converges only linearly (a fifth of the shortfall per round there)."""
    factor_key, slope_key = ((key, k) if isinstance(key, str) else (*key, k) for k in (SCALE, SLOPE))
    if seen is None or verified * model <= 0:
        for k in (factor_key, slope_key):
            bias.pop(k, None)
        bias[key] = verified - model
        return
    c = verified / model
    g = np.zeros(len(x))
    if key in seen:
        x0, c0, g0 = seen[key]
        dx = x - x0
        if dx @ dx > 0:
            g = g0 + (c - c0 - g0 @ dx) * dx / (dx @ dx)
    seen[key] = (x, c, g)
    bias[factor_key], bias[slope_key], bias[key] = c - g @ x, g, 0.0


def _local(run, lay, guesses, first, x, bias, rnd, rounds, cache, robust=True):
    """Trust-region steps of the SAND solve from design x until a step ends inside its region.

    A step is taken only if the paths traced again at the new design and at its box corners
    (32-element arch, the model the solve uses) have the points the solve followed (their metrics
    agree) and the solve's merit improved; otherwise the region shrinks. The next solve starts
    from the critical points those traces found (and their order), so it never follows a point the
    path does not meet. When two opening candidates meet, the other one is made first."""
    names = list(run.variables)
    radius = TRUST
    sand = _sand(run, lay, guesses, robust, cache)
    at_corners = _corner_guesses(run, sand, x, lay)
    guesses, at_corners = _fitted(run, sand, guesses, x, lay, prev=guesses), \
        _fitted_corners(run, sand, at_corners, x, lay)
    best = np.inf if at_corners is None else sand.merit(
        [guess_metrics(guesses, lay)] + [guess_metrics(at_corners[c], lay) for c in sorted(at_corners)],
        x, bias)
    accepted = None
    for _ in range(MAX_STEPS):
        sand = _sand(run, lay, guesses, robust, cache)
        res = sand.solve(guesses, x, radius, bias, at_corners, first)
        rounds.append((rnd, res))
        sw = swapped(sand, res)
        xn = np.array([res.x[p] for p in names])
        m = sand.merit(res.corner_metrics, xn, bias)
        trial = _trial(run, res.x, res.metrics, lay)
        if trial is None and sw:
            # the two opening candidates coincide here, a degenerate point where the trace's
            # detection is unreliable; the solve's own states are exact there
            trial = _states(res, guesses)
        corner_trial = _corner_guesses(run, sand, xn, lay, res.corner_metrics)
        if trial is None or corner_trial is None:
            m = np.inf  # the solve followed points that the paths at its designs do not have
        elif grasped(run):
            # a grasp's value in the solve had the closure of the step's start: the step is judged
            # with its own designs closed on again (grasp_model: the real contacts and SOCP)
            closed = [trial] + [corner_trial[c] for c in sorted(corner_trial)]
            m = sand.merit([cm | _grasp_part(g, lay) for cm, g in zip(res.corner_metrics, closed)], xn, bias)
        if m <= best + MERIT_SLACK * max(abs(best), 1.0):
            x, best, accepted = xn, min(m, best), res
            guesses, at_corners = _fitted(run, sand, trial, x, lay, prev=guesses), \
                _fitted_corners(run, sand, corner_trial, x, lay, at_corners)
            first = {p: k for p, k in sw.items()}  # a swap holds the other candidate first from here
            if res.step < STEP_INSIDE * radius and not sw:
                break
        else:
            radius *= 0.5
            if radius < MIN_TRUST:
                break
    return accepted, guesses, first, x, at_corners


def _sand(run, lay, guesses, robust, cache: list) -> Sand:
    """An NLP of this structure from `cache` (building one costs seconds), else a new one."""
    for s in cache:
        if s.robust == robust and s.signature(guesses):
            return s
    cache.append(Sand(run, lay, guesses, robust))
    return cache[-1]


def _corner_guesses(run, sand, x, lay, metrics=None) -> dict | None:
    """Warm starts traced at each corner of the robust box around x (corner index -> guesses),
    None if a corner's path lacks a point (or, given the solve's `metrics`, disagrees with it)."""
    out = {}
    for ci, off in enumerate(sand.corners[1:], start=1):
        values = {p: x[i] + off.get(p, 0.0) for i, p in enumerate(sand.names)}
        g = _trial(run, values, None if metrics is None else metrics[ci], lay)
        if g is None:
            return None
        out[ci] = g
    return out


def _fitted(run: Run, sand: Sand, guesses: dict | None, x: np.ndarray, lay, off: dict | None = None,
            prev: dict | None = None) -> dict | None:
    """The warm start at design x (+ off, a robust corner's offsets) with each grasp's closure
    fitted over the design variables (`grasp_model.fit`): the next solve's linear closure model.
    A fit of `prev` (the last start's) whose sample box holds this design is kept and re-anchored
    here (C, d, e of this design's own closure, its slopes and smallest admitting opening): the fit
    costs some ten closures, and inside its box it is as good as a new one."""
    if guesses is None or not guesses.get("grasp"):
        return guesses
    xc = np.array([x[i] + (off or {}).get(p, 0.0) for i, p in enumerate(sand.names)])
    span = FIT_SPAN * (sand.hi - sand.lo)
    out = {}
    drive = None
    for o, g in guesses["grasp"].items():
        old = (prev or {}).get("grasp", {}).get(o)
        if old is not None and old.at and old.mode == g.mode and np.all(np.abs(xc - np.array(old.at)) <= span):
            out[o] = replace(g, at=tuple(map(float, xc)), slope=old.slope, min_opening=old.min_opening)
            continue
        if drive is None:
            drive = model_finger_drive(apply(run.base, dict(zip(sand.names, map(float, xc))), "fit"), guesses["point"], lay)
        out[o] = fit(lambda values: apply(run.base, values, "fit"), sand.names, xc, sand.lo, sand.hi, o, g, drive)
    return guesses | {"grasp": out}


def _fitted_corners(run: Run, sand: Sand, at_corners: dict | None, x: np.ndarray, lay,
                    prev: dict | None = None) -> dict | None:
    if at_corners is None:
        return None
    return {ci: _fitted(run, sand, g, x, lay, sand.corners[ci], (prev or {}).get(ci)) for ci, g in at_corners.items()}


def _grasp_part(guesses: dict, lay) -> dict[str, float]:
    """The scene-object metrics (`metric.object`) of a warm start's grasps."""
    return {k: v for k, v in guess_metrics(guesses, lay).items() if "." in k}


def _trial(run: Run, values: dict, metrics: dict | None, lay) -> dict | None:
    """The paths traced at a design, if they have the points the run needs and, given the solve's
    `metrics` there, give them (to TRACE_AGREE: the same points of the same model); else None."""
    try:
        trial = _guesses(run, apply(run.base, values, "step"), lay)
    except (InputError, AnalysisError):
        return None  # the step left the bistable (or valid) designs
    traced = guess_metrics(trial, lay)
    for k, v in (metrics or {}).items():
        if "." in k:
            continue  # a grasp: the solve's closure was frozen, the trial's is this design's own
        if k not in traced or abs(traced[k] - v) > TRACE_AGREE * max(abs(v), 1e-12):
            return None
    return trial


def _states(res: SolveResult, guesses: dict) -> dict:
    """The solve's nominal critical points as the next warm start (same keys as `guesses`), each
    keeping its arc length along the path from `guesses`: the solve has no arc length, and which
    opening candidate a path meets first is read from it (`warm.opening_role`). Without it every
    candidate tied at 0 and a path that had not swapped (the pressure path, when the palm-centre
    path's candidates met) took its limit point for its opening: the wrong opening pressure."""
    out = {p: dict(g) for p, g in guesses.items()}
    for (ci, path, key), g in res.states.items():
        if ci == 0:
            old = guesses.get(path, {}).get(key)
            out[path][key] = g if old is None else replace(g, s=old.s)
    return out
