"""Palm levels from the spec: metrics read correctly, the exported frame is the arch level, and
every template is bistable with margin at the level that meets its tolerance."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gsgcad.analysis.metrics import palm_centre_metrics, pressure_metrics
from gsgcad.analysis.palm import analyze_palm, run_level
from tests.conftest import ROOT

GSGCAD = str(Path(sys.executable).with_name("gsgcad"))


def synthetic_answer(a=1.0, b=3.0, c=5.0, k=0.2, n=4001):
    """F(d) = k d (d − b)(d − c) + a-free cubic through 0, b, c: zeros at the closed state, the
    unstable equilibrium b and the open state c. Its extremes and lobe area are closed-form."""
    d = np.linspace(0, 6.0, n)
    F = k * d * (d - b) * (d - c)
    # stationary points of d³ − (b+c)d² + bc d: 3d² − 2(b+c)d + bc = 0
    roots = np.sort(np.roots([3, -2 * (b + c), b * c]))
    extremes = [(r, k * r * (r - b) * (r - c)) for r in roots]
    d = np.sort(np.r_[d, roots])
    F = k * d * (d - b) * (d - c)
    ans = {"path": {"displacement": (-d).tolist(), "load_factor": F.tolist(), "stable": [True] * len(d)},
           "limit_points": [{"kind": "max", "load_factor": extremes[0][1], "displacement": -extremes[0][0], "refined": True},
                            {"kind": "min", "load_factor": extremes[1][1], "displacement": -extremes[1][0], "refined": True}],
           "bifurcations": [], "stable_states": [{"load_factor": 0.0, "displacement": -c}]}
    # -∫_b^c F dd for F = k(d³ − (b+c)d² + bc d)
    P = lambda x: k * (x**4 / 4 - (b + c) * x**3 / 3 + b * c * x**2 / 2)  # noqa: E731
    return ans, extremes, -(P(c) - P(b))


def test_metrics_of_a_closed_form_path():
    ans, ((_, fmax), (_, fmin)), barrier = synthetic_answer()
    m = palm_centre_metrics(ans)
    assert m["opening_force_N"] == pytest.approx(fmax, rel=1e-12)
    assert m["trigger_force_N"] == pytest.approx(-fmin, rel=1e-12)
    assert m["bistable"] and m["bistability_margin"] == pytest.approx(-fmin / fmax, rel=1e-12)
    assert m["open_stroke_mm"] == pytest.approx(5.0)
    assert m["energy_barrier_mJ"] == pytest.approx(barrier, rel=1e-5)
    p = pressure_metrics(ans)
    assert p == {"opening_pressure_kPa": pytest.approx(fmax), "closing_pressure_kPa": pytest.approx(fmin)}


def test_closing_pressure_is_the_lobe_that_ends_at_the_open_state():
    # past the snap a pressure path may pass other unloaded shapes (zero crossings at d = 5.0 and
    # 4.0, unstable) before the open state at 15.5: their lobe (-0.26, as gsg_paper's shell path at
    # d = 6.4) is not where the open palm gives way under a vacuum; the lobe ending at the open state
    # is (-0.145), whether or not the path's last lobe before it is the deepest
    p = [0.0, 0.6, 0.63, 0.3, -0.05, -0.26, -0.05, 0.2, 0.9, 0.2, -0.02, -0.145, -0.02, 0.0, 0.5]
    d = [0.0, 1.0, 1.4, 3.0, 5.0, 6.4, 5.0, 4.0, 2.1, 5.0, 13.5, 14.6, 15.3, 15.5, 16.0]
    ans = {"path": {"displacement": [-x for x in d], "load_factor": p},
           "limit_points": [{"kind": "max", "load_factor": 0.63, "displacement": -1.4}], "bifurcations": [],
           "stable_states": [{"load_factor": 0.0, "displacement": -15.5}]}
    assert pressure_metrics(ans) == {"opening_pressure_kPa": 0.63, "closing_pressure_kPa": -0.145}
    # a zero crossing nearer the open state than the lobe's own start decides which lobe it is
    ans["stable_states"] = [{"load_factor": 0.0, "displacement": -5.0}]
    assert pressure_metrics(ans)["closing_pressure_kPa"] == -0.26


def test_monostable_path_has_no_trigger():
    ans, *_ = synthetic_answer(b=3.0, c=5.0)
    F = np.asarray(ans["path"]["load_factor"]) + 10.0  # lifted: never negative, no open state
    ans["path"]["load_factor"] = F.tolist()
    for c in ans["limit_points"]:
        c["load_factor"] += 10.0
    ans["stable_states"] = []
    m = palm_centre_metrics(ans)
    assert m["opening_force_N"] is not None and m["bistable"] is False and m["trigger_force_N"] is None
    assert pressure_metrics(ans)["closing_pressure_kPa"] is None


def test_exported_frame_is_the_arch_level(tmp_path):
    spec = ROOT / "templates" / "gsg_paper.yaml"
    frame = tmp_path / "arch.json"
    r = subprocess.run([GSGCAD, "analyze", str(spec), "--level", "arch", "--tolerance", "0.5", "--json",
                        "--export-frame", str(frame)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    mine = json.loads(r.stdout)
    r = subprocess.run([GSGCAD, "frame", str(frame), "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    theirs = json.loads(r.stdout)
    case = json.loads(frame.read_text())
    assert case["load"] == [{"node": len(case["nodes"]) // 2, "fx": 0.0, "fy": -1.0}]  # 1 N: load factors in N
    assert len(case["elements"]) == mine["model"]["resolution"]
    assert palm_centre_metrics(theirs)["opening_force_N"] == pytest.approx(mine["opening_force_N"], rel=1e-9)


@pytest.mark.parametrize("template", ["gsg_paper", "berry_small", "large_50"])
def test_templates_bistable_with_margin_at_the_level_that_meets_their_tolerance(templates, template):
    # the margin is -F_min / F_open and the estimate bounds F_min's error relative to F_open
    run, model = analyze_palm(templates[template])
    m = run.metrics
    assert model["tolerance_met"] and model["estimated_rel_error"] <= templates[template].analysis.tolerance
    assert m["bistable"] and m["bistability_margin"] - model["estimated_rel_error"] >= 0.1
    assert m["closing_pressure_kPa"] < 0 < m["opening_pressure_kPa"]


def test_paper_grasp_with_the_palms_own_drive(templates):
    """Section III of the paper: ~10 N on the 30 mm sphere, clearly less on the 30 mm cube at the same
    vacuum. With the finger drive taken from the palm model (shell level: the arch's rim springs
    swing the fingers 70 deg where the shell's rim wall gives 47), the sphere must land within a
    factor of two of 10 N and the cube below it."""
    from gsgcad.analysis.analyze import grasp_objects

    run = run_level(templates["gsg_paper"], "shell", 16)
    assert 20 < run.metrics["finger_opening_deg"] < 90
    held = {g.name: g for g in grasp_objects(templates["gsg_paper"], run)}
    assert 5.0 <= held["sphere_30"].holding_force_N <= 20.0
    assert held["sphere_30"].grasp_mode == "cage"
    assert 0 < held["cube_30"].holding_force_N < 0.6 * held["sphere_30"].holding_force_N


def test_the_palm_plot_shows_the_pumps_paths_when_they_were_traced(templates, tmp_path):
    import matplotlib.image as mpimg

    from gsgcad.analysis.analyze import analyze
    from gsgcad.report.palm_plot import plot_palm

    result, run, _ = analyze(templates["gsg_paper"], level="shell", tolerance=0.05)
    plot_palm(result, run.point, str(tmp_path / "with.png"), run.pressure, run.vacuum)
    plot_palm(result, run.point, str(tmp_path / "without.png"))
    assert run.pressure is not None and run.vacuum is not None
    # a third panel, the chamber pressure: 2.4 in more at 120 dpi
    heights = [mpimg.imread(tmp_path / f).shape[0] for f in ("with.png", "without.png")]
    assert heights == [1056, 768]
