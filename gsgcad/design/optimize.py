"""`gsgcad optimize`: tune a spec to a run's targets (issue 7).

1. start: the base design (or the GP start of `gp_start` when `solver.gp_samples` > 0; when the
   start's path lacks a needed point, e.g. it is not bistable, a sampled start: `_start`). Verified
   at the shell (the default `verify.level`), the start must have its points at both levels, and
   the GP's samples are the shell's (`_shell_sample`): at the shell a box's bistable designs can
   be a few percent of it (rim walls of 1 mm on the 46 mm template, 0.7 mm on the 31 mm one);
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
   path (`verification`: `shell_verified`, or with `verify: {level: arch}` `arch_verified`; refined to half the
   run's tolerance), and each grasped object by the analysis's own grasp (`palm_drive.finger_drive`,
   `grasp.grasp`). A target met there, within the verification's own discretisation error, is met.
   At the arch, otherwise the difference between the verified and the casadi value is added to
   the solve's metric (the casadi model is the coarser arch) and it solves again. At the shell
   (output space mapping) each target's value in the solve, and the objective's, is multiplied by
   a factor, the shell's value over the arch's, a power law in the variables (`_correct`,
   `sand.corner_factor`): formed at the start, its exponents by differences there (`_slopes`; the
   two levels' trends can be opposite), then by Broyden's update from each verified design; the solves stay within a box
   around the last verified design (MAP_TRUST, halved when the solve lands where the shell lacks a
   point or the shell's merit is worse: `_merit`), and the rounds go on until a design meeting the
   targets improves the objective by less than MAP_CONVERGED. At most MAX_ROUNDS rounds; still
   missed: AnalysisError naming the target and by how much at the best design found (exit 3). A
   grasp that the verification finds refused (the object does not pass the open fingers) moves the
   bound on the finger opening by the verified minus the solve's opening instead (a cliff, not an
   offset).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from functools import partial

import numpy as np

from gsgcad.analysis.palm import run_level
from gsgcad.design.arch_casadi import layout
from gsgcad.design.gp_start import gp_start
from gsgcad.design.run import Run, apply, spec_value
from gsgcad.design.grasp_model import FIT_SPAN, HOLD_METRICS, fit, split
from gsgcad.design.sand import (METRIC_ROLES, OPEN_BIAS, PENALTY, SCALE, SLOPE, Sand, SolveResult, corner_bias,
                                corner_factor, corners, grasped, mapped, needed, swapped)
from gsgcad.design.verification import Verified, misses, objects, verify
from gsgcad.design.warm import finger_drive as model_finger_drive, guess_metrics, warm_start
from gsgcad.errors import AnalysisError, InputError
from gsgcad.spec import GripperSpec

FALLBACK_SAMPLES = 16  # designs sampled for a start when the base has no bistable path
SHELL_SAMPLES = 64     # designs a shell-verified run samples for its start (20-150 ms each; at the shell a
                       # box's bistable designs can be a few percent of it)
MAX_STARTS = 8         # of them (best first), those tried as starts
MAX_ROUNDS = 8     # verification rounds (each: solve, verify, correct)
MAP_TRUST = 0.25   # a shell-verified run's first solves stay this far (a fraction of each range) from the
                   # design the correction was formed at; halved when the solve lands where it lacks a point
MAP_CONVERGED = 0.01  # a shell-verified design that meets its targets ends the run once the solves move it
                      # less than this fraction of a range, or its objective by less than this part of it
                      # (the first design met is not yet that level's optimum)
SLOPE_STEP = 0.02  # the start's differences over each variable (`_slopes`), a fraction of its range
SHELL_SAMPLE_ELEMENTS = 16  # a shell GP sample's resolution (trends, 20-150 ms a design)
MAX_STEPS = 12     # trust-region steps of one local solve
TRUST = 0.25       # trust-region radius, a fraction of each variable's range
STEP_INSIDE = 0.99  # a step shorter than this fraction of the radius ended inside its region
MIN_TRUST = 1e-3   # radius below which a rejected step ends the local solve
TRACE_AGREE = 1e-3  # relative agreement of the solve's metrics and the re-trace's: the same points
                    # (the trace refines critical points only to about 1e-5)
MERIT_SLACK = 1e-9  # relative merit increase still taken as no worse (round-off of the traces)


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
    # per verification ("start", then each round's): {"round", "model" (the solve's arch values),
    # "verified", "correction" ({"factor", "shift"} of every target and the objective: the correction
    # that design's solve used), "verify_time_s"}
    mapping: list[dict] = field(default_factory=list)


def _guesses(run: Run, spec: GripperSpec, lay) -> dict:
    """The warm start at a design: the run's critical points and its objects' grasps."""
    return warm_start(spec, lay, needed(run), grasped(run))


def _inside(run: Run, values: dict[str, float]) -> dict[str, float]:
    """A design moved into the run's box and its manufacturability limit: a base thinner than
    `limits.min_wall` (say) is not a design the run may return, so it cannot be its start."""
    lo, hi = run.box()
    return {p: float(min(max(values[p], lo[i]), hi[i])) for i, p in enumerate(run.variables)}


def _start(run: Run, lay) -> tuple[np.ndarray, dict | None, dict, Verified | None]:
    """The start design, the GP start record (None without one), the warm start traced there and,
    verifying at another level than the arch's, its verification there (else None).

    The GP start when the run asks for one, else the base (each moved into the box and above
    limits.min_wall: `_inside`); if that design's paths lack a point the targets are read at (it
    is not bistable, say), at the arch or at the verification's level, the base, then a GP start
    fitted to FALLBACK_SAMPLES samples (of the verification's level: at the shell the bistable
    designs are a small part of a box whose arch designs are mostly bistable), then each sampled
    design that had every metric, in turn."""
    names = list(run.variables)
    shell = run.model.verify.level == "shell"

    def usable(values):
        got = _trial(run, values, None, lay)
        if got is None or not shell:
            return got, None
        ver = verify(run, apply(run.base, values, "start"), values)
        return (None, None) if _lost(run, ver) else (got, ver)

    base = {p: spec_value(run.base, p) for p in names}
    if shell:
        level = {"measure": partial(_shell_sample, run), "label": f"{SHELL_SAMPLE_ELEMENTS}-element shell"}
        gp = gp_start(run, max(run.model.solver.gp_samples, SHELL_SAMPLES), **level)
        tried = gp["samples"] + [base]  # the GP's start among them, all in their order as starts
    else:
        level = {}
        gp = gp_start(run) if run.model.solver.gp_samples else None
        tried = ([gp["x"]] if gp and gp["x"] else []) + [base]
    for values in map(lambda v: _inside(run, v), tried[:MAX_STARTS] if shell else tried):
        got, ver = usable(values)
        if got is not None:
            return np.array([values[p] for p in names]), gp, got, ver
    gp = gp if gp is not None else gp_start(run, FALLBACK_SAMPLES, **level)
    for values in map(lambda v: _inside(run, v), ([gp["x"]] if gp["x"] else []) + gp["samples"]):
        got, ver = usable(values)
        if got is not None:
            return np.array([values[p] for p in names]), gp, got, ver
    raise AnalysisError(f"{run.source}: no start: neither the base design nor any of {len(gp['samples'])} sampled "
                        f"designs of the box has the points the targets are read at (is any of them bistable?"
                        f"{' at the arch and the shell level' if shell else ''})")


def _shell_sample(run: Run, spec: GripperSpec) -> dict:
    """A GP start's sample at the shell level: its 16-element palm-centre (and, if the run needs it,
    pressure) path's metrics and the grasped objects' by the analysis's grasp."""
    r = run_level(spec, "shell", SHELL_SAMPLE_ELEMENTS, pressure="pressure" in needed(run))
    return dict(r.metrics) | objects(run, spec, r, 1.0)


