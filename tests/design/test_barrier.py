"""The energy barrier's quadrature (`design.barrier`) against the analysis's own barrier: the
trapezoid over the traced followed path's negative lobe (`analysis.metrics`)."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from gsgcad.analysis.palm import run_level
from gsgcad.analysis.palm_arch import arch_case
from gsgcad.design.arch_casadi import layout
from gsgcad.design.barrier import BRANCH, WHOLE, UNSTABLE, energy, gauss, lobe_states, node_keys, symmetric
from gsgcad.design.run import apply
from gsgcad.design.warm import guess_metrics, warm_start
from gsgcad.mechanics.case import parse_case
from gsgcad.mechanics.continuation import trace
from gsgcad.mechanics.frame import FrameModel


def test_gauss_rule_integrates_its_degree():
    x, w = gauss(3)
    assert w.sum() == pytest.approx(1.0)
    assert np.dot(w, x**5) == pytest.approx(1 / 6)  # exact to degree 2n − 1 on [0, 1]


def _lobe(spec):
    lay = layout(spec, 32)
    return lay, warm_start(spec, lay, {"point": {"trigger", "open", "barrier"}}, [])["point"]


@pytest.mark.parametrize("name, wall", [("gsg_paper", None), ("gsg_paper", 1.4), ("large_50", None)])
def test_warm_start_barrier_is_the_analysis_barrier(templates, name, wall):
    """The lobe's states are equilibria of the arch (residual at round-off), its unstable state lies
    on the symmetry-breaking branch the followed path takes, and the quadrature gives the analysis's
    barrier (cubic splines on the path's samples, one per branch) within 0.1 % at the same resolution
    (0.01-0.07 %; the trapezoid it replaced, 0.03-0.05 %)."""
    spec = templates[name] if wall is None else apply(templates[name], {"palm.wall_thickness": wall})
    lay, point = _lobe(spec)
    problem = FrameModel(parse_case(arch_case(spec, 32, "point"))).problem()
    for key, g in point.items():
        if key == UNSTABLE or key.startswith(BRANCH):
            r, _ = problem.assemble(g.u, g.lam)
            assert np.linalg.norm(r) < 1e-9 * point["open_bif"].lam
    assert not symmetric(point[UNSTABLE].u, lay)
    barrier = guess_metrics({"point": point}, lay)["energy_barrier_mJ"]
    assert barrier == pytest.approx(run_level(spec, "arch", 32, pressure=False).metrics["energy_barrier_mJ"], rel=1e-3)


@pytest.mark.parametrize("name", ["gsg_paper", "large_50"])
def test_lobe_starts_on_the_followed_path(templates, name):
    """On the templates the primary path (which a real palm leaves at the opening bifurcation)
    crosses zero more than a millimetre before the followed path does: the lobe is the followed one."""
    lay, point = _lobe(templates[name])
    primary = run_level(templates[name], "arch", 32, pressure=False).point["primary"]["path"]
    F, d = np.asarray(primary["load_factor"]), -np.asarray(primary["displacement"])
    i = int(np.flatnonzero((F[:-1] > 0) & (F[1:] <= 0))[0])
    assert point[UNSTABLE].travel(lay.control) - d[i + 1] > 1.0


def test_a_lobe_on_the_symmetric_path_is_its_area(templates):
    """The whole-lobe form (no branch piece): the paper template's primary path taken as the
    followed one gives the area of its own lobe, a cubic spline's through its traced samples from
    its zero crossing to the open state (their trapezoid is 0.6 % low: this lobe is long and curved)."""
    spec = templates["gsg_paper"]
    lay, point = _lobe(spec)
    fc = parse_case(arch_case(spec, 32, "point"))
    problem = FrameModel(fc).problem()
    primary = trace(problem, max_abs=fc.max_abs, switch=False).primary
    states = lobe_states(problem, primary, point["open"], None, lay, point["open_bif"].lam)
    assert set(states) == {UNSTABLE, *node_keys(WHOLE)} and all(sym for _, _, sym in states.values())
    d_open = point["open"].travel(lay.control)
    quadrature = energy(-states[UNSTABLE][1][lay.control], None, d_open, {WHOLE: [states[k][0] for k in node_keys(WHOLE)]})
    d, F = -primary.control, primary.lam
    i = int(np.flatnonzero((F[:-1] > 0) & (F[1:] <= 0) & (d[1:] < d_open))[-1])
    spline = CubicSpline(d[i:np.searchsorted(d, d_open) + 1], F[i:np.searchsorted(d, d_open) + 1])
    ends = [r for r in spline.roots() if d[i] <= r <= d_open]
    assert quadrature == pytest.approx(-spline.integrate(min(ends), max(ends)), rel=2e-3)
