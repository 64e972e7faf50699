"""Each metric's ± in its own unit (`analysis.uncertainty`), and whether those bars hold the
reference level's values."""

import pytest

from gsgcad.analysis.analyze import analyze
from gsgcad.analysis.bench import REFERENCE_INDENTER_MM, STORE, hard_cases
from gsgcad.analysis.reference_store import load_reference, reference_key
from gsgcad.analysis.uncertainty import margin_within_error, metric_errors
from gsgcad.report.analysis_text import analysis_summary

MODEL = {"estimated_rel_error": 0.04, "finger_opening_rel_error": 0.03, "open_stroke_rel_error": 0.02,
         "energy_barrier_rel_error": 0.12}
BISTABLE = {"opening_force_N": 0.3, "trigger_force_N": 0.09, "bistable": True, "bistability_margin": 0.3,
            "energy_barrier_mJ": 0.1, "open_stroke_mm": 15.0, "opening_pressure_kPa": 1.8,
            "closing_pressure_kPa": -0.15, "finger_opening_deg": 45.0, "model": MODEL}


def test_each_metric_s_error_is_its_estimate_on_the_scale_the_bench_measures_it_on():
    e = metric_errors(BISTABLE)
    # the trough's and the closing pressure's errors are relative to the opening force and pressure
    assert e["opening_force_N"] == pytest.approx(0.012) and e["trigger_force_N"] == pytest.approx(0.012)
    assert e["opening_pressure_kPa"] == pytest.approx(0.072) and e["closing_pressure_kPa"] == pytest.approx(0.072)
    # m = T / F: dm = dT / F + m dF / F
    assert e["bistability_margin"] == pytest.approx(0.04 * 1.3)
    assert e["finger_opening_deg"] == pytest.approx(1.35) and e["open_stroke_mm"] == pytest.approx(0.3)
    assert e["energy_barrier_mJ"] == pytest.approx(0.012)


def test_undefined_metrics_and_unclaimed_estimates_have_no_error():
    mono = BISTABLE | {"trigger_force_N": None, "bistable": False, "bistability_margin": 0.0, "energy_barrier_mJ": 0.0,
                       "open_stroke_mm": None, "closing_pressure_kPa": None, "finger_opening_deg": None}
    e = metric_errors(mono)
    assert e["opening_force_N"] == pytest.approx(0.012)
    assert all(e[k] is None for k in ("trigger_force_N", "bistability_margin", "energy_barrier_mJ", "open_stroke_mm",
                                      "closing_pressure_kPa", "finger_opening_deg"))
    unknown = metric_errors(BISTABLE | {"model": MODEL | {"estimated_rel_error": None, "energy_barrier_rel_error": None}})
    assert unknown["opening_force_N"] is None and unknown["bistability_margin"] is None
    assert unknown["energy_barrier_mJ"] is None and unknown["open_stroke_mm"] == pytest.approx(0.3)
    # only the metrics the answer gives (no pressure path asked: no pressures)
    assert "opening_pressure_kPa" not in metric_errors({k: v for k, v in BISTABLE.items() if "pressure" not in k})


BENCH = ["gsg_paper", "near_border", "thin_dome", "thick_deep", "stiff_rim", "very_stiff_rim", "berry_small", "large_50"]


@pytest.mark.parametrize("name", BENCH)
def test_every_bench_palm_s_error_bars_hold_the_reference_s_values(templates, name):
    # felupe at 8 quad9 elements through the wall, stored; its own error is 0.5-4 %. A metric only
    # the answer defines (the thick dome: the shell finds it bistable, the reference monostable by
    # 0.7 %) must come with the warning that its margin is within its error
    spec = (hard_cases(templates["gsg_paper"]) | templates)[name]
    ref = load_reference(STORE, name, reference_key(spec, REFERENCE_INDENTER_MM, 8))
    assert ref is not None, f"no stored reference at 8 for {name}"
    result, _, _ = analyze(spec)
    errors = result["model"]["error_by_metric"]
    if name in ("gsg_paper", "berry_small", "large_50"):
        assert all(bar is not None for bar in errors.values())  # the templates: every metric has its bar
    for key, bar in errors.items():
        if result[key] is None or bar is None:
            continue
        if ref[key] is None:
            assert margin_within_error(result), key
            continue
        assert abs(result[key] - ref[key]) <= bar, (key, result[key], ref[key], bar)


def test_a_margin_within_its_error_is_said_to_leave_the_palm_possibly_monostable():
    near = BISTABLE | {"bistability_margin": 0.03, "trigger_force_N": 0.009}
    near["model"] = MODEL | {"error_by_metric": metric_errors(near)}  # margin 0.03 ± 0.0412
    far = BISTABLE | {"model": MODEL | {"error_by_metric": metric_errors(BISTABLE)}}  # 0.3 ± 0.052
    assert margin_within_error(near) and not margin_within_error(far)
    assert not margin_within_error(far | {"bistable": False})
    line = next(x for x in analysis_summary(near | {"name": "n", "model": near["model"] | TEXT}).splitlines()
                if x.strip().startswith("bistable "))
    assert line.split()[1:3] == ["yes", "(by"] and "it may be monostable" in line


TEXT = {"level": "shell", "resolution": 16, "tolerance": 0.05, "tolerance_met": True, "discretisation_rel_error": 0.01,
        "model_form_rel_error": 0.03, "model_form_source": "test", "wall_time_s": 0.1}


def test_each_grasp_answer_says_what_made_it_and_that_its_error_is_not_estimated(templates):
    result, run, _ = analyze(templates["gsg_paper"])
    assert result["objects"] and all(
        o["model"] | {"error_note": None} == {"level": "grasp", "solver": "SOCP (cvxpy, Clarabel)", "palm_level": run.level,
                                              "palm_resolution": run.resolution, "estimated_rel_error": None,
                                              "error_note": None}
        and o["model"]["error_note"].startswith("no error estimated: no reference level measures the grasp model")
        for o in result["objects"])
