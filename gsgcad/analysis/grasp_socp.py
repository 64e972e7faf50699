"""The grasp's force balance as a second-order cone program (cvxpy): the largest load that contact
forces inside their friction cones can hold, with each finger's normal forces limited by the moment
its root can give. Forces N, lengths mm, moments N·mm.

For contact c with the object's outward normal n_c and tangents t1, t2, the force on the object is
f_c = -N_c n_c + T_c1 t1 + T_c2 t2 with N_c >= 0 and |T_c| <= mu N_c (Coulomb cone). The object is
in equilibrium under all f_c, a fixed load and s times a load direction, forces and moments about its
centre; finger i allows sum over its contacts of arm_c N_c <= M_i. The answer is the largest s.

Palm contacts push but take no friction: with friction, a cone at the rim would let a slippery-enough
object wedge into the palm and hold with no finger at all, while pulled away it only leaves the palm.
"""

from __future__ import annotations

import warnings

import cvxpy as cp
import numpy as np

from gsgcad.analysis.contact import Contact
from gsgcad.errors import AnalysisError

HOLD_TOL = 1e-6  # relative residual an "almost solved" answer must meet to be taken (`_holds`)
ARM_FLOOR = 1.0  # mm: a contact whose normal force hardly opens its finger (arm below this) is
#                  limited as if its arm were this; a rigid lever would carry it without bound.


def _tangents(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    e = np.eye(3)[int(np.argmin(np.abs(n)))]
    t1 = np.cross(n, e)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def max_load(contacts: tuple[Contact, ...], moment_limits: dict[int, float], friction: float,
             direction: np.ndarray, fixed: np.ndarray, centre: np.ndarray) -> float:
    """Largest s >= 0 (N) such that the contacts hold the load s·direction + fixed (N) applied at
    `centre` (mm). `moment_limits` maps finger index to its root moment M_i (N·mm); palm contacts
    (body -1) are unlimited in normal force. 0.0 if even the fixed load cannot be held."""
    if not contacts:
        return 0.0
    # the program is assembled as matrices (one cone constraint for all contacts): building it
    # contact by contact as cvxpy expressions cost ~10x the solve
    normal = np.array([c.normal for c in contacts])
    t1, t2 = map(np.array, zip(*(_tangents(n) for n in normal)))
    arm = np.array([c.point for c in contacts]) - centre
    columns = (-normal, t1, t2)                                   # force on the object per N, T1, T2
    F = np.hstack([d.T for d in columns])
    M = np.hstack([np.cross(arm, d).T for d in columns])
    mu = np.array([friction if c.body >= 0 else 0.0 for c in contacts])
    m = len(contacts)
    x = cp.Variable(3 * m)
    s = cp.Variable(nonneg=True)
    N, T = x[:m], cp.vstack([x[m:2 * m], x[2 * m:]])
    cons = [N >= 0, cp.SOC(cp.multiply(mu, N), T, axis=0),
            F @ x + s * direction + fixed == 0, M @ x == 0]
    fingers = sorted(i for i in moment_limits if any(c.body == i for c in contacts))
    limits = None
    if fingers:
        limits = (np.array([[max(c.arm, ARM_FLOOR) if c.body == i else 0.0 for c in contacts] for i in fingers]),
                  np.array([moment_limits[i] for i in fingers]))
        cons.append(limits[0] @ N <= limits[1])
    problem = cp.Problem(cp.Maximize(s), cons)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # "may be inaccurate": judged below, not by the warning
        problem.solve(solver=cp.CLARABEL)
    if problem.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        return 0.0
    almost = problem.status == cp.OPTIMAL_INACCURATE and _holds(x.value, s.value, F, M, mu, limits, direction, fixed)
    if problem.status != cp.OPTIMAL and not almost:
        raise AnalysisError(f"grasp force balance: solver ended {problem.status}")
    return float(s.value)


def _holds(x: np.ndarray, s: float, F: np.ndarray, M: np.ndarray, mu: np.ndarray, limits, direction: np.ndarray,
           fixed: np.ndarray) -> bool:
    """Whether a solution Clarabel calls only almost solved (its duality gap stalled just above
    its 1e-8, under its reduced 5e-5: seen with three symmetric contacts, whose moment rows are
    nearly dependent) is a grasp: force and moment balance, friction cones and finger limits hold
    to HOLD_TOL of the load. A feasible s can only be below the largest, by at most that gap."""
    m = len(mu)
    N, T = x[:m], np.stack([x[m:2 * m], x[2 * m:]])
    scale = max(abs(s), float(np.linalg.norm(fixed)), 1e-9)
    ok = (np.linalg.norm(F @ x + s * direction + fixed) <= HOLD_TOL * scale
          and np.linalg.norm(M @ x) <= HOLD_TOL * scale * max(1.0, float(np.abs(M).max()))
          and np.all(N >= -HOLD_TOL * scale)
          and np.all(np.linalg.norm(T, axis=0) <= mu * N + HOLD_TOL * scale))
    if limits is not None:
        L, lim = limits
        ok = ok and bool(np.all(L @ N <= lim * (1 + HOLD_TOL)))
    return bool(ok)
