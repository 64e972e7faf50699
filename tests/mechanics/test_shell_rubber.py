"""The shell's Yeoh membrane (case key "yeoh"), incompressible and nearly so, against closed forms
of rubber and an independent plane-stress reduction of the 3D law."""

from __future__ import annotations

import numpy as np
import pytest

from scipy.optimize import minimize_scalar

from gsgcad.mechanics import analyze_shell
from gsgcad.mechanics.shell_kernels import yeoh_membrane
from gsgcad.mechanics.shell_model import build

from .test_shell_element import _loaded_cap, tangent_and_differences

R0, T0 = 10.0, 0.1  # balloon mid-surface radius and wall, mm (R/t = 100: membrane dominated)


def _balloon(yeoh: list[float] | None, elements: int = 40) -> dict:
    """A hemisphere on its equator's symmetry plane (z and rotation held), inflated."""
    th = np.linspace(0.0, np.pi / 2, elements + 1)
    case = {"meridian": np.c_[R0 * np.sin(th), R0 * np.cos(th)].tolist(), "thickness": T0,
            "E": 0.6, "nu": 0.3, "edges": {"start": "apex", "end": "guided"},
            "loads": {"pressure": 1e-3}, "control": {"dof": "apex_z", "max_abs": 0.8 * R0}}
    if yeoh is not None:
        case["yeoh"] = yeoh
    return case


def _exact_pressure(lam: np.ndarray, c10: float, c20: float, c30: float) -> np.ndarray:
    """Thin incompressible Yeoh balloon: p = t0 W'(I1) dI1/dlam / (R0 lam^2), I1 = 2 lam^2 + lam^-4 (MPa)."""
    x = 2 * lam**2 + lam**-4 - 3
    w1 = c10 + 2 * c20 * x + 3 * c30 * x**2
    return T0 * w1 * (4 * lam - 4 * lam**-5) / (R0 * lam**2)


def test_neo_hookean_balloon_peaks_at_the_closed_form_pressure_and_stretch():
    c10 = 0.1
    answer = analyze_shell(_balloon([c10, 0.0, 0.0]))
    assert answer["status"] == "ok"
    (peak,) = answer["limit_points"]
    lam_peak = 7 ** (1 / 6)  # d/dlam (1/lam - lam^-7) = 0
    p_peak = 4 * c10 * T0 / R0 * (1 / lam_peak - lam_peak**-7)
    assert peak["kind"] == "max"
    assert peak["load_factor"] * 1e-3 / p_peak - 1 == pytest.approx(0.0, abs=5e-4)  # 2e-4 at 40 el.
    assert 1 + peak["displacement"] / R0 == pytest.approx(lam_peak, rel=2e-3)


def test_yeoh_balloon_follows_the_closed_form_path_and_linear_membrane_does_not():
    law = [0.1536, 0.0016, 0.0]  # Dragon Skin 30
    path = analyze_shell(_balloon(law, 80))["path"]
    lam = 1 + np.array(path["displacement"][1:]) / R0
    p = np.array(path["load_factor"][1:]) * 1e-3
    stretched = lam > 1.1  # below, the chords' O(h^2) error in the apex travel is large against lam - 1
    assert stretched.sum() >= 5
    exact = _exact_pressure(lam[stretched], *law)
    assert np.abs(p[stretched] / exact - 1).max() < 1e-3  # 3.6e-4 measured at 80 elements
    # the same balloon of Saint Venant-Kirchhoff sheet at the same small-strain modulus: its
    # pressure departs from rubber's by far more than that at these stretches
    svk = analyze_shell({**_balloon(None), "E": 6 * law[0], "nu": 0.4999})["path"]
    lam_s = 1 + np.array(svk["displacement"][1:]) / R0
    far = lam_s > 1.3
    rel = np.array(svk["load_factor"][1:])[far] * 1e-3 / _exact_pressure(lam_s[far], *law) - 1
    assert np.abs(rel).min() > 0.1


def _plane_stress_energy(law, e) -> float:
    """The 3D nearly incompressible Yeoh energy W(Ī1 - 3) + K (J - 1)^2 / 2 per unit volume at
    in-plane strains e = (eps_s, eps_th, C12), minimised over the thickness stretch (plane stress)."""
    c10, c20, c30, K = law

    def w(c33):
        C = np.array([[1 + 2 * e[0], e[2], 0.0], [e[2], 1 + 2 * e[1], 0.0], [0.0, 0.0, c33]])
        J = np.sqrt(np.linalg.det(C))
        x = J ** (-2 / 3) * np.trace(C) - 3
        return c10 * x + c20 * x**2 + c30 * x**3 + K / 2 * (J - 1) ** 2

    return minimize_scalar(w, bounds=(1e-3, 5.0), method="bounded", options={"xatol": 1e-13}).fun


