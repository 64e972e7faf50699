"""`gsgcad bench`: speed against error of every reduced palm level, measured against the
reference level on the default template and the hard geometries of `hard_cases` (near the
monostable border, a thin dome, a thick deep one, stiffer rims).

Errors: opening_rel_error = |F_open − F_open,ref| / F_open,ref; trigger_rel_error =
|F_min − F_min,ref| / F_open,ref, i.e. the trough's error relative to the opening force, so it stays
defined where a level or the reference is monostable (F_min > 0, no trigger force);
pressure_rel_error = |p_open − p_open,ref| / p_open,ref; closing_rel_error = |p_close −
p_close,ref| / p_open,ref (like the trough's); finger_rel_error the same of the rim's
rotation at the open state (the fingers' swing), stroke_rel_error of the open stroke;
barrier_rel_error = |E − E_ref| / (F_open,ref × stroke_ref), the energy barrier's error relative
to the path's work scale (near the border the barrier itself goes to zero). Times: median wall
time of `repeat` runs of both paths (palm centre and pressure: all metrics) and of the
palm-centre path alone (the forces) in this process.
The worst error of each level at its finest resolution, over the hard geometries and the held-out
ones (geometries no constant of a level was fitted on: the other templates), is that level's
model-form error, which `analyze_palm` adds to its Richardson estimate (`level_errors.json`); each
geometry's own worst is kept with its rim ratio, from which a design's is read
(`analysis.model_form`).
Reference results are reused from `store` (docs/reference) when computed under the same palm,
law, resolution, indenter and felupe version (`reference_store`); otherwise felupe runs and the
result is stored.
"""

from __future__ import annotations

import json
import statistics
from importlib import resources
from pathlib import Path

from gsgcad.analysis.model_form import OWN_ERRORS, OwnError, rim_ratio
from gsgcad.analysis.palm import run_level
from gsgcad.analysis.reference import reference_palm
from gsgcad.analysis.reference_store import load_reference, reference_key, save_reference
from gsgcad.errors import AnalysisError
from gsgcad.spec import GripperSpec, spec_from_dict, spec_to_dict

REFERENCE_INDENTER_MM = 1.0  # the reduced levels load the apex by a point: compare like with like
# Quad9 elements through the dome's thickness, finest first. The bench measures against the finest
# stored result (a felupe run at 8 takes 20 min to over an hour a geometry on a shared core); with
# none stored it runs the last. Convergence (8, 4, 2 on the paper template): the opening force is
# within 1e-4 at 4 (order 2.7); the trough, the pressures and the finger opening converge as ~h^1
# (the re-entrant corner where the dome meets the wall): F_min moved 0.7-1.7 % of the opening force
# from 4 to 8 (near_border, gsg_paper, thick_deep), so at 8 it is still about that far off.
REFERENCE_RESOLUTIONS = (8, 4)
BENCH_RESOLUTIONS = {"arch": (8, 16, 32, 64), "shell": (8, 16, 32, 64)}
# not inside the bench's own output folder (docs/bench), which `bench -o DIR --force` replaces whole
STORE = Path(__file__).resolve().parents[2] / "docs" / "reference"


def hard_cases(base: GripperSpec) -> dict[str, GripperSpec]:
    """The default template and the geometries that stress the reduced models: near the monostable
    border, a thin dome, a thick deep one, and rim walls twice and 3.5 times as thick."""
    def variant(name, **palm):
        d = spec_to_dict(base)
        d["name"] = name
        d["palm"].update(palm)
        return spec_from_dict(d, name)

    p = base.palm
    return {
        base.name: base,
        "near_border": variant("near_border", dome_rise=0.8 * p.dome_rise),
        "thin_dome": variant("thin_dome", wall_thickness=0.5 * p.wall_thickness),
        "thick_deep": variant("thick_deep", wall_thickness=1.5 * p.wall_thickness,
                              dome_rise=min(1.1 * p.dome_rise, 0.95 * _max_rise(p.base_radius, 1.5 * p.wall_thickness)),
                              chamber_height=p.chamber_height + 2),
        # the rim wall twice and 3.5 times as thick (the dome's base radius shrinks by as much): a
        # stiffer rim holds the dome nearer clamped, and the reduced levels' errors change with it
        # (analysis.model_form); 3.5 times reaches the optimiser's stiffest rims (2 mm on a 1 mm
        # dome). Half as thick (0.3 mm: the rim turns the fingers 70 deg open) the reference's
        # closing path does not reach the open state, so no thinner rim than thick_deep's is measured
        "stiff_rim": variant("stiff_rim", rim_thickness=round(2 * p.rim_thickness, 6)),
        "very_stiff_rim": variant("very_stiff_rim", rim_thickness=round(3.5 * p.rim_thickness, 6)),
    }


