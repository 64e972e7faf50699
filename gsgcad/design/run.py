"""Optimisation run files (DESIGN.md §6): a base spec, design variables, targets, one objective,
manufacturability limits and a robustness box, validated like specs.

Every refusal is one `InputError` line `"<run file>: <field.path>: <reason>"`. Variables are dotted
paths to existing continuous (float) fields of the base spec, with bounds inside that field's own
valid range; targets bound known metrics (a scene object's metric as `metric.object_name`, for an
object of the base spec's scene), every one of DESIGN.md §2 but those of NOT_TARGETS, which are
refused with their reason; the objective minimises or maximises such a metric or a variable.
Lengths mm, forces N, pressures kPa. Beyond DESIGN.md §6's keys:

```yaml
limits: {min_wall: 0.6, max_diameter: 60}     # mm: thinnest wall variable, largest palm
solver: {elements: 32, verify_tolerance: 0.005, gp_samples: 0}
        # the local solve's arch elements, the verification's relative tolerance, and the size
        # of the sample that fits the GP start (0: start from the base design)
verify: {level: arch}
        # the level the optimum is verified at: shell (the default: its model-form error 0.036
        # against the reference, the arch's 0.94; the level `gsgcad analyze` answers at the
        # templates' tolerance), the solve staying at the arch with its metrics corrected to the
        # shell's (space mapping), or arch (the solve's own model)
```
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from annotated_types import Ge, Gt, Le, Lt
from pydantic import BaseModel, ConfigDict, Field, model_validator

from gsgcad.errors import InputError
from gsgcad.spec import GripperSpec, _rule, load_spec, parse_yaml, read_text, spec_from_dict, spec_to_dict, validate_mapping

# metrics a palm analysis reports (DESIGN.md §2) and a scene object's; every one is a target the
# optimiser's casadi model expresses except those below, each with why it cannot be (one line, exit 2)
PALM_METRICS = ("opening_force_N", "trigger_force_N", "bistable", "bistability_margin", "energy_barrier_mJ",
                "open_stroke_mm", "opening_pressure_kPa", "closing_pressure_kPa", "finger_opening_deg")
OBJECT_METRICS = ("holding_force_N", "safety_factor", "grasp_mode")
NOT_TARGETS = {
    "bistable": "a yes/no verdict, not a number to bound: bistability_margin {min: > 0} asks for a bistable design",
    "grasp_mode": "a category (pinch, envelop, cage), not a number to bound",
}
# thickness fields that the manufacturability limit `min_wall` applies to
WALLS = ("palm.wall_thickness", "palm.rim_thickness", "joint.thickness", "fingers.root_thickness",
         "fingers.tip_thickness")

Finite = Annotated[float, Field(allow_inf_nan=False)]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=False)


class Bound(_Model):
    """A target's bounds on a metric (either may be absent, not both)."""

    min: Finite | None = None
    max: Finite | None = None

    @model_validator(mode="after")
    def _some(self) -> Bound:
        if self.min is None and self.max is None:
            raise _rule("min", "a target needs min, max or both")
        if self.min is not None and self.max is not None and self.min > self.max:
            raise _rule("max", f"must be >= min ({self.min:g})")
        return self


class Objective(_Model):
    minimize: str | None = None
    maximize: str | None = None

    @model_validator(mode="after")
    def _one(self) -> Objective:
        if (self.minimize is None) == (self.maximize is None):
            raise _rule("minimize", "give exactly one of minimize or maximize")
        return self

    @property
    def name(self) -> str:
        return self.minimize if self.minimize is not None else self.maximize

    @property
    def sign(self) -> float:
        """+1 to minimise the named quantity, −1 to maximise it."""
        return 1.0 if self.minimize is not None else -1.0


class Limits(_Model):
    """Manufacturability: thinnest castable wall and largest palm (mm). Moldability is the spec's
    own rules, which the optimum must pass (the palm's are constraints of the solve)."""

    min_wall: Annotated[float, Field(gt=0, le=20, allow_inf_nan=False)] = 0.6
    max_diameter: Annotated[float, Field(gt=0, le=300, allow_inf_nan=False)] | None = None


