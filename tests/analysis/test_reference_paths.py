"""Reference-level paths: the clamped-cap pressure snap against Budiansky (1959), the paper
template's reference metrics, bistability on a sliding rim, and mesh convergence."""

import numpy as np
import pytest

from gsgcad.analysis.reference import _open_state, palm_centre_path, pressure_path, reference_palm
from gsgcad.analysis.reference_material import Hyperelastic, hyperelastic
from gsgcad.analysis.reference_mesh import palm_mesh
from gsgcad.analysis.reference_model import palm_model
from gsgcad.analysis.metrics import palm_centre_metrics, pressure_metrics
from gsgcad.analysis.palm import run_level
from gsgcad.analysis.snap_metrics import path_answer
from gsgcad.errors import AnalysisError
from gsgcad.materials import material

from tests.analysis.test_reference_model import _palm, _shallow_cap

NU = 0.3  # Budiansky's curve is for ν = 0.3


@pytest.mark.parametrize("lam, budiansky", [(4, 0.578), (5, 0.629), (7, 1.068), (8, 1.13)])
def test_clamped_cap_snap_pressure_is_budianskys(lam, budiansky):
    """Axisymmetric snap pressure of a clamped shallow cap, p/p_cl against λ (reference README).
    Budiansky's values are for thin shallow-shell theory, digitised from a chart (about ±0.01 to
    0.015 in p/p_cl, 2 % near λ = 4-5). The cap: t = 1 mm, base radius 80 mm, rise from
    λ = 2[3(1−ν²)]^¼ √(H/t), so H/a ≤ 0.12 and t/R ≤ 1/335. Measured: -2.4, -2.4, -1.2, -0.6 %.
    On a deeper cap (base radius 40 mm, H/a up to 0.24) λ = 8 comes out 3 % high: the shallow
    theory's own error, which shrinks as the cap flattens."""
    t, a = 1.0, 80.0
    rise = (lam / (2 * (3 * (1 - NU**2)) ** 0.25)) ** 2 * t
    spec = _shallow_cap(a=a, rise=rise, t=t)
    R = spec.palm.sphere_radius
    mu = 0.01
    law = Hyperelastic(mu / 2, 0.0, 0.0, 2 * mu * (1 + NU) / (3 * (1 - 2 * NU)))
    p_cl = 2 * law.youngs_modulus * t**2 / (R**2 * np.sqrt(3 * (1 - NU**2)))
    path = pressure_path(palm_model(palm_mesh(spec, 1, rim="clamped"), law, None), 2.5 * rise)
    p_snap = pressure_metrics(path_answer(path["d_mm"], path["p_kPa"]))["opening_pressure_kPa"] / 1000
    assert p_snap / p_cl == pytest.approx(budiansky, rel=0.03)


@pytest.fixture(scope="module")
def paper(templates):
    return reference_palm(templates["gsg_paper"], resolution=2)


def test_paper_template_reference_metrics(paper, templates):
    """The CI reference case: the metrics come from the traced path, carry their model, the two
    resolutions agree to a few percent, and the paper template is bistable with margin."""
    m = paper
    d, F = m["path"]["d_mm"], m["path"]["F_N"]
    assert m["model"]["level"] == "reference" and m["model"]["library"].startswith("felupe ")
    assert m["model"]["elements"] > 0 and m["model"]["wall_time_s"] > 0
    assert 0 < m["model"]["estimated_rel_error"] < 0.05
    # the opening force is the refined first peak of the path, F_min the lowest point after it
    i_peak = int(np.argmax(F))
    assert m["opening_force_N"] == pytest.approx(F[i_peak], rel=0.01)
    assert m["F_min_N"] == pytest.approx(F[i_peak:].min(), abs=0.01 * m["opening_force_N"])
    assert m["bistable"] == (m["trigger_force_N"] is not None and m["open_stroke_mm"] is not None)
    assert m["bistability_margin"] == (-m["F_min_N"] / m["opening_force_N"] if m["bistable"] else 0.0)
    assert m["opening_pressure_kPa"] > 0
    assert np.all(np.diff(m["pressure_path"]["d_mm"][:5]) > 0)
    # the default template is bistable with margin at this level too, by more than its own error
    # (the margin is -F_min / F_open, and F_min's error is relative to F_open)
    assert m["bistable"] and m["bistability_margin"] - m["model"]["rel_error_by_metric"]["F_min_N"] >= 0.1
    # the fingers' swing (the rim's turn at the open state) and the closing pressure: the shell level,
    # an independent model of the same palm, finds them within a few percent
    err = m["model"]["rel_error_by_metric"]
    shell = run_level(templates["gsg_paper"], "shell", 32).metrics
    assert 20 < m["finger_opening_deg"] < 90
    assert shell["finger_opening_deg"] == pytest.approx(m["finger_opening_deg"], rel=0.03 + err["finger_opening_deg"])
    assert m["closing_pressure_kPa"] < 0
    assert shell["closing_pressure_kPa"] == pytest.approx(
        m["closing_pressure_kPa"], abs=(0.03 + err["closing_pressure_kPa"]) * m["opening_pressure_kPa"])
    # the closing path starts from the palm-centre path's last state and crosses zero pressure at
    # the open state that path found at zero force: one unloaded equilibrium, two loadings (the
    # palm-centre path extrapolates to F = 0 linearly from up to 3 % of F_min: here, under the 15 mm
    # sphere, its rim turn is 0.19 % off; with the bench's 1 mm one, d 0.24 % short)
    closing = {k: np.asarray(v) for k, v in m["closing_path"].items()}
    there = path_answer(d, F, {"rot": np.asarray(m["path"]["rim_rot"])})["stable_states"][0]
    here = _open_state(closing)
    assert here["d_mm"] == pytest.approx(-there["displacement"], rel=5e-3)
    assert abs(np.degrees(here["rim_rot"])) == pytest.approx(m["finger_opening_deg"], rel=1e-12)
    assert here["rim_rot"] == pytest.approx(there["record"]["rot"], rel=5e-3)


