"""Zero-load states are equilibria, or the path says it could not find one (frame and shell).

critical.step_root solves the state where λ = 0 inside an accepted step, on the step's own
hyperplanes, starting Newton from the chord between the bracket ends. Where the path bends
within the step the chord can start Newton off the path (measured on a shell: the chord's
middle 124-262 N off equilibrium); the corrector then failed at every try and the bracket's
chord point was returned as the state. Here the corrector is made to fail from every chord
guess (it converges only from the step's tangent predictor), as it did there."""

import numpy as np
import pytest

import gsgcad.mechanics.continuation as continuation
from gsgcad.mechanics.case import parse_case
from gsgcad.mechanics.continuation import trace
from gsgcad.mechanics.examples import cosine_beam
from gsgcad.mechanics.frame import FrameModel
from gsgcad.mechanics.linalg import factor
from gsgcad.mechanics.shell import _problem
from gsgcad.mechanics.shell_model import build

from .shell_caps import cap_case, rise_parameter_angle


def _snapping_beam():
    """The 16-element cosine beam, mid-span rotation held (Q = 3 > 4/√3: bistable): it snaps
    through to a stable inverted state at zero load."""
    fc = parse_case(cosine_beam(16, constrained=True))
    return FrameModel(fc).problem(), fc.max_abs


def _everting_cap():
    """A roller-rim spherical cap, λ = 6 > 5.5 (bistable, test_shell_bistability), its apex pushed
    through 2.3 rises by a point load: it everts to a stable state at zero load."""
    alpha = rise_parameter_angle(6.0, 1000.0, 0.3)
    rise = 1000.0 * (1.0 - np.cos(alpha))
    model, max_abs = build(cap_case(alpha, 1000.0, 40, 0.3, edge="roller", loads={"apex": -1.0},
                                    max_abs=2.3 * rise))
    return _problem(model, max_abs), max_abs


SNAPPERS = [_snapping_beam, _everting_cap]


def _newton_correction(problem, u: np.ndarray, lam: float) -> float:
    """Size of the Newton correction K⁻¹r at (u, λ), in the corrector's units (1/tol_scale)."""
    r, K = problem.assemble(u, lam)
    return float(np.max(np.abs(problem.tol_scale * factor(K, problem.symmetric).solve(r))))


def _failing_from_chords(problem, refuse=lambda: False):
    """The problem with a corrector that fails from any guess but the tangent predictor
    base + h·t, and always while refuse() is true."""
    compiled = problem.corrector

    def corrector(arc, base, t, h, u, lam, tol, max_iter, project=None):
        predictor = np.array_equal(u, base.u + h * t.u) and lam == base.lam + h * t.lam
        if refuse() or not predictor:
            return None
        return compiled(arc, base, t, h, u, lam, tol, max_iter, project)

    return continuation.Problem(**{**problem.__dict__, "corrector": corrector})


@pytest.mark.parametrize("snapper", SNAPPERS)
def test_zero_load_state_is_an_equilibrium_when_newton_fails_from_the_chord(snapper):
    problem, max_abs = snapper()
    reference = trace(problem, max_abs=max_abs)
    res = trace(_failing_from_chords(problem), max_abs=max_abs)
    assert res.status == "ok"
    assert len(reference.stable_states) == len(res.stable_states) == 1
    for e in res.followed.zero_load:
        assert _newton_correction(problem, e.u, e.lam) <= 1e-9  # the corrector's tol is 1e-10
    ref, got = reference.stable_states[0], res.stable_states[0]
    assert abs(got.control - ref.control) <= 1e-8 * abs(ref.control)


@pytest.mark.parametrize("snapper", SNAPPERS)
def test_a_zero_load_state_that_cannot_be_solved_stops_the_path_with_a_status(monkeypatch, snapper):
    problem, max_abs = snapper()
    inside = []
    real = continuation.zero_load

    def zero_load(*args):
        inside.append(True)
        try:
            return real(*args)
        finally:
            inside.pop()

    monkeypatch.setattr(continuation, "zero_load", zero_load)
    res = trace(_failing_from_chords(problem, refuse=lambda: bool(inside)), max_abs=max_abs)
    assert res.status == "failed"
    assert "zero-load state" in res.message
    assert not res.stable_states