LAW = (0.1536, 0.0016, 0.002, 15.2576)  # Dragon Skin 30 with the bulk modulus of nu = 0.49


def test_nearly_incompressible_sheet_is_the_derivative_of_the_plane_stress_energy():
    t0, e = 1.3, np.array([0.12, -0.08, 0.05])
    sig, tan = np.empty(3), np.empty((3, 3))
    yeoh_membrane(*e, t0, np.array(LAW), sig, tan)
    h, eye = 1e-4, np.eye(3)
    energy = lambda x: t0 * _plane_stress_energy(LAW, x)  # noqa: E731
    grad = [(energy(e + h * eye[i]) - energy(e - h * eye[i])) / (2 * h) for i in range(3)]
    hess = [[(energy(e + h * (eye[i] + eye[j])) - energy(e + h * (eye[i] - eye[j]))
              - energy(e - h * (eye[i] - eye[j])) + energy(e - h * (eye[i] + eye[j]))) / (4 * h * h)
             for j in range(3)] for i in range(3)]
    assert np.allclose(sig, grad, rtol=1e-6, atol=0)
    assert np.allclose(tan, hess, rtol=0, atol=1e-6 * np.abs(tan).max())
    # at zero strain: isotropic plane stress of E = 9 K mu / (3 K + mu), nu = (3K - 2mu) / (2(3K + mu))
    yeoh_membrane(0.0, 0.0, 0.0, 1.0, np.array(LAW), sig, tan)
    mu, K = 2 * LAW[0], LAW[3]
    E, nu = 9 * K * mu / (3 * K + mu), (3 * K - 2 * mu) / (2 * (3 * K + mu))
    assert nu == pytest.approx(0.49, abs=1e-12)
    assert tan[:2, :2] == pytest.approx(E / (1 - nu**2) * np.array([[1, nu], [nu, 1]]), rel=1e-12)


def test_nearly_incompressible_balloon_follows_its_closed_form_and_not_the_incompressible_one():
    # p = t0 W'(lam) / (R0 lam^2) with W(lam) the plane-stress energy at equal stretches lam; a
    # bulk modulus of 10 mu makes compressibility a visible part of the answer
    law = [0.1536, 0.0016, 0.0, 10 * 2 * 0.1536]
    path = analyze_shell(_balloon(law, 80))["path"]
    lam = 1 + np.array(path["displacement"][1:]) / R0
    p = np.array(path["load_factor"][1:]) * 1e-3
    stretched = lam > 1.1
    assert stretched.sum() >= 5
    strain = lambda x: (x**2 - 1) / 2  # noqa: E731
    h = 1e-5
    exact = np.array([T0 * (_plane_stress_energy(law, [strain(x + h)] * 2 + [0.0])
                            - _plane_stress_energy(law, [strain(x - h)] * 2 + [0.0])) / (2 * h) / (R0 * x**2)
                      for x in lam[stretched]])
    assert np.abs(p[stretched] / exact - 1).max() < 1e-3  # 3.6e-4 measured at 80 elements
    # 9-13 % below the incompressible balloon's pressure at these stretches
    assert np.abs(p[stretched] / _exact_pressure(lam[stretched], *law[:3]) - 1).min() > 0.05


def test_yeoh_tangent_matches_central_differences_at_a_deformed_state():
    model, _ = build({**_loaded_cap(), "yeoh": [0.15, 0.01, 0.002]})
    u = np.random.default_rng(1).normal(size=model.free.size) * 0.2
    K, fd = tangent_and_differences(model, u, 0.7)
    assert np.abs(K - fd).max() <= 1e-6 * np.abs(K).max()


@pytest.mark.parametrize("bad", [[0.1, 0.0], [-0.1, 0.0, 0.0], "rubber", [0.1, float("nan"), 0.0],
                                 [0.1, 0.0, 0.0, -1.0], [0.1, 0.0, 0.0, 1.0, 2.0]])
def test_bad_yeoh_constants_are_refused_naming_the_field(bad):
    from gsgcad.errors import InputError

    with pytest.raises(InputError, match=r"^yeoh"):
        build({**_balloon(None), "yeoh": bad})
