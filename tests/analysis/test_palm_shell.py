"""The palm's shell case: its rim wall's physical transverse shear and its pressure path's step
limit keep the pressure path whole; its closing pressure is the open state's."""

from dataclasses import replace

import pytest

from gsgcad.analysis.bench import hard_cases
from gsgcad.analysis.metrics import pressure_metrics
from gsgcad.analysis.palm_shell import shell_case
from gsgcad.mechanics import analyze_shell
from gsgcad.mechanics.continuation import trace
from gsgcad.mechanics.shell import _problem, trace_shell
from gsgcad.mechanics.shell_model import build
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


def vacuum_from_open_state(spec, n: int) -> float:
    """The vacuum (kPa, negative) at which the shell's open state gives way, found without the
    pressure path: the palm-centre path's open state, loaded from there by a growing vacuum (the
    pressure case's load reversed) up to its first limit point."""
    point = trace_shell(shell_case(spec, n, "point"))
    open_state = max(point.result.stable_states, key=lambda e: abs(e.control))
    model, max_abs = build(shell_case(spec, n, "pressure"))
    problem = _problem(model, max_abs)
    vacuum = replace(problem, u0=open_state.u, assemble=lambda u, lam: problem.assemble(u, -lam),
                     load=lambda u: -problem.load(u), corrector=None, refiner=None, stepper=None,
                     zero_loader=None)
    res = trace(vacuum, max_abs=max_abs, max_steps=200, switch=False, max_angle=0.15)
    return -next(c.lam for c in res.primary.critical if c.kind == "max")


@pytest.mark.parametrize(("case", "n"), [("gsg_paper", 16), ("thin_dome", 28), ("thin_dome", 32)])
def test_the_closing_pressure_is_the_vacuum_that_snaps_the_open_state_closed(case, n):
    # The pressure path passes other unloaded shapes past its opening pressure before the open
    # state (gsg_paper's shell two lobes, -0.26 and -0.145 kPa; the thin dome's seven): the closing
    # pressure is the lobe ending at the open state, where a vacuum applied to the open palm makes
    # it give way. The thin dome at 28 and 32: with steps turning the tangent up to 0.25 rad its path
    # came back from its post-snap lobes onto its own primary branch and ran off through the closed
    # state, no open state, no closing pressure.
    base = load_spec(ROOT / "templates" / "gsg_paper.yaml")
    spec = base if case == "gsg_paper" else hard_cases(base)[case]
    answer = analyze_shell(shell_case(spec, n, "pressure"))
    assert answer["status"] == "ok"
    m = pressure_metrics(answer)
    # both limit points are refined, to ~1e-6 of the opening pressure (the scale the closing
    # pressure's error is measured on; the thin dome's closing pressure is 3 % of it)
    closing = m["closing_pressure_kPa"]
    assert closing is not None
    assert closing == pytest.approx(vacuum_from_open_state(spec, n), abs=1e-6 * m["opening_pressure_kPa"])


@pytest.mark.parametrize(("case", "n", "load"), [("berry_small", 96, "pressure"), ("thick_deep", 32, "point")])
def test_every_critical_point_on_a_fine_palm_path_is_refined_and_on_the_path(templates, case, n, load):
    # Inside one accepted step, bracket points solved on the step's hyperplanes landed on other
    # branches (indices up to 14 between states of index 1 and 0): berry_small's closing lobe at 96
    # elements got three unrefined minima in a row (-0.1262, -0.1311, -0.1158 kPa), thick_deep's
    # trough at 32 two (index 1 -> 9, 6 -> 0). Such a step is retried shorter.
    spec = templates[case] if case in templates else hard_cases(templates["gsg_paper"])[case]
    followed = trace_shell(shell_case(spec, n, load)).result.followed
    limits = [c for c in followed.critical if c.kind in ("max", "min")]
    assert limits and all(c.refined for c in followed.critical)
    assert all(a.kind != b.kind for a, b in zip(limits, limits[1:]))  # maxima and minima alternate
    assert all(abs(c.index[1] - c.index[0]) == 1 for c in limits)
