"""Whether an everted cap stays everted, against DESIGN.md §4.

Reference (an axisymmetric shallow-shell calculation quoted there, not this code): a cap
whose rim may slide and rotate holds its inverted state above lambda ~ 5.5 (nu = 0.3) to
5.75 (nu = 0.5); a clamped cap never does. This model puts the roller-rim threshold
between 5.4 and 5.6 (nu = 0.3) and between 5.7 and 5.8 (nu = 0.499).
"""

from __future__ import annotations

import numpy as np
import pytest

from gsgcad.mechanics import analyze_shell
from gsgcad.mechanics.shell import trace_shell

from .shell_caps import cap_case, rise_parameter_angle

R_OVER_T = 1000.0


def _push_apex(lam: float, nu: float, edge: str, **extra) -> tuple[dict, float]:
    """Push the apex of a cap through 2.3 rises (apex point load, arc-length)."""
    alpha = rise_parameter_angle(lam, R_OVER_T, nu)
    rise = R_OVER_T * (1.0 - np.cos(alpha))
    case = cap_case(alpha, R_OVER_T, 80, nu, edge=edge, loads={"apex": -1.0}, max_abs=2.3 * rise, **extra)
    answer = analyze_shell(case)
    assert answer["status"] == "ok"
    return answer, rise


@pytest.mark.parametrize("lam, nu, bistable", [(5.2, 0.3, False), (5.8, 0.3, True), (6.0, 0.499, True)])
def test_roller_rim_cap_is_bistable_above_the_threshold(lam, nu, bistable):
    answer, rise = _push_apex(lam, nu, "roller")
    assert answer["limit_points"][0]["kind"] == "max"
    assert bool(answer["stable_states"]) == bistable
    for state in answer["stable_states"]:  # the everted state lies beyond the mirror image
        assert -state["displacement"] > 1.5 * rise


def test_everted_state_is_checked_against_non_axisymmetric_modes():
    answer, _ = _push_apex(5.8, 0.3, "roller", harmonics={"n_max": 8})
    (everted,) = answer["stable_states"]
    assert everted["unstable_n"] == []  # it stays everted in 3D too, not only in the axisymmetric model


def test_clamped_cap_does_not_hold_its_inverted_state():
    answer, _ = _push_apex(8.0, 0.3, "clamped")
    assert answer["stable_states"] == []


def test_traced_back_from_the_everted_state_the_cap_gives_way_at_the_paths_trough():
    # `start` + solver `decreasing`/`until_limit`: from the everted (second) stable state the apex
    # load reversed, the path meets the first path's trough (its lobe ends at this state) and stops
    # one step past it: the same limit point, reached from the other side, for a few steps
    alpha = rise_parameter_angle(6.0, R_OVER_T, 0.3)
    rise = R_OVER_T * (1.0 - np.cos(alpha))
    case = cap_case(alpha, R_OVER_T, 80, 0.3, edge="roller", loads={"apex": -1.0}, max_abs=2.3 * rise)
    whole = trace_shell(case).result
    (everted,) = whole.stable_states
    trough = min(c.lam for c in whole.followed.critical if c.kind == "min")
    back = trace_shell(case | {"solver": {"decreasing": True, "until_limit": True}}, start=everted.u).result
    assert back.status == "ok" and back.followed.lam[1] < 0
    limits = [c for c in back.followed.critical if c.kind in ("max", "min")]
    # two refinements of one point, from either side: 1.6e-7 apart
    assert [c.kind for c in limits] == ["min"] and limits[0].lam == pytest.approx(trough, rel=1e-6)
    assert back.followed.s.size < 0.5 * whole.followed.s.size
    with pytest.raises(ValueError, match="start: expected"):
        trace_shell(case, start=everted.u[:-1])


def test_a_path_until_its_open_state_stops_there_with_the_same_metrics():
    alpha = rise_parameter_angle(6.0, R_OVER_T, 0.3)
    rise = R_OVER_T * (1.0 - np.cos(alpha))
    case = cap_case(alpha, R_OVER_T, 80, 0.3, edge="roller", loads={"apex": -1.0}, max_abs=2.3 * rise)
    whole = trace_shell(case).result
    short = trace_shell(case | {"solver": {"until_open": True}}).result
    (everted,) = whole.stable_states
    assert short.status == "ok" and [e.control for e in short.stable_states] == [everted.control]
    assert [(c.kind, c.lam) for c in short.followed.critical] == [(c.kind, c.lam) for c in whole.followed.critical]
    assert abs(short.followed.control[-1]) < abs(whole.followed.control[-1])  # it ended sooner
    assert short.followed.s.size < whole.followed.s.size