def _lost(run: Run, ver: Verified) -> bool:
    """Whether a verified design (at some corner of its box) lacks a value a correction needs: a
    corrected metric undefined there, or the palm not bistable where a metric is read at its open
    state or trigger point. No factor can be formed there."""
    names = mapped(run)
    bistable = any({"open", "trigger"} & set(METRIC_ROLES[split(n)[0]][1]) for n in names
                   if METRIC_ROLES[split(n)[0]][0] == "point")
    return any(m.get(n) is None for m in ver.corners for n in names) or \
        (bistable and not all(m.get("bistable") for m in ver.corners))


def _record(run: Run, rnd, model: dict, ver: Verified, bias: dict, x: np.ndarray, seconds: float) -> dict:
    """One space-mapping round's record (`Outcome.mapping`)."""
    return {"round": rnd, "verify_time_s": seconds,
            "model": {k: model.get(k) for k in mapped(run)},
            "verified": {k: ver.metrics.get(k) for k in mapped(run)},
            "correction": {k: {"factor": corner_factor(bias, k, 0, x),
                               "shift": corner_bias(bias, k, 0)} for k in mapped(run)}}


def _map(run: Run, bias: dict, ver: Verified, model: dict, x: np.ndarray, seen: dict | None,
         corner_model: list[dict] | None = None) -> None:
    """Correct every mapped metric (`_correct`) so the solve's `model` values at design x are the
    verified ones, and, given the solve's values at each corner of the box, each corner's own."""
    for name in mapped(run):
        if name in model and ver.metrics.get(name) is not None:
            if split(name)[0] in HOLD_METRICS and ver.metrics[name] == 0.0 < model[name]:
                continue  # refused there (the opening bias moves it), not a smooth offset
            _correct(bias, name, ver.metrics[name], model[name], x, seen)
    # and each corner's own (same corner order in the solve and the verification)
    if corner_model and len(corner_model) == len(ver.corners):
        for ci in range(1, len(ver.corners)):
            for name in mapped(run):
                v = ver.corners[ci].get(name)
                if name in corner_model[ci] and v is not None and \
                        not (split(name)[0] in HOLD_METRICS and v == 0.0 < corner_model[ci][name]):
                    _correct(bias, (name, ci), v, corner_model[ci][name], x, seen)
    if grasped(run) and ver.metrics.get("finger_opening_deg") and "finger_opening_deg" in model:
        bias[OPEN_BIAS] = math.radians(ver.metrics["finger_opening_deg"] - model["finger_opening_deg"])


