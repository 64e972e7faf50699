"""The palm's shell case: its rim wall's physical transverse shear and its pressure path's step
limit keep the pressure path whole; its closing pressure is the open state's; its dome alone
against the reference's; its finger opening is the rim block's turn."""

import numpy as np
import pytest

from gsgcad.analysis.bench import REFERENCE_INDENTER_MM, STORE, hard_cases
from gsgcad.analysis.metrics import palm_centre_metrics, pressure_metrics, read_path
from gsgcad.analysis.palm import analyze_palm, run_level
from gsgcad.analysis.palm_shell import dome_case, shell_case
from gsgcad.analysis.reference import dome_opening_pressure, dome_point_path
from gsgcad.analysis.reference_mesh import palm_mesh
from gsgcad.analysis.reference_store import load_reference, reference_key
from gsgcad.geometry.profile import palm_meridian
from gsgcad.mechanics import analyze_shell
from gsgcad.mechanics.shell import trace_shell
from gsgcad.spec import load_spec
from tests.conftest import ROOT


def test_the_everted_thick_palm_under_pressure_does_not_fold_at_its_sheared_rim():
    # a linear law on Green's shear x_s.d (|x_s| sin of the angle) softens: at 64 elements the rim
    # wall just above the block kinked into a one-element shear hinge (shear 0.5, curvature
    # 1.6/mm) at 5.8 kPa past the open state, and the path folded back and wandered for 2000 steps
    spec = hard_cases(load_spec(ROOT / "templates" / "gsg_paper.yaml"))["thick_deep"]
    case = shell_case(spec, 64, "pressure")
    case["solver"] = {"max_angle": 0.15}  # the whole path, on past the open state
    answer = analyze_shell(case)
    assert answer["status"] == "ok"
    open_at = max(-s["displacement"] for s in answer["stable_states"])
    assert open_at > 15.0  # the everted state
    assert all(-c["displacement"] < open_at for c in answer["limit_points"])


@pytest.mark.parametrize(("case", "n"), [("gsg_paper", 16), ("thin_dome", 28), ("thin_dome", 32)])
def test_the_closing_pressure_is_the_vacuum_that_snaps_the_open_state_closed(case, n):
    # The ladder traces the vacuum from the palm-centre path's open state to where it gives way.
    # Independently: the whole pressure path from the closed state passes other unloaded shapes past
    # its opening pressure before the open state (gsg_paper's shell two lobes, -0.26 and -0.149 kPa;
    # the thin dome's seven) and then the open state itself; its lobe ending there is the same
    # limit point. (With steps turning the tangent up to 0.25 rad the thin dome's whole path at 28
    # and 32 came back from its post-snap lobes onto its own primary branch and ran off through the
    # closed state: 0.15 here.) The first lobe past the opening pressure is not it.
    base = load_spec(ROOT / "templates" / "gsg_paper.yaml")
    spec = base if case == "gsg_paper" else hard_cases(base)[case]
    run = run_level(spec, "shell", n)
    whole = shell_case(spec, n, "pressure")
    whole["solver"] = {"max_angle": 0.15}
    answer = analyze_shell(whole)
    assert answer["status"] == "ok"
    m = pressure_metrics(answer)
    # both limit points are refined, to ~1e-6 of the opening pressure (the scale the closing
    # pressure's error is measured on; the thin dome's closing pressure is 3 % of it)
    assert m["closing_pressure_kPa"] is not None
    assert run.metrics["closing_pressure_kPa"] == pytest.approx(m["closing_pressure_kPa"], abs=1e-6 * m["opening_pressure_kPa"])
    assert run.metrics["opening_pressure_kPa"] == pytest.approx(m["opening_pressure_kPa"], rel=1e-6)
    p = np.asarray(answer["path"]["load_factor"])
    below = int(np.argmax((p < 0) & (np.arange(p.size) > int(np.argmax(p > 0.9 * m["opening_pressure_kPa"])))))
    first = below + int(np.argmax(p[below:] >= 0))  # the first negative lobe past the opening pressure
    assert p[below:first].min() < m["closing_pressure_kPa"] - 0.05 * m["opening_pressure_kPa"]  # deeper, elsewhere
    # the ladder's pressure path stops one step past the opening pressure
    assert -min(run.pressure["path"]["displacement"]) < 0.5 * spec.palm.dome_rise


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


def test_the_dome_alone_ends_in_the_section_normal_to_its_mid_surface_as_the_shells_edge(templates):
    # felupe's dome alone is the shell's dome: cut normal to the mid-surface at the rim, not on the
    # wall's face r = a as the palm's dome is (there its clamped section stood 1/cos(phi_rim) tall)
    spec = templates["gsg_paper"]
    m = palm_meridian(spec, 2)
    for rim in ("clamped", "roller"):
        pm = palm_mesh(spec, 2, rim)
        z, r = pm.mesh.points[pm.rim].T
        angle = np.arctan2(r, z - m.center_z)  # each end-face node's angle about the sphere's centre
        assert np.ptp(angle) < 1e-12 and angle[0] == pytest.approx(m.rim_angle, abs=1e-12)
        assert np.ptp(np.hypot(r, z - m.center_z)) == pytest.approx(spec.palm.wall_thickness, rel=1e-9)


