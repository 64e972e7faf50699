"""A shell case dict turned into a discrete model: mesh, supports, loads, assembly.

See `gsgcad.mechanics.shell` for the case format.  Nodal dofs are
[u_r, u_z, beta] (mm, mm, rad; beta turns the meridian tangent counter-clockwise
in the (r, z) plane).  All forces and stiffnesses are totals over the full
circumference (N, N/mm), so an apex point load enters as it is.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from numbers import Real

import numpy as np
import scipy.sparse as sp

from gsgcad.errors import InputError
from gsgcad.mechanics.case import _solver as solver_options  # the frame case's "solver" rules
from gsgcad.mechanics.arclength import _FLOOR, Point
from gsgcad.mechanics.kernels import CONVERGED, CONVERGED_UNTRUSTED, UNTRUSTED
from gsgcad.mechanics.linalg import _GROWTH, Factor, SymBand, _band_lu, _general_band, ldl_factor
from gsgcad.mechanics.shell_element import Mesh, axisymmetric_terms
from gsgcad.mechanics.shell_kernels import assemble_band, correct_band

EDGES = {  # held axisymmetric dofs (0 = r, 1 = z, 2 = rot) per edge condition
    "apex": (0, 2),
    "free": (),
    "clamped": (0, 1, 2),
    "pinned": (0, 1),
    "roller": (1,),
    "guided": (1, 2),
}
SPRINGS = {"radial": 0, "axial": 1, "rot": 2}
DOF_NAMES = {"r": 0, "z": 1, "rot": 2}
_KEYS = {"meridian", "thickness", "bending_thickness", "E", "nu", "edges", "springs", "loads", "control",
         "harmonics", "subdivide", "record", "solver", "yeoh", "transverse_shear", "bending"}
SHEAR = ("kirchhoff", "physical")  # transverse shear per segment: the director held normal, or Reissner-Mindlin's


def _num(value, field: str, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, Real) or not np.isfinite(value):
        raise InputError(f"{field}: expected a finite number, got {value!r}")
    if positive and value <= 0:
        raise InputError(f"{field}: must be > 0, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class ShellModel:
    """The discrete shell: mesh, free dofs, reference loads and edge springs."""

    mesh: Mesh
    ends: tuple[str, str]  # edge conditions at the first and last node
    springs: np.ndarray  # (2, 3) total edge springs [radial, axial, rot] at (start, end)
    free: np.ndarray  # free global dof indices (3 per node)
    dead: np.ndarray  # dead reference load on all global dofs (N)
    pressure: np.ndarray  # reference pressure per element (MPa)
    skin: np.ndarray  # the wetted face's offset from the mid-surface per element (mm): 0, or t/2 on the skin
    control: int  # index into the free dofs
    waves: range | None = None  # wave numbers of the harmonic check, if asked
    record: dict = field(default_factory=dict)  # label -> free dof reported along the path
    solver: dict = field(default_factory=dict)  # continuation.trace options
    waves_until_first_max: bool = False  # the harmonic check stops at the first load maximum

    @property
    def nn(self) -> int:
        return self.mesh.r0.size

    def full(self, u: np.ndarray) -> np.ndarray:
        """Free-dof vector -> (nn, 3) nodal state."""
        x = np.zeros(3 * self.nn)
        x[self.free] = u
        return x.reshape(-1, 3)

    @cached_property
    def _scatter(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Element dofs as free-dof indices (-1 where held), and the kept matrix entries."""
        where = np.full(3 * self.nn, -1)
        where[self.free] = np.arange(self.free.size)
        dofs = where[3 * np.arange(self.mesh.t.size)[:, None] + np.arange(6)[None, :]]
        rows = np.broadcast_to(dofs[:, :, None], dofs.shape + (6,))
        cols = np.broadcast_to(dofs[:, None, :], dofs.shape + (6,))
        keep = (rows >= 0) & (cols >= 0)
        return dofs, np.stack([rows[keep], cols[keep]]), keep

    def _vector(self, fe: np.ndarray) -> np.ndarray:
        """Element (ne, 6) forces -> free-dof vector."""
        dofs, _, _ = self._scatter
        return np.bincount(dofs.ravel() + 1, fe.ravel(), self.free.size + 1)[1:]  # held dofs -> bin 0

    def _matrix(self, ke: np.ndarray):
        """Element (ne, 6, 6) stiffness -> free-dof CSC matrix."""
        _, (rows, cols), keep = self._scatter
        n = self.free.size
        return sp.csc_matrix((ke[keep], (rows, cols)), shape=(n, n))

    @cached_property
    def _springs(self) -> np.ndarray:
        """Edge spring stiffness on the free dofs (a diagonal)."""
        full = np.zeros(3 * self.nn)
        full[:3], full[-3:] = self.springs[0], self.springs[1]
        return full[self.free]

    @property
    def symmetric(self) -> bool:
        """The tangent is symmetric: no pressure, or both ends held in z (an apex, or an edge that
        holds z); an end moving in z makes the follower pressure's load stiffness non-symmetric."""
        return all(e == "apex" or 1 in EDGES[e] for e in self.ends) or not np.any(self.pressure)

    @cached_property
    def _kernel(self) -> tuple:
        """The compiled kernels' model arguments (shell_kernels.assemble_band's, up to springs) and
        the lower bandwidth kl of the free-dof tangent."""
        dofs = np.ascontiguousarray(self._scatter[0], dtype=np.int64)
        held = dofs < 0
        kl = int(np.max(np.where(held, -1, dofs).max(axis=1) - np.where(held, self.free.size, dofs).min(axis=1)))
        p, skin, dead = (np.ascontiguousarray(a, dtype=float) for a in (self.pressure, self.skin, self.dead[self.free]))
        args = self.mesh.kernel_args + (p, skin, dofs, dead, self._springs)
        return args, kl

    def elements(self, u: np.ndarray):
        """Element force, stiffness, pressure load and its stiffness at the free-dof state u
        (shell_element.axisymmetric_terms)."""
        return axisymmetric_terms(self.mesh, self.full(u), self.pressure, self.skin)

    def load(self, u: np.ndarray) -> np.ndarray:
        """Reference load f_ext(u) on the free dofs (pressure follows the surface)."""
        return self._vector(self.elements(u)[2]) + self.dead[self.free]

    def assemble(self, u: np.ndarray, lam: float):
        """Residual f_int - lam f_ext and its Jacobian (CSC) on the free dofs."""
        if self.symmetric:
            r, K = self.assemble_band(u, lam)
            return r, K.tocsc()
        fe, ke, fp, kp = self.elements(u)
        res = self._vector(fe - lam * fp) + self._springs * u - lam * self.dead[self.free]
        return res, self._matrix(ke - lam * kp) + sp.diags(self._springs, format="csc")

    def assemble_band(self, u: np.ndarray, lam: float):
        """`assemble` with the Jacobian in symmetric band storage (linalg.SymBand, factorised by
        L·D·Lᵀ), assembled by one compiled call; only for a `symmetric` model."""
        args, kl = self._kernel
        n = self.free.size
        r, ab, f = np.zeros(n), np.zeros((kl + 1, n)), np.zeros(n)
        assemble_band(*args, np.ascontiguousarray(u, dtype=float), float(lam), kl, r, ab, f)
        return r, SymBand(ab, kl)

    def correct(self, arc, base, t, h, u, lam, tol, max_iter, project=None):
        """``Problem.corrector``: Arc.correct's Newton loop in one compiled call
        (shell_kernels.correct_band) for a symmetric tangent."""
        if project is not None:
            return NotImplemented
        args, kl = self._kernel
        status, u, lam, ab, neg, logdet, sign, it, first, K, f = correct_band(
            *args, kl, _GROWTH, base.u, float(base.lam), t.u, float(t.lam), float(h),
            np.ascontiguousarray(u, dtype=float), float(lam), arc.w2, float(arc.c2), arc.tw, float(tol),
            int(max_iter), _FLOOR)
        if status == UNTRUSTED:
            return NotImplemented  # the Python loop redoes it with pivoted solves where needed
        arc.factorizations += it
        if status == CONVERGED_UNTRUSTED:  # later solves with this state's K: pivoted (linalg._factor_symband)
            P = _band_lu(_general_band(SymBand(K, kl)), kl, None)
            F = Factor(P.solve, logdet, False, sign, negative=neg)
        elif status == CONVERGED:
            F = ldl_factor(ab, kl, neg, logdet, sign)
        else:
            return None
        return Point(u, float(lam), F, f, it, float(first))