@pytest.mark.slow
def test_sliding_rim_makes_a_deep_dome_bistable():
    """A 31 mm palm's dome (t = 1, H = 9 mm: λ ≈ 7.3 > 5.75) on a rim that may slide and rotate
    (DESIGN.md §4) snaps and stays everted: F turns negative (the lower sphere holds the dome back)
    and returns to zero at the open state, near the mirror image of the dome (apex travel 2H)."""
    spec = _palm(outer_diameter=31.0, wall_thickness=1.0, dome_rise=9.0, chamber_height=12.0,
                 rim_thickness=0.8)
    law = hyperelastic(material(spec.palm.material))
    H = spec.palm.dome_rise
    path = palm_centre_path(palm_model(palm_mesh(spec, 2, rim="roller"), law, 15.0), 15.0, 2.5 * H)
    m = palm_centre_metrics(path_answer(path["d_mm"], path["F_N"]))
    assert m["bistable"] and m["trigger_force_N"] > 0 and m["energy_barrier_mJ"] > 0
    assert m["open_stroke_mm"] == pytest.approx(2 * H, rel=0.1)


@pytest.mark.slow
def test_opening_force_converges_with_the_mesh(templates, paper):
    """Opening force of the paper template at 1, 2 (the CI case's two runs) and 4 elements through
    the thickness: the change shrinks by more than half per refinement, and the CI case's
    Richardson estimate (order 1 assumed) covers the error the finer mesh shows."""
    spec = templates["gsg_paper"]
    law = hyperelastic(material(spec.palm.material))
    path = palm_centre_path(palm_model(palm_mesh(spec, 4), law, 15.0), 15.0, 2.5 * spec.palm.dome_rise)
    f1, f2 = paper["model"]["coarser"][0]["opening_force_N"], paper["opening_force_N"]
    f4 = palm_centre_metrics(path_answer(path["d_mm"], path["F_N"]))["opening_force_N"]
    assert abs(f4 - f2) < 0.5 * abs(f2 - f1)
    assert abs(f4 - f2) / f4 < paper["model"]["rel_error_by_metric"]["opening_force_N"]


@pytest.mark.slow
@pytest.mark.parametrize("template", ["berry_small", "large_50"])
def test_other_templates_are_bistable_with_margin_at_the_reference_level(templates, template):
    """The other templates, loaded by their own first scene object: bistable by a margin of 0.1
    beyond the reference's own error in F_min (4 elements through the wall: one element cannot
    follow the large palm's path, so its order is assumed)."""
    m = reference_palm(templates[template], resolution=4)
    assert m["bistable"]
    assert m["bistability_margin"] - m["model"]["rel_error_by_metric"]["F_min_N"] >= 0.1


def test_a_closing_path_that_never_falls_below_zero_is_an_analysis_error_not_an_open_state():
    # the paper palm's rim at 0.3 mm (the fingers 70 deg open): felupe's closing path at 4 and 8
    # elements through the wall stayed at or above zero pressure; that was an IndexError
    closing = {"p_kPa": np.array([0.0, 0.01, 0.02]), "d_mm": np.array([5.0, 4.9, 4.8]), "rim_rot": np.zeros(3)}
    with pytest.raises(AnalysisError, match="does not fall below zero"):
        _open_state(closing)
    closing["p_kPa"] = np.array([0.02, 0.01, -0.01])
    assert _open_state(closing)["d_mm"] == pytest.approx(4.85)
