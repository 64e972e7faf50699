"""Reference level (DESIGN.md §4, level 3): felupe on the real palm section, to measure the error of
the reduced levels; never inside the optimiser's loop.

`reference_palm(spec)` runs the palm-centre path (a rigid sphere pushing the dome from the chamber
side, then one holding it from the object's side once the force turns negative) and the pressure
path (chamber pressure, started with the apex displacement prescribed), both by arc-length
continuation on an axisymmetric, nearly incompressible Yeoh model (see reference_model for
supports and loads), and returns the metrics of DESIGN.md §2 (computed by gsgcad.analysis.metrics,
as for the other levels) with the paths and the model's accuracy. Lengths mm, forces N, pressures
kPa, energies mJ. `dome_opening_pressure(spec, rim)`: the opening pressure of the dome alone,
clamped or on a roller, and `dome_point_path(spec)` its opening force and trough on a roller (the
shell's dome measured apart from its junction). The displacement d is
the mid-surface apex's, positive downwards; F > 0 pushes the palm centre down (towards open),
F < 0 holds it back (the object pushing up). The finger opening is
the rim's rotation at the open state, read as the turn of the line across the rim block's bottom
(the shell level's rim rotation), where the closing path below crosses zero pressure. The opening
pressure is the pressure path's limit point (the path stops just past it). The closing pressure is
the vacuum that snaps the open state closed (DESIGN.md §2): from the palm-centre path's last state,
next to the open state, the spheres are let go and the chamber pressure holds the apex; the path
runs on to the open state, then back towards the closed state, the pressure falling below zero, to
its minimum (a limit point: beyond it the open palm snaps closed). Past the opening pressure the pressure path itself passes
other unloaded shapes (the shell level's thin dome through seven negative lobes) whose lobes are
on unstable parts of the path: the first of them is no closing pressure (gsg_paper: -0.26 kPa
there, -0.145 from the open state, shell level).

Accuracy: each path is also run at half the resolution (and a quarter, when that is whole). With
three resolutions the convergence order of each metric is measured; with two, p = 1 is assumed
(what the slow metrics show: on the paper template over resolutions 8, 4, 2 the measured orders
are 2.7 for the opening force, but 0.97 for F_min, 0.71 for the opening pressure, 1.1 for the
closing pressure (0.95 as the first lobe's, before session 7) and 1.0 for the finger opening; over
4, 2, 1 F_min's was 0.55; the opening
pressure's 0.71 is partly the coarse read below: read finely, 1.2 over 4, 2, 1). The change
between the two finest, divided by 2^p - 1 and relative to the metric (F_min: to F_open), is the
metric's entry in `rel_error_by_metric`; `estimated_rel_error` is their maximum. What is slow is
the chamber's re-entrant corner where the dome's chamber-side skin meets the wall (its stresses are
singular; on the paper template the gap between skin and wall is 28°, nearly a crack, so ~h^1 is
what uniform refinement can give). A mesh graded towards it (`grading`) fixes the opening pressure
but not the metrics of the open state (paper template, grading 3 over 4, 2, 1: the opening pressure
1.8040, 1.7952, 1.7927 kPa, order 1.8, error 0.05 %; the closing pressure, then the first lobe's,
−0.2623, −0.2663, −0.2694 kPa, order 0.4; graded through the whole thickness, as before the grading blended into
equal layers, F_min went −0.0870, −0.0889, −0.0916 N, its changes growing, in 3300 s); the
contact is not it (the closing pressure has none), so it is not the default. The axisymmetric
model cannot show the non-axisymmetric bifurcations of thin caps (the shell level checks those).
The metrics are read off the sampled paths by a parabola through three samples; the pressure
path's samples are coarse across its opening peak, which puts the opening pressure about 0.15 %
high (uniform 1, 2, 4: 1.8416, 1.8164, 1.8055 kPa against 1.8385, 1.8135, 1.8028 with the steps
shrunk to 1/16 across each extremum of the pressure, which also gives the numbers above; that step
control is not kept: at resolution 8 it lost the fold past the snap, which the first-lobe closing
pressure then needed).
"""

from __future__ import annotations

import time

import felupe as fem
import numpy as np
from felupe.tools import fun

from gsgcad.analysis.reference_material import Hyperelastic, hyperelastic
from gsgcad.analysis.reference_mesh import AXIAL, RADIAL, Rim, palm_mesh
from gsgcad.analysis.reference_model import CLEARANCE, SMOOTHING, PalmModel, palm_model
from gsgcad.analysis.reference_solver import (Control, Path, PressureLoad, Secant, Stroke, _set_values,
                                              _values, follow, follow_arclength)