def _meridian(case: dict) -> tuple[np.ndarray, np.ndarray]:
    pts = case.get("meridian")
    try:
        arr = np.asarray(pts, dtype=float)
    except (TypeError, ValueError):
        raise InputError("meridian: expected a list of [r, z] points in mm") from None
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 2:
        raise InputError("meridian: expected at least two [r, z] points in mm")
    if not np.all(np.isfinite(arr)):
        raise InputError("meridian: points must be finite numbers")
    if np.any(arr[:, 0] < 0):
        raise InputError("meridian: radius r must be >= 0")
    seg = np.hypot(*np.diff(arr, axis=0).T)
    if np.any(seg <= 1e-9 * max(1.0, np.abs(arr).max())):
        raise InputError("meridian: two consecutive points coincide")
    if np.any(arr[1:-1, 0] <= 0):
        raise InputError("meridian: only an end point may lie on the axis (r = 0)")
    return arr[:, 0], arr[:, 1]


def _thickness(case: dict, nseg: int, key: str = "thickness") -> np.ndarray:
    t = case.get(key)
    if isinstance(t, list):
        if len(t) != nseg:
            raise InputError(f"{key}: expected {nseg} values (one per segment), got {len(t)}")
        return np.array([_num(v, f"{key}[{i}]", positive=True) for i, v in enumerate(t)])
    return np.full(nseg, _num(t, key, positive=True))


