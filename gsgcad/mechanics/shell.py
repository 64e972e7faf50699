"""Equilibrium path of an axisymmetric shell of revolution: `analyze_shell(case) -> dict`.

The shell case (a dict, e.g. parsed JSON; units mm, N, MPa, rad):

    {"meridian": [[r, z], ...],        # polyline, r >= 0; only an end may lie on the axis
     "thickness": 1.0 | [t per segment],
     "bending_thickness": [t per segment],   # optional: the bending's, where not "thickness"
     "transverse_shear": "kirchhoff" | "physical" | [one per segment],   # optional, see below
     "E": 1.0, "nu": 0.3,
     "yeoh": [C10, C20, C30] | [C10, C20, C30, K],   # optional rubber membrane (MPa), see below
     "bending": "linear" | "layered",   # optional, with yeoh: how the rubber bends, see below
     "edges": {"start": "apex", "end": "clamped"},
     "springs": {"end": {"radial": k, "axial": k, "rot": k}},      # optional
     "loads": {"apex": -1.0,            # axial point load at an apex start (N, +z up)
               "rings": [{"node": i, "fr": 0.0, "fz": -0.1}],     # N per mm of circumference
               "pressure": -0.001,      # MPa, one value or one per segment
               "pressure_on": "mid"},   # optional: "mid" (default) or "skin", see below
     "control": {"dof": "apex_z", "max_abs": 2.0},
     "harmonics": {"n_max": 8, "n_min": 2, "until": "end"},      # optional
     "record": ["end_rot", {"node": 3, "dof": "r"}],              # optional
     "solver": {"max_steps": 500},      # optional: continuation.trace options, as a frame's
     "subdivide": 4}                    # optional: elements per polyline segment (default 1)

- Edge conditions (what the end point holds): "apex" (on the axis: radial motion
  and rotation; required exactly where r = 0), "free", "clamped" (r, z, rotation),
  "pinned" (r, z), "roller" (z: slides radially, rotates), "guided" (z and rotation).
- Springs act at an end, per mm of its circumference (radial and axial N/mm per mm,
  rotational N*mm/rad per mm); the model uses the totals 2 pi r k.
- Loads form the reference pattern scaled by the load factor lam.  The apex load
  is the total force; ring loads sit on a meridian point (its index in the
  polyline) and are dead loads per mm of the reference circumference.  Pressure
  follows the deformed surface and pushes towards the left of the meridian's
  direction in the (r, z) plane: for a dome whose meridian runs from an apex at
  the top outwards, positive pressure pushes outwards (inflates it). "pressure_on":
  "skin" puts it on the face half a thickness off the mid-surface on the side it comes
  from (a chamber's wetted skin): the fluid's volume is the mid-surface's less t/2
  times the area to first order, so the load gains a surface tension |p| t/2 (its
  h^2 term, ~(t/2R)^2 of the load, is left out); "mid" is thin-shell theory's.
- control: the dof whose magnitude ends the path at max_abs: "apex_z" (or
  "start_z"), "start_r", "end_rot", ... or {"node": i, "dof": "r" | "z" | "rot"};
  "rot" turns the meridian's tangent counter-clockwise in the (r, z) plane (rad).
  The path starts unloaded and increases lam first (solver "decreasing": lam decreases first;
  `trace_shell(case, start=u)` starts from another unloaded state u, e.g. another trace's stable
  state; solver "until_limit": the path ends one step past its first limit point, "until_open":
  one step past the first stable unloaded state beyond its first load maximum).
- yeoh: the membrane is a Yeoh sheet in plane stress instead of a linear one: incompressible,
  or nearly so with bulk modulus K (the volumetric energy K (J - 1)^2 / 2, felupe's); E and nu
  are then not used, bending is linear at the law's small-strain modulus ("bending": "linear",
  the default) or, "layered", the Yeoh sheet at each of three layers' Green strains E + zeta K
  (`shell_kernels.yeoh_sheet`): the rubber bends at its membrane's stretch. Against felupe's
  dome alone, cut as the shell's edge (`benchmarks/dome_alone.py`, six bench domes under chamber
  pressure), layered bending opens the clamped ones 1.1-20 % high and those on a roller 2.7-8.0 %
  high, linear bending 2.0-6.6 % low and 0.9-3.2 % high: the palm's shell case bends linearly.
- transverse_shear: "kirchhoff" (the default) holds the director normal by a penalty;
  "physical" gives the segment Reissner-Mindlin shear, 5/6 G t (G from E and nu, or the Yeoh
  law's small-strain modulus), its strain the angle between director and normal. Not where a
  point load sits: under physical shear its deflection grows without bound as the mesh refines.
- harmonics: check stability against cos(n theta) modes, n_min..n_max, along the path;
  "until": "first_max" only up to the first load maximum (the onset of an asymmetric
  opening, found by bisection over the samples: much cheaper).
- record: further dofs (named like the control) whose values the answer gives along
  the path (path.record) and at each stable state, e.g. the rim's rotation.
- Point indices (rings, control node) count the polyline's own points, before
  `subdivide`.

The model (`shell_element`): two-node frustum elements on the meridian with
hoop strain and both bending curvatures, large rotations at moderate strains,
the Kirchhoff constraint by a shear penalty (or physical shear, per segment); discretisation
error ~ h^2.

The answer is a frame's (DESIGN.md §5, `frame.answer_json`: status and message,
limit_points, bifurcations, stable_states, path, primary, model) with
`displacement` the control dof and model.level "shell", plus `harmonics` when
asked: the first non-axisymmetric bifurcation along the followed path
{"n", "load_factor", "displacement", "refined"} (n None if none was found) and
the wave numbers checked ("checked_n": [n_min, n_max]); each stable state then
also lists the wave numbers it is unstable against ("unstable_n", [] when it is
stable against all).  `stable` along the path and `stable_states` themselves
concern axisymmetric modes.  A bad case raises InputError (one line naming the
field); a path that cannot go on has status "failed" or "max_steps" and a message
saying where and why, with what was found up to there.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from gsgcad.errors import InputError
from gsgcad.mechanics.continuation import Problem, TraceResult, trace
from gsgcad.mechanics.frame import answer_json
from gsgcad.mechanics.harmonics import first_bifurcation, unstable_waves
from gsgcad.mechanics.shell_model import ShellModel, build


def _problem(model: ShellModel, max_abs: float) -> Problem:
    """The continuation's view of the model.

    Arc length: the RMS over the nodes of translations over max_abs and of
    rotations over max_abs / (meridian length), so a step's length does not depend
    on the mesh, and rotations count: two nearby branches of a dome can differ
    mostly in how its rim turns (a pinned, spring-held silicone dome under pressure
    has a second branch within 2 % of its limit point), and a metric blind to
    rotations lets the corrector land on the other one.
    """
    free = model.free
    translation = free % 3 != 2
    length = float(np.sum(model.mesh.length))
    scale = np.where(translation, 1.0, length) / (max_abs * np.sqrt(free.size))
    return Problem(
        n=free.size,
        assemble=model.assemble_band if model.symmetric else model.assemble,
        load=model.load,
        control=model.control,
        scale=scale,
        bandwidth=5,
        symmetric=model.symmetric,
        tol_scale=np.where(translation, 1.0 / max_abs, 1.0),  # Newton: mm over max_abs, radians
        corrector=model.correct if model.symmetric else None,
    )


@dataclass(frozen=True)
class ShellTrace:
    """A shell case's traced path: the model, the continuation's view of it and its result, and
    the seconds the trace took."""

    model: ShellModel
    problem: Problem
    result: TraceResult
    wall_time_s: float


def trace_shell(case: dict, start: np.ndarray | None = None) -> ShellTrace:
    """Validate a case and trace its equilibrium path (no harmonic check). `start`: the unloaded
    state to start from instead of the undeformed shell (a stable state of another load's trace on
    the same meridian and edges, `Equilibrium.u`: the free dofs)."""
    t0 = time.perf_counter()
    model, max_abs = build(case)
    problem = _problem(model, max_abs)
    if start is not None:
        if np.shape(start) != (problem.n,):
            raise ValueError(f"start: expected {problem.n} free dofs, got shape {np.shape(start)}")
        problem = replace(problem, u0=np.asarray(start, dtype=float))
    try:
        res = trace(problem, max_abs=max_abs, **model.solver)
    except ValueError as err:  # a mechanism at the start, or a load that does nothing
        raise InputError(f"case: {err}") from None
    return ShellTrace(model, problem, res, time.perf_counter() - t0)


def harmonic_check(traced: ShellTrace, waves: range, until_first_max: bool = False) -> dict:
    """The first cos(n theta) bifurcation along a traced path, n in `waves` (the answer's
    `harmonics`; see the module docstring), on the path already traced."""
    res = traced.result
    return first_bifurcation(traced.model, traced.problem, res.followed, waves, res.tol, until_first_max)


def analyze_shell(case: dict) -> dict:
    """Trace a shell case's equilibrium path; see the module docstring for the format."""
    t0 = time.perf_counter()
    traced = trace_shell(case)
    model, res, waves = traced.model, traced.result, traced.model.waves
    harmonics = None if waves is None else harmonic_check(traced, waves, model.waves_until_first_max)
    answer = shell_answer(traced, time.perf_counter() - t0)
    if harmonics is not None:
        answer["harmonics"] = harmonics
        for entry, state in zip(answer["stable_states"], res.stable_states):
            entry["unstable_n"] = unstable_waves(model, state.u, state.lam, waves)
    return answer


def shell_answer(traced: ShellTrace, wall_time_s: float | None = None) -> dict:
    """The answer (a frame's, model.level 'shell') of a traced path, without `harmonics`;
    wall_time_s defaults to the trace's."""
    model = traced.model
    wall = traced.wall_time_s if wall_time_s is None else wall_time_s
    answer = answer_json(traced.result, int(model.mesh.t.size), int(model.free.size), wall, model.record)
    answer["model"]["level"] = "shell"
    return answer
