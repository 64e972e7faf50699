"""`analyze` over valid specs drawn from the whole spec space: every answer is a bistable palm
with its trigger force, open state and finger opening, or says why it is not; every error bar is
a non-negative number or none."""

from hypothesis import HealthCheck, example, given, seed, settings

from gsgcad.analysis.analyze import analyze
from gsgcad.spec import load_spec, spec_from_dict, spec_to_dict
from tests.conftest import ROOT
from tests.strategies import valid_spec_dicts

# drawn palms are seldom bistable (a dozen: none): the templates are too
TEMPLATES = [spec_to_dict(load_spec(ROOT / "templates" / f"{t}.yaml")) for t in ("gsg_paper", "berry_small")]


# a fixed seed and no example database: the same specs wherever the repository is checked out
@settings(max_examples=12, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
@seed(9)
@example(TEMPLATES[0])
@example(TEMPLATES[1])
@given(valid_spec_dicts())
def test_every_answer_is_bistable_with_its_open_state_or_says_why_not(d):
    result, run, _ = analyze(spec_from_dict(d, "h"))
    m = result
    if m["bistable"]:
        assert m["bistability_note"] is None
        assert m["trigger_force_N"] > 0 and m["open_stroke_mm"] > 0 and 0 < m["finger_opening_deg"] < 180
        assert m["bistability_margin"] == m["trigger_force_N"] / m["opening_force_N"] and m["energy_barrier_mJ"] > 0
    else:
        assert m["bistability_note"] and m["trigger_force_N"] is None and m["bistability_margin"] == 0.0
        assert (m["opening_force_N"] is None) == m["bistability_note"].startswith("no snap-through")
    for key, bar in m["model"]["error_by_metric"].items():
        assert bar is None or bar >= 0, key
        if m[key] is None:
            assert bar is None, key
