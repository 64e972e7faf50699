"""Linear apex stiffness of a spherical shell against Reissner (1946), and its mesh convergence."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse.linalg as sla

from gsgcad.mechanics.shell_model import build

from .shell_caps import cap_case

NU = 0.3
R_OVER_T = 1000.0  # t/R small: thin, and shallow where the point load acts


def _apex_stiffness(alpha: float, elements: int) -> float:
    """Apex force per apex deflection from one linear solve of the tangent at u = 0."""
    model, _ = build(cap_case(alpha, R_OVER_T, elements, NU, loads={"apex": -1.0}, max_abs=1.0))
    u = np.zeros(model.free.size)
    _, K = model.assemble(u, 0.0)
    du = sla.spsolve(K, model.load(u))
    return 1.0 / -du[model.control]


def _reissner() -> float:
    return 4.0 / (R_OVER_T * np.sqrt(3.0 * (1.0 - NU**2)))  # 4 E t^2 / (R sqrt(3(1 - nu^2))), E = t = 1


def test_apex_stiffness_matches_reissner_for_a_wide_cap():
    # the point load's bending decays over l = sqrt(Rt)/(3(1-nu^2))^(1/4) = 24.6 mm; the
    # clamped edge sits 16 l away (alpha = 0.4), where its effect on the apex is 0.2 %
    k = _apex_stiffness(0.4, 1600)
    assert k / _reissner() - 1 == pytest.approx(0.0, abs=0.003)


def test_apex_stiffness_converges_quadratically_with_the_mesh():
    ks = [_apex_stiffness(0.2, n) for n in (100, 200, 400)]
    d1, d2 = ks[0] - ks[1], ks[1] - ks[2]
    assert d1 > 0 and d2 > 0  # the coarse mesh is too stiff, monotonically
    assert d1 / d2 == pytest.approx(4.0, rel=0.15)  # error ~ h^2
    richardson = ks[2] - d2 / 3
    assert abs(ks[2] / richardson - 1) < 1e-3


def _linear(case: dict) -> tuple[np.ndarray, float]:
    """Nodal state (nn, 3) of the linear solution, and the control dof's value."""
    model, _ = build(case)
    u = np.zeros(model.free.size)
    _, K = model.assemble(u, 0.0)
    du = sla.spsolve(K, model.load(u))
    return model.full(du), float(du[model.control])


# (thickness, bending thickness): a plate's linear bending reads only the latter
PLATES = [(1.0, None), (0.25, 1.0)]


@pytest.mark.parametrize("t, t_bend", PLATES)
@pytest.mark.parametrize("edge, factor", [("clamped", 1.0), ("pinned", (5 + NU) / (1 + NU))])
def test_flat_plate_under_pressure_matches_kirchhoff(edge, factor, t, t_bend):
    # centre deflection w = factor * p a^4 / (64 D) (Timoshenko & Woinowsky-Krieger), D of a 1 mm plate
    a, p = 50.0, 1e-6
    r = np.linspace(0.0, a, 51)
    case = {"meridian": np.c_[r, 0 * r].tolist(), "thickness": t, "E": 1.0, "nu": NU,
            "edges": {"start": "apex", "end": edge}, "loads": {"pressure": p},
            "control": {"dof": "apex_z", "max_abs": 1.0}}
    if t_bend is not None:
        case["bending_thickness"] = [t_bend] * 50
    _, w = _linear(case)
    D = 1.0 / (12 * (1 - NU**2))
    assert w / (factor * p * a**4 / (64 * D)) - 1 == pytest.approx(0.0, abs=3e-4)


@pytest.mark.parametrize("t_bend", [None, 1.5])
def test_open_cylinder_under_internal_pressure_expands_by_the_membrane_hoop_strain(t_bend):
    # u_r = p R^2 / (E t) away from the free ends (no axial force), whatever the bending
    # thickness; internal pressure pushes to the right of an upward meridian, hence negative here
    R, L, p = 100.0, 200.0, 1e-6
    z = np.linspace(0.0, L, 101)
    case = {"meridian": np.c_[R + 0 * z, z].tolist(), "thickness": 1.0, "E": 1.0, "nu": NU,
            "edges": {"start": "roller", "end": "free"}, "loads": {"pressure": -p},
            "control": {"dof": "end_r", "max_abs": 1.0}}
    if t_bend is not None:
        case["bending_thickness"] = t_bend
    state, _ = _linear(case)
    middle = state[50]
    assert middle[0] / (p * R**2) - 1 == pytest.approx(0.0, abs=1e-4)
    assert state[-1, 1] == pytest.approx(-NU * p * R * L, rel=1e-3)  # Poisson shortening
