"""Planar frames: the frame case JSON (DESIGN.md §5), its checks, the assembled model, and
``analyze_frame(case) -> answer``.

Units are the case's own (any consistent set); the answer's load factors scale the case's
reference loads. Dofs per node: x, y (translations) and r (rotation, rad, counter-clockwise).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from gsgcad.errors import InputError
from gsgcad.mechanics.arclength import _FLOOR, Point, Tangent
from gsgcad.mechanics.case import FrameCase, parse_case
from gsgcad.mechanics.continuation import Problem, TraceResult, trace
from gsgcad.mechanics.corotational import beam, pressure
from gsgcad.mechanics.critical import _BRACKET_ITER, _MAX_REFINE, _SECANT_REL, SymmetricPart
from gsgcad.mechanics.kernels import (CONVERGED, CONVERGED_UNTRUSTED, FAILED, FALLBACK, MERGED, SPLIT, STEP,
                                      STEP_FAILED, STEP_FALLBACK, UNTRUSTED, assemble_band, assemble_follower,
                                      correct_band, cuthill_mckee, ldl_band, refine_band, steps_band, zero_load_band)
from gsgcad.mechanics.linalg import _GROWTH, Band, Factor, SymBand, _band_lu, _general_band, band_layout, ldl_factor
from gsgcad.mechanics.symmetry import mirror_map

_FOLDED = 0.5 * np.pi  # rad: local element rotation beyond which a state is refused
_DENSE_MAX = 150  # free dofs up to which dense LAPACK beats sparse SuperLU (measured on 2 cores)
_ROWS = 64  # steps the compiled step loop records per call at most


def load_case(path: str) -> dict:
    """Read a frame case JSON file (InputError if unreadable or not JSON)."""
    try:
        with open(path, encoding="utf-8") as fh:
            return json.load(fh)
    except OSError as e:
        raise InputError(f"{path}: cannot read ({e.strerror})") from None
    except json.JSONDecodeError as e:
        raise InputError(f"{path}: not JSON ({e.msg} at line {e.lineno})") from None


@dataclass(frozen=True)
class _Scatter:
    """Where each element matrix entry goes in K's storage (dense flat, band in Fortran order,
    or CSC data)."""

    entries: np.ndarray  # positions in the (m*36) flattened element matrices that are free-free
    target: np.ndarray  # their positions in K's storage
    size: int
    indices: np.ndarray | None  # CSC structure (None: dense)
    indptr: np.ndarray | None
    keys: np.ndarray | None  # sorted col * n + row of the CSC entries
    band: tuple[int, int] | None = None  # (kl, rows of ab) when K is stored as a Band
    at: np.ndarray | None = None  # band positions of the CSC entries


def _numbering(case: FrameCase) -> np.ndarray:
    """Free-dof index of every (node, dof), −1 if fixed; nodes in reverse Cuthill–McKee
    order so that K is banded whatever the case's node numbering (scipy's reverse_cuthill_mckee,
    compiled: kernels.cuthill_mckee, without building the graph's sparse matrix)."""
    nn = len(case.nodes)
    a, b = case.conn[:, 0], case.conn[:, 1]
    keys = np.sort(np.r_[a * nn + b, b * nn + a])  # the node graph's CSR pattern, built directly (no COO)
    keys = keys[np.r_[True, keys[1:] != keys[:-1]]]  # np.unique's result, without its dispatch
    indptr = np.searchsorted(keys // nn, np.arange(nn + 1)).astype(np.int32)
    ind = (keys % nn).astype(np.int32)
    degree = np.diff(indptr).astype(np.int32)
    rows = keys // nn
    degree[rows[ind == rows]] += 1  # scipy counts a node's own entry twice (none: no element joins a node to itself)
    order = cuthill_mckee(ind, indptr, degree, np.argsort(degree).astype(np.int32))
    dof = -np.ones((nn, 3), dtype=int)
    free = ~case.fixed[order]
    dof[order[:, None].repeat(3, 1)[free], np.nonzero(free)[1]] = np.arange(np.count_nonzero(free))
    return dof


def _scatter(edofs: np.ndarray, n: int, dense: bool) -> _Scatter:
    rows = np.repeat(edofs, 6, axis=1).ravel()
    cols = np.tile(edofs, (1, 6)).ravel()
    ok = (rows >= 0) & (cols >= 0)
    entries = np.flatnonzero(ok)
    rows, cols = rows[ok], cols[ok]
    diag = np.arange(n)  # keep the diagonal in the pattern (springs, nodes without elements)
    if dense:
        return _Scatter(entries, rows * n + cols, n * n, None, None, None)
    keys = np.unique(np.r_[cols * n + rows, diag * n + diag])
    indices, indptr = (keys % n).astype(np.int32), np.searchsorted(keys // n, np.arange(n + 1)).astype(np.int32)
    layout = band_layout(keys % n, keys // n, n)
    if layout is not None:  # assembled straight into LAPACK band storage: no sparse matrix per call
        kl, ld = layout
        return _Scatter(entries, cols * ld + 2 * kl + rows - cols, n * ld, indices, indptr, keys, layout,
                        (keys // n) * ld + 2 * kl + keys % n - keys // n)
    return _Scatter(entries, np.searchsorted(keys, cols * n + rows), keys.size, indices, indptr, keys)


class FrameModel:
    """The assembled frame: residual, tangent and load on its free dofs."""

    def __init__(self, case: FrameCase):
        self.case = case
        self.dof = _numbering(case)
        self.n = int(self.dof.max()) + 1
        c = case.conn
        self.edofs = np.hstack((self.dof[c[:, 0]], self.dof[c[:, 1]]))
        X = case.nodes
        self.d0 = X[c[:, 1]] - X[c[:, 0]]
        self.L0 = np.hypot(self.d0[:, 0], self.d0[:, 1])
        self.EA = case.E * case.A
        self.EI = case.E * case.I
        self.dense = self.n <= _DENSE_MAX
        sdof = self.dof[case.spring_node, case.spring_dof]
        self.spring_dof, self.spring_k = sdof, case.spring_k
        f0 = np.zeros(self.n)
        dead = ~case.load_follower
        np.add.at(f0, self.dof[case.load_node[dead], 0], case.load_f[dead, 0])
        np.add.at(f0, self.dof[case.load_node[dead], 1], case.load_f[dead, 1])
        np.add.at(f0, self.dof[case.load_node[dead], 2], case.load_f[dead, 2])
        self.f_dead = f0
        fol = case.load_follower
        self.fol_node, self.fol_f = case.load_node[fol], case.load_f[fol]
        self.fol_dofs = self.dof[self.fol_node]  # (k, 3): x, y, r of each follower load's node
        self.q = case.q
        self.q_el = np.flatnonzero(self.q)
        self.symmetric = self.fol_node.size == 0 and self.q_el.size == 0
        # the compiled path: a symmetric tangent (no follower loads) assembled straight into
        # symmetric band storage and factorised by L·D·Lᵀ (kernels.py)
        e = np.where(self.edofs >= 0, self.edofs, -1).max(axis=1)
        lo = np.where(self.edofs >= 0, self.edofs, self.n).min(axis=1)
        kl = int(np.max(np.where(e >= 0, e - lo, 0), initial=0))
        self.band_kl = kl if band_layout(np.array([kl]), np.array([0]), self.n) is not None else None
        self.sym_kl = self.band_kl if self.symmetric else None
        if self.band_kl is not None:
            self._edofs_c = np.ascontiguousarray(self.edofs, dtype=np.int64)
            self._d0_c = np.ascontiguousarray(self.d0, dtype=float)
            self._spring_dof_c = np.ascontiguousarray(sdof, dtype=np.int64)
            self._spring_k_c = np.ascontiguousarray(self.spring_k, dtype=float)
            self._q_c = np.ascontiguousarray(self.q, dtype=float)
            self._fol_dofs_c = np.ascontiguousarray(self.fol_dofs.reshape(-1, 3), dtype=np.int64)
            self._fol_f_c = np.ascontiguousarray(self.fol_f.reshape(-1, 3), dtype=float)
            # the model's arguments that open every correct_band / refine_band call, built once
            self._band_args = (self._d0_c, self.L0, self.EA, self.EI, self._edofs_c, self.sym_kl,
                               self._spring_dof_c, self._spring_k_c, _FOLDED, self.f_dead, _GROWTH)
        self._no_perm, self._no_sgn = np.zeros(0, dtype=np.int64), np.zeros(0)
        self._no_targets = np.zeros((0, self.n)), np.zeros(0)
        self._step_for = self._targets_for = None  # _step_compiled's arguments of the current trace
        self._mirror = mirror_map(case, self.dof)
        if self._mirror is not None:  # the mirror as arrays: mirror(v)[i] = sgn[i]·v[perm[i]]
            self._mirror_arrays = (self._mirror.perm.astype(np.int64), self._mirror.sgn)

    # the numpy path's storage maps, built on first use (the compiled path needs none)
    @cached_property
    def sc(self) -> _Scatter:
        return _scatter(self.edofs, self.n, self.dense)

    @cached_property
    def band_sc(self) -> _Scatter:
        """The band storage's CSC pattern (the compiled follower path's pivot-free index reads it)."""
        sc = _scatter(self.edofs, self.n, dense=False)
        if sc.band != (self.band_kl, 3 * self.band_kl + 1):
            raise AssertionError("band layout of the pattern differs from the compiled assembly's")
        return sc

    @cached_property
    def diag_pos(self) -> np.ndarray:
        return self._positions(np.arange(self.n), np.arange(self.n))

    @cached_property
    def spring_pos(self) -> np.ndarray:
        return self.diag_pos[self.spring_dof]

    def _positions(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """Storage positions of K entries (rows, cols) that are in the pattern."""
        n = self.n
        if self.dense:
            return rows * n + cols
        pos = np.searchsorted(self.sc.keys, cols * n + rows)
        if not np.array_equal(self.sc.keys[np.minimum(pos, self.sc.keys.size - 1)], cols * n + rows):
            raise AssertionError("K entry outside the element pattern")
        return pos if self.sc.band is None else self.sc.at[pos]

    def element_dofs(self, u: np.ndarray) -> np.ndarray:
        """(m, 6) element dofs from the free-dof vector (fixed dofs are zero)."""
        ue = np.append(u, 0.0)  # index −1 reads the appended zero
        return ue[self.edofs]

    def _matrix(self, data: np.ndarray):
        if self.dense:
            return data.reshape(self.n, self.n)
        if self.sc.band is not None:
            return Band(data.reshape(self.n, self.sc.band[1]).T, self.sc.band[0], self.sc.indices, self.sc.indptr,
                        self.sc.at)
        return sp.csc_matrix((data, self.sc.indices, self.sc.indptr), shape=(self.n, self.n))

    def _scatter_vec(self, fe: np.ndarray) -> np.ndarray:
        e = self.edofs.ravel()
        ok = e >= 0
        return np.bincount(e[ok], weights=fe.ravel()[ok], minlength=self.n)

    def assemble(self, u: np.ndarray, lam: float):
        """r = f_int(u) − λ f_ext(u) and K = ∂r/∂u."""
        if self.sym_kl is not None:
            return self._assemble_compiled(u, lam)
        if self.band_kl is not None:
            return self._assemble_follower(u, lam, True)[:2]
        pe = self.element_dofs(u)
        fe, ke, (_, M1, M2) = beam(self.d0, self.L0, self.EA, self.EI, pe)
        k3 = 6.0 * self.EI / self.L0  # local rotations θ1 = (2M1 − M2)/k3, θ2 = (2M2 − M1)/k3
        if max(np.max(np.abs(2 * M1 - M2) / k3), np.max(np.abs(2 * M2 - M1) / k3)) > _FOLDED:
            # a beam element bent through more than a right angle is outside its theory (or
            # crushed through zero length): no equilibrium to report here
            return np.full(self.n, np.nan), self._matrix(np.zeros(self.sc.size))
        if self.q_el.size:
            fq, kq = pressure(self.d0[self.q_el], self.q[self.q_el], pe[self.q_el])
            fe = fe.copy()
            fe[self.q_el] -= lam * fq
            ke[self.q_el] -= lam * kq
        r = self._scatter_vec(fe)
        data = np.bincount(self.sc.target, weights=ke.reshape(-1)[self.sc.entries], minlength=self.sc.size)
        if self.spring_dof.size:
            np.add.at(r, self.spring_dof, self.spring_k * u[self.spring_dof])
            np.add.at(data, self.spring_pos, self.spring_k)
        r -= lam * (self.f_dead + self._follower(u)[0])
        if self.fol_node.size:
            _, dfx, dfy = self._follower(u)
            rot = self.fol_dofs[:, 2]
            for rows, d in ((self.fol_dofs[:, 0], dfx), (self.fol_dofs[:, 1], dfy)):
                ok = (rows >= 0) & (rot >= 0)
                np.add.at(data, self._positions(rows[ok], rot[ok]), -lam * d[ok])
        return r, self._matrix(data)

    def _assemble_compiled(self, u: np.ndarray, lam: float):
        r = np.zeros(self.n)
        ab = np.zeros((self.sym_kl + 1, self.n))
        ok = assemble_band(self._d0_c, self.L0, self.EA, self.EI, self._edofs_c, np.ascontiguousarray(u, dtype=float),
                           self.sym_kl, self._spring_dof_c, self._spring_k_c, _FOLDED, r, ab)
        if not ok:  # an element bent through more than a right angle (see assemble)
            return np.full(self.n, np.nan), SymBand(np.zeros_like(ab), self.sym_kl)
        r -= lam * self.f_dead
        return r, SymBand(ab, self.sym_kl)

    def _assemble_follower(self, u: np.ndarray, lam: float, want_k: bool):
        """(r, K as a Band, f_ext) of a frame with follower loads, compiled (kernels.assemble_follower)."""
        kl = self.band_kl
        r, f = np.zeros(self.n), np.zeros(self.n)
        abT = np.zeros((self.n, 3 * kl + 1) if want_k else (0, 0))
        ok = assemble_follower(self._d0_c, self.L0, self.EA, self.EI, self._edofs_c, np.ascontiguousarray(u, dtype=float),
                               float(lam), kl, self._spring_dof_c, self._spring_k_c, _FOLDED, self.f_dead, self._q_c,
                               self._fol_dofs_c, self._fol_f_c, want_k, r, abT, f)
        if not ok:  # an element bent through more than a right angle (see assemble)
            r[:], abT[:] = np.nan, 0.0
        sc = self.band_sc
        K = Band(abT.T, kl, sc.indices, sc.indptr, sc.at) if want_k else None
        return r, K, f

    def _mirror_of(self, project):
        """(perm, sgn) of the compiled kernels' projection, or None if they cannot apply it."""
        if project is None:
            return self._no_perm, self._no_sgn
        if isinstance(project, SymmetricPart) and project.mirror is self._mirror:
            return self._mirror_arrays
        return None

    def _correct_compiled(self, arc, base, t, h, u, lam, tol, max_iter, project=None):
        """Arc.correct's Newton loop in one compiled call (kernels.correct_band)."""
        mirror = self._mirror_of(project)
        if mirror is None:
            return NotImplemented
        out = correct_band(*self._band_args, base.u, float(base.lam), t.u, float(t.lam), float(h), u, lam,
                           arc.w2, float(arc.c2), arc.tw, float(tol), int(max_iter), _FLOOR, *mirror)
        if out[0] == UNTRUSTED:
            return NotImplemented  # the Python loop redoes it with pivoted solves where needed
        arc.factorizations += out[7]
        return self._point(out, project is None)

    def _refine_compiled(self, arc, base, t, a, b, s0, project):
        """critical._refine_secant's loop in one compiled call (kernels.refine_band): (h, point,
        bracket indices, refined, split) or NotImplemented (the Python loop then does it)."""
        mirror = self._mirror_of(project)
        if mirror is None:
            return NotImplemented
        (ha, pa), (hb, pb) = a, b
        code, h, out, na, nb, refined, facts = refine_band(
            *self._band_args, base.u, float(base.lam), float(base.F.logdet), t.u, float(t.lam),
            float(s0), float(ha), pa.u, float(pa.lam), pa.neg, float(pa.F.logdet), float(pa.F.sign),
            float(hb), pb.u, float(pb.lam), pb.neg, float(pb.F.logdet), float(pb.F.sign),
            arc.w2, float(arc.c2), arc.tw, float(arc.tol), int(arc.max_iter), _FLOOR, *mirror,
            _BRACKET_ITER, _MAX_REFINE, _SECANT_REL)
        arc.factorizations += facts
        if code == FALLBACK:
            return NotImplemented
        return h, self._point(out, project is None), (na, nb), refined, code == SPLIT

    def _step_compiled(self, arc, cur, merge, rules, room, switch):
        """continuation._Tracer.run's steps without events and the attempts after them in one
        compiled call (kernels.steps_band; Problem.stepper); NotImplemented if the problem's
        corrector is not this model's (the Python loop then calls that one)."""
        if arc.p.corrector != self._correct_compiled:
            return (), NotImplemented
        mirror_test = cur.branch != 0 and self._mirror is not None
        perm, sgn = self._mirror_arrays if mirror_test else (self._no_perm, self._no_sgn)
        key = self._step_for
        if key is None or key[0] is not arc or key[1] is not rules or key[2] != arc.c2:
            # the arguments fixed for a whole trace, built once (the objects kept: no reused ids)
            self._step_for = key = (arc, rules, arc.c2, (
                arc.w2, float(arc.c2), arc.tw, float(arc.tol), int(arc.max_iter), _FLOOR, self._no_perm,
                self._no_sgn, rules["cos_max"], rules["cos_slack"], float(rules["min_step"]),
                float(rules["big_first"]), float(rules["multiple_h"]), rules["asymmetric"]))
        if merge and (self._targets_for is None or self._targets_for[0] is not merge):  # one list per run
            self._targets_for = (merge, (np.array([x.u for _, x in merge]),
                                         np.array([x.lam for _, x in merge], dtype=float)))
        targets = self._targets_for[1] if merge else self._no_targets
        p, t = cur.p, cur.t
        code, j, h, asym, facts, out, tu, tlam, k, ru, rlam, rneg, rlogdet, rsign, rs, last, cu, cl, s = steps_band(
            *self._band_args, p.u, float(p.lam), p.neg, t.u, float(t.lam), float(cur.h), float(cur.asym), *key[3],
            mirror_test, perm, sgn, *targets, float(cur.s), int(rules["control"]), float(rules["max_abs"]),
            int(min(room, _ROWS)), bool(switch and mirror_test), float(rules["predictor_error"]),
            int(rules["target_iter"]), float(rules["max_step"]))
        arc.factorizations += facts
        # the recorded steps' states: only their index is read (Factor without solves), but the
        # last one's, the cursor's point, is the full converged point
        rows = [(float(rs[i]), Point(ru[i], float(rlam[i]), Factor(None, float(rlogdet[i]), False, float(rsign[i]),
                                                                   negative=int(rneg[i])), self.f_dead))
                for i in range(k - 1)]
        if k:
            rows.append((float(rs[k - 1]), self._point(last, True)))
            cur.p, cur.t, cur.s = rows[-1][1], Tangent(cu, float(cl)), float(s)
        cur.h, cur.asym = h, asym
        if code == STEP:
            return rows, ("step", self._point(out, True), Tangent(tu, float(tlam)))
        if code == MERGED:
            return rows, ("merged", merge[j][0])
        if code == STEP_FALLBACK:
            return rows, NotImplemented  # an untrusted factor: the Python loop redoes this attempt
        if code == STEP_FAILED:
            return rows, ("failed", out[0] != FAILED)
        return rows, None  # room used up, or the control passed max_abs

    def _zero_load_compiled(self, arc, base, t, h, end):
        """critical.zero_load's search in one compiled call (kernels.zero_load_band); NotImplemented
        if the problem's corrector is not this model's (as _step_compiled)."""
        if arc.p.corrector != self._correct_compiled:
            return NotImplemented
        found, hz, out, facts = zero_load_band(
            *self._band_args, base.u, float(base.lam), t.u, float(t.lam), float(h), end.u, float(end.lam), arc.w2,
            float(arc.c2), arc.tw, float(arc.tol), int(arc.max_iter), _FLOOR, self._no_perm, self._no_sgn, _MAX_REFINE)
        if not found:
            return NotImplemented  # unresolved or an untrusted factor: the Python loop redoes (and reports) it
        arc.factorizations += facts
        return hz, self._point(out, True)

    def _point(self, out, unprojected: bool) -> Point:
        """The converged Point of a compiled corrector result (None if it failed); with the
        corrector's own K⁻¹f (``Point.v``) if its solves were not projected and its factor is
        the L·D·Lᵀ that later solves use."""
        status, u, lam, ab, neg, logdet, sign, it, first, K, x = out
        if status == CONVERGED_UNTRUSTED:  # later solves with this state's K: pivoted (linalg._factor_symband)
            P = _band_lu(_general_band(SymBand(K, self.sym_kl)), self.sym_kl, None)
            F = Factor(P.solve, logdet, False, sign, negative=neg)
        elif status == CONVERGED:
            F = ldl_factor(ab, self.sym_kl, neg, logdet, sign)
            if unprojected:  # contiguous: a strided BLAS dot sums in another order
                return Point(u, float(lam), F, self.f_dead, it, float(first), np.ascontiguousarray(x[:, 1]))
        else:
            return None
        return Point(u, float(lam), F, self.f_dead, it, float(first))  # f: read only, shared

    def _follower(self, u: np.ndarray):
        """Follower nodal loads R(θ)·f0 on free dofs and ∂(fx, fy)/∂θ of each load."""
        out = np.zeros(self.n)
        if not self.fol_node.size:
            return out, None, None
        ue = np.append(u, 0.0)
        th = ue[self.fol_dofs[:, 2]]
        c, s = np.cos(th), np.sin(th)
        fx = c * self.fol_f[:, 0] - s * self.fol_f[:, 1]
        fy = s * self.fol_f[:, 0] + c * self.fol_f[:, 1]
        for k, comp in ((0, fx), (1, fy), (2, self.fol_f[:, 2])):
            d = self.fol_dofs[:, k]
            ok = d >= 0
            np.add.at(out, d[ok], comp[ok])
        return out, -fy, fx

    def load(self, u: np.ndarray) -> np.ndarray:
        """f_ext(u): dead loads, follower loads and pressures (per unit load factor)."""
        if self.sym_kl is None and self.band_kl is not None:
            return self._assemble_follower(u, 0.0, False)[2]
        f = self.f_dead + self._follower(u)[0]
        if self.q_el.size:
            fq, _ = pressure(self.d0[self.q_el], self.q[self.q_el], self.element_dofs(u)[self.q_el])
            fe = np.zeros((self.L0.size, 6))
            fe[self.q_el] = fq
            f = f + self._scatter_vec(fe)
        return f

    def problem(self) -> Problem:
        """The continuation problem. Step lengths: root-mean-square translation over a
        characteristic length (the control's max_abs, or the structure's size if the control
        is a rotation), so that a finer mesh follows the same path in the same steps;
        rotations stay out of the step length. Newton converges on the largest translation
        (same length) and rotation (radians)."""
        case = self.case
        size = case.max_abs if case.control_dof < 2 else float(np.ptp(case.nodes, axis=0).max())
        free = self.dof[:, :2][self.dof[:, :2] >= 0]
        tol_scale = np.ones(self.n)
        tol_scale[free] = 1.0 / size
        scale = np.zeros(self.n)
        scale[free] = 1.0 / (size * np.sqrt(free.size))
        e = np.where(self.edofs >= 0, self.edofs, -1)
        lo = np.where(self.edofs >= 0, self.edofs, self.n).min(axis=1)
        return Problem(
            n=self.n,
            assemble=self.assemble,
            load=self.load,
            control=int(self.dof[case.control_node, case.control_dof]),
            scale=scale,
            mirror=self._mirror,
            bandwidth=int(np.max(e.max(axis=1) - lo)),
            symmetric=self.symmetric,
            tol_scale=tol_scale,
            corrector=self._correct_compiled if self.sym_kl is not None else None,
            refiner=self._refine_compiled if self.sym_kl is not None else None,
            stepper=self._step_compiled if self.sym_kl is not None else None,
            zero_loader=self._zero_load_compiled if self.sym_kl is not None else None,
            refine="secant",
        )


def _critical_json(c) -> dict:
    return {"kind": c.kind, "load_factor": c.lam, "displacement": c.control, "mode": c.symmetry,
            "refined": c.refined, "switched": c.switched, "arc_length": c.s}


def _path_json(path) -> dict:
    return {
        "limit_points": [_critical_json(c) for c in path.limit_points],
        "bifurcations": [_critical_json(c) for c in path.bifurcations],
        "path": {"load_factor": path.lam.tolist(), "displacement": path.control.tolist(),
                 "stable": (path.index == 0).tolist(), "branch": path.branch.tolist()},
    }


def answer_json(res: TraceResult, elements: int, n: int, wall: float, record: dict[str, int] | None = None) -> dict:
    """The DESIGN.md §5 answer from a trace. `record` names free dofs (label -> index into u) whose
    values the answer also gives along the followed path and at each stable state."""
    out = {"status": res.status, "message": res.message}
    out.update(_path_json(res.followed))
    out["stable_states"] = [{"load_factor": e.lam, "displacement": e.control} for e in res.stable_states]
    if record:
        out["path"]["record"] = {k: res.followed.states[:, i].tolist() for k, i in record.items()}
        for st, e in zip(out["stable_states"], res.stable_states):
            st["record"] = {k: float(e.u[i]) for k, i in record.items()}
    out["primary"] = _path_json(res.primary) | {"status": res.primary.status}
    out["model"] = {"elements": elements, "dofs": n, "wall_time_s": wall, "tolerance": res.tol,
                    "steps": res.steps, "factorizations": res.factorizations}
    return out


def analyze_frame(case: dict) -> dict:
    """Equilibrium path of a frame case (DESIGN.md §5); InputError for a bad case."""
    t0 = time.perf_counter()
    fc = parse_case(case)
    model = FrameModel(fc)
    _check_mechanism(model)
    try:
        res = trace(model.problem(), max_abs=fc.max_abs, **fc.solver)
    except ValueError as e:
        raise InputError(f"case: {e}") from None
    record = {f"{node}.{'xyr'[dof]}": int(model.dof[node, dof]) for node, dof in fc.record}
    return answer_json(res, len(fc.conn), model.n, time.perf_counter() - t0, record)


def _check_mechanism(model: FrameModel) -> None:
    """Refuse a case whose supports, elements and springs leave a rigid-body or internal
    mechanism. Judged on the same frame with every element and spring of unit strength
    (EA/L0 = 12 EI/L0³ = 1, rotations in units of the mean element length), so that a very
    soft but real spring or a very slender element is not taken for a mechanism."""
    from scipy.sparse.linalg import splu

    case = model.case
    Lc = float(np.mean(model.L0))
    unit_k = np.where(case.spring_dof == 2, Lc * Lc, 1.0) * (case.spring_k > 0)
    if model.band_kl is not None:
        # the same test in band storage (compiled assembly, L·D·Lᵀ: the unit-strength K is
        # positive semi-definite, so pivot-free elimination is stable and its pivots are LU's)
        n, kl = model.n, model.band_kl
        d = np.ones(n)
        d[model.dof[:, 2][model.dof[:, 2] >= 0]] = 1.0 / Lc
        r, ab = np.zeros(n), np.zeros((kl + 1, n))
        assemble_band(model._d0_c, model.L0, model.L0.copy(), model.L0**3 / 12.0, model._edofs_c, np.zeros(n), kl,
                      model._spring_dof_c, unit_k, np.inf, r, ab)
        for k in range(kl + 1):
            ab[k, : n - k] *= d[k:] * d[: n - k]
        zero = ldl_band(ab, kl)[3]
        piv = np.zeros(1) if zero else np.abs(ab[0])
        if piv.min() <= 1e-10 * piv.max():
            raise InputError("case: the structure is a mechanism (supports, elements and springs leave a free motion)")
        return
    unit = FrameModel(replace(
        case, E=np.ones_like(case.E), A=model.L0, I=model.L0**3 / 12.0,
        spring_k=unit_k,
        q=np.zeros_like(case.q), load_follower=np.zeros_like(case.load_follower),
    ))
    d = np.ones(model.n)
    d[unit.dof[:, 2][unit.dof[:, 2] >= 0]] = 1.0 / Lc
    D = sp.diags(d)
    K = unit.assemble(np.zeros(unit.n), 0.0)[1]
    K = (D @ sp.csc_matrix(K.tocsc() if isinstance(K, (Band, SymBand)) else K) @ D).tocsc()
    try:
        piv = np.abs(splu(K).U.diagonal())
    except RuntimeError:  # exactly singular
        piv = np.zeros(1)
    if piv.min() <= 1e-10 * piv.max():
        raise InputError("case: the structure is a mechanism (supports, elements and springs leave a free motion)")
