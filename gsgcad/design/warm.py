"""Warm start of the simultaneous solve: the critical points that define each metric, read off the
perfect arch's traced symmetric (primary) path, with their states and critical modes.

Which point defines a metric follows `analysis.metrics.read_path` on the path a real structure
takes (DESIGN.md §4: it leaves the symmetric path at antisymmetric bifurcations):
- opening: the first critical point that is a symmetric maximum or an antisymmetric bifurcation
  (point load: opening force, N; pressure: opening pressure, kPa);
- trigger: on the way back, the last antisymmetric bifurcation with negative load before the open
  state (the antisymmetric branch from the opening bifurcation rejoins there), otherwise the
  symmetric minimum;
- open: the open stable state, a zero-load symmetric equilibrium (the same on both paths);
- the pressure path's trigger, read the same way, is the closing pressure's point (kPa, negative:
  the vacuum that snaps the open palm closed), traced only when a run needs it;
- linear: the closed state's linear response to the apex load (the palm centre's initial
  stiffness, which the grasp's finger drive needs; `arch_casadi.linear_state`);
- grasp (under the key "grasp", not a path): each targeted scene object closed on with the drive
  of these points (`grasp_model.linearise`).
Both candidates for the opening (limit point and first antisymmetric bifurcation) are kept, so the
solve can hold the order in which the path meets them. The verification re-traces the full path
and checks every metric, so a changed order is caught there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gsgcad.analysis.palm_arch import TRAVEL, arch_case
from gsgcad.analysis.palm_drive import drive_of
from gsgcad.design.arch_casadi import ArchLayout, linear_state, palm_vector
from gsgcad.design.barrier import UNSTABLE, energy, lobe_states, pieces
from gsgcad.design.grasp_model import ELASTIC, HOLD_METRICS, GraspLin, linearise
from gsgcad.design.grasp_model import value as grasp_value
from gsgcad.errors import AnalysisError
from gsgcad.mechanics.case import parse_case
from gsgcad.mechanics.continuation import trace
from gsgcad.mechanics.frame import FrameModel
from gsgcad.spec import GripperSpec

# the pressure path's opening lies at small travel; tracing it further (its perfect primary path is
# a closed loop of snap-backs) buys nothing for the warm start
PRESSURE_TRAVEL = 0.5
REJOIN = 1e-6  # relative travel within which a followed path's switch is the primary path's trigger point


@dataclass(frozen=True)
class Guess:
    """A point of the primary path: load factor, state (FrameModel dofs), and for a critical point
    its unit mode and whether that mode is mirror-symmetric (a limit point) or antisymmetric."""

    lam: float
    u: np.ndarray
    mode: np.ndarray | None
    symmetric_mode: bool | None
    s: float  # arc length along the primary path (dimensionless): the order of the points

    def travel(self, control: int) -> float:
        """Palm-centre travel towards the open state, mm (the control dof points up)."""
        return -float(self.u[control])


def _traced(spec: GripperSpec, elements: int, load: str, travel: float, switch: bool = False):
    """The arch's trace (`continuation.TraceResult`; its followed path only with `switch`) and its
    `continuation.Problem`."""
    case = arch_case(spec, elements, load)
    case["control"]["max_abs"] = travel * case["control"]["max_abs"] / TRAVEL
    fc = parse_case(case)
    problem = FrameModel(fc).problem()
    return trace(problem, max_abs=fc.max_abs, switch=switch), problem


def _guess(c) -> Guess:
    return Guess(c.lam, c.u, c.mode, c.symmetry == "symmetric", c.s)


def _candidates(crit):
    """The first symmetric maximum and the first antisymmetric bifurcation under positive load."""
    lim = next((c for c in crit if c.kind == "max" and c.symmetry == "symmetric" and c.lam > 0), None)
    bif = next((c for c in crit if c.kind == "bifurcation" and c.symmetry == "antisymmetric" and c.lam > 0), None)
    return lim, bif


def _snap_back(path, crit, first, out: dict[str, Guess], what: str) -> None:
    """The open stable state and the trigger (snap-back) point after the opening `first`, into
    `out`; AnalysisError if the path has no open state (not bistable)."""
    opens = [e for e in path.zero_load if e.index == 0 and e.control < first.control]
    if not opens:
        raise AnalysisError(f"warm start: the design is not bistable (no open stable state on the {what} path)")
    open_state = opens[0]
    out["open"] = Guess(0.0, open_state.u, None, None, first.s)
    back = [c for c in crit if c.s > first.s and c.lam < 0 and c.control > open_state.control]
    bifs = [c for c in back if c.kind == "bifurcation" and c.symmetry == "antisymmetric"]
    mins = [c for c in back if c.kind == "min" and c.symmetry == "symmetric"]
    if bifs:
        out["trigger"] = _guess(bifs[-1])
    elif mins:
        out["trigger"] = _guess(mins[-1])


def _openings(crit, out: dict[str, Guess]):
    """The opening candidates into `out`; the first of them on the path, or None."""
    lim, bif = _candidates(crit)
    if lim is not None:
        out["open_limit"] = _guess(lim)
    if bif is not None:
        out["open_bif"] = _guess(bif)
    return min((c for c in (lim, bif) if c is not None), key=lambda c: c.s, default=None)


def point_guesses(spec: GripperSpec, elements: int, lay: ArchLayout | None = None,
                  lobe: bool = False) -> dict[str, Guess]:
    """Critical points of the palm-centre path: `open_limit`, `open_bif` (either may be missing),
    `trigger` and `open` (the open stable state), or AnalysisError if the design is not bistable;
    given the casadi layout, also `linear` (the state under 1 N at the apex, linear response) and,
    with `lobe`, the energy barrier's states on the followed path (`barrier.lobe_states`; each
    Guess's `symmetric_mode` there says whether the state itself is mirror-symmetric)."""
    res, problem = _traced(spec, elements, "point", TRAVEL, switch=lobe)
    path = res.primary
    out: dict[str, Guess] = {}
    crit = list(path.critical)
    first = _openings(crit, out)
    if first is None:
        raise AnalysisError("warm start: the palm-centre path has no opening (no maximum, no bifurcation)")
    _snap_back(path, crit, first, out, "palm-centre")
    if lay is not None:
        out["linear"] = Guess(1.0, linear_state(lay, palm_vector(spec)), None, None, 0.0)
    if lobe:
        out |= _lobe(problem, res.followed, out, lay)
    return out