def _shear(case: dict, nseg: int) -> np.ndarray:
    """Where the transverse shear is physical: one choice among SHEAR, or one per segment."""
    spec = case.get("transverse_shear", "kirchhoff")
    each = spec if isinstance(spec, list) else [spec] * nseg
    if len(each) != nseg:
        raise InputError(f"transverse_shear: expected {nseg} values (one per segment), got {len(each)}")
    for i, v in enumerate(each):
        if not isinstance(v, str) or v not in SHEAR:
            where = f"transverse_shear[{i}]" if isinstance(spec, list) else "transverse_shear"
            raise InputError(f"{where}: expected one of {list(SHEAR)}, got {v!r}")
    return np.array([v == "physical" for v in each])


def _edges(case: dict, r0: np.ndarray) -> tuple[str, str]:
    edges = case.get("edges")
    if not isinstance(edges, dict) or set(edges) - {"start", "end"}:
        raise InputError("edges: expected {'start': ..., 'end': ...}")
    out = []
    for end, r in (("start", r0[0]), ("end", r0[-1])):
        kind = edges.get(end, "apex" if r == 0 else None)
        if not isinstance(kind, str) or kind not in EDGES:
            raise InputError(f"edges.{end}: expected one of {sorted(EDGES)}, got {kind!r}")
        if (kind == "apex") != (r == 0):
            raise InputError(f"edges.{end}: 'apex' is required exactly where the meridian meets the axis (r = 0)")
        out.append(kind)
    return out[0], out[1]


