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


def _mindlin_edge_deflection(R: float, t: float, S: float, H: float = 1.0) -> float:
    """Radial deflection of a semi-infinite cylinder's free edge under a radial ring load H (per mm)
    with transverse shear stiffness S (Reissner-Mindlin, E = 1, nu = NU): M = D b', Q = S (w' + b),
    Q' = E t w / R^2, M' = Q; w, b ~ exp(mu x) with mu^4 - (k/S) mu^2 + k/D = 0, k = E t / R^2,
    the two decaying roots fitted to M(0) = 0, Q(0) = H."""
    D, k = t**3 / (12 * (1 - NU**2)), t / R**2
    root = np.sqrt(complex((k / S) ** 2 / 4 - k / D))
    mu = np.array([-np.sqrt(k / S / 2 + root), -np.sqrt(k / S / 2 - root)])
    b = (k / S - mu**2) / mu  # rotation per unit deflection of each root
    amp = np.linalg.solve(np.array([D * mu * b, S * (mu + b)]), [0.0, H])
    return abs(amp.sum().real)


def test_physical_transverse_shear_softens_a_thick_tube_as_reissner_mindlin_says():
    # R/t = 5: the edge's bending boundary layer is 1.7 t long, so shear adds 4.6 % to the edge
    # deflection (5/6 G t); the shell's own thin-shell error (hoop curvature from stretch, ~t/R)
    # is the same 0.6 % with or without shear, so their ratio is compared
    R, t, n = 5.0, 1.0, 200
    lam = (R**2 * t**2 / (3 * (1 - NU**2))) ** 0.25
    D = t**3 / (12 * (1 - NU**2))
    kirchhoff = _mindlin_edge_deflection(R, t, 1e8)
    assert kirchhoff * 2 * D / lam**3 == pytest.approx(1.0, rel=1e-6)  # the classical H / (2 beta^3 D)
    mindlin = _mindlin_edge_deflection(R, t, 5 / 6 * t / (2 * (1 + NU)))
    assert mindlin / kirchhoff - 1 > 0.04
    z = np.linspace(0.0, 12 * lam, n + 1)
    case = {"meridian": np.c_[R + 0 * z, z].tolist(), "thickness": t, "E": 1.0, "nu": NU,
            "edges": {"start": "free", "end": "clamped"}, "loads": {"rings": [{"node": 0, "fr": 1e-6}]},
            "control": {"dof": "start_r", "max_abs": 1.0}}
    w_k = _linear(case)[1] / 1e-6
    w_m = _linear(case | {"transverse_shear": "physical"})[1] / 1e-6
    assert w_k / kirchhoff - 1 == pytest.approx(0.0, abs=0.01)
    # -7e-4 (the t/R terms on the shear's share); no shear would be -4.4e-2, a factor 1 for 5/6 -7.3e-3
    assert (w_m / w_k) / (mindlin / kirchhoff) - 1 == pytest.approx(0.0, abs=2e-3)