def _lobe(problem, followed, point: dict[str, Guess], lay: ArchLayout) -> dict[str, Guess]:
    """The energy barrier's warm start (`barrier.lobe_states`) from the followed path: the trigger
    point counts as where a lobe on the branch rejoins the symmetric path if the followed path
    switched there."""
    trigger = None
    if "trigger" in point:
        d_tr = point["trigger"].travel(lay.control)
        back = any(c.switched and abs(-c.control - d_tr) <= REJOIN * max(d_tr, 1.0) for c in followed.critical)
        trigger = (point["trigger"], back)
    opening = point[opening_role(point)]
    states = lobe_states(problem, followed, point["open"], trigger, lay, abs(opening.lam))
    return {k: Guess(lam, u, None, sym, opening.s) for k, (lam, u, sym) in states.items()}


def pressure_guesses(spec: GripperSpec, elements: int, closing: bool = False) -> dict[str, Guess]:
    """The pressure path's opening candidates `open_limit`, `open_bif` (kPa); with `closing`, the
    path traced on to the open state, and its `trigger` (the closing pressure's point, the vacuum
    that snaps the open palm back) and `open` (AnalysisError if it has no open state)."""
    path = _traced(spec, elements, "pressure", TRAVEL if closing else PRESSURE_TRAVEL)[0].primary
    crit = list(path.critical)
    out: dict[str, Guess] = {}
    first = _openings(crit, out)
    if first is None:
        raise AnalysisError("warm start: the pressure path has no opening within half the dome's rise")
    if closing:
        _snap_back(path, crit, first, out, "pressure")
    return out