def test_the_clamped_dome_alone_opens_near_linear_bending_and_layered_bending_overshoots(templates):
    # cut as the shell's edge, the dome alone under chamber pressure (felupe at 2 elements through
    # the wall: 6.177 kPa, 0.09 % from 4; shell 64 linear 6.027 kPa, -2.4 %, layered 6.80, +10 %):
    # the small-strain bending the palm's shell uses is the nearer. (Cut on r = a the clamped
    # section's lean made felupe's dome open at 6.92 kPa, which layered bending seemed to match.)
    spec = templates["gsg_paper"]
    ref = dome_opening_pressure(spec, "clamped", 2)
    linear = pressure_metrics(analyze_shell(dome_case(spec, 64, "clamped")))["opening_pressure_kPa"]
    layered = pressure_metrics(analyze_shell(dome_case(spec, 64, "clamped") | {"bending": "layered"}))["opening_pressure_kPa"]
    assert abs(linear / ref - 1) < 0.03
    assert layered / ref > 1.08


def test_the_dome_alone_pushed_on_a_roller_opens_within_2_percent_and_its_trough_is_shallow(templates):
    # under the object's load, apart from the junction (felupe at 1 element through the wall, its
    # sphere 1 mm: 0.2362 N, 0.16 % from 4; shell 64: 0.2328 N): the opening force is the shell's
    # to 1.5 %, the trough 3-4 % of it shallow, the dome's own error, which the palm's junction fit
    # cancels (the templates' troughs within 0.5 %)
    spec = templates["gsg_paper"]
    ref = dome_point_path(spec, 1)
    answer = analyze_shell(dome_case(spec, 64, "roller", "point"))
    f_open, trough = palm_centre_metrics(answer)["opening_force_N"], read_path(answer)[2].trough
    assert abs(f_open / ref["opening_force_N"] - 1) < 0.02
    assert 0.02 < (trough - ref["F_min_N"]) / ref["opening_force_N"] < 0.06


def test_the_finger_opening_is_the_rim_blocks_turn_as_the_references_bottom_face_reads_it(templates):
    # the joints hang from the rim block's bottom face, whose chord felupe's solid turns by; the
    # shell's block is centred on the link's outer node. The dome's end node, read until session 9,
    # turns with the dome's edge bent across the link: 7-8 % wide of the solid on the thin dome
    spec = load_spec(ROOT / "templates" / "gsg_paper.yaml")
    cases = hard_cases(spec) | {k: templates[k] for k in ("berry_small", "large_50")}
    for name in ("gsg_paper", "near_border", "thin_dome", "berry_small", "large_50"):
        ref = load_reference(STORE, name, reference_key(cases[name], REFERENCE_INDENTER_MM, 8))
        assert ref is not None, f"no stored reference at 8 for {name}"
        n = 32
        case = shell_case(cases[name], n, "point")
        case["record"] = [{"node": n, "dof": "rot"}, {"node": n + 1, "dof": "rot"}]
        answer = analyze_shell(case)
        opened = [s["record"] for s in answer["stable_states"] if s["displacement"] != 0.0]
        dome_edge, block = (abs(np.degrees(v)) for v in opened[0].values())
        shell = run_level(cases[name], "shell", n, pressure=False).metrics["finger_opening_deg"]
        assert shell == pytest.approx(block, rel=1e-12)
        assert block == pytest.approx(ref["finger_opening_deg"], rel=0.03)
        if name == "thin_dome":
            assert dome_edge > 1.06 * ref["finger_opening_deg"]


def test_the_ladders_own_estimates_cover_the_stroke_and_barrier_errors_against_the_reference(templates):
    # the estimates are the discretisation change plus the worst the bench measured at 64 elements;
    # the answer's resolution is another (16 on the templates), so they need not cover it: they do
    for name in ("gsg_paper", "berry_small", "large_50"):
        spec = templates[name]
        ref = load_reference(STORE, name, reference_key(spec, REFERENCE_INDENTER_MM, 8))
        run, model = analyze_palm(spec, pressure=False)
        assert run.level == "shell"
        for metric, estimate in (("open_stroke_mm", "open_stroke_rel_error"), ("energy_barrier_mJ", "energy_barrier_rel_error")):
            error = abs(run.metrics[metric] / ref[metric] - 1)
            assert 0 < error <= model[estimate], (name, metric, error, model[estimate])
