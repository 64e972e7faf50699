"""The reference level's error estimate on synthetic runs converging as h^p: Richardson with the
measured order over three resolutions, the assumed order when the coarsest cannot follow the path."""

import pytest

from gsgcad.analysis import reference
from gsgcad.errors import AnalysisError


def _fake_run(order: float, failing: int | None = None):
    def run(spec, law, resolution, radius, reach, rim, grading):
        if resolution == failing:
            raise AnalysisError("palm-centre path (pushing): the path turns too sharply")
        h = 1.0 / resolution
        m = {"opening_force_N": 1.0 + 0.4 * h**order, "F_min_N": -0.2 + 0.1 * h**order,
             "opening_pressure_kPa": 2.0 + 0.8 * h**order, "finger_opening_deg": 45.0 + 5.0 * h**order,
             "closing_pressure_kPa": -0.3 + 0.1 * h**order}
        path = {"d_mm": [0.0, 1.0], "F_N": [0.0, 1.0], "stroke_mm": [0.0, 1.0], "rim_rot": [0.0, 0.1],
                "elements": 10 * resolution}
        return {"metrics": m, "centre": path, "pressure": {"d_mm": [0.0], "p_kPa": [0.0]}, "closing": None,
                "wall_time_s": 0.1}
    return run


def test_three_resolutions_measure_the_order_and_extrapolate_exactly(monkeypatch, templates):
    monkeypatch.setattr(reference, "_run", _fake_run(2.0))
    m = reference.reference_palm(templates["gsg_paper"], resolution=4)
    exact = 0.4 * (1 / 4**2)  # F_open's own error at resolution 4
    assert m["model"]["rel_error_by_metric"]["opening_force_N"] == pytest.approx(exact / m["opening_force_N"])
    assert "(measured)" in m["model"]["error_method"] and len(m["model"]["coarser"]) == 2


def test_a_coarsest_mesh_that_fails_leaves_the_order_assumed_and_says_why(monkeypatch, templates):
    monkeypatch.setattr(reference, "_run", _fake_run(2.0, failing=1))
    m = reference.reference_palm(templates["gsg_paper"], resolution=4)
    change = 0.4 * (1 / 2**2 - 1 / 4**2)  # order 1 assumed: the whole change is the error
    assert m["model"]["rel_error_by_metric"]["opening_force_N"] == pytest.approx(change / m["opening_force_N"])
    assert "(assumed); resolution 1 failed (palm-centre path" in m["model"]["error_method"]
    assert [c["resolution"] for c in m["model"]["coarser"]] == [2]


def test_a_failing_half_resolution_is_no_answer(monkeypatch, templates):
    monkeypatch.setattr(reference, "_run", _fake_run(2.0, failing=2))
    with pytest.raises(AnalysisError, match="turns too sharply"):
        reference.reference_palm(templates["gsg_paper"], resolution=4)


def test_closing_pressure_is_the_closing_paths_refined_minimum():
    # the closing path from the open state: the pressure falls through a parabolic trough of -0.5 kPa
    # (in arc length) between unevenly spaced samples and rises past it; one whose lowest sample is
    # its last (it has not turned), or that stays above zero, has no closing pressure
    import numpy as np

    s = np.array([0.0, 1.2, 2.0, 2.6, 3.1, 4.6, 6.0, 6.5])
    p = -0.5 + 0.05 * (s - 3.3) ** 2
    p[0] = 0.01   # the start lies a little beyond the open state
    assert reference._closing_pressure(p, s) == pytest.approx(-0.5, abs=1e-12)
    assert reference._closing_pressure(p[:4], s[:4]) is None
    assert reference._closing_pressure(p + 0.6, s) is None


def test_a_monostable_palm_has_no_closing_path(monkeypatch, templates):
    import numpy as np

    d = np.linspace(0.0, 10.0, 41)
    # F rises to a peak and falls, but never below zero: no open state to close from
    centre = {"d_mm": d, "F_N": np.sin(d) + 1.5, "stroke_mm": d, "rim_rot": 0.1 * d, "elements": 1}
    short = {"d_mm": d[:9], "p_kPa": 2.0 * np.sin(d[:9]), "elements": 1}

    def closing(*a):
        raise AssertionError("traced a closing path without an open state")

    monkeypatch.setattr(reference, "palm_mesh", lambda *a: None)
    monkeypatch.setattr(reference, "palm_model", lambda *a: None)
    monkeypatch.setattr(reference, "palm_centre_path", lambda *a: centre)
    monkeypatch.setattr(reference, "pressure_path", lambda *a: dict(short))
    monkeypatch.setattr(reference, "closing_path", closing)
    run = reference._run(templates["gsg_paper"], None, 2, 1.0, 10.0, "wall", 1.0)
    assert run["metrics"]["closing_pressure_kPa"] is None and run["closing"] is None
    assert run["metrics"]["opening_pressure_kPa"] == pytest.approx(2.0, rel=1e-2)  # the peak of 2 sin d
