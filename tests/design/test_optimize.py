"""`gsgcad optimize` end to end: a run whose optimum is known independently, targets met at the
verified optimum (and at every corner of a robust box), infeasible targets reported as such."""

import csv
import hashlib
import json
import math
import re
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.optimize import brentq

from gsgcad.analysis.analyze import grasp_objects
from gsgcad.analysis.grasp import grasp
from gsgcad.analysis.palm import run_level
from gsgcad.analysis.palm_drive import finger_drive
from gsgcad.design.optimize import _states, optimize
from gsgcad.design.verification import arch_verified, misses
from gsgcad.design.run import WALLS, apply, load_run, run_from_dict
from gsgcad.errors import AnalysisError
from gsgcad.spec import load_spec, spec_to_dict
from tests.conftest import ROOT

GSGCAD = str(Path(sys.executable).with_name("gsgcad"))
BASE = str(ROOT / "templates" / "gsg_paper.yaml")
FAST = {"elements": 16, "verify_tolerance": 0.01}  # a coarse solve: the verification corrects it
# verified at the solve's own level: runs whose answer is checked against the arch itself, or
# whose box holds no design bistable at the shell (the paper palm with its rim at 0.8 mm)
ARCH = {"level": "arch"}


def verified_level(spec, out):
    """An independent run of `spec` at the level and resolution the optimum was verified at."""
    model = out.optimum.models[0]
    return run_level(spec, model["level"], model["resolution"], pressure=False)