def _springs(case: dict, r0: np.ndarray) -> np.ndarray:
    """Edge springs per mm of circumference -> totals (x 2 pi r)."""
    spec = case.get("springs", {})
    if not isinstance(spec, dict) or set(spec) - {"start", "end"}:
        raise InputError("springs: expected {'start'|'end': {'radial'|'axial'|'rot': k}}")
    out = np.zeros((2, 3))
    for i, (end, r) in enumerate((("start", r0[0]), ("end", r0[-1]))):
        s = spec.get(end, {})
        if not isinstance(s, dict) or set(s) - set(SPRINGS):
            raise InputError(f"springs.{end}: expected keys among {sorted(SPRINGS)}")
        if s and r == 0:
            raise InputError(f"springs.{end}: this end lies on the axis (no circumference to spread a spring on)")
        for name, k in s.items():
            out[i, SPRINGS[name]] = 2 * np.pi * r * _num(k, f"springs.{end}.{name}")
            if out[i, SPRINGS[name]] < 0:
                raise InputError(f"springs.{end}.{name}: must be >= 0")
    return out


def _subdivide(r0, z0, t, k: int):
    """Split every segment into k equal elements (thickness inherited)."""
    s = np.linspace(0.0, 1.0, k + 1)[:-1]
    r = (r0[:-1, None] + np.diff(r0)[:, None] * s).ravel()
    z = (z0[:-1, None] + np.diff(z0)[:, None] * s).ravel()
    return np.append(r, r0[-1]), np.append(z, z0[-1]), np.repeat(t, k)


def _loads(case: dict, r0: np.ndarray, start: str) -> tuple[np.ndarray, np.ndarray, bool]:
    """Dead load on the meridian points' dofs, pressure per segment, and whether it acts on the
    wetted skin (loads.pressure_on 'skin': the face on the side it comes from) or on the
    mid-surface ('mid', the default: thin-shell theory's, and the published caps')."""
    nseg = r0.size - 1
    loads = case.get("loads")
    if not isinstance(loads, dict) or not set(loads) - {"pressure_on"} or set(loads) - {"apex", "rings", "pressure", "pressure_on"}:
        raise InputError("loads: expected a dict with any of 'apex', 'rings', 'pressure' (and 'pressure_on')")
    dead = np.zeros(3 * r0.size)
    if "apex" in loads:
        if start != "apex":
            raise InputError("loads.apex: the meridian does not start on the axis")
        dead[1] = _num(loads["apex"], "loads.apex")
    rings = loads.get("rings", [])
    if not isinstance(rings, list):
        raise InputError("loads.rings: expected a list of {'node': i, 'fr': N/mm, 'fz': N/mm}")
    for i, ring in enumerate(rings):
        node = ring.get("node") if isinstance(ring, dict) else None
        if isinstance(node, bool) or not isinstance(node, int) or not 0 <= node <= nseg:
            raise InputError(f"loads.rings[{i}].node: expected a meridian point index 0..{nseg}")
        if set(ring) - {"node", "fr", "fz"}:
            raise InputError(f"loads.rings[{i}]: keys are node, fr, fz (N per mm of circumference)")
        if r0[node] == 0:
            raise InputError(f"loads.rings[{i}].node: point {node} lies on the axis (use loads.apex)")
        circ = 2 * np.pi * r0[node]
        dead[3 * node] += circ * _num(ring.get("fr", 0.0), f"loads.rings[{i}].fr")
        dead[3 * node + 1] += circ * _num(ring.get("fz", 0.0), f"loads.rings[{i}].fz")
    p = loads.get("pressure", 0.0)
    if isinstance(p, list):
        if len(p) != nseg:
            raise InputError(f"loads.pressure: expected {nseg} values (one per segment), got {len(p)}")
        pres = np.array([_num(v, f"loads.pressure[{i}]") for i, v in enumerate(p)])
    else:
        pres = np.full(nseg, _num(p, "loads.pressure"))
    on = loads.get("pressure_on", "mid")
    if on not in ("mid", "skin"):
        raise InputError(f"loads.pressure_on: expected 'mid' or 'skin', got {on!r}")
    return dead, pres, on == "skin"


