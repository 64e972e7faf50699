"""Solids against closed-form volumes and designed distances, on templates and random valid specs."""

import math

import pytest
from hypothesis import HealthCheck, example, given, seed, settings

from gsgcad.geometry.checks import check_parts
from gsgcad.geometry.gripper import build_parts
from gsgcad.geometry.palm import chamber, palm_shell
from gsgcad.geometry.profile import palm_meridian
from gsgcad.spec import spec_from_dict
from tests.strategies import valid_spec_dicts


def cap_volume(rho: float, a: float) -> float:
    """∫0^a 2πr sqrt(ρ² − r²) dr: volume under a sphere of radius ρ over the disc r <= a (above its
    chord plane through the centre), mm³."""
    return 2 * math.pi / 3 * (rho**3 - (rho**2 - a * a) ** 1.5)


def palm_shell_exact(spec) -> float:
    p, m = spec.palm, palm_meridian(spec)
    a, R, t = p.base_radius, p.sphere_radius, p.wall_thickness
    dome = cap_volume(R + t / 2, a) - cap_volume(R - t / 2, a)
    w = m.rim_wall
    return dome + math.pi * (w.r_out**2 - w.r_in**2) * (w.z_top - w.z_bottom)


def chamber_exact(spec) -> float:
    p, m = spec.palm, palm_meridian(spec)
    a = p.base_radius
    return math.pi * a * a * (m.chamber_top - m.center_z) - cap_volume(p.sphere_radius + p.wall_thickness / 2, a)


def rel_chord_error(spec, thinnest: float) -> float:
    """Bound on the relative volume error of inscribed polygons (sagitta <= chord tolerance) for a
    solid whose thinnest extent across a faceted surface is `thinnest` mm."""
    tol = spec.mesh.chord_tolerance
    return 2 * tol / thinnest + 2 * tol / spec.palm.base_radius


def test_palm_and_chamber_volumes_match_closed_form(templates):
    for spec in templates.values():
        p = spec.palm
        for solid, exact, thinnest in ((palm_shell(spec), palm_shell_exact(spec), p.wall_thickness),
                                       (chamber(spec), chamber_exact(spec), p.chamber_height - p.dome_rise)):
            assert abs(solid.volume() - exact) / exact < rel_chord_error(spec, thinnest)


def test_fingers_are_the_designed_gap_apart(templates):
    for spec in templates.values():
        bodies = build_parts(spec).fingers.decompose()
        assert len(bodies) == spec.fingers.count
        gap = min(bodies[i].min_gap(bodies[j], 5.0) for i in range(len(bodies)) for j in range(i + 1, len(bodies)))
        assert gap == pytest.approx(spec.fingers.gap, rel=0.02)


def test_finger_tips_meet_on_the_axis(templates):
    """Each tip reaches the apex of its sector, (gap/2)/sin(π/n) from the axis, and no closer."""
    from gsgcad.geometry.primitives import cylinder

    for spec in templates.values():
        n, gap = spec.fingers.count, spec.fingers.gap
        d0 = (gap / 2) / math.sin(math.pi / n)
        for body in build_parts(spec).fingers.decompose():
            z0, z1 = body.bounding_box()[2] - 1, body.bounding_box()[5] + 1
            assert not (body ^ cylinder(d0 + 0.3, z0, z1, 64)).is_empty()
            assert (body ^ cylinder(d0 * 0.95, z0, z1, 64)).is_empty()


# found by a fresh run (session 7): the joints' tops met the rim wall's bottom face, and where a
# joint's trimmed outer face met the wall's at one polygon vertex the union kept two vertices there
WIDE_PALM_TWO_JOINTS = {
    "name": "h",
    "palm": {"outer_diameter": 63.3572563282043, "wall_thickness": 0.8811995279364855,
             "dome_rise": 13.420170711510918, "chamber_height": 19.801370239447404, "rim_thickness": 1.0},
    "joint": {"thickness": 2.0, "length": 5.0},
    "fingers": {"count": 2, "length": 105.32465531513489, "width": 30.67862816410215, "root_thickness": 1.0,
                "tip_thickness": 0.5, "curl_deg": 35.0, "gap": 1.0},
    "cap": {"thickness": 2.0, "port_diameter": 2.0, "ring": {"holes": 0, "hole_diameter": 1.0, "thickness": 1.0}},
}


