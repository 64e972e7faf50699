"""The local solve: simultaneous analysis and design (SAND) of the arch with IPOPT (casadi).

Unknowns: the design variables (scaled to [0, 1] over their bounds) and, for every critical point
a metric is read at, its state v (symmetric half of the free dofs: u = S v), load factor λ and
critical mode w (in the symmetric basis S for a limit point, in the antisymmetric basis T for a
symmetry-breaking bifurcation). Constraints, with the design in them:
    Sᵀ r(S v, λ; x) = 0        equilibrium on the symmetric path
    Bᵀ K(S v, λ; x) B w = 0    the tangent is singular along the mode (B = S or T)
    w₀ · w = 1                 the mode's scale (w₀: the warm start's mode)
the open stable state's Sᵀ r(S v, 0; x) = 0, for a grasp's finger drive the closed state's linear
response Sᵀ (K(0; x) S v + F e_apex) = 0, the palm rules of the spec (so the optimum stays a
valid spec), and the order in which the path meets the opening candidates (so each metric stays
the point the verification will read). Metrics are then plain expressions: opening force = λ of
the opening point, trigger force = −λ of the trigger point, margin their ratio, open stroke the
open state's apex travel, finger opening its rim rotation, opening pressure the pressure path's
opening λ, and a scene object's holding force the closed form of `grasp_model` in the opening
force, the open state's stroke and rim rotation and the apex stiffness, with the grasp's closure
(contacts, deflections) as parameters frozen for the step. The energy barrier is a Gauss
quadrature of the load over the followed path's negative lobe (`barrier`): a zero-load unstable
state and nodes at prescribed travels between it, the trigger point and the open state, each an
equilibrium block (every free dof where the lobe lies on the symmetry-breaking branch, the
symmetric half on the symmetric path), its load λ an unknown. IPOPT receives exact first and
second derivatives of all of it from casadi (no finite differences).

Targets are elastic (ℓ1 exact penalty on normalised violations), so an infeasible run still ends at
the design that misses its targets least, which is what the report names. Each solve is confined
to a trust region around the current design (`optimize` moves it and re-traces the path between
solves), so the critical points followed stay the ones the path really meets. `robust` adds a copy of
the critical points for every corner of the dimensional tolerance box; E_rel needs none, as every
load factor of this linear-elastic model scales with the modulus (margin and stroke do not).
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from gsgcad.analysis.grasp import G
from gsgcad.analysis.palm_drive import drive_terms
from gsgcad.design.arch_casadi import PALM_FIELDS, ArchLayout, palm_vector, residual
from gsgcad.design.barrier import BRANCH, UNSTABLE, energy, is_lobe, node_travels, pieces
from gsgcad.design.grasp_model import ELASTIC, HOLD_METRICS, holding, n_params, split
from gsgcad.design.run import Run, spec_value
from gsgcad.design.warm import Guess, opening_role

OPEN_BIAS = "finger opening, rad"  # the bias key of the verified minus the solve's finger opening
SCALE = "scale"  # bias keys (name, SCALE), (name, ci, SCALE): a target's factor, verified / solve's
SLOPE = "slope"  # bias keys (name, SLOPE), (name, ci, SLOPE): that factor's gradient in the variables, 1/unit
OPEN_SCALE = 0.1  # rad: an opening shortfall of this much weighs as much as a target missed by its bound
STATES = ("open", "linear")  # blocks that are equilibria only (no load factor, no critical mode)
ORDER_ACTIVE = 1e-6  # mm: opening candidates this close have met (the path's first one may swap)

# metric -> (load path, roles it is read at); FORCE_LIKE scale with the modulus
METRIC_ROLES = {
    "opening_force_N": ("point", ("opening",)),
    "trigger_force_N": ("point", ("trigger", "open")),
    "bistability_margin": ("point", ("opening", "trigger", "open")),
    # quadrature over the followed path's negative lobe (`barrier`): its unstable state and nodes
    "energy_barrier_mJ": ("point", ("trigger", "open", "barrier")),
    "open_stroke_mm": ("point", ("open",)),
    "finger_opening_deg": ("point", ("open",)),
    "opening_pressure_kPa": ("pressure", ("opening",)),
    "closing_pressure_kPa": ("pressure", ("opening", "trigger", "open")),
    # a scene object's: the finger drive needs the opening force, the open state and the apex stiffness
    "holding_force_N": ("point", ("opening", "open", "linear")),
    "safety_factor": ("point", ("opening", "open", "linear")),
}
FORCE_LIKE = {"opening_force_N", "trigger_force_N", "opening_pressure_kPa", "closing_pressure_kPa",
              "energy_barrier_mJ"}
# a holding force's elastic part scales with the modulus and its vacuum part does not: the solve
# spreads that part only (`ELASTIC` keys), the GP start conservatively the whole
PENALTY = 100.0   # weight of a normalised target violation against the normalised objective
RULE_GAP = 1e-3   # mm kept between the optimum and a spec rule's limit (strict inequalities)
REGULARISE = 1e-6  # pulls variables no metric depends on to their start (a unique optimum)
MAX_ITER = 100     # IPOPT iterations of one solve: converged solves take 8-50 (one in 20 up to 115 on the
                   # examples); one that has not is a trust-region step the re-trace refuses anyway


@dataclass
class SolveResult:
    x: dict[str, float]
    metrics: dict[str, float]              # nominal design, nominal modulus (casadi model)
    corner_metrics: list[dict[str, float]]  # the nominal design's, then each corner's of the box
    violations: dict[str, float]           # target -> normalised shortfall left by the solve
    states: dict                           # (scenario, path, role) -> Guess at the optimum
    status: str
    iterations: list[dict] = field(default_factory=list)
    evaluations: dict = field(default_factory=dict)
    wall_time_s: float = 0.0
    step: float = 0.0      # largest design move, as a fraction of the variable's range
    radius: float = 1.0    # the trust region it was confined to (same units)


def needed(run: Run) -> dict[str, set[str]]:
    """Roles needed on each load path by the run's targets and objective."""
    out: dict[str, set[str]] = {}
    for n in _used(run):
        metric = split(n)[0]
        if metric in METRIC_ROLES:
            path, roles = METRIC_ROLES[metric]
            out.setdefault(path, set()).update(roles)
    return out


