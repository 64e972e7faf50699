"""The holding force's closed form (design.grasp_model): the real grasp SOCP's answer under any
finger drive with the closure fixed, the analysis's own drive formulas, and the SAND model's value
at a fixed design equal to that of the traced warm start."""

import math
from dataclasses import replace

import numpy as np
import pytest

from gsgcad.analysis.grasp import grasp
from gsgcad.analysis.palm import analyze_palm
from gsgcad.analysis.palm_drive import apex_stiffness, drive_of, finger_drive
from gsgcad.design import grasp_model
from gsgcad.design.arch_casadi import layout
from gsgcad.design.grasp_model import holding, linearise, min_opening
from gsgcad.design.run import run_from_dict
from gsgcad.design.sand import Sand
from gsgcad.design.warm import guess_metrics, warm_start
from tests.conftest import ROOT


@pytest.fixture(scope="module")
def paper(templates):
    spec = templates["gsg_paper"]
    run, _ = analyze_palm(spec, level="arch", tolerance=0.01, pressure=False)
    return spec, run, finger_drive(spec, run, math.radians(run.metrics["finger_opening_deg"]))


def test_drive_formulas_are_the_analysis_ones(paper):
    spec, run, drive = paper
    m = run.metrics
    mine = drive_of(spec, apex_stiffness(run.point), m["open_stroke_mm"], math.radians(m["finger_opening_deg"]),
                    m["opening_force_N"])
    for f in ("rim_stiffness", "vacuum_moment", "escape_force", "escape_lever", "opening_deg"):
        assert getattr(mine, f) == pytest.approx(getattr(drive, f), rel=1e-12), f


@pytest.mark.parametrize("obj", ["sphere_30", "cube_30"])   # a cage, and a pinch of unequal fingers
def test_closed_form_is_the_socp_under_any_drive(paper, obj):
    """With the closure fixed (same opening), the holding force is C times the binding finger's
    moment: positive homogeneity of the SOCP's value, not a fit, so it holds far from the drive it
    was read at (stiffness x0.5..x2, vacuum moment x0.2..x1.3) to the SOCP's own tolerance."""
    spec, _, drive = paper
    lin = linearise(spec, obj, drive)
    assert lin.mode is not None and lin.value == pytest.approx(
        grasp(spec, next(o for o in spec.scene.objects if o.name == obj), drive).holding_force_N, rel=1e-9)
    for fk, fv in ((2.0, 1.0), (0.5, 1.3), (1.0, 0.2)):
        d2 = replace(drive, rim_stiffness=drive.rim_stiffness * fk, vacuum_moment=drive.vacuum_moment * fv)
        real = grasp(spec, next(o for o in spec.scene.objects if o.name == obj), d2).holding_force_N
        snap = d2.escape_force * d2.escape_lever / spec.fingers.count
        model = holding(lin.params(0), d2.rim_stiffness, d2.vacuum_moment, snap, spec.scene.vacuum_kPa)
        assert model == pytest.approx(real, rel=1e-6)
        assert abs(real / lin.value - 1) > 0.05   # the drives really differ


def test_min_opening_is_the_admission_border(paper, monkeypatch):
    spec, _, drive = paper
    opening = math.radians(drive.opening_deg)
    quick = min_opening(spec, "sphere_30", opening)   # may stop early, far below the design's opening
    monkeypatch.setattr(grasp_model, "FAR_OPENING", 0.0)
    th = min_opening(spec, "sphere_30", opening)
    assert 0 < th <= quick < opening  # the early answer is an upper bound of the border: a safe bound
    assert linearise(spec, "sphere_30", replace(drive, opening_deg=math.degrees(quick))).value > 0
    assert linearise(spec, "sphere_30", replace(drive, opening_deg=math.degrees(th) * 1.001)).value > 0
    # below the border it holds nothing, yet keeps the closure of the border's opening as its model
    below = linearise(spec, "sphere_30", replace(drive, opening_deg=math.degrees(th) * 0.999))
    at = linearise(spec, "sphere_30", replace(drive, opening_deg=math.degrees(th) * 1.001))
    assert below.value == 0.0 and below.min_opening == pytest.approx(th, rel=1e-3)
    assert below.per_moment == pytest.approx(at.per_moment, rel=1e-2) and below.mode == at.mode


def test_sand_holding_at_a_fixed_design_is_the_traced_one():
    """The casadi holding force (opening force, open state, apex stiffness solved as SAND states)
    at a zero trust region equals the closed form on the traced 32-element warm start."""
    run = run_from_dict({"base": "templates/gsg_paper.yaml", "variables": {"palm.wall_thickness": [0.8, 1.4]},
                         "targets": {"holding_force_N.sphere_30": {"min": 1.0}, "finger_opening_deg": {"min": 1.0}}},
                        "test", ROOT)
    lay = layout(run.base, 32)
    g = warm_start(run.base, lay, {"point": {"opening", "open", "linear"}}, ["sphere_30"])
    res = Sand(run, lay, g).solve(g, np.array([1.0]), 0.0, {})
    traced = guess_metrics(g, lay)
    for k in ("holding_force_N.sphere_30", "safety_factor.sphere_30", "finger_opening_deg", "opening_force_N"):
        assert res.metrics[k] == pytest.approx(traced[k], rel=1e-6), k
