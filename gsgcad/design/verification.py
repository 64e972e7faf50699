"""Verification of a design (issue 7, step 4): its palm re-analysed on the full traced path at
the run's `verify.level`, refined to half the run's tolerance, at the nominal design and at every
corner of its robust box, with every grasped object by the analysis's own grasp; and the targets
such a verification misses. Forces N, lengths mm, energies mJ, pressures kPa."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from gsgcad.analysis.grasp import grasp
from gsgcad.analysis.metrics import pressure_metrics
from gsgcad.analysis.palm import FORCE_KEYS, PRESSURE_KEYS, RESOLUTIONS, LevelRun, level_errors, richardson, run_level
from gsgcad.analysis.palm_arch import arch_case
from gsgcad.analysis.palm_drive import finger_drive
from gsgcad.design.grasp_model import HOLD_METRICS, split
from gsgcad.design.run import Run, apply
from gsgcad.design.sand import FORCE_LIKE, corners, grasped, needed, spread
from gsgcad.errors import AnalysisError
from gsgcad.mechanics import analyze_frame
from gsgcad.spec import GripperSpec

VERIFY_FRACTION = 0.5  # the verification refines until the discretisation error is this part of its tolerance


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


def objects(run: Run, spec: GripperSpec, r: LevelRun, e_factor: float) -> dict[str, float]:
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


def arch_verified(spec: GripperSpec, tol: float, pressure: bool, energy: bool = False) -> tuple[LevelRun, dict]:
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
    keys = FORCE_KEYS + (("energy_barrier_mJ",) if energy else ())
    ladder, disc = [], math.inf
    for n in RESOLUTIONS["arch"]:
        ladder.append(run_level(spec, "arch", n, pressure=False))
        if len(ladder) > 1:
            disc = richardson(ladder[-2].metrics, ladder[-1].metrics, keys)
            if disc <= VERIFY_FRACTION * tol:
                break
    prev, r = ladder[-2], ladder[-1]
    model = _record("arch", r, prev, disc, tol, spec)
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
    model = model | {"discretisation_rel_error": _known(total),
                     "estimated_rel_error": _known(total + (model["model_form_rel_error"] or math.inf)),
                     "pressure_resolutions": [lo, hi]}
    return replace(r, metrics=r.metrics | pm, pressure=traced.get(r.resolution, b)), model


def shell_verified(spec: GripperSpec, tol: float, pressure: bool, energy: bool = False) -> tuple[LevelRun, dict]:
    """The shell level's palm-centre (and pressure) paths refined from 16 elements (8 resolve the
    snap too coarsely to compare) until their discretisation error (Richardson over the forces,
    with `energy` the energy barrier, with `pressure` the pressures) is half of `tol`, or at the
    finest resolution, and the model record (DESIGN.md §5) with the shell's model-form error."""
    keys = FORCE_KEYS + (("energy_barrier_mJ",) if energy else ()) + (PRESSURE_KEYS if pressure else ())
    prev, r, disc = None, None, math.inf
    for n in (n for n in RESOLUTIONS["shell"] if n >= 16):
        prev, r = r, run_level(spec, "shell", n, pressure=pressure)
        if prev is not None:
            disc = richardson(prev.metrics, r.metrics, keys)
            if disc <= VERIFY_FRACTION * tol:
                break
    return r, _record("shell", r, prev, disc, tol, spec)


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
        r, model = (shell_verified if run.model.verify.level == "shell" else arch_verified)(s, tol, pressure, energy)
        runs.append(r)
        models.append(model)
        err = max(err, model["discretisation_rel_error"] or 0.0)
        metrics = dict(r.metrics) | objects(run, s, r, 1.0)
        per_corner.append(metrics)
        # (only the sides a holding target bounds: each grasp is a few SOCPs, a second or more)
        sides = {side for name, b in run.targets.items() if split(name)[0] in HOLD_METRICS
                 for side, bound in (("min", b.min), ("max", b.max)) if bound is not None}
        softer_stiffer = {side: objects(run, s, r, f) for side, f in (("min", 1 - e_rel), ("max", 1 + e_rel))
                          if side in sides} if e_rel else {}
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


def _known(v: float) -> float | None:
    return v if math.isfinite(v) else None  # JSON has no infinity


def _record(level: str, r: LevelRun, prev: LevelRun, disc: float, tol: float, spec: GripperSpec) -> dict:
    """The model record (DESIGN.md §5) of a verification that compared resolutions prev and r
    (discretisation error `disc`), with the level's model-form error for the spec's rim."""
    form = level_errors(spec)[level]
    return {"level": level, "resolution": r.resolution, "estimated_rel_error": _known(disc + form["rel_error"]),
            "tolerance": tol, "tolerance_met": disc + form["rel_error"] <= tol,
            "discretisation_rel_error": _known(disc), "model_form_rel_error": _known(form["rel_error"]),
            "model_form_source": form["source"], "compared_with_resolution": prev.resolution,
            "wall_time_s": r.wall_time_s + prev.wall_time_s}
