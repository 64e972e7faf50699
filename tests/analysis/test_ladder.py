"""The tolerance ladder of `analyze_palm` on synthetic levels whose metrics converge as h²: which
level and resolution it picks, the error it reports, and what it computes."""

import pytest

from gsgcad.analysis import palm
from gsgcad.analysis.palm import LevelRun, analyze_palm

TRUE = {"arch": 1.0, "shell": 2.0}       # each level's converged opening force, N
SLOPE = {"arch": 64.0, "shell": 32.0}   # F(n) = F_true + SLOPE / n²: Richardson is exact


@pytest.fixture
def calls(monkeypatch, templates):
    made = []

    def fake_run_level(spec, level, n, pressure=True):
        made.append((level, n, pressure))
        f = TRUE[level] + SLOPE[level] / n**2
        # the barrier converges as the force does; the stroke is already converged
        metrics = {"opening_force_N": f, "trigger_force_N": 0.5 * f, "bistable": True, "open_stroke_mm": 10.0,
                   "energy_barrier_mJ": 0.1 * f}
        if pressure:
            metrics |= {"opening_pressure_kPa": 2 * f, "closing_pressure_kPa": -f}
        return LevelRun(level, n, metrics, {}, {} if pressure else None, 0.001)

    def errors(arch, shell):
        monkeypatch.setattr(palm, "level_errors", lambda spec=None: {
            "arch": {"rel_error": arch, "finger_rel_error": 0.3, "stroke_rel_error": 0.02, "barrier_rel_error": 0.001,
                     "source": "test"},
            "shell": {"rel_error": shell, "finger_rel_error": 0.1, "stroke_rel_error": 0.01, "barrier_rel_error": 0.0005,
                      "source": "test"}})

    monkeypatch.setattr(palm, "run_level", fake_run_level)
    return made, errors, templates["gsg_paper"]


def test_cheapest_level_and_resolution_that_meet_the_tolerance(calls):
    made, errors, spec = calls
    errors(arch=0.02, shell=0.005)
    run, model = analyze_palm(spec, tolerance=0.05)
    # arch: relative change between n/2 and n over 3 is SLOPE/n^2/F: 0.25 at 16, 0.0588 at 32, 0.0154 at 64
    assert (run.level, run.resolution) == ("arch", 64)
    disc = (SLOPE["arch"] / 32**2 - SLOPE["arch"] / 64**2) / 3 / (1 + SLOPE["arch"] / 64**2)
    assert model["discretisation_rel_error"] == pytest.approx(disc)
    assert model["estimated_rel_error"] == pytest.approx(disc + 0.02) and model["tolerance_met"]
    assert model["finger_opening_rel_error"] == pytest.approx(0.3)  # its own, outside the tolerance
    assert model["open_stroke_rel_error"] == pytest.approx(0.02)  # converged: its model form alone
    # the barrier's errors are relative to F_open x stroke (10 F here), its estimate to itself (0.1 F):
    # the Richardson change of the barrier, 0.1 x the force's, and the model form, each x 100
    f = TRUE["arch"] + SLOPE["arch"] / 64**2
    change = 0.1 * (SLOPE["arch"] / 32**2 - SLOPE["arch"] / 64**2) / 3
    assert model["energy_barrier_rel_error"] == pytest.approx((change / (10 * f) + 0.001) * (10 * f) / (0.1 * f))
    assert [c[0] for c in made] == ["arch"] * 4  # the shell was never run


def test_a_level_whose_model_error_exceeds_the_tolerance_is_skipped(calls):
    made, errors, spec = calls
    errors(arch=0.3, shell=0.005)
    run, model = analyze_palm(spec, tolerance=0.03)
    assert run.level == "shell" and all(c[0] == "shell" for c in made)
    assert model["tolerance_met"] and model["estimated_rel_error"] <= 0.03


def test_unmeetable_tolerance_answers_with_the_last_level_and_says_so(calls):
    made, errors, spec = calls
    errors(arch=0.6, shell=0.3)
    run, model = analyze_palm(spec, tolerance=0.01)
    assert run.level == "shell" and not model["tolerance_met"]
    # refined until the discretisation error (0.0588 at 16, 0.0154 at 32) is a tenth of the
    # model-form error (0.03): 64 elements would buy nothing the answer can claim
    assert (model["compared_with_resolution"], run.resolution) == (16, 32)
    assert model["estimated_rel_error"] == pytest.approx(model["discretisation_rel_error"] + 0.3)


def test_only_what_is_asked_is_computed(calls):
    made, errors, spec = calls
    errors(arch=0.02, shell=0.005)
    analyze_palm(spec, tolerance=0.05, pressure=False)
    assert made and not any(c[2] for c in made)


def test_trough_and_closing_changes_are_relative_to_the_opening_ones():
    # near the monostable border the trigger force is itself near zero: a change of 0.003 N in it is
    # 1 % of an opening force of 0.1 N (what the model-form error is relative to), not 100 % of it
    coarse = {"opening_force_N": 0.1, "trigger_force_N": 0.006, "opening_pressure_kPa": 1.0, "closing_pressure_kPa": -0.02}
    fine = {"opening_force_N": 0.1, "trigger_force_N": 0.003, "opening_pressure_kPa": 1.0, "closing_pressure_kPa": -0.05}
    keys = ("opening_force_N", "trigger_force_N")
    assert palm.richardson(coarse, fine, keys) == pytest.approx(1.0 / 3)
    assert palm.richardson(coarse, fine, keys, palm.SCALES) == pytest.approx(0.01)
    assert palm.richardson(coarse, fine, ("closing_pressure_kPa",), palm.SCALES) == pytest.approx(0.01)