@seed(20261214)  # reproducible in CI, as the mold properties' draws are
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(valid_spec_dicts())
@example(WIDE_PALM_TWO_JOINTS)
def test_every_valid_spec_builds_checked_solids(d):
    spec = spec_from_dict(d)
    facts = check_parts(spec, build_parts(spec))
    assert facts["fingers"]["bodies"] == spec.fingers.count
    assert facts["ring"]["genus"] == spec.cap.ring.holes + 1
    assert facts["gripper"]["bodies"] == 1
    # the joined body is built differently (one trim, overlapping pieces) but is the parts' union
    parts_sum = sum(facts[n]["volume_mm3"] for n in ("palm", "fingers", "cap"))
    assert abs(facts["gripper"]["volume_mm3"] - parts_sum) < 1e-6 * parts_sum
    exact = palm_shell_exact(spec)
    assert abs(palm_shell(spec).volume() - exact) / exact < rel_chord_error(spec, spec.palm.wall_thickness)


def crevice_exact(spec, samples: int = 400) -> float:
    """What a joint thicker than the rim wall adds under the dome: over the part of its strip inside
    the rim wall's inner radius a (x >= D/2 - joint thickness, |y| <= width/2), the height from the
    joint's top (the rim wall's bottom) up to the dome's lower skin; midpoint rule, mm³."""
    import numpy as np

    p, m = spec.palm, palm_meridian(spec)
    a, rho = p.base_radius, p.sphere_radius - p.wall_thickness / 2
    x0, w = p.outer_diameter / 2 - spec.joint.thickness, spec.fingers.width
    h = (a - x0) / samples, w / samples
    x = x0 + (np.arange(samples) + 0.5) * h[0]
    y = -w / 2 + (np.arange(samples) + 0.5) * h[1]
    r = np.hypot(*np.meshgrid(x, y))
    lower = m.center_z + np.sqrt(np.maximum(rho * rho - np.minimum(r, a) ** 2, 0.0))
    return spec.fingers.count * float(np.where(r < a, lower - m.rim_wall.z_bottom, 0.0).sum()) * h[0] * h[1]


def test_thick_joints_fill_the_crevice_under_the_dome(templates):
    """Joints thicker than the rim wall run straight up to the dome (a mold could not form the
    crevice there): the palm is the dome, the rim wall and the joint blocks plus exactly that
    crevice's volume, and a probe in the crevice is all silicone."""
    from gsgcad.geometry.palm import finger_sector, joint_box, palm
    from gsgcad.geometry.primitives import cylinder, radial_strip
    from manifold3d import Manifold, OpType

    for spec in templates.values():
        assert spec.joint.thickness > spec.palm.rim_thickness  # the templates all have the crevice
        # facets 10x finer than the templates': the dome's underside is steep where it meets the rim
        # wall (slope s), and a facet's sagitta moves it up to tol (sqrt(1 + s^2) + s) vertically
        spec = spec.model_copy(update={"mesh": spec.mesh.model_copy(update={"chord_tolerance": 0.005})})
        j = palm_meridian(spec, 2).joint
        blocks = Manifold.batch_boolean(
            [radial_strip(joint_box(spec), spec.fingers.width, az) ^ finger_sector(spec, az, j.z_bottom - 1, j.z_top + 1)
             for az in (2 * math.pi * i / spec.fingers.count for i in range(spec.fingers.count))], OpType.Add)
        solid = palm(spec)
        added = solid.volume() - (palm_shell(spec) + blocks).volume()
        want = crevice_exact(spec)
        assert want > 0.005 * solid.volume()  # not a rounding: about 1 % of the palm
        # the faceted lower skin is inscribed: it lies at most that far below the sphere
        a, rho = spec.palm.base_radius, spec.palm.sphere_radius - spec.palm.wall_thickness / 2
        slope = a / math.sqrt(rho * rho - a * a)
        area = spec.fingers.count * spec.fingers.width * (a - j.r_in)
        assert 0 < want - added <= spec.mesh.chord_tolerance * (math.hypot(1, slope) + slope) * area
        x = (j.r_in + spec.palm.base_radius) / 2
        z_skin = palm_meridian(spec).center_z + math.sqrt((spec.palm.sphere_radius - spec.palm.wall_thickness / 2) ** 2 - x * x)
        probe = cylinder(0.1, j.z_top + 0.01, z_skin - 0.05, 12).translate([x, 0.0, 0.0])
        assert (probe - solid).volume() < 1e-9 * probe.volume()
