"""`gsgcad analyze`: the palm's snap-through metrics and, when the scene has objects, the grasp of
each, with the model that made them (DESIGN.md §2, §5). Only what the scene asks is computed: no
objects, no grasp model."""

from __future__ import annotations

import math

from gsgcad.analysis.asymmetry import asymmetric_onset
from gsgcad.analysis.grasp import GraspResult, grasp_model, grasp_scene
from gsgcad.analysis.metrics import bistability_note
from gsgcad.analysis.palm import LevelRun, analyze_palm
from gsgcad.analysis.palm_drive import finger_drive
from gsgcad.analysis.uncertainty import metric_errors
from gsgcad.spec import GripperSpec

METRIC_KEYS = ("opening_force_N", "trigger_force_N", "bistable", "bistability_margin", "energy_barrier_mJ",
               "open_stroke_mm", "opening_pressure_kPa", "closing_pressure_kPa", "finger_opening_deg")


def grasp_objects(spec: GripperSpec, run: LevelRun) -> list[GraspResult] | None:
    """Each scene object's grasp with the finger drive of this palm run; None when the palm does not
    stay open (no open state to grasp from)."""
    m = run.metrics
    if not spec.scene.objects or not m["bistable"] or not m.get("finger_opening_deg"):
        return None
    return grasp_scene(spec, finger_drive(spec, run, math.radians(m["finger_opening_deg"])))


def analyze(spec: GripperSpec, level: str | None = None, tolerance: float | None = None) -> tuple[dict, LevelRun, list]:
    """The DESIGN.md `analyze --json` answer, the run it was read from (for plots) and the grasps."""
    run, model = analyze_palm(spec, level=level, tolerance=tolerance)
    out = {"name": spec.name}
    out.update({k: run.metrics.get(k) for k in METRIC_KEYS})
    out["bistability_note"] = bistability_note(run.point)  # why not bistable, and how far from it
    out["model"] = model | {"error_by_metric": metric_errors(out | {"model": model})}  # each metric's ± in its unit
    # the cos(n theta) check is the shell's (the arch has no hoop direction): None at the arch level
    out["asymmetric_onset"] = (asymmetric_onset(spec, run.resolution, "opening_pressure_kPa" in run.metrics, run.traced)
                               if run.level == "shell" else None)
    grasps = grasp_objects(spec, run)
    if grasps is None:
        why = ("the palm does not stay open (not bistable): nothing to grasp from" if not run.metrics["bistable"]
               else "the palm model gave no finger opening")
        out["objects"] = [{"name": o.name, "grasp_mode": None, "holding_force_N": 0.0, "sideways_force_N": 0.0,
                           "safety_factor": 0.0, "feasible": False, "reason": why} for o in spec.scene.objects]
    else:
        out["objects"] = [g.summary() | {"model": grasp_model(run.level, run.resolution)} for g in grasps]
    return out, run, grasps or []
