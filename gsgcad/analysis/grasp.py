"""Grasp scene: will the gripper hold this object, how (grasp mode) and with what margin.

`grasp(spec, obj, drive)` closes the gripper on a scene object (`contact.close_on`: pure geometry),
then asks the force balance (`grasp_socp.max_load`) for the largest pull-out and sideways loads.
It does not run the palm mechanics: the palm model hands over a `FingerDrive`.

Finger moments (per finger, at its root, N·mm), the one place the palm enters:
- envelop, pinch: M = rim_stiffness·deflection + vacuum_moment·|vacuum| — the palm's closed-state
  stiffness against the deflection the object forces, plus the vacuum pulling the fingers shut;
- cage: the object must open every finger to its escape angle to get out, and past the palm's snap
  moment the palm everts and opens them all, so M = max(rim_stiffness·deflection,
  min(rim_stiffness·escape angle, snap moment)) + vacuum_moment·|vacuum|, with snap moment =
  escape_force·escape_lever / finger count (virtual work: the palm-centre force over its travel
  equals the finger moments over their swing).
Assumptions a user can change (and where):
- friction: the scene object's `friction` (Coulomb) at every finger contact; palm contacts push but
  take no friction (grasp_socp.py says why);
- contact positions: contact.py — where the object sits (placement and trigger), fingers as rigid
  levers about the rim bearing on the middle `BEARING` of their width, the cage rule, and the pinch
  rule (`TIP_FRACTION`); a contact whose normal force would not open its finger is limited as if its
  lever arm were `grasp_socp.ARM_FLOOR`;
- the finger opening (`FingerDrive.opening_deg`, default 60°, which on the paper template admits
  spheres up to about twice its diameter; the paper held 54 mm, 174 %).
Holding force includes the object's weight: the largest axial load, pulling away from the palm, that
the grasp balances (a pull-out on top of the weight is holding − weight). Sideways: the smallest,
over directions towards and between the fingers, of the largest horizontal load held together with
the weight.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gsgcad.analysis.contact import TIP_FRACTION, Closure, Contact, close_on, settle
from gsgcad.analysis.grasp_socp import max_load
from gsgcad.analysis.shapes import solid
from gsgcad.spec import GripperSpec, SceneObject

G = 9.81  # m/s², weight = mass_g / 1000 · G newtons
# What the holding and sideways forces are good to: no reference level measures this model, so no
# error is claimed (the palm's own errors are in the palm's `model`; the paper template against the
# paper's measurements: README)
NO_ESTIMATE = ("no error estimated: no reference level measures the grasp model (rigid fingers on the palm's "
               "drive, contact forces in friction cones)")


def grasp_model(palm_level: str, palm_resolution: int) -> dict:
    """The `model` record of a grasp answer: what made it and that its error is not estimated."""
    return {"level": "grasp", "solver": "SOCP (cvxpy, Clarabel)", "palm_level": palm_level,
            "palm_resolution": palm_resolution, "estimated_rel_error": None, "error_note": NO_ESTIMATE}


@dataclass(frozen=True)
class FingerDrive:
    """What the palm model gives the grasp, per finger.

    rim_stiffness: N·mm/rad, moment at a finger's root per radian of opening from the closed state
        (the palm's closed-state stiffness through the rim).
    vacuum_moment: N·mm per kPa of vacuum, the closing moment the vacuum adds at each root
        (chamber volume swept per radian of finger swing × 0.001 MPa/kPa / finger count).
    escape_force: N, the palm's opening force F_open: pushing the palm centre this hard snaps it open.
    escape_lever: mm/rad, palm-centre travel per radian of finger swing on that path (open stroke over
        finger opening is a fair estimate).
    opening_deg: deg, finger swing of the open stable state (the palm model's finger_opening_deg).
    """

    rim_stiffness: float
    vacuum_moment: float
    escape_force: float
    escape_lever: float
    opening_deg: float = 60.0

    def __post_init__(self):
        for name in ("rim_stiffness", "vacuum_moment", "escape_force", "escape_lever"):
            if not getattr(self, name) >= 0:   # also refuses NaN
                raise ValueError(f"FingerDrive.{name} must be >= 0 (got {getattr(self, name)})")
        if not 0 < self.opening_deg <= 180:
            raise ValueError(f"FingerDrive.opening_deg must be in (0, 180] (got {self.opening_deg})")


@dataclass(frozen=True)
class GraspResult:
    """One scene object's grasp. Forces N, angles deg; `reason` says why it is not graspable."""

    name: str
    grasp_mode: str | None
    holding_force_N: float
    sideways_force_N: float
    safety_factor: float
    feasible: bool
    weight_N: float
    deflection_deg: tuple[float, ...]
    contacts: tuple[Contact, ...]
    reason: str | None

    def summary(self) -> dict:
        """The entry of `gsgcad analyze --json` → objects."""
        return {"name": self.name, "grasp_mode": self.grasp_mode, "holding_force_N": self.holding_force_N,
                "sideways_force_N": self.sideways_force_N, "safety_factor": self.safety_factor,
                "feasible": self.feasible, "reason": self.reason}


def finger_moments(spec: GripperSpec, closure: Closure, drive: FingerDrive, vacuum_kPa: float) -> dict[int, float]:
    """Each finger's root moment limit, N·mm (module docstring)."""
    vac = drive.vacuum_moment * -vacuum_kPa
    snap = drive.escape_force * drive.escape_lever / spec.fingers.count
    k = drive.rim_stiffness
    if closure.caged:
        return {i: max(k * d, min(k * e, snap)) + vac for i, (d, e) in enumerate(zip(closure.deflection, closure.escape))}
    return {i: k * d + vac for i, d in enumerate(closure.deflection)}


def _mode(spec: GripperSpec, closure: Closure) -> str | None:
    on_fingers = [c for c in closure.contacts if c.body >= 0]
    if closure.caged:
        return "cage"
    if not on_fingers:
        return None
    tip = (1 - TIP_FRACTION) * spec.fingers.length
    return "pinch" if all(c.s >= tip for c in on_fingers) else "envelop"


def grasp(spec: GripperSpec, obj: SceneObject, drive: FingerDrive, vacuum_kPa: float | None = None) -> GraspResult:
    """Close on `obj` with the palm's `drive` at `vacuum_kPa` (<= 0; default: the scene's)."""
    vacuum = spec.scene.vacuum_kPa if vacuum_kPa is None else vacuum_kPa
    if vacuum > 0:
        raise ValueError(f"vacuum_kPa must be <= 0 (got {vacuum})")
    weight = obj.mass_g / 1000 * G
    closure = close_on(spec, solid(spec, obj), math.radians(drive.opening_deg))
    mode = None if closure.refused else _mode(spec, closure)
    reason = closure.refused or (None if mode else "no finger reaches it and the closed fingers do not cage it")
    if mode is None:
        return GraspResult(obj.name, None, 0.0, 0.0, 0.0, False, weight, (), (), reason)
    limits = finger_moments(spec, closure, drive, vacuum)
    centre = np.array(closure.solid.centre)
    down = np.array([0.0, 0.0, -1.0])
    hold = max_load(closure.contacts, limits, obj.friction, down, np.zeros(3), centre)
    n = spec.fingers.count
    sideways = min(_sideways(spec, closure, limits, obj.friction, np.array([math.cos(a), math.sin(a), 0.0]),
                             weight * down, centre) for a in np.arange(2 * n) * math.pi / n)
    safety = hold / weight
    ok = safety >= spec.scene.min_safety_factor
    return GraspResult(obj.name, mode, hold, sideways, safety, ok, weight,
                       tuple(math.degrees(d) for d in closure.deflection), closure.contacts,
                       None if ok else f"safety factor {safety:.2f} below {spec.scene.min_safety_factor:g}")


def _sideways(spec: GripperSpec, closure: Closure, limits: dict[int, float], friction: float,
              d: np.ndarray, weight: np.ndarray, centre: np.ndarray) -> float:
    """Largest load along horizontal d held with the weight. A caged object bears its weight on the
    fingers below it and, pushed, also on those it would move into from its grasp pose (settle)."""
    contacts = closure.contacts + (settle(spec, closure, d) if closure.caged else ())
    return max_load(contacts, limits, friction, d, weight, centre)


def grasp_scene(spec: GripperSpec, drive: FingerDrive, vacuum_kPa: float | None = None) -> list[GraspResult]:
    """Every scene object's grasp, in scene order."""
    return [grasp(spec, o, drive, vacuum_kPa) for o in spec.scene.objects]


def grasp_table(results: list[GraspResult]) -> str:
    """A human-readable table of grasp results, one row per object."""
    head = f"{'object':<16} {'mode':<8} {'holding N':>9} {'sideways N':>10} {'weight N':>8} {'safety':>7}  ok  note"
    rows = [f"grasp: {NO_ESTIMATE}", head, "-" * len(head)]
    for r in results:
        rows.append(f"{r.name:<16} {r.grasp_mode or '-':<8} {r.holding_force_N:>9.2f} {r.sideways_force_N:>10.2f} "
                    f"{r.weight_N:>8.3f} {r.safety_factor:>7.2f}  {'yes' if r.feasible else 'no ':<3} {r.reason or ''}")
    return "\n".join(rows)