def _max_rise(a: float, t: float) -> float:
    return (a + t / 2) - ((a + t / 2) ** 2 - a * a) ** 0.5


def _errors(m: dict, ref: dict) -> tuple[float | None, float | None]:
    fo, fr = m.get("opening_force_N"), ref["opening_force_N"]
    if fo is None or fr is None:
        return None, None
    lo_m = -m["trigger_force_N"] if m.get("trigger_force_N") is not None else m.get("F_min_N")
    lo_r = ref["F_min_N"]
    trig = None if lo_m is None or lo_r is None else abs(lo_m - lo_r) / fr
    return abs(fo - fr) / fr, trig


def _relative_error(m: dict, ref: dict, key: str, scale_key: str | None = None) -> float | None:
    v, vr, scale = m.get(key), ref.get(key), ref.get(scale_key or key)
    return None if v is None or vr is None else abs(v - vr) / abs(scale)


def _own_error(m: dict, ref: dict, own: OwnError) -> float | None:
    """The error of one of `model_form.OWN_ERRORS`: relative to the reference's value, or to its
    scale there (the barrier's: F_open x stroke); None where either side has no such metric (or
    scale: a monostable palm's barrier is no barrier)."""
    if own.scale is None:
        return _relative_error(m, ref, own.metric)
    if own.scale(m) is None or own.scale(ref) is None:
        return None
    return abs(m[own.metric] - ref[own.metric]) / own.scale(ref)


def _reference(name: str, spec: GripperSpec, store: Path | None, progress) -> tuple[dict, bool]:
    """The reference result of `spec` (stored under `name`) at the finest stored resolution, else
    run at the coarsest of REFERENCE_RESOLUTIONS; and whether it was reused."""
    for n in REFERENCE_RESOLUTIONS if store is not None else ():
        stored = load_reference(store, name, reference_key(spec, REFERENCE_INDENTER_MM, n))
        if stored is not None:
            progress(f"reference: {name} (stored, resolution {n})")
            return stored, True
    n = REFERENCE_RESOLUTIONS[-1]
    progress(f"reference: {name} (resolution {n})")
    ref = reference_palm(spec, indenter_radius=REFERENCE_INDENTER_MM, resolution=n)
    if store is not None:
        save_reference(store, name, reference_key(spec, REFERENCE_INDENTER_MM, n), ref)
    return ref, False


def bench(base: GripperSpec, repeat: int = 3, progress=print, held_out: dict[str, GripperSpec] | None = None,
          store: Path | None = STORE) -> dict:
    """Reference metrics per case and one row per (case, level, resolution): the hard cases of
    `base` and the `held_out` geometries (by name). `store`: where reference results are reused
    from and saved to (None: always run felupe, store nothing)."""
    reference, rows = {}, []
    held_out = held_out or {}
    for name, spec in (hard_cases(base) | held_out).items():
        try:
            ref, reused = _reference(name, spec, store, progress)
        except AnalysisError as e:  # the reference could not answer: nothing to measure against here
            reference[name] = {"status": str(e), "held_out": name in held_out}
            continue
        reference[name] = {k: ref[k] for k in ("opening_force_N", "F_min_N", "trigger_force_N", "bistable",
                                               "bistability_margin", "opening_pressure_kPa",
                                               "closing_pressure_kPa", "finger_opening_deg",
                                               "open_stroke_mm", "energy_barrier_mJ")} | {
            "status": "ok", "held_out": name in held_out, "reused": reused, "model": ref["model"],
            "rim_ratio": rim_ratio(spec)}
        for level, resolutions in BENCH_RESOLUTIONS.items():
            for n in resolutions:
                progress(f"{name}: {level} {n}")
                try:
                    runs = [run_level(spec, level, n) for _ in range(repeat)]
                    point = [run_level(spec, level, n, pressure=False) for _ in range(repeat)]
                except Exception as e:  # noqa: BLE001 - a failing level is a bench result, not a crash
                    rows.append({"case": name, "level": level, "resolution": n, "status": str(e)})
                    continue
                m = runs[0].metrics | {"F_min_N": _trough(runs[0])}
                eo, et = _errors(m, reference[name])
                rows.append({"case": name, "level": level, "resolution": n, "status": "ok",
                             "wall_time_s": statistics.median(r.wall_time_s for r in runs),
                             "point_time_s": statistics.median(r.wall_time_s for r in point),
                             "opening_rel_error": eo, "trigger_rel_error": et,
                             "pressure_rel_error": _relative_error(m, reference[name], "opening_pressure_kPa"),
                             "closing_rel_error": _relative_error(m, reference[name], "closing_pressure_kPa",
                                                                  "opening_pressure_kPa"),
                             **{own.key: _own_error(m, reference[name], own) for own in OWN_ERRORS},
                             "opening_force_N": m["opening_force_N"], "F_min_N": m["F_min_N"]})
    return {"reference": reference, "rows": rows, "level_errors": level_form_errors(rows, reference)}