from gsgcad.analysis.metrics import palm_centre_metrics, pressure_metrics
from gsgcad.analysis.snap_metrics import first_maximum, linear_zero, parabola_extreme, path_answer
from gsgcad.errors import AnalysisError
from gsgcad.materials import material
from gsgcad.spec import GripperSpec

STEPS = 60            # largest path step = max_displacement / STEPS
NEAR_ZERO = 0.03      # switch spheres when F falls below this fraction of F_open
ERROR_METRICS = ("opening_force_N", "F_min_N", "opening_pressure_kPa", "closing_pressure_kPa", "finger_opening_deg")
PRESSURE_CHANGE = 0.1  # largest pressure change per step, of the largest pressure so far
RISE = 0.1            # the closing path stops once p has risen this fraction of its minimum above it
PAST_PEAK = 0.9       # the pressure path stops once p has fallen to this fraction of its maximum
CLOSING_STEPS = 4     # the closing path's largest step is this fraction of the others'
RICHARDSON_ORDER = 1  # assumed with two resolutions: measured 0.7-1 (all but F_open, 2.7) over 8, 4, 2
ORDER_MIN, ORDER_MAX = 0.5, 4.0  # a measured order is clipped to these


def _default_radius(spec: GripperSpec) -> float:
    """The first spherical scene object's radius, else half the dome's base radius, mm."""
    for obj in spec.scene.objects:
        if obj.shape == "sphere":
            return float(obj.size) / 2
    return spec.palm.base_radius / 2


def _apex_d(model: PalmModel) -> float:
    return -float(model.field[0].values[model.palm.apex, AXIAL])


def _rim_rotation(model: PalmModel) -> float:
    """Turn of the line across the rim block (rad, counter-clockwise in (r, z), as the shell's rim
    rotation): the fingers' swing."""
    ends = model.palm.rim[[0, -1]]
    x0 = model.palm.mesh.points[ends]
    x = x0 + model.field[0].values[ends]
    a0 = np.arctan2(x0[1, AXIAL] - x0[0, AXIAL], x0[1, RADIAL] - x0[0, RADIAL])
    return float(np.arctan2(x[1, AXIAL] - x[0, AXIAL], x[1, RADIAL] - x[0, RADIAL]) - a0)


def _touching_offset(model: PalmModel, radius: float) -> float:
    """Axial displacement that puts the lower sphere's centre where the sphere just touches the
    deformed lower skin."""
    x = model.palm.mesh.points[model.palm.lower] + model.field[0].values[model.palm.lower]
    r, z = x[:, RADIAL], x[:, AXIAL]
    inside = r < radius
    centre = np.min(z[inside] - np.sqrt(radius**2 - r[inside] ** 2))
    c = model.centres[1]
    return float(centre - model.field.region.mesh.points[c, AXIAL])


