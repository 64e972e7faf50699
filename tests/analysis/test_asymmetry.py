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


def test_the_vacuum_path_from_the_open_state_is_checked_too_and_closes_the_paper_palm_axisymmetrically():
    import numpy as np

    from gsgcad.analysis.palm import run_level
    from gsgcad.mechanics.harmonics import _first_max
    from gsgcad.mechanics.shell import harmonic_check

    # the bisection's end on a path whose load falls first is the sample past its first minimum
    assert _first_max(np.array([0.0, -1.0, -2.0, -1.5, -0.5])) == 3
    assert _first_max(np.array([0.0, 1.0, 2.0, 1.5])) == 3
    run = run_level(BASE, "shell", 16)
    onset = asymmetric_onset(BASE, 16, True, run.traced)
    assert asymmetric_onset(BASE, 16)["vacuum"] == onset["vacuum"]  # traced here from the open state alike
    # every sample of the vacuum path, scanned: no cos(n theta) mode sets in before it gives way
    assert onset["vacuum"]["n"] is None and harmonic_check(run.traced["vacuum"], WAVES)["n"] is None
    assert set(onset["vacuum"]) == {"n", "load", "fraction_of_closing", "refined"}


def test_the_summary_says_where_the_palm_opens_or_closes_unevenly():
    from gsgcad.report.analysis_text import onset_lines

    onset = {"point": {"n": None}, "pressure": {"n": 3, "load": 1.73, "fraction_of_opening": 0.95},
             "vacuum": {"n": 4, "load": -0.13, "fraction_of_closing": 0.9}}
    lines = onset_lines({"asymmetric_onset": onset})
    assert lines == ["uneven opening: cos 3θ bifurcation at 1.73 kPa, 95.0% of the axisymmetric opening pressure "
                     "(shell check; a real palm starts to open unevenly there)",
                     "uneven closing: cos 4θ bifurcation at -0.13 kPa, 90.0% of the axisymmetric closing pressure "
                     "(shell check; under vacuum the open palm starts to close unevenly there)"]
    assert onset_lines({"asymmetric_onset": onset | {"vacuum": None}}) == lines[:1]