def _slopes(run: Run, lay, x: np.ndarray, ver: Verified, bias: dict, seen: dict) -> None:
    """Make the start's correction first order: each factor's exponents by differences over each
    variable (a step of SLOPE_STEP of its range, into the box) of the arch's warm start and the
    verified level's run at the start's resolution. Without it the first solve follows the arch's
    trends, which at the shell can be the opposite (strong_200g: a thicker wall raises the arch's
    margin and lowers the shell's), and Broyden's update needs a round per variable to learn them.
    A grasped object's metrics are left to Broyden's update (each grasp is a few SOCPs, a second or more)."""
    names = list(run.variables)
    keys = [k for k in mapped(run) if k in seen]
    grads = {k: np.zeros(len(names)) for k in keys}
    resolution = ver.models[0]["resolution"]
    for i, (p, (lo, hi)) in enumerate(run.variables.items()):
        h = SLOPE_STEP * (hi - lo) * (1.0 if x[i] + SLOPE_STEP * (hi - lo) <= hi else -1.0)
        values = dict(zip(names, map(float, x))) | {p: float(x[i] + h)}
        trial = _trial(run, values, None, lay)
        if trial is None:
            continue  # no points there: that variable's factor stays zeroth order (Broyden learns it)
        arch = guess_metrics(trial, lay)
        spec = apply(run.base, values, "slope")
        other = run_level(spec, "shell", resolution, pressure="pressure" in needed(run)).metrics
        for k in keys:
            a, v = arch.get(k), other.get(k)
            if a is not None and v is not None and a * v > 0:
                grads[k][i] = (math.log(v / a) - seen[k][1]) / math.log1p(h / x[i])
    for k in keys:
        x0, c, _ = seen[k]
        seen[k] = (x0, c, grads[k])
        bias[(k, SCALE)], bias[(k, SLOPE)] = c - grads[k] @ np.log(x0), grads[k]


