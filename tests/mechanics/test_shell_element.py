"""The shell element's tangents against finite differences and an independent 3D energy."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import eigvals_banded

from gsgcad.errors import InputError
from gsgcad.mechanics import analyze_shell
from gsgcad.mechanics.harmonics import stiffness_band
from gsgcad.mechanics.shell_element import Mesh, element_dofs, energy_terms, pressure_terms, strains
from gsgcad.mechanics.shell_model import build

from .shell_caps import cap_case


def _loaded_cap() -> dict:
    case = cap_case(0.6, 20.0, 20, 0.3, edge="pinned", max_abs=1.0,
                    loads={"apex": -1.0, "pressure": 0.01, "rings": [{"node": 10, "fr": 0.1, "fz": 0.2}]})
    case["springs"] = {"end": {"rot": 0.3, "radial": 0.05}}
    return case


def tangent_and_differences(model, u: np.ndarray, lam: float, h: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """The model's tangent at (u, lam) and its central differences of the residual."""
    K = model.assemble(u, lam)[1].toarray()
    fd = np.empty_like(K)
    for j in range(u.size):
        e = np.zeros(u.size)
        e[j] = h
        fd[:, j] = (model.assemble(u + e, lam)[0] - model.assemble(u - e, lam)[0]) / (2 * h)
    return K, fd


def test_tangent_matches_central_differences_at_a_deformed_state():
    model, _ = build(_loaded_cap())
    u = np.random.default_rng(0).normal(size=model.free.size) * 0.3  # large rotations too
    K, fd = tangent_and_differences(model, u, 0.7)
    assert np.abs(K - fd).max() <= 1e-7 * np.abs(K).max()
    # the load is -dr/dlam (the residual is linear in lam)
    r0, r1 = model.assemble(u, 0.0)[0], model.assemble(u, 1.0)[0]
    assert np.allclose(model.load(u), r0 - r1, rtol=0, atol=1e-9 * np.abs(r0).max())


