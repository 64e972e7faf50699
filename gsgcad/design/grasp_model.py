"""Holding-force targets in the local solve: the grasp's dependence on the palm, in closed form.

The grasp (`analysis.grasp`) is geometry (`contact.close_on`: where the object sits, which finger
touches it where, how far each finger is deflected) followed by a force balance (`grasp_socp`, an
SOCP) whose only inputs from the palm are the finger moment limits M_i (N·mm). Two facts make the
palm → holding-force map a closed form once the closure (contacts, deflections, grasp mode) is fixed:

1. The SOCP's value is positively homogeneous of degree 1 in the limits when its fixed load is zero
   (holding: pull-out along the axis, no other load): scaling every N, T and s by t maps a feasible
   point for limits M to one for t·M. It is also monotone in each M_i (a larger limit admits more).
   So with M_min the binding (smallest) limit, s(M) = C · M_min along any ray, and for a closure in
   which every finger has the same limit (an object centred on the axis with the fingers' symmetry:
   a sphere, a cylinder caged by all) exactly s(M) = C · M for every drive. C = s(M₀)/M₀,min is
   read from ONE solve of the real SOCP at the linearisation design (no finite differences). For an
   asymmetric closure C · M_min is exact at the linearisation design and a lower bound beyond it.
2. The limits are the drive's closed form (`grasp.finger_moments`, `palm_drive.drive_terms`):
   M = k d + v |p| (pinch, envelop) or max(k d, min(k e, snap)) + v |p| (cage), with the finger's
   deflection d and escape angle e from the closure (rad), the vacuum p (kPa) and
       lever = stroke / θ,  k = k_apex lever² / n,  v = 0.001 V_swept / θ / n,  snap = F_open lever / n,
   where θ is the open state's rim rotation, stroke its palm-centre travel, F_open the opening force
   and k_apex the palm centre's initial stiffness: every one a quantity of the SAND model's states,
   so casadi differentiates the holding force exactly through the equilibrium and critical-point
   conditions. The cage's max/min is fixed to its active branch at the linearisation design.

The closure geometry (C, d, e) is a discrete scan (contacts chosen among surface samples, angles
bisected), not a differentiable function of the dimensions, yet the holding force depends on it
strongly (on the paper template, C falls by 40 % as the dome deepens by 0.5 mm: the caged sphere
sits higher). So within a trust-region step it is a linear model in the design variables fitted by
least squares to closures at a seeded Latin hypercube of designs around the step's start and
anchored there (`fit`: the issue's "fit plus verified trust-region correction", for the geometry
alone; the palm's part is casadi's exact derivative), its branch fixed. Every step's design is
closed on again with the real `close_on` and the real SOCP, so a step counts only with its true
holding force, and the verification runs the analysis's own grasp. The apex stiffness here is the tangent at
the closed state; the analysis takes the secant over the path's first step, and the verification's
bias (output space mapping) absorbs that and the resolution difference. Forces N, moments N·mm,
angles rad, lengths mm, pressures kPa.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.stats import qmc

from gsgcad.analysis.contact import close_on
from gsgcad.analysis.grasp import G, FingerDrive, finger_moments
from gsgcad.analysis.grasp_socp import max_load
from gsgcad.analysis.shapes import solid
from gsgcad.errors import InputError
from gsgcad.spec import GripperSpec

# scene-object metrics the optimiser can bound: holding force (N) and its ratio to the weight
HOLD_METRICS = ("holding_force_N", "safety_factor")
ELASTIC = "@elastic"  # suffix of a metric's part that scales with the modulus (solve-internal keys)
BRANCHES = ("deflection", "escape", "snap")  # which term of the cage's max/min gives the moment


@dataclass(frozen=True)
class GraspLin:
    """One object's grasp closed at one design, frozen for a trust-region step.

    value: holding force, N (the real SOCP with the model's drive); per_moment: C, N of holding per
    N·mm of the binding finger's limit; deflection, escape: that finger's angles, rad; branch: the
    active term of its moment (BRANCHES); weight: the object's weight, N; mode: grasp mode or None
    when the object cannot be grasped there (then value and per_moment are 0)."""

    value: float
    per_moment: float
    deflection: float
    escape: float
    branch: str
    weight: float
    mode: str | None
    at: tuple[float, ...] = ()                 # the design (mm) the closure was made at ...
    slope: tuple[tuple[float, ...], ...] = ()  # ... and the fitted d(C, d, e)/dx there (per mm)
    min_opening: float = 0.0                   # rad: the fingers' smallest opening that admits it
    elastic: float = 0.0                       # the modulus-proportional fraction of the binding moment

    def params(self, nv: int) -> list[float]:
        """The NLP parameters of this grasp (`n_params(nv)` numbers): C, d, e, one weight per branch,
        the design it was closed at, the fitted slopes of C, d, e (zero without a fit) and the
        smallest admitting opening (rad)."""
        at = list(self.at) if self.at else [0.0] * nv
        slope = [v for row in self.slope for v in row] if self.slope else [0.0] * (3 * nv)
        return [self.per_moment, self.deflection, self.escape] + [1.0 if b == self.branch else 0.0 for b in BRANCHES] \
            + at + slope + [self.min_opening]


def n_params(nv: int) -> int:
    return 4 + len(BRANCHES) + 4 * nv


def split(name: str) -> tuple[str, str]:
    """('holding_force_N', 'sphere_30') from 'holding_force_N.sphere_30'."""
    metric, _, obj = name.partition(".")
    return metric, obj


def holding(params, k, v, snap, vacuum_kPa: float, x=None, e_factor=1.0):
    """C · M of the binding finger (N), M from the closure `params` (GraspLin.params, its C, d, e
    moved linearly from the design it was closed at to design x, mm) and the drive terms; e_factor
    scales the elastic terms (k and snap scale with the modulus, v does not)."""
    C, d, e, wd, we, ws = (params[i] for i in range(6))
    if x is not None:
        nv = len(x)
        dx = [x[i] - params[6 + i] for i in range(nv)]
        C, d, e = (q + sum(params[6 + nv * (1 + j) + i] * dx[i] for i in range(nv)) for j, q in enumerate((C, d, e)))
    return C * (e_factor * (wd * k * d + we * k * e + ws * snap) + v * abs(vacuum_kPa))


def linearise(spec: GripperSpec, obj_name: str, drive: FingerDrive) -> GraspLin:
    """Close the gripper on the scene object with `drive` and solve the real force balance once:
    the holding force and the frozen closure of the closed form (module docstring). An object the
    drive's opening does not admit holds 0 N (`value`); its closure is then the one at the smallest
    admitting opening (`min_opening`, set), so the model keeps a slope towards admitting it."""
    obj = next(o for o in spec.scene.objects if o.name == obj_name)
    weight = obj.mass_g / 1000 * G
    closure = close_on(spec, solid(spec, obj), math.radians(drive.opening_deg))
    admitted = closure.refused is None
    border = 0.0
    if not admitted:
        # too narrow an opening: the holding force is zero here, but the closure a wider opening
        # admits (the same contacts: the fingers swing in until they touch) is the model the solve
        # needs to see its way back, with the opening bounded below by where that begins
        border = min_opening(spec, obj_name, math.radians(drive.opening_deg))
        closure = close_on(spec, solid(spec, obj), border)
    if closure.refused or not (closure.caged or any(c.body >= 0 for c in closure.contacts)):
        return GraspLin(0.0, 0.0, 0.0, 0.0, "deflection", weight, None)
    vac = spec.scene.vacuum_kPa
    limits = finger_moments(spec, closure, drive, vac)
    i = min(limits, key=lambda j: (limits[j], j))
    hold = max_load(closure.contacts, limits, obj.friction, np.array([0.0, 0.0, -1.0]), np.zeros(3),
                    np.array(closure.solid.centre))
    k, d, e = drive.rim_stiffness, closure.deflection[i], closure.escape[i]
    snap = drive.escape_force * drive.escape_lever / spec.fingers.count
    branch = "deflection"
    if closure.caged and k * d < min(k * e, snap):
        branch = "escape" if k * e <= snap else "snap"
    mode = "cage" if closure.caged else "grasp"
    moment = {"deflection": k * d, "escape": k * e, "snap": snap}[branch]
    return GraspLin(hold if admitted else 0.0, hold / limits[i] if limits[i] > 0 else 0.0, d, e, branch, weight, mode,
                    min_opening=border, elastic=moment / limits[i] if limits[i] > 0 else 0.0)


FIT_SPAN = 0.25  # half-width of the closure fit's sample box, a fraction of each variable's range: the
#                 solve's trust region (optimize.TRUST), where the fitted model is used
FIT_SEED = 0     # its Latin hypercube is the same every run


def fit(spec_at, names: list[str], x: np.ndarray, lo: np.ndarray, hi: np.ndarray, obj_name: str,
        lin: GraspLin, drive: FingerDrive) -> GraspLin:
    """`lin` (closed at design x, mm) with the slopes of C, d, e over the design variables: least
    squares through x on closures at len(names) + 2 Latin-hypercube designs of the box x ± FIT_SPAN ×
    range (within the bounds), with x's finger drive (the closure is geometry; the drive only ranks
    the fingers). `spec_at(values)` makes the spec of a design. A sample that cannot be closed on is
    left out; without enough, the slopes are zero (the closure frozen)."""
    nv = len(names)
    span = FIT_SPAN * (hi - lo)
    centre = np.clip(x, lo, hi)   # a start may lie below a bound the limits raise (min_wall)
    a, b = np.maximum(centre - span, lo), np.minimum(centre + span, hi)
    pts = qmc.scale(qmc.LatinHypercube(nv, seed=FIT_SEED).random(nv + 2), a, b)
    rows, vals = [], []
    q0 = np.array([lin.per_moment, lin.deflection, lin.escape])
    for p in pts:
        try:
            s = spec_at(dict(zip(names, map(float, p))))
        except InputError:
            continue  # a sample that breaks a spec rule is left out
        g = linearise(s, obj_name, drive)
        if g.mode != lin.mode:
            continue  # another grasp mode: not the same closed form
        rows.append(p - x)
        vals.append(np.array([g.per_moment, g.deflection, g.escape]) - q0)
    slope = np.zeros((3, nv))
    if len(rows) >= nv:
        slope = np.linalg.lstsq(np.array(rows), np.array(vals), rcond=None)[0].T
    border = lin.min_opening or min_opening(spec_at(dict(zip(names, map(float, x)))), obj_name,
                                            math.radians(drive.opening_deg))
    return replace(lin, at=tuple(map(float, x)), slope=tuple(tuple(map(float, r)) for r in slope), min_opening=border)


OPENING_BISECTIONS = 12  # the smallest admitting opening to 1/4096 of the bracket (0.01° here)
FAR_OPENING = 0.8        # an admitting opening below this fraction of the design's ends the search


def min_opening(spec: GripperSpec, obj_name: str, opening: float) -> float:
    """The smallest finger opening (rad) at which `close_on` admits the object: below it the open
    fingers' tips lie over it or stop it before it reaches the everted palm, and the holding force
    drops to zero (a cliff no smooth model sees, so the solve bounds the opening instead). Found by
    bisection between 0 and `opening` (or up to a right angle if `opening` does not admit it). Once
    an opening below FAR_OPENING × `opening` admits it, that one is returned: an upper bound of the
    border (so the bound is safe) far from the design, refined at a later step's start if the
    design comes near it; the search costs a closure per bisection."""
    obj = next(o for o in spec.scene.objects if o.name == obj_name)
    sol = solid(spec, obj)
    admits = lambda th: close_on(spec, sol, th).refused is None  # noqa: E731
    lo, hi = (0.0, opening) if admits(opening) else (opening, math.pi / 2)
    if not admits(hi):
        return hi
    for _ in range(OPENING_BISECTIONS):
        if hi < FAR_OPENING * opening:
            break
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if admits(mid) else (mid, hi)
    return hi


def value(name: str, lin: GraspLin) -> float:
    """The metric `name` (holding_force_N.<obj> in N, or safety_factor.<obj>) of a linearisation."""
    metric, _ = split(name.removesuffix(ELASTIC))
    h = lin.value * (lin.elastic if name.endswith(ELASTIC) else 1.0)
    return h if metric == "holding_force_N" else h / lin.weight