class Solver(_Model):
    """The local solve's arch resolution and the verification's tolerance (relative error)."""

    elements: Annotated[int, Field(ge=8, le=64, multiple_of=2)] = 32
    verify_tolerance: Annotated[float, Field(ge=1e-3, le=0.05, allow_inf_nan=False)] = 0.005
    gp_samples: Annotated[int, Field(ge=0, le=64)] = 0


class Verify(_Model):
    """The model level the optimum is verified at (its targets must hold there)."""

    level: Literal["arch", "shell"] = "shell"


class RunModel(_Model):
    base: str
    variables: dict[str, tuple[Finite, Finite]]
    targets: dict[str, Bound] = {}
    objective: Objective | None = None
    limits: Limits = Limits()
    robust: dict[str, Annotated[float, Field(ge=0, allow_inf_nan=False)]] = {}
    solver: Solver = Solver()
    verify: Verify = Verify()

    @model_validator(mode="after")
    def _shape(self) -> RunModel:
        if not self.variables:
            raise _rule("variables", "at least one design variable is needed")
        for path, (lo, hi) in self.variables.items():
            if not lo < hi:
                raise _rule(f"variables.{path}", f"lower bound {lo:g} must be below upper bound {hi:g}")
        if not self.targets and self.objective is None:
            raise _rule("targets", "a run needs targets, an objective or both")
        return self