def write_run(path: Path, **run) -> Path:
    path.write_text(yaml.safe_dump({"base": BASE, "solver": FAST, "verify": ARCH} | run, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def pinned(tmp_path_factory):
    """One variable pinned by one target: the wall thickness whose opening force is 0.2 N."""
    d = tmp_path_factory.mktemp("pinned")
    f = write_run(d / "run.yaml", variables={"palm.wall_thickness": [0.9, 1.5]},
                  targets={"opening_force_N": {"min": 0.2, "max": 0.2}})
    r = subprocess.run([GSGCAD, "optimize", str(f), "-o", str(d / "out")], capture_output=True, text=True)
    return r, d / "out"


def test_pinned_variable_hits_its_independent_value(pinned):
    r, out = pinned
    assert r.returncode == 0, r.stderr
    spec = load_spec(out / "optimized.yaml")  # the output is a spec as build, molds and analyze take it
    t_opt = spec.palm.wall_thickness
    report = (out / "report.md").read_text()
    resolution = int(report.split("arch level, ")[1].split(" elements")[0])
    # the known value: bisection on the traced path at the resolution the verification used
    base = load_spec(BASE)
    force = lambda t: run_level(apply(base, {"palm.wall_thickness": t}), "arch", resolution,  # noqa: E731
                                pressure=False).metrics["opening_force_N"] - 0.2
    t_known = brentq(force, 1.1, 1.3, xtol=1e-5)
    # an opening force within the verification's 1 % tolerance of 0.2 N, F ∝ t^2.3 here
    assert t_opt == pytest.approx(t_known, abs=2e-3)
    assert abs(force(t_opt)) <= 0.005 * 0.2


def test_outputs_are_complete(pinned):
    r, out = pinned
    names = {"convergence.png", "curves.png", "history.csv", "optimized.yaml", "report.md"}
    if "warning: molds not written" in r.stderr:
        # the mold builder refused this optimum (its own check): the optimiser's outputs stand alone
        assert {p.name for p in out.iterdir()} == names
    else:
        assert {p.name for p in out.iterdir()} == names | {"manifest.json", "molds"}
        manifest = json.loads((out / "manifest.json").read_text())
        assert manifest["spec"]["file"] == "optimized.yaml"
        assert manifest["spec"]["sha256"] == hashlib.sha256((out / "optimized.yaml").read_bytes()).hexdigest()
        assert [s["stage"] for s in manifest["stages"]] == [1, 2, 3]
        assert all((out / s["part"]).is_file() for s in manifest["stages"])
    rows = list(csv.DictReader((out / "history.csv").open()))
    assert rows and {"solve", "round", "iteration", "objective", "inf_pr", "inf_du"} <= set(rows[0])
    report = (out / "report.md").read_text()
    assert "| `palm.wall_thickness` | [0.9, 1.5] | 1 |" in report
    assert "| `opening_force_N` | min 0.2 |" in report and "| NO |" not in report


def test_robust_run_holds_at_every_corner():
    run = run_from_dict({"base": BASE, "solver": FAST,
                         "variables": {"palm.wall_thickness": [0.9, 1.6], "palm.rim_thickness": [0.6, 1.2]},
                         "targets": {"trigger_force_N": {"min": 0.02}, "bistability_margin": {"min": 0.15}},
                         "objective": {"minimize": "opening_force_N"},
                         "robust": {"palm.wall_thickness": 0.05, "E_rel": 0.1}}, "robust", ROOT)
    out = optimize(run)
    tol = out.optimum.error
    for dt in (-0.05, 0.05):
        corner = apply(out.spec, {"palm.wall_thickness": out.spec.palm.wall_thickness + dt})
        m = verified_level(corner, out).metrics
        assert 0.9 * m["trigger_force_N"] >= 0.02 * (1 - tol)  # the softer silicone, E − 10 %
        assert m["bistability_margin"] >= 0.15 * (1 - tol)


def test_infeasible_targets_are_exit_3_naming_each(tmp_path):
    """No wall of the box gives a 2 N trigger force or a 0.5 mJ energy barrier: exit 3 naming each
    target and its shortfall at the best design found, the thickest wall (both grow with it),
    whose values an analysis of its own confirms."""
    f = write_run(tmp_path / "run.yaml", variables={"palm.wall_thickness": [1.2, 1.4]},
                  targets={"trigger_force_N": {"min": 2.0}, "energy_barrier_mJ": {"min": 0.5}})
    r = subprocess.run([GSGCAD, "optimize", str(f), "-o", str(tmp_path / "out")], capture_output=True, text=True)
    assert r.returncode == 3
    assert not (tmp_path / "out").exists()  # nothing is written on failure
    thickest = run_level(apply(load_spec(BASE), {"palm.wall_thickness": 1.4}), "arch", 128, pressure=False).metrics
    for name, bound in (("trigger_force_N", "2"), ("energy_barrier_mJ", "0.5")):
        got = re.search(rf"{name} min {bound}: the best design found gives ([0-9.]+), short by ([0-9.]+)", r.stderr)
        assert got, r.stderr
        assert float(got[1]) == pytest.approx(thickest[name], rel=0.01)
        assert float(got[2]) == pytest.approx(float(bound) - float(got[1]), rel=0.01)


def test_unmeetable_in_api_raises_analysis_error():
    run = run_from_dict({"base": BASE, "solver": FAST, "verify": ARCH, "variables": {"palm.dome_rise": [7.0, 9.5]},
                         "targets": {"open_stroke_mm": {"min": 40.0}}}, "stroke", ROOT)
    with pytest.raises(AnalysisError, match=r"open_stroke_mm min 40: the best design found gives 1\d\.\d+"):
        optimize(run)


def test_monostable_base_starts_from_a_sampled_design(tmp_path):
    """A stiff rim makes the base monostable (no trigger point to start from): the run starts from
    the GP fit of a sample instead and still meets its target."""
    base = tmp_path / "stiff_rim.yaml"
    base.write_text(re.sub(r"rim_thickness: [0-9.]+", "rim_thickness: 1.4", (ROOT / "templates" / "gsg_paper.yaml").read_text()))
    assert not run_level(load_spec(base), "arch", 16, pressure=False).metrics["bistable"]
    run = run_from_dict({"base": str(base), "solver": FAST, "verify": ARCH,
                         "variables": {"palm.rim_thickness": [0.6, 1.5], "palm.wall_thickness": [0.8, 1.4]},
                         "targets": {"bistability_margin": {"min": 0.1}}}, "mono", ROOT)
    out = optimize(run)
    assert out.gp is not None and out.x_start != {"palm.rim_thickness": 1.4, "palm.wall_thickness": 1.0}
    assert out.optimum.metrics["bistability_margin"] >= 0.1 * (1 - out.optimum.error)


def test_cherry_tomato_example_meets_its_targets_at_the_shell():
    """The gentle example end to end, verified at the default level, the shell's (the other two
    run in benchmarks/bench_optimize.py --all): an analysis of its own at the verified resolution
    meets every target (the arch optimum of this box is not bistable at the shell)."""
    out = optimize(load_run(ROOT / "optimize" / "cherry_tomato.yaml"))
    assert out.optimum.models[0]["level"] == "shell"
    assert misses(out.run, out.optimum) == []
    # the manufacturability limit holds at the optimum even where the base is thinner (a 0.6 mm rim)
    # (to IPOPT's bound relaxation, 1e-8 relative)
    assert all(out.x[p] >= out.run.model.limits.min_wall * (1 - 1e-7) for p in out.x if p in WALLS)
    m = verified_level(out.spec, out).metrics
    tol = out.optimum.error
    assert m["bistable"] and 0.02 * (1 - tol) <= m["trigger_force_N"] <= 0.05 * (1 + tol)
    assert m["bistability_margin"] >= 0.15 * (1 - tol) and m["energy_barrier_mJ"] >= 0.03 * (1 - tol)
    assert m["opening_force_N"] == pytest.approx(out.optimum.metrics["opening_force_N"], rel=1e-9)
    # and it opens with less force than the base, whose 0.6 mm rim the limits refuse
    assert m["opening_force_N"] < out.baseline.metrics["opening_force_N"]


def test_energy_barrier_target_hits_its_independent_value():
    """One variable pinned by an energy-barrier target: the wall whose barrier (the area of the
    followed path's negative lobe) is 0.06 mJ, against bisection on the analysis's own barrier at
    the resolution the optimum was verified at."""
    run = run_from_dict({"base": BASE, "solver": FAST, "verify": ARCH, "variables": {"palm.wall_thickness": [0.8, 1.4]},
                         "targets": {"energy_barrier_mJ": {"min": 0.06, "max": 0.06}}}, "barrier", ROOT)
    out = optimize(run)
    assert out.baseline.metrics["energy_barrier_mJ"] < 0.055  # the base is off the target
    resolution = out.optimum.models[0]["resolution"]
    base = load_spec(BASE)
    barrier = lambda t: run_level(apply(base, {"palm.wall_thickness": t}), "arch", resolution,  # noqa: E731
                                  pressure=False).metrics["energy_barrier_mJ"] - 0.06
    t_known = brentq(barrier, 1.0, 1.1, xtol=1e-5)
    t_opt = out.x["palm.wall_thickness"]
    # the barrier within the verification's 1 % tolerance of 0.06 mJ; E ∝ t^6.5 here, so t to 0.15 %
    assert abs(barrier(t_opt)) <= 0.01 * 0.06
    assert t_opt == pytest.approx(t_known, rel=1.5e-3)




HOLD = {"variables": {"palm.wall_thickness": [0.8, 1.4], "palm.dome_rise": [7.0, 10.0]},
        "objective": {"minimize": "opening_force_N"}, "verify": ARCH}


@pytest.fixture(scope="module")
def rim08(tmp_path_factory) -> str:
    """The paper template with its rim wall pinned at 0.8 mm: the grasp and pressure runs below
    bound values of this design, whatever rim the template is tuned to."""
    path = tmp_path_factory.mktemp("rim08") / "gsg_rim08.yaml"
    spec = apply(load_spec(BASE), {"palm.rim_thickness": 0.8})
    path.write_text(yaml.safe_dump(spec_to_dict(spec), sort_keys=False))
    return str(path)


def test_holding_force_target_is_met_by_the_analysis_grasp(rim08):
    """A scene object's holding force as a target: the base holds the 30 mm sphere with 8.6 N, the
    target asks 10 N; the optimum, analysed by `gsgcad analyze`'s own path (arch level, its grasp
    SOCP), holds it with at least that."""
    run = run_from_dict({"base": rim08, "solver": FAST, **HOLD,
                         "targets": {"holding_force_N.sphere_30": {"min": 10.0}, "bistability_margin": {"min": 0.03}}},
                        "hold", ROOT)
    out = optimize(run)
    assert out.baseline.metrics["holding_force_N.sphere_30"] < 10.0   # the target was not met to begin with
    assert misses(run, out.optimum) == []
    # `gsgcad analyze`'s grasp on a palm run of its own (the palm-centre path: no target needs the pressure one)
    palm = verified_level(out.spec, out)
    held = next(g for g in grasp_objects(out.spec, palm) if g.name == "sphere_30")
    assert held.holding_force_N >= 10.0 * (1 - out.optimum.error)
    assert held.holding_force_N == pytest.approx(out.optimum.metrics["holding_force_N.sphere_30"], rel=0.01)
    assert palm.metrics["bistability_margin"] >= 0.03 * (1 - out.optimum.error)


def test_unmeetable_holding_force_names_it_and_the_shortfall(rim08):
    run = run_from_dict({"base": rim08, "solver": FAST, **HOLD, "targets": {"holding_force_N.sphere_30": {"min": 60.0}}},
                        "hold", ROOT)
    with pytest.raises(AnalysisError, match=r"holding_force_N\.sphere_30 min 60: the best design found gives "
                                            r"\d+\.?\d*, short by"):
        optimize(run)


def test_pressure_targets_are_met_at_verification(rim08):
    """Opening and closing pressure (the pressure path's snap and snap-back) as targets."""
    run = run_from_dict({"base": rim08, "solver": FAST, **HOLD,
                         "targets": {"closing_pressure_kPa": {"max": -0.02}, "opening_pressure_kPa": {"max": 0.3}}},
                        "pressure", ROOT)
    out = optimize(run)
    assert out.baseline.metrics["closing_pressure_kPa"] > -0.02   # the base needs less vacuum than asked
    assert misses(run, out.optimum) == []
    m = out.optimum.metrics
    assert m["closing_pressure_kPa"] <= -0.02 * (1 - out.optimum.error) and m["opening_pressure_kPa"] <= 0.3


def test_pressure_verification_reads_the_converged_resolution(templates):
    """The verification's pressure metrics are those of the pressure path traced at the palm-centre
    path's converged resolution, with the Richardson error of that and another resolution."""
    spec = apply(templates["gsg_paper"], {"palm.wall_thickness": 1.318, "palm.dome_rise": 8.62, "palm.rim_thickness": 0.8})
    r, model = arch_verified(spec, 0.005, True)
    direct = run_level(spec, "arch", r.resolution, pressure=True).metrics
    assert r.metrics["opening_pressure_kPa"] == direct["opening_pressure_kPa"]
    assert r.metrics["closing_pressure_kPa"] == direct["closing_pressure_kPa"]
    lo, hi = model["pressure_resolutions"]
    assert r.resolution in (lo, hi) and lo < hi
    assert 0 < model["discretisation_rel_error"] < 0.05


def test_solve_states_keep_the_order_of_the_opening_candidates():
    """A warm start made of the solve's states (when the palm-centre path's candidates met) keeps
    each path's first opening candidate: the pressure path's bifurcation stays its opening."""
    from gsgcad.design.sand import SolveResult
    from gsgcad.design.warm import Guess, opening_role
    u = np.zeros(3)
    g = lambda lam, s: Guess(lam, u, u, True, s)  # noqa: E731
    guesses = {"pressure": {"open_bif": g(0.27, 0.006), "open_limit": g(0.47, 0.02)},
               "point": {"open_bif": g(0.11, 0.10), "open_limit": g(0.11, 0.09)}}
    states = {(0, p, k): g(v.lam * 1.01, 0.0) for p, gs in guesses.items() for k, v in gs.items()}
    res = SolveResult(x={}, metrics={}, corner_metrics=[], violations={}, states=states, status="ok")
    out = _states(res, guesses)
    assert opening_role(out["pressure"]) == "open_bif" and opening_role(out["point"]) == "open_limit"
    assert out["pressure"]["open_bif"].lam == pytest.approx(0.27 * 1.01)


def test_robust_holding_force_holds_at_every_corner(rim08):
    """A holding-force target over a robust box (wall ±0.03 mm, modulus ±10 %): at every corner the
    analysis's own grasp, its drive's elastic terms scaled by the softer silicone, holds the target."""
    run = run_from_dict({"base": rim08, "solver": FAST, **HOLD,
                         "targets": {"holding_force_N.sphere_30": {"min": 9.0}, "bistability_margin": {"min": 0.02}},
                         "robust": {"palm.wall_thickness": 0.03, "E_rel": 0.1}}, "robust hold", ROOT)
    out = optimize(run)
    tol = out.optimum.error
    sphere = next(o for o in out.spec.scene.objects if o.name == "sphere_30")
    for dt in (-0.03, 0.03):
        corner = apply(out.spec, {"palm.wall_thickness": out.spec.palm.wall_thickness + dt})
        palm = verified_level(corner, out)
        drive = finger_drive(corner, palm, math.radians(palm.metrics["finger_opening_deg"]))
        soft = replace(drive, rim_stiffness=0.9 * drive.rim_stiffness, escape_force=0.9 * drive.escape_force)
        assert grasp(corner, sphere, soft).holding_force_N >= 9.0 * (1 - tol)
        assert palm.metrics["bistability_margin"] >= 0.02 * (1 - tol)


def test_shell_verification_hits_the_shell_level_value(tmp_path):
    """One wall pinned by an opening force of 0.2 N, verified at the default level, the shell's
    (space mapping): the arch's forces are less than half the shell's there (its answer, a 1.25 mm
    wall, opens at 0.47 N at the shell); corrected, the optimum is the wall that a bisection with
    the shell analysis itself finds, within the verification's error, and optimized.yaml and
    report.md say at which level it was verified."""
    f = tmp_path / "run.yaml"
    f.write_text(yaml.safe_dump({"base": BASE, "solver": FAST, "variables": {"palm.wall_thickness": [0.7, 1.5]},
                                 "targets": {"opening_force_N": {"min": 0.2, "max": 0.2}}}, sort_keys=False))
    r = subprocess.run([GSGCAD, "optimize", str(f), "-o", str(tmp_path / "out")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    text = (tmp_path / "out" / "optimized.yaml").read_text()
    assert text.splitlines()[0].endswith("verified at the shell level (see report.md)")
    report = (tmp_path / "out" / "report.md").read_text()
    assert "## Targets (verified with the full traced path, shell level)" in report
    resolution = int(report.split("Model: shell level, ")[1].split(" elements")[0])
    start = re.search(r"\| start \| `opening_force_N` \| ([0-9.]+) \| [0-9.]+ \| [0-9.]+ \| ([0-9.]+) \|", report)
    assert start and float(start[2]) > 2 * float(start[1])  # the start's shell force over its arch force
    base = load_spec(BASE)
    force = lambda t: run_level(apply(base, {"palm.wall_thickness": t}), "shell", resolution,  # noqa: E731
                                pressure=False).metrics["opening_force_N"] - 0.2
    t_known = brentq(force, 0.75, 1.0, xtol=1e-5)
    t_opt = yaml.safe_load(text)["palm"]["wall_thickness"]
    assert abs(force(t_opt)) <= 0.005 * 0.2  # half the run's verification tolerance
    # F ∝ t^2.3 near there: a force within 0.5 % is a wall within 0.25 %
    assert t_opt == pytest.approx(t_known, rel=3e-3)


def test_target_met_at_arch_but_not_at_shell_is_exit_3(tmp_path):
    """An opening force of at most 0.12 N: the arch level gives it with walls under about 1.05 mm,
    the shell level with none of the box (its forces are about 2.5 times the arch's): exit 3 naming
    the target, at the shell level, with the thinnest wall's shell value."""
    f = write_run(tmp_path / "run.yaml", variables={"palm.wall_thickness": [0.9, 1.3]}, verify={"level": "shell"},
                  targets={"opening_force_N": {"max": 0.12}})
    thinnest = apply(load_spec(BASE), {"palm.wall_thickness": 0.9})
    assert run_level(thinnest, "arch", 32, pressure=False).metrics["opening_force_N"] < 0.12
    r = subprocess.run([GSGCAD, "optimize", str(f), "-o", str(tmp_path / "out")], capture_output=True, text=True)
    assert r.returncode == 3
    assert "at the shell level" in r.stderr
    got = re.search(r"opening_force_N max 0.12: the best design found gives ([0-9.]+), short by ([0-9.]+)", r.stderr)
    assert got, r.stderr
    shell = run_level(thinnest, "shell", 64, pressure=False).metrics["opening_force_N"]
    assert float(got[1]) == pytest.approx(shell, rel=0.01)
    assert float(got[2]) == pytest.approx(float(got[1]) - 0.12, rel=0.01)