def opening_role(guesses: dict[str, Guess]) -> str:
    """Which opening candidate the path meets first."""
    return min((k for k in ("open_limit", "open_bif") if k in guesses), key=lambda k: guesses[k].s)


def apex_stiffness(point: dict[str, Guess], control: int) -> float:
    """The palm centre's initial stiffness, N/mm, from the `linear` state (1 N at the apex)."""
    return 1.0 / point["linear"].travel(control)


def rim_rotation(point: dict[str, Guess], lay: ArchLayout) -> float:
    """The open state's rim rotation (the fingers' swing), rad, positive."""
    return abs(float(point["open"].u[lay.rim_rotations[0]]))


def grasp_guesses(spec: GripperSpec, point: dict[str, Guess], lay: ArchLayout, objects) -> dict[str, GraspLin]:
    """Each named scene object closed on with the finger drive of these points (the same drive the
    SAND model writes in casadi: `grasp_model`)."""
    drive = finger_drive(spec, point, lay)
    return {o: linearise(spec, o, drive) for o in sorted(objects)}


def finger_drive(spec: GripperSpec, point: dict[str, Guess], lay: ArchLayout):
    """The grasp's FingerDrive of these palm-centre points (`palm_drive.drive_of`, the formulas the
    SAND model writes in casadi)."""
    return drive_of(spec, apex_stiffness(point, lay.control), point["open"].travel(lay.control),
                       rim_rotation(point, lay), point[opening_role(point)].lam)


def warm_start(spec: GripperSpec, lay: ArchLayout, paths: dict[str, set[str]], objects) -> dict:
    """The warm start of a design: the paths' points a run needs (`paths`: path -> roles) and the
    grasp of each scene object in `objects` under "grasp". AnalysisError if a point is missing."""
    out: dict = {}
    if "point" in paths:
        out["point"] = point_guesses(spec, lay.elements, lay if {"linear", "barrier"} & paths["point"] else None,
                                     lobe="barrier" in paths["point"])
        missing = paths["point"] - {"opening", "barrier"} - set(out["point"])
        if missing:
            raise AnalysisError(f"the palm-centre path has no {sorted(missing)[0]} point")
    if "pressure" in paths:
        out["pressure"] = pressure_guesses(spec, lay.elements, closing="trigger" in paths["pressure"])
        missing = paths["pressure"] - {"opening"} - set(out["pressure"])
        if missing:
            raise AnalysisError(f"the pressure path has no {sorted(missing)[0]} point")
    if objects:
        out["grasp"] = grasp_guesses(spec, out["point"], lay, objects)
    return out


def guess_metrics(guesses: dict, lay: ArchLayout) -> dict[str, float]:
    """The metrics the critical points of a warm start give (same reading as the SAND model), and
    the targeted scene objects' metrics (`<metric>.<object>`) of its grasps."""
    out = {}
    control = lay.control
    point, press = guesses.get("point"), guesses.get("pressure")
    if point:
        opening = point[opening_role(point)].lam
        out["opening_force_N"] = opening
        if "trigger" in point:
            out["trigger_force_N"] = -point["trigger"].lam
            out["bistability_margin"] = -point["trigger"].lam / opening
        if "open" in point:
            out["open_stroke_mm"] = point["open"].travel(control)
            out["finger_opening_deg"] = math.degrees(rim_rotation(point, lay))
        if UNSTABLE in point:
            d_tr = point["trigger"].travel(control) if "trigger" in point else None
            out["energy_barrier_mJ"] = energy(point[UNSTABLE].travel(control), d_tr, out["open_stroke_mm"],
                                              {p: [point[k].lam for k in ks] for p, ks in pieces(point).items()})
    if press:
        out["opening_pressure_kPa"] = press[opening_role(press)].lam
        if "trigger" in press:
            out["closing_pressure_kPa"] = press["trigger"].lam
    for obj, lin in guesses.get("grasp", {}).items():
        for metric in HOLD_METRICS:
            for key in (f"{metric}.{obj}", f"{metric}.{obj}{ELASTIC}"):
                out[key] = grasp_value(key, lin)
    return out
