"""Circular arches under a uniform follower (hydrostatic) pressure: the load turns with the
deformed arch, so its load stiffness decides the buckling load. Inextensional antisymmetric
buckling (Timoshenko & Gere, Theory of Elastic Stability, §7.5): q_cr = (k² − 1) EI/R³ with
k = π/α for pinned ends and k tan α = tan kα for clamped ends (α: half the opening angle).
Without its load stiffness (the pressure treated as dead in the tangent) the same arches
buckle about 5 % higher, so a missing or wrong load stiffness shows.
The mesh error falls as n⁻², so the Richardson extrapolation of 32 and 64 elements must meet
the closed form; A is large so that the arch is nearly inextensional, as the theory assumes."""

import numpy as np
import pytest
from scipy.optimize import brentq

from gsgcad.mechanics import analyze_frame

R, EI = 10.0, 1.0


def _arch(n: int, alpha: float, ends: str) -> dict:
    phi = np.linspace(-alpha, alpha, n + 1)  # left rim to right rim, over the top
    return {
        "nodes": np.column_stack((R * np.sin(phi), R * np.cos(phi))).tolist(),
        "elements": [{"nodes": [i, i + 1], "E": 1.0, "A": 1e5, "I": EI} for i in range(n)],
        "supports": {"0": ends, str(n): ends},
        # nodes run clockwise about the centre: the left of the node order is outwards, so a
        # negative q presses the arch towards its centre, as a fluid outside it would
        "pressure": [{"elements": list(range(n)), "q": -1.0}],
        "control": {"node": n // 2, "dof": "y", "max_abs": 1e-2},
        "solver": {"switch": False},
    }


def _k(alpha: float, ends: str) -> float:
    if ends == "xy":
        return np.pi / alpha
    # the first root above π/α of k tan α = tan kα (between the poles of tan kα)
    return brentq(lambda k: k * np.tan(alpha) - np.tan(k * alpha), (np.pi + 1e-9) / alpha, (1.5 * np.pi - 1e-9) / alpha)


@pytest.mark.parametrize("ends,alpha", [("xy", np.pi / 4), ("xy", np.pi / 3), ("xyr", np.pi / 4), ("xyr", np.pi / 3)])
def test_arch_under_follower_pressure_buckles_at_the_closed_form(ends, alpha):
    loads = []
    for n in (32, 64):
        a = analyze_frame(_arch(n, alpha, ends))
        first = a["bifurcations"][0]
        assert a["status"] == "ok" and first["refined"] and first["mode"] == "antisymmetric"
        assert not a["limit_points"] or a["limit_points"][0]["load_factor"] > first["load_factor"]
        loads.append(first["load_factor"])
    k = _k(alpha, ends)
    exact = (k * k - 1.0) * EI / R**3
    assert loads[0] > loads[1] > exact  # a coarse mesh is stiffer
    assert (4 * loads[1] - loads[0]) / 3 == pytest.approx(exact, rel=1e-4)