def _named_dof(spec, field: str, start: str, nseg: int, k: int, nn: int, free: np.ndarray) -> tuple[int, str]:
    """A dof named "apex_z", "start_r", "end_rot", ... or {"node": i, "dof": "r"|"z"|"rot"}.

    Returns its index among the free dofs and a label ("end_rot", "3.z").
    """
    if isinstance(spec, dict):
        if set(spec) != {"node", "dof"}:
            raise InputError(f"{field}: expected {{'node': i, 'dof': 'r' | 'z' | 'rot'}}")
        node, comp = spec["node"], spec["dof"]
        if isinstance(node, bool) or not isinstance(node, int) or not 0 <= node <= nseg:
            raise InputError(f"{field}.node: expected a meridian point index 0..{nseg}")
        where, label = node * k, f"{node}.{comp}"
    else:
        if not isinstance(spec, str) or "_" not in spec:
            raise InputError(f"{field}: expected e.g. 'apex_z', 'end_r', got {spec!r}")
        where, comp = spec.rsplit("_", 1)
        if where not in ("apex", "start", "end"):
            raise InputError(f"{field}: expected apex_*, start_* or end_*, got {spec!r}")
        if where == "apex" and start != "apex":
            raise InputError(f"{field}: {spec!r} but the meridian does not start on the axis")
        where, label = (nn - 1 if where == "end" else 0), spec
    if not isinstance(comp, str) or comp not in DOF_NAMES:
        raise InputError(f"{field}: component must be one of {sorted(DOF_NAMES)}, got {comp!r}")
    idx = np.flatnonzero(free == 3 * where + DOF_NAMES[comp])
    if idx.size == 0:
        raise InputError(f"{field}: {label!r} is held by the edge condition")
    return int(idx[0]), label


def _control(case: dict, *where) -> tuple[int, float]:
    """Index of the control dof among the free dofs, and the path's end value."""
    ctl = case.get("control")
    if not isinstance(ctl, dict) or set(ctl) - {"dof", "node", "max_abs"}:
        raise InputError("control: expected {'dof': 'apex_z' | 'start_r' | 'end_rot' | ..., 'max_abs': mm}")
    max_abs = _num(ctl.get("max_abs"), "control.max_abs", positive=True)
    spec = {"node": ctl["node"], "dof": ctl.get("dof")} if "node" in ctl else ctl.get("dof")
    return _named_dof(spec, "control.dof", *where)[0], max_abs


def _record(case: dict, *where) -> dict[str, int]:
    """Extra dofs to report along the path: label -> index among the free dofs."""
    spec = case.get("record", [])
    if not isinstance(spec, list):
        raise InputError("record: expected a list of dofs such as 'end_rot' or {'node': i, 'dof': 'r'}")
    return dict(reversed(_named_dof(d, f"record[{i}]", *where)) for i, d in enumerate(spec))


def _waves(case: dict) -> tuple[range | None, bool]:
    """The harmonic check's wave numbers (None: no check) and whether it stops at the first load maximum."""
    spec = case.get("harmonics")
    if spec is None:
        return None, False
    if not isinstance(spec, dict) or set(spec) - {"n_max", "n_min", "until"} or "n_max" not in spec:
        raise InputError("harmonics: expected {'n_max': N} with optional 'n_min' (>= 2) and 'until'")
    lo, hi = spec.get("n_min", 2), spec["n_max"]
    for name, v in (("n_min", lo), ("n_max", hi)):
        if isinstance(v, bool) or not isinstance(v, int) or v < 2:
            raise InputError(f"harmonics.{name}: expected an integer >= 2, got {v!r}")
    if hi < lo:
        raise InputError(f"harmonics.n_max: must be >= n_min ({lo}), got {hi}")
    until = spec.get("until", "end")
    if until not in ("end", "first_max"):
        raise InputError(f"harmonics.until: expected 'end' or 'first_max', got {until!r}")
    return range(lo, hi + 1), until == "first_max"


