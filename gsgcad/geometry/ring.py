"""The printed reinforcing ring of the cap: an annulus with `holes` through-holes that silicone
fills, locking the ring in the cap. It lies flush with the cap's top face. The cap's mold locates
it with a pin in each hole (mold.clearance narrower than the hole, half the ring's thickness deep
from the top face), so the silicone fills the rest of each hole. Lengths mm."""

from __future__ import annotations

import math

import numpy as np
from manifold3d import Manifold, OpType

from gsgcad.geometry.palm import segments
from gsgcad.geometry.primitives import cylinder, revolve, revolve_segments
from gsgcad.geometry.profile import palm_meridian
from gsgcad.spec import GripperSpec, ring_radii


def ring_z(spec: GripperSpec) -> tuple[float, float]:
    """Bottom and top of the ring, mm: its top face is the cap's top face."""
    top = palm_meridian(spec, 2).cap.z_top
    return top - spec.cap.ring.thickness, top


def ring_hole_centres(spec: GripperSpec) -> list[tuple[float, float]]:
    """(x, y) of the holes' axes, mm: on the ring's mid-radius, between the fingers' azimuths."""
    r_in, r_out = ring_radii(spec)
    n = spec.cap.ring.holes
    rm = (r_in + r_out) / 2
    return [(rm * math.cos(2 * math.pi * (k + 0.5) / n), rm * math.sin(2 * math.pi * (k + 0.5) / n))
            for k in range(n)]


def ring(spec: GripperSpec) -> Manifold:
    r_in, r_out = ring_radii(spec)
    z0, z1 = ring_z(spec)
    body = revolve(np.array([[r_in, z0], [r_out, z0], [r_out, z1], [r_in, z1]]), segments(spec))
    rh = spec.cap.ring.hole_diameter / 2
    seg = revolve_segments(rh, spec.mesh.chord_tolerance, 4)
    holes = [cylinder(rh, z0 - 1, z1 + 1, seg).translate([x, y, 0]) for x, y in ring_hole_centres(spec)]
    if not holes:
        return body
    return body - Manifold.batch_boolean(holes, OpType.Add)


def pin_radius(spec: GripperSpec) -> float:
    """Radius of the mold's locating pins in the ring's holes: the hole less the fit clearance, mm."""
    return spec.cap.ring.hole_diameter / 2 - spec.mold.clearance


def locating_pins(spec: GripperSpec, z_top: float) -> Manifold:
    """The locating pins in the ring's holes, from half the ring's thickness below its top face up
    to z_top (the mold's pins reach into the mold; the cap's pockets past its top face). None for a
    ring with fewer than two holes (two pins are the fewest that centre it and stop it turning)."""
    z0, z1 = ring_z(spec)
    if spec.cap.ring.holes < 2 or pin_radius(spec) <= 0:
        return Manifold()
    rp = pin_radius(spec)
    seg = revolve_segments(spec.cap.ring.hole_diameter / 2, spec.mesh.chord_tolerance, 4)
    pins = [cylinder(rp, z1 - spec.cap.ring.thickness / 2, z_top, seg).translate([x, y, 0])
            for x, y in ring_hole_centres(spec)]
    return Manifold.batch_boolean(pins, OpType.Add)


def ring_seat(spec: GripperSpec) -> Manifold:
    """What the cap is cast round: the ring and its locating pins (1 mm past the cap's top face)."""
    return ring(spec) + locating_pins(spec, ring_z(spec)[1] + 1.0)