def palm_centre_path(model: PalmModel, radius: float, max_displacement: float) -> dict:
    """F (N) against apex d (mm) from the closed state, on a model built with spheres of `radius`
    mm, and `stroke_mm`: the loading sphere's travel from where it started (the upper one while
    F > 0, the lower one after). Arc-length in the spheres' stroke, so snap-backs are followed."""
    upper, lower = model.spheres
    cz = model.dof(model.centres, AXIAL)
    tol = model.force_tolerance
    step = max_displacement / STEPS
    states = []

    def measure(items, loading):
        def record(lam):
            states.append(_values(model.field))
            r = fun(items, model.field)
            return {"d": _apex_d(model), "F": -float(r[cz].sum()), "rot": _rim_rotation(model),
                    "stroke": -float(model.field[0].values[model.centres[loading], AXIAL])}
        return record

    # Phase 1: the upper sphere pushes; both centres move (the lower one is not in contact yet).
    items = [model.solid, upper]
    start = Control(cz, lambda s: np.full(2, -s), model.free(cz), force_tol=tol)
    stroke = Stroke(cz, np.array([-1.0, -1.0]), np.zeros(2))

    def near_zero(path: Path) -> bool:
        """F is about to turn negative past the opening peak, or has passed a positive minimum
        and risen well above it again (monostable), or the apex has gone far enough."""
        F, d = path.column("F"), path.column("d")
        peak = first_maximum(d, F)
        if peak is None:
            return d[-1] >= max_displacement
        after = F[peak[0]:]
        low = after.min()
        return (after[-1] < NEAR_ZERO * peak[2] or after[-1] > low + 0.25 * (peak[2] - low)
                or d[-1] >= max_displacement)

    first = follow_arclength(items, model.field, start, stroke, model.free(cz), step, measure(items, 0),
                             near_zero, "palm-centre path (pushing)")
    d, F, s, rot = (first.column(k) for k in ("d", "F", "stroke", "rot"))
    peak = first_maximum(d, F)
    if peak is not None and F[-1] < NEAR_ZERO * peak[2]:
        # Phase 2: F is about to change sign and the upper sphere would lose the dome. From the last
        # state, put the lower sphere just clear of the skin (as phase 1 starts) and move both
        # spheres on together: the upper one still pushes while F > 0; at F = 0 the dome crosses
        # the gap unloaded (the unstable equilibrium) and the lower one takes over, holding it
        # back. The path goes on from an equilibrium along phase 1's last secant (the lower
        # sphere's centre shifted with it), by arc length from its first step: past the opening
        # peak the path may turn back in the spheres' stroke.
        offset = _touching_offset(model, radius) - CLEARANCE * SMOOTHING * model.palm.thickness
        up = model.field[0].values[model.centres[0], AXIAL]
        x_now, x_prev = states[-1].copy(), states[-2].copy()
        x_now[cz[1]] = offset
        x_prev[cz[1]] = offset + (x_prev[cz[0]] - up)
        _set_values(model.field, x_now)
        start2 = Control(cz, lambda t: np.array([up - t, offset - t]), model.free(cz), force_tol=tol)
        stroke2 = Stroke(cz, np.array([-1.0, -1.0]), np.array([up, offset]))
        secant = Secant(x_prev, float(up - x_prev[cz[0]]), first.ds_max)
        items2 = [model.solid, upper, lower]

        def open_state(path: Path) -> bool:
            G = path.column("F")
            low = int(np.argmin(G))
            return (path.column("d")[-1] >= max_displacement
                    or (low < len(G) - 1 and G[-1] > -NEAR_ZERO * abs(G[low])))

        second = follow_arclength(items2, model.field, start2, stroke2, model.free(cz), step,
                                  measure(items2, 1), open_state, "palm-centre path (held from below)",
                                  secant=secant)
        # its first state is phase 1's last; a trough that stays just above zero (a monostable
        # palm near the border) is followed the same way until F rises again
        d2, F2, s2, rot2 = (second.column(k)[1:] for k in ("d", "F", "stroke", "rot"))
        d, F, s, rot = (np.concatenate(pair) for pair in ((d, d2), (F, F2), (s, s2), (rot, rot2)))
        if F2[-1] < 0 and len(F2) > 1 and F2[-1] > F2[-2]:
            # The last sample is within NEAR_ZERO of the open state: close the lobe linearly.
            w = F2[-1] / (F2[-1] - F2[-2])
            d, F, s = np.append(d, d2[-1] - w * (d2[-1] - d2[-2])), np.append(F, 0.0), np.append(s, np.nan)
            rot = np.append(rot, rot2[-1] - w * (rot2[-1] - rot2[-2]))
    return {"d_mm": d, "F_N": F, "stroke_mm": s, "rim_rot": rot, "elements": model.palm.mesh.ncells}


def pressure_path(model: PalmModel, max_displacement: float) -> dict:
    """Chamber pressure (kPa) against apex d (mm) by arc-length continuation (started with the apex
    displacement prescribed), from the closed state past the opening pressure: until the pressure
    has fallen to PAST_PEAK of its maximum, or the apex has travelled `max_displacement`."""
    apex = model.dof([model.palm.apex], AXIAL)
    items = [model.solid, model.pressure]
    load = PressureLoad(model.pressure)
    start = Control(apex, lambda s: np.array([-s]), model.free(apex), load=load,
                    force_tol=model.force_tolerance)

    def record(lam):
        return {"d": _apex_d(model), "p": lam}

    def done(path: Path) -> bool:
        p = path.column("p")
        return path.column("d")[-1] >= max_displacement or p[-1] < PAST_PEAK * p.max()

    path = follow_arclength(items, model.field, start, load, model.free(), max_displacement / STEPS,
                            record, done, "pressure path", max_change=PRESSURE_CHANGE)
    return {"d_mm": path.column("d"), "p_kPa": 1000 * path.column("p"), "elements": model.palm.mesh.ncells}