def _used(run: Run) -> list[str]:
    return list(run.targets) + ([run.model.objective.name] if run.model.objective else [])


def mapped(run: Run) -> list[str]:
    """The metrics a verification corrects: every target, and the objective if it is a metric (at
    another level than the arch's the optimum of the corrected objective is that level's, not the arch's)."""
    ob = run.model.objective
    extra = [ob.name] if ob is not None and ob.name not in run.variables and ob.name not in run.targets else []
    return list(run.targets) + extra


def grasped(run: Run) -> list[str]:
    """The scene objects whose metrics the run's targets or objective use, sorted."""
    return sorted({split(n)[1] for n in _used(run) if split(n)[0] in HOLD_METRICS})


def corner_bias(bias: dict, name: str, ci: int) -> float:
    """The correction of target `name` at corner ci: its own (key (name, ci)) if the verification
    gave one, else the nominal design's (key name), else 0."""
    return bias.get((name, ci), bias.get(name, 0.0))


def corner_scale(bias: dict, name: str, ci: int) -> float:
    """The log of the factor's constant on the solve's value of target `name` at corner ci (as
    `corner_bias`; else 0): a correction by the verified over the solve's value, for a level whose
    values differ from the arch's by a factor more than by an offset (the shell's forces are about
    2.5 times the arch's)."""
    return bias.get((name, ci, SCALE), bias.get((name, SCALE), 0.0))


def corner_slope(bias: dict, name: str, ci: int, nv: int) -> np.ndarray:
    """That factor's exponents over the nv design variables (as `corner_scale`; else 0)."""
    return np.asarray(bias.get((name, ci, SLOPE), bias.get((name, SLOPE), np.zeros(nv))), float)


def corner_factor(bias: dict, name: str, ci: int, x):
    """The factor at design x (mm): exp(corner_scale) · Π xᵢ^gᵢ, a monomial as the metrics' own
    scaling laws (`gp_start`): the two levels' metrics scale with different powers of a thickness
    (a barrier about t^6.5 at the arch), so their ratio is a power law, not a line. The NLP holds
    the same expression in its parameters (`_build`)."""
    scale, slope = corner_scale(bias, name, ci), corner_slope(bias, name, ci, x.shape[0])
    return math.exp(scale + float(slope @ np.log(np.asarray(x, float))))


def spread(value, e_rel: float, side: str):
    """The worst end, for a `side` ("min"/"max") bound, of a modulus-proportional value spread by
    ±e_rel: value ∓ e_rel·|value| (a closing pressure is negative). Floats or casadi expressions."""
    mag = ca.fabs(value) if isinstance(value, (ca.SX, ca.MX)) else abs(value)
    return value - e_rel * mag if side == "min" else value + e_rel * mag


def scales_with_modulus(name: str) -> bool:
    """Whether a metric grows with the modulus (FORCE_LIKE, a holding force in part): the GP start
    spreads it whole by E_rel, a bound on the safe side."""
    return name in FORCE_LIKE or split(name)[0] in HOLD_METRICS