def _trough(run) -> float | None:
    from gsgcad.analysis.metrics import read_path

    return read_path(run.point)[2].trough


def level_form_errors(rows: list[dict], reference: dict | None = None) -> dict:
    """Each level's worst error over the geometries at its finest benched resolution: `rel_error`
    of the forces and the pressures (what `analyze_palm`'s tolerance is about), and each of
    `model_form.OWN_ERRORS` (finger opening, open stroke, energy barrier); and `by_rim`, each
    geometry's worst with its rim ratio (where `reference` gives it), from which
    `model_form.design_error` reads a design's. A geometry it or the reference could not answer is
    named in `source` (its error there is unknown, not small)."""
    unmeasured = sorted(k for k, v in (reference or {}).items() if v.get("status") != "ok")
    out = {}
    for level, resolutions in BENCH_RESOLUTIONS.items():
        finest = [r for r in rows if r["level"] == level and r["resolution"] == resolutions[-1]]
        ok = [r for r in finest if r["status"] == "ok"]
        worst = {r["case"]: max((e for e in _form_errors(r) if e is not None), default=None) for r in ok}
        errs = [e for e in worst.values() if e is not None]
        failed = sorted(r["case"] for r in finest if r["status"] != "ok")
        source = (f"gsgcad bench: worst error of opening force, trough, opening and closing pressure (finger opening, "
                  f"open stroke, energy barrier: their own) against the reference level at {resolutions[-1]} elements on "
                  f"{', '.join(sorted(r['case'] for r in ok)) or 'no geometry'}")
        if failed:
            source += f"; {level} failed on {', '.join(failed)}"
        if unmeasured:
            source += f"; the reference failed on {', '.join(unmeasured)}"
        out[level] = {"rel_error": max(errs) if errs else None, "source": source}
        for own in OWN_ERRORS:
            measured = [r[own.key] for r in ok if r.get(own.key) is not None]
            out[level][own.key] = max(measured) if measured else None
        by_rim = [{"case": case, "rim_ratio": reference[case]["rim_ratio"], "rel_error": e}
                  for case, e in sorted(worst.items()) if "rim_ratio" in (reference or {}).get(case, {})]
        if by_rim:
            out[level]["by_rim"] = by_rim
    return out


def _form_errors(row: dict) -> tuple:
    """The errors a row's model-form error is the worst of: forces and pressures."""
    return row["opening_rel_error"], row["trigger_rel_error"], row.get("pressure_rel_error"), row.get("closing_rel_error")


def _deg(x: float | None) -> str:
    return "—" if x is None else f"{x:.1f} deg"


def _kpa(x: float | None) -> str:
    return "—" if x is None else f"{x:.4g} kPa"


def write_level_errors(errors: dict) -> None:
    """Store measured model-form errors where `analyze_palm` reads them (a developer's step)."""
    path = resources.files("gsgcad.analysis").joinpath("level_errors.json")
    path.write_text(json.dumps(errors, indent=1, sort_keys=True) + "\n")


