"""The grasp SOCP against a case solved by hand.

Two contacts at (±w, 0, 0) on a body centred at the origin, each on its own finger (0 and 1), with
the body's outward normals n± = (±cos α, 0, −sin α): each finger pushes the body inwards and, for
α > 0, upwards. The force on the body at contact + is N(−cos α, 0, sin α) + T, with T tangential,
|T| <= μN, and finger i allows arm·N <= M, so N <= M/arm. The largest upward (axial) component one
contact can give is max over N, T of N sin α + T_z: T along the in-plane tangent (sin α, 0, cos α)
with |T| = μN gives N (sin α + μ cos α), largest at N = M/arm when sin α + μ cos α > 0. The mirror
contact gives the same; their x forces cancel and, by symmetry, so do their moments about the
centre. No pair of forces can give more, so the hold is

    H = 2 (M / arm) (sin α + μ cos α),   and 0 when sin α + μ cos α <= 0.

With no tilt (α = 0, vertical walls) it is the familiar 2μN of a parallel pinch.
"""

import math

import numpy as np
import pytest

from gsgcad.analysis.contact import Contact
from gsgcad.analysis.grasp_socp import max_load

W, ARM, M = 12.0, 15.0, 30.0
DOWN = np.array([0.0, 0.0, -1.0])


def two_contacts(alpha: float) -> tuple[Contact, ...]:
    return tuple(Contact(point=np.array([side * W, 0.0, 0.0]),
                         normal=np.array([side * math.cos(alpha), 0.0, -math.sin(alpha)]),
                         body=i, arm=ARM, s=10.0) for i, side in enumerate((1.0, -1.0)))


def hand_solved(alpha: float, mu: float) -> float:
    return max(2 * (M / ARM) * (math.sin(alpha) + mu * math.cos(alpha)), 0.0)


@pytest.mark.parametrize("alpha_deg, mu", [(20.0, 0.5), (0.0, 0.4), (45.0, 0.0), (-10.0, 0.6)])
def test_two_contact_hold_matches_closed_form(alpha_deg, mu):
    alpha = math.radians(alpha_deg)
    got = max_load(two_contacts(alpha), {0: M, 1: M}, mu, DOWN, np.zeros(3), np.zeros(3))
    assert got == pytest.approx(hand_solved(alpha, mu), rel=1e-5, abs=1e-6)


def test_contacts_pushing_away_cannot_hold():
    """Tilted down by more than the friction angle (tan 30° > 0.5), the contacts squeeze the body out."""
    got = max_load(two_contacts(math.radians(-30.0)), {0: M, 1: M}, 0.5, DOWN, np.zeros(3), np.zeros(3))
    assert hand_solved(math.radians(-30.0), 0.5) == 0.0
    assert got == pytest.approx(0.0, abs=1e-6)


def test_a_fixed_load_beyond_reach_is_not_held():
    """With a fixed downward load larger than the hand-solved hold, no sideways load is held at all."""
    alpha, mu = math.radians(20.0), 0.5
    fixed = 1.01 * hand_solved(alpha, mu) * DOWN
    side = np.array([0.0, 1.0, 0.0])
    assert max_load(two_contacts(alpha), {0: M, 1: M}, mu, side, fixed, np.zeros(3)) == 0.0


def test_three_symmetric_contacts_that_clarabel_only_almost_solves():
    """berry_small's grape held by three fingers 120° apart (the contacts as the closure found them,
    normals 3.57° below the horizontal): Clarabel's gap stalls at 1.08e-8 and it reports
    optimal_inaccurate. The answer is taken once its balance, cones and limits are checked, and it
    is the three-contact form of the closed form above, 3 (M/arm) (sin α + μ cos α) (the three
    normals and arms agree to 1e-10)."""
    rows = [([0.998059944805931, 0.0, -0.06226031299296716], [9.0, 0.0, -3.461432026683509], 3.5512201426403243),
            ([-0.4990299724627652, 0.8643452666605695, -0.0622603130837052],
             [-4.499999999999998, 7.794228634059948, -3.461432026683509], 3.551220142761375),
            ([-0.49902997239882524, -0.8643452667036593, -0.062260312997991195],
             [-4.5000000000000036, -7.794228634059945, -3.461432026683509], 3.551220142647026)]
    contacts = tuple(Contact(point=np.array(p), normal=np.array(n), body=i, arm=a, s=0.0)
                     for i, (n, p, a) in enumerate(rows))
    moment, mu = 17.130752395272392, 0.5
    got = max_load(contacts, {0: moment, 1: moment, 2: moment}, mu, DOWN, np.zeros(3), np.array([0.0, 0.0, -2.9000000000000004]))
    alpha = math.asin(0.06226031299296716)
    assert got == pytest.approx(3 * (moment / rows[0][2]) * (math.sin(alpha) + mu * math.cos(alpha)), rel=1e-6)
