"""The energy barrier, the area of the path's negative lobe, read from the continuation's samples; and
what a path without one says."""

import numpy as np
import pytest

from gsgcad.analysis.bench import hard_cases
from gsgcad.analysis.metrics import _barrier, _trapezoid_barrier, bistability_note, palm_centre_metrics
from gsgcad.analysis.palm import run_level
from gsgcad.analysis.palm_shell import shell_case
from gsgcad.mechanics.shell import shell_answer, trace_shell
from gsgcad.spec import load_spec, spec_from_dict, spec_to_dict
from tests.conftest import ROOT


def test_the_lobe_of_a_sine_is_read_to_its_exact_area_from_a_few_samples():
    # F = -sin(pi (d - 1)) on 1 <= d <= 2 (area 2/pi), positive on either side; eight samples on
    # the lobe, unevenly spaced as a continuation's steps are, the zeros between samples
    d = np.array([0.55, 0.8, 1.07, 1.2, 1.4, 1.5, 1.66, 1.8, 1.93, 2.06, 2.3])
    F = -np.sin(np.pi * (d - 1))
    assert _barrier(d, F, 2.0) == pytest.approx(2 / np.pi, rel=3e-3)
    i, i_open = 1, int(np.searchsorted(d, 2.0))
    assert abs(_trapezoid_barrier(d, F, i, i_open, 2.0) / (2 / np.pi) - 1) > 0.015  # what it replaced: 1.9 % low


@pytest.mark.parametrize("case", ["gsg_paper", "near_border"])
def test_the_shell_s_barrier_does_not_depend_on_the_path_s_steps(case):
    # the trapezoid on the default steps read these 0.4 and 5.6 % low against steps a quarter as long
    spec = hard_cases(load_spec(ROOT / "templates" / "gsg_paper.yaml"))[case]
    barrier = {}
    for max_step in (None, 0.005):
        c = shell_case(spec, 16, "point")
        if max_step:
            c["solver"] = c["solver"] | {"max_step": max_step}
        barrier[max_step] = palm_centre_metrics(shell_answer(trace_shell(c)))["energy_barrier_mJ"]
    assert barrier[None] == pytest.approx(barrier[0.005], rel=1e-3)


def test_a_palm_that_is_not_bistable_says_why_and_how_far_from_it():
    paper = load_spec(ROOT / "templates" / "gsg_paper.yaml")
    flat = spec_from_dict(spec_to_dict(paper) | {"palm": spec_to_dict(paper)["palm"] | {"dome_rise": 1.0}}, "flat")
    note = lambda spec: bistability_note(run_level(spec, "shell", 16, pressure=False).point)  # noqa: E731
    assert note(paper) is None
    assert note(flat).startswith("no snap-through: the palm-centre force rises to")
    stiff = note(hard_cases(paper)["stiff_rim"])  # the reference: F_min 0.181 N, 49 % of F_open
    assert stiff.startswith("snaps but does not stay open") and "(48% of it)" in stiff