@dataclass(frozen=True)
class Run:
    """A validated run: the base spec and the run's settings (paths as given, bounds in mm)."""

    source: str
    base: GripperSpec
    model: RunModel

    @property
    def variables(self) -> dict[str, tuple[float, float]]:
        return dict(self.model.variables)

    @property
    def targets(self) -> dict[str, Bound]:
        return dict(self.model.targets)

    def box(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds (mm) of the variables, in their order, a wall's lower one raised to
        `limits.min_wall`: a design thinner than that is not one the run may return or start from."""
        lo = [max(a, self.model.limits.min_wall) if p in WALLS else a for p, (a, _) in self.model.variables.items()]
        return np.array(lo, float), np.array([b for _, b in self.model.variables.values()], float)


def _field_range(path: str) -> tuple[float, float, bool, bool] | str:
    """(low, high, low open, high open) of a spec field from its declared constraints, or why the
    path is not a continuous field."""
    model, parts = GripperSpec, path.split(".")
    for i, part in enumerate(parts):
        fields = getattr(model, "model_fields", None)
        if fields is None or part not in fields:
            return "no such spec field"
        info = fields[part]
        if i < len(parts) - 1:
            model = info.annotation
            continue
        lo, hi, lo_open, hi_open = -math.inf, math.inf, True, True
        for m in info.metadata:
            if isinstance(m, Gt):
                lo, lo_open = m.gt, True
            elif isinstance(m, Ge):
                lo, lo_open = m.ge, False
            elif isinstance(m, Lt):
                hi, hi_open = m.lt, True
            elif isinstance(m, Le):
                hi, hi_open = m.le, False
        return lo, hi, lo_open, hi_open
    return "no such spec field"


def _check_variable(base: dict, path: str, lo: float, hi: float) -> str | None:
    value = base
    for part in path.split("."):
        if not isinstance(value, dict) or part not in value:
            return "no such spec field"
        value = value[part]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return "not a numeric spec field"
    if isinstance(value, int) and not isinstance(value, float):
        return "an integer field (a count): only continuous dimensions can be design variables"
    rng = _field_range(path)
    if isinstance(rng, str):
        return rng
    flo, fhi, lo_open, hi_open = rng
    if lo < flo or (lo_open and lo == flo) or hi > fhi or (hi_open and hi == fhi):
        left, right = ("(" if lo_open else "["), (")" if hi_open else "]")
        return f"bounds [{lo:g}, {hi:g}] leave the field's valid range {left}{flo:g}, {fhi:g}{right}"
    return None


def _check_target(name: str, objects: set[str], role: str = "a target") -> str | None:
    metric, _, obj = name.partition(".")
    if metric in OBJECT_METRICS:
        if not obj:
            return f"{metric} is a scene object's metric: name it as {metric}.<object>"
        if obj not in objects:
            return f"no object {obj!r} in the base spec's scene (objects: {', '.join(sorted(objects)) or 'none'})"
    elif metric not in PALM_METRICS or obj:
        return f"unknown metric (known: {', '.join(PALM_METRICS + OBJECT_METRICS)})"
    if metric in NOT_TARGETS:
        return f"cannot be {role}: {NOT_TARGETS[metric]}"
    return None


def _semantics(m: RunModel, base: GripperSpec) -> tuple[str, str] | None:
    """First (field, reason) of the run that does not fit its base spec, or None."""
    data = spec_to_dict(base)
    for path, (lo, hi) in m.variables.items():
        why = _check_variable(data, path, lo, hi)
        if why:
            return f"variables.{path}", why
        if path in WALLS and hi < m.limits.min_wall:
            return f"variables.{path}", f"upper bound {hi:g} mm is below limits.min_wall ({m.limits.min_wall:g} mm)"
    if m.limits.max_diameter is not None and "palm.outer_diameter" not in m.variables \
            and base.palm.outer_diameter > m.limits.max_diameter:
        return "limits.max_diameter", (f"the base palm ({base.palm.outer_diameter:g} mm) is larger and "
                                       f"palm.outer_diameter is not a variable")
    objects = {o.name for o in base.scene.objects}
    for name in m.targets:
        why = _check_target(name, objects)
        if why:
            return f"targets.{name}", why
    if m.objective is not None:
        key = "minimize" if m.objective.minimize is not None else "maximize"
        name = m.objective.name
        if name not in m.variables:
            why = _check_target(name, objects, "an objective")
            if why:
                return f"objective.{key}", why + (" or a variable path" if why.startswith("unknown") else "")
    for path, tol in m.robust.items():
        if path == "E_rel":
            if tol >= 0.5:
                return "robust.E_rel", "must be below 0.5 (a modulus spread of half or more is not a tolerance)"
            continue
        if path not in m.variables:
            return f"robust.{path}", "only design variables (and E_rel) can have a tolerance"
        lo, hi = m.variables[path]
        if 2 * tol >= hi - lo:
            return f"robust.{path}", f"the tolerance box (±{tol:g} mm) is as wide as the variable's range"
    return None


def run_from_dict(data: object, source: str = "run", root: Path | None = None) -> Run:
    """Validate a run mapping; `base` is read relative to `root` (the run file's folder)."""
    m = validate_mapping(RunModel, data, source, "base, variables, targets, ...")
    base_path = Path(m.base) if root is None else root / m.base
    if not base_path.is_file():
        raise InputError(f"{source}: base: no such spec file {m.base!r}")
    try:
        base = load_spec(base_path)
    except InputError as e:
        raise InputError(f"{source}: base: {e}") from None
    bad = _semantics(m, base)
    if bad:
        raise InputError(f"{source}: {bad[0]}: {bad[1]}")
    return Run(source=source, base=base, model=m)


def load_run(path: str | Path) -> Run:
    """Read and validate a run file. Raises InputError with one line naming the field."""
    p = Path(path)
    return run_from_dict(parse_yaml(read_text(p), str(path)), str(path), p.resolve().parent)


def spec_value(spec: GripperSpec, path: str) -> float:
    """The number at a dotted spec path."""
    v = spec
    for part in path.split("."):
        v = getattr(v, part)
    return float(v)


def apply(base: GripperSpec, values: dict[str, float], source: str = "optimum") -> GripperSpec:
    """The base spec with dotted-path values set (InputError if the result breaks a spec rule)."""
    data = spec_to_dict(base)
    for path, v in values.items():
        node = data
        *head, last = path.split(".")
        for part in head:
            node = node[part]
        node[last] = float(v)
    return spec_from_dict(data, source)
