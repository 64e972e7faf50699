"""The shell's incompressible Yeoh membrane (case key "yeoh") against closed forms of rubber."""

from __future__ import annotations

import numpy as np
import pytest

from gsgcad.mechanics import analyze_shell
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


def test_yeoh_tangent_matches_central_differences_at_a_deformed_state():
    model, _ = build({**_loaded_cap(), "yeoh": [0.15, 0.01, 0.002]})
    u = np.random.default_rng(1).normal(size=model.free.size) * 0.2
    K, fd = tangent_and_differences(model, u, 0.7)
    assert np.abs(K - fd).max() <= 1e-6 * np.abs(K).max()


@pytest.mark.parametrize("bad", [[0.1, 0.0], [-0.1, 0.0, 0.0], "rubber", [0.1, float("nan"), 0.0]])
def test_bad_yeoh_constants_are_refused_naming_the_field(bad):
    from gsgcad.errors import InputError

    with pytest.raises(InputError, match=r"^yeoh"):
        build({**_balloon(None), "yeoh": bad})