def closing_path(model: PalmModel, max_displacement: float) -> dict:
    """Chamber pressure (kPa) and rim rotation (rad) against apex d (mm) through the open state and
    back towards the closed state, from the model's current state (the palm-centre path's last,
    next to the open state): the spheres let go (their centres held where they are, out of the
    equations), the pressure unknown against the apex's prescribed d. If that state needs a vacuum
    to stay (it lies short of the open state), the apex first moves on until the pressure is back
    at zero; from there by arc length back, until the pressure has passed its minimum (risen RISE
    of its value above it), or the apex has moved back `max_displacement`. The path's zero
    crossing is the open state itself, unloaded; `s_mm` the arc length."""
    apex = model.dof([model.palm.apex], AXIAL)
    held = np.concatenate([apex, model.dof(model.centres, AXIAL)])
    items = [model.solid, model.pressure]
    load = PressureLoad(model.pressure)
    load.set(model.field, 0.0)
    # the lobe to the minimum spans a few percent of the dome's travel: shorter steps than the other
    # paths', so that the parabola through the samples at the minimum is a close one
    step = max_displacement / (CLOSING_STEPS * STEPS)

    def record(lam):
        return {"d": _apex_d(model), "p": lam, "rot": _rim_rotation(model)}

    def control(sign: float) -> Control:
        d0 = _apex_d(model)
        return Control(apex, lambda s: np.array([-(d0 + sign * s)]), model.free(held), load=load,
                       force_tol=model.force_tolerance)

    follow(items, model.field, control(1.0), max_displacement, step, record,
           lambda path: path.column("p")[-1] >= 0, "closing path (on to the open state)")

    def done(path: Path) -> bool:
        p, d = path.column("p"), path.column("d")
        low = int(np.argmin(p))
        return d[0] - d[-1] >= max_displacement or (low < len(p) - 1 and p[-1] > p[low] + RISE * abs(p[low]))

    path = follow_arclength(items, model.field, control(-1.0), load, model.free(held), step, record, done,
                            "closing path (from the open state)")
    return {"d_mm": path.column("d"), "p_kPa": 1000 * path.column("p"), "rim_rot": path.column("rot"),
            "s_mm": np.array(path.s)}


def _open_state(closing: dict) -> dict[str, float]:
    """The closing path's first zero crossing of the pressure (from its start, where p >= 0): the
    open state, unloaded; its apex d (mm) and rim rotation (rad), interpolated linearly."""
    p = closing["p_kPa"]
    crossing = np.flatnonzero((p[:-1] >= 0) & (p[1:] < 0))
    if crossing.size == 0:
        raise AnalysisError(f"reference closing path: the pressure does not fall below zero from the open state "
                            f"({p.size} samples, {p.min():.3g} to {p.max():.3g} kPa): no open state to read")
    return {k: linear_zero(closing[k], p, int(crossing[0])) for k in ("d_mm", "rim_rot")}


def _closing_pressure(p: np.ndarray, s: np.ndarray) -> float | None:
    """The closing path's minimum pressure (kPa), refined by a parabola over the samples against
    the path's arc length `s` (the path may fold back in d, so d is no abscissa); None when the
    pressure has no minimum below zero on it (the open state gives way without a vacuum)."""
    low = int(np.argmin(p))
    if p[low] >= 0 or low in (0, len(p) - 1):
        return None
    return parabola_extreme(np.asarray(s, float), np.asarray(p, float), low)[1]


def dome_opening_pressure(spec: GripperSpec, rim: Rim, resolution: int = 2) -> float:
    """The opening pressure (kPa) of the palm's dome alone, its rim "clamped" or on a "roller"
    (`palm_mesh`), at `resolution` quad9 elements through the wall: the textbook cap against which
    the shell level's dome is measured apart from its rim junction (`palm_shell.dome_case`)."""
    if rim == "wall":
        raise ValueError("the dome alone: rim 'clamped' or 'roller'")
    model = palm_model(palm_mesh(spec, resolution, rim), hyperelastic(material(spec.palm.material)), None)
    return _opening_pressure(pressure_path(model, 2.5 * spec.palm.dome_rise),
                             f"reference dome ({rim} rim, resolution {resolution})")


