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


@pytest.mark.parametrize("yeoh, on", [(None, "mid"), (list(YEOH), "mid"), (list(YEOH), "skin")])
def test_compiled_element_equals_the_director_calculus_expansion_at_n0(yeoh, on):
    # shell_element.energy_terms / pressure_terms expand the strains by perturbed 3-vectors for
    # any wave number; the kernel differentiates the five n = 0 strains in closed form
    case = _loaded_cap() | ({"yeoh": yeoh} if yeoh else {})
    case["loads"]["pressure_on"] = on
    model, _ = build(case)
    assert np.any(model.skin) == (on == "skin")
    rng = np.random.default_rng(7)
    for _ in range(3):
        state = model.full(rng.normal(size=model.free.size) * 0.3)
        got = axisymmetric_terms(model.mesh, state, model.pressure, model.skin)
        want = energy_terms(model.mesh, state, 0) + pressure_terms(model.mesh, state, model.pressure, 0, model.skin)
        for a, b in zip(got, want):
            assert np.abs(a - b).max() <= 1e-12 * np.abs(b).max()


def _yeoh_density(mesh: Mesh, e: int):
    """Energy per reference area: t0 W(I1 - 3) of the incompressible Yeoh sheet (C = I + 2E in the
    surface, I1 = tr C + 1 / det C) plus the linear bending and shear of the eight strains."""
    c = mesh.material()[e]

    def density(eps):
        C = np.array([[1 + 2 * eps[0], eps[2]], [eps[2], 1 + 2 * eps[1]]])
        x = np.trace(C) + 1 / np.linalg.det(C) - 3
        return mesh.t[e] * (YEOH[0] * x + YEOH[1] * x**2 + YEOH[2] * x**3) + 0.5 * eps[3:] @ c[3:, 3:] @ eps[3:]

    return density


def test_compiled_rubber_element_is_the_derivative_of_an_independent_energy():
    th = np.linspace(0.1, 0.9, 4)
    mesh = Mesh(20 * np.sin(th), 20 * np.cos(th), np.array([1.0, 0.8, 1.2]), 0.6, 0.3, YEOH)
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
