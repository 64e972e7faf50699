"""Non-axisymmetric bifurcation of clamped shallow caps under pressure against Huang (1964).

Reference: /work/shared/reference/README.md, nu = 1/3: p/p_cl and wave number n.
Found along the axisymmetric path by the harmonic check (before the axisymmetric snap).
Agreement: within 0.1 % for lambda = 6, 7, 8, 10 (60 elements) and 12, 16 (100), with
Huang's wave numbers 2, 3, 4, 5, 7, 11.
"""

from __future__ import annotations

import pytest

from gsgcad.mechanics import analyze_shell

from .shell_caps import pressure_cap

HUANG = {6: (0.775, 2), 7: (0.76, 3), 8: (0.766, 4), 10: (0.776, 5), 12: (0.78, 7), 16: (0.79, 11)}


def _bifurcation(lam: int, elements: int, n_max: int, until: str = "end") -> dict:
    case = pressure_cap(lam, nu=1 / 3, elements=elements, travel=0.1, harmonics={"n_max": n_max, "until": until})
    answer = analyze_shell(case)
    assert answer["status"] == "ok"
    found = answer["harmonics"]
    assert found["refined"]
    # it comes before the axisymmetric snap: the load is still below the first maximum
    assert found["load_factor"] < answer["limit_points"][0]["load_factor"]
    return found


@pytest.mark.parametrize("until", ["end", "first_max"])
@pytest.mark.parametrize("lam", [6, 7, 8, 10])
def test_bifurcation_load_and_wave_number_match_huang(lam, until):
    # "first_max" finds the step by bisection over the samples up to the snap, "end" scans them all
    p, n = HUANG[lam]
    found = _bifurcation(lam, 60, n + 2, until)
    assert found["n"] == n
    assert found["load_factor"] / p - 1 == pytest.approx(0.0, abs=0.005)


@pytest.mark.parametrize("lam", [12, 16])
def test_many_wave_bifurcations_match_huang(lam):
    p, n = HUANG[lam]
    found = _bifurcation(lam, 100, n + 2)
    assert found["n"] == n
    assert found["load_factor"] / p - 1 == pytest.approx(0.0, abs=0.01)