def dome_point_path(spec: GripperSpec, resolution: int = 2, indenter_radius: float = 1.0) -> dict:
    """The palm's dome alone on a roller (`palm_mesh`), pushed at its centre by a sphere of
    `indenter_radius` mm (`palm_centre_path`) at `resolution` quad9 elements through the wall:
    opening_force_N and F_min_N (its trough), the dome's own error under the object's load apart
    from the junction's (`palm_shell.dome_case` with the apex load). (Clamped, the path turns too
    sharply past the opening force for the continuation to follow.)"""
    model = palm_model(palm_mesh(spec, resolution, "roller"), hyperelastic(material(spec.palm.material)),
                       indenter_radius)
    path = palm_centre_path(model, indenter_radius, 2.5 * spec.palm.dome_rise)
    answer = path_answer(path["d_mm"], path["F_N"])
    if answer is None:
        raise AnalysisError(f"reference dome (roller rim, resolution {resolution}): the force rises to "
                            f"d = {path['d_mm'][-1]:.3g} mm without a limit point")
    return {"opening_force_N": palm_centre_metrics(answer)["opening_force_N"], "F_min_N": float(np.min(path["F_N"]))}


def _opening_pressure(path: dict, what: str) -> float:
    """The opening pressure (kPa) of a traced `pressure_path`; AnalysisError naming `what` if the
    pressure has no limit point on it."""
    answer = path_answer(path["d_mm"], path["p_kPa"])
    if answer is None:
        raise AnalysisError(f"{what}: the pressure rises to d = {path['d_mm'][-1]:.3g} mm without a limit point")
    return pressure_metrics(answer)["opening_pressure_kPa"]


def _run(spec, law, resolution, radius, max_displacement, rim, grading) -> dict:
    t0 = time.perf_counter()
    mesh = palm_mesh(spec, resolution, rim, grading)
    model = palm_model(mesh, law, radius)
    centre = palm_centre_path(model, radius, max_displacement)
    answer = path_answer(centre["d_mm"], centre["F_N"], {"rim_rot": centre["rim_rot"]})
    if answer is None:
        raise AnalysisError(f"reference palm-centre path (indenter radius {radius:g} mm, resolution "
                            f"{resolution}): the force rises to d = {centre['d_mm'][-1]:.3g} mm "
                            f"without a limit point (the sphere dimples the dome without snapping it)")
    # the model is left at the palm-centre path's last state: next to the open state when there is one
    closing = closing_path(model, max_displacement) if answer["stable_states"] else None
    pres = pressure_path(palm_model(mesh, law, None), max_displacement)
    p_open = _opening_pressure(pres, f"reference pressure path (resolution {resolution})")
    m = palm_centre_metrics(answer)
    # F_min shows how far a monostable palm is from the border, where the margin is just 0
    low = [c for c in answer["limit_points"] if c["kind"] == "min"]
    m["F_min_N"] = low[0]["load_factor"] if low else None
    m["opening_pressure_kPa"] = p_open
    m["closing_pressure_kPa"] = None
    if closing is not None:
        m["closing_pressure_kPa"] = _closing_pressure(closing["p_kPa"], closing["s_mm"])
        # the open state read where the closing path crosses zero pressure, unloaded, in steps of a
        # few hundredths of a mm, rather than on the palm-centre path, whose last sample before it
        # lies up to NEAR_ZERO of F_min short and is extrapolated to F = 0 (gsg_paper at 2: 0.036
        # mm short in the apex's travel)
        m["finger_opening_deg"] = abs(float(np.degrees(_open_state(closing)["rim_rot"])))
    return {"metrics": m, "centre": centre, "pressure": pres, "closing": closing,
            "wall_time_s": time.perf_counter() - t0}


def _richardson(values: list[float | None], scale: float) -> tuple[float | None, float | None]:
    """(relative error of the finest, order used) from values at resolutions halving down the
    list (finest first). With three, the order is measured from the two changes (clipped to
    [ORDER_MIN, ORDER_MAX]); with two, RICHARDSON_ORDER is assumed."""
    if any(v is None for v in values):
        return None, None
    change = abs(values[0] - values[1])
    order = RICHARDSON_ORDER
    if len(values) == 3 and change > 0:
        order = float(np.clip(np.log2(abs(values[1] - values[2]) / change), ORDER_MIN, ORDER_MAX))
    return change / (2**order - 1) / scale, order


