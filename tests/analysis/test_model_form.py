"""A design's model-form error read from the bench's measured palms by rim stiffness
(`analysis.model_form`), and what the ladder makes of it."""

import pytest

from gsgcad.analysis import palm
from gsgcad.analysis.bench import hard_cases
from gsgcad.analysis.model_form import design_error, rim_envelope, rim_ratio
from gsgcad.spec import spec_from_dict, spec_to_dict

POINTS = [(0.4, 0.026), (0.6, 0.012), (0.6, 0.016), (1.2, 0.025), (1.2, 0.028), (2.1, 0.06)]


def test_the_error_is_the_worst_of_rims_no_stiffer_rising_linearly_between_records():
    # the running maximum: 0.026 from 0.4 (the 0.6 palms' are smaller), 0.028 at 1.2, 0.06 at 2.1
    assert rim_envelope(POINTS, 0.4) == pytest.approx(0.026)
    assert rim_envelope(POINTS, 0.6) == pytest.approx(0.026 + 0.002 * 0.2 / 0.8)
    assert rim_envelope(POINTS, 1.2) == pytest.approx(0.028)
    assert rim_envelope(POINTS, 1.65) == pytest.approx(0.044)
    assert rim_envelope(POINTS, 2.1) == pytest.approx(0.06)
    # no error is claimed outside the measured rims
    assert rim_envelope(POINTS, 0.39) is None and rim_envelope(POINTS, 2.2) is None and rim_envelope([], 1.0) is None


def _with_rim(spec, rim):
    d = spec_to_dict(spec)
    d["palm"]["rim_thickness"] = rim
    return spec_from_dict(d, "rim")


TABLE = {"rel_error": 0.06, "finger_rel_error": 0.07, "stroke_rel_error": 0.02, "barrier_rel_error": 0.001, "source": "bench",
         "by_rim": [{"case": c, "rim_ratio": x, "rel_error": e} for c, (x, e) in zip("abcdef", POINTS)]}


def test_a_design_gets_the_error_at_its_own_rim_and_none_outside_the_measured_rims(templates):
    paper = templates["gsg_paper"]  # rim 0.6 on a 1.0 mm dome
    assert rim_ratio(paper) == pytest.approx(0.6)
    # a design on the thinnest measured rim ratio gets its error, not "outside" by rounding
    thick = hard_cases(paper)["thick_deep"]  # its 0.6 mm rim on a 1.5 mm dome
    assert rim_ratio(thick) == 0.4 and design_error(TABLE, thick)["rel_error"] == pytest.approx(rim_envelope(POINTS, 0.4))
    got = design_error(TABLE, paper)
    assert got["rel_error"] == pytest.approx(rim_envelope(POINTS, 0.6)) and got["finger_rel_error"] == 0.07
    # the errors that follow the dome, not the rim, are the worst measured on any palm
    assert (got["stroke_rel_error"], got["barrier_rel_error"]) == (0.02, 0.001)
    assert "rim/wall thickness 0.6" in got["source"] and "measured at 0.4-2.1" in got["source"]
    stiff = design_error(TABLE, _with_rim(paper, 2.5))
    assert stiff["rel_error"] is None and "outside the measured 0.4-2.1: no error measured" in stiff["source"]
    # a table without points (measured before rims were benched) gives its single worst
    assert design_error({"rel_error": 0.06, "finger_rel_error": 0.07, "source": "bench"}, paper)["rel_error"] == 0.06


def test_an_unmeasured_model_form_error_is_no_claim_and_the_discretisation_still_converges(monkeypatch, templates):
    spec = _with_rim(templates["gsg_paper"], 2.5)
    monkeypatch.setattr(palm, "level_errors", lambda s=None: {
        k: design_error(TABLE, s) | {"rel_error": float("inf"), "finger_rel_error": 0.07} for k in ("arch", "shell")})
    slope = 32.0

    def fake_run_level(spec, level, n, pressure=True):
        f = 2.0 + slope / n**2
        m = {"opening_force_N": f, "trigger_force_N": 0.5 * f, "opening_pressure_kPa": 2 * f, "closing_pressure_kPa": -f}
        return palm.LevelRun(level, n, m, {}, {}, 0.001)

    monkeypatch.setattr(palm, "run_level", fake_run_level)
    run, model = palm.analyze_palm(spec, tolerance=0.01)
    assert run.level == "shell" and not model["tolerance_met"]
    assert model["estimated_rel_error"] is None and model["model_form_rel_error"] is None
    # refined until the discretisation error is half the tolerance (0.0154 at 32, 0.0038 at 64)
    assert run.resolution == 64 and model["discretisation_rel_error"] <= 0.005
