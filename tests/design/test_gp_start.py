"""The global start: monomial fits recover a known power law, and the GP lands near a pinned optimum."""

from functools import partial

import numpy as np
import pytest
from scipy.optimize import brentq

from gsgcad.analysis.palm import run_level
from gsgcad.design.gp_start import ELEMENTS, fit_monomial, gp_start
from gsgcad.design.optimize import SHELL_SAMPLE_ELEMENTS, _shell_sample
from gsgcad.design.run import apply, run_from_dict
from tests.conftest import ROOT


def test_fit_recovers_an_exact_monomial():
    rng = np.random.default_rng(3)
    X = rng.uniform(0.5, 3.0, size=(9, 2))
    y = 2.0 * X[:, 0] ** 1.5 * X[:, 1] ** -0.5
    c, a, rms, worst = fit_monomial(X, y)
    assert c == pytest.approx(2.0, rel=1e-12)
    assert a == pytest.approx([1.5, -0.5], abs=1e-12)
    assert rms < 1e-12 and worst < 1e-12


def test_gp_start_near_the_pinned_wall():
    """Opening force >= 0.2 N at the thinnest wall: the fitted GP must land on the pinned wall
    (found by bisection on the traced path at the fit's resolution) within its fit error."""
    run = run_from_dict({"base": "templates/gsg_paper.yaml", "variables": {"palm.wall_thickness": [0.9, 1.5]},
                         "targets": {"opening_force_N": {"min": 0.2}},
                         "objective": {"minimize": "palm.wall_thickness"}, "solver": {"gp_samples": 6}}, "gp", ROOT)
    out = gp_start(run)
    _, a, rms, _ = out["fits"]["opening_force_N"]
    assert 2.0 < a[0] < 3.0  # a thin shell's snap force rises faster than t², slower than t³
    assert out["status"] == "optimal"
    force = lambda t: run_level(apply(run.base, {"palm.wall_thickness": t}), "arch", ELEMENTS,  # noqa: E731
                                pressure=False).metrics["opening_force_N"] - 0.2
    t_pinned = brentq(force, 0.9, 1.5, xtol=1e-4)
    assert out["x"]["palm.wall_thickness"] == pytest.approx(t_pinned, rel=2 * rms / a[0] + 0.01)


def test_gp_start_on_shell_samples_lands_on_the_shell_pinned_wall():
    """The same run with the GP fitted on shell samples (a shell-verified run's start): it lands on
    the wall the shell itself pins (its forces are more than twice the arch's, so that wall is
    thinner), by bisection on the shell's traced path at the samples' resolution."""
    run = run_from_dict({"base": "templates/gsg_paper.yaml", "variables": {"palm.wall_thickness": [0.7, 1.5]},
                         "targets": {"opening_force_N": {"min": 0.2}},
                         "objective": {"minimize": "palm.wall_thickness"}, "solver": {"gp_samples": 6}}, "gp", ROOT)
    out = gp_start(run, measure=partial(_shell_sample, run), label="shell")
    _, a, rms, _ = out["fits"]["opening_force_N"]
    force = lambda t: run_level(apply(run.base, {"palm.wall_thickness": t}), "shell", SHELL_SAMPLE_ELEMENTS,  # noqa: E731
                                pressure=False).metrics["opening_force_N"] - 0.2
    t_pinned = brentq(force, 0.7, 1.5, xtol=1e-4)
    assert t_pinned < 0.95  # the arch's wall is about 1.25 mm
    assert out["x"]["palm.wall_thickness"] == pytest.approx(t_pinned, rel=2 * rms / a[0] + 0.01)
    assert "shell" in out["summary"]
