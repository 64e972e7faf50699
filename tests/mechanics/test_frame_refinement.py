"""Critical points are refined to the solver tolerance, not to a bracket: every
symmetry-breaking bifurcation on the perfect cosine beam's primary path (a symmetric path
that passes several of them, on both sides of zero load) against an independent solution of
its defining equations: equilibrium among mirror-symmetric states and a zero eigenvalue of
the tangent's antisymmetric block, solved by scipy's root finder with numpy's dense
eigenvalues from the refined point. (Bisection-like refinement stopped at ~1e-7 to 3e-6 on
the later ones, where the corrector turns singular as the branches cross.)"""

import numpy as np
import pytest
from scipy.optimize import fsolve

from gsgcad.mechanics.case import parse_case
from gsgcad.mechanics.continuation import trace
from gsgcad.mechanics.examples import cosine_beam
from gsgcad.mechanics.frame import FrameModel


def _dense(K):
    return K if isinstance(K, np.ndarray) else K.toarray()


def test_symmetry_breaking_bifurcations_meet_their_defining_equations():
    fc = parse_case(cosine_beam(32))
    model = FrameModel(fc)
    problem = model.problem()
    res = trace(problem, max_abs=fc.max_abs, switch=False)
    M = np.column_stack([problem.mirror(e) for e in np.eye(model.n)])
    w, V = np.linalg.eigh(0.5 * (M + M.T))
    S, T = V[:, w > 0.5], V[:, w < -0.5]  # symmetric and antisymmetric dof bases

    def equations(x):
        r, K = model.assemble(S @ x[:-1], x[-1])
        if not np.all(np.isfinite(r)):  # an element folded (a wild root-finder trial): far off
            return np.full(x.size, 1e6)
        ev = np.linalg.eigvalsh(T.T @ _dense(K) @ T)
        return np.r_[S.T @ r, ev[np.argmin(np.abs(ev))]]

    peak = np.max(np.abs(res.primary.lam))
    bifs = [c for c in res.primary.critical if c.kind == "bifurcation" and c.symmetry == "antisymmetric"]
    assert len(bifs) >= 4 and all(c.refined for c in bifs)
    for c in bifs:
        x, _, ier, msg = fsolve(equations, np.r_[S.T @ c.u, c.lam], xtol=1e-13, full_output=True)
        assert ier in (1, 3), msg  # converged (3: to the best xtol can give)
        # to 1e-9 of the path's load scale (the solver's tolerance is 1e-10 in its own
        # dimensionless units): relative to λ itself would ask more of points near zero load
        assert c.lam == pytest.approx(x[-1], rel=0.0, abs=1e-9 * peak)


def test_fine_meshes_refine_the_first_bifurcation_and_converge_as_h_squared():
    """Up to 2,000 elements (6,000 dofs, det K far from linear across a step) the first
    bifurcation is refined, and its load converges as n⁻² (differences falling 4× per
    halving): a refinement that gave up would leave a bracket-sized error instead."""
    from gsgcad.mechanics import analyze_frame

    lam = []
    for n in (500, 1000, 2000):
        first = analyze_frame(cosine_beam(n))["primary"]["bifurcations"][0]
        assert first["refined"] and first["mode"] == "antisymmetric"
        lam.append(first["load_factor"])
    d = -np.diff(lam)
    assert np.all(d > 0) and d[0] / d[1] == pytest.approx(4.0, rel=0.2)
