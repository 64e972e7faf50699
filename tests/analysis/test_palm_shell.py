"""The palm's shell case: its rim wall's physical transverse shear and its pressure path's step
limit keep the pressure path whole."""

import pytest

from gsgcad.analysis.bench import hard_cases
from gsgcad.analysis.metrics import pressure_metrics
from gsgcad.analysis.palm_shell import shell_case
from gsgcad.mechanics import analyze_shell
from gsgcad.spec import load_spec
from tests.conftest import ROOT


def test_the_everted_thick_palm_under_pressure_does_not_fold_at_its_sheared_rim():
    # a linear law on Green's shear x_s.d (|x_s| sin of the angle) softens: at 64 elements the rim
    # wall just above the block kinked into a one-element shear hinge (shear 0.5, curvature
    # 1.6/mm) at 5.8 kPa past the open state, and the path folded back and wandered for 2000 steps
    spec = hard_cases(load_spec(ROOT / "templates" / "gsg_paper.yaml"))["thick_deep"]
    answer = analyze_shell(shell_case(spec, 64, "pressure"))
    assert answer["status"] == "ok"
    open_at = max(-s["displacement"] for s in answer["stable_states"])
    assert open_at > 15.0  # the everted state
    assert all(-c["displacement"] < open_at for c in answer["limit_points"])


@pytest.mark.parametrize("n", [28, 32])
def test_the_thin_palm_under_pressure_reaches_its_open_state_past_the_lobes(n):
    # with steps turning the tangent up to 0.25 rad the path came back from its post-snap lobes
    # onto its own primary branch and ran off through the closed state: no open state, no closing
    # pressure. Its first lobe is then the reference's (-0.104 kPa at 4 quad9 through the wall)
    spec = hard_cases(load_spec(ROOT / "templates" / "gsg_paper.yaml"))["thin_dome"]
    answer = analyze_shell(shell_case(spec, n, "pressure"))
    assert answer["status"] == "ok"
    closing = pressure_metrics(answer)["closing_pressure_kPa"]
    assert closing is not None and closing == pytest.approx(-0.104, rel=0.05)