def bench_table(result: dict) -> str:
    lines = [f"{'case':<16}{'level':<7}{'n':>4}{'force s':>9}{'all s':>8}{'opening err':>13}{'trough err':>12}{'pressure err':>14}{'closing err':>13}{'finger err':>12}{'stroke err':>12}{'barrier err':>13}",
             "-" * 133]
    fmt = lambda x, digits=3: "—" if x is None else f"{x:.{digits}f}"  # noqa: E731
    for r in result["rows"]:
        if r["status"] != "ok":
            lines.append(f"{r['case']:<16}{r['level']:<7}{r['resolution']:>4}  failed: {r['status']}")
            continue
        lines.append(f"{r['case']:<16}{r['level']:<7}{r['resolution']:>4}{r.get('point_time_s', float('nan')):>9.3f}"
                     f"{r['wall_time_s']:>8.3f}"
                     f"{fmt(r['opening_rel_error']):>13}{fmt(r['trigger_rel_error']):>12}"
                     f"{fmt(r.get('pressure_rel_error')):>14}{fmt(r.get('closing_rel_error')):>13}"
                     f"{fmt(r.get('finger_rel_error')):>12}{fmt(r.get('stroke_rel_error')):>12}"
                     f"{fmt(r.get('barrier_rel_error'), 4):>13}")
    lines.append(f"reference (felupe, axisymmetric Yeoh, {REFERENCE_INDENTER_MM:g} mm indenter; n: quad9 "
                 f"elements through the wall; time: its felupe runs, at n, n/2 and n/4):")
    for name, ref in result["reference"].items():
        if ref["status"] != "ok":
            lines.append(f"  {name:<25} reference failed: {ref['status']}")
            continue
        held = " (held out)" if ref.get("held_out") else ""
        lines.append(f"  {name + held:<25} n {ref['model']['resolution']}, F_open {ref['opening_force_N']:.4g} N, F_min {ref['F_min_N']:.4g} N, "
                     f"bistable {ref['bistable']}, opening / closing pressure {ref['opening_pressure_kPa']:.4g} / "
                     f"{_kpa(ref.get('closing_pressure_kPa'))}, "
                     f"finger opening {_deg(ref.get('finger_opening_deg'))}, "
                     f"{ref['model']['wall_time_s']:.0f} s{' (stored)' if ref.get('reused') else ''}, "
                     f"est. error {ref['model']['estimated_rel_error']:.2g}")
    known = lambda x, digits: "unknown" if x is None else fmt(x, digits)  # noqa: E731
    for level, e in result["level_errors"].items():
        own = "".join(f"; {o.metric.rsplit('_', 1)[0].replace('_', ' ')} {known(e.get(o.key), 4)}" for o in OWN_ERRORS)
        lines.append(f"model-form error, {level}: {known(e['rel_error'], 3)}{own}")
    lines += goal_lines(result["rows"], result["reference"])
    return "\n".join(lines)


# Issue 4's speed goal: the trigger force within 1 % of the reference in 20 ms (the palm-centre
# path alone), every metric within 1 % in 100 ms (all paths)
GOAL = {"trigger": (("trigger_rel_error",), "point_time_s", 0.020),
        "all metrics": (("opening_rel_error", "trigger_rel_error", "pressure_rel_error", "closing_rel_error",
                         "finger_rel_error", "stroke_rel_error", "barrier_rel_error"), "wall_time_s", 0.100)}
# each error's reference metric: a row must have the error wherever the reference has the metric
_MEASURES = {"opening_rel_error": "opening_force_N", "trigger_rel_error": "F_min_N",
             "pressure_rel_error": "opening_pressure_kPa", "closing_rel_error": "closing_pressure_kPa",
             "finger_rel_error": "finger_opening_deg", "stroke_rel_error": "open_stroke_mm",
             "barrier_rel_error": "open_stroke_mm"}  # a barrier exists where an open state does


def goal_lines(rows: list[dict], reference: dict, tol: float = 0.01) -> list[str]:
    """Per goal, each case's fastest row (any level) whose errors are all within `tol`, and
    whether it made the time. An error a row lacks fails it where the reference has the metric
    (a level that misses the open state the reference finds), and is no error where the
    reference has none either (a monostable palm's finger opening)."""
    out = []
    for goal, (keys, clock, limit) in GOAL.items():
        parts = []
        for case, ref in reference.items():
            if ref.get("status") != "ok":
                continue
            wanted = [k for k in keys if ref.get(_MEASURES[k]) is not None]
            fits = [r for r in rows if r["case"] == case and r["status"] == "ok"
                    and all(r.get(k) is not None and r[k] <= tol for k in wanted)]
            best = min(fits, key=lambda r: r[clock], default=None)
            parts.append(f"{case} none" if best is None else
                         f"{case} {best['level']} {best['resolution']} ({1000 * best[clock]:.0f} ms"
                         f"{'' if best[clock] <= limit else ', too slow'})")
        out.append(f"goal, {goal} within {tol:.0%} in {1000 * limit:.0f} ms: " + "; ".join(parts))
    return out
