"""The compiled axisymmetric shell element (shell_kernels) against independent evaluations: the
harmonic expansion by director calculus at n = 0, and a rubber energy from 3D vectors."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gsgcad.mechanics.continuation import trace
from gsgcad.mechanics.shell import _problem
from gsgcad.mechanics.shell_element import AXI, Mesh, axisymmetric_terms, energy_terms, pressure_terms
from gsgcad.mechanics.shell_model import build

from .shell_caps import cap_case
from .test_shell_element import _energy_3d, _loaded_cap

YEOH = (0.1, 0.02, 0.003)  # C10, C20, C30 (MPa)


@pytest.mark.parametrize("yeoh, on, bending", [(None, "mid", "linear"), (list(YEOH), "mid", "linear"),
                                               (list(YEOH), "skin", "linear"), (list(YEOH), "mid", "layered")])
def test_compiled_element_equals_the_director_calculus_expansion_at_n0(yeoh, on, bending):
    # shell_element.energy_terms / pressure_terms expand the strains by perturbed 3-vectors for
    # any wave number; the kernel differentiates the five n = 0 strains in closed form
    case = _loaded_cap() | ({"yeoh": yeoh, "bending": bending} if yeoh else {})
    case["loads"]["pressure_on"] = on
    model, _ = build(case)
    assert np.any(model.skin) == (on == "skin") and model.mesh.layered == (bending == "layered")
    rng = np.random.default_rng(7)
    for _ in range(3):
        state = model.full(rng.normal(size=model.free.size) * 0.3)
        got = axisymmetric_terms(model.mesh, state, model.pressure, model.skin)
        want = energy_terms(model.mesh, state, 0) + pressure_terms(model.mesh, state, model.pressure, 0, model.skin)
        for a, b in zip(got, want):
            assert np.abs(a - b).max() <= 1e-12 * np.abs(b).max()


_LAYERS = ((-np.sqrt(0.6), 5 / 9), (0.0, 8 / 9), (np.sqrt(0.6), 5 / 9))


def _yeoh_density(mesh: Mesh, e: int):
    """Energy per reference area of the eight strains: the incompressible Yeoh sheet (C = I + 2E
    in the surface, I1 = tr C + 1 / det C, t0 W(I1 - 3)), with linear bending, or (mesh.layered)
    integrated through the thickness at three layers' Green strains E + zeta K; and the linear
    transverse shear."""
    c = mesh.material()[e]
    t = mesh.t[e]
    half = np.sqrt(3 * c[3, 3] / c[0, 0])  # the layers' reach (t/2 when the bending thickness is t)

    def sheet(eps):
        C = np.array([[1 + 2 * eps[0], eps[2]], [eps[2], 1 + 2 * eps[1]]])
        x = np.trace(C) + 1 / np.linalg.det(C) - 3
        return YEOH[0] * x + YEOH[1] * x**2 + YEOH[2] * x**3

    def density(eps):
        if mesh.layered:
            sheet_energy = sum(w * t / 2 * sheet(eps[:3] + xi * half * eps[3:6]) for xi, w in _LAYERS)
        else:
            sheet_energy = t * sheet(eps[:3]) + 0.5 * eps[3:6] @ c[3:6, 3:6] @ eps[3:6]
        return sheet_energy + 0.5 * eps[6:] @ c[6:, 6:] @ eps[6:]

    return density


def _rubber_mesh(layered: bool) -> Mesh:
    th = np.linspace(0.1, 0.9, 4)
    return Mesh(20 * np.sin(th), 20 * np.cos(th), np.array([1.0, 0.8, 1.2]), 0.6, 0.3, YEOH, layered=layered)


@pytest.mark.parametrize("layered", [False, True])
def test_compiled_rubber_element_is_the_derivative_of_an_independent_energy(layered):
    mesh = _rubber_mesh(layered)
    state = np.random.default_rng(3).normal(size=(4, 3)) * 0.2
    fe, ke, _, _ = axisymmetric_terms(mesh, state, np.zeros(3), np.zeros(3))
    density = _yeoh_density(mesh, 1)

    def energy(q6):  # element 1's energy at the state plus n = 0 amplitudes q6 (theta: axisymmetric)
        q = np.zeros(10)
        q[AXI] = q6
        return _energy_3d(mesh, state, 1, q, 0, m=4, density=density)

    h = 1e-3  # truncation (h^2) and the 3D energy's own differencing noise (1/h) balance here: 2e-7
    grad = [(energy(h * np.eye(6)[j]) - energy(-h * np.eye(6)[j])) / (2 * h) for j in range(6)]
    assert np.allclose(fe[1], grad, rtol=0, atol=1e-6 * np.abs(fe[1]).max())
    q = np.random.default_rng(4).normal(size=6)
    eps = 1e-3
    second = (energy(eps * q) + energy(-eps * q) - 2 * energy(0 * q)) / eps**2
    assert second == pytest.approx(q @ ke[1] @ q, rel=1e-5)


def test_layered_rubber_second_variation_at_n3_matches_an_independent_3d_energy():
    # the harmonic check's energy (shell_element.energy_terms, any n) bends the layered sheet as the
    # path does: its second variation at n = 3 against the 3D fields' energy with layered density
    mesh = _rubber_mesh(True)
    rng = np.random.default_rng(5)
    state = rng.normal(size=(4, 3)) * 0.2
    _, K = energy_terms(mesh, state, 3)
    q = rng.normal(size=10)
    density = _yeoh_density(mesh, 1)
    e0 = _energy_3d(mesh, state, 1, 0 * q, 3, density=density)
    eps = 1e-3
    second = (_energy_3d(mesh, state, 1, eps * q, 3, density=density)
              + _energy_3d(mesh, state, 1, -eps * q, 3, density=density) - 2 * e0) / eps**2
    assert second == pytest.approx(q @ K[1] @ q, rel=1e-5)


def test_compiled_corrector_follows_the_path_of_the_python_newton_loop():
    # a rubber cap under apex load and follower pressure snaps through: the compiled corrector
    # (one call per step) and Arc.correct's Python loop on the same tangents find the same path
    case = cap_case(0.6, 20.0, 12, 0.3, edge="pinned", max_abs=7.0, yeoh=list(YEOH),
                    loads={"apex": -1.0, "pressure": -0.002})
    model, max_abs = build(case)
    problem = _problem(model, max_abs)
    assert problem.corrector is not None
    fast = trace(problem, max_abs=max_abs)
    slow = trace(replace(problem, corrector=None), max_abs=max_abs)
    assert fast.status == slow.status == "ok"
    crit = [(c.kind, c.lam) for c in fast.followed.critical]
    assert [k for k, _ in crit] == [c.kind for c in slow.followed.critical] and len(crit) >= 2
    assert np.allclose([lam for _, lam in crit], [c.lam for c in slow.followed.critical], rtol=1e-9, atol=0)
