"""Palm solids: the snap-through dome with its rim wall (one revolved outline), the joints under
each finger root, and the chamber they enclose with the cap. Lengths mm."""

from __future__ import annotations

import math

import numpy as np
from manifold3d import Manifold, OpType

from gsgcad.geometry.primitives import radial_strip, revolve, revolve_segments, sector
from gsgcad.geometry.profile import PalmMeridian, arc_segments, palm_meridian
from gsgcad.spec import GripperSpec


def _skin(m: PalmMeridian, offset: float, tol: float) -> np.ndarray:
    """(r, z) points of the sphere concentric with the mid-surface at radius R + offset, apex to r = a."""
    rad = m.sphere_radius + offset
    phi_end = math.asin(m.base_radius / rad)
    phi = np.linspace(0.0, phi_end, arc_segments(rad, tol, phi_end) + 1)
    pts = np.column_stack([rad * np.sin(phi), m.center_z + rad * np.cos(phi)])
    pts[-1, 0] = m.base_radius
    return pts


def segments(spec: GripperSpec) -> int:
    """Segments around the axis for every revolved part of this spec (same phase for all)."""
    return revolve_segments(spec.palm.outer_diameter / 2, spec.mesh.chord_tolerance, 4 * spec.fingers.count)


def palm_outline(spec: GripperSpec, r_out: float | None = None, z_top: float | None = None) -> np.ndarray:
    """The palm's (r, z) cross-section, mm: the dome's upper skin from the apex to the rim wall, the
    wall up to the cap's underside and down its outer face, then the lower skin back to the apex.
    The one section that the solid is revolved from and the reference FE model meshes. `r_out` and
    `z_top` move the wall's outer face and top (the joined gripper reaches past both, then is trimmed)."""
    m, tol = palm_meridian(spec), spec.mesh.chord_tolerance
    t = spec.palm.wall_thickness
    upper, lower = _skin(m, t / 2, tol), _skin(m, -t / 2, tol)
    w = m.rim_wall
    ro, zt = (w.r_out if r_out is None else r_out), (w.z_top if z_top is None else z_top)
    return np.vstack([upper, [[w.r_in, zt], [ro, zt], [ro, w.z_bottom]], lower[::-1]])


def palm_shell(spec: GripperSpec) -> Manifold:
    """Dome plus rim wall, from the wall's bottom up to the cap's underside."""
    return revolve(palm_outline(spec), segments(spec))


def chamber(spec: GripperSpec) -> Manifold:
    """The air space between the dome's upper skin, the rim wall and the cap."""
    m = palm_meridian(spec)
    upper = _skin(m, spec.palm.wall_thickness / 2, spec.mesh.chord_tolerance)
    outline = np.vstack([upper, [[m.rim_wall.r_in, m.chamber_top], [0.0, m.chamber_top]]])
    return revolve(outline, segments(spec))


def finger_azimuths(spec: GripperSpec) -> list[float]:
    n = spec.fingers.count
    return [2 * math.pi * i / n for i in range(n)]


def outer_cylinder(spec: GripperSpec, z0: float, z1: float) -> Manifold:
    """The palm's outer cylinder from z0 to z1: no part reaches beyond it."""
    R = spec.palm.outer_diameter / 2
    return revolve(np.array([[0.0, z0], [R, z0], [R, z1], [0.0, z1]]), segments(spec))


def finger_wedge(spec: GripperSpec, azimuth: float, z0: float, z1: float) -> Manifold:
    """The wedge finger (and joint) at `azimuth` may occupy, `fingers.gap` from its neighbours."""
    return sector(azimuth, math.pi / spec.fingers.count, spec.fingers.gap, spec.palm.outer_diameter / 2, z0, z1)


def finger_sector(spec: GripperSpec, azimuth: float, z0: float, z1: float) -> Manifold:
    """The slice of space finger (and joint) at `azimuth` may occupy: its wedge inside the palm's
    outer cylinder."""
    return finger_wedge(spec, azimuth, z0, z1) ^ outer_cylinder(spec, z0, z1)


