"""Optimisation run files are validated like specs: one line naming the field, exit 2."""

import subprocess
import sys
from pathlib import Path

import pytest

from gsgcad.design.run import load_run, run_from_dict
from gsgcad.errors import InputError
from tests.conftest import ROOT

GOOD = {"base": "templates/gsg_paper.yaml",
        "variables": {"palm.wall_thickness": [0.8, 1.6], "palm.dome_rise": [6.0, 9.5]},
        "targets": {"trigger_force_N": {"min": 0.02}, "bistability_margin": {"min": 0.1}},
        "objective": {"minimize": "opening_force_N"},
        "robust": {"palm.wall_thickness": 0.05, "E_rel": 0.1}}


def with_(**changes):
    d = {k: (dict(v) if isinstance(v, dict) else v) for k, v in GOOD.items()}
    for path, value in changes.items():
        *head, last = path.split("__")
        node = d
        for h in head:
            node = node[h]
        if value is None:
            node.pop(last)
        else:
            node[last] = value
    return d


def test_examples_and_good_run_validate():
    run = run_from_dict(GOOD, "good", ROOT)
    assert run.variables == {"palm.wall_thickness": (0.8, 1.6), "palm.dome_rise": (6.0, 9.5)}
    # every other metric of DESIGN.md §2, a scene object's included, is a target
    more = run_from_dict(with_(targets={"holding_force_N.sphere_30": {"min": 5.0}, "safety_factor.cube_30": {"min": 2},
                                        "finger_opening_deg": {"min": 30}, "opening_pressure_kPa": {"max": 1},
                                        "closing_pressure_kPa": {"max": -0.01},
                                        "open_stroke_mm": {"min": 10}, "opening_force_N": {"max": 1},
                                        "energy_barrier_mJ": {"min": 0.05}},
                               objective={"maximize": "energy_barrier_mJ"}), "more", ROOT)
    assert set(more.targets) == {"holding_force_N.sphere_30", "safety_factor.cube_30", "finger_opening_deg",
                                 "opening_pressure_kPa", "closing_pressure_kPa", "open_stroke_mm", "opening_force_N",
                                 "energy_barrier_mJ"}
    for f in sorted((ROOT / "optimize").glob("*.yaml")):
        assert load_run(f).base.name


@pytest.mark.parametrize("data, field, reason", [
    (with_(extra=1), "extra", "unknown key"),
    (with_(base="templates/nope.yaml"), "base", "no such spec file"),
    (with_(variables={"palm.wall_thicknes": [1, 2]}), "variables.palm.wall_thicknes", "no such spec field"),
    (with_(variables={"palm.material": [1, 2]}), "variables.palm.material", "not a numeric spec field"),
    (with_(variables={"fingers.count": [2, 4]}), "variables.fingers.count", "integer field"),
    (with_(variables={"palm.outer_diameter": [5, 40]}), "variables.palm.outer_diameter", "valid range [8, 300]"),
    (with_(variables={"palm.wall_thickness": [0, 1]}), "variables.palm.wall_thickness", "valid range (0, 1000]"),
    (with_(variables={"palm.dome_rise": [9, 6]}), "variables.palm.dome_rise", "must be below upper bound"),
    (with_(variables={}), "variables", "at least one design variable"),
    (with_(targets__trigger_force_N={"min": 1, "max": 0.5}), "targets.trigger_force_N.max", "must be >= min"),
    (with_(targets__trigger_force_N={}), "targets.trigger_force_N.min", "min, max or both"),
    (with_(targets__grip_N={"min": 1}), "targets.grip_N", "unknown metric"),
    (with_(targets__holding_force_N={"min": 1}), "targets.holding_force_N", "name it as holding_force_N.<object>"),
    (with_(targets={"holding_force_N.ball": {"min": 1}}), "targets.holding_force_N.ball", "no object 'ball'"),
    (with_(targets={"grasp_mode.sphere_30": {"min": 1}}), "targets.grasp_mode.sphere_30",
     "cannot be a target: a category"),
    (with_(targets__bistable={"min": 1}), "targets.bistable", "cannot be a target: a yes/no verdict"),
    (with_(objective={"maximize": "bistable"}), "objective.maximize", "cannot be an objective: a yes/no verdict"),
    (with_(objective={"minimize": "opening_force_N", "maximize": "trigger_force_N"}), "objective.minimize",
     "exactly one"),
    (with_(objective={"maximize": "palm.cap"}), "objective.maximize", "unknown metric"),
    (with_(robust={"joint.thickness": 0.1}), "robust.joint.thickness", "only design variables"),
    (with_(robust__E_rel=0.5), "robust.E_rel", "below 0.5"),
    (with_(robust={"palm.dome_rise": 2.0}), "robust.palm.dome_rise", "as wide as the variable's range"),
    (with_(limits={"min_wall": 2.0}), "variables.palm.wall_thickness", "below limits.min_wall"),
    (with_(limits={"max_diameter": 20.0}), "limits.max_diameter", "palm.outer_diameter is not a variable"),
    (with_(solver={"elements": 15}), "solver.elements", "multiple of 2"),
    (with_(verify={"level": "reference"}), "verify.level", "'arch' or 'shell'"),
])
def test_refusals_name_the_field(data, field, reason):
    with pytest.raises(InputError) as e:
        run_from_dict(data, "run.yaml", ROOT)
    msg = str(e.value)
    assert msg.startswith(f"run.yaml: {field}: "), msg
    assert reason in msg, msg


def test_bad_run_is_exit_2_with_one_line(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text(f"base: {ROOT / 'templates/gsg_paper.yaml'}\nvariables: {{palm.wall_thickness: [0.8, 2000]}}\n"
                 "targets: {opening_force_N: {min: 0.1}}\n")
    r = subprocess.run([str(Path(sys.executable).with_name("gsgcad")), "optimize", str(f), "-o", str(tmp_path / "o")],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0
    assert "variables.palm.wall_thickness: bounds [0.8, 2000] leave the field's valid range (0, 1000]" in r.stderr
    assert not (tmp_path / "o").exists()