def corners(run: Run) -> list[dict[str, float]]:
    """Offsets (mm) of every corner of the robust box over design variables (one: no box)."""
    dims = [(p, t) for p, t in run.model.robust.items() if p != "E_rel" and t > 0]
    return [dict(zip([p for p, _ in dims], signs)) for signs in
            itertools.product(*[(-t, t) for _, t in dims])] or [{}]


class Sand:
    """The NLP of one run on one arch layout. Its structure (which critical points, their mode
    symmetry) is fixed by the warm start it is built from; states, modes, which opening candidate
    the path meets first, the design's trust region and the verification offsets are inputs of
    `solve` (parameters of one NLP, built once)."""

    def __init__(self, run: Run, lay: ArchLayout, guesses: dict[str, dict[str, Guess]],
                 robust: bool = True):
        self.run, self.lay, self.robust = run, lay, robust
        self.paths = needed(run)
        self.names = list(run.variables)
        self.lo, self.hi = run.box()
        # the nominal design first (its metrics are the ones reported), then the box's corners
        box = corners(run) if robust else [{}]
        self.corners = [{}] + (box if box != [{}] else [])
        self.e_rel = run.model.robust.get("E_rel", 0.0)
        self.objects = grasped(run)
        self.fref = {p: self._scale(guesses[p]) for p in self.paths}
        self.first = self._first(guesses, {})
        self.keys = {path: self._keys(path, guesses[path]) for path in self.paths}
        self.symmetric = {(p, k): guesses[p][k].symmetric_mode for p, ks in self.keys.items() for k in ks
                          if k not in STATES}
        self._build(guesses)

    def signature(self, guesses: dict[str, dict[str, Guess]]) -> bool:
        """Whether this NLP's structure fits a new warm start (else build a new one)."""
        return all(set(self._keys(p, guesses[p])) == set(self.keys[p]) for p in self.paths) and \
            all(guesses[p][k].symmetric_mode == s for (p, k), s in self.symmetric.items())

    def _first(self, guesses, first: dict[str, str]) -> dict[str, str]:
        """Which opening candidate each path meets first: as the warm start's path does, unless given."""
        return {p: opening_role(guesses[p]) for p in self.paths} | first

    def _keys(self, path: str, gs: dict[str, Guess]) -> list[str]:
        keys = set()
        for r in self.paths[path]:
            if r == "opening":
                keys |= {"open_limit", "open_bif"} & set(gs)
            elif r == "barrier":
                keys |= {k for k in gs if is_lobe(k)}
            elif r in gs:
                keys.add(r)
            else:
                raise KeyError(f"{path} path: no {r} point")
        return sorted(keys)

    # --- construction ------------------------------------------------------------------------
    def _palm(self, x, offsets) -> ca.SX:
        base = palm_vector(self.run.base)
        entries = []
        for i, f in enumerate(PALM_FIELDS):
            path = f"palm.{f}"
            entries.append(x[self.names.index(path)] + offsets.get(path, 0.0) if path in self.names else base[i])
        return ca.vertcat(*entries)

    def _build(self, guesses) -> None:
        lay = self.lay
        nv = len(self.names)
        s = ca.SX.sym("s", nv)
        x = ca.DM(self.lo) + ca.DM(self.hi - self.lo) * s
        s_ref = ca.SX.sym("s_ref", nv)
        # the verification's correction of each target at each corner (the coarser arch's error
        # differs between the corners of a box: thin walls converge slower)
        bias = {(n, ci): ca.SX.sym(f"bias_{n}_{ci}") for n in mapped(self.run) for ci in range(len(self.corners))}
        factor = {(n, ci): ca.SX.sym(f"factor_{n}_{ci}") for n, ci in bias}
        slope = {(n, ci): ca.SX.sym(f"slope_{n}_{ci}", nv) for n, ci in bias}
        open_bias = ca.SX.sym("bias_opening")  # rad: the verified finger opening minus the solve's
        w0 = {pk: ca.SX.sym(f"w0_{pk[0]}_{pk[1]}", (lay.S if sym else lay.T).shape[1])
              for pk, sym in self.symmetric.items() if not is_lobe(pk[1])}
        # each corner's frozen closure of each grasped object (grasp_model.GraspLin.params)
        closure = {(ci, o): ca.SX.sym(f"grasp_{ci}_{o}", n_params(nv)) for ci in range(len(self.corners))
                   for o in self.objects}
        # 1 where the path meets its symmetric limit point first, 0 where the bifurcation
        self.sel_paths = sorted(p for p in self.paths if {"open_limit", "open_bif"} <= set(self.keys[p]))
        sel = {p: ca.SX.sym(f"limit_first_{p}") for p in self.sel_paths}
        blocks, g, lbg, ubg = [s], [], [], []
        self.layout_z: list[tuple] = []  # (corner, path, key, start, size) of each state block
        size = nv
        metrics_by_corner = []
        S, T = ca.DM(lay.S), ca.DM(lay.T)

        def eq(expr):
            g.append(expr)
            lbg.extend([0.0] * expr.numel())
            ubg.extend([0.0] * expr.numel())

        for ci, off in enumerate(self.corners):
            P = self._palm(x, off)
            travel, lam_of, state_of = {}, {}, {}
            for path in sorted(self.paths):
                fref = self.fref[path]
                for key in self.keys[path]:
                    full = self._basis(path, key) is not self.lay.S
                    basis = ca.DM.eye(lay.n) if full else S  # sparse: no n² zero terms in the graph
                    v = ca.SX.sym(f"v_{ci}_{path}_{key}", basis.shape[1])
                    u = basis @ v
                    lam = 0.0 if key in STATES or key == UNSTABLE else ca.SX.sym(f"lam_{ci}_{path}_{key}")
                    if key == "linear":
                        # K(0) u + F e_apex = 0: the linear response to the path's opening load F
                        # (so u is of the size of the other states, mm)
                        apex = np.zeros(lay.n)
                        apex[lay.control] = fref
                        eq(S.T @ (self._tangent_times(P, ca.DM.zeros(lay.n), 0.0, path, u) + ca.DM(apex)) / fref)
                    else:
                        eq(basis.T @ residual(lay, P, u, lam, path) / fref)
                    state_of[(path, key)] = u
                    block = [v]
                    if is_lobe(key):
                        if key != UNSTABLE:  # a node: its load is free, its travel prescribed (below)
                            block.append(lam)
                            lam_of[(path, key)] = lam
                    elif key not in STATES:
                        B = S if self.symmetric[(path, key)] else T
                        w = ca.SX.sym(f"w_{ci}_{path}_{key}", B.shape[1])
                        # K(u) B w / fref, with u in mm: the mode equations in force units per mm
                        eq(B.T @ self._tangent_times(P, u, lam, path, B @ w) / fref)
                        eq(ca.dot(w0[(path, key)], w) - 1.0)
                        block += [lam, w]
                        lam_of[(path, key)] = lam
                    n_block = sum(b.numel() for b in block)
                    self.layout_z.append((ci, path, key, size, n_block))
                    size += n_block
                    blocks += block
                    travel[(path, key)] = -u[lay.control]
            # the order in which the path meets its points stays that of the warm start
            for path in self.paths:
                order = []
                if UNSTABLE in self.keys[path]:
                    # the lobe's nodes at their Gauss points between the unstable, trigger and open states
                    ps = pieces(self.keys[path])
                    ends = (travel[(path, UNSTABLE)], travel[(path, "trigger")], travel[(path, "open")])
                    for prefix, ks in ps.items():
                        for k, d in zip(ks, node_travels(prefix, *ends)):
                            eq(travel[(path, k)] - d)
                    order.append((ends[1] if BRANCH in ps else ends[2]) - ends[0])
                if path in sel:
                    order.append((2 * sel[path] - 1) * (travel[(path, "open_bif")] - travel[(path, "open_limit")]))
                if {"trigger", "open"} <= set(self.keys[path]):
                    order.append(travel[(path, "open")] - travel[(path, "trigger")])
                g += order
                lbg += [0.0] * len(order)
                ubg += [np.inf] * len(order)
            metrics_by_corner.append(self._metrics(lam_of, travel, sel, state_of)
                                     | self._grasps(x, off, P, lam_of, travel, sel, state_of, closure, ci))
        # every corner of the box must be a valid spec too (it is analysed as one)
        rules = [r for off in self.corners for r in self._rules(x, off)]
        g += rules
        lbg += [0.0] * len(rules)
        ubg += [np.inf] * len(rules)
        # targets, elastic: (value - bound)/scale >= -slack (min) or <= slack (max), every corner
        slacks, self.slack_names = [], []
        for name, b in self.run.targets.items():
            for side, bound in (("min", b.min), ("max", b.max)):
                if bound is None:
                    continue
                sl = ca.SX.sym(f"slack_{name}_{side}")
                slacks.append(sl)
                self.slack_names.append((name, side))
                scale = max(abs(bound), 1e-9)
                for ci, m in enumerate(metrics_by_corner):
                    val = self._worst(name, m, side) * ca.exp(factor[(name, ci)] + ca.dot(slope[(name, ci)], ca.log(x))) \
                        + bias[(name, ci)]
                    g.append((val - bound) / scale + (sl if side == "min" else -sl))
                    lbg.append(0.0 if side == "min" else -np.inf)
                    ubg.append(np.inf if side == "min" else 0.0)
        # a grasped object must pass the open fingers (below that opening its holding force is zero,
        # a cliff): opening + its verified bias >= the smallest admitting one, elastic, every corner
        for o in self.objects:
            sl = ca.SX.sym(f"slack_open_{o}")
            slacks.append(sl)
            self.slack_names.append((f"opening admits {o}", "min"))
            for ci, m in enumerate(metrics_by_corner):
                need = closure[(ci, o)][n_params(nv) - 1]
                theta = m["finger_opening_deg"] * math.pi / 180 + open_bias
                g.append((theta - need) / OPEN_SCALE + sl)
                lbg.append(0.0)
                ubg.append(np.inf)
        blocks += slacks
        self.n_slack = len(slacks)
        nominal = metrics_by_corner[0]
        z = ca.vertcat(*blocks)
        pvec = ca.vertcat(s_ref, *[bias[k] for k in self._bias_keys()], *[factor[k] for k in self._bias_keys()],
                          *[slope[k] for k in self._bias_keys()], open_bias, *[w0[k] for k in sorted(w0)],
                          *[sel[p] for p in self.sel_paths], *[closure[k] for k in sorted(closure)])
        self.closure_keys = sorted(closure)
        self.w0_keys = sorted(w0)
        self.metric_keys = sorted(nominal)
        self.fun_metrics = ca.Function("metrics", [z, pvec], [ca.horzcat(*[ca.vertcat(*[m[k] for k in self.metric_keys])
                                                                     for m in metrics_by_corner])])
        om = self._mapped_objective()
        raw = self._objective(x, nominal, *((ca.exp(factor[(om, 0)] + ca.dot(slope[(om, 0)], ca.log(x))), bias[(om, 0)])
                                            if om else ()))
        # the objective in units of its start value, so PENALTY weighs violations the same in every run
        self.size = size
        z0, p0 = self._initial(guesses, self._start(), {})
        f0 = float(ca.Function("f0", [z, pvec], [raw])(z0, p0))
        self.obj_scale = max(abs(f0), 1e-12)
        obj = raw / self.obj_scale + REGULARISE * ca.sumsqr(s - s_ref)
        if slacks:
            obj += PENALTY * ca.sum1(ca.vertcat(*slacks))
        self.lbg, self.ubg = np.array(lbg), np.array(ubg)
        self.solver = ca.nlpsol("sand", "ipopt", {"x": z, "p": pvec, "f": obj, "g": ca.vertcat(*g)}, {
            "print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": 1e-9,
            "ipopt.max_iter": MAX_ITER, "ipopt.mu_strategy": "adaptive",
        })

    def _tangent_times(self, P, u, lam, path, vec):
        """K(u) vec for the arch at palm P: forward derivative of r along vec (exact)."""
        us = ca.SX.sym("us", self.lay.n)
        r = residual(self.lay, P, us, lam, path)
        return ca.substitute(ca.jtimes(r, us, vec), us, u)

    @staticmethod
    def _scale(gs: dict[str, Guess]) -> float:
        """Force scale of a path's equations: its opening load at the warm start (N, or kPa)."""
        key = "open_limit" if "open_limit" in gs else "open_bif"
        return max(abs(gs[key].lam), 1e-12)

    @staticmethod
    def _opening(path, lam_of, sel):
        """The path's opening load: the candidate it meets first (sel: 1 for the limit point)."""
        if path in sel:
            return sel[path] * lam_of[(path, "open_limit")] + (1 - sel[path]) * lam_of[(path, "open_bif")]
        return lam_of.get((path, "open_limit"), lam_of.get((path, "open_bif")))

    def _grasps(self, x, off, P, lam_of, travel, sel, state_of, closure, ci) -> dict:
        """Each grasped object's holding force (N) and safety factor at this corner: the closed form
        of `grasp_model` in this corner's casadi states, its closure frozen (NLP parameters)."""
        if not self.objects:
            return {}
        base = self.run.base
        theta = ca.fabs(state_of[("point", "open")][self.lay.rim_rotations[0]])
        k_apex = self.fref["point"] / travel[("point", "linear")]
        k, v, snap, _ = drive_terms(k_apex, travel[("point", "open")], theta, self._opening("point", lam_of, sel),
                                    P[2], P[0] / 2 - P[4], base.fingers.count)
        out = {}
        for o in self.objects:
            xc = [x[i] + off.get(n, 0.0) for i, n in enumerate(self.names)]
            h = holding(closure[(ci, o)], k, v, snap, base.scene.vacuum_kPa, xc)
            h_el = h - holding(closure[(ci, o)], k, v, snap, base.scene.vacuum_kPa, xc, e_factor=0.0)
            weight = next(obj.mass_g for obj in base.scene.objects if obj.name == o) / 1000 * G
            out[f"holding_force_N.{o}"], out[f"holding_force_N.{o}{ELASTIC}"] = h, h_el
            out[f"safety_factor.{o}"], out[f"safety_factor.{o}{ELASTIC}"] = h / weight, h_el / weight
        return out

    def _metrics(self, lam_of, travel, sel, state_of) -> dict:
        out = {}
        for path in self.paths:
            opening = self._opening(path, lam_of, sel)
            if path == "point":
                if opening is not None:
                    out["opening_force_N"] = opening
                if (path, "trigger") in lam_of:
                    out["trigger_force_N"] = -lam_of[(path, "trigger")]
                    if opening is not None:
                        out["bistability_margin"] = -lam_of[(path, "trigger")] / opening
                if (path, "open") in travel:
                    out["open_stroke_mm"] = travel[(path, "open")]
                    out["finger_opening_deg"] = ca.fabs(state_of[(path, "open")][self.lay.rim_rotations[0]]) * 180 / math.pi
                if (path, UNSTABLE) in travel:
                    out["energy_barrier_mJ"] = energy(
                        travel[(path, UNSTABLE)], travel[(path, "trigger")], travel[(path, "open")],
                        {p: [lam_of[(path, k)] for k in ks] for p, ks in pieces(self.keys[path]).items()})
            elif opening is not None:
                out["opening_pressure_kPa"] = opening
                if (path, "trigger") in lam_of:
                    out["closing_pressure_kPa"] = lam_of[(path, "trigger")]
        return out

    def _worst(self, name, m, side):
        """Metric `name` of the metrics `m` at the end of the modulus spread that is worst for `side`."""
        value = m[name]
        if self.e_rel and split(name)[0] in HOLD_METRICS:
            # only the holding force's elastic part (N, `@elastic`) scales with the modulus: exact
            return value + (-self.e_rel if side == "min" else self.e_rel) * m[name + ELASTIC]
        if name in FORCE_LIKE and self.e_rel:
            # the spread moves a value away from zero or towards it: the worst of the two ends
            return spread(value, self.e_rel, side)
        return value

    def _mapped_objective(self) -> str | None:
        """The objective's metric if it is one (it has a correction then), else None."""
        ob = self.run.model.objective
        return None if ob is None or ob.name in self.names else ob.name

    def _objective(self, x, metrics, factor=1.0, shift=0.0):
        """The signed objective; a metric's value corrected (times `factor`, plus `shift`) as a target's."""
        ob = self.run.model.objective
        if ob is None:
            return ca.SX(0.0)
        if ob.name in self.names:
            i = self.names.index(ob.name)
            return ob.sign * x[i]
        return ob.sign * (metrics[ob.name] * factor + shift)

    def _rules(self, x, offsets) -> list:
        """Every rule of `spec.GripperSpec` that the variables can move, as g(x) >= 0 (mm), at the
        design moved by `offsets`, and the run's limits: the optimum must be a valid spec."""
        def val(path):
            if path in self.names:
                return x[self.names.index(path)] + offsets.get(path, 0.0)
            return spec_value(self.run.base, path)

        D, t, H = val("palm.outer_diameter"), val("palm.wall_thickness"), val("palm.dome_rise")
        hc, tr = val("palm.chamber_height"), val("palm.rim_thickness")
        a = D / 2 - tr
        R = (a * a + H * H) / (2 * H)
        rt, curl = val("fingers.root_thickness"), math.radians(val("fingers.curl_deg"))
        count = self.run.base.fingers.count
        root_r = D / 2 - rt / 2
        ring_in, ring_out = val("cap.port_diameter") / 2 + 1.5, D / 2 - 1.0
        hole = val("cap.ring.hole_diameter")
        out = [D / 4 - tr, R / 2 - t, a / 2 - t, (a + t / 2) - ca.sqrt((a + t / 2) ** 2 - a * a) - H, hc - H - t,
               D / 4 - val("joint.thickness"), D / 4 - rt, rt - val("fingers.tip_thickness"),
               2 * root_r * ca.sin(math.pi / count) - self.run.base.fingers.gap - val("fingers.width"),
               val("fingers.length") - curl * root_r / (1 - math.cos(curl)),
               2 * a - 4 - val("cap.port_diameter"), ring_out - ring_in - hole - 1.0,
               2 * math.pi * (ring_in + ring_out) / 2 - self.run.base.cap.ring.holes * (hole + 1.0),
               val("cap.thickness") - 0.5 - val("cap.ring.thickness")]
        out = [e - RULE_GAP for e in out]
        if self.run.model.limits.max_diameter is not None:
            out.append(self.run.model.limits.max_diameter - D)
        # rules that no variable moves hold at the base (a valid spec) and stay out of the NLP
        return [ca.SX(e) for e in out if isinstance(e, ca.SX) and not e.is_constant()]

    def merit(self, metrics: list[dict[str, float]], x: np.ndarray, bias: dict) -> float:
        """The solve's objective (normalised) plus PENALTY × the normalised target violations, for
        the metrics of the nominal design and of each corner: what a trust-region step must improve."""
        ob = self.run.model.objective
        f = 0.0
        if ob is not None and ob.name in self.names:
            f = ob.sign * x[self.names.index(ob.name)]
        elif ob is not None:
            f = ob.sign * (metrics[0][ob.name] * corner_factor(bias, ob.name, 0, x) + corner_bias(bias, ob.name, 0))
        total = f / self.obj_scale
        for name, b in self.run.targets.items():
            for side, bound in (("min", b.min), ("max", b.max)):
                if bound is None:
                    continue
                short = max((bound - v if side == "min" else v - bound) / max(abs(bound), 1e-9) for v in
                            (self._worst(name, m, side) * corner_factor(bias, name, ci, x) + corner_bias(bias, name, ci)
                             for ci, m in enumerate(metrics)))
                total += PENALTY * max(short, 0.0)
        return total

    # --- helpers ------------------------------------------------------------------------------
    def _basis(self, path: str, key: str) -> np.ndarray:
        """The basis of a block's state: S on the symmetric path, the identity (every free dof) for a
        lobe state on a symmetry-breaking branch."""
        if is_lobe(key) and not self.symmetric[(path, key)]:
            return np.eye(self.lay.n)
        return self.lay.S

    def _bias_keys(self) -> list[tuple[str, int]]:
        return [(n, ci) for n in mapped(self.run) for ci in range(len(self.corners))]

    def _start(self) -> np.ndarray:
        return np.clip([spec_value(self.run.base, n) for n in self.names], self.lo, self.hi)

    def _scaled(self, x: np.ndarray) -> np.ndarray:
        return (np.asarray(x, float) - self.lo) / (self.hi - self.lo)

    def _initial(self, guesses, x, bias, at_corners=None) -> tuple[np.ndarray, np.ndarray]:
        """Start vector z0 (design, each corner's states, zero slacks) and parameters. A corner
        starts from its own warm start in `at_corners` (corner index -> guesses) where that has
        the nominal one's points, else from the nominal design's."""
        z0 = np.zeros(self.size + self.n_slack)
        z0[:len(self.names)] = self._scaled(x)
        w0 = {}
        for ci, path, key, start, n in self.layout_z:
            own = (at_corners or {}).get(ci)
            gu = guesses[path][key]
            if own is not None and key in own.get(path, {}) and own[path][key].symmetric_mode == gu.symmetric_mode:
                gu = own[path][key]
            v = self._basis(path, key).T @ gu.u
            if key == "linear":
                v = v * self.fref[path]  # the block solves for the response to the opening load
            parts = [v]
            if is_lobe(key):
                parts += [[gu.lam]] if key != UNSTABLE else []
            elif key not in STATES:
                B = self.lay.S if self.symmetric[(path, key)] else self.lay.T
                w = B.T @ gu.mode
                if ci == 0:
                    w0[(path, key)] = w / np.linalg.norm(w)
                parts += [[gu.lam], w / np.dot(w0[(path, key)], w)]  # scaled so that w0 · w = 1
            z0[start:start + n] = np.concatenate(parts)
        grasps = []
        for ci, o in self.closure_keys:
            own = (at_corners or {}).get(ci)
            g = (own if own is not None and "grasp" in own else guesses)["grasp"][o]
            grasps.append(g.params(len(self.names)))
        p0 = np.concatenate([self._scaled(x), [corner_bias(bias, n, ci) for n, ci in self._bias_keys()],
                             [corner_scale(bias, n, ci) for n, ci in self._bias_keys()],
                             *[corner_slope(bias, n, ci, len(self.names)) for n, ci in self._bias_keys()],
                             [bias.get(OPEN_BIAS, 0.0)]]
                            + [w0[k] for k in self.w0_keys]
                            + [[1.0 if self.first[p] == "open_limit" else 0.0 for p in self.sel_paths]] + grasps)
        return z0, p0

    # --- solving ------------------------------------------------------------------------------
    def solve(self, guesses: dict[str, dict[str, Guess]], x: np.ndarray, radius: float,
              bias: dict, at_corners: dict | None = None, first: dict[str, str] | None = None,
              box: tuple[np.ndarray, np.ndarray] | None = None) -> SolveResult:
        """Solve from `guesses` at design x (mm), the design confined to ±radius (a fraction of
        each variable's range) around x and, given `box` (lower and upper bounds, mm), inside it; `bias` corrects the casadi value of each target and of the objective (`mapped`);
        `first` overrides which opening candidate a path meets first."""
        t0 = time.perf_counter()
        self.first = self._first(guesses, first or {})
        x = np.clip(np.asarray(x, float), self.lo, self.hi)
        z0, p0 = self._initial(guesses, x, bias, at_corners)
        nv = len(self.names)
        lbx = np.full(z0.size, -np.inf)
        ubx = np.full(z0.size, np.inf)
        sc = self._scaled(x)
        lo, hi = (0.0, 1.0) if box is None else (self._scaled(box[0]), self._scaled(box[1]))
        lbx[:nv], ubx[:nv] = np.maximum(sc - radius, np.maximum(lo, 0.0)), np.minimum(sc + radius, np.minimum(hi, 1.0))
        lbx[self.size:] = 0.0
        sol = self.solver(x0=z0, p=p0, lbx=lbx, ubx=ubx, lbg=self.lbg, ubg=self.ubg)
        stats = self.solver.stats()
        z = np.array(sol["x"]).ravel()
        xs = self.lo + (self.hi - self.lo) * z[:nv]
        vals = np.array(self.fun_metrics(z, p0))
        viol: dict[str, float] = {}
        for (name, _), v in zip(self.slack_names, z[self.size:]):
            viol[name] = max(viol.get(name, 0.0), float(v))
        states = {}
        for ci, path, key, start, n in self.layout_z:
            basis = self._basis(path, key)
            u = basis @ z[start:start + basis.shape[1]]
            if is_lobe(key):
                lam = 0.0 if key == UNSTABLE else float(z[start + basis.shape[1]])
                states[(ci, path, key)] = Guess(lam, u, None, self.symmetric[(path, key)], 0.0)
                continue
            if key in STATES:
                scale = 1.0 / self.fref[path] if key == "linear" else 1.0
                states[(ci, path, key)] = Guess(1.0 if key == "linear" else 0.0, u * scale, None, None, 0.0)
                continue
            sym = self.symmetric[(path, key)]
            B = self.lay.S if sym else self.lay.T
            k = start + self.lay.S.shape[1]
            mode = B @ z[k + 1:k + 1 + B.shape[1]]
            states[(ci, path, key)] = Guess(float(z[k]), u, mode / np.linalg.norm(mode), sym, 0.0)
        it = stats.get("iterations", {})
        rows = [{"iteration": i, "objective": float(o), "inf_pr": float(p), "inf_du": float(d)}
                for i, (o, p, d) in enumerate(zip(it.get("obj", []), it.get("inf_pr", []), it.get("inf_du", [])))]
        evals = {k[len("n_call_"):]: int(v) for k, v in stats.items() if k.startswith("n_call_nlp")}
        step = float(np.max(np.abs(z[:nv] - sc))) if nv else 0.0
        return SolveResult(
            x=dict(zip(self.names, map(float, xs))), metrics=dict(zip(self.metric_keys, map(float, vals[:, 0]))),
            corner_metrics=[dict(zip(self.metric_keys, map(float, col))) for col in vals.T],
            violations=viol, states=states, status=str(stats.get("return_status")), iterations=rows,
            evaluations=evals, wall_time_s=time.perf_counter() - t0, step=step, radius=radius)


def swapped(sand: Sand, res: SolveResult) -> dict[str, str]:
    """Paths whose two opening candidates met at the solution (their order constraint is active):
    there the other candidate may define the metric beyond, so the caller re-solves with it first."""
    out = {}
    for path, first in sand.first.items():
        a, b = res.states.get((0, path, "open_limit")), res.states.get((0, path, "open_bif"))
        if a is None or b is None:
            continue
        ctrl = sand.lay.control
        if abs(a.travel(ctrl) - b.travel(ctrl)) < ORDER_ACTIVE:
            out[path] = "open_bif" if first == "open_limit" else "open_limit"
    return out