def joint_box(spec: GripperSpec, z_top: float | None = None) -> np.ndarray:
    """A joint's (r, z) outline, reaching 1 mm past the outer cylinder (trimmed to it), up to its top
    (default) or `z_top`, mm."""
    j = palm_meridian(spec, 2).joint
    zt = j.z_top if z_top is None else z_top
    return np.array([[j.r_in, j.z_bottom], [j.r_out + 1.0, j.z_bottom], [j.r_out + 1.0, zt], [j.r_in, zt]])


def into_wall(spec: GripperSpec) -> float:
    """Where a joint stops for the union with the rim wall, mm: halfway up the wall, inside it (a
    joint whose top only touched the wall's bottom face would unite along that face)."""
    m = palm_meridian(spec, 2)
    return (m.joint.z_top + m.rim_wall.z_top) / 2


def reaches_under_dome(spec: GripperSpec) -> bool:
    """Is a joint thicker than the rim wall, so its inner part lies under the dome?"""
    return spec.joint.thickness > spec.palm.rim_thickness


def under_dome(spec: GripperSpec, z_low: float, r_out: float, z_out: float | None = None) -> Manifold:
    """From z_low up: under the dome's mid-surface out to the rim wall's mid-radius, and beyond that
    radius out to r_out up to z_out (default the rim wall's bottom). A joint trimmed to it reaches
    up under the dome, its top running inside the dome and the rim wall (never along a skin)."""
    m, p = palm_meridian(spec, 65), spec.palm
    rm = p.outer_diameter / 2 - p.rim_thickness / 2
    zo = m.rim_wall.z_bottom if z_out is None else z_out
    mid = np.column_stack([m.r, m.z])  # apex to rim (a, 0)
    return revolve(np.vstack([[[0.0, z_low], [r_out, z_low], [r_out, zo], [rm, zo], [rm, 0.0]], mid[::-1]]),
                   segments(spec))


def joints(spec: GripperSpec) -> Manifold:
    """The hinge blocks between the rim wall's bottom and each finger root, each in its wedge,
    reaching 1 mm past the outer cylinder (the palm trims them) and halfway up into the rim wall.

    A joint thicker than the rim wall reaches in under the dome, and between its top face and the
    dome's underside there would be a wedge-shaped crevice, open towards the axis, that no mold
    can form: mold material in it could leave neither down (the joint is below) nor up (the dome is
    above). So the molded joint fills it: its inner face runs straight up to the dome, and the
    kernel's joint is that molded one (the mold's cavity is then exactly the kernel's palm)."""
    j = palm_meridian(spec, 2).joint
    top = into_wall(spec)
    if not reaches_under_dome(spec):
        box = joint_box(spec, top)
        parts = [radial_strip(box, spec.fingers.width, a) ^ finger_wedge(spec, a, j.z_bottom - 1, top + 1)
                 for a in finger_azimuths(spec)]
        return Manifold.batch_boolean(parts, OpType.Add)
    H = spec.palm.chamber_height
    tall = np.array([[j.r_in, j.z_bottom], [j.r_out + 1.0, j.z_bottom], [j.r_out + 1.0, H], [j.r_in, H]])
    keep = under_dome(spec, j.z_bottom - 1, j.r_out + 2.0, top)
    parts = [radial_strip(tall, spec.fingers.width, a) ^ finger_wedge(spec, a, j.z_bottom - 1, H + 1)
             for a in finger_azimuths(spec)]
    return Manifold.batch_boolean(parts, OpType.Add) ^ keep


def palm(spec: GripperSpec) -> Manifold:
    """The stage-1 casting: dome, rim wall and joints as one body. Built as the joined gripper is:
    the wall and the joints reach 1 mm past the outer cylinder and the joints halfway up into the
    wall, and one trim to the cylinder makes the outer face of both, so no two of them meet along a
    face. Joints trimmed one by one and united with the wall met it along faces: with their tops on
    the wall's bottom face, the union kept two vertices at one position where a joint's outer face
    met the wall's (a 63 mm palm, two 31 mm wide joints); reaching into the wall, their outer faces
    lay on the wall's, and the edges their tops left there split the stage-1 outer pieces' STLs
    where the split plane crossed them (a 16 mm palm, two joints)."""
    m = palm_meridian(spec, 2)
    shell = revolve(palm_outline(spec, r_out=m.rim_wall.r_out + 1.0), segments(spec))
    return (shell + joints(spec)) ^ outer_cylinder(spec, m.joint.z_bottom - 1, m.rim_wall.z_top + 1)