def _merit(run: Run, ver: Verified, x: np.ndarray, scale: float) -> float:
    """A verified design's merit, as the solve's (`Sand.merit`): the objective in units of `scale`
    plus PENALTY × each target's normalised shortfall (worst over the box); inf where undefined."""
    ob, names = run.model.objective, list(run.variables)
    f = 0.0
    if ob is not None:
        v = x[names.index(ob.name)] if ob.name in names else ver.metrics.get(ob.name)
        if v is None:
            return math.inf
        f = ob.sign * v / scale
    for (name, side), v in ver.worst.items():
        if v is None:
            return math.inf
        bound = getattr(run.targets[name], side)
        f += PENALTY * max((bound - v if side == "min" else v - bound) / max(abs(bound), 1e-9), 0.0)
    return f


def _settled(run: Run, ver: Verified, prev: Verified, x: np.ndarray, x_prev: np.ndarray, scale: float) -> bool:
    """Whether a design meeting its targets improves on the last verified one, itself meeting them,
    by less than MAP_CONVERGED of the objective (variables no metric depends on may still move)."""
    if misses(run, prev):
        return False
    return abs(_merit(run, ver, x, scale) - _merit(run, prev, x_prev, scale)) <= MAP_CONVERGED


def _box(run: Run, x: np.ndarray, radius: float | None) -> tuple[np.ndarray, np.ndarray] | None:
    """The box (mm) ±radius (a fraction of each variable's range) around design x, None for no box."""
    if radius is None:
        return None
    span = np.array([hi - lo for lo, hi in run.variables.values()])
    return x - radius * span, x + radius * span


def optimize(run: Run) -> Outcome:
    """Solve, verify and correct (module docstring); AnalysisError if a target cannot be met."""
    t0 = time.perf_counter()
    n = run.model.solver.elements
    names = list(run.variables)
    lay = layout(run.base, n)
    shell = run.model.verify.level == "shell"
    baseline = verify(run, run.base, {p: spec_value(run.base, p) for p in names})
    x, gp, guesses, ver = _start(run, lay)
    x_start = dict(zip(names, map(float, x)))
    bias: dict = {}  # target -> correction (verified − model), (target, corner) -> a corner's own
    first: dict[str, str] = {}
    rounds: list[tuple[int, SolveResult]] = []
    mapping: list[dict] = []
    seen = {} if shell else None  # the factors' history (`_correct`)
    cache: list[Sand] = []
    radius = MAP_TRUST if shell else None
    if ver is not None:
        # the first solve is corrected already, at the start (a design with every point at both levels)
        model = guess_metrics(guesses, lay)
        mapping.append(_record(run, "start", model, ver, bias, x, 0.0))
        _map(run, bias, ver, model, x, seen)
        _slopes(run, lay, x, ver, bias, seen)
        ob = run.model.objective
        scale = 1.0 if ob is None else abs(x[names.index(ob.name)] if ob.name in names else ver.metrics[ob.name]) or 1.0
    if corners(run) != [{}]:
        # the nominal design first: the box's corners are traced (and followed) from a design
        # that meets the targets, where they have the points the targets are read at
        _, guesses, first, x, _ = _local(run, lay, guesses, first, x, bias, 0, rounds, cache, robust=False,
                                         box=_box(run, x, radius))
    anchor, missed, rnd = (x, guesses, first, ver, None), [], 0
    while rnd < MAX_ROUNDS:
        res, guesses, first, x, at_corners = _local(run, lay, anchor[1], anchor[2], anchor[0], bias, rnd, rounds,
                                                    cache, box=_box(run, anchor[0], radius))
        rnd += 1
        values = dict(zip(names, map(float, x)))
        try:
            spec = apply(run.base, values)
        except InputError as e:
            raise AnalysisError(f"the local solve ended on a design that breaks a spec rule: {e}") from None
        tv = time.perf_counter()
        opt = verify(run, spec, values)
        # a grasp's model value at the optimum is its trace's (the solve's closure was the step's start)
        model = {} if res is None else res.metrics | guess_metrics(guesses, lay)
        mapping.append(_record(run, rnd - 1, model, opt, bias, x, time.perf_counter() - tv))
        missed = misses(run, opt)
        step = np.max(np.abs(x - anchor[0]) / np.array([hi - lo for lo, hi in run.variables.values()]))
        if not missed and (not shell or step < MAP_CONVERGED or _settled(run, opt, anchor[3], x, anchor[0], scale)):
            return Outcome(run, spec, baseline, opt, x_start, values, rounds, time.perf_counter() - t0, gp, mapping)
        lost = shell and _lost(run, opt)
        if shell and (lost or _merit(run, opt, x, scale) > _merit(run, anchor[3], anchor[0], scale)):
            # the correction was formed too far away: solve again nearer the last design verified,
            # with the correction updated to this design's values where it has them
            if not lost:
                _map(run, bias, opt, model, x, seen)
            radius *= 0.5
            missed = misses(run, anchor[3])
            if radius < MIN_TRUST or res is None:
                break
            continue
        bound = radius is not None and step >= STEP_INSIDE * radius
        if res is None or (any(v > 1e-6 for v in res.violations.values()) and not bound):
            break  # the arch model itself cannot meet them (or no step helped): a bias will not help
        if bound:
            radius = min(2 * radius, 1.0)
        anchor = (x, guesses, first, opt, spec)
        corner_model = None
        if at_corners and len(res.corner_metrics) == len(opt.corners):
            corner_model = [res.corner_metrics[0]] + [res.corner_metrics[ci] | _grasp_part(at_corners[ci], lay)
                                                      for ci in range(1, len(opt.corners))]
        _map(run, bias, opt, model, x, seen, corner_model)
    if anchor[4] is not None and not misses(run, anchor[3]):
        # the mapping had not settled, but its best verified design meets every target
        return Outcome(run, anchor[4], baseline, anchor[3], x_start, dict(zip(names, map(float, anchor[0]))), rounds,
                       time.perf_counter() - t0, gp, mapping)
    level = f" at the {run.model.verify.level} level" if run.model.verify.level != "arch" else ""
    raise AnalysisError(f"{run.source}: targets cannot be met{level}: " + "; ".join(missed))