def reference_palm(spec: GripperSpec, *, indenter_radius: float | None = None, resolution: int = 2,
                   max_displacement: float | None = None, law: Hyperelastic | None = None,
                   rim: Rim = "wall", grading: float = 1.0) -> dict:
    """Reference metrics of the spec's palm (DESIGN.md §2), the paths they come from, and `model`.

    `indenter_radius` (mm): the sphere that loads the palm centre (default: the first spherical
    scene object, else half the dome's base radius); small radii give the point-load case.
    `resolution`: quad9 elements through the dome's thickness, even; the error estimate also runs
    half of it, and a quarter when that is a whole number (then the convergence order of each
    metric is measured instead of assumed; if the quarter cannot follow the path, assumed, and
    `model.error_method` says why). `max_displacement` (mm, default 2.5 x dome rise): the
    longest apex travel traced. `law`: the silicone (default: the palm material's Yeoh fit, see
    `hyperelastic`). `rim`: "wall" (the gripper: the rim wall bonded to the cap), or the dome alone
    "clamped" or on a "roller" (see `palm_mesh`). `grading`: the mesh's radical grading towards the
    re-entrant corner (1: uniform; see `palm_mesh`). Raises AnalysisError when a path cannot be
    followed or shows no snap-through."""
    if resolution < 2 or resolution % 2:
        raise ValueError("resolution must be an even number >= 2")
    radius = _default_radius(spec) if indenter_radius is None else float(indenter_radius)
    if radius <= 0:
        raise ValueError("indenter_radius must be positive")
    law = hyperelastic(material(spec.palm.material)) if law is None else law
    reach = 2.5 * spec.palm.dome_rise if max_displacement is None else float(max_displacement)
    levels = [resolution, resolution // 2]
    runs = [_run(spec, law, r, radius, reach, rim, grading) for r in levels]
    quarter_failed = ""
    if resolution % 4 == 0:
        # the quarter resolution only measures the convergence order; one element through a thick
        # wall may not follow the path where the finer meshes do: then the order is assumed
        try:
            runs.append(_run(spec, law, resolution // 4, radius, reach, rim, grading))
            levels.append(resolution // 4)
        except AnalysisError as e:
            quarter_failed = f"; resolution {resolution // 4} failed ({e})"
    mf = runs[0]["metrics"]
    f_open = mf["opening_force_N"]
    # F_min's error is relative to F_open: near the monostable border F_min itself is near zero
    scales = {"opening_force_N": abs(f_open), "F_min_N": abs(f_open),
              "opening_pressure_kPa": abs(mf["opening_pressure_kPa"]),
              # the closing pressure's error is relative to the opening one's, as F_min's to F_open
              "closing_pressure_kPa": abs(mf["opening_pressure_kPa"]),
              "finger_opening_deg": abs(mf["finger_opening_deg"] or 0.0)}  # None: monostable, no estimate
    estimates = {k: _richardson([run["metrics"][k] for run in runs], scales[k]) for k in ERROR_METRICS}
    errors = {k: e for k, (e, _) in estimates.items()}
    return {
        **mf,
        "indenter_radius_mm": radius,
        "path": {k: runs[0]["centre"][k] for k in ("d_mm", "F_N", "stroke_mm", "rim_rot")},
        "pressure_path": {"d_mm": runs[0]["pressure"]["d_mm"], "p_kPa": runs[0]["pressure"]["p_kPa"]},
        "closing_path": None if runs[0]["closing"] is None else
        {k: runs[0]["closing"][k] for k in ("d_mm", "p_kPa", "rim_rot")},
        "model": {
            "level": "reference",
            "library": f"felupe {fem.__version__}",
            "material": {"C10_MPa": law.C10, "C20_MPa": law.C20, "C30_MPa": law.C30, "bulk_MPa": law.bulk},
            "elements": runs[0]["centre"]["elements"],
            "resolution": resolution,
            "rim": rim,
            "grading": grading,
            "closing_pressure": "from the open state" if runs[0]["closing"] is not None else "no open state",
            "wall_time_s": sum(run["wall_time_s"] for run in runs),
            "estimated_rel_error": max(e for e in errors.values() if e is not None),
            "rel_error_by_metric": errors,
            "coarser": [{"resolution": r, **{k: run["metrics"][k] for k in ERROR_METRICS}}
                        for r, run in zip(levels[1:], runs[1:])],
            "error_method": f"Richardson over resolutions {', '.join(map(str, levels))}; order "
                            + ", ".join(f"{k} {o:.2g}" for k, (_, o) in estimates.items() if o is not None)
                            + (" (measured)" if len(levels) == 3 else " (assumed)") + quarter_failed,
        },
    }