def _rotate(w: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rodrigues: v turned by the rotation vector w."""
    a = np.linalg.norm(w)
    if a == 0.0:
        return v
    k = w / a
    return v * np.cos(a) + np.cross(k, v) * np.sin(a) + k * np.dot(k, v) * (1 - np.cos(a))


def _energy_3d(mesh: Mesh, state: np.ndarray, e: int, q: np.ndarray, n: int, m: int = 48, density=None) -> float:
    """Element e's strain energy for harmonic amplitudes q, from Cartesian 3D vectors.

    Independent of the element code: the director is turned exactly (Rodrigues), the
    derivatives are central differences of the 3D fields, theta is integrated by m points.
    density(eps) is the energy per reference area of the eight strains (default: eps.C.eps / 2).
    """
    L0, R0, phi0 = mesh.length[e], mesh.rmid[e], mesh.phi0[e]
    c = mesh.material()[e]
    density = density or (lambda eps: 0.5 * eps @ c @ eps)

    def basis(th):
        return np.array([np.cos(th), np.sin(th), 0.0]), np.array([-np.sin(th), np.cos(th), 0.0]), np.array([0, 0, 1.0])

    def interp(s):
        w = s / L0
        return (1 - w) * state[e] + w * state[e + 1], (1 - w) * q[:5] + w * q[5:], w

    def x(s, th):
        st, a, w = interp(s)
        er, et, ez = basis(th)
        r = (1 - w) * mesh.r0[e] + w * mesh.r0[e + 1] + st[0]
        z = (1 - w) * mesh.z0[e] + w * mesh.z0[e + 1] + st[1]
        return r * er + z * ez + a[0] * np.cos(n * th) * er + a[1] * np.sin(n * th) * et + a[2] * np.cos(n * th) * ez

    def d(s, th):
        st, a, _ = interp(s)
        er, et, ez = basis(th)
        phi = phi0 + st[2]
        d0, t0 = -np.sin(phi) * er + np.cos(phi) * ez, np.cos(phi) * er + np.sin(phi) * ez
        tilt = -a[3] * np.cos(n * th) * t0 + a[4] * np.sin(n * th) * et
        return _rotate(np.cross(d0, tilt), d0)

    h, s, total = 1e-5, 0.5 * L0, 0.0
    for th in np.arange(m) * 2 * np.pi / m:
        xs, xt = (x(s + h, th) - x(s - h, th)) / (2 * h), (x(s, th + h) - x(s, th - h)) / (2 * h)
        dd = d(s, th)
        ds, dt = (d(s + h, th) - d(s - h, th)) / (2 * h), (d(s, th + h) - d(s, th - h)) / (2 * h)
        ref_kt = -R0 * np.sin(phi0)  # X_th . D_th of the reference frustum
        eps = np.array([0.5 * (xs @ xs - 1), 0.5 * (xt @ xt - R0**2) / R0**2, xs @ xt / R0, xs @ ds,
                        (xt @ dt - ref_kt) / R0**2, (xs @ dt + xt @ ds) / R0,
                        np.arcsin(xs @ dd / np.linalg.norm(xs)), np.arcsin(xt @ dd / np.linalg.norm(xt))])
        total += density(eps) * R0 * L0 * 2 * np.pi / m
    return total


@pytest.mark.parametrize("n", [0, 3])
def test_harmonic_second_variation_matches_an_independent_3d_energy(n):
    rng = np.random.default_rng(1)
    th = np.linspace(0.1, 0.9, 4)
    mesh = Mesh(20 * np.sin(th), 20 * np.cos(th), np.array([1.0, 0.8, 1.2]), 2.0, 0.3)
    state = rng.normal(size=(4, 3)) * 0.2
    _, K = energy_terms(mesh, state, n)
    q = np.zeros(10)
    q[element_dofs(n)] = rng.normal(size=element_dofs(n).size)  # n = 0: no twist (V, C)
    eps = 1e-3
    e0 = _energy_3d(mesh, state, 1, 0 * q, n)
    second = (_energy_3d(mesh, state, 1, eps * q, n) + _energy_3d(mesh, state, 1, -eps * q, n) - 2 * e0) / eps**2
    qe = q[element_dofs(n)]
    assert second == pytest.approx(qe @ K[1] @ qe, rel=1e-5)


def test_free_shell_has_exactly_two_rigid_modes_at_n1_and_none_at_n2():
    th = np.linspace(0.3, 1.2, 31)
    case = {"meridian": np.c_[20 * np.sin(th), 20 * np.cos(th)].tolist(), "thickness": 1.0, "E": 1.0,
            "nu": 0.3, "edges": {"start": "free", "end": "roller"}, "loads": {"pressure": 1.0},
            "control": {"dof": "end_r", "max_abs": 1.0}}
    model = replace(build(case)[0], ends=("free", "free"))  # a case refuses the axial mechanism
    state = np.zeros((model.nn, 3))
    mu1 = eigvals_banded(stiffness_band(model, state, 0.0, 1), lower=True)
    mu2 = eigvals_banded(stiffness_band(model, state, 0.0, 2), lower=True)
    # lateral translation and tilt cost nothing; the next (inextensional bending) mode does
    assert abs(mu1[1]) < 1e-3 * mu1[2]
    assert mu1[2] > 0 and mu2[0] > 1e-3 * mu1[2]


@pytest.mark.parametrize(
    "change, field",
    [
        ({"thickness": -1.0}, "thickness"),
        ({"nu": 0.5}, "nu"),
        ({"edges": {"start": "clamped", "end": "clamped"}}, "edges.start"),
        ({"control": {"dof": "end_z", "max_abs": 1.0}}, "control.dof"),
        ({"loads": {"rings": [{"node": 99, "fz": 1.0}]}}, "loads.rings[0].node"),
        ({"harmonics": {"n_max": 1}}, "harmonics.n_max"),
        ({"meridian": [[0.0, 0.0], [0.0, 0.0]]}, "meridian"),
        ({"spring": {}}, "spring"),
        ({"edges": {"start": "apex", "end": "free"}}, "edges"),  # axial rigid-body motion
        ({"loads": {"pressure": 0.0}}, "loads"),
        ({"loads": {"rings": [{"node": 0, "fz": 1.0}]}}, "loads.rings[0].node"),
        ({"springs": {"start": {"rot": 1.0}}}, "springs.start"),
        ({"loads": {"rings": {"node": 3}}}, "loads.rings"),
        ({"control": {"dof": "apex_z"}}, "control.max_abs"),
        ({"record": ["apex_r"]}, "record[0]"),  # held on the axis
        ({"solver": {"max_steps": 0}}, "solver.max_steps"),
        ({"loads": {"pressure": 0.01, "pressure_on": "top"}}, "loads.pressure_on"),
        ({"loads": {"pressure_on": "skin"}}, "loads"),  # where to put a pressure, but no load
        ({"transverse_shear": "mindlin"}, "transverse_shear"),
        ({"transverse_shear": ["physical"] * 3}, "transverse_shear"),  # 8 segments
        ({"transverse_shear": ["kirchhoff"] * 7 + [True]}, "transverse_shear[7]"),
        ({"bending": "layered"}, "bending"),  # no rubber law to layer
        ({"bending": "stiff", "yeoh": [0.1, 0.0, 0.0]}, "bending"),
    ],
)
def test_bad_case_is_refused_naming_the_field(change, field):
    case = {**cap_case(0.3, 20.0, 8, 0.3, loads={"apex": -1.0}, max_abs=1.0), **change}
    with pytest.raises(InputError) as err:
        analyze_shell(case)
    msg = str(err.value)
    assert msg.startswith(field + ":") and "\n" not in msg



def test_subdivided_segments_equal_the_refined_polyline():
    pts = np.array([[0.0, 0.0], [2.0, -0.2], [4.0, -0.7], [6.0, -1.5], [8.0, -2.6]])
    loads = {"pressure": [0.01, 0.02, 0.0, -0.01], "rings": [{"node": 2, "fr": 0.1, "fz": -0.3}]}
    coarse = {"meridian": pts.tolist(), "thickness": [1.0, 0.9, 0.8, 1.1], "E": 1.0, "nu": 0.3,
              "edges": {"start": "apex", "end": "pinned"}, "loads": loads, "subdivide": 3,
              "control": {"node": 2, "dof": "z", "max_abs": 1.0}}
    s = (np.arange(3) / 3)[None, :, None]
    fine_pts = np.vstack([(pts[:-1, None] + np.diff(pts, axis=0)[:, None] * s).reshape(-1, 2), pts[-1:]])
    fine = {**coarse, "meridian": fine_pts.tolist(), "thickness": np.repeat(coarse["thickness"], 3).tolist(),
            "loads": {"pressure": np.repeat(loads["pressure"], 3).tolist(),
                      "rings": [{"node": 6, "fr": 0.1, "fz": -0.3}]},
            "subdivide": 1, "control": {"node": 6, "dof": "z", "max_abs": 1.0}}
    a, b = build(coarse)[0], build(fine)[0]
    u = np.random.default_rng(3).normal(size=a.free.size) * 0.1
    assert a.control == b.control
    ra, rb = a.assemble(u, 0.4)[0], b.assemble(u, 0.4)[0]
    assert np.allclose(ra, rb, rtol=0, atol=1e-12 * np.abs(ra).max())


def _surface(mesh: Mesh, state: np.ndarray, e: int, n: int):
    """Element e's current surface as Cartesian 3D points x(s, th, q) at perturbation amplitudes q,
    and the perturbation alone, mode(s, th, q): independent of the element code."""
    L0 = mesh.length[e]

    def basis(th):
        return np.array([np.cos(th), np.sin(th), 0.0]), np.array([-np.sin(th), np.cos(th), 0.0]), np.array([0, 0, 1.0])

    def mode(s, th, a):  # displacement of amplitudes a at (s, th)
        w = s / L0
        amp = (1 - w) * a[:5] + w * a[5:]
        er, et, ez = basis(th)
        return amp[0] * np.cos(n * th) * er + amp[1] * np.sin(n * th) * et + amp[2] * np.cos(n * th) * ez

    def x(s, th, q):
        w = s / L0
        st = (1 - w) * state[e] + w * state[e + 1]
        er, _, ez = basis(th)
        r = (1 - w) * mesh.r0[e] + w * mesh.r0[e + 1] + st[0]
        z = (1 - w) * mesh.z0[e] + w * mesh.z0[e + 1] + st[1]
        return r * er + z * ez + mode(s, th, q)

    return x, mode


def _pressure_work_rate(mesh: Mesh, state: np.ndarray, e: int, q: np.ndarray, n: int, m: int = 32) -> np.ndarray:
    """Generalised pressure forces (unit p) on element e's amplitudes at perturbation q.

    Independent of the element code: F_i = int p (d dx / d q_i) . (x_s x x_th) ds dth on
    Cartesian 3D vectors, derivatives by central differences, 4 Gauss points along s.
    """
    L0 = mesh.length[e]
    surface, mode = _surface(mesh, state, e, n)

    def x(s, th):
        return surface(s, th, q)

    gp, gw = np.polynomial.legendre.leggauss(4)
    h, out = 1e-6, np.zeros(10)
    for xg, wg in zip(gp, gw):
        s = 0.5 * L0 * (xg + 1)
        for th in np.arange(m) * 2 * np.pi / m:
            xs = (x(s + h, th) - x(s - h, th)) / (2 * h)
            xt = (x(s, th + h) - x(s, th - h)) / (2 * h)
            normal = np.cross(xs, xt) * 0.5 * L0 * wg * 2 * np.pi / m
            out += [mode(s, th, np.eye(10)[i]) @ normal for i in range(10)]
    return out


@pytest.mark.parametrize("n", [0, 2])
def test_follower_pressure_stiffness_matches_an_independent_3d_load(n):
    rng = np.random.default_rng(2)
    th = np.linspace(0.1, 0.9, 4)
    mesh = Mesh(20 * np.sin(th), 20 * np.cos(th), np.ones(3), 1.0, 0.3)
    state = rng.normal(size=(4, 3)) * 0.2
    f, k = pressure_terms(mesh, state, np.ones(3), n)
    dofs = element_dofs(n)
    eps = 0.1  # the load is quadratic in q: central differences are exact, a large step beats round-off
    fd = np.column_stack([(_pressure_work_rate(mesh, state, 1, eps * np.eye(10)[j], n)
                           - _pressure_work_rate(mesh, state, 1, -eps * np.eye(10)[j], n)) / (2 * eps)
                          for j in dofs])[dofs]
    assert np.allclose(k[1], fd, rtol=0, atol=1e-6 * np.abs(fd).max())
    if n == 0:
        assert np.allclose(f[1], _pressure_work_rate(mesh, state, 1, np.zeros(10), 0)[dofs], atol=1e-8)


def _area(mesh: Mesh, state: np.ndarray, e: int, q: np.ndarray, n: int, m: int = 32) -> float:
    """Element e's current area (mm^2) at perturbation q: int |x_s x x_th| ds dth on Cartesian 3D
    points, 8 Gauss points along s, m along theta."""
    L0 = mesh.length[e]
    x, _ = _surface(mesh, state, e, n)
    gp, gw = np.polynomial.legendre.leggauss(8)
    h, area = 1e-4, 0.0
    for xg, wg in zip(gp, gw):
        s = 0.5 * L0 * (xg + 1)
        for th in np.arange(m) * 2 * np.pi / m:
            xs = (x(s + h, th, q) - x(s - h, th, q)) / (2 * h)
            xt = (x(s, th + h, q) - x(s, th - h, q)) / (2 * h)
            area += np.linalg.norm(np.cross(xs, xt)) * 0.5 * L0 * wg * 2 * np.pi / m
    return area


@pytest.mark.parametrize("n", [0, 2])
def test_pressure_on_the_skin_adds_the_area_variation_of_an_independent_3d_surface(n):
    # the fluid's volume behind a skin h off the mid-surface is V - h A (first order): the skin load
    # is the mid-surface's less |p| h dA/dq, its stiffness less |p| h d2A/dq2. Element 1 is short and
    # far from the axis, so the element's two Gauss points integrate its area's variations closely
    th = np.array([0.6, 0.9, 0.93, 1.2])
    mesh = Mesh(20 * np.sin(th), 20 * np.cos(th), np.array([1.0, 0.8, 1.2]), 1.0, 0.3)
    state = np.random.default_rng(5).normal(size=(4, 3)) * 0.2
    p, skin = np.array([0.3, -0.5, 0.7]), np.array([0.5, 0.4, 0.6])
    f_mid, k_mid = pressure_terms(mesh, state, p, n)
    f_skin, k_skin = pressure_terms(mesh, state, p, n, skin)
    dofs, tension = element_dofs(n), abs(p[1]) * skin[1]
    eps, eye = 1e-3, np.eye(10)

    def area(*steps):
        return _area(mesh, state, 1, sum(c * eye[j] for c, j in steps) if steps else np.zeros(10), n)

    hess = np.array([[(area((eps, i), (eps, j)) - area((eps, i), (-eps, j)) - area((-eps, i), (eps, j))
                       + area((-eps, i), (-eps, j))) / (4 * eps**2) for j in dofs] for i in dofs])
    assert np.allclose(k_skin[1] - k_mid[1], -tension * hess, rtol=0, atol=1e-5 * np.abs(tension * hess).max())
    if n == 0:
        grad = np.array([(area((eps, j)) - area((-eps, j))) / (2 * eps) for j in dofs])
        # central differences at eps = 1e-3: truncation ~ eps^2 relative (measured 1.4e-7)
        assert np.allclose(f_skin[1] - f_mid[1], -tension * grad, rtol=0, atol=1e-6 * np.abs(tension * grad).max())


def test_a_balloon_pressed_on_its_inner_skin_stretches_as_its_inner_area_says():
    # a sphere of mid radius R under internal pressure p on its inner face (radius a = R - t/2):
    # the hemisphere's balance puts p pi a^2 on a mid-surface ring 2 pi R, so the membrane stretch
    # is (a/R)^2 = (1 - t/2R)^2 of the mid-surface load's. The skin load is first order in t/R:
    # 1 - t/R, short of that by (t/2R)^2 = 6.25e-4 at t/R = 0.05
    R, t = 20.0, 1.0
    th = np.linspace(0.0, np.pi / 2, 33)
    case = {"meridian": np.c_[R * np.sin(th), R * np.cos(th)].tolist(), "thickness": t, "E": 1.0, "nu": 0.3,
            "edges": {"start": "apex", "end": "guided"}, "control": {"dof": "apex_z", "max_abs": 1.0}}
    stretch = []
    for on in ("mid", "skin"):
        model, _ = build(case | {"loads": {"pressure": 1e-4, "pressure_on": on}})
        u0 = np.zeros(model.free.size)
        K = model.assemble(u0, 0.0)[1].toarray()
        u = model.full(np.linalg.solve(K, model.load(u0)))
        stretch.append(u[-1, 0])  # the equator's radial displacement
    assert stretch[1] / stretch[0] == pytest.approx(1 - t / R, abs=0.05 * (t / (2 * R)) ** 2)


def test_an_everted_cap_is_stretch_free_and_bends_by_twice_its_curvature():
    # the mirror image of a spherical cap is an isometry: no membrane or shear strain,
    # curvature -1/R instead of 1/R, so U = 4 D (1 + nu) / R^2 * area; the rim turns 120 deg
    R, t, nu, alpha = 10.0, 0.3, 0.3, np.pi / 3
    th = np.linspace(0.0, alpha, 101)
    z0 = R * np.cos(th) - R * np.cos(alpha)
    mesh = Mesh(R * np.sin(th), z0, np.full(100, t), 1.0, nu)
    state = np.c_[0 * th, -2 * z0, 2 * th]  # z -> -z, director turned by twice the slope
    e, _, _ = strains(mesh, state, 0, 1.0, 0.0)
    assert np.abs(e[:, [0, 1, 2, 6, 7]]).max() < 1e-12
    energy = np.sum(np.pi * mesh.rmid * mesh.length * np.einsum("ei,eij,ej->e", e, mesh.material(), e))
    D = t**3 / (12 * (1 - nu**2))
    exact = 4 * D * (1 + nu) / R**2 * 2 * np.pi * R**2 * (1 - np.cos(alpha))
    assert energy / exact - 1 == pytest.approx(0.0, abs=1e-5)  # 4.6e-6 at 100 elements, ~ h^2


_JSON = st.recursive(st.none() | st.booleans() | st.integers(-3, 99) | st.floats(-1e6, 1e6) | st.just(float("nan")) | st.text(max_size=8),
                     lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
                     max_leaves=8)


@settings(max_examples=100, deadline=None, derandomize=True, database=None)
@given(field=st.sampled_from(["meridian", "thickness", "E", "nu", "edges", "springs", "loads", "control",
                              "harmonics", "subdivide", "record", "solver", "yeoh", "transverse_shear"]),
       value=_JSON)
def test_any_malformed_field_is_an_input_error_or_a_valid_model(field, value):
    case = {**cap_case(0.3, 20.0, 8, 0.3, loads={"apex": -1.0}, max_abs=1.0), field: value}
    try:
        model, _ = build(case)
    except InputError as err:
        assert "\n" not in str(err) and ":" in str(err)
    else:
        assert np.all(np.isfinite(model.assemble(np.zeros(model.free.size), 0.0)[0]))


def test_recorded_dofs_follow_the_path_and_a_cut_short_path_says_where():
    case = cap_case(0.3, 20.0, 8, 0.3, edge="roller", loads={"apex": -1.0}, max_abs=2.0,
                    record=["apex_z", "end_r", {"node": 4, "dof": "rot"}])
    answer = analyze_shell(case)
    rec = answer["path"]["record"]
    assert rec["apex_z"] == answer["path"]["displacement"]
    assert len(rec["end_r"]) == len(rec["4.rot"]) == len(answer["path"]["load_factor"])
    assert max(rec["end_r"]) > 0  # the rim slides outwards as the apex goes down
    short = analyze_shell({**case, "solver": {"max_steps": 3}})
    assert short["status"] == "max_steps" and "control" in short["message"]