def _correct(bias: dict, key, verified: float, model: float, x: np.ndarray, seen: dict | None) -> None:
    """Set the next solve's correction of one target (key: its name, or (name, corner index)) so
    the solve's value at design x is the verified one: the offset verified − model, or, given
    `seen` (a verification at another level, whose values are about a multiple of the arch's),
    the factor verified / model, unless the two differ in sign (a metric that crosses zero there,
    as a closing pressure may: a factor would flip its bound). The factor varies over the designs
    (the shell's forces are 2.3 times the arch's at a 1.25 mm wall, 3.2 times at 0.82 mm), so it
    is a power law, log c(x) = log c_k + g·(log x − log x_k) (`sand.corner_factor`), g by Broyden's
    update from the factors of the designs before (`seen`: key -> (x, log factor, g), updated here;
    the start's g by differences, `_slopes`); a zeroth-order factor converges only linearly (a
    fifth of the shortfall per round there)."""
    factor_key, slope_key = ((key, k) if isinstance(key, str) else (*key, k) for k in (SCALE, SLOPE))
    if seen is None or verified * model <= 0:
        for k in (factor_key, slope_key):
            bias.pop(k, None)
        bias[key] = verified - model
        return
    c, lx = math.log(verified / model), np.log(x)
    # a corner's first factor starts with the nominal design's exponents
    g = np.array(seen[key[0]][2] if not isinstance(key, str) and key[0] in seen else np.zeros(len(x)))
    if key in seen:
        x0, c0, g0 = seen[key]
        dx = lx - np.log(x0)
        if dx @ dx > 0:
            g = g0 + (c - c0 - g0 @ dx) * dx / (dx @ dx)
    seen[key] = (x, c, g)
    bias[factor_key], bias[slope_key], bias[key] = c - g @ lx, g, 0.0


def _local(run, lay, guesses, first, x, bias, rnd, rounds, cache, robust=True, box=None):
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
        res = sand.solve(guesses, x, radius, bias, at_corners, first, box)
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
