"""The palm's asymmetric onset: the bisection to the first maximum finds what a scan of every path
sample finds, and tells a palm that opens unevenly from one that opens axisymmetrically."""

from __future__ import annotations

import pytest

from gsgcad.analysis.asymmetry import WAVES, asymmetric_onset
from gsgcad.analysis.bench import hard_cases
from gsgcad.analysis.palm_shell import shell_case
from gsgcad.mechanics import analyze_shell
from gsgcad.spec import load_spec

BASE = load_spec("templates/gsg_paper.yaml")


def _scanned(spec, n: int, load: str) -> dict:
    case = shell_case(spec, n, load)
    case["harmonics"] = {"n_min": WAVES.start, "n_max": WAVES.stop - 1}  # every sample, to the path's end
    return analyze_shell(case)


@pytest.mark.parametrize("name, load", [("thin_dome", "point"), ("gsg_paper", "pressure")])
def test_onset_is_the_full_scans_first_bifurcation_before_the_maximum(name, load):
    spec = hard_cases(BASE)[name]
    onset = asymmetric_onset(spec, 16)[load]
    full = _scanned(spec, 16, load)
    top = full["limit_points"][0]
    assert top["kind"] == "max"
    assert onset["n"] == full["harmonics"]["n"] is not None and onset["refined"]
    assert onset["load"] == pytest.approx(full["harmonics"]["load_factor"], rel=1e-9)
    assert full["harmonics"]["displacement"] > top["displacement"]  # before the snap (d < 0 downwards)
    assert 0 < onset["fraction_of_opening"] < 1


def test_paper_palm_opens_axisymmetrically_under_the_object_and_the_scan_agrees():
    onset = asymmetric_onset(BASE, 16, pressure=False)
    assert set(onset) == {"point", "model"} and onset["point"]["n"] is None
    full = _scanned(BASE, 16, "point")
    # the first bifurcation anywhere on the path, if any, lies past the opening force's maximum
    h, top = full["harmonics"], full["limit_points"][0]
    assert h["n"] is None or h["displacement"] < top["displacement"]


def test_onset_is_refined_and_resolution_independent_where_the_chord_guess_misses():
    # large_50's pressure path at 64 elements: Newton from the step's chord misses the hyperplanes
    # in the middle of the step where n = 3 sets in; found from the nearest state instead, the onset
    # is the one 32 elements find (it was reported unrefined at the step's end, 1.5 % later, and
    # n = 2 came first)
    spec = load_spec("templates/large_50.yaml")
    coarse, fine = (asymmetric_onset(spec, n)["pressure"] for n in (32, 64))
    assert fine["refined"] and coarse["refined"] and fine["n"] == coarse["n"] == 3
    assert fine["load"] == pytest.approx(coarse["load"], rel=2e-3)


def test_analyze_checks_the_paths_its_ladder_traced(monkeypatch):
    # the onset is the check of the answering run's own paths: no path is traced twice
    from gsgcad.analysis import analyze as analyze_module
    from gsgcad.analysis import asymmetry, palm

    traced = []
    real = palm.LEVELS["shell"][1]

    def counting(case, **start):
        traced.append(case["loads"].get("apex", "pressure"))
        return real(case, **start)

    monkeypatch.setitem(palm.LEVELS, "shell", (palm.LEVELS["shell"][0], counting))
    monkeypatch.setattr(asymmetry, "trace_shell", counting)
    out, run, _ = analyze_module.analyze(BASE, level="shell", tolerance=0.05)
    runs = out["model"]["resolution"], out["model"]["compared_with_resolution"]
    assert len(traced) == 3 * len(runs)  # three paths per ladder run (point, pressure, vacuum), none for the check
    assert out["asymmetric_onset"]["pressure"]["n"] == 3