def _yeoh(case: dict) -> tuple[float, ...] | None:
    """Optional Yeoh membrane law [C10, C20, C30] (MPa), C10 > 0: incompressible, or with a fourth
    entry, the bulk modulus K > 0 (MPa), nearly incompressible."""
    if "yeoh" not in case:
        return None
    c = case["yeoh"]
    if not isinstance(c, list) or len(c) not in (3, 4):
        raise InputError(f"yeoh: expected [C10, C20, C30] or [C10, C20, C30, K] in MPa, got {c!r}")
    law = (_num(c[0], "yeoh[0]", positive=True), _num(c[1], "yeoh[1]"), _num(c[2], "yeoh[2]"))
    return law + ((_num(c[3], "yeoh[3]", positive=True),) if len(c) == 4 else ())


def _layered(case: dict, law) -> bool:
    """Whether the rubber bends layer by layer ("bending": "layered", a Yeoh law needed) or
    linearly at its small-strain modulus ("linear", the default)."""
    bending = case.get("bending", "linear")
    if bending not in ("linear", "layered"):
        raise InputError(f"bending: expected 'linear' or 'layered', got {bending!r}")
    if bending == "layered" and law is None:
        raise InputError("bending: 'layered' needs a Yeoh law (key yeoh): a linear sheet bends linearly anyway")
    return bending == "layered"


def build(case: dict) -> tuple[ShellModel, float]:
    """Validate a case and build its model; returns (model, control max_abs)."""
    if not isinstance(case, dict):
        raise InputError("case: expected a JSON object")
    unknown = set(case) - _KEYS
    if unknown:
        raise InputError(f"{sorted(unknown)[0]}: unknown key")
    r0, z0 = _meridian(case)
    nseg = r0.size - 1
    t = _thickness(case, nseg)
    # a solid corner is no shell: its bending may follow another thickness than its stretching
    tb = _thickness(case, nseg, "bending_thickness") if "bending_thickness" in case else t
    shear = _shear(case, nseg)
    length = float(np.sum(np.hypot(np.diff(r0), np.diff(z0))))
    if t.max() > length:
        raise InputError(f"thickness: {t.max():g} mm exceeds the meridian's length ({length:g} mm): not a shell")
    E = _num(case.get("E"), "E", positive=True)
    nu = _num(case.get("nu"), "nu")
    if not -1.0 < nu < 0.5:
        raise InputError(f"nu: must lie in (-1, 0.5), got {nu}")
    k = case.get("subdivide", 1)
    if isinstance(k, bool) or not isinstance(k, int) or k < 1:
        raise InputError(f"subdivide: expected an integer >= 1, got {k!r}")
    ends = _edges(case, r0)
    springs = _springs(case, r0)
    if not any(1 in EDGES[e] for e in ends) and not springs[:, 1].any():
        raise InputError("edges: nothing holds the shell axially (give an end that holds z, or an axial spring)")
    dead, pres, on_skin = _loads(case, r0, ends[0])
    if not dead.any() and not pres.any():
        raise InputError("loads: the reference load is zero")
    r, z, te = _subdivide(r0, z0, t, k)
    tbe = np.repeat(tb, k)
    nn = r.size
    dead_full = np.zeros((nn, 3))
    dead_full[::k] = dead.reshape(-1, 3)  # loads sit on the meridian's own points
    held = list(EDGES[ends[0]]) + [3 * (nn - 1) + h for h in EDGES[ends[1]]]
    free = np.setdiff1d(np.arange(3 * nn), held)
    where = (ends[0], nseg, k, nn, free)
    ctl, max_abs = _control(case, *where)
    law = _yeoh(case)
    mesh = Mesh(r, z, te, E, nu, law, None if tb is t else tbe, np.repeat(shear, k) if shear.any() else None,
                _layered(case, law))
    waves, until_max = _waves(case)
    skin = 0.5 * te if on_skin else np.zeros(te.size)
    model = ShellModel(mesh, ends, springs, free, dead_full.ravel(), np.repeat(pres, k), skin, ctl,
                       waves, _record(case, *where), solver_options(case), until_max)
    return model, max_abs
